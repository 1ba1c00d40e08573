//! PLY (Stanford polygon file) reader and writer.
//!
//! Reads ascii, binary_little_endian and binary_big_endian files: the `vertex` element (or, where
//! a file has none, the first element with `x` and `y` properties) gives the points; its other
//! scalar properties become attributes; list properties and every other element (faces, edges)
//! are skipped. Binary bodies are decoded in chunks, so memory stays near the size of the points
//! themselves, and a header's vertex count is checked against the file's length before anything
//! is allocated for it. Writes binary_little_endian with double coordinates.

use super::builder::CloudBuilder;
use super::error::show_bytes;
use super::{CloudError, FormatRead, Location, ReaderSettings};
use crate::cloud::PointCloud;
use std::io::{BufRead, Read, Seek};
use std::path::Path;

/// The header may not be longer than this; a longer one is taken as a broken file.
const MAX_HEADER_BYTES: u64 = 1 << 20;
/// Rows decoded per chunk of a binary body.
const CHUNK_ROWS: usize = 1 << 14;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn from_name(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    /// Decodes one value from the first `size()` bytes of `b`.
    #[inline]
    fn decode(self, b: &[u8], big_endian: bool) -> f64 {
        macro_rules! num {
            ($t:ty, $n:expr) => {{
                let mut a = [0u8; $n];
                a.copy_from_slice(&b[..$n]);
                if big_endian {
                    <$t>::from_be_bytes(a) as f64
                } else {
                    <$t>::from_le_bytes(a) as f64
                }
            }};
        }
        match self {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => num!(i16, 2),
            Scalar::U16 => num!(u16, 2),
            Scalar::I32 => num!(i32, 4),
            Scalar::U32 => num!(u32, 4),
            Scalar::F32 => num!(f32, 4),
            Scalar::F64 => num!(f64, 8),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Encoding {
    Ascii,
    BinaryLittleEndian,
    BinaryBigEndian,
}

impl Encoding {
    fn name(self) -> &'static str {
        match self {
            Encoding::Ascii => "ascii",
            Encoding::BinaryLittleEndian => "binary_little_endian",
            Encoding::BinaryBigEndian => "binary_big_endian",
        }
    }
}

#[derive(Debug, Clone)]
enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug, Clone)]
struct Property {
    name: String,
    kind: Kind,
}

#[derive(Debug, Clone)]
struct Element {
    name: String,
    count: u64,
    properties: Vec<Property>,
}

impl Element {
    /// Bytes per row when every property is a scalar.
    fn fixed_stride(&self) -> Option<usize> {
        self.properties
            .iter()
            .map(|p| match p.kind {
                Kind::Scalar(s) => Some(s.size()),
                Kind::List { .. } => None,
            })
            .sum()
    }

    fn property_index(&self, name: &str) -> Option<usize> {
        self.properties
            .iter()
            .position(|p| p.name == name)
            .or_else(|| {
                self.properties
                    .iter()
                    .position(|p| p.name.eq_ignore_ascii_case(name))
            })
    }
}

struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    /// Byte offset of the body.
    body_offset: u64,
    /// Number of header lines (the body's first line is `lines + 1`).
    lines: u64,
}

/// Reads one header line (without its line end) into `line`; returns the bytes consumed.
fn read_line(reader: &mut impl BufRead, line: &mut Vec<u8>) -> std::io::Result<usize> {
    line.clear();
    let n = reader.read_until(b'\n', line)?;
    while matches!(line.last(), Some(b'\n' | b'\r')) {
        line.pop();
    }
    Ok(n)
}

