//! The text of `flangecal study`.

use super::join;
use crate::calib::{threshold_key, Study};

/// The study: one row per subset size (subsets, `*` when sampled, mean, p50, p95 and max of the
/// error norm in mm, the share below each of `thresholds_mm`), the smallest k for each threshold,
/// and the best and worst subsets.
pub fn study_text(study: &Study, positions: usize, thresholds_mm: &[f64]) -> String {
    let mut out = vec![format!(
        "{positions} positions, each subset calibrated with the {} model; error = norm of the mean held-out residual (mm)",
        study.model.name()
    )];
    let head: Vec<String> = thresholds_mm.iter().map(|t| format!("<{t}")).collect();
    out.push(format!(
        "{:>3} {:>9} {:>8} {:>8} {:>8} {:>8}  {}",
        "k",
        "subsets",
        "mean",
        "p50",
        "p95",
        "max",
        head.join("  ")
    ));
    for s in &study.by_k {
        let frac: Vec<String> = thresholds_mm
            .iter()
            .map(|t| {
                let p = s
                    .p_below
                    .get(&threshold_key(*t))
                    .copied()
                    .unwrap_or(f64::NAN);
                format!("{:>5.1}%", 100.0 * p)
            })
            .collect();
        let mark = if s.sampled { "*" } else { " " };
        out.push(format!(
            "{:>3} {:>8}{mark} {:>8.4} {:>8.4} {:>8.4} {:>8.4}  {}",
            s.k,
            s.subsets,
            s.mean_norm_mm,
            s.p50_norm_mm,
            s.p95_norm_mm,
            s.max_norm_mm,
            frac.join(" ")
        ));
    }
    for (t, k) in &study.recommended_k {
        out.push(match k {
            Some(k) => format!("below {t} mm in 95 % of subsets from k = {k}"),
            None => format!("below {t} mm in 95 % of subsets: not reached by any k studied"),
        });
    }
    out.push(format!(
        "best subset  {} ({:.4} mm)",
        study.best_subset.0.join(" "),
        study.best_subset.1
    ));
    out.push(format!(
        "worst subset {} ({:.4} mm)",
        study.worst_subset.0.join(" "),
        study.worst_subset.1
    ));
    join(out)
}
