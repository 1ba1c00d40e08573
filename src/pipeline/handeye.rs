//! `handeye`: a poses CSV in, every method asked for solved, one typed document out.

use crate::handeye::{
    check_rotations, solve_hand_eye, HandEyeError, HandEyeResult, HandEyeSettings, Method, Setup,
    WEAK_SPREAD_DEG,
};
use crate::io::{read_poses, PosesError};
use crate::schema::{
    Document, HandEyeDoc, HandEyeResidualDoc, HandEyeResultDoc, HandEyeUncertaintyDoc,
    RotationSpreadDoc,
};
use std::path::Path;

/// Why `handeye` could not run (all bad input: exit 2).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum HandEyeRunError {
    /// The poses file.
    #[error(transparent)]
    Poses(#[from] PosesError),
    /// The samples cannot determine a result.
    #[error("{path}: {cause}")]
    Samples {
        /// The poses file.
        path: std::path::PathBuf,
        /// Why.
        cause: HandEyeError,
    },
}

/// 4 × 4 row-major of an isometry.
fn rows(x: &nalgebra::Isometry3<f64>) -> [[f64; 4]; 4] {
    let m = x.to_homogeneous();
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
}

/// The document's entry for one method's result.
fn result_doc(r: &HandEyeResult, setup: Setup) -> HandEyeResultDoc {
    let (sensor, target) = (Some(rows(&r.sensor)), Some(rows(&r.target)));
    let eye_to_hand = setup == Setup::EyeToHand;
    HandEyeResultDoc {
        method: r.method.name().into(),
        sensor_to_base: if eye_to_hand { sensor } else { None },
        sensor_to_flange: if eye_to_hand { None } else { sensor },
        target_to_flange: if eye_to_hand { target } else { None },
        target_to_base: if eye_to_hand { None } else { target },
        rms_translation_mm: Some(r.rms_translation_mm),
        rms_rotation_deg: Some(r.rms_rotation_deg),
        residuals: r
            .residuals
            .iter()
            .map(|s| HandEyeResidualDoc {
                name: s.name.clone(),
                translation_mm: s.translation_mm,
                rotation_deg: s.rotation_deg,
                used: s.excluded.is_none(),
                reason: s.excluded.clone(),
            })
            .collect(),
        uncertainty: Some(HandEyeUncertaintyDoc {
            translation_mm: r.uncertainty.translation_mm.map(Into::into),
            rotation_deg: r.uncertainty.rotation_deg.map(Into::into),
            resamples: r.uncertainty.resamples,
            note: r.uncertainty.note.clone(),
        }),
        error: None,
    }
}

/// Reads the poses CSV at `path` and solves it for `setup` with each of `methods`; a method
/// whose equations have no solution gets an entry with its `error`. Refuses (typed errors, exit
/// 2) a malformed file, fewer than 3 samples and rotations that cannot determine the result.
pub fn run_handeye(
    path: &Path,
    setup: Setup,
    methods: &[Method],
    settings: &HandEyeSettings,
) -> Result<HandEyeDoc, HandEyeRunError> {
    let samples = read_poses(path)?;
    let samples_err = |cause| HandEyeRunError::Samples {
        path: path.to_path_buf(),
        cause,
    };
    let spread = check_rotations(&samples, setup).map_err(samples_err)?;
    let mut warnings = Vec::new();
    if spread.axes_spread_deg < WEAK_SPREAD_DEG {
        warnings.push(format!(
            "the rotation axes of the robot's motions lie within {:.2}° of each other: the rotation about them is poorly determined; add samples turned about other axes",
            spread.axes_spread_deg
        ));
    }
    if let Some(w) = setup_check(&samples, setup, settings) {
        warnings.push(w);
    }
    let mut results = Vec::new();
    for &method in methods {
        match solve_hand_eye(&samples, setup, method, settings) {
            Ok(r) => {
                let left_out: Vec<&str> = r
                    .residuals
                    .iter()
                    .filter(|s| s.excluded.is_some())
                    .map(|s| s.name.as_str())
                    .collect();
                if !left_out.is_empty() {
                    warnings.push(format!(
                        "{}: left out {} sample(s) that disagree with the rest: {}",
                        method.name(),
                        left_out.len(),
                        left_out.join(", ")
                    ));
                }
                results.push(result_doc(&r, setup));
            }
            Err(e @ HandEyeError::Unsolvable { .. }) => results.push(HandEyeResultDoc {
                method: method.name().into(),
                sensor_to_base: None,
                sensor_to_flange: None,
                target_to_flange: None,
                target_to_base: None,
                rms_translation_mm: None,
                rms_rotation_deg: None,
                residuals: Vec::new(),
                uncertainty: None,
                error: Some(e.to_string()),
            }),
            Err(e) => return Err(samples_err(e)),
        }
    }
    Ok(HandEyeDoc {
        schema: HandEyeDoc::schema(),
        input: path.to_path_buf(),
        setup: setup.name().into(),
        samples: samples.len(),
        rotations: RotationSpreadDoc {
            largest_motion_deg: spread.largest_motion_deg,
            axes_spread_deg: spread.axes_spread_deg,
        },
        results,
        warnings,
    })
}

/// A warning when the samples fit the other setup far better (Park–Martin, RMS translation
/// residual under a third): a wrong `--setup`, or robot poses given as base_to_flange instead of
/// flange_to_base, which is the same mix-up.
fn setup_check(
    samples: &[crate::handeye::Sample],
    setup: Setup,
    settings: &HandEyeSettings,
) -> Option<String> {
    let other = match setup {
        Setup::EyeToHand => Setup::EyeInHand,
        Setup::EyeInHand => Setup::EyeToHand,
    };
    let quick = HandEyeSettings {
        bootstrap: 0,
        ..settings.clone()
    };
    let rms = |s| {
        solve_hand_eye(samples, s, Method::Park, &quick)
            .ok()
            .map(|r| r.rms_translation_mm)
    };
    let (this, that) = (rms(setup)?, rms(other)?);
    (that < this / 3.0).then(|| {
        format!(
            "the samples fit {} far better than {} (RMS residual {that:.4} mm against {this:.4} mm): check --setup, and that the robot poses are flange_to_base (the flange's pose in the base), not its inverse",
            other.name(),
            setup.name()
        )
    })
}
