//! The text of `flangecal tcp`.

use super::{join, triple};
use crate::flange::tcp::Timings;
use crate::flange::TcpEstimate;
use std::path::Path;

/// The TCP measurement `t` of the cloud `file`, with the stage `timings`: method and why, the
/// TCP (scanner frame, mm) and its standard error, normal, diameter, edge, scan and face
/// figures, the thresholds derived from the scan, the evidence, bolt holes, every candidate
/// plane's verdict and the gate's verdict with each failed check.
pub fn tcp_text(file: &Path, t: &TcpEstimate, timings: &Timings) -> String {
    let v3 = |v: &nalgebra::Vector3<f64>, d| triple(&[v[0], v[1], v[2]], ", ", d);
    let mut out = vec![
        format!("file         {}", file.display()),
        format!(
            "method       {} (edge: {}, {})",
            t.method.name(),
            t.edge.name,
            t.edge.reason
        ),
        format!("TCP          {} mm (scanner frame)", v3(&t.center.coords, 4)),
        format!("  std error  {} mm", v3(&t.center_std_mm, 4)),
        format!("normal       {} (towards the scanner)", v3(&t.normal, 6)),
        format!(
            "diameter     {:.4} mm (radius {:.4} ± {:.4})",
            t.diameter_mm, t.radius_mm, t.radius_std_mm
        ),
        format!(
            "edge         {} points, coverage {:.0}°, fit RMS {:.4} mm",
            t.ring_points, t.coverage_deg, t.fit_rms_mm
        ),
        format!(
            "scan         spacing {:.3} mm, noise σ {:.4} mm (from its dominant plane of {} points){}",
            t.scan.spacing_mm,
            t.scan.noise_mm,
            t.scan.plane_points,
            t.scan
                .quantisation_mm
                .map_or(String::new(), |q| format!(", coordinates rounded to {q:.4} mm"))
        ),
        format!(
            "face         {} of {} points, plane RMS {:.4} mm, flatness {:.4} mm, spacing {:.3} mm",
            t.face_points, t.points_in, t.plane_rms_mm, t.flatness_mm, t.spacing_mm
        ),
    ];
    if let Some(s) = &t.smoothing {
        out.push(format!(
            "smoothing    noise correlation {:.2} (± {:.2}){}, near side's ramp in {:.0} % of its arc{}",
            s.noise_correlation,
            s.noise_correlation_std,
            s.smoothing_mm
                .map_or(String::new(), |w| format!(", as a smoothing over {w:.4} mm")),
            100.0 * s.near_cover,
            if s.in_std {
                ": the smoothing's width is in the standard errors"
            } else {
                ""
            }
        ));
    }
    if let Some(r) = &t.rim_profile {
        out.push(match (r.depth_mm, r.rms_mm) {
            (Some([top, bottom]), Some(rms)) => format!(
                "rim profile  {}: {} points {:.3}–{:.3} mm below the face, RMS {:.4} mm; {}",
                if r.used { "used" } else { "not used" },
                r.points,
                top,
                bottom,
                rms,
                r.reason
            ),
            _ => format!("rim profile  not used: {}", r.reason),
        });
    }
    let th = &t.thresholds;
    out.push(format!(
        "thresholds   plane {:.4} mm, face band {:.4} mm, edge points ≥ {}, fit RMS ≤ {:.4} mm, coverage ≥ {:.0}° in {:.1}° bins, flatness ≤ {:.4} mm",
        th.plane_mm,
        th.face_band_mm,
        th.gate.min_ring_points,
        th.gate.max_fit_rms_mm,
        th.gate.min_coverage_deg,
        th.gate.coverage_bin_deg,
        th.gate.max_flatness_mm
    ));
    if let Some(e) = &t.evidence {
        let m = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.3}"));
        out.push(format!(
            "evidence     lattice misfit {} (rays) / {} (orthogonal) spacing, viewpoint {:?}, {} points seen through the hole",
            m(e.lattice_ray),
            m(e.lattice_orthogonal),
            e.viewpoint,
            e.seen_through
        ));
    }
    if let Some(b) = &t.bolt_holes {
        out.push(format!(
            "bolt holes   {} of {} found ({} with face around them, {} fitted), flange x axis {}{} (or turned by a multiple of {:.0}°)",
            b.found,
            b.expected,
            b.judged,
            b.fitted,
            v3(&b.x_axis, 4),
            b.roll_std_deg.map_or(String::new(), |s| format!(" ± {s:.3}°")),
            360.0 / b.expected as f64
        ));
    }
    for (k, p) in t.planes.iter().enumerate() {
        out.push(format!(
            "plane {}      {} points, {:.1}° from facing the scanner: {}",
            k + 1,
            p.points,
            p.view_angle_deg,
            p.verdict
        ));
    }
    out.push(format!(
        "time         {:.3} s clean, {:.3} s face, {:.3} s edge",
        timings.clean_s, timings.face_s, timings.edge_s
    ));
    if t.quality.ok {
        out.push("quality      ok".into());
    } else {
        out.extend(
            t.quality
                .reasons
                .iter()
                .map(|r| format!("quality      FAILED: {r}")),
        );
    }
    join(out)
}
