//! `flangecal handeye POSES.csv` end to end: the JSON document for both setups, the text, and
//! bad input refused with exit 2 and a located message.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/handeye")
        .join(name)
}

fn handeye(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_flangecal"))
        .arg("handeye")
        .args(args)
        .output()
        .unwrap()
}

fn json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn every_method_for_both_setups_in_json_and_text() {
    let csv = data("eye-to-hand.csv");
    let doc = json(&handeye(&[csv.to_str().unwrap(), "--json"]));
    assert_eq!(doc["schema"], "flangecal.handeye/1");
    assert_eq!(doc["setup"], "eye-to-hand");
    assert_eq!(doc["samples"], 12);
    let results = doc["results"].as_array().unwrap();
    let names: Vec<&str> = results
        .iter()
        .map(|r| r["method"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "tsai",
            "park",
            "horaud",
            "andreff",
            "daniilidis",
            "shah",
            "li"
        ]
    );
    for r in results {
        let m = &r["sensor_to_base"];
        assert_eq!(m.as_array().unwrap().len(), 4, "{r}");
        assert!(r.get("sensor_to_flange").is_none());
        // The set-up of make_opencv_vectors.py: the sensor 1.2 m out at (1200, −150, 900) mm.
        let t = [
            m[0][3].as_f64().unwrap(),
            m[1][3].as_f64().unwrap(),
            m[2][3].as_f64().unwrap(),
        ];
        let d = ((t[0] - 1200.0).powi(2) + (t[1] + 150.0).powi(2) + (t[2] - 900.0).powi(2)).sqrt();
        assert!(d < 3.0, "{}: {t:?}", r["method"]);
        assert_eq!(r["residuals"].as_array().unwrap().len(), 12);
        assert!(r["uncertainty"]["translation_mm"].as_array().unwrap().len() == 3);
        assert!(r["target_to_flange"].is_array());
    }
    let o = handeye(&[
        data("eye-in-hand.csv").to_str().unwrap(),
        "--setup",
        "eye-in-hand",
        "--method",
        "park,shah",
        "--json",
    ]);
    let doc = json(&o);
    assert_eq!(doc["results"].as_array().unwrap().len(), 2);
    assert!(doc["results"][1]["sensor_to_flange"].is_array());
    assert!(doc["results"][1]["target_to_base"].is_array());
    assert!(
        doc["warnings"].as_array().unwrap().is_empty(),
        "{}",
        doc["warnings"]
    );
    // Text: the summary, the matrices and the residual table.
    let o = handeye(&[csv.to_str().unwrap(), "--method", "tsai"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success());
    for want in [
        "12 samples, eye-to-hand",
        "tsai sensor_to_base (4 × 4, mm):",
        "residuals (translation mm",
        "s12",
    ] {
        assert!(text.contains(want), "{want}: {text}");
    }
    // --convergence: one curve per method in the JSON, and --out writes the report with its chart.
    let out = tempfile::tempdir().unwrap();
    let o = handeye(&[
        csv.to_str().unwrap(),
        "--convergence",
        "10",
        "--json",
        "--out",
        out.path().join("r").to_str().unwrap(),
    ]);
    let doc = json(&o);
    let curves = doc["convergence"].as_array().unwrap();
    assert_eq!(curves.len(), 7);
    assert_eq!(curves[0]["points"][0]["n"], 3);
    for f in [
        "handeye.json",
        "report.md",
        "report.html",
        "convergence.svg",
    ] {
        assert!(out.path().join("r").join(f).is_file(), "{f}");
    }
    // The wrong setup is noticed.
    let o = handeye(&[
        data("eye-in-hand.csv").to_str().unwrap(),
        "--method",
        "park",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("fit eye-in-hand far better"), "{err}");
}

#[test]
fn bad_input_exits_2_with_a_located_message() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(data("eye-to-hand.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let write = |name: &str, body: String| {
        let p = dir.path().join(name);
        std::fs::write(&p, body).unwrap();
        p
    };
    let fails = |p: &Path, want: &str| {
        let o = handeye(&[p.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{want}: {err}");
        assert!(err.contains(want), "{want}: {err}");
    };
    // A non-unit quaternion on line 4.
    let mut bad = lines.clone();
    let row = bad[3].replace(",0.", ",1.");
    bad[3] = &row;
    fails(
        &write("q.csv", bad.join("\n")),
        "line 4: the robot quaternion",
    );
    // The robot's positions in metres: solved, but with a warning naming the units.
    let mut metres = vec![lines[0].to_string()];
    for l in &lines[1..] {
        let mut f: Vec<String> = l.split(',').map(String::from).collect();
        for v in &mut f[1..4] {
            *v = (v.parse::<f64>().unwrap() / 1000.0).to_string();
        }
        metres.push(f.join(","));
    }
    let m = write("m.csv", metres.join("\n"));
    let o = handeye(&[m.to_str().unwrap(), "--method", "park"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("are both in mm"), "{err}");
    // Two samples.
    fails(&write("two.csv", lines[..3].join("\n")), "at least 3");
    // Every pose turned about one axis only.
    let mut rows = vec![lines[0].to_string()];
    for k in 0..5 {
        let a = 0.2 * k as f64;
        let (s, c) = ((a / 2.0).sin(), (a / 2.0).cos());
        rows.push(format!(
            "p{k},{},{},400,0,0,{s},{c},{},{},700,0,0,{s},{c}",
            500 + 10 * k,
            20 * k,
            30 * k,
            -5 * k
        ));
    }
    fails(&write("scara.csv", rows.join("\n")), "about one axis");
    // A header without the sensor's rotation.
    fails(
        &write("h.csv", "name,robot_x_mm,robot_y_mm,robot_z_mm,robot_qx,robot_qy,robot_qz,robot_qw,sensor_x_mm,sensor_y_mm,sensor_z_mm\n".into()),
        "line 1: expected a header like",
    );
    let o = handeye(&[
        data("eye-to-hand.csv").to_str().unwrap(),
        "--method",
        "kabsch",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("li or all"));
}

#[test]
fn calibrate_solver_puts_the_pose_based_methods_beside_the_point_fit() {
    // A simulated session of 13 positions (0.12 mm spacing, robot orientation noise 0.01°): every
    // pose-based method's rotation agrees with the point fit's within 3 × their combined
    // standard errors, and with the truth within 3 × its own.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let sim = Command::new(env!("CARGO_BIN_EXE_flangecal"))
        .args([
            "simulate",
            "--positions",
            "13",
            "--spacing",
            "0.12",
            "--seed",
            "4",
        ])
        .args(["--robot-axis-noise", "0.01", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        sim.status.success(),
        "{}",
        String::from_utf8_lossy(&sim.stderr)
    );
    let report = dir.path().join("report");
    let o = Command::new(env!("CARGO_BIN_EXE_flangecal"))
        .args(["calibrate", "--solver", "all", "--json", "--out"])
        .arg(&report)
        .arg(out.join("session.toml"))
        .output()
        .unwrap();
    let doc = json(&o);
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    assert!(
        md.contains("| pose-based method |") && md.contains("| daniilidis |"),
        "{md}"
    );
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("truth.json")).unwrap()).unwrap();
    let rot = |m: &serde_json::Value| nalgebra::Matrix3::from_fn(|i, j| m[i][j].as_f64().unwrap());
    let t = rot(&truth["scanner_to_base"]);
    let p = &doc["pose_based"];
    assert_eq!(p["samples"], 13);
    let results = p["results"].as_array().unwrap();
    assert_eq!(results.len(), 7);
    for r in results {
        assert_eq!(r["agrees_with_points"], true, "{}", r["method"]);
        let m = rot(&r["sensor_to_base"]);
        let err = nalgebra::Rotation3::from_matrix_unchecked(m.transpose() * t)
            .angle()
            .to_degrees();
        let sigma: f64 = r["uncertainty"]["rotation_deg"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap().powi(2))
            .sum::<f64>()
            .sqrt();
        println!(
            "{}: {err:.4}° from the truth, σ {sigma:.4}°, held out {} mm",
            r["method"], r["loo_mean_mm"]
        );
        assert!(
            err <= 3.0 * sigma,
            "{}: {err}° against σ {sigma}°",
            r["method"]
        );
        assert!(r["loo_mean_mm"].as_f64().unwrap() < 1.0, "{r}");
    }
    // The shipped session has no robot_pose: refused, exit 2, saying what is missing.
    let o = Command::new(env!("CARGO_BIN_EXE_flangecal"))
        .args(["calibrate", "--solver", "park"])
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("clouds/flange_session/session.toml"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("need a robot_pose") && err.contains("lacks"),
        "{err}"
    );
}

#[test]
fn study_solvers_runs_the_convergence_on_a_poses_file() {
    let o = Command::new(env!("CARGO_BIN_EXE_flangecal"))
        .args([
            "study",
            "--solvers",
            "park,daniilidis",
            "--orderings",
            "8",
            "--json",
        ])
        .arg(data("eye-to-hand.csv"))
        .output()
        .unwrap();
    let doc = json(&o);
    assert_eq!(doc["schema"], "flangecal.handeye/1");
    let curves = doc["convergence"].as_array().unwrap();
    assert_eq!(curves.len(), 2);
    assert_eq!(curves[1]["method"], "daniilidis");
    assert_eq!(curves[1]["orderings"], 8);
    // 12 samples, 3 held out: n from 3 to 9.
    assert_eq!(curves[0]["points"].as_array().unwrap().len(), 7);
}
