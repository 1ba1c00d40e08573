//! The picture of one TCP measurement (`tcp --plot`, and each position of a report): the face
//! points in the face plane, coloured by their distance to it, the edge samples, the fitted and
//! the nominal circle, the coverage gaps as arcs, the centre with its standard-error ellipse
//! magnified, and the gate's verdict as a caption. Plane coordinates about the fitted centre, in
//! the basis of the face normal ([`crate::geometry::Plane::basis`]), equal axes, ticks in mm.
//! What is drawn is decimated — the face as square cells, each coloured by the mean distance of
//! its points, `cells_across` of them across the picture — what was measured is not.

use super::svg::{escape, label, ticks};
use crate::flange::edge::coverage_gaps;
use crate::flange::TcpEstimate;
use crate::geometry::Plane;
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// Cells across the picture of `tcp --plot` (each about 0.5 mm on an ISO 9409-1-50 face).
pub const PLOT_CELLS: usize = 200;
/// Cells across a report's picture of one position (each about 1 mm), so that 27 of them stay
/// under a few megabytes.
pub const REPORT_CELLS: usize = 90;

/// Colour steps of the distance scale on each side of zero.
const STEPS: i32 = 10;

const SIZE: f64 = 600.0;
const MARGIN: f64 = 56.0;
const CAPTION: f64 = 150.0;

/// A diverging colour for `t` in [−1, 1]: blue below the plane, white on it, red above.
fn diverging(t: f64) -> String {
    let t = t.clamp(-1.0, 1.0);
    let (r, g, b) = if t < 0.0 {
        (1.0 + t, 1.0 + 0.6 * t, 1.0)
    } else {
        (1.0, 1.0 - 0.6 * t, 1.0 - t)
    };
    format!(
        "#{:02x}{:02x}{:02x}",
        (r * 255.0).round() as u8,
        (g * 255.0).round() as u8,
        (b * 255.0).round() as u8
    )
}

/// `text` broken at spaces into lines of at most `width` characters (a longer word stays whole).
fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = vec![String::new()];
    for word in text.split(' ') {
        let last = lines.last_mut().expect("one line at least");
        if !last.is_empty() && last.chars().count() + 1 + word.chars().count() > width {
            lines.push(word.to_string());
        } else {
            if !last.is_empty() {
                last.push(' ');
            }
            last.push_str(word);
        }
    }
    lines
}

/// The points `(x, y, z)` (plane coordinates, mm) in square cells of `cell_mm` from
/// `(−half, −half)`: per cell, the sum of z and the count.
fn binned(
    points: &[(f64, f64, f64)],
    half: f64,
    cell_mm: f64,
) -> BTreeMap<(i64, i64), (f64, usize)> {
    let mut cells: BTreeMap<(i64, i64), (f64, usize)> = BTreeMap::new();
    for (x, y, z) in points {
        let key = (
            ((x + half) / cell_mm).floor() as i64,
            ((y + half) / cell_mm).floor() as i64,
        );
        let c = cells.entry(key).or_insert((0.0, 0));
        *c = (c.0 + z, c.1 + 1);
    }
    cells
}

/// A picture the size of [`face_plot_svg`]'s saying that `file` gave no measurement, and `why`.
pub fn no_measurement_svg(file: &str, why: &str) -> String {
    let mut s = format!(
        r##"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {SIZE} {h}" font-family="sans-serif" font-size="12"><rect width="{SIZE}" height="{h}" fill="white"/><rect x="{MARGIN}" y="{MARGIN}" width="{w}" height="{w}" fill="#eeeeee" stroke="#999"/><text x="{MARGIN}" y="46">{}</text><text x="{c}" y="{c}" text-anchor="middle" font-size="20">no measurement</text>"##,
        escape(file),
        h = SIZE + CAPTION,
        w = SIZE - 2.0 * MARGIN,
        c = SIZE / 2.0
    );
    caption(&mut s, &[why.to_string()]);
    s
}

/// Writes `lines`, wrapped, under the plot and closes the SVG.
fn caption(s: &mut String, lines: &[String]) {
    // 84 characters of 12 px text fit the width in the widest common sans-serif (DejaVu Sans).
    let lines: Vec<String> = lines.iter().flat_map(|l| wrap(l, 84)).collect();
    for (i, line) in lines.iter().enumerate() {
        let _ = write!(
            s,
            r#"<text x="12" y="{:.1}">{}</text>"#,
            SIZE + 10.0 + 16.0 * i as f64,
            escape(line)
        );
    }
    s.push_str("</svg>\n");
}

