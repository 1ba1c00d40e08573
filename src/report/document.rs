//! A report as data (inputs, sections of text, tables and charts) and its two renderings:
//! Markdown (charts as SVG files beside it) and one self-contained HTML page (charts inline).

use super::svg::Chart;
use std::fmt::Write as _;

/// A table: header and rows of cells (already formatted, units in the header).
#[derive(Debug, Clone, Default)]
pub struct Table {
    /// Column headings.
    pub header: Vec<String>,
    /// Rows.
    pub rows: Vec<Vec<String>>,
}

/// One section.
#[derive(Debug, Clone, Default)]
pub struct Section {
    /// Heading.
    pub heading: String,
    /// Paragraphs (plain text).
    pub paragraphs: Vec<String>,
    /// Tables.
    pub tables: Vec<Table>,
    /// Charts, each with a file stem for the Markdown rendering.
    pub charts: Vec<(String, Chart)>,
    /// Pictures already drawn (one per position), shown as a grid of thumbnails that open large.
    pub figures: Vec<Figure>,
}

/// A picture already drawn as SVG: inline in the HTML page (a thumbnail that opens large), a
/// file `id.svg` beside the Markdown.
#[derive(Debug, Clone, Default)]
pub struct Figure {
    /// Its anchor and file stem (letters, digits, `-`, `_`).
    pub id: String,
    /// What it shows, in one line (the position's name and verdict).
    pub title: String,
    /// The SVG document (with a viewBox, so that it scales).
    pub svg: String,
    /// True for a failed measurement (drawn with a red frame).
    pub failed: bool,
}

/// A whole report.
#[derive(Debug, Clone, Default)]
pub struct Report {
    /// Title.
    pub title: String,
    /// When it was written (the only part that differs between runs of the same inputs).
    pub generated: String,
    /// What it was made from: (what, value) such as files with their SHA-256, settings, seed,
    /// version.
    pub inputs: Vec<(String, String)>,
    /// The sections.
    pub sections: Vec<Section>,
}

use super::svg::escape;

fn md_cell(s: &str) -> String {
    s.replace('|', "\\|")
}

impl Report {
    /// A report titled `title` of `sections`, stamped now ([`super::generated_now`]); its
    /// inputs end with the seed and flangecal's version.
    pub fn new(
        title: &str,
        mut inputs: Vec<(String, String)>,
        sections: Vec<Section>,
        seed: u64,
    ) -> Report {
        inputs.push(("seed".into(), seed.to_string()));
        inputs.push(("flangecal".into(), env!("CARGO_PKG_VERSION").into()));
        Report {
            title: title.into(),
            generated: super::generated_now(),
            inputs,
            sections,
        }
    }