fn parse_header(path: &Path, reader: &mut impl BufRead) -> Result<Header, CloudError> {
    let mut line = Vec::new();
    let mut offset = 0u64;
    let mut line_no = 0u64;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        let n = read_line(reader, &mut line).map_err(|e| CloudError::io(path, e))?;
        line_no += 1;
        if n == 0 {
            return Err(CloudError::parse(
                path,
                Location::Line(line_no),
                "'end_header' closing the PLY header",
                "end of file",
            ));
        }
        offset += n as u64;
        if offset > MAX_HEADER_BYTES {
            return Err(CloudError::parse(
                path,
                Location::Line(line_no),
                "'end_header' within the first 1 MiB",
                "a longer header",
            ));
        }
        let text = std::str::from_utf8(&line).map_err(|_| {
            CloudError::parse(
                path,
                Location::Line(line_no),
                "a PLY header line of ASCII text",
                show_bytes(&line, 24),
            )
        })?;
        let mut tokens = text.split_ascii_whitespace();
        let keyword = tokens.next().unwrap_or("");
        let at = Location::Line(line_no);
        if line_no == 1 {
            if keyword != "ply" || tokens.next().is_some() {
                return Err(CloudError::parse(path, at, "'ply'", format!("'{text}'")));
            }
            continue;
        }
        match keyword {
            "" | "comment" | "obj_info" => {}
            "format" => {
                let enc = match tokens.next() {
                    Some("ascii") => Encoding::Ascii,
                    Some("binary_little_endian") => Encoding::BinaryLittleEndian,
                    Some("binary_big_endian") => Encoding::BinaryBigEndian,
                    other => {
                        return Err(CloudError::parse(
                            path,
                            at,
                            "format ascii, binary_little_endian or binary_big_endian",
                            format!("'{}'", other.unwrap_or("")),
                        ))
                    }
                };
                encoding = Some(enc);
            }
            "element" => {
                let (Some(name), Some(count)) = (tokens.next(), tokens.next()) else {
                    return Err(CloudError::parse(
                        path,
                        at,
                        "'element NAME COUNT'",
                        format!("'{text}'"),
                    ));
                };
                let count: u64 = count.parse().map_err(|_| {
                    CloudError::parse(
                        path,
                        at,
                        "a whole, non-negative element count",
                        format!("'{count}'"),
                    )
                })?;
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    properties: Vec::new(),
                });
            }
            "property" => {
                let Some(element) = elements.last_mut() else {
                    return Err(CloudError::parse(
                        path,
                        at,
                        "an 'element' line before the first 'property'",
                        format!("'{text}'"),
                    ));
                };
                let bad_type = |t: &str| {
                    CloudError::parse(
                        path,
                        at,
                        "a PLY scalar type (char, uchar, short, ushort, int, uint, float, \
                         double or their int8 … float64 spellings)",
                        format!("'{t}'"),
                    )
                };
                let first = tokens.next().unwrap_or("");
                let kind = if first == "list" {
                    let ct = tokens.next().unwrap_or("");
                    let it = tokens.next().unwrap_or("");
                    let count = Scalar::from_name(ct).ok_or_else(|| bad_type(ct))?;
                    let item = Scalar::from_name(it).ok_or_else(|| bad_type(it))?;
                    if matches!(count, Scalar::F32 | Scalar::F64) {
                        return Err(CloudError::parse(
                            path,
                            at,
                            "an integer list-count type",
                            format!("'{ct}'"),
                        ));
                    }
                    Kind::List { count, item }
                } else {
                    Kind::Scalar(Scalar::from_name(first).ok_or_else(|| bad_type(first))?)
                };
                let Some(name) = tokens.next() else {
                    return Err(CloudError::parse(
                        path,
                        at,
                        "a property name after its type",
                        format!("'{text}'"),
                    ));
                };
                if element.properties.iter().any(|p| p.name == name) {
                    return Err(CloudError::parse(
                        path,
                        at,
                        format!("a property name not yet used in element '{}'", element.name),
                        format!("'{name}' a second time"),
                    ));
                }
                element.properties.push(Property {
                    name: name.to_string(),
                    kind,
                });
            }
            "end_header" => break,
            other => {
                return Err(CloudError::parse(
                    path,
                    at,
                    "a PLY header keyword (format, element, property, comment, obj_info, \
                     end_header)",
                    format!("'{other}'"),
                ))
            }
        }
    }
    let encoding = encoding.ok_or_else(|| {
        CloudError::parse(
            path,
            Location::Line(2),
            "a 'format' line in the PLY header",
            "none",
        )
    })?;
    Ok(Header {
        encoding,
        elements,
        body_offset: offset,
        lines: line_no,
    })
}

