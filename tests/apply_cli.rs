//! Models in calibration.json and `flangecal apply`: a poly2 calibration of the shipped session
//! written as JSON reads back to the same mapping (to 1e-9 mm); `apply` maps a CSV of
//! scanner-frame points with it exactly so, warns for points outside the box the model was
//! fitted in, and maps a hand-written rigid calibration as its matrix says; `export` of a
//! non-rigid calibration says it writes the rigid part; an unknown model is exit 2.

use flangecal::calib::{CalibSettings, ModelChoice, ModelKind};
use flangecal::flange::TcpSettings;
use flangecal::pipeline::measure_session;
use nalgebra::Point3;
use std::path::Path;

#[path = "support/cli.rs"]
mod cli;
use cli::flangecal;

fn session() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("clouds/flange_session/session.toml")
}

/// Points inside the shipped session's box, and one a metre away.
const POINTS: [[f64; 3]; 3] = [
    [10.0, -5.0, 760.0],
    [-40.0, 30.0, 740.0],
    [1000.0, 0.0, 760.0],
];

fn read_csv(path: &Path) -> Vec<Point3<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| {
            l.chars()
                .next()
                .is_some_and(|c| c == '-' || c.is_ascii_digit())
        })
        .map(|l| {
            let v: Vec<f64> = l
                .split([',', ' '])
                .filter(|t| !t.is_empty())
                .map(|t| t.parse().unwrap())
                .collect();
            Point3::new(v[0], v[1], v[2])
        })
        .collect()
}

#[test]
fn a_poly2_calibration_reads_back_and_apply_maps_points_with_it() {
    let measured = measure_session(&session(), &TcpSettings::default(), &|_, _| {}).unwrap();
    let settings = CalibSettings {
        model: ModelChoice::Fixed(ModelKind::Poly2),
        ..CalibSettings::default()
    };
    let cal = measured.calibrate(&settings).unwrap();
    let doc = measured.document(&cal, &settings);
    let text = flangecal::schema::to_json(&doc);
    let back: flangecal::schema::CalibrationDoc =
        flangecal::schema::parse(Path::new("calibration.json"), &text).unwrap();
    assert_eq!(back.model, ModelKind::Poly2);
    let m = back.mapping.clone().expect("the model is in the document");
    assert_eq!(
        m.linear, back.scanner_to_base,
        "poly2 builds on the calibration's rigid fit"
    );
    for p in POINTS {
        let p = Point3::from(p);
        assert!((m.apply(&p) - cal.mapping.apply(&p)).norm() < 1e-9);
    }
    assert_eq!(back.models.len(), 5, "13 positions: every model scored");

    let dir = tempfile::tempdir().unwrap();
    let cal_path = dir.path().join("calibration.json");
    std::fs::write(&cal_path, &text).unwrap();
    let input = dir.path().join("points.csv");
    let rows: Vec<String> = POINTS
        .iter()
        .map(|p| format!("{},{},{}", p[0], p[1], p[2]))
        .collect();
    std::fs::write(&input, format!("x,y,z\n{}\n", rows.join("\n"))).unwrap();
    let output = dir.path().join("base.csv");
    let args = [
        "apply",
        cal_path.to_str().unwrap(),
        input.to_str().unwrap(),
        output.to_str().unwrap(),
    ];
    let out = flangecal(&args);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("1 of 3 points lie outside"), "{stderr}");
    let mapped = read_csv(&output);
    assert_eq!(mapped.len(), 3);
    for (q, p) in mapped.iter().zip(POINTS) {
        // The CSV writer keeps 0.1 µm.
        assert!(
            (q - m.apply(&Point3::from(p))).norm() < 1e-4,
            "{q} vs {}",
            m.apply(&Point3::from(p))
        );
    }
    assert_eq!(
        flangecal(&args).status.code(),
        Some(2),
        "no silent overwrite"
    );
    // export writes the rigid part of it, and says so.
    let exported = flangecal(&["export", cal_path.to_str().unwrap(), "--format", "matrix"]);
    assert_eq!(exported.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&exported.stderr).contains("rigid part only"));
}

#[test]
fn apply_maps_a_hand_written_rigid_calibration_and_unknown_models_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let cal = dir.path().join("calibration.json");
    std::fs::write(
        &cal,
        r#"{"schema": "flangecal.calibration/1", "scanner_to_base": [[0, -1, 0, 500], [1, 0, 0, -100], [0, 0, 1, 900], [0, 0, 0, 1]]}"#,
    )
    .unwrap();
    let input = dir.path().join("p.xyz");
    std::fs::write(&input, "1 2 3\n").unwrap();
    let output = dir.path().join("q.xyz");
    let out = flangecal(&[
        "apply",
        cal.to_str().unwrap(),
        input.to_str().unwrap(),
        output.to_str().unwrap(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        !String::from_utf8_lossy(&out.stderr).contains("outside"),
        "no box: no warning"
    );
    let q = read_csv(&output);
    assert!(
        (q[0] - Point3::new(498.0, -99.0, 903.0)).norm() < 1e-6,
        "{}",
        q[0]
    );
    // Five of the shipped positions: too few for poly2, which says how many it needs (exit 2).
    let mut five = flangecal::io::Session::read(&session()).unwrap();
    five.positions.truncate(5);
    for p in &mut five.positions {
        p.cloud = session().parent().unwrap().join(&p.cloud);
    }
    let manifest = dir.path().join("five.toml");
    std::fs::write(&manifest, toml::to_string(&five).unwrap()).unwrap();
    let out = flangecal(&["calibrate", manifest.to_str().unwrap(), "--model", "poly2"]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("needs at least 12 positions, 5 are usable")
    );
    let bad = flangecal(&[
        "calibrate",
        session().to_str().unwrap(),
        "--model",
        "spline9",
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr)
        .contains("expected rigid, similarity, affine, poly2, bspline or auto"));
}
