//! The documents whose body is one library result: `flangecal.tcp/1` (`tcp --json`),
//! `flangecal.study/1` (study.json), `flangecal.ring/1` (ring.json) and `flangecal.truth/1`
//! (a simulated session's truth.json). Each is `schema`, the input it was made from, then the
//! result's own fields.

use super::Document;
use crate::calib::Study;
use crate::flange::TcpEstimate;
use crate::ring_check::RingCheck;
use crate::sim::Truth;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// `flangecal.tcp/1`: one scan's TCP.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TcpDoc {
    /// `flangecal.tcp/1`.
    pub schema: String,
    /// The cloud measured, as given.
    pub file: PathBuf,
    /// The measurement.
    #[serde(flatten)]
    pub tcp: TcpEstimate,
}

impl Document for TcpDoc {
    const KIND: &'static str = "tcp";
}

impl TcpDoc {
    /// The document of `tcp`, measured in `file`.
    pub fn new(file: PathBuf, tcp: TcpEstimate) -> Self {
        TcpDoc {
            schema: Self::schema(),
            file,
            tcp,
        }
    }
}

/// `flangecal.study/1`: a leave-k-out study.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StudyDoc {
    /// `flangecal.study/1`.
    pub schema: String,
    /// The session manifest, calibration.json or pairs CSV studied.
    pub input: PathBuf,
    /// The study.
    #[serde(flatten)]
    pub study: Study,
}

impl Document for StudyDoc {
    const KIND: &'static str = "study";
}

impl StudyDoc {
    /// The document of `study`, made from `input`.
    pub fn new(input: PathBuf, study: Study) -> Self {
        StudyDoc {
            schema: Self::schema(),
            input,
            study,
        }
    }
}

/// `flangecal.ring/1`: a setting-ring check.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RingDoc {
    /// `flangecal.ring/1`.
    pub schema: String,
    /// The clouds checked, as given.
    pub clouds: Vec<PathBuf>,
    /// The check.
    #[serde(flatten)]
    pub check: RingCheck,
}

impl Document for RingDoc {
    const KIND: &'static str = "ring";
}

impl RingDoc {
    /// The document of `check`, made from `clouds`.
    pub fn new(clouds: Vec<PathBuf>, check: RingCheck) -> Self {
        RingDoc {
            schema: Self::schema(),
            clouds,
            check,
        }
    }
}

/// `flangecal.truth/1`: the ground truth `simulate` writes beside a session.
impl Document for Truth {
    const KIND: &'static str = "truth";
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::schema::{parse, to_json, SchemaError};
    use std::path::Path;

    #[test]
    fn a_document_of_another_kind_is_named_as_such() {
        let study = StudyDoc::new(
            "s.toml".into(),
            Study {
                n: 5,
                model: crate::calib::ModelKind::Rigid,
                by_k: vec![],
                recommended_k: Default::default(),
                best_subset: (vec!["p1".into()], 0.1),
                worst_subset: (vec!["p2".into()], 0.2),
            },
        );
        let text = to_json(&study);
        let back: StudyDoc = parse(Path::new("study.json"), &text).unwrap();
        assert_eq!(to_json(&back), text);
        let e = parse::<RingDoc>(Path::new("study.json"), &text).unwrap_err();
        assert!(matches!(e, SchemaError::WrongKind { .. }), "{e}");
        assert!(e.to_string().contains("flangecal.study/1"), "{e}");
    }
}
