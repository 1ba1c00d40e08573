//! The pairs CSV that `study` takes: one row per position with its TCP in the scanner frame and
//! as the robot reported it, header `name,sx,sy,sz,rx,ry,rz` (mm). Lines starting with `#` are
//! comments. Every error names the file and the line.

use nalgebra::Point3;
use std::path::Path;

/// The header, as written.
pub const PAIRS_HEADER: [&str; 7] = ["name", "sx", "sy", "sz", "rx", "ry", "rz"];

/// One row of a pairs file.
#[derive(Debug, Clone, PartialEq)]
pub struct PairRow {
    /// The position's name.
    pub name: String,
    /// TCP in the scanner frame (mm).
    pub scanner: Point3<f64>,
    /// TCP in the robot base frame (mm).
    pub robot: Point3<f64>,
}

/// Why a pairs file could not be read.
pub type PairsError = super::table::TableError;

/// True when `text` starts (after comments and blank lines) with the pairs header.
pub fn looks_like_pairs(text: &str) -> bool {
    text.lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .is_some_and(|l| header_matches(l.split(',')))
}

fn header_matches<'a>(fields: impl Iterator<Item = &'a str>) -> bool {
    let f: Vec<String> = fields.map(|s| s.trim().to_ascii_lowercase()).collect();
    f == PAIRS_HEADER
}

/// Reads the pairs file at `path`.
pub fn read_pairs(path: &Path) -> Result<Vec<PairRow>, PairsError> {
    parse_pairs(path, &super::table::read_text(path)?)
}

/// Parses `text`, the content of the pairs file `path`.
pub fn parse_pairs(path: &Path, text: &str) -> Result<Vec<PairRow>, PairsError> {
    let err = |line: u64, message: String| super::table::line_error(path, line, message);
    let mut header_seen = false;
    let mut out = Vec::new();
    for (line, record) in super::table::records(path, text)? {
        if !header_seen {
            if !header_matches(record.iter()) {
                return Err(err(
                    line,
                    format!(
                        "expected the header '{}', found '{}'",
                        PAIRS_HEADER.join(","),
                        record.iter().collect::<Vec<_>>().join(",")
                    ),
                ));
            }
            header_seen = true;
            continue;
        }
        if record.len() != 7 {
            return Err(err(
                line,
                format!(
                    "expected 7 fields ({}), found {}",
                    PAIRS_HEADER.join(","),
                    record.len()
                ),
            ));
        }
        let name = &record[0];
        if name.is_empty() {
            return Err(err(line, "the name is empty".into()));
        }
        let mut v = [0.0; 6];
        for (k, x) in v.iter_mut().enumerate() {
            *x = super::table::number(path, line, PAIRS_HEADER[k + 1], &record[k + 1])?;
        }
        out.push(PairRow {
            name: name.to_string(),
            scanner: Point3::new(v[0], v[1], v[2]),
            robot: Point3::new(v[3], v[4], v[5]),
        });
    }
    if !header_seen {
        return Err(err(
            1,
            format!("expected the header '{}'", PAIRS_HEADER.join(",")),
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_pairs_and_names_bad_lines() {
        let p = Path::new("pairs.csv");
        let ok = parse_pairs(
            p,
            "# made by hand\nName, sx,sy,sz,rx,ry,rz\np1,1,2,3,4,5,6\n\np2,-1e3,0,0.5,7,8,9\n",
        )
        .unwrap();
        assert_eq!(ok.len(), 2);
        assert_eq!(ok[1].scanner, Point3::new(-1000.0, 0.0, 0.5));
        assert!(looks_like_pairs("# c\nname,sx,sy,sz,rx,ry,rz\n"));
        for (text, needle) in [
            (
                "name,sx,sy,sz,rx,ry,rz\np1,1,2,3,4,5\n",
                "line 2: expected 7 fields",
            ),
            (
                "name,sx,sy,sz,rx,ry,rz\np1,1,2,x,4,5,6\n",
                "line 2: expected a finite number for 'sz'",
            ),
            ("name,sx,sy,sz,rx,ry,rz\np1,1,2,3,4,5,nan\n", "'rz'"),
            ("name,sx,sy,sz,rx,ry,rz\n,1,2,3,4,5,6\n", "name is empty"),
            ("a,b\n", "expected the header"),
            ("", "expected the header"),
        ] {
            let e = parse_pairs(p, text).unwrap_err().to_string();
            assert!(
                e.contains(needle) && e.contains("pairs.csv"),
                "{text:?}: {e}"
            );
        }
    }
}