    /// Markdown; chart `stem` of [`Section::charts`] is linked as `stem.svg` ([`Report::files`] writes them).
    pub fn to_markdown(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "# {}\n\nGenerated {}.\n", self.title, self.generated);
        let _ = writeln!(s, "## Inputs\n");
        for (k, v) in &self.inputs {
            let _ = writeln!(s, "- {}: `{}`", k, v);
        }
        for sec in &self.sections {
            let _ = writeln!(s, "\n## {}\n", sec.heading);
            for p in &sec.paragraphs {
                let _ = writeln!(s, "{p}\n");
            }
            for t in &sec.tables {
                let head: Vec<String> = t.header.iter().map(|h| md_cell(h)).collect();
                let _ = writeln!(s, "| {} |", head.join(" | "));
                let _ = writeln!(s, "|{}", " --- |".repeat(t.header.len()));
                for r in &t.rows {
                    let cells: Vec<String> = r.iter().map(|c| md_cell(c)).collect();
                    let _ = writeln!(s, "| {} |", cells.join(" | "));
                }
                s.push('\n');
            }
            for (stem, chart) in &sec.charts {
                let _ = writeln!(s, "![{}]({stem}.svg)\n", chart.title);
            }
            for f in &sec.figures {
                let _ = writeln!(s, "- [{}]({}.svg)", md_cell(&f.title), f.id);
            }
        }
        s
    }

    /// Every file of the report: `report.md`, `report.html` and each chart as `stem.svg` (for
    /// the Markdown), as (name, text); each chart is rendered once, for both.
    pub fn files(&self) -> Vec<(String, String)> {
        let charts: Vec<(String, String)> = self
            .sections
            .iter()
            .flat_map(|sec| sec.charts.iter())
            .map(|(stem, c)| (stem.clone(), c.to_svg()))
            .collect();
        let mut files = vec![
            ("report.md".to_string(), self.to_markdown()),
            ("report.html".to_string(), self.to_html(&charts)),
        ];
        files.extend(
            charts
                .into_iter()
                .map(|(stem, svg)| (format!("{stem}.svg"), svg)),
        );
        files.extend(
            self.sections
                .iter()
                .flat_map(|sec| &sec.figures)
                .map(|f| (format!("{}.svg", f.id), f.svg.clone())),
        );
        files
    }

    /// One HTML page with the charts inline (`charts`: (stem, SVG) in section order), styled
    /// for screen and A4 print.
    fn to_html(&self, charts: &[(String, String)]) -> String {
        let mut s = String::new();
        let _ = write!(
            s,
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title><style>\
body{{font-family:sans-serif;max-width:46em;margin:2em auto;padding:0 1em;color:#222;line-height:1.4}}\
table{{border-collapse:collapse;margin:1em 0;font-size:0.9em}}td,th{{border:1px solid #bbb;padding:0.2em 0.5em;text-align:right}}\
th{{background:#f0f0f0}}td:first-child,th:first-child{{text-align:left}}figure{{margin:1em 0;page-break-inside:avoid}}\
code{{font-size:0.85em;word-break:break-all}}\
.thumbs{{display:grid;grid-template-columns:repeat(auto-fill,minmax(13em,1fr));gap:0.6em}}.thumb{{margin:0;border:1px solid #bbb;padding:0.2em;background:#fff}}\
.thumb.failed{{border:2px solid #d62728}}.thumb svg{{display:block;width:100%;height:auto}}.thumb figcaption{{font-size:0.8em}}.thumb .close{{display:none}}\
.thumb:target{{position:fixed;inset:1vh 1vw;z-index:10;overflow:auto;box-shadow:0 0 0 100vmax rgba(0,0,0,0.6)}}\
.thumb:target svg{{width:auto;height:88vh;margin:auto}}.thumb:target .close{{display:inline}}@page{{size:A4;margin:15mm}}@media print{{body{{max-width:none;margin:0}}}}\
</style></head><body>\n<h1>{}</h1>\n<p>Generated {}.</p>\n<h2>Inputs</h2>\n<ul>\n",
            escape(&self.title),
            escape(&self.title),
            escape(&self.generated)
        );
        for (k, v) in &self.inputs {
            let _ = writeln!(s, "<li>{}: <code>{}</code></li>", escape(k), escape(v));
        }
        s.push_str("</ul>\n");
        let mut svgs = charts.iter();
        for sec in &self.sections {
            let _ = writeln!(s, "<h2>{}</h2>", escape(&sec.heading));
            for p in &sec.paragraphs {
                let _ = writeln!(s, "<p>{}</p>", escape(p));
            }
            for t in &sec.tables {
                s.push_str("<table><tr>");
                for h in &t.header {
                    let _ = write!(s, "<th>{}</th>", escape(h));
                }
                s.push_str("</tr>\n");
                for r in &t.rows {
                    s.push_str("<tr>");
                    for c in r {
                        let _ = write!(s, "<td>{}</td>", escape(c));
                    }
                    s.push_str("</tr>\n");
                }
                s.push_str("</table>\n");
            }
            for (stem, svg) in svgs.by_ref().take(sec.charts.len()) {
                let _ = writeln!(s, "<figure id=\"{stem}\">{svg}</figure>");
            }
            if !sec.figures.is_empty() {
                s.push_str("<div class=\"thumbs\">\n");
                for f in &sec.figures {
                    let _ = writeln!(
                        s,
                        "<figure class=\"thumb{}\" id=\"{id}\"><a href=\"#{id}\" title=\"open large\">{}</a><figcaption>{} <a class=\"close\" href=\"#_\">close</a></figcaption></figure>",
                        if f.failed { " failed" } else { "" },
                        f.svg.trim_end(),
                        escape(&f.title),
                        id = f.id
                    );
                }
                s.push_str("</div>\n");
            }
        }
        s.push_str("</body></html>\n");
        s
    }
}

/// The UTC date and time of `unix_s` seconds since 1970 as `YYYY-MM-DD HH:MM:SS UTC`.
pub fn utc_timestamp(unix_s: u64) -> String {
    let days = (unix_s / 86_400) as i64;
    let secs = unix_s % 86_400;
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02}:{:02} UTC",
        secs / 3600,
        secs / 60 % 60,
        secs % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timestamps_of_known_instants() {
        assert_eq!(utc_timestamp(0), "1970-01-01 00:00:00 UTC");
        assert_eq!(utc_timestamp(951_782_400), "2000-02-29 00:00:00 UTC");
        assert_eq!(utc_timestamp(1_796_932_800), "2026-12-10 20:00:00 UTC");
    }

    #[test]
    fn markdown_and_html_carry_every_part() {
        let r = Report {
            title: "T".into(),
            generated: "now".into(),
            inputs: vec![("seed".into(), "0".into())],
            sections: vec![Section {
                heading: "S".into(),
                paragraphs: vec!["a | b < c".into()],
                tables: vec![Table {
                    header: vec!["k".into(), "mm".into()],
                    rows: vec![vec!["4".into(), "0.1".into()]],
                }],
                charts: vec![("plot".into(), Chart::default())],
                figures: vec![Figure {
                    id: "face-01-p1".into(),
                    title: "p1: quality FAILED: coverage".into(),
                    svg: "<svg viewBox=\"0 0 1 1\"></svg>\n".into(),
                    failed: true,
                }],
            }],
        };
        let md = r.to_markdown();
        assert!(
            md.contains("| k | mm |") && md.contains("| 4 | 0.1 |") && md.contains("(plot.svg)")
        );
        assert!(md.contains("- [p1: quality FAILED: coverage](face-01-p1.svg)"));
        let files = r.files();
        assert_eq!(files.len(), 4);
        let html = &files[1].1;
        assert!(
            html.contains("<td>0.1</td>") && html.contains("a | b &lt; c") && html.contains("<svg")
        );
        // The picture: a thumbnail that links to itself (opens large), framed as failed.
        assert!(html.contains(
            "<figure class=\"thumb failed\" id=\"face-01-p1\"><a href=\"#face-01-p1\" title=\"open large\"><svg viewBox=\"0 0 1 1\"></svg></a>"
        ));
        assert_eq!(files[2].0, "plot.svg");
        assert_eq!(files[3].0, "face-01-p1.svg");
    }
}
