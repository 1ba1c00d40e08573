//! Typed errors of the cloud readers and writers. Every variant names the file and, where it
//! applies, the place in it (line, byte offset or record) and what was expected there, so the
//! binary can print one line a person can act on.

use std::fmt;
use std::path::PathBuf;

/// Where in a file a problem was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// 1-based line number of a text file or text header.
    Line(u64),
    /// 0-based byte offset into the file.
    Byte(u64),
    /// 0-based record (point) index.
    Record(u64),
    /// The file as a whole (its header or structure).
    File,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Line(n) => write!(f, "line {n}"),
            Location::Byte(n) => write!(f, "byte offset {n}"),
            Location::Record(n) => write!(f, "record {n}"),
            Location::File => write!(f, "file"),
        }
    }
}

/// Errors of reading or writing a point-cloud file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CloudError {
    /// The file could not be opened or read by the operating system.
    #[error("{path}: cannot read: {cause}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said (in the message, so not also a `source`).
        cause: std::io::Error,
    },
    /// The path names a directory.
    #[error("{path}: is a directory, expected a point-cloud file")]
    IsDirectory {
        /// The path.
        path: PathBuf,
    },
    /// The file holds no byte at all.
    #[error("{path}: file is empty (0 bytes), expected a point cloud")]
    Empty {
        /// The file.
        path: PathBuf,
    },
    /// Neither the content nor the extension says which format the file is.
    #[error("{path}: unknown format: {reason}")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
        /// What was looked at and why it did not match.
        reason: String,
    },
    /// The content does not follow the format at the given place.
    #[error("{path}: {at}: expected {expected}, found {found}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// Where the problem is.
        at: Location,
        /// What the format requires there.
        expected: String,
        /// What the file holds there.
        found: String,
    },
    /// A third-party format library refused the file.
    #[error("{path}: not a readable {format} file: {message}")]
    Library {
        /// The file.
        path: PathBuf,
        /// The format the library reads.
        format: &'static str,
        /// The library's message.
        message: String,
    },
    /// Reading worked but no finite point is left.
    #[error("{path}: no finite point in the file ({dropped} records dropped as non-finite or invalid); a cloud needs at least one point")]
    NoPoints {
        /// The file.
        path: PathBuf,
        /// How many records were dropped.
        dropped: u64,
    },
    /// A requested option does not fit the file (e.g. `--scan 3` of a 2-scan E57).
    #[error("{path}: {message}")]
    Option {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The output could not be written (or exists and overwriting was not allowed).
    #[error(transparent)]
    Write(#[from] super::atomic::WriteError),
}

impl CloudError {
    /// Shorthand for a [`CloudError::Parse`].
    pub(crate) fn parse(
        path: &std::path::Path,
        at: Location,
        expected: impl Into<String>,
        found: impl Into<String>,
    ) -> Self {
        CloudError::Parse {
            path: path.to_path_buf(),
            at,
            expected: expected.into(),
            found: found.into(),
        }
    }

    /// Shorthand for a [`CloudError::Io`].
    pub(crate) fn io(path: &std::path::Path, cause: std::io::Error) -> Self {
        CloudError::Io {
            path: path.to_path_buf(),
            cause,
        }
    }
}

/// Shows at most `max` bytes of `bytes` for an error message, printable ASCII kept and every other
/// byte as `\xNN`.
pub(crate) fn show_bytes(bytes: &[u8], max: usize) -> String {
    let bytes = bytes.trim_ascii_end();
    let mut s = String::from("'");
    for &b in bytes.iter().take(max) {
        if (0x20..0x7f).contains(&b) && b != b'\'' {
            s.push(b as char);
        } else {
            s.push_str(&format!("\\x{b:02x}"));
        }
    }
    s.push('\'');
    if bytes.len() > max {
        s.push('…');
    }
    s
}
