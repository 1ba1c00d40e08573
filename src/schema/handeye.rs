//! `flangecal.handeye/1`: the pose-based solvers' results on a poses CSV.

use super::Document;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// How much the robot's orientations vary over the samples used.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RotationSpreadDoc {
    /// The largest relative rotation between two samples (deg).
    pub largest_motion_deg: f64,
    /// The largest angle between the rotation axes of two relative motions (deg).
    pub axes_spread_deg: f64,
}

/// One sample's residual under one method.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HandEyeResidualDoc {
    /// The sample's name.
    pub name: String,
    /// Distance between where the sample and the solution put the target (mm).
    pub translation_mm: f64,
    /// Angle between those two orientations (deg).
    pub rotation_deg: f64,
    /// Whether the sample was used.
    pub used: bool,
    /// Why robust exclusion left it out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// Bootstrap standard errors of the sensor transform, per axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HandEyeUncertaintyDoc {
    /// Of its translation (mm); null when not estimated.
    pub translation_mm: Option<[f64; 3]>,
    /// Of its rotation, a small rotation vector (deg); null when not estimated.
    pub rotation_deg: Option<[f64; 3]>,
    /// Resamples solved.
    pub resamples: usize,
    /// Why something was not estimated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

/// One method's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HandEyeResultDoc {
    /// `tsai`, `park`, `horaud`, `andreff`, `daniilidis`, `shah` or `li`.
    pub method: String,
    /// Eye-to-hand: sensor → base, 4 × 4 row-major, mm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor_to_base: Option<[[f64; 4]; 4]>,
    /// Eye-in-hand: sensor → flange, 4 × 4 row-major, mm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensor_to_flange: Option<[[f64; 4]; 4]>,
    /// Eye-to-hand: target → flange, 4 × 4 row-major, mm (shah, li: their estimate; the other
    /// methods: the mean over the samples used).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_to_flange: Option<[[f64; 4]; 4]>,
    /// Eye-in-hand: target → base, as `target_to_flange`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub target_to_base: Option<[[f64; 4]; 4]>,
    /// RMS translation residual of the samples used (mm).
    pub rms_translation_mm: Option<f64>,
    /// RMS rotation residual of the samples used (deg).
    pub rms_rotation_deg: Option<f64>,
    /// Every sample, in input order.
    pub residuals: Vec<HandEyeResidualDoc>,
    /// Standard errors.
    pub uncertainty: Option<HandEyeUncertaintyDoc>,
    /// Why the method gave no result.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

impl HandEyeResultDoc {
    /// The sensor's transform, whichever the setup solved (none when the method failed).
    pub fn sensor(&self) -> Option<&[[f64; 4]; 4]> {
        self.sensor_to_base
            .as_ref()
            .or(self.sensor_to_flange.as_ref())
    }

    /// The target's transform, whichever the setup solved.
    pub fn target(&self) -> Option<&[[f64; 4]; 4]> {
        self.target_to_flange
            .as_ref()
            .or(self.target_to_base.as_ref())
    }
}

/// `flangecal.handeye/1`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HandEyeDoc {
    /// `flangecal.handeye/1`.
    pub schema: String,
    /// The poses CSV read.
    pub input: PathBuf,
    /// `eye-to-hand` or `eye-in-hand`.
    pub setup: String,
    /// Samples read.
    pub samples: usize,
    /// The robot's rotations over them.
    pub rotations: RotationSpreadDoc,
    /// One per method asked for.
    pub results: Vec<HandEyeResultDoc>,
    /// Things a person should know (rotations that barely determine the result).
    pub warnings: Vec<String>,
    /// With `--convergence`: each method's held-out error as samples are added.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub convergence: Vec<ConvergenceDoc>,
}

/// One method's error at one number of samples, over the random orderings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConvergencePointDoc {
    /// Samples solved on.
    pub n: usize,
    /// Mean of the held-out samples' mean translation error (mm); null when no ordering solved.
    pub mean_mm: Option<f64>,
    /// Its 95th percentile over the orderings (mm).
    pub p95_mm: Option<f64>,
    /// Mean of their mean rotation error (deg).
    pub mean_deg: Option<f64>,
    /// Orderings solved.
    pub solved: usize,
}

/// One method's convergence curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConvergenceDoc {
    /// The method.
    pub method: String,
    /// Samples held out to validate in each ordering.
    pub validation: usize,
    /// Random orderings.
    pub orderings: usize,
    /// One per n, from 3 up.
    pub points: Vec<ConvergencePointDoc>,
}

impl Document for HandEyeDoc {
    const KIND: &'static str = "handeye";
}

/// One method's pose-based result on a session, beside the point fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseMethodDoc {
    /// The method's result (eye-to-hand: `sensor_to_base` is scanner_to_base).
    #[serde(flatten)]
    pub result: HandEyeResultDoc,
    /// Mean distance (mm) between each position's robot TCP and its scanner TCP mapped by the
    /// method's solution without that position: the same held-out measure as the models'
    /// `cv_mean_mm`.
    pub loo_mean_mm: Option<f64>,
    /// Angle (deg) between its rotation and the point fit's.
    pub rotation_vs_points_deg: Option<f64>,
    /// Distance (mm) between where it and the point fit put the TCPs' centroid.
    pub offset_vs_points_mm: Option<f64>,
    /// Whether the rotations agree within 3 × their combined standard errors (null when either
    /// has none).
    pub agrees_with_points: Option<bool>,
}

/// The pose-based solvers on a session whose positions carry full robot poses: each scan's
/// flange pose (TCP, normal, bolt-hole roll) against the robot's flange pose.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PoseBasedDoc {
    /// Positions with a full pose on both sides.
    pub samples: usize,
    /// The robot's rotations over them.
    pub rotations: RotationSpreadDoc,
    /// The bolt-hole pattern's offset from the robot's flange x axis (deg, modulo 360°/n).
    pub roll_offset_deg: f64,
    /// RMS scatter of the rolls about that offset (deg).
    pub roll_scatter_rms_deg: f64,
    /// One per method asked for.
    pub results: Vec<PoseMethodDoc>,
    /// Things a person should know.
    pub warnings: Vec<String>,
}
