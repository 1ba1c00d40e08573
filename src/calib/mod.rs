//! Scanner-to-base calibration from point pairs, and the leave-k-out study of how many positions
//! it needs. Works on data only ([`Correspondence`] slices); [`crate::pipeline`] turns sessions
//! of scans, calibration documents and pairs files into them.

pub mod bootstrap;
pub mod calibrate;
pub mod checks;
pub mod correspondence;
pub mod error;
pub mod models;
pub mod orientation;
pub mod robust;
pub mod study;

pub use bootstrap::Uncertainty;
pub use calibrate::{calibrate, CalibSettings, Calibration, ModelChoice, PairFit, MIN_POSITIONS};
pub use correspondence::{spread_mm, Correspondence, PointSet};
pub use error::{CalibError, Degeneracy};
pub use models::{
    check_determined, compare_models, cross_validate, fit_model, one_standard_error, Mapping,
    ModelError, ModelKind, ModelScore,
};
pub use orientation::{Orientation, OrientationFit};
pub use robust::Exclusion;
pub use study::{
    binomial, binomial_total, default_ks, estimate_cost, run_study, run_study_with_progress,
    subsets_evaluated, threshold_key, KStats, Study, StudyCost, StudyError, StudySettings,
    SubsetSizes,
};
