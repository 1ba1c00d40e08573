//! One picture per measured position for a report ([`super::face_plot`]): a grid of thumbnails
//! that open large, failed ones first with their reasons.

use super::document::{Figure, Section};
use super::face_plot::{face_plot_svg, no_measurement_svg, REPORT_CELLS};
use crate::flange::TcpEstimate;

/// A position to draw.
#[derive(Debug, Clone)]
pub struct Pictured<'a> {
    /// Its name (a session position's, or a cloud's).
    pub name: &'a str,
    /// Its cloud, for the caption.
    pub file: String,
    /// Its measurement, or why there is none.
    pub measured: Result<&'a TcpEstimate, String>,
    /// Why a measured position was not used though its gate passed (a calibration's outlier).
    pub excluded: Option<&'a str>,
}

impl Pictured<'_> {
    /// The verdict in one line, and whether it is a failure.
    fn verdict(&self) -> (String, bool) {
        match (&self.measured, self.excluded) {
            (Err(why), _) => (format!("no measurement: {why}"), true),
            (Ok(t), _) if !t.quality.ok => (
                format!("quality FAILED: {}", t.quality.failed_names()),
                true,
            ),
            (Ok(_), Some(why)) => (format!("excluded: {why}"), true),
            (Ok(_), None) => ("ok".into(), false),
        }
    }
}

/// Letters, digits, `-` and `_` of `name`, the rest as `-`.
fn anchor(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '-'
            }
        })
        .collect()
}

/// The section of pictures of `items` (in their order, failed ones first), each drawn with the
/// nominal circle of `nominal_radius_mm` when it is known.
pub fn pictures_section(
    heading: &str,
    items: &[Pictured],
    nominal_radius_mm: Option<f64>,
) -> Section {
    let mut figures: Vec<(bool, Figure)> = items
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let (verdict, failed) = p.verdict();
            let svg = match &p.measured {
                Ok(t) => face_plot_svg(t, &p.file, nominal_radius_mm, REPORT_CELLS),
                Err(why) => no_measurement_svg(&p.file, why),
            };
            let figure = Figure {
                id: format!("face-{:02}-{}", k + 1, anchor(p.name)),
                title: format!("{}: {verdict}", p.name),
                svg,
                failed,
            };
            (failed, figure)
        })
        .collect();
    figures.sort_by_key(|(failed, _)| !*failed);
    let failed = figures.iter().filter(|(f, _)| *f).count();
    let points: usize = items
        .iter()
        .filter_map(|p| p.measured.as_ref().ok())
        .map(|t| t.debug.face.len())
        .sum();
    Section {
        heading: heading.into(),
        paragraphs: vec![format!(
            "One picture per position, the {failed} failed or excluded first (red frame); click one to open it large. Each shows the face in its plane about the fitted centre, as {REPORT_CELLS} cells across coloured by the mean distance of their points to the plane ({points} face points measured in all; what is drawn is decimated, what was measured is not), the edge samples, the fitted circle (green), the nominal one (dashed), gaps in the edge's coverage (red arcs), the centre's standard-error ellipse magnified, and the gate's verdict."
        )],
        tables: Vec::new(),
        charts: Vec::new(),
        figures: figures.into_iter().map(|(_, f)| f).collect(),
    }
}

/// The file name of the cloud `path`.
fn file_name(path: &str) -> &str {
    std::path::Path::new(path)
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or(path)
}

/// The pictures of a setting-ring check: each cloud's first repeat (named by its file name),
/// the bore's nominal circle.
pub fn ring_pictures(c: &crate::ring_check::RingCheck) -> Section {
    let mut items: Vec<Pictured> = c
        .positions
        .iter()
        .map(|p| Pictured {
            name: file_name(&p.cloud),
            file: p.cloud.clone(),
            measured: p
                .first
                .as_deref()
                .ok_or_else(|| "not kept (a check read back from its JSON)".to_string()),
            excluded: None,
        })
        .collect();
    items.extend(c.failures.iter().map(|f| Pictured {
        name: file_name(&f.cloud),
        file: f.cloud.clone(),
        measured: Err(f.reason.clone()),
        excluded: None,
    }));
    pictures_section(
        "Ring scans: what each measurement saw",
        &items,
        Some(c.nominal_diameter_mm / 2.0),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_position_without_a_measurement_is_drawn_as_failed_with_its_reason() {
        let items = [Pictured {
            name: "p 7/x",
            file: "scans/p7.ply".into(),
            measured: Err("no plane <found>".into()),
            excluded: None,
        }];
        let sec = pictures_section("Positions", &items, None);
        let f = &sec.figures[0];
        assert!(f.failed);
        assert_eq!(f.id, "face-01-p-7-x");
        assert_eq!(f.title, "p 7/x: no measurement: no plane <found>");
        assert!(f.svg.contains("no plane &lt;found&gt;") && f.svg.contains("scans/p7.ply"));
        assert!(sec.paragraphs[0].contains("the 1 failed or excluded first"));
    }
}
