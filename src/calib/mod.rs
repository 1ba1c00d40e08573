//! Scanner-to-base calibration from a session of flange scans, and the leave-k-out study of how
//! many positions it needs.

pub mod calibrate;
pub mod study;

pub use calibrate::{
    calibrate, CalibError, CalibOptions, Calibration, PositionResult, Uncertainty,
};
pub use study::{
    binomial, binomial_total, run_study, KStats, Pair, Study, StudyError, StudyOptions,
};
