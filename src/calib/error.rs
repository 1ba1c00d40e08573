//! Why a calibration could not be made. Two kinds: the input cannot determine a transform (too
//! few pairs, coincident or collinear positions, numbers out of range, a unit mix-up: bad input,
//! exit code 2), or the fit ran and its result fails a consistency check (residuals far beyond
//! the stated repeatability, too many positions excluded: a failed measurement, exit code 1).

use super::correspondence::PointSet;
use crate::geometry::RigidError;

/// Why a calibration could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CalibError {
    /// The model asked for cannot be fitted to the positions used.
    #[error(transparent)]
    Model(#[from] super::models::ModelError),
    /// Fewer pairs than the fit needs.
    #[error("{usable} usable positions; at least {needed} non-coplanar ones are needed")]
    TooFew {
        /// Pairs given.
        usable: usize,
        /// Pairs needed.
        needed: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("position '{name}': the {set} TCP {value:?} is not finite")]
    NotFinite {
        /// The position.
        name: String,
        /// Which point.
        set: PointSet,
        /// Its coordinates (mm).
        value: [f64; 3],
    },
    /// A coordinate is implausibly far from the origin.
    #[error("position '{name}': the {set} TCP {value:?} mm is more than {limit_mm:e} mm from the origin (a typo or a unit mix-up?)")]
    OutOfRange {
        /// The position.
        name: String,
        /// Which point.
        set: PointSet,
        /// Its coordinates (mm).
        value: [f64; 3],
        /// The limit (mm).
        limit_mm: f64,
    },
    /// Two pairs share a name.
    #[error("position name '{name}' appears twice; names must be unique")]
    DuplicateName {
        /// The name.
        name: String,
    },
    /// One point set does not span enough directions to determine a rotation.
    #[error("the {set} TCPs are {shape} (spread {spread_mm:.3?} mm): the rotation is not determined; move the robot to positions off that {}", if *.shape == Degeneracy::Coincident { "point" } else { "line" })]
    Degenerate {
        /// Which set.
        set: PointSet,
        /// How.
        shape: Degeneracy,
        /// Its singular values (mm).
        spread_mm: [f64; 3],
    },
    /// The two sets differ in size by a factor a unit mix-up would give.
    #[error("the robot TCPs spread {ratio:.4} × as far as the scanner TCPs ({robot_mm:.4} vs {scanner_mm:.4} mm RMS about their centres): {hint}")]
    Units {
        /// Robot spread / scanner spread.
        ratio: f64,
        /// RMS distance of the robot TCPs from their centroid (mm).
        robot_mm: f64,
        /// Same for the scanner TCPs (mm).
        scanner_mm: f64,
        /// The unit mix-up that ratio suggests.
        hint: String,
    },
    /// A scale was estimated and is far from 1.
    #[error("the estimated scale is {scale:.6} ({ppm:+.0} ppm), more than {limit_ppm:.0} ppm from 1: no scanner is that far off; check the units of the robot TCPs and of the clouds")]
    ImplausibleScale {
        /// The scale.
        scale: f64,
        /// (scale − 1) × 10⁶.
        ppm: f64,
        /// The largest deviation accepted (ppm).
        limit_ppm: f64,
    },
    /// Robust exclusion would have to leave out more positions than allowed.
    #[error("no rigid transform fits most positions: leaving out the worst {limit} of {pairs} (the most allowed) still leaves a residual of {worst_mm:.3} mm at '{worst}' against the {threshold_mm:.3} mm limit (RMS {rmse_mm:.3} mm){}", hint_or_suggestion(.hint, *.suggest_mm))]
    TooManyExcluded {
        /// Pairs in all.
        pairs: usize,
        /// Most that may be excluded.
        limit: usize,
        /// The worst remaining position.
        worst: String,
        /// Its residual (mm).
        worst_mm: f64,
        /// The exclusion threshold (mm).
        threshold_mm: f64,
        /// RMS residual at that point (mm).
        rmse_mm: f64,
        /// What the data suggest (a mirrored axis, coplanar robot positions …).
        hint: Option<String>,
        /// A robot repeatability (mm) under which the remaining residuals would be consistent,
        /// when nothing else stands out.
        suggest_mm: f64,
    },
    /// The fit's residuals are far larger than the stated repeatability explains.
    #[error("the fit leaves {rms_per_axis_mm:.4} mm RMS per axis over {used} positions, more than {factor} × the {expected_mm:.4} mm expected from the robot repeatability and the TCPs' standard errors{}", hint_or_suggestion(.hint, *.suggest_mm))]
    Inconsistent {
        /// Positions used.
        used: usize,
        /// Residual RMS per axis, corrected for the fit's degrees of freedom (mm).
        rms_per_axis_mm: f64,
        /// What was expected (mm).
        expected_mm: f64,
        /// The factor allowed.
        factor: f64,
        /// A repeatability that would make the residuals consistent (mm).
        suggest_mm: f64,
        /// What the data suggest.
        hint: Option<String>,
    },
    /// A setting is out of its range.
    #[error("{name} = {value}: expected {expected}")]
    Setting {
        /// The setting's name.
        name: &'static str,
        /// Its value.
        value: String,
        /// What it must be.
        expected: &'static str,
    },
    /// The fit failed.
    #[error(transparent)]
    Rigid(#[from] RigidError),
}

/// What the data suggest, or else the robot repeatability that would explain the residuals.
fn hint_or_suggestion(hint: &Option<String>, suggest_mm: f64) -> String {
    match hint {
        Some(h) => format!(" ({h})"),
        None => format!(
            "; if the robot's absolute accuracy over these positions is that poor, state a robot repeatability of {suggest_mm:.2} mm"
        ),
    }
}

impl CalibError {
    /// The robot repeatability (mm) that would make an inconsistent fit consistent, when the
    /// data show nothing else wrong.
    pub fn suggested_repeatability_mm(&self) -> Option<f64> {
        match self {
            CalibError::TooManyExcluded {
                hint: None,
                suggest_mm,
                ..
            }
            | CalibError::Inconsistent {
                hint: None,
                suggest_mm,
                ..
            } => Some(*suggest_mm),
            _ => None,
        }
    }
}

/// How a point set fails to span space.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Degeneracy {
    /// All points (nearly) the same.
    Coincident,
    /// All points (nearly) on one line.
    Collinear,
}

impl std::fmt::Display for Degeneracy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Degeneracy::Coincident => "all at one point",
            Degeneracy::Collinear => "collinear",
        })
    }
}

impl CalibError {
    /// True when the fit ran and its result failed a check (exit code 1); false for input that
    /// cannot determine a transform (exit code 2).
    pub fn is_measurement_failure(&self) -> bool {
        matches!(
            self,
            CalibError::TooManyExcluded { .. } | CalibError::Inconsistent { .. }
        )
    }
}
