//! Text point clouds as scanner software writes them (XYZ, ASC, TXT, CSV, PTS): one point a line,
//! x y z first, then optional extra columns kept as attributes. Separators: spaces, tabs, commas
//! or semicolons (semicolon files may use a decimal comma). Blank lines and comments (`#`, `//`)
//! are skipped anywhere; non-numeric lines before the first point are a header whose names, when
//! they match the column count, name the attributes. CRLF line ends are accepted.

use super::builder::CloudBuilder;
use super::error::show_bytes;
use super::{CloudError, FormatRead, Location, ReaderSettings};
use crate::cloud::PointCloud;
use std::io::BufRead;
use std::path::Path;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Separator {
    Whitespace,
    Comma,
    Semicolon { decimal_comma: bool },
}

impl Separator {
    fn detect(line: &str) -> Separator {
        if line.contains(';') {
            Separator::Semicolon {
                decimal_comma: line.contains(',') && !line.contains('.'),
            }
        } else if line.contains(',') {
            Separator::Comma
        } else {
            Separator::Whitespace
        }
    }

    fn name(self) -> &'static str {
        match self {
            Separator::Whitespace => "space/tab separated",
            Separator::Comma => "comma separated",
            Separator::Semicolon {
                decimal_comma: false,
            } => "semicolon separated",
            Separator::Semicolon {
                decimal_comma: true,
            } => "semicolon separated, decimal comma",
        }
    }

    /// The trimmed fields of `line` (a trailing separator adds no empty field).
    fn fields(self, line: &str) -> impl Iterator<Item = &str> {
        let ch = match self {
            Separator::Whitespace => None,
            Separator::Comma => Some(','),
            Separator::Semicolon { .. } => Some(';'),
        };
        let mut ws = ch.is_none().then(|| line.split_ascii_whitespace());
        let mut split = ch.map(|c| line.trim_end_matches(c).split(c).map(str::trim));
        std::iter::from_fn(move || match (&mut ws, &mut split) {
            (Some(w), _) => w.next(),
            (_, Some(s)) => s.next(),
            _ => None,
        })
    }

    fn decimal_comma(self) -> bool {
        matches!(
            self,
            Separator::Semicolon {
                decimal_comma: true
            }
        )
    }
}

/// Parses every field of `line` into `values`; on the first non-number returns its column
/// (1-based) and text.
fn parse_fields<'a>(
    sep: Separator,
    line: &'a str,
    values: &mut Vec<f64>,
) -> Result<(), (usize, &'a str)> {
    values.clear();
    for (i, f) in sep.fields(line).enumerate() {
        match parse_number(f, sep.decimal_comma()) {
            Some(v) => values.push(v),
            None => return Err((i + 1, f)),
        }
    }
    Ok(())
}

fn parse_number(token: &str, decimal_comma: bool) -> Option<f64> {
    if decimal_comma && token.contains(',') {
        token.replace(',', ".").parse().ok()
    } else {
        token.parse().ok()
    }
}

fn is_comment(line: &str) -> bool {
    line.starts_with('#') || line.starts_with("//")
}

/// Column names from a header or comment line such as `//X,Y,Z,Intensity` or `x y z nx ny nz`.
fn header_names(line: &str) -> Vec<String> {
    let body = line.trim_start_matches('#').trim_start_matches("//").trim();
    Separator::detect(body)
        .fields(body)
        .map(str::to_string)
        .collect()
}