/// Which properties of the point element hold what.
struct Layout {
    element: usize,
    x: usize,
    y: usize,
    z: Option<usize>,
    /// Scalar properties kept as attributes (property index).
    attributes: Vec<usize>,
}

fn layout(path: &Path, header: &Header) -> Result<Layout, CloudError> {
    let has_xy = |e: &Element| e.property_index("x").is_some() && e.property_index("y").is_some();
    let element = header
        .elements
        .iter()
        .position(|e| e.name == "vertex")
        .or_else(|| header.elements.iter().position(has_xy))
        .ok_or_else(|| {
            let names: Vec<_> = header.elements.iter().map(|e| e.name.as_str()).collect();
            CloudError::parse(
                path,
                Location::File,
                "a 'vertex' element (or an element with x and y properties)",
                format!("elements [{}]", names.join(", ")),
            )
        })?;
    let e = &header.elements[element];
    let scalar_index = |name: &str| -> Result<Option<usize>, CloudError> {
        match e.property_index(name) {
            None => Ok(None),
            Some(i) => match e.properties[i].kind {
                Kind::Scalar(_) => Ok(Some(i)),
                Kind::List { .. } => Err(CloudError::parse(
                    path,
                    Location::File,
                    format!("property '{name}' of element '{}' to be a scalar", e.name),
                    "a list property",
                )),
            },
        }
    };
    let missing = |name: &str| {
        let props: Vec<_> = e.properties.iter().map(|p| p.name.as_str()).collect();
        CloudError::parse(
            path,
            Location::File,
            format!("a property '{name}' in element '{}'", e.name),
            format!("properties [{}]", props.join(", ")),
        )
    };
    let x = scalar_index("x")?.ok_or_else(|| missing("x"))?;
    let y = scalar_index("y")?.ok_or_else(|| missing("y"))?;
    let z = scalar_index("z")?;
    let attributes = (0..e.properties.len())
        .filter(|&i| i != x && i != y && Some(i) != z)
        .filter(|&i| matches!(e.properties[i].kind, Kind::Scalar(_)))
        .collect();
    Ok(Layout {
        element,
        x,
        y,
        z,
        attributes,
    })
}

/// Reads a PLY file (see the module docs).
pub(crate) fn read<R: BufRead + Seek>(
    path: &Path,
    mut reader: R,
    file_len: u64,
    settings: &ReaderSettings,
) -> Result<FormatRead, CloudError> {
    let header = parse_header(path, &mut reader)?;
    let layout = layout(path, &header)?;
    let element = &header.elements[layout.element];
    let attribute_names: Vec<String> = layout
        .attributes
        .iter()
        .map(|&i| element.properties[i].name.clone())
        .collect();
    let mut warnings = Vec::new();
    if layout.z.is_none() {
        warnings.push(format!(
            "element '{}' has no z property; z is taken as 0 for every point",
            element.name
        ));
    }
    let body_len = file_len.saturating_sub(header.body_offset);
    let (builder, tail) = match header.encoding {
        Encoding::Ascii => read_ascii_body(
            path,
            &mut reader,
            &header,
            &layout,
            &attribute_names,
            body_len,
            settings,
        )?,
        Encoding::BinaryLittleEndian | Encoding::BinaryBigEndian => read_binary_body(
            path,
            &mut reader,
            &header,
            &layout,
            &attribute_names,
            file_len,
            settings,
        )?,
    };
    warnings.extend(tail);
    let (cloud, dropped_non_finite) = builder.finish();
    Ok(FormatRead {
        cloud,
        flavour: header.encoding.name().to_string(),
        declared: Some(element.count),
        attribute_names,
        dropped_non_finite,
        dropped_invalid: 0,
        warnings,
    })
}

