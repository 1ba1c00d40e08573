//! The text of `flangecal calibrate`.

use super::{join, matrix_lines, triple};
use crate::schema::CalibrationDoc;

/// The calibration `doc`: scanner_to_base (mm), the scale when it was estimated (`scale`), the
/// RMSE, the standard errors, the spread of the positions and every position's residual (robot
/// base frame, mm) or why it was left out.
pub fn calibration_text(doc: &CalibrationDoc, scale: bool) -> String {
    let or_none =
        |v: &Option<[f64; 3]>, d| v.map_or("not estimated".into(), |v| triple(&v, " ", d));
    let mut out = vec!["scanner_to_base (4 × 4, mm):".to_string()];
    out.extend(matrix_lines(&doc.scanner_to_base));
    if scale {
        out.push(format!(
            "scale        {:.9} ({:+.1} ppm)",
            doc.scale, doc.scale_ppm
        ));
    }
    let used = doc.positions.iter().filter(|p| p.used).count();
    out.push(format!(
        "rmse         {:.4} mm over {used} of {} positions",
        doc.rmse_mm,
        doc.positions.len()
    ));
    let u = &doc.uncertainty;
    out.push(format!(
        "std error    translation {} mm; rotation {}°",
        or_none(&u.translation_mm, 4),
        or_none(&u.rotation_deg, 5)
    ));
    out.push(format!(
        "             a point at the positions' centre: {} mm ({} resamples)",
        or_none(&u.point_mm, 4),
        u.resamples
    ));
    if let Some(note) = &u.note {
        out.push(format!("             {note}"));
    }
    out.push(format!(
        "spread       {} mm (singular values of the TCPs used)",
        triple(&doc.spread_mm, " ", 1)
    ));
    if let Some(o) = &doc.orientation {
        out.push(format!(
            "orientation  {}: the faces' normals mapped into the base frame and the robot's z axes differ by {:.4}° RMS, {:.4}° at most (σ {:.4}°{})",
            if o.used { "fitted with the points" } else { "not fitted" },
            o.normal_rms_deg,
            o.normal_max_deg,
            o.sigma_deg,
            if o.sigma_estimated { ", estimated from them" } else { ", given" }
        ));
    }
    out.extend(models_lines(doc));
    out.extend(pose_based_lines(doc));
    for p in &doc.positions {
        let res = p
            .residual_mm
            .map(|r| format!("{:+.4} {:+.4} {:+.4} mm", r[0], r[1], r[2]))
            .unwrap_or_else(|| "-".into());
        let why = p
            .reason
            .as_deref()
            .map(|r| format!("  EXCLUDED: {r}"))
            .unwrap_or_default();
        out.push(format!("  {:6} residual {res}{why}", p.name));
    }
    join(out)
}

/// The model used and every model's cross-validated errors (the chosen one marked `*`).
fn models_lines(doc: &CalibrationDoc) -> Vec<String> {
    let mut out = vec![format!(
        "model        {} (residuals below are under it)",
        doc.model.name()
    )];
    if doc.models.is_empty() {
        return out;
    }
    out.push(format!(
        "  {:<11} {:>10} {:>10} {:>10} {:>10}   cross-validated over the positions used (mm)",
        "model", "parameters", "mean", "RMS", "max"
    ));
    out.extend(doc.models.iter().map(|m| {
        format!(
            "{} {:<11} {:>10} {:>10.4} {:>10.4} {:>10.4}",
            if m.name == doc.model { "*" } else { " " },
            m.name.name(),
            m.parameters,
            m.cv_mean_mm,
            m.cv_rms_mm,
            m.cv_max_mm
        )
    }));
    out
}

/// The pose-based solvers beside the point fit, when `calibrate --solver` ran them.
fn pose_based_lines(doc: &CalibrationDoc) -> Vec<String> {
    let (Some(p), Some(table)) = (
        &doc.pose_based,
        crate::report::sections::pose_based_table(doc),
    ) else {
        return Vec::new();
    };
    let mut out = vec![format!(
        "pose-based   {} positions with full poses; the robot's relative rotations reach {:.1}°, their axes spread over {:.1}°; bolt-hole roll {:.2}° from the robot's x axis (mod 360°/n), scatter {:.3}° RMS",
        p.samples,
        p.rotations.largest_motion_deg,
        p.rotations.axes_spread_deg,
        p.roll_offset_deg,
        p.roll_scatter_rms_deg
    )];
    let header = [
        "method",
        "held-out mm",
        "rotation Δ°",
        "centroid Δmm",
        "σ r °",
        "agrees",
    ];
    for row in std::iter::once(header.map(String::from).to_vec()).chain(table.rows) {
        let cells: Vec<String> = row
            .iter()
            .enumerate()
            .map(|(k, c)| {
                if k == 0 {
                    format!("{c:14}")
                } else {
                    format!("{c:>12}")
                }
            })
            .collect();
        out.push(format!("  {}", cells.join(" ")));
    }
    out.extend(p.warnings.iter().map(|w| format!("  warning: {w}")));
    out
}