/// Reads a text cloud (see the module docs).
pub(crate) fn read<R: BufRead>(
    path: &Path,
    mut reader: R,
    file_len: u64,
    settings: &ReaderSettings,
) -> Result<FormatRead, CloudError> {
    let mut buf = Vec::with_capacity(256);
    let mut line_no = 0u64;
    let mut last_header: Option<Vec<String>> = None;
    let mut layout: Option<(Separator, usize, u64)> = None; // separator, columns, first data line
    let mut builder: Option<CloudBuilder> = None;
    let mut attribute_names = Vec::new();
    let mut values: Vec<f64> = Vec::with_capacity(16);
    let mut pts_count: Option<(u64, u64)> = None; // count, line
    let mut records = 0u64;
    loop {
        buf.clear();
        let n = reader
            .read_until(b'\n', &mut buf)
            .map_err(|e| CloudError::io(path, e))?;
        if n == 0 {
            break;
        }
        line_no += 1;
        let text = match std::str::from_utf8(&buf) {
            Ok(t) => t,
            Err(e) => {
                return Err(CloudError::parse(
                    path,
                    Location::Line(line_no),
                    "text (UTF-8) with numbers",
                    format!("the bytes {}", show_bytes(&buf[e.valid_up_to()..], 8)),
                ))
            }
        };
        let line = text.trim();
        if line.is_empty() {
            continue;
        }
        if is_comment(line) {
            if layout.is_none() {
                last_header = Some(header_names(line));
            }
            continue;
        }
        let (sep, columns, first_line) = match layout {
            Some(l) => l,
            None => {
                let sep = Separator::detect(line);
                if parse_fields(sep, line, &mut values).is_err() {
                    // A header line before the first point ("X Y Z R G B", "x,y,z").
                    last_header = Some(header_names(line));
                    continue;
                }
                if let (1, Ok(count)) = (values.len(), line.parse::<u64>()) {
                    // The point count line of a PTS file.
                    pts_count = Some((count, line_no));
                    continue;
                }
                if values.len() < 3 {
                    return Err(CloudError::parse(
                        path,
                        Location::Line(line_no),
                        "at least 3 numbers (x y z) on the first point line",
                        format!("{} values: '{line}'", values.len()),
                    ));
                }
                let columns = values.len();
                attribute_names = match &last_header {
                    Some(names) if names.len() == columns => names[3..].to_vec(),
                    _ => (4..=columns).map(|c| format!("column{c}")).collect(),
                };
                // Each line takes at least two bytes per column, which bounds the capacity.
                let capacity = (file_len / (2 * columns as u64)) as usize;
                builder = Some(CloudBuilder::new(
                    settings.scale_to_mm,
                    &attribute_names,
                    settings.keep_attributes,
                    capacity.min(1 << 24),
                ));
                layout = Some((sep, columns, line_no));
                (sep, columns, line_no)
            }
        };
        if let Err((column, token)) = parse_fields(sep, line, &mut values) {
            return Err(CloudError::parse(
                path,
                Location::Line(line_no),
                format!("a number in column {column}"),
                format!("'{token}'"),
            ));
        }
        if values.len() != columns {
            return Err(CloudError::parse(
                path,
                Location::Line(line_no),
                format!("{columns} values, as on the first point line {first_line}"),
                format!("{} values", values.len()),
            ));
        }
        let b = builder.as_mut().expect("set with the layout");
        b.push(values[0], values[1], values[2], values[3..].iter().copied());
        records += 1;
    }
    let Some(builder) = builder else {
        return Err(CloudError::parse(
            path,
            Location::Line(line_no.max(1)),
            "lines of at least 3 numbers (x y z)",
            "no such line in the file",
        ));
    };
    let (sep, columns, _) = layout.expect("set with the builder");
    let (cloud, dropped_non_finite) = builder.finish();
    Ok(FormatRead {
        cloud,
        flavour: format!("text, {}, {columns} columns", sep.name()),
        declared: pts_count.map(|(count, _)| count),
        attribute_names,
        dropped_non_finite,
        dropped_invalid: 0,
        warnings: match pts_count {
            Some((count, line)) if count != records => vec![format!(
                "line {line} says {count} points (a PTS count line), but the file holds {records}"
            )],
            _ => Vec::new(),
        },
    })
}

/// Writes `cloud` as text: a header line naming the columns, then `x y z [attributes…]` per line
/// (mm, shortest representation that reads back to the same double). `.csv` files use commas,
/// every other extension spaces.
pub(crate) fn encode(path: &Path, cloud: &PointCloud) -> Vec<u8> {
    use std::fmt::Write as _;
    let csv = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
    let sep = if csv { "," } else { " " };
    let mut w = String::new();
    let mut names = vec!["x".to_string(), "y".into(), "z".into()];
    names.extend(
        cloud
            .attributes
            .iter()
            .map(|a| super::ply::sanitize_name(&a.name)),
    );
    // Writing into a String cannot fail.
    if csv {
        let _ = writeln!(w, "{}", names.join(sep));
    } else {
        let _ = writeln!(w, "# {}", names.join(sep));
    }
    for (i, p) in cloud.points.iter().enumerate() {
        let _ = write!(w, "{}{sep}{}{sep}{}", p.x, p.y, p.z);
        for a in &cloud.attributes {
            let _ = write!(w, "{sep}{}", a.values[i]);
        }
        w.push('\n');
    }
    w.into_bytes()
}