fn read_binary_body(
    path: &Path,
    reader: &mut (impl BufRead + Seek),
    header: &Header,
    layout: &Layout,
    attribute_names: &[String],
    file_len: u64,
    settings: &ReaderSettings,
) -> Result<(CloudBuilder, Option<String>), CloudError> {
    let big = header.encoding == Encoding::BinaryBigEndian;
    let mut pos = header.body_offset;
    for element in &header.elements[..layout.element] {
        skip_binary_element(path, reader, element, big, &mut pos, file_len)?;
    }
    let element = &header.elements[layout.element];
    let truncated = |pos: u64, row: u64| {
        CloudError::parse(
            path,
            Location::Byte(pos),
            format!(
                "{} '{}' records (the header's count)",
                element.count, element.name
            ),
            format!("the file ends after record {row}"),
        )
    };
    let Some(stride) = element.fixed_stride() else {
        // Rare: list properties inside the point element; decode row by row.
        let builder = read_binary_rows_with_lists(
            path,
            reader,
            element,
            layout,
            attribute_names,
            big,
            pos,
            file_len,
            settings,
        )?;
        return Ok((builder, None));
    };
    let needed = element.count.checked_mul(stride as u64);
    let available = file_len.saturating_sub(pos);
    match needed {
        Some(n) if n <= available => {}
        _ => {
            let whole_rows = available / stride.max(1) as u64;
            return Err(truncated(pos + whole_rows * stride as u64, whole_rows));
        }
    }
    let offsets: Vec<(usize, Scalar)> = {
        let mut acc = 0;
        element
            .properties
            .iter()
            .map(|p| {
                let Kind::Scalar(s) = p.kind else {
                    unreachable!("fixed stride")
                };
                let o = acc;
                acc += s.size();
                (o, s)
            })
            .collect()
    };
    let (ox, tx) = offsets[layout.x];
    let (oy, ty) = offsets[layout.y];
    let z = layout.z.map(|i| offsets[i]);
    let attrs: Vec<(usize, Scalar)> = layout.attributes.iter().map(|&i| offsets[i]).collect();
    let count = element.count as usize;
    let mut builder = CloudBuilder::new(
        settings.scale_to_mm,
        attribute_names,
        settings.keep_attributes,
        count,
    );
    let mut buf = vec![0u8; CHUNK_ROWS.min(count.max(1)) * stride];
    let mut done = 0usize;
    while done < count {
        let rows = CHUNK_ROWS.min(count - done);
        let chunk = &mut buf[..rows * stride];
        reader
            .read_exact(chunk)
            .map_err(|_| truncated(pos, done as u64))?;
        for row in chunk.chunks_exact(stride) {
            let x = tx.decode(&row[ox..], big);
            let y = ty.decode(&row[oy..], big);
            let zv = z.map_or(0.0, |(o, t)| t.decode(&row[o..], big));
            builder.push(
                x,
                y,
                zv,
                attrs.iter().map(|&(o, t)| t.decode(&row[o..], big)),
            );
        }
        done += rows;
        pos += chunk.len() as u64;
    }
    let later = &header.elements[layout.element + 1..];
    let remaining = file_len.saturating_sub(pos);
    Ok((
        builder,
        tail_warning(element, later, remaining, Tail::Binary),
    ))
}

/// How the part of a PLY body after the points is counted.
#[derive(Clone, Copy)]
enum Tail {
    /// In bytes, against the size of the declared records (a minimum where they hold lists).
    Binary,
    /// In non-blank lines, one per declared row.
    Ascii,
}

