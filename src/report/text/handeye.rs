//! The text of `flangecal handeye`.

use super::{join, matrix_lines, triple};
use crate::report::handeye::pose_parts as parts;
use crate::schema::{HandEyeDoc, HandEyeResultDoc};

/// The hand-eye `doc`: the samples and their rotations, a summary line per method (translation,
/// rotation vector, RMS residuals, standard errors), each method's transforms, and every
/// sample's residual under each method (translation mm / rotation °, `x` where it was left out).
pub fn handeye_text(doc: &HandEyeDoc) -> String {
    let (sensor_key, target_key) = if doc.setup == "eye-to-hand" {
        ("sensor_to_base", "target_to_flange")
    } else {
        ("sensor_to_flange", "target_to_base")
    };
    let mut out = vec![
        format!(
            "{}: {} samples, {}; the robot's relative rotations reach {:.1}°, their axes spread over {:.1}°",
            doc.input.display(),
            doc.samples,
            doc.setup,
            doc.rotations.largest_motion_deg,
            doc.rotations.axes_spread_deg
        ),
        format!(
            "{:10}  {:>32}  {:>29}  {:>8} {:>7}  {:>8} {:>7}",
            "method",
            format!("{sensor_key} x y z (mm)"),
            "rotation vector (deg)",
            "rms mm",
            "rms °",
            "σ t mm",
            "σ r °"
        ),
    ];
    for r in &doc.results {
        let Some(m) = r.sensor() else {
            out.push(format!(
                "{:10}  no result: {}",
                r.method,
                r.error.as_deref().unwrap_or("")
            ));
            continue;
        };
        let (t, v) = parts(m);
        let norm = |v: Option<[f64; 3]>| {
            v.map_or("-".to_string(), |v| {
                format!("{:.4}", (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
            })
        };
        let u = r.uncertainty.as_ref();
        out.push(format!(
            "{:10}  {:>32}  {:>29}  {:>8.4} {:>7.4}  {:>8} {:>7}",
            r.method,
            triple(&t, " ", 3),
            triple(&v, " ", 4),
            r.rms_translation_mm.unwrap_or(f64::NAN),
            r.rms_rotation_deg.unwrap_or(f64::NAN),
            norm(u.and_then(|u| u.translation_mm)),
            norm(u.and_then(|u| u.rotation_deg)),
        ));
    }
    if let Some(note) = doc
        .results
        .iter()
        .find_map(|r| r.uncertainty.as_ref().and_then(|u| u.note.clone()))
    {
        out.push(format!("σ: {note}"));
    }
    for r in &doc.results {
        let Some(m) = r.sensor() else { continue };
        out.push(format!("{} {sensor_key} (4 × 4, mm):", r.method));
        out.extend(matrix_lines(m));
        if let Some(t) = r.target() {
            let how = if r.method == "shah" || r.method == "li" {
                "estimated with it"
            } else {
                "mean over the samples used"
            };
            let (tt, tv) = parts(t);
            out.push(format!(
                "  {target_key} ({how}): {} mm, rotation vector {} deg",
                triple(&tt, " ", 3),
                triple(&tv, " ", 4)
            ));
        }
    }
    let solved: Vec<&HandEyeResultDoc> = doc
        .results
        .iter()
        .filter(|r| r.sensor().is_some())
        .collect();
    if let Some(first) = solved.first() {
        out.push("residuals (translation mm / rotation °; x = left out):".into());
        let mut head = format!("  {:10}", "sample");
        for r in &solved {
            head += &format!(" {:>17}", r.method);
        }
        out.push(head);
        for (k, s) in first.residuals.iter().enumerate() {
            let mut line = format!("  {:10}", s.name);
            for r in &solved {
                let x = &r.residuals[k];
                let mark = if x.used { ' ' } else { 'x' };
                line += &format!(" {:>8.4}/{:<7.4}{mark}", x.translation_mm, x.rotation_deg);
            }
            out.push(line);
        }
    }
    out.extend(convergence_lines(doc));
    join(out)
}

/// The convergence table: per number of samples, each method's mean held-out translation error.
fn convergence_lines(doc: &HandEyeDoc) -> Vec<String> {
    let Some(first) = doc.convergence.first() else {
        return Vec::new();
    };
    let mut out = vec![format!(
        "convergence: mean held-out error (mm) over {} random orderings, {} samples held out each",
        first.orderings, first.validation
    )];
    let mut head = format!("  {:>4}", "n");
    for c in &doc.convergence {
        head += &format!(" {:>11}", c.method);
    }
    out.push(head);
    for (k, p) in first.points.iter().enumerate() {
        let mut line = format!("  {:>4}", p.n);
        for c in &doc.convergence {
            line += &match c.points[k].mean_mm {
                Some(v) => format!(" {v:>11.4}"),
                None => format!(" {:>11}", "-"),
            };
        }
        out.push(line);
    }
    out
}
