//! PCD (Point Cloud Library) reader and writer: header versions .5 to 0.7, `DATA ascii`,
//! `binary` and `binary_compressed` (LZF, field-major). Fields `x`, `y`, `z` (any case) give the
//! points; other single-count fields become attributes. The VIEWPOINT (sensor pose) is reported
//! by PCL but not applied to points by it, and flangecal does the same. Writes `DATA binary`
//! with double fields.

use super::builder::CloudBuilder;
use super::error::show_bytes;
use super::{CloudError, FormatRead, Location, ReaderSettings};
use crate::cloud::PointCloud;
use std::io::BufRead;
use std::path::Path;

const MAX_HEADER_LINES: u64 = 1000;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Data {
    Ascii,
    Binary,
    BinaryCompressed,
}

#[derive(Debug, Clone)]
struct Field {
    name: String,
    size: usize,
    kind: u8, // b'F', b'I' or b'U'
    count: usize,
}

impl Field {
    fn bytes(&self) -> usize {
        self.size * self.count
    }

    /// Decodes element 0 of this field from `b` (little endian).
    #[inline]
    fn decode(&self, b: &[u8]) -> f64 {
        macro_rules! num {
            ($t:ty, $n:expr) => {{
                let mut a = [0u8; $n];
                a.copy_from_slice(&b[..$n]);
                <$t>::from_le_bytes(a) as f64
            }};
        }
        match (self.kind, self.size) {
            (b'F', 4) => num!(f32, 4),
            (b'F', 8) => num!(f64, 8),
            (b'I', 1) => b[0] as i8 as f64,
            (b'I', 2) => num!(i16, 2),
            (b'I', 4) => num!(i32, 4),
            (b'I', 8) => num!(i64, 8),
            (b'U', 1) => b[0] as f64,
            (b'U', 2) => num!(u16, 2),
            (b'U', 4) => num!(u32, 4),
            (b'U', 8) => num!(u64, 8),
            _ => unreachable!("checked when the header was parsed"),
        }
    }
}

struct Header {
    fields: Vec<Field>,
    points: u64,
    data: Data,
    version: String,
    body_offset: u64,
    lines: u64,
}