/// A warning when the part of the body after the points — `remaining` bytes or lines (`tail`)
/// — cannot hold the `later` elements the header declares, or holds more than they need.
fn tail_warning(points: &Element, later: &[Element], remaining: u64, tail: Tail) -> Option<String> {
    let (row, unit) = match tail {
        Tail::Binary => ("record", "bytes"),
        Tail::Ascii => ("row", "lines"),
    };
    // Each binary row needs at least its scalars and its lists' counts; an ascii row one line.
    let min_row = |e: &Element| -> u64 {
        match tail {
            Tail::Ascii => 1,
            Tail::Binary => e
                .properties
                .iter()
                .map(|p| match p.kind {
                    Kind::Scalar(s) => s.size() as u64,
                    Kind::List { count, .. } => count.size() as u64,
                })
                .sum(),
        }
    };
    let needed = later
        .iter()
        .map(|e| e.count.saturating_mul(min_row(e)))
        .fold(0u64, u64::saturating_add);
    let exact = matches!(tail, Tail::Ascii) || later.iter().all(|e| e.fixed_stride().is_some());
    let names = || {
        later
            .iter()
            .map(|e| format!("{} '{}'", e.count, e.name))
            .collect::<Vec<_>>()
            .join(", ")
    };
    if remaining < needed {
        Some(format!(
            "the header declares {} after the {} '{}' {row}s, but only {remaining} {unit} follow them: the file is cut short after the points (the points are complete)",
            names(),
            points.count,
            points.name
        ))
    } else if exact && remaining > needed {
        Some(format!(
            "{} {unit} follow the last {row} the header declares ({} '{}'{}): the header's counts may be wrong, and only the declared {row}s were read",
            remaining - needed,
            points.count,
            points.name,
            if later.is_empty() { String::new() } else { format!(", then {}", names()) }
        ))
    } else {
        None
    }
}

/// Reads exactly `n` bytes at `*pos` into `buf`, or reports where the file ended.
fn read_exact_at(
    path: &Path,
    reader: &mut impl Read,
    buf: &mut [u8],
    pos: &mut u64,
    what: impl Fn() -> String,
) -> Result<(), CloudError> {
    reader.read_exact(buf).map_err(|e| {
        if e.kind() == std::io::ErrorKind::UnexpectedEof {
            CloudError::parse(path, Location::Byte(*pos), what(), "the end of the file")
        } else {
            CloudError::io(path, e)
        }
    })?;
    *pos += buf.len() as u64;
    Ok(())
}

/// Reads one binary row of `element` into `values` (scalars only; lists are skipped).
fn read_binary_row(
    path: &Path,
    reader: &mut impl Read,
    element: &Element,
    big: bool,
    pos: &mut u64,
    file_len: u64,
    values: &mut Vec<f64>,
) -> Result<(), CloudError> {
    let mut scratch = [0u8; 8];
    values.clear();
    for p in &element.properties {
        // Built only when an error needs it: this runs for every property of every row.
        let what = || format!("property '{}' of element '{}'", p.name, element.name);
        match p.kind {
            Kind::Scalar(s) => {
                read_exact_at(path, reader, &mut scratch[..s.size()], pos, what)?;
                values.push(s.decode(&scratch, big));
            }
            Kind::List { count, item } => {
                read_exact_at(path, reader, &mut scratch[..count.size()], pos, what)?;
                let n = count.decode(&scratch, big);
                if n < 0.0 {
                    return Err(CloudError::parse(
                        path,
                        Location::Byte(*pos),
                        format!("a non-negative list length for {}", what()),
                        format!("{n}"),
                    ));
                }
                let skip = n as u64 * item.size() as u64;
                if *pos + skip > file_len {
                    return Err(CloudError::parse(
                        path,
                        Location::Byte(*pos),
                        format!("{n} list items of {}", what()),
                        "the end of the file",
                    ));
                }
                std::io::copy(&mut reader.take(skip), &mut std::io::sink())
                    .map_err(|e| CloudError::io(path, e))?;
                *pos += skip;
                values.push(f64::NAN);
            }
        }
    }
    Ok(())
}

fn skip_binary_element(
    path: &Path,
    reader: &mut (impl BufRead + Seek),
    element: &Element,
    big: bool,
    pos: &mut u64,
    file_len: u64,
) -> Result<(), CloudError> {
    if let Some(stride) = element.fixed_stride() {
        let bytes = element.count.checked_mul(stride as u64);
        match bytes {
            Some(b) if *pos + b <= file_len => {
                reader
                    .seek_relative(b as i64)
                    .map_err(|e| CloudError::io(path, e))?;
                *pos += b;
                Ok(())
            }
            _ => Err(CloudError::parse(
                path,
                Location::Byte(*pos),
                format!(
                    "{} '{}' records (the header's count)",
                    element.count, element.name
                ),
                "a shorter file",
            )),
        }
    } else {
        let mut values = Vec::new();
        for _ in 0..element.count {
            read_binary_row(path, reader, element, big, pos, file_len, &mut values)?;
        }
        Ok(())
    }
}

