//! Small, deterministic SVG charts for the reports: lines, points, error bars and horizontal
//! reference lines on linear axes with round ticks. Self-contained (no fonts or scripts), so a
//! report opens anywhere and prints on A4.

use std::fmt::Write as _;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mark {
    /// Points joined by a line, with a dot at each.
    Line,
    /// Dots only.
    Points,
    /// Small dots only, for many points.
    Dots,
    /// A line without dots (a model curve).
    Curve,
}

/// One data series.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// (x, y) values.
    pub points: Vec<(f64, f64)>,
    /// Half-height of an error bar at each point (empty: none).
    pub error: Vec<f64>,
    /// How it is drawn.
    pub mark: Mark,
}

/// A chart.
#[derive(Debug, Clone, Default)]
pub struct Chart {
    /// Title above the plot.
    pub title: String,
    /// X axis label (with unit).
    pub x_label: String,
    /// Y axis label (with unit).
    pub y_label: String,
    /// The series, drawn in order with the palette's colours.
    pub series: Vec<Series>,
    /// Horizontal reference lines (y, label), dashed.
    pub references: Vec<(f64, String)>,
    /// Box plots at x: [min, first quartile, median, third quartile, max].
    pub boxes: Vec<(f64, [f64; 5])>,
    /// Arrows from (x, y) to (x, y) (residual vectors, already scaled), drawn in grey.
    pub arrows: Vec<((f64, f64), (f64, f64))>,
    /// The same scale on both axes (a circle stays round).
    pub equal_aspect: bool,
}

const PALETTE: [&str; 8] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf",
];
const W: f64 = 640.0;
const H: f64 = 360.0;
const LEFT: f64 = 70.0;
const RIGHT: f64 = 20.0;
const TOP: f64 = 36.0;
const BOTTOM: f64 = 70.0;

/// Round tick positions covering [lo, hi].
pub(crate) fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).max(1e-12);
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= 6.0)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|i| i as f64 * step).collect()
}