fn parse_header(path: &Path, reader: &mut impl BufRead) -> Result<Header, CloudError> {
    let mut names: Option<Vec<String>> = None;
    let mut sizes: Option<Vec<usize>> = None;
    let mut types: Option<Vec<u8>> = None;
    let mut counts: Option<Vec<usize>> = None;
    let (mut width, mut height, mut points): (Option<u64>, Option<u64>, Option<u64>) =
        (None, None, None);
    let mut version = String::from("unknown");
    let mut buf = Vec::new();
    let mut offset = 0u64;
    let mut line_no = 0u64;
    let data = loop {
        buf.clear();
        let n = reader
            .read_until(b'\n', &mut buf)
            .map_err(|e| CloudError::io(path, e))?;
        line_no += 1;
        if n == 0 || line_no > MAX_HEADER_LINES {
            return Err(CloudError::parse(
                path,
                Location::Line(line_no),
                "a 'DATA ascii|binary|binary_compressed' line ending the PCD header",
                if n == 0 {
                    "the end of the file"
                } else {
                    "more than 1000 header lines"
                },
            ));
        }
        offset += n as u64;
        let at = Location::Line(line_no);
        let text = std::str::from_utf8(&buf).map_err(|_| {
            CloudError::parse(
                path,
                at,
                "a PCD header line of ASCII text",
                show_bytes(&buf, 24),
            )
        })?;
        let text = text.trim();
        if text.is_empty() || text.starts_with('#') {
            continue;
        }
        let mut tokens = text.split_ascii_whitespace();
        let key = tokens.next().unwrap_or("");
        let rest: Vec<&str> = tokens.collect();
        let numbers = |what: &str| -> Result<Vec<usize>, CloudError> {
            rest.iter()
                .map(|t| {
                    t.parse::<usize>().map_err(|_| {
                        CloudError::parse(
                            path,
                            at,
                            format!("whole numbers after {what}"),
                            format!("'{t}'"),
                        )
                    })
                })
                .collect()
        };
        let one = |what: &str| -> Result<u64, CloudError> {
            match rest.as_slice() {
                [t] => t.parse::<u64>().map_err(|_| {
                    CloudError::parse(
                        path,
                        at,
                        format!("a whole number after {what}"),
                        format!("'{t}'"),
                    )
                }),
                _ => Err(CloudError::parse(
                    path,
                    at,
                    format!("one number after {what}"),
                    format!("'{text}'"),
                )),
            }
        };
        match key.to_ascii_uppercase().as_str() {
            "VERSION" => version = rest.first().map(|s| s.to_string()).unwrap_or_default(),
            "FIELDS" | "COLUMNS" => names = Some(rest.iter().map(|s| s.to_string()).collect()),
            "SIZE" => sizes = Some(numbers("SIZE")?),
            "TYPE" => {
                let t: Result<Vec<u8>, _> = rest.iter().map(|t| match *t {
                    "F" | "f" => Ok(b'F'),
                    "I" | "i" => Ok(b'I'),
                    "U" | "u" => Ok(b'U'),
                    other => Err(CloudError::parse(path, at, "field types F, I or U", format!("'{other}'"))),
                }).collect();
                types = Some(t?);
            }
            "COUNT" => counts = Some(numbers("COUNT")?),
            "WIDTH" => width = Some(one("WIDTH")?),
            "HEIGHT" => height = Some(one("HEIGHT")?),
            "POINTS" => points = Some(one("POINTS")?),
            "VIEWPOINT" => {}
            "DATA" => {
                break match rest.first().map(|s| s.to_ascii_lowercase()).as_deref() {
                    Some("ascii") => Data::Ascii,
                    Some("binary") => Data::Binary,
                    Some("binary_compressed") => Data::BinaryCompressed,
                    _ => return Err(CloudError::parse(path, at, "DATA ascii, binary or binary_compressed", format!("'{text}'"))),
                };
            }
            other => return Err(CloudError::parse(path, at, "a PCD header keyword (VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, VIEWPOINT, POINTS, DATA)", format!("'{other}'"))),
        }
    };
    let names = names.ok_or_else(|| {
        CloudError::parse(
            path,
            Location::File,
            "a FIELDS line in the PCD header",
            "none",
        )
    })?;
    let n = names.len();
    let sizes = sizes.unwrap_or_else(|| vec![4; n]);
    let types = types.unwrap_or_else(|| vec![b'F'; n]);
    let counts = counts.unwrap_or_else(|| vec![1; n]);
    if sizes.len() != n || types.len() != n || counts.len() != n {
        return Err(CloudError::parse(
            path,
            Location::File,
            format!("SIZE, TYPE and COUNT with one entry per field ({n} fields)"),
            format!(
                "{} sizes, {} types, {} counts",
                sizes.len(),
                types.len(),
                counts.len()
            ),
        ));
    }
    let mut fields = Vec::with_capacity(n);
    for i in 0..n {
        let ok = matches!(
            (types[i], sizes[i]),
            (b'F', 4 | 8) | (b'I' | b'U', 1 | 2 | 4 | 8)
        );
        if !ok {
            return Err(CloudError::parse(
                path,
                Location::File,
                format!(
                    "a size of 4 or 8 for float field '{}' (1, 2, 4 or 8 for integers)",
                    names[i]
                ),
                format!("type {} size {}", types[i] as char, sizes[i]),
            ));
        }
        if counts[i] == 0 || counts[i] > 1 << 20 {
            return Err(CloudError::parse(
                path,
                Location::File,
                format!("a COUNT from 1 to 1048576 for field '{}'", names[i]),
                format!("{}", counts[i]),
            ));
        }
        fields.push(Field {
            name: names[i].clone(),
            size: sizes[i],
            kind: types[i],
            count: counts[i],
        });
    }
    let points = match (points, width, height) {
        (Some(p), Some(w), h) if w.checked_mul(h.unwrap_or(1)) != Some(p) => {
            // PCL refuses such a header too: the organised layout and the count disagree.
            return Err(CloudError::parse(
                path,
                Location::File,
                "POINTS equal to WIDTH × HEIGHT",
                format!("POINTS {p}, WIDTH {w}, HEIGHT {}", h.unwrap_or(1)),
            ));
        }
        (Some(p), _, _) => p,
        (None, Some(w), h) => w.checked_mul(h.unwrap_or(1)).ok_or_else(|| {
            CloudError::parse(
                path,
                Location::File,
                "WIDTH × HEIGHT that fits 64 bits",
                "an overflow",
            )
        })?,
        (None, None, _) => {
            return Err(CloudError::parse(
                path,
                Location::File,
                "a POINTS or WIDTH line in the PCD header",
                "neither",
            ))
        }
    };
    Ok(Header {
        fields,
        points,
        data,
        version,
        body_offset: offset,
        lines: line_no,
    })
}

