//! The JSON documents flangecal writes and reads back, as typed structs: each serialises with
//! `"schema": "flangecal.<kind>/<version>"` first and is read back through [`read`], which
//! checks the schema name and version before anything else and names the file, line and key of
//! any problem. The CLI and the tests read documents only through here.

mod calibration;
mod commands;
mod handeye;
mod results;

pub use calibration::{CalibrationDoc, PositionDoc, UncertaintyDoc};
pub use commands::{ApplyDoc, ConvertDoc, DemoDoc, ExportDoc, Headline, InfoDoc};
pub use handeye::{
    ConvergenceDoc, ConvergencePointDoc, HandEyeDoc, HandEyeResidualDoc, HandEyeResultDoc,
    HandEyeUncertaintyDoc, PoseBasedDoc, PoseMethodDoc, RotationSpreadDoc,
};
pub use results::{RingDoc, StudyDoc, TcpDoc};

use serde::{de::DeserializeOwned, Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A document kind: its schema name and the version this build writes and reads.
pub trait Document: Serialize + DeserializeOwned {
    /// The kind (`calibration`, `study`, …): the schema is `flangecal.<KIND>/<VERSION>`.
    const KIND: &'static str;
    /// The version written and read.
    const VERSION: u32 = 1;

    /// The schema string, `flangecal.<KIND>/<VERSION>`.
    fn schema() -> String {
        format!("flangecal.{}/{}", Self::KIND, Self::VERSION)
    }
}

/// Why a document could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SchemaError {
    /// The file could not be read.
    #[error("{path}: cannot read: {cause}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        cause: std::io::Error,
    },
    /// The text is not JSON, or a key has the wrong type or is missing.
    #[error("{path}: line {line}, column {column}: {message}")]
    Json {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The parser's message (names the key).
        message: String,
    },
    /// A JSON document of another kind, or none of flangecal's.
    #[error("{path}: {found}, not a {expected} document{hint}")]
    WrongKind {
        /// The file.
        path: PathBuf,
        /// What its schema says.
        found: String,
        /// The schema expected.
        expected: String,
        /// Which command writes the expected kind.
        hint: String,
    },
    /// A newer version of the right kind.
    #[error("{path}: schema {found} was written by a newer flangecal; this one reads {expected}")]
    Version {
        /// The file.
        path: PathBuf,
        /// Its schema.
        found: String,
        /// The schema this build reads.
        expected: String,
    },
    /// The document parses but its content is not usable.
    #[error("{path}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong, naming the key.
        message: String,
    },
}

impl SchemaError {
    fn json(path: &Path, e: serde_json::Error) -> Self {
        SchemaError::Json {
            path: path.to_path_buf(),
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        }
    }
}

/// The `schema` key alone, read before the whole document.
#[derive(Deserialize)]
struct Header {
    schema: Option<SchemaField>,
}

/// The `schema` key's value: a string, or anything else (reported as not a schema).
#[derive(Deserialize)]
#[serde(untagged)]
enum SchemaField {
    Text(String),
    Other(serde::de::IgnoredAny),
}

/// Parses `text` (the content of `path`) as a document of kind `D`.
pub fn parse<D: Document>(path: &Path, text: &str) -> Result<D, SchemaError> {
    let header: Header = serde_json::from_str(text).map_err(|e| SchemaError::json(path, e))?;
    let expected = D::schema();
    let found = match &header.schema {
        Some(SchemaField::Text(s)) => s.clone(),
        Some(SchemaField::Other(_)) => "a \"schema\" that is not a string".into(),
        None => "a JSON document without \"schema\"".into(),
    };
    if found != expected {
        let prefix = format!("flangecal.{}/", D::KIND);
        if let Some(v) = found.strip_prefix(&prefix) {
            if v.parse::<u32>().is_ok_and(|v| v > D::VERSION) {
                return Err(SchemaError::Version {
                    path: path.to_path_buf(),
                    found,
                    expected,
                });
            }
        }
        let found = if found.starts_with("flangecal.") {
            format!("a {found} document")
        } else {
            found
        };
        return Err(SchemaError::WrongKind {
            path: path.to_path_buf(),
            found,
            expected,
            hint: writer_hint(D::KIND),
        });
    }
    serde_json::from_str(text).map_err(|e| SchemaError::json(path, e))
}

/// Which command writes documents of `kind`.
fn writer_hint(kind: &str) -> String {
    match kind {
        "calibration" => {
            " (`flangecal calibrate SESSION --out DIR` writes DIR/calibration.json)".into()
        }
        "study" => " (`flangecal study INPUT --out DIR` writes DIR/study.json)".into(),
        "ring" => " (`flangecal ring CLOUDS --out DIR` writes DIR/ring.json)".into(),
        "tcp" => " (`flangecal tcp CLOUD --json` writes it)".into(),
        "truth" => " (`flangecal simulate --out DIR` writes DIR/truth.json)".into(),
        _ => String::new(),
    }
}

/// Reads the document of kind `D` at `path`.
pub fn read<D: Document>(path: &Path) -> Result<D, SchemaError> {
    let text = std::fs::read_to_string(path).map_err(|cause| SchemaError::Io {
        path: path.to_path_buf(),
        cause,
    })?;
    parse(path, &text)
}

/// The document as pretty-printed JSON with a final newline.
pub fn to_json<D: Document>(doc: &D) -> String {
    serde_json::to_string_pretty(doc).expect("documents serialise") + "\n"
}
