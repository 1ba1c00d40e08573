//! `flangecal simulate` end to end: the session it writes is consistent with its truth, the same
//! seed gives the same files byte for byte, and it never overwrites without --force.

use flangecal::io::{read_cloud, ReadOptions, Session};
use flangecal::schema;
use flangecal::sim::Truth;
use nalgebra::{Matrix4, Vector3};
use std::path::Path;
use std::process::Command;

fn simulate(out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["simulate", "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    Command::new(env!("CARGO_BIN_EXE_flangecal"))
        .args(&args)
        .output()
        .unwrap()
}

fn truth(dir: &Path) -> Truth {
    schema::read(&dir.join("truth.json")).unwrap()
}

fn vec3(v: &[f64; 3]) -> Vector3<f64> {
    Vector3::from(*v)
}

fn matrix(v: &[[f64; 4]; 4]) -> Matrix4<f64> {
    Matrix4::from_fn(|r, c| v[r][c])
}

#[test]
fn flange_session_is_consistent_with_its_truth() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let o = simulate(
        &out,
        &[
            "--positions",
            "5",
            "--spacing",
            "0.4",
            "--seed",
            "3",
            "--tilt",
            "25",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let t = truth(&out);
    assert_eq!(t.inner_radius, 15.75);
    assert_eq!(t.settings.seed, 3);
    let m = matrix(&t.scanner_to_base.unwrap());
    let r = m.fixed_view::<3, 3>(0, 0).into_owned();
    assert!(
        (r.transpose() * r - nalgebra::Matrix3::identity()).norm() < 1e-12
            && (r.determinant() - 1.0).abs() < 1e-12
    );
    let session = Session::read(&out.join("session.toml")).unwrap();
    assert_eq!(session.flange.as_deref(), Some("ISO 9409-1-50-4-M6"));
    let positions = &t.positions;
    assert_eq!(positions.len(), 5);
    for (p, s) in positions.iter().zip(&session.positions) {
        let tcp_s = vec3(&p.tcp_scanner);
        let tcp_b = vec3(&p.tcp_base.unwrap());
        let mapped = (m * tcp_s.push(1.0)).xyz();
        assert!(
            (mapped - tcp_b).norm() < 1e-9,
            "tcp_base = scanner_to_base · tcp_scanner"
        );
        let reported = Vector3::from(s.robot_tcp);
        assert_eq!(reported, vec3(&p.tcp_robot_reported.unwrap()));
        assert!(
            (reported - tcp_b).abs().max() < 5.0 * 0.02,
            "robot noise σ 0.02 mm: {}",
            (reported - tcp_b).abs().max()
        );
        let n_b = Vector3::from(s.robot_z_axis.unwrap());
        assert!((n_b - r * vec3(&p.normal_scanner)).norm() < 1e-12);
        assert!(p.tilt_deg <= 25.0 + 1e-9);
        // The cloud holds the points the truth counts, all inside the measuring volume.
        let cloud = read_cloud(
            &Session::cloud_path(&out.join("session.toml"), s),
            &ReadOptions::default(),
        )
        .unwrap();
        assert_eq!(cloud.cloud.len(), p.points);
        assert!(cloud
            .cloud
            .points
            .iter()
            .all(|q| q.x.abs() <= 130.0 && q.y.abs() <= 107.5 && (q.z - 760.0).abs() <= 70.0));
        // The face centre is in the volume too, and the face looks towards the scanner.
        assert!(vec3(&p.normal_scanner).dot(&-tcp_s.normalize()) > (35.0f64).to_radians().cos());
    }
}

#[test]
fn same_seed_same_files_and_no_silent_overwrite() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    for out in [&a, &b] {
        assert!(simulate(
            out,
            &[
                "--positions",
                "3",
                "--spacing",
                "0.5",
                "--seed",
                "8",
                "--format",
                "pcd"
            ]
        )
        .status
        .success());
    }
    let mut names: Vec<_> = std::fs::read_dir(&a)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    names.sort();
    assert_eq!(names.len(), 5, "{names:?}");
    for n in &names {
        assert_eq!(
            std::fs::read(a.join(n)).unwrap(),
            std::fs::read(b.join(n)).unwrap(),
            "{n:?} differs"
        );
    }
    let again = simulate(&a, &["--positions", "3", "--spacing", "0.5", "--seed", "9"]);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    assert!(simulate(
        &a,
        &[
            "--positions",
            "3",
            "--spacing",
            "0.5",
            "--seed",
            "9",
            "--force"
        ]
    )
    .status
    .success());
    assert_ne!(
        std::fs::read(a.join("truth.json")).unwrap(),
        std::fs::read(b.join("truth.json")).unwrap()
    );
}

#[test]
fn ring_session_and_robot_sag_model() {
    let dir = tempfile::tempdir().unwrap();
    let ring = dir.path().join("ring");
    assert!(simulate(
        &ring,
        &["--kind", "ring", "--positions", "2", "--spacing", "0.5"]
    )
    .status
    .success());
    let t = truth(&ring);
    assert_eq!((t.kind.as_str(), t.inner_radius), ("ring", 19.998));
    assert!(!ring.join("session.toml").exists());
    let sag = dir.path().join("sag");
    assert!(simulate(
        &sag,
        &[
            "--positions",
            "3",
            "--spacing",
            "0.6",
            "--robot-noise",
            "0",
            "--robot-error",
            "sag:0.2"
        ]
    )
    .status
    .success());
    for p in &truth(&sag).positions {
        let tb = vec3(&p.tcp_base.unwrap());
        let err = vec3(&p.tcp_robot_reported.unwrap()) - tb;
        let expect = 0.2 * (tb.x * tb.x + tb.y * tb.y) / 1e6;
        assert!(
            err.x == 0.0 && err.y == 0.0 && (err.z - expect).abs() < 1e-12,
            "{err} vs {expect}"
        );
    }
    let bad = simulate(&dir.path().join("x"), &["--robot-error", "wobble"]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn shipped_ring_sample_regenerates_byte_for_byte() {
    // The command clouds/README.md documents.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ring");
    let o = simulate(
        &out,
        &[
            "--kind",
            "ring",
            "--positions",
            "1",
            "--seed",
            "1",
            "--spacing",
            "0.15",
            "--format",
            "laz",
        ],
    );
    assert!(o.status.success());
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("clouds/ring");
    for name in ["p01.laz", "truth.json"] {
        assert!(
            std::fs::read(out.join(name)).unwrap() == std::fs::read(shipped.join(name)).unwrap(),
            "clouds/ring/{name} differs from a fresh simulation"
        );
    }
}

#[test]
fn robot_error_from_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let model = dir.path().join("robot_error.toml");
    std::fs::write(&model, "model = \"affine\"\nmatrix = [[1e-4, 0, 0], [0, -2e-4, 0], [0, 5e-5, 1e-4]]\noffset_mm = [0.01, -0.02, 0.03]\n").unwrap();
    let out = dir.path().join("s");
    let o = simulate(
        &out,
        &[
            "--positions",
            "3",
            "--spacing",
            "0.6",
            "--robot-noise",
            "0",
            "--robot-error",
            model.to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for p in &truth(&out).positions {
        let tb = vec3(&p.tcp_base.unwrap());
        let expect = Vector3::new(
            1e-4 * tb.x + 0.01,
            -2e-4 * tb.y - 0.02,
            5e-5 * tb.y + 1e-4 * tb.z + 0.03,
        );
        assert!((vec3(&p.tcp_robot_reported.unwrap()) - tb - expect).norm() < 1e-12);
    }
    std::fs::write(&model, "model = \"affine\"\nmatrix = [[1, 0, 0]]\n").unwrap();
    let bad = simulate(
        &dir.path().join("t"),
        &["--robot-error", model.to_str().unwrap()],
    );
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("robot_error.toml"));
}

/// The rotation (deg) between two 4 × 4 transforms' rotation parts.
fn rotation_between_deg(a: &Matrix4<f64>, b: &Matrix4<f64>) -> f64 {
    let r = a.fixed_view::<3, 3>(0, 0).transpose() * b.fixed_view::<3, 3>(0, 0);
    ((r.trace() - 1.0) / 2.0)
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

#[test]
fn the_robot_axes_cut_the_rotation_error_of_four_positions() {
    // Whole pipeline: 4 simulated positions whose reported flange z axes carry 0.01° of noise
    // per axis; calibrate --orientation auto estimates that σ from the normals' residuals and
    // fits the directions with the points. Over 10 seeds the rotation error against the truth
    // is at most 0.6 × that of the points alone (measured 0.55 ×), and the mean σ estimated is
    // within 0.7–1.4 × the 0.01° simulated (measured 0.0105°).
    let dir = tempfile::tempdir().unwrap();
    let (mut with, mut without, mut sigma) = (0.0, 0.0, 0.0);
    for seed in 0..10 {
        let out = dir.path().join(format!("s{seed}"));
        let seed = seed.to_string();
        let args = [
            "--positions",
            "4",
            "--seed",
            &seed,
            "--robot-axis-noise",
            "0.01",
        ];
        let o = simulate(&out, &args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let truth = matrix(&truth(&out).scanner_to_base.unwrap());
        for (orientation, sum) in [("off", &mut without), ("auto", &mut with)] {
            let o = Command::new(env!("CARGO_BIN_EXE_flangecal"))
                .args(["calibrate", "--json", "--orientation", orientation])
                .arg(out.join("session.toml"))
                .output()
                .unwrap();
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            let doc: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
            let m: [[f64; 4]; 4] = serde_json::from_value(doc["scanner_to_base"].clone()).unwrap();
            *sum += rotation_between_deg(&matrix(&m), &truth) / 10.0;
            if orientation == "auto" {
                assert_eq!(doc["orientation"]["used"], true, "{}", doc["orientation"]);
                sigma += doc["orientation"]["sigma_deg"].as_f64().unwrap() / 10.0;
            }
        }
    }
    println!(
        "rotation error {with:.5}° with the axes, {without:.5}° without; σ estimated {sigma:.4}°"
    );
    assert!(with <= 0.6 * without, "{with:.5}° against {without:.5}°");
    assert!((0.007..=0.014).contains(&sigma), "σ estimated {sigma:.4}°");
}

#[test]
fn the_flange_pose_from_one_scan_has_its_roll_and_normal() {
    // 8 simulated positions at 0.12 mm spacing (15 µm noise, tilt up to 20°), measured with the
    // flange's bolt-hole pattern: the roll about the normal from the holes, its 90° ambiguity
    // settled by the true x axis (as a session settles it by the robot's), against the truth:
    // the offset is one constant, the mean roll error at most 0.05°, the mean normal error at
    // most 0.01°.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let o = simulate(
        &out,
        &["--positions", "8", "--spacing", "0.12", "--seed", "3"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let settings = flangecal::flange::TcpSettings {
        flange: Some(flangecal::flange::FlangeSpec::from_designation("50").unwrap()),
        ..Default::default()
    };
    let m = flangecal::pipeline::measure_session(&out.join("session.toml"), &settings, &|_, _| {})
        .unwrap();
    let truth = truth(&out);
    let (mut poses, mut refs, mut normal_err) = (Vec::new(), Vec::new(), Vec::new());
    for (p, t) in m.positions.iter().zip(&truth.positions) {
        let tcp = p.tcp.as_ref().unwrap();
        let holes = tcp.bolt_holes.expect("bolt holes judged");
        poses.push(flangecal::flange::flange_pose(tcp, &holes));
        refs.push(vec3(&t.x_axis_scanner.unwrap()));
        normal_err.push(tcp.normal.angle(&vec3(&t.normal_scanner)).to_degrees());
    }
    let (offset, roll) = flangecal::flange::resolve_rolls(&mut poses, &refs);
    let mean = |v: &[f64]| v.iter().map(|x| x.abs()).sum::<f64>() / v.len() as f64;
    println!(
        "offset {offset:.3}°, roll error mean {:.4}° worst {:.4}°; normal error mean {:.4}° worst {:.4}°",
        mean(&roll),
        roll.iter().fold(0.0f64, |a, x| a.max(x.abs())),
        mean(&normal_err),
        normal_err.iter().fold(0.0f64, |a, x| a.max(*x))
    );
    assert!(mean(&roll) <= 0.05, "{roll:?}");
    assert!(mean(&normal_err) <= 0.01, "{normal_err:?}");
}