/// Reads a PCD file (see the module docs).
pub(crate) fn read<R: BufRead>(
    path: &Path,
    mut reader: R,
    file_len: u64,
    settings: &ReaderSettings,
) -> Result<FormatRead, CloudError> {
    let header = parse_header(path, &mut reader)?;
    let find = |name: &str| {
        header
            .fields
            .iter()
            .position(|f| f.name.eq_ignore_ascii_case(name))
    };
    let missing = |name: &str| {
        let names: Vec<_> = header.fields.iter().map(|f| f.name.as_str()).collect();
        CloudError::parse(
            path,
            Location::File,
            format!("a field '{name}'"),
            format!("FIELDS {}", names.join(" ")),
        )
    };
    let xi = find("x").ok_or_else(|| missing("x"))?;
    let yi = find("y").ok_or_else(|| missing("y"))?;
    let zi = find("z").ok_or_else(|| missing("z"))?;
    let attrs: Vec<usize> = (0..header.fields.len())
        .filter(|&i| {
            i != xi
                && i != yi
                && i != zi
                && header.fields[i].count == 1
                && header.fields[i].name != "_"
        })
        .collect();
    let attribute_names: Vec<String> = attrs
        .iter()
        .map(|&i| header.fields[i].name.clone())
        .collect();
    let point_size: usize = header.fields.iter().map(Field::bytes).sum();
    let body_len = file_len.saturating_sub(header.body_offset);
    let flavour = match header.data {
        Data::Ascii => "ascii",
        Data::Binary => "binary",
        Data::BinaryCompressed => "binary_compressed",
    };
    let builder = match header.data {
        Data::Ascii => read_ascii(
            path,
            &mut reader,
            &header,
            [xi, yi, zi],
            &attrs,
            &attribute_names,
            body_len,
            settings,
        )?,
        Data::Binary => {
            let needed = header.points.checked_mul(point_size as u64);
            if needed.is_none_or(|n| n > body_len) {
                let whole = body_len / point_size.max(1) as u64;
                return Err(CloudError::parse(
                    path,
                    Location::Byte(header.body_offset + whole * point_size as u64),
                    format!(
                        "{} points of {point_size} bytes (the header's POINTS)",
                        header.points
                    ),
                    format!("the end of the file after point {whole}"),
                ));
            }
            let mut body = vec![0u8; needed.unwrap_or(0) as usize];
            reader
                .read_exact(&mut body)
                .map_err(|e| CloudError::io(path, e))?;
            let offsets = field_offsets(&header.fields);
            let mut b = CloudBuilder::new(
                settings.scale_to_mm,
                &attribute_names,
                settings.keep_attributes,
                header.points as usize,
            );
            for row in body.chunks_exact(point_size.max(1)) {
                let v = |i: usize| header.fields[i].decode(&row[offsets[i]..]);
                b.push(v(xi), v(yi), v(zi), attrs.iter().map(|&i| v(i)));
            }
            b
        }
        Data::BinaryCompressed => {
            let mut sizes = [0u8; 8];
            reader.read_exact(&mut sizes).map_err(|_| {
                CloudError::parse(
                    path,
                    Location::Byte(header.body_offset),
                    "the compressed and uncompressed sizes (2 × 4 bytes)",
                    "the end of the file",
                )
            })?;
            let compressed = u32::from_le_bytes(sizes[..4].try_into().expect("4 bytes")) as u64;
            let uncompressed = u32::from_le_bytes(sizes[4..].try_into().expect("4 bytes")) as u64;
            let expected = header.points.checked_mul(point_size as u64);
            if expected != Some(uncompressed) {
                return Err(CloudError::parse(
                    path,
                    Location::Byte(header.body_offset + 4),
                    format!(
                        "an uncompressed size of {} points × {point_size} bytes",
                        header.points
                    ),
                    format!("{uncompressed} bytes"),
                ));
            }
            if compressed > body_len.saturating_sub(8) {
                return Err(CloudError::parse(
                    path,
                    Location::Byte(header.body_offset),
                    format!("{compressed} compressed bytes"),
                    format!("{} bytes left in the file", body_len.saturating_sub(8)),
                ));
            }
            // LZF expands at most about 90-fold (a 3-byte back reference copies 264 bytes).
            if uncompressed > compressed.saturating_mul(100) + 1024 {
                return Err(CloudError::parse(
                    path,
                    Location::Byte(header.body_offset + 4),
                    format!("an uncompressed size LZF can reach from {compressed} bytes"),
                    format!("{uncompressed} bytes"),
                ));
            }
            let mut packed = vec![0u8; compressed as usize];
            reader
                .read_exact(&mut packed)
                .map_err(|e| CloudError::io(path, e))?;
            let body = lzf_decompress(&packed, uncompressed as usize).map_err(|msg| {
                CloudError::parse(
                    path,
                    Location::Byte(header.body_offset + 8),
                    "valid LZF-compressed data",
                    msg,
                )
            })?;
            // Field-major: all values of field 0, then all of field 1, …
            let n = header.points as usize;
            let mut starts = Vec::with_capacity(header.fields.len());
            let mut acc = 0usize;
            for f in &header.fields {
                starts.push(acc);
                acc += f.bytes() * n;
            }
            let mut b = CloudBuilder::new(
                settings.scale_to_mm,
                &attribute_names,
                settings.keep_attributes,
                n,
            );
            for p in 0..n {
                let v = |i: usize| {
                    let f = &header.fields[i];
                    f.decode(&body[starts[i] + p * f.bytes()..])
                };
                b.push(v(xi), v(yi), v(zi), attrs.iter().map(|&i| v(i)));
            }
            b
        }
    };
    let (cloud, dropped_non_finite) = builder.finish();
    Ok(FormatRead {
        cloud,
        flavour: format!("PCD {} {flavour}", header.version),
        declared: Some(header.points),
        attribute_names,
        dropped_non_finite,
        dropped_invalid: 0,
        warnings: Vec::new(),
    })
}

