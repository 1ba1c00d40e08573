//! Calibration of the shipped simulated session against its truth: the truth lies within four
//! of the reported standard errors (the result and its stated uncertainty are both right), the
//! README's figures hold, a position whose robot TCP is 1 mm off is found and excluded, and too
//! few positions are refused. With 13 positions and 0.02 mm robot repeatability the figures are
//! at the statistical limit of the input noise (see README).

use flangecal::calib::CalibSettings;
use flangecal::flange::{FlangeSpec, TcpSettings};
use flangecal::pipeline::{measure_session, MeasuredSession};
use flangecal::schema::CalibrationDoc;
use flangecal::sim::compare::{matrix, rotation_error_deg, worst_over_volume};
use flangecal::sim::ScannerModel;
use nalgebra::Vector3;
use std::path::{Path, PathBuf};

fn session_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("clouds/flange_session")
}

#[derive(serde::Deserialize)]
struct TruthTransform {
    scanner_to_base: [[f64; 4]; 4],
}

fn truth() -> [[f64; 4]; 4] {
    let text = std::fs::read_to_string(session_dir().join("truth.json")).unwrap();
    serde_json::from_str::<TruthTransform>(&text)
        .unwrap()
        .scanner_to_base
}

fn tcp() -> TcpSettings {
    TcpSettings {
        flange: Some(FlangeSpec::from_designation("50").unwrap()),
        ..Default::default()
    }
}

fn measured(manifest: &Path) -> MeasuredSession {
    measure_session(manifest, &tcp(), &|_, _| {}).unwrap()
}

fn calibrated(m: &MeasuredSession, settings: &CalibSettings) -> CalibrationDoc {
    let cal = m.calibrate(settings).unwrap();
    m.document(&cal, settings)
}

/// Worst error over the simulated scanner's measuring volume (mm) and rotation error (deg).
fn against_truth(doc: &CalibrationDoc) -> (f64, f64) {
    let scanner = ScannerModel::default();
    (
        worst_over_volume(
            &doc.scanner_to_base,
            &truth(),
            scanner.volume_mm,
            scanner.working_distance_mm,
        ),
        rotation_error_deg(&doc.scanner_to_base, &truth()),
    )
}

#[test]
fn shipped_session_calibrates_to_its_truth() {
    let m = measured(&session_dir().join("session.toml"));
    let cal = calibrated(&m, &CalibSettings::default());
    let (dist, angle) = against_truth(&cal);
    println!("calibration vs truth: worst over the measuring volume {dist:.4} mm, rotation {angle:.5}°, rmse {:.4} mm", cal.rmse_mm);
    assert!(
        cal.positions.iter().all(|p| p.used),
        "{:?}",
        cal.positions.iter().filter(|p| !p.used).collect::<Vec<_>>()
    );
    let u = &cal.uncertainty;
    assert!(u.resamples > 400);
    // The truth within 4 standard errors, for the point at the positions' centre and the rotation.
    let c = Vector3::from(u.point_scanner).push(1.0);
    let err = (matrix(&cal.scanner_to_base) * c - matrix(&truth()) * c).xyz();
    let point_mm = u.point_mm.unwrap();
    for k in 0..3 {
        assert!(
            err[k].abs() <= 4.0 * point_mm[k],
            "axis {k}: {:.4} mm vs σ {:.4}",
            err[k],
            point_mm[k]
        );
    }
    let sigma_rot = Vector3::from(u.rotation_deg.unwrap()).norm();
    assert!(angle <= 4.0 * sigma_rot, "{angle:.5}° vs σ {sigma_rot:.5}°");
    // The README's figures for this session: 0.026 mm, 0.0039° and an RMS residual of 0.033 mm
    // (the session is fixed; the bounds leave room only for the seeds of the MSAC plane search).
    assert!(dist <= 0.028, "{dist:.4} mm over the volume");
    assert!(angle <= 0.0045, "{angle:.5}°");
    assert!(cal.rmse_mm <= 0.036, "rmse {:.4} mm", cal.rmse_mm);
    // The same inputs and seed give the same result on 1 thread and many.
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| {
            calibrated(
                &measured(&session_dir().join("session.toml")),
                &CalibSettings::default(),
            )
        });
    assert_eq!(one, cal);
}

fn copy_session(edit: impl FnOnce(&mut flangecal::io::Session)) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    for e in std::fs::read_dir(session_dir()).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, dir.path().join(p.file_name().unwrap())).unwrap();
    }
    let manifest = dir.path().join("session.toml");
    let mut s = flangecal::io::Session::read(&manifest).unwrap();
    edit(&mut s);
    s.write_toml(&manifest).unwrap();
    (dir, manifest)
}

#[test]
fn a_mistyped_robot_tcp_is_found_and_excluded() {
    let (_dir, manifest) = copy_session(|s| s.positions[4].robot_tcp[0] += 1.0);
    let m = measured(&manifest);
    let cal = calibrated(&m, &CalibSettings::default());
    let excluded: Vec<&str> = cal
        .positions
        .iter()
        .filter(|p| !p.used)
        .map(|p| p.name.as_str())
        .collect();
    assert_eq!(excluded, ["p05"]);
    assert!(cal.positions[4]
        .reason
        .as_deref()
        .unwrap()
        .contains("exceeds"));
    let (with_exclusion, _) = against_truth(&cal);
    // Without robust mode the bad position makes the fit inconsistent with the repeatability:
    // refused, unless accepted explicitly, and then it pulls the transform off.
    let plain = CalibSettings {
        robust: false,
        ..CalibSettings::default()
    };
    let e = m.calibrate(&plain).unwrap_err();
    assert!(
        e.is_measurement_failure() && e.to_string().contains("repeatability"),
        "{e}"
    );
    let accepted = calibrated(
        &m,
        &CalibSettings {
            accept_inconsistent: true,
            ..plain
        },
    );
    assert!(accepted.warnings.iter().any(|w| w.contains("inconsistent")));
    let (off, _) = against_truth(&accepted);
    println!("1 mm typo: {with_exclusion:.4} mm over the volume with it excluded, {off:.4} mm without robust mode");
    assert!(
        off > 2.0 * with_exclusion,
        "{off:.4} vs {with_exclusion:.4} mm"
    );
}

#[test]
fn too_few_positions_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    for n in ["p01.laz", "p02.laz", "p03.laz"] {
        std::fs::copy(session_dir().join(n), dir.path().join(n)).unwrap();
    }
    let mut s = flangecal::io::Session::read(&session_dir().join("session.toml")).unwrap();
    s.positions.truncate(3);
    let manifest = dir.path().join("session.toml");
    s.write_toml(&manifest).unwrap();
    let err = measured(&manifest)
        .calibrate(&CalibSettings::default())
        .unwrap_err();
    assert!(!err.is_measurement_failure());
    assert!(err.to_string().contains("at least 4"), "{err}");
}
