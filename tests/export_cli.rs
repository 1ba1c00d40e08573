//! `flangecal export` end to end: a calibration.json with a hand-worked transform (the scanner
//! turned 30° about the base z axis at (500, -100, 900) mm) in each convention, --invert, and
//! a clear exit 2 for a file that is no calibration.

#[path = "support/cli.rs"]
mod cli;
use cli::flangecal;

fn calibration(dir: &std::path::Path) -> std::path::PathBuf {
    let (s, c) = 30f64.to_radians().sin_cos();
    let doc = serde_json::json!({
        "schema": "flangecal.calibration/1",
        "scanner_to_base": [[c, -s, 0.0, 500.0], [s, c, 0.0, -100.0], [0.0, 0.0, 1.0, 900.0], [0.0, 0.0, 0.0, 1.0]],
    });
    let path = dir.join("calibration.json");
    std::fs::write(&path, doc.to_string()).unwrap();
    path
}

#[test]
fn each_convention_of_a_hand_worked_transform() {
    let dir = tempfile::tempdir().unwrap();
    let cal = calibration(dir.path());
    let run = |format: &str, invert: bool| {
        let mut args = vec!["export", cal.to_str().unwrap(), "--format", format];
        if invert {
            args.push("--invert");
        }
        let out = flangecal(&args);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    assert!(run("kuka", false)
        .contains("{X 500.0000,Y -100.0000,Z 900.0000,A 30.00000,B 0.00000,C 0.00000}"));
    assert!(run("fanuc", false)
        .contains("X 500.0000 Y -100.0000 Z 900.0000 W 0.00000 P 0.00000 R 30.00000"));
    // Half-angle 15°: qw = cos 15° = 0.965925826, qz = sin 15° = 0.258819045.
    assert!(run("quaternion", false).contains(
        "500.000000 -100.000000 900.000000 0.965925826 0.000000000 0.000000000 0.258819045"
    ));
    assert!(run("ur", false)
        .contains("p[0.5000000, -0.1000000, 0.9000000, 0.000000000, 0.000000000, 0.523598776]"));
    // Inverse: R = Rz(−30°), t = −Rz(−30°)·(500, −100, 900) = −(500c − 100s, −500s − 100c, 900)
    // = (−383.0127, 336.6025, −900) with c = cos 30°, s = sin 30°.
    let inv = run("kuka", true);
    assert!(
        inv.contains("{X -383.0127,Y 336.6025,Z -900.0000,A -30.00000,B 0.00000,C 0.00000}"),
        "{inv}"
    );
    assert!(run("ros", true).contains("--frame-id scanner --child-frame-id base"));
}

#[test]
fn a_transform_that_is_not_rigid_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scaled.json");
    let doc = serde_json::json!({
        "schema": "flangecal.calibration/1",
        "scanner_to_base": [[1.001, 0.0, 0.0, 1.0], [0.0, 1.001, 0.0, 2.0], [0.0, 0.0, 1.001, 3.0], [0.0, 0.0, 0.0, 1.0]],
    });
    std::fs::write(&path, doc.to_string()).unwrap();
    let out = flangecal(&["export", path.to_str().unwrap(), "--format", "kuka"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("scaled.json") && err.contains("not a rigid transform"),
        "{err}"
    );
}

#[test]
fn a_file_that_is_no_calibration_exits_2_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    for (name, text, needle) in [
        (
            "other.json",
            r#"{"schema": "flangecal.study/1"}"#,
            "flangecal.study/1 document, not a flangecal.calibration/1",
        ),
        (
            "truth.json",
            r#"{"schema": "flangecal.truth/1", "scanner_to_base": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}"#,
            "flangecal.truth/1",
        ),
        (
            "bare.json",
            r#"{"scanner_to_base": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}"#,
            "without \"schema\"",
        ),
        (
            "newer.json",
            r#"{"schema": "flangecal.calibration/2"}"#,
            "newer flangecal",
        ),
        (
            "partial.json",
            r#"{"schema": "flangecal.calibration/1"}"#,
            "scanner_to_base",
        ),
        (
            "broken.json",
            r#"{"schema": "flangecal.calibration/1", "scanner_to_base": [[1,0,0,0],[0,1,0,0]"#,
            "line 1",
        ),
    ] {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        let out = flangecal(&["export", path.to_str().unwrap(), "--format", "abb"]);
        assert_eq!(out.status.code(), Some(2), "{name}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(name) && err.contains(needle), "{name}: {err}");
    }
}