fn field_offsets(fields: &[Field]) -> Vec<usize> {
    let mut acc = 0;
    fields
        .iter()
        .map(|f| {
            let o = acc;
            acc += f.bytes();
            o
        })
        .collect()
}

#[allow(clippy::too_many_arguments)]
fn read_ascii(
    path: &Path,
    reader: &mut impl BufRead,
    header: &Header,
    xyz: [usize; 3],
    attrs: &[usize],
    attribute_names: &[String],
    body_len: u64,
    settings: &ReaderSettings,
) -> Result<CloudBuilder, CloudError> {
    // Token index of element 0 of each field.
    let mut first_token = Vec::with_capacity(header.fields.len());
    let mut acc = 0usize;
    for f in &header.fields {
        first_token.push(acc);
        acc += f.count;
    }
    let tokens_per_point = acc;
    let capacity = header
        .points
        .min(body_len / (2 * tokens_per_point.max(1) as u64)) as usize;
    let mut b = CloudBuilder::new(
        settings.scale_to_mm,
        attribute_names,
        settings.keep_attributes,
        capacity,
    );
    let mut buf = Vec::new();
    let mut line_no = header.lines;
    let mut values = Vec::with_capacity(tokens_per_point);
    let mut read_points = 0u64;
    while read_points < header.points {
        buf.clear();
        let n = reader
            .read_until(b'\n', &mut buf)
            .map_err(|e| CloudError::io(path, e))?;
        if n == 0 {
            return Err(CloudError::parse(
                path,
                Location::Line(line_no + 1),
                format!("{} points (the header's POINTS)", header.points),
                format!("the end of the file after {read_points} points"),
            ));
        }
        line_no += 1;
        let at = Location::Line(line_no);
        let text = std::str::from_utf8(&buf).map_err(|e| {
            CloudError::parse(
                path,
                at,
                "text (UTF-8) with numbers",
                format!("the bytes {}", show_bytes(&buf[e.valid_up_to()..], 8)),
            )
        })?;
        let text = text.trim();
        if text.is_empty() {
            continue;
        }
        values.clear();
        for (col, tok) in text.split_ascii_whitespace().enumerate() {
            let v = tok.parse::<f64>().map_err(|_| {
                CloudError::parse(
                    path,
                    at,
                    format!("a number in column {}", col + 1),
                    format!("'{tok}'"),
                )
            })?;
            values.push(v);
        }
        if values.len() < tokens_per_point {
            return Err(CloudError::parse(
                path,
                at,
                format!("{tokens_per_point} values per point (FIELDS × COUNT)"),
                format!("{} values", values.len()),
            ));
        }
        let v = |i: usize| values[first_token[i]];
        b.push(v(xyz[0]), v(xyz[1]), v(xyz[2]), attrs.iter().map(|&i| v(i)));
        read_points += 1;
    }
    Ok(b)
}

