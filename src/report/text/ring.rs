//! The text of `flangecal ring`.

use super::join;
use crate::ring_check::{RingCheck, Wall};

/// Why the check `c` failed, in one line.
pub fn ring_verdict(c: &RingCheck) -> String {
    let mut why = Vec::new();
    if !c.failures.is_empty() {
        why.push(format!("{} cloud(s) gave no measurement", c.failures.len()));
    }
    let out: Vec<&str> = c
        .positions
        .iter()
        .filter(|p| p.diameter_error_mm.abs() > c.tolerance_mm)
        .map(|p| p.cloud.as_str())
        .collect();
    if !out.is_empty() {
        why.push(format!(
            "outside ±{:.4} mm: {}",
            c.tolerance_mm,
            out.join(", ")
        ));
    }
    for p in c.positions.iter().filter(|p| !p.quality.ok) {
        why.push(format!(
            "{}: quality gate failed ({})",
            p.cloud,
            p.quality.failed_names()
        ));
    }
    format!("ring check failed: {}", why.join("; "))
}

/// The check `c` as a table: one row per cloud (diameter mean ± std, its error against the
/// nominal in µm, the centre in the scanner frame, the wall cylinder's diameter), the failed
/// gates and clouds, scan-to-scan repeatability, the errors, the time and the result.
pub fn ring_text(c: &RingCheck) -> String {
    let mut out = vec![
        format!(
            "setting ring: nominal Ø {:.4} mm, tolerance ±{:.4} mm, method {}, {} repeats per cloud",
            c.nominal_diameter_mm, c.tolerance_mm, c.method, c.repeat
        ),
        format!(
            "{:<4} {:>20} {:>9} {:>22} {:>22} {:>22} {:>18}  cloud",
            "#",
            "diameter (mm)",
            "error µm",
            "centre x (mm)",
            "centre y (mm)",
            "centre z (mm)",
            "wall Ø (mm)"
        ),
    ];
    for (i, p) in c.positions.iter().enumerate() {
        let wall = match &p.wall {
            Some(Wall::Fitted(w)) => format!("{:.4} ± {:.4}", w.diameter_mm, w.diameter_std_mm),
            Some(Wall::NotSeen { .. }) => "not in view".into(),
            None => "-".into(),
        };
        let flag = if p.pass { "" } else { "  FAIL" };
        out.push(format!(
            "{:<4} {:>11.4} ± {:<6.4} {:>+9.1} {:>12.4} ± {:<7.4} {:>12.4} ± {:<7.4} {:>12.4} ± {:<7.4} {:>18}  {}{flag}",
            i + 1,
            p.diameter_mean_mm,
            p.diameter_std_mm,
            p.diameter_error_mm * 1000.0,
            p.center_mean_mm[0],
            p.center_std_mm[0],
            p.center_mean_mm[1],
            p.center_std_mm[1],
            p.center_mean_mm[2],
            p.center_std_mm[2],
            wall,
            p.cloud
        ));
        if !p.quality.ok {
            out.extend(
                p.quality
                    .reasons
                    .iter()
                    .map(|r| format!("     quality: {r}")),
            );
        }
    }
    out.extend(
        c.failures
            .iter()
            .map(|f| format!("     {}: no measurement: {}", f.cloud, f.reason)),
    );
    if let Some(s) = &c.scan_to_scan {
        out.push(format!(
            "scan to scan ({} scans): Ø {:.4} ± {:.4} mm; centre ± {:.4} {:.4} {:.4} mm",
            s.scans,
            s.diameter.mean,
            s.diameter.std,
            s.center[0].std,
            s.center[1].std,
            s.center[2].std
        ));
    }
    out.push(match (c.diameter_error_mm, c.mean_error_mm) {
        (Some(worst), Some(mean)) => format!(
            "error        worst |mean − nominal| {:.1} µm, mean {:+.1} µm",
            worst * 1000.0,
            mean * 1000.0
        ),
        _ => "error        no cloud gave a measurement".into(),
    });
    let time: f64 = c.positions.iter().map(|p| p.time_s).sum();
    out.push(format!(
        "time         {time:.1} s for {} repeats",
        c.repeat * c.positions.len()
    ));
    out.push(format!(
        "result       {}",
        if c.pass { "PASS" } else { "FAIL" }
    ));
    join(out)
}