#[allow(clippy::too_many_arguments)]
fn read_binary_rows_with_lists(
    path: &Path,
    reader: &mut (impl BufRead + Seek),
    element: &Element,
    layout: &Layout,
    attribute_names: &[String],
    big: bool,
    mut pos: u64,
    file_len: u64,
    settings: &ReaderSettings,
) -> Result<CloudBuilder, CloudError> {
    // Each row takes at least one byte per property, which bounds the capacity by the file.
    let min_row = element.properties.len().max(1) as u64;
    let capacity = element.count.min(file_len.saturating_sub(pos) / min_row) as usize;
    let mut builder = CloudBuilder::new(
        settings.scale_to_mm,
        attribute_names,
        settings.keep_attributes,
        capacity,
    );
    let mut values = Vec::new();
    for _ in 0..element.count {
        read_binary_row(path, reader, element, big, &mut pos, file_len, &mut values)?;
        push_row(&mut builder, layout, &values);
    }
    Ok(builder)
}

#[inline]
fn push_row(builder: &mut CloudBuilder, layout: &Layout, values: &[f64]) {
    builder.push(
        values[layout.x],
        values[layout.y],
        layout.z.map_or(0.0, |i| values[i]),
        layout.attributes.iter().map(|&i| values[i]),
    );
}

/// Next non-blank body line as text, with its 1-based line number; `None` at the end of file.
fn next_ascii_line<'a>(
    path: &Path,
    reader: &mut impl BufRead,
    buf: &'a mut Vec<u8>,
    line_no: &mut u64,
) -> Result<Option<&'a str>, CloudError> {
    loop {
        let n = read_line(reader, buf).map_err(|e| CloudError::io(path, e))?;
        if n == 0 {
            return Ok(None);
        }
        *line_no += 1;
        if buf.iter().all(|b| b.is_ascii_whitespace()) {
            continue;
        }
        break;
    }
    match std::str::from_utf8(buf) {
        Ok(s) => Ok(Some(s)),
        Err(e) => Err(CloudError::parse(
            path,
            Location::Line(*line_no),
            "ASCII text",
            format!(
                "the non-UTF-8 bytes {}",
                show_bytes(&buf[e.valid_up_to()..], 8)
            ),
        )),
    }
}

/// Parses one ascii row of `element` into `values` (lists contribute NaN and are skipped).
fn parse_ascii_row(
    path: &Path,
    line: &str,
    line_no: u64,
    element: &Element,
    values: &mut Vec<f64>,
) -> Result<(), CloudError> {
    values.clear();
    let mut tokens = line.split_ascii_whitespace();
    let mut column = 0usize;
    for (pi, p) in element.properties.iter().enumerate() {
        let mut next_number = |what: &str| -> Result<f64, CloudError> {
            let tok = tokens
                .next()
                .ok_or_else(|| short_row(path, line_no, element, pi, column))?;
            column += 1;
            tok.parse::<f64>().map_err(|_| {
                CloudError::parse(
                    path,
                    Location::Line(line_no),
                    format!("a number for {what} '{}' in column {column}", p.name),
                    format!("'{tok}'"),
                )
            })
        };
        match p.kind {
            Kind::Scalar(_) => values.push(next_number("property")?),
            Kind::List { .. } => {
                let n = next_number("the length of list")?;
                if !(n >= 0.0 && n.fract() == 0.0) {
                    return Err(CloudError::parse(
                        path,
                        Location::Line(line_no),
                        format!("a whole list length for '{}'", p.name),
                        format!("{n}"),
                    ));
                }
                for _ in 0..n as u64 {
                    tokens
                        .next()
                        .ok_or_else(|| short_row(path, line_no, element, pi, column))?;
                    column += 1;
                }
                values.push(f64::NAN);
            }
        }
    }
    Ok(())
}