/// Decompresses LZF data (the liblzf format PCL uses) to exactly `out_len` bytes.
fn lzf_decompress(input: &[u8], out_len: usize) -> Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(out_len);
    let mut i = 0usize;
    while i < input.len() {
        let ctrl = input[i] as usize;
        i += 1;
        if ctrl < 32 {
            let len = ctrl + 1;
            let lit = input.get(i..i + len).ok_or_else(|| {
                format!("a literal run of {len} bytes past the end of the data at {i}")
            })?;
            if out.len() + len > out_len {
                return Err(format!("more than the {out_len} bytes the header declares"));
            }
            out.extend_from_slice(lit);
            i += len;
        } else {
            let mut len = ctrl >> 5;
            if len == 7 {
                len += *input.get(i).ok_or("a truncated back reference")? as usize;
                i += 1;
            }
            len += 2;
            let low = *input.get(i).ok_or("a truncated back reference")? as usize;
            i += 1;
            let back = ((ctrl & 0x1f) << 8) + low + 1;
            if back > out.len() {
                return Err(format!(
                    "a back reference {back} bytes before the start of the output"
                ));
            }
            if out.len() + len > out_len {
                return Err(format!("more than the {out_len} bytes the header declares"));
            }
            let start = out.len() - back;
            for k in 0..len {
                let byte = out[start + k];
                out.push(byte);
            }
        }
    }
    if out.len() != out_len {
        return Err(format!(
            "{} bytes where the header declares {out_len}",
            out.len()
        ));
    }
    Ok(out)
}

/// `cloud` as PCD 0.7 `DATA binary` with double fields x, y, z (mm) and attributes.
pub(crate) fn encode(cloud: &PointCloud) -> Vec<u8> {
    let k = 3 + cloud.attributes.len();
    let mut names = vec!["x".to_string(), "y".into(), "z".into()];
    names.extend(
        cloud
            .attributes
            .iter()
            .map(|a| super::ply::sanitize_name(&a.name)),
    );
    let rep = |s: &str| vec![s; k].join(" ");
    let head = format!(
        "# .PCD v0.7 - Point Cloud Data file format (written by flangecal, units mm)\nVERSION 0.7\nFIELDS {}\nSIZE {}\nTYPE {}\nCOUNT {}\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA binary\n",
        names.join(" "), rep("8"), rep("F"), rep("1"), n = cloud.len()
    );
    super::ply::with_f64_rows(head, cloud)
}

#[cfg(test)]
mod tests {
    use super::lzf_decompress;

    #[test]
    fn lzf_literal_and_back_reference() {
        // "abcabcabc": literal "abc" then a back reference of length 6 at distance 3.
        let data = [2, b'a', b'b', b'c', (4 << 5), 2];
        assert_eq!(lzf_decompress(&data, 9).unwrap(), b"abcabcabc");
        assert!(lzf_decompress(&data, 8).is_err());
        assert!(lzf_decompress(&[0x20, 5], 4).is_err());
    }
}
