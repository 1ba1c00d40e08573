//! The text of `flangecal demo`.

use super::join;
use crate::ring_check::RingCheck;
use crate::schema::Headline;
use std::path::Path;

/// The demo's headline figures `h` against the simulated truth of its `positions` (the
/// calibration judged over a `volume_mm` box), the calibration's RMSE (mm), its setting-ring
/// check and where its reports are (`out`).
pub fn demo_text(
    h: &Headline,
    positions: usize,
    volume_mm: [f64; 3],
    rmse_mm: f64,
    ring: &RingCheck,
    out: &Path,
) -> String {
    let [vx, vy, vz] = volume_mm;
    join(vec![
        format!(
            "TCP accuracy      mean {:.1} µm, worst {:.1} µm over {} positions (vs the simulated truth)",
            h.tcp_error_um[0],
            h.tcp_error_um[1],
            positions
        ),
        format!(
            "calibration       worst {:.4} mm over the {vx:.0} × {vy:.0} × {vz:.0} mm volume, rotation {:.5}°, RMSE {:.4} mm",
            h.calibration_worst_mm, h.calibration_rotation_deg, rmse_mm
        ),
        format!(
            "study             < 0.1 mm in 95 % of subsets from k = {}",
            h.recommended_k_0_1mm
                .map_or("(not reached)".into(), |k| k.to_string())
        ),
        format!(
            "setting ring      worst |Ø − {:.3}| = {} over {} positions: {}",
            ring.nominal_diameter_mm,
            h.ring_error_um
                .map_or("(no measurement)".into(), |e| format!("{e:.1} µm")),
            ring.positions.len(),
            if ring.pass { "PASS" } else { "FAIL" }
        ),
        format!(
            "reports           {}/report.html (and report.md, *.json, *.svg) in {:.1} s",
            out.display(),
            h.time_s
        ),
    ])
}