fn short_row(
    path: &Path,
    line_no: u64,
    element: &Element,
    property: usize,
    found: usize,
) -> CloudError {
    CloudError::parse(
        path,
        Location::Line(line_no),
        format!(
            "{} values for a row of element '{}' (property '{}' is missing)",
            element.properties.len(),
            element.name,
            element.properties[property].name
        ),
        format!("{found} values"),
    )
}

fn read_ascii_body(
    path: &Path,
    reader: &mut (impl BufRead + Seek),
    header: &Header,
    layout: &Layout,
    attribute_names: &[String],
    body_len: u64,
    settings: &ReaderSettings,
) -> Result<(CloudBuilder, Option<String>), CloudError> {
    let mut line_no = header.lines;
    let mut buf = Vec::new();
    let mut values = Vec::new();
    let ended = |line_no: u64, element: &Element, row: u64| {
        CloudError::parse(
            path,
            Location::Line(line_no + 1),
            format!(
                "{} '{}' rows (the header's count)",
                element.count, element.name
            ),
            format!("the end of the file after {row} rows"),
        )
    };
    for element in &header.elements[..layout.element] {
        for row in 0..element.count {
            if next_ascii_line(path, reader, &mut buf, &mut line_no)?.is_none() {
                return Err(ended(line_no, element, row));
            }
        }
    }
    let element = &header.elements[layout.element];
    // Each ascii row takes at least two bytes per property, which bounds the capacity.
    let min_row = 2 * element.properties.len().max(1) as u64;
    let capacity = element.count.min(body_len / min_row) as usize;
    let mut builder = CloudBuilder::new(
        settings.scale_to_mm,
        attribute_names,
        settings.keep_attributes,
        capacity,
    );
    for row in 0..element.count {
        let Some(line) = next_ascii_line(path, reader, &mut buf, &mut line_no)? else {
            return Err(ended(line_no, element, row));
        };
        parse_ascii_row(path, line, line_no, element, &mut values)?;
        push_row(&mut builder, layout, &values);
    }
    let mut remaining = 0u64;
    while next_ascii_line(path, reader, &mut buf, &mut line_no)?.is_some() {
        remaining += 1;
    }
    let later = &header.elements[layout.element + 1..];
    Ok((
        builder,
        tail_warning(element, later, remaining, Tail::Ascii),
    ))
}

/// `cloud` as binary little-endian PLY with double x, y, z (mm) and one double property per
/// attribute.
pub(crate) fn encode(cloud: &PointCloud) -> Vec<u8> {
    let mut head = String::from(
        "ply\nformat binary_little_endian 1.0\ncomment written by flangecal\ncomment units mm\n",
    );
    head.push_str(&format!(
        "element vertex {}\nproperty double x\nproperty double y\nproperty double z\n",
        cloud.len()
    ));
    for a in &cloud.attributes {
        head.push_str(&format!("property double {}\n", sanitize_name(&a.name)));
    }
    head.push_str("end_header\n");
    with_f64_rows(head, cloud)
}

/// `head`, then one row per point of x, y, z and every attribute as little-endian f64 (the
/// binary body of both the PLY and the PCD writer).
pub(crate) fn with_f64_rows(head: String, cloud: &PointCloud) -> Vec<u8> {
    let mut out = Vec::with_capacity(head.len() + 8 * (3 + cloud.attributes.len()) * cloud.len());
    out.extend_from_slice(head.as_bytes());
    for (i, p) in cloud.points.iter().enumerate() {
        for v in [p.x, p.y, p.z] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        for a in &cloud.attributes {
            out.extend_from_slice(&a.values[i].to_le_bytes());
        }
    }
    out
}

/// A property or field name without white space (which would break the header line).
pub(crate) fn sanitize_name(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| if c.is_ascii_graphic() { c } else { '_' })
        .collect();
    if s.is_empty() {
        "unnamed".into()
    } else {
        s
    }
}