/// The gaps of the measurement's coverage (deg, as [`coverage_gaps`]) with its own bins.
pub fn gaps_deg(t: &TcpEstimate) -> Vec<(f64, f64)> {
    match t.debug.circle {
        Some(c) => coverage_gaps(&t.debug.ring, &c, t.thresholds.gate.coverage_bin_deg),
        None => Vec::new(),
    }
}

/// The picture as a standalone SVG document; `file` names the cloud in the caption,
/// `nominal_radius_mm` draws the nominal circle when the flange is known, and the face is
/// drawn as `cells_across` cells across (e.g. [`PLOT_CELLS`]).
pub fn face_plot_svg(
    t: &TcpEstimate,
    file: &str,
    nominal_radius_mm: Option<f64>,
    cells_across: usize,
) -> String {
    let c = t.center;
    let (e1, e2) = Plane::through(&c, &t.normal).basis();
    let to2 = |p: &nalgebra::Point3<f64>| {
        let d = p - c;
        (d.dot(&e1), d.dot(&e2), d.dot(&t.normal))
    };
    // Extent: the face points, or twice the circle when there are none.
    let face: Vec<(f64, f64, f64)> = t.debug.face.iter().map(to2).collect();
    let half = face
        .iter()
        .map(|(x, y, _)| x.abs().max(y.abs()))
        .fold(1.2 * t.radius_mm, f64::max)
        * 1.05;
    let scale = (SIZE - 2.0 * MARGIN) / (2.0 * half);
    let px = |x: f64| MARGIN + (x + half) * scale;
    let py = |y: f64| MARGIN + (half - y) * scale;
    let band = t.thresholds.face_band_mm.max(1e-6);
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {SIZE} {h}" font-family="sans-serif" font-size="12"><rect width="{SIZE}" height="{h}" fill="white"/>"#,
        h = SIZE + CAPTION
    );
    let _ = write!(
        s,
        r##"<rect x="{MARGIN}" y="{MARGIN}" width="{w}" height="{w}" fill="#eeeeee" stroke="#999"/>"##,
        w = SIZE - 2.0 * MARGIN
    );
    // Face points: the mean distance to the plane (± the face band) of each cell's points, one
    // path of square dots per colour step; the other planes' points in grey beneath.
    let cells_across = cells_across.max(1);
    let cell_mm = 2.0 * half / cells_across as f64;
    let cells = binned(&face, half, cell_mm);
    let others: Vec<(f64, f64, f64)> = t.debug.others.iter().map(to2).collect();
    let dot = |(i, j): (i64, i64)| {
        let at = |k: i64| (k as f64 + 0.5) * cell_mm - half;
        format!("M{:.1} {:.1}h0", px(at(i)), py(at(j)))
    };
    let _ = write!(
        s,
        r##"<g stroke-linecap="square" stroke-width="{:.2}"><path class="others" stroke="#b0b0b0" d="{}"/></g>"##,
        cell_mm * scale + 0.3,
        binned(&others, half, cell_mm)
            .keys()
            .filter(|(i, j)| (0..cells_across as i64).contains(i)
                && (0..cells_across as i64).contains(j))
            .map(|&k| dot(k))
            .collect::<String>()
    );
    let mut by_colour: BTreeMap<i32, String> = BTreeMap::new();
    for (&key, (sum, n)) in &cells {
        let step = ((sum / *n as f64 / band).clamp(-1.0, 1.0) * STEPS as f64).round() as i32;
        by_colour.entry(step).or_default().push_str(&dot(key));
    }
    let _ = write!(
        s,
        r#"<g class="face" stroke-linecap="square" stroke-width="{:.2}">"#,
        cell_mm * scale + 0.3
    );
    for (step, d) in &by_colour {
        let _ = write!(
            s,
            r#"<path stroke="{}" d="{d}"/>"#,
            diverging(*step as f64 / STEPS as f64)
        );
    }
    s.push_str("</g>");
    // Edge samples.
    let mut d = String::new();
    for p in &t.debug.ring {
        let (x, y, _) = to2(p);
        let _ = write!(d, "M{:.1} {:.1}h0", px(x), py(y));
    }
    let _ = write!(
        s,
        r#"<path class="edge" stroke="black" stroke-width="2" stroke-linecap="round" d="{d}"/>"#
    );
    // The fitted and the nominal circle.
    let _ = write!(
        s,
        r##"<circle class="fitted" cx="{:.1}" cy="{:.1}" r="{:.1}" fill="none" stroke="#2ca02c" stroke-width="1.5"/>"##,
        px(0.0),
        py(0.0),
        t.radius_mm * scale
    );
    if let Some(r) = nominal_radius_mm {
        let _ = write!(
            s,
            r##"<circle class="nominal" cx="{:.1}" cy="{:.1}" r="{:.1}" fill="none" stroke="#555" stroke-dasharray="6 4"/>"##,
            px(0.0),
            py(0.0),
            r * scale
        );
    }
    // Coverage gaps: arcs just outside the fitted circle.
    let arc_r = t.radius_mm * 1.08;
    for (a, b) in gaps_deg(t) {
        let (a, b) = (a.to_radians(), b.to_radians());
        let large = u8::from(b - a > std::f64::consts::PI);
        let _ = write!(
            s,
            r##"<path class="gap" d="M {:.1} {:.1} A {r:.1} {r:.1} 0 {large} 0 {:.1} {:.1}" fill="none" stroke="#d62728" stroke-width="4"/>"##,
            px(arc_r * a.cos()),
            py(arc_r * a.sin()),
            px(arc_r * b.cos()),
            py(arc_r * b.sin()),
            r = arc_r * scale
        );
    }
    // The centre and its standard-error ellipse, magnified to about 4 % of the plot.
    let sd = |e: &nalgebra::Vector3<f64>| {
        (0..3)
            .map(|k| (e[k] * t.center_std_mm[k]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let (sx, sy) = (sd(&e1), sd(&e2));
    let sigma = sx.max(sy);
    let magnify = if sigma > 0.0 && sigma.is_finite() {
        10f64
            .powf((0.04 * 2.0 * half / sigma).log10().floor())
            .max(1.0)
    } else {
        1.0
    };
    let _ = write!(
        s,
        r##"<ellipse class="centre" cx="{:.1}" cy="{:.1}" rx="{:.1}" ry="{:.1}" fill="none" stroke="#1f77b4" stroke-width="1.5"/><path d="M {:.1} {:.1} h 12 M {:.1} {:.1} v 12" stroke="#1f77b4"/>"##,
        px(0.0),
        py(0.0),
        (sx * magnify * scale).max(1.0),
        (sy * magnify * scale).max(1.0),
        px(0.0) - 6.0,
        py(0.0),
        px(0.0),
        py(0.0) - 6.0
    );
    // Axes: round ticks in mm about the centre.
    for v in ticks(-half, half) {
        let _ = write!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{l}</text><text x="{:.1}" y="{:.1}" text-anchor="end">{l}</text>"#,
            px(v),
            SIZE - MARGIN + 16.0,
            MARGIN - 6.0,
            py(v) + 4.0,
            l = label(v)
        );
    }
    let _ = write!(
        s,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">mm in the face plane, about the fitted centre</text>"#,
        SIZE / 2.0,
        SIZE - MARGIN + 34.0
    );
    // Legend of the colour scale.
    for k in 0..=10 {
        let v = -1.0 + 0.2 * k as f64;
        let _ = write!(
            s,
            r#"<rect x="{:.1}" y="18" width="20" height="10" fill="{}"/>"#,
            SIZE - MARGIN - 220.0 + 20.0 * k as f64,
            diverging(v)
        );
    }
    let _ = write!(
        s,
        r#"<text x="{:.1}" y="14" text-anchor="end">distance to the face plane: −{b:.0} … +{b:.0} µm</text>"#,
        SIZE - MARGIN,
        b = band * 1000.0
    );
    let _ = write!(s, r#"<text x="{MARGIN}" y="46">{}</text>"#, escape(file));
    // Caption: the verdict and the figures.
    let verdict = if t.quality.ok {
        "quality ok".to_string()
    } else {
        format!("quality FAILED: {}", t.quality.failed_names())
    };
    let mut lines = vec![
        format!(
            "{verdict} · edge {} ({} samples, black), coverage {:.0}° (gaps in red), fit RMS {:.4} mm",
            t.edge.name, t.ring_points, t.coverage_deg, t.fit_rms_mm
        ),
        format!(
            "TCP {:.4}, {:.4}, {:.4} mm{}; Ø {:.4} mm (green{}); standard-error ellipse (blue) × {magnify}",
            c.x,
            c.y,
            c.z,
            if t.rim_profile.as_ref().is_some_and(|r| r.used) {
                " (the rim profile's axis)"
            } else {
                ""
            },
            t.diameter_mm,
            if nominal_radius_mm.is_some() { "; nominal dashed" } else { "" }
        ),
        format!(
            "{} face points drawn as {} cells of {:.2} mm, each coloured by its points' mean distance; {} points of other planes in grey",
            face.len(),
            cells.len(),
            cell_mm,
            others.len()
        ),
    ];
    lines.extend(t.quality.reasons.iter().cloned());
    caption(&mut s, &lines);
    s
}
