//! `flangecal.calibration/1`: what `calibrate` writes (calibration.json) and `study`, `export`
//! read back.

use super::{Document, SchemaError};
use crate::calib::{Mapping, ModelKind, ModelScore, OrientationFit};
use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A calibration document. Only `schema` and `scanner_to_base` are required on reading, so a
/// transform written by hand (or by another program) can be exported too.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CalibrationDoc {
    /// `flangecal.calibration/1`.
    pub schema: String,
    /// The session manifest the calibration was made from.
    #[serde(default)]
    pub session: PathBuf,
    /// scanner_to_base, 4 × 4 row-major (mm): p_B = M p_S; the model's rigid (or similarity)
    /// part, which `export` writes.
    pub scanner_to_base: [[f64; 4]; 4],
    /// The model chosen (`rigid` for a document without one).
    #[serde(default = "rigid")]
    pub model: ModelKind,
    /// The chosen model complete: its linear part, poly2's field, the box it was fitted in.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mapping: Option<Mapping>,
    /// Every model's cross-validated errors on the positions used, simplest first.
    #[serde(default)]
    pub models: Vec<ModelScore>,
    /// How the faces' normals and the robot's flange z axes fit, when the session has them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orientation: Option<OrientationFit>,
    /// Scale (1 unless estimated).
    #[serde(default = "one")]
    pub scale: f64,
    /// (scale − 1) × 10⁶.
    #[serde(default)]
    pub scale_ppm: f64,
    /// RMS residual norm of the positions used (mm).
    #[serde(default)]
    pub rmse_mm: f64,
    /// Every position of the session, in manifest order.
    #[serde(default)]
    pub positions: Vec<PositionDoc>,
    /// Singular values of the centred scanner TCPs used (mm).
    #[serde(default)]
    pub spread_mm: [f64; 3],
    /// Standard errors.
    #[serde(default)]
    pub uncertainty: UncertaintyDoc,
    /// Things a person should know.
    #[serde(default)]
    pub warnings: Vec<String>,
    /// The pose-based solvers beside the point fit (`calibrate --solver`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pose_based: Option<super::PoseBasedDoc>,
}

fn one() -> f64 {
    1.0
}

fn rigid() -> ModelKind {
    ModelKind::Rigid
}

/// One position of a calibration document.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PositionDoc {
    /// Name.
    pub name: String,
    /// The cloud, as the manifest names it.
    pub cloud: PathBuf,
    /// Measured TCP in the scanner frame (mm), if measured.
    pub tcp_scanner: Option<[f64; 3]>,
    /// Reported TCP in the base frame (mm).
    pub tcp_robot: [f64; 3],
    /// Robot TCP minus the transformed scanner TCP (mm, base frame), if measured.
    pub residual_mm: Option<[f64; 3]>,
    /// Angle between the face normal mapped into the base frame and the robot's flange z axis
    /// (deg), when both are known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal_residual_deg: Option<f64>,
    /// Whether it was used in the fit.
    pub used: bool,
    /// Why not, when not.
    pub reason: Option<String>,
}

/// Standard errors of a calibration document (null where not estimable; `note` says why).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct UncertaintyDoc {
    /// Of the translation (mm, per base axis).
    pub translation_mm: Option<[f64; 3]>,
    /// Of the rotation about the base axes (deg).
    pub rotation_deg: Option<[f64; 3]>,
    /// Of a point at the positions' centre, transformed (mm, per base axis).
    pub point_mm: Option<[f64; 3]>,
    /// That point in the scanner frame (mm).
    pub point_scanner: [f64; 3],
    /// Bootstrap resamples used.
    pub resamples: usize,
    /// Why a figure is missing, when one is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

impl Document for CalibrationDoc {
    const KIND: &'static str = "calibration";
}

impl CalibrationDoc {
    /// `scanner_to_base`, checked to be a rigid transform: finite, last row 0 0 0 1, the 3 × 3
    /// part a rotation to the rounding of a file written with six or more decimals. `path`
    /// names the file in errors.
    pub fn rigid_rows(&self, path: &Path) -> Result<[[f64; 4]; 4], SchemaError> {
        let m = &self.scanner_to_base;
        let r = Matrix3::from_fn(|i, j| m[i][j]);
        let finite = m.iter().flatten().all(|v| v.is_finite());
        let off = (r.transpose() * r - Matrix3::identity()).abs().max();
        if !finite
            || m[3] != [0.0, 0.0, 0.0, 1.0]
            || off.is_nan()
            || off > 1e-5
            || r.determinant() <= 0.0
        {
            return Err(SchemaError::Invalid {
                path: path.to_path_buf(),
                message: format!(
                    "scanner_to_base is not a rigid transform (|RᵀR − I| = {off:.2e}, det {:.6}, last row {:?}){}",
                    r.determinant(),
                    m[3],
                    if (self.scale - 1.0).abs() > 1e-9 { "; a calibration made with a scale cannot be used as a rigid frame" } else { "" }
                ),
            });
        }
        Ok(*m)
    }

    /// The map the document describes: its model complete, or, for a document without one
    /// (written by hand or by an older flangecal), `scanner_to_base` checked to be rigid with
    /// no box it is known to be valid in. `path` names the file in errors.
    pub fn mapping_or_rigid(&self, path: &Path) -> Result<Mapping, SchemaError> {
        match &self.mapping {
            Some(m) => Ok(m.clone()),
            None => {
                let rows = self.rigid_rows(path)?;
                Ok(Mapping {
                    valid_min_mm: [f64::NEG_INFINITY; 3],
                    valid_max_mm: [f64::INFINITY; 3],
                    ..Mapping::linear(ModelKind::Rigid, rows, &[])
                })
            }
        }
    }

    /// What a person exporting `scanner_to_base` of the document at `path` should know: that
    /// it is the rigid part of a model that is not rigid.
    pub fn export_note(&self, path: &Path) -> Option<String> {
        (self.model != ModelKind::Rigid).then(|| {
            format!(
                "{} uses the {} model; this is its rigid part only (map points with the whole model by `flangecal apply`)",
                path.display(),
                self.model.name()
            )
        })
    }

    /// The positions used in the fit, as correspondences (their scanner and robot TCPs).
    pub fn used_pairs(
        &self,
        path: &Path,
    ) -> Result<Vec<crate::calib::Correspondence>, SchemaError> {
        self.positions
            .iter()
            .filter(|p| p.used)
            .map(|p| {
                let s = p.tcp_scanner.ok_or_else(|| SchemaError::Invalid {
                    path: path.to_path_buf(),
                    message: format!(
                        "position '{}' is marked used but has no tcp_scanner",
                        p.name
                    ),
                })?;
                Ok(crate::calib::Correspondence::new(
                    p.name.clone(),
                    s.into(),
                    p.tcp_robot.into(),
                ))
            })
            .collect()
    }
}
