//! The small CSV tables flangecal reads (pairs, poses): the file read whole, `#` comments and
//! blank lines skipped, fields trimmed, every error naming the file and the line.

use std::path::{Path, PathBuf};

/// Why a CSV table could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum TableError {
    /// The file could not be read.
    #[error("{path}: cannot read: {cause}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        cause: std::io::Error,
    },
    /// A line is malformed.
    #[error("{path}: line {line}: {message}")]
    Line {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: u64,
        /// What is wrong.
        message: String,
    },
}

/// The text of the table at `path`.
pub fn read_text(path: &Path) -> Result<String, TableError> {
    std::fs::read_to_string(path).map_err(|cause| TableError::Io {
        path: path.to_path_buf(),
        cause,
    })
}

/// A [`TableError::Line`] of `path`.
pub fn line_error(path: &Path, line: u64, message: String) -> TableError {
    TableError::Line {
        path: path.to_path_buf(),
        line,
        message,
    }
}

/// The non-blank records of `text` (the content of `path`), each with its 1-based line.
pub fn records(path: &Path, text: &str) -> Result<Vec<(u64, csv::StringRecord)>, TableError> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let mut out = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            line_error(path, line, e.to_string())
        })?;
        if record.iter().all(str::is_empty) {
            continue;
        }
        out.push((record.position().map_or(0, |p| p.line()), record));
    }
    Ok(out)
}

/// The finite number in `field`, the column `column` of line `line` of `path`.
pub fn number(path: &Path, line: u64, column: &str, field: &str) -> Result<f64, TableError> {
    field
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| {
            line_error(
                path,
                line,
                format!("expected a finite number for '{column}', found '{field}'"),
            )
        })
}