/// `v` as a tick label: at most four decimals, no trailing zeros.
pub(crate) fn label(v: f64) -> String {
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// `s` with `&`, `<` and `>` escaped for XML and HTML text.
pub(crate) fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

impl Chart {
    /// The data range (x, y), references and error bars included, padded by 5 %.
    fn range(&self) -> ((f64, f64), (f64, f64)) {
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for s in &self.series {
            for (i, &(x, y)) in s.points.iter().enumerate() {
                let e = s.error.get(i).copied().unwrap_or(0.0);
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y - e);
                y1 = y1.max(y + e);
            }
        }
        for (y, _) in &self.references {
            y0 = y0.min(*y);
            y1 = y1.max(*y);
        }
        for ((ax, ay), (bx, by)) in &self.arrows {
            x0 = x0.min(ax.min(*bx));
            x1 = x1.max(ax.max(*bx));
            y0 = y0.min(ay.min(*by));
            y1 = y1.max(ay.max(*by));
        }
        for (x, b) in &self.boxes {
            x0 = x0.min(x - 0.5);
            x1 = x1.max(x + 0.5);
            y0 = y0.min(b[0]);
            y1 = y1.max(b[4]);
        }
        if x0 > x1 {
            return ((0.0, 1.0), (0.0, 1.0));
        }
        let pad = |a: f64, b: f64| {
            let d = if b - a > 0.0 {
                0.05 * (b - a)
            } else {
                0.5 * a.abs().max(1e-3)
            };
            (a - d, b + d)
        };
        (pad(x0, x1), pad(y0, y1))
    }

    /// The chart as an `<svg>` element (640 × 360 user units, scales with its container).
    pub fn to_svg(&self) -> String {
        let ((mut x0, mut x1), (mut y0, mut y1)) = self.range();
        if self.equal_aspect {
            // Widen the tighter axis about its middle until both have the same mm per unit.
            let (ux, uy) = (
                (x1 - x0) / (W - LEFT - RIGHT),
                (y1 - y0) / (H - TOP - BOTTOM),
            );
            let u = ux.max(uy);
            let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
            (x0, x1) = (
                cx - 0.5 * u * (W - LEFT - RIGHT),
                cx + 0.5 * u * (W - LEFT - RIGHT),
            );
            (y0, y1) = (
                cy - 0.5 * u * (H - TOP - BOTTOM),
                cy + 0.5 * u * (H - TOP - BOTTOM),
            );
        }
        let px = |x: f64| LEFT + (x - x0) / (x1 - x0) * (W - LEFT - RIGHT);
        let py = |y: f64| H - BOTTOM - (y - y0) / (y1 - y0) * (H - TOP - BOTTOM);
        let mut s = String::new();
        let _ = write!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {W} {H}" width="100%" role="img" font-family="sans-serif" font-size="12"><title>{}</title>"#,
            escape(&self.title)
        );
        let _ = write!(s, r#"<rect width="{W}" height="{H}" fill="white"/>"#);
        let _ = write!(
            s,
            r#"<text x="{}" y="20" text-anchor="middle" font-size="14" font-weight="bold">{}</text>"#,
            W / 2.0,
            escape(&self.title)
        );
        for t in ticks(x0, x1) {
            let x = px(t);
            let _ = write!(
                s,
                r##"<line x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{TOP}" stroke="#eee"/><text x="{x:.1}" y="{:.1}" text-anchor="middle">{}</text>"##,
                H - BOTTOM,
                H - BOTTOM + 16.0,
                label(t)
            );
        }
        for t in ticks(y0, y1) {
            let y = py(t);
            let _ = write!(
                s,
                r##"<line x1="{LEFT}" y1="{y:.1}" x2="{:.1}" y2="{y:.1}" stroke="#eee"/><text x="{:.1}" y="{:.1}" text-anchor="end">{}</text>"##,
                W - RIGHT,
                LEFT - 6.0,
                y + 4.0,
                label(t)
            );
        }
        let _ = write!(
            s,
            r##"<rect x="{LEFT}" y="{TOP}" width="{:.1}" height="{:.1}" fill="none" stroke="#444"/>"##,
            W - LEFT - RIGHT,
            H - TOP - BOTTOM
        );
        let _ = write!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
            (LEFT + W - RIGHT) / 2.0,
            H - BOTTOM + 34.0,
            escape(&self.x_label)
        );
        let _ = write!(
            s,
            r#"<text transform="translate(16 {:.1}) rotate(-90)" text-anchor="middle">{}</text>"#,
            (TOP + H - BOTTOM) / 2.0,
            escape(&self.y_label)
        );
        for (y, text) in &self.references {
            let yy = py(*y);
            let _ = write!(
                s,
                r##"<line x1="{LEFT}" y1="{yy:.1}" x2="{:.1}" y2="{yy:.1}" stroke="#555" stroke-dasharray="5 4"/><text x="{:.1}" y="{:.1}" text-anchor="end" fill="#555">{}</text>"##,
                W - RIGHT,
                W - RIGHT - 4.0,
                yy - 4.0,
                escape(text)
            );
        }
        if !self.boxes.is_empty() {
            let half = 0.3 * (px(1.0) - px(0.0)).abs().min(40.0);
            s.push_str(r#"<g class="boxes">"#);
            for (x, b) in &self.boxes {
                let cx = px(*x);
                let _ = write!(
                    s,
                    r##"<line x1="{cx:.1}" y1="{:.1}" x2="{cx:.1}" y2="{:.1}" stroke="#444"/><rect class="box" x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="#cfe0f1" stroke="#1f77b4"/><line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="#d62728" stroke-width="2"/>"##,
                    py(b[0]),
                    py(b[4]),
                    cx - half,
                    py(b[3]),
                    2.0 * half,
                    (py(b[1]) - py(b[3])).max(0.5),
                    cx - half,
                    py(b[2]),
                    cx + half,
                    py(b[2])
                );
            }
            s.push_str("</g>");
        }
        if !self.arrows.is_empty() {
            s.push_str(r##"<g class="arrows" stroke="#666" stroke-width="1.5">"##);
            for ((ax, ay), (bx, by)) in &self.arrows {
                let (x1p, y1p, x2p, y2p) = (px(*ax), py(*ay), px(*bx), py(*by));
                let _ = write!(
                    s,
                    r#"<line class="arrow" x1="{x1p:.1}" y1="{y1p:.1}" x2="{x2p:.1}" y2="{y2p:.1}"/>"#
                );
                // A small head: two strokes 30° either side of the shaft, 6 units long.
                let (dx, dy) = (x2p - x1p, y2p - y1p);
                let len = dx.hypot(dy);
                if len > 1.0 {
                    let (ux, uy) = (dx / len, dy / len);
                    for side in [-1.0f64, 1.0] {
                        let (c, sn) = (30f64.to_radians().cos(), side * 30f64.to_radians().sin());
                        let (hx, hy) = (-(ux * c - uy * sn) * 6.0, -(uy * c + ux * sn) * 6.0);
                        let _ = write!(
                            s,
                            r#"<line x1="{x2p:.1}" y1="{y2p:.1}" x2="{:.1}" y2="{:.1}"/>"#,
                            x2p + hx,
                            y2p + hy
                        );
                    }
                }
            }
            s.push_str("</g>");
        }
        let n_series = self.series.len().max(1) as f64;
        let legend_step = ((W - LEFT - RIGHT) / n_series).min(150.0);
        // Series sharing x values are spread a little apart so their error bars stay apart.
        let spread = if self.series.iter().any(|s| !s.error.is_empty()) && self.series.len() > 1 {
            0.012 * (x1 - x0)
        } else {
            0.0
        };
        for (k, series) in self.series.iter().enumerate() {
            let colour = PALETTE[k % PALETTE.len()];
            let dx = spread * (k as f64 - (n_series - 1.0) / 2.0);
            let px = |x: f64| px(x + dx);
            let _ = write!(
                s,
                r#"<g class="series" data-name="{}">"#,
                escape(&series.name)
            );
            if matches!(series.mark, Mark::Line | Mark::Curve) && series.points.len() > 1 {
                let path: Vec<String> = series
                    .points
                    .iter()
                    .map(|&(x, y)| format!("{:.1},{:.1}", px(x), py(y)))
                    .collect();
                let _ = write!(
                    s,
                    r#"<polyline points="{}" fill="none" stroke="{colour}" stroke-width="2"/>"#,
                    path.join(" ")
                );
            }
            for (i, &(x, y)) in series.points.iter().enumerate() {
                if series.mark == Mark::Curve {
                    break;
                }
                if let Some(&e) = series.error.get(i) {
                    let _ = write!(
                        s,
                        r#"<line x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}" stroke="{colour}"/>"#,
                        px(x),
                        py(y - e),
                        px(x),
                        py(y + e)
                    );
                }
                let radius = if series.mark == Mark::Dots { 1.5 } else { 3.5 };
                let _ = write!(
                    s,
                    r#"<circle cx="{:.1}" cy="{:.1}" r="{radius}" fill="{colour}"/>"#,
                    px(x),
                    py(y)
                );
            }
            s.push_str("</g>");
            // Legend below the axis label, one entry per series.
            let lx = LEFT + legend_step * k as f64;
            let ly = H - 14.0;
            let _ = write!(
                s,
                r#"<rect x="{lx:.1}" y="{:.1}" width="12" height="12" fill="{colour}"/><text x="{:.1}" y="{ly:.1}">{}</text>"#,
                ly - 10.0,
                lx + 16.0,
                escape(&series.name)
            );
        }
        s.push_str("</svg>");
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_cover_the_range() {
        assert_eq!(
            ticks(0.0, 1.0),
            vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]
        );
        let t = ticks(39.9, 40.1);
        assert!(t.len() >= 3 && t[0] >= 39.9 && *t.last().unwrap() <= 40.1);
    }

    #[test]
    fn every_series_and_point_is_drawn() {
        let chart = Chart {
            title: "a < b".into(),
            x_label: "k".into(),
            y_label: "mm".into(),
            series: vec![
                Series {
                    name: "mean".into(),
                    points: vec![(4.0, 0.1), (5.0, 0.05), (6.0, 0.04)],
                    error: vec![0.01, 0.01, 0.01],
                    mark: Mark::Line,
                },
                Series {
                    name: "max".into(),
                    points: vec![(4.0, 0.3)],
                    error: vec![],
                    mark: Mark::Points,
                },
            ],
            references: vec![(0.1, "0.1 mm".into())],
            boxes: vec![(4.0, [0.01, 0.02, 0.03, 0.05, 0.2])],
            arrows: vec![((4.0, 0.1), (5.0, 0.2))],
            equal_aspect: false,
        };
        let svg = chart.to_svg();
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>"));
        assert_eq!(svg.matches("<circle").count(), 4);
        assert_eq!(svg.matches("class=\"series\"").count(), 2);
        assert_eq!(svg.matches("class=\"box\"").count(), 1);
        assert_eq!(svg.matches("class=\"arrow\"").count(), 1);
        assert!(svg.contains("a &lt; b") && svg.contains("stroke-dasharray"));
        assert_eq!(svg, chart.to_svg(), "deterministic");
    }
}
