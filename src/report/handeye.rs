//! The report section of `flangecal handeye`: every method's result and, with `--convergence`,
//! the held-out error against the number of samples.

use super::document::{Section, Table};
use super::svg::{Chart, Mark, Series};
use crate::geometry::rotation::rotation_vector;
use crate::schema::HandEyeDoc;
use nalgebra::Matrix3;

/// Translation (mm) and rotation vector (deg) of a 4 × 4 row-major transform.
pub fn pose_parts(m: &[[f64; 4]; 4]) -> ([f64; 3], [f64; 3]) {
    let r = Matrix3::from_fn(|i, j| m[i][j]);
    (
        [m[0][3], m[1][3], m[2][3]],
        rotation_vector(&r).map(f64::to_degrees),
    )
}

/// The section for the hand-eye document `doc`.
pub fn handeye_section(doc: &HandEyeDoc) -> Section {
    let key = if doc.setup == "eye-to-hand" {
        "sensor_to_base"
    } else {
        "sensor_to_flange"
    };
    let rows = doc
        .results
        .iter()
        .map(|r| {
            let (t, v) = r.sensor().map_or(("-".into(), "-".into()), |m| {
                let (t, rv) = pose_parts(m);
                (
                    format!("{:.3} {:.3} {:.3}", t[0], t[1], t[2]),
                    format!("{:.4} {:.4} {:.4}", rv[0], rv[1], rv[2]),
                )
            });
            let f = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.4}"));
            let used = r.residuals.iter().filter(|s| s.used).count();
            vec![
                r.method.clone(),
                t,
                v,
                f(r.rms_translation_mm),
                f(r.rms_rotation_deg),
                format!("{used} of {}", r.residuals.len()),
                r.error.clone().unwrap_or_default(),
            ]
        })
        .collect();
    let mut paragraphs = vec![format!(
        "{} samples, {}; the robot's relative rotations reach {:.1}°, their axes spread over {:.1}°.",
        doc.samples, doc.setup, doc.rotations.largest_motion_deg, doc.rotations.axes_spread_deg
    )];
    paragraphs.extend(doc.warnings.iter().map(|w| format!("Warning: {w}")));
    let mut charts = Vec::new();
    if let Some(first) = doc.convergence.first() {
        paragraphs.push(format!(
            "Convergence: over {} random orderings, {} samples held out validate; each method is solved on the first n of the others. The error is where a held-out sample puts the target against the solution.",
            first.orderings, first.validation
        ));
        charts.push((
            "convergence".to_string(),
            Chart {
                title: "Held-out error against the number of samples".into(),
                x_label: "samples solved on".into(),
                y_label: "mean held-out translation error (mm)".into(),
                series: doc
                    .convergence
                    .iter()
                    .map(|c| Series {
                        name: c.method.clone(),
                        points: c
                            .points
                            .iter()
                            .filter_map(|p| Some((p.n as f64, p.mean_mm?)))
                            .collect(),
                        error: Vec::new(),
                        mark: Mark::Line,
                    })
                    .collect(),
                ..Chart::default()
            },
        ));
    }
    Section {
        heading: "Hand-eye calibration".into(),
        paragraphs,
        tables: vec![Table {
            header: [
                "method",
                &format!("{key} translation (mm)"),
                "rotation vector (deg)",
                "RMS residual (mm)",
                "RMS residual (°)",
                "samples used",
                "error",
            ]
            .iter()
            .map(|s| s.to_string())
            .collect(),
            rows,
        }],
        charts,
        figures: Vec::new(),
    }
}
