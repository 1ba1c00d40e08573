//! `scanner_to_base` from point pairs: P_B = R P_S + t by least squares (Umeyama; optionally
//! weighted by each TCP's standard error, optionally with a scale), with robust exclusion of
//! positions far beyond the robot's repeatability ([`super::robust`]), consistency checks before
//! and after the fit ([`super::checks`]) and bootstrap standard errors ([`super::bootstrap`]).
//!
//! Works on data only: [`crate::pipeline`] turns a session of scans into the pairs.

use super::bootstrap::{bootstrap, Refit, Uncertainty};
use super::checks::{check_geometry, check_values, diagnose};
use super::correspondence::{spread_mm, Correspondence};
use super::error::CalibError;
use super::models::{
    check_determined, compare_models, field_on, fit_model, one_standard_error, Mapping, ModelKind,
    ModelScore,
};
use super::orientation::{
    fit_orientation, normal_angle_deg, point_weight, Orientation, OrientationFit,
};
use super::robust::{fit_robustly, fit_subset, round_up_cents, Bounds, Exclusion};
use crate::geometry::Similarity;
use nalgebra::{Point3, Vector3};

/// Fewest positions a calibration is made from.
pub const MIN_POSITIONS: usize = 4;

/// How to calibrate.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibSettings {
    /// σ per axis of the robot-reported TCP about the truth (mm): its repeatability, or its
    /// absolute accuracy over the volume where that is worse. Sets the outlier threshold and
    /// the consistency check. Default 0.02.
    pub robot_repeatability_mm: f64,
    /// Leave out positions whose residual exceeds `outlier_factor` × σ × √3. Default on.
    pub robust: bool,
    /// Multiple of the expected residual norm beyond which a position is an outlier. Default 5.
    pub outlier_factor: f64,
    /// Largest fraction of the positions robust exclusion may leave out. Default 0.25.
    pub max_excluded_fraction: f64,
    /// The fit's residual RMS per axis may be at most this multiple of the expected one; beyond
    /// it the calibration fails ([`CalibError::Inconsistent`]). Default 3.
    pub consistency_factor: f64,
    /// Report an inconsistent fit as a warning instead of failing. Default off.
    pub accept_inconsistent: bool,
    /// Weight each pair by 1 / (|σ_TCP|² + 3 σ_robot²). Default off.
    pub weighted: bool,
    /// Estimate a scale too (the similarity model). Default off.
    pub with_scale: bool,
    /// The model of the map: one of [`ModelKind`], or chosen by cross-validation. Default rigid.
    pub model: ModelChoice,
    /// Whether the face normals and the robot's flange z axes join the rigid fit. Default off.
    pub orientation: Orientation,
    /// σ per component of the angle between a face normal mapped into the base frame and the
    /// robot's flange z axis (deg): the robot's orientation repeatability and the normal's
    /// error. Default `None`: estimated from the directions' residuals
    /// ([`super::orientation`]).
    pub orientation_sigma_deg: Option<f64>,
    /// Largest |scale − 1| accepted when a scale is estimated (ppm). Default 20,000 (2 %).
    pub max_scale_ppm: f64,
    /// Bootstrap resamples for the uncertainty. Default 500.
    pub bootstrap: usize,
    /// Seed of the bootstrap.
    pub seed: u64,
}

impl Default for CalibSettings {
    fn default() -> Self {
        CalibSettings {
            robot_repeatability_mm: 0.02,
            robust: true,
            outlier_factor: 5.0,
            max_excluded_fraction: 0.25,
            consistency_factor: 3.0,
            accept_inconsistent: false,
            weighted: false,
            with_scale: false,
            model: ModelChoice::Fixed(ModelKind::Rigid),
            orientation: Orientation::Off,
            orientation_sigma_deg: None,
            max_scale_ppm: 20_000.0,
            bootstrap: 500,
            seed: 0,
        }
    }
}

impl CalibSettings {
    /// Checks every setting's range.
    pub fn validate(&self) -> Result<(), CalibError> {
        let bad = |name, value: f64, expected| {
            Err(CalibError::Setting {
                name,
                value: value.to_string(),
                expected,
            })
        };
        if !(self.robot_repeatability_mm.is_finite() && self.robot_repeatability_mm > 0.0) {
            return bad(
                "robot_repeatability_mm",
                self.robot_repeatability_mm,
                "a positive number of mm",
            );
        }
        if !(self.outlier_factor.is_finite() && self.outlier_factor >= 1.0) {
            return bad("outlier_factor", self.outlier_factor, "at least 1");
        }
        if !(0.0..=0.5).contains(&self.max_excluded_fraction) {
            return bad(
                "max_excluded_fraction",
                self.max_excluded_fraction,
                "between 0 and 0.5",
            );
        }
        if !(self.consistency_factor.is_finite() && self.consistency_factor >= 1.0) {
            return bad("consistency_factor", self.consistency_factor, "at least 1");
        }
        if let Some(s) = self.orientation_sigma_deg {
            if !(s.is_finite() && s > 0.0) {
                return bad("orientation_sigma_deg", s, "a positive number of degrees");
            }
        }
        if !(self.max_scale_ppm.is_finite() && self.max_scale_ppm > 0.0) {
            return bad("max_scale_ppm", self.max_scale_ppm, "a positive number");
        }
        Ok(())
    }
}

/// Which model a calibration uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModelChoice {
    /// This one.
    Fixed(ModelKind),
    /// The simplest within one standard error of the best cross-validated mean error
    /// ([`one_standard_error`]): rigid unless the data show a gain.
    Auto,
}

impl std::str::FromStr for ModelChoice {
    type Err = String;

    /// `auto` or a model's name.
    fn from_str(s: &str) -> Result<ModelChoice, String> {
        if s.trim().eq_ignore_ascii_case("auto") {
            return Ok(ModelChoice::Auto);
        }
        s.parse()
            .map(ModelChoice::Fixed)
            .map_err(|e: String| e.replace("poly2 or bspline", "poly2, bspline or auto"))
    }
}

/// One pair's part in the calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct PairFit {
    /// The position's name.
    pub name: String,
    /// Robot TCP minus the scanner TCP mapped by the calibration's model (mm, base frame).
    pub residual_mm: Vector3<f64>,
    /// Why robust exclusion left it out, if it did.
    pub excluded: Option<Exclusion>,
    /// Angle between its face normal mapped into `B` and the robot's flange z axis (deg), when
    /// it has both.
    pub normal_residual_deg: Option<f64>,
}

impl PairFit {
    /// Whether the pair was used in the final fit.
    pub fn used(&self) -> bool {
        self.excluded.is_none()
    }
}

/// The calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// scanner_to_base (rigid unless a scale was asked for): the model's rigid part, which the
    /// robust exclusion and the bootstrap work with.
    pub transform: Similarity,
    /// The model chosen, fitted to the pairs used.
    pub mapping: Mapping,
    /// Every model's cross-validated errors on the pairs used, simplest first.
    pub models: Vec<ModelScore>,
    /// How the directions fitted, when the pairs have them.
    pub orientation: Option<OrientationFit>,
    /// RMS residual norm of the pairs used under the model (mm).
    pub rmse_mm: f64,
    /// Every pair, in input order.
    pub pairs: Vec<PairFit>,
    /// Singular values of the centred scanner TCPs used (mm): how well they span 3D.
    pub spread_mm: [f64; 3],
    /// Standard errors.
    pub uncertainty: Uncertainty,
    /// Things a person should know (nearly coplanar positions, an accepted inconsistency).
    pub warnings: Vec<String>,
}

/// Calibrates from `pairs` (each with its scanner and robot TCP, mm).
///
/// Refuses input that cannot determine a transform (fewer than [`MIN_POSITIONS`] pairs, values
/// out of range, coincident or collinear positions in either frame, a unit mix-up) and results
/// that fail a consistency check (too many positions excluded, residuals beyond
/// `consistency_factor` × the expected; see [`CalibError::is_measurement_failure`]).
pub fn calibrate(
    pairs: &[Correspondence],
    settings: &CalibSettings,
) -> Result<Calibration, CalibError> {
    settings.validate()?;
    if pairs.len() < MIN_POSITIONS {
        return Err(CalibError::TooFew {
            usable: pairs.len(),
            needed: MIN_POSITIONS,
        });
    }
    check_values(pairs)?;
    let sigma = settings.robot_repeatability_mm;
    check_geometry(pairs, sigma)?;
    let tcp_var: Vec<f64> = pairs
        .iter()
        .map(|p| p.scanner_std_mm.map_or(0.0, |s| s.norm_squared()))
        .collect();
    let weights: Vec<f64> = tcp_var
        .iter()
        .map(|v| 1.0 / (v + 3.0 * sigma * sigma))
        .collect();
    let w = settings.weighted.then_some(weights.as_slice());
    let with_scale =
        settings.with_scale || settings.model == ModelChoice::Fixed(ModelKind::Similarity);
    let fit = |ps: &[Correspondence], idx: &[usize]| fit_subset(ps, idx, w, with_scale);
    let max_excluded = if settings.robust {
        (settings.max_excluded_fraction * pairs.len() as f64).floor() as usize
    } else {
        0
    };
    let bounds = Bounds {
        limit_mm: if settings.robust {
            settings.outlier_factor * sigma * 3f64.sqrt()
        } else {
            f64::INFINITY
        },
        max_excluded,
        min_pairs: MIN_POSITIONS,
        sigma_mm: sigma,
    };
    let (transform, excluded) = fit_robustly(pairs, &fit, &bounds)?;
    if with_scale {
        let ppm = (transform.scale - 1.0) * 1e6;
        if ppm.abs() > settings.max_scale_ppm {
            return Err(CalibError::ImplausibleScale {
                scale: transform.scale,
                ppm,
                limit_ppm: settings.max_scale_ppm,
            });
        }
    }
    let used: Vec<usize> = (0..pairs.len())
        .filter(|&i| excluded[i].is_none())
        .collect();
    let mut warnings = Vec::new();
    let (transform, orientation) = fit_orientation(
        pairs,
        &used,
        transform,
        with_scale,
        &tcp_var,
        settings,
        &mut warnings,
    )?;
    // The models, cross-validated on the pairs used; the one asked for (or chosen) fitted.
    let used_pairs: Vec<Correspondence> = used.iter().map(|&i| pairs[i].clone()).collect();
    let models = compare_models(&used_pairs);
    let chosen = match settings.model {
        ModelChoice::Fixed(k) => k,
        ModelChoice::Auto => one_standard_error(&models).unwrap_or(ModelKind::Rigid),
    };
    // Rigid, the similarity asked for and the fields build on the robust (maybe weighted, maybe
    // oriented) fit itself, so that scanner_to_base is their linear part; affine, and a
    // similarity that auto chose over a rigid robust fit, are fitted to the pairs used.
    let s_used: Vec<Point3<f64>> = used_pairs.iter().map(|p| p.scanner).collect();
    let r_used: Vec<Point3<f64>> = used_pairs.iter().map(|p| p.robot).collect();
    let mapping = match chosen {
        ModelKind::Rigid if with_scale => {
            Mapping::linear(ModelKind::Similarity, transform.to_rows(), &s_used)
        }
        ModelKind::Rigid => Mapping::linear(ModelKind::Rigid, transform.to_rows(), &s_used),
        ModelKind::Similarity if with_scale => {
            Mapping::linear(ModelKind::Similarity, transform.to_rows(), &s_used)
        }
        ModelKind::Poly2 | ModelKind::Bspline => {
            check_determined(chosen, &used_pairs)?;
            field_on(chosen, &transform, &used_pairs)
        }
        ModelKind::Similarity | ModelKind::Affine => fit_model(chosen, &used_pairs)?,
    };
    let residual = |i: usize| pairs[i].robot - mapping.apply(&pairs[i].scanner);
    let sum_sq: f64 = used.iter().map(|&i| residual(i).norm_squared()).sum();
    let rmse_mm = (sum_sq / used.len() as f64).sqrt();
    // Residual σ per axis with the fit's degrees of freedom taken out (6, 7 with a scale, the
    // model's otherwise), against what the robot and the TCPs' own standard errors lead one
    // to expect.
    let dof = (3 * used.len()) as f64 - mapping.fitted_parameters();
    let rms_per_axis_mm = (sum_sq / dof.max(1.0)).sqrt();
    let expected_mm = (sigma * sigma
        + used.iter().map(|&i| tcp_var[i]).sum::<f64>() / (3 * used.len()) as f64)
        .sqrt();
    if rms_per_axis_mm > settings.consistency_factor * expected_mm {
        let err = CalibError::Inconsistent {
            used: used.len(),
            rms_per_axis_mm,
            expected_mm,
            factor: settings.consistency_factor,
            suggest_mm: round_up_cents(rms_per_axis_mm),
            hint: diagnose(&used_pairs, sigma),
        };
        if !settings.accept_inconsistent {
            return Err(err);
        }
        warnings.push(format!("accepted although inconsistent: {err}"));
    }
    let sv = spread_mm(&s_used);
    if sv[2] < 0.1 * sv[1] {
        warnings.push(format!("the positions are nearly coplanar (spread {:.1}, {:.1}, {:.1} mm): the transform is poorly determined across that plane; add positions above and below it", sv[0], sv[1], sv[2]));
    }
    let w_used: Vec<f64> = used.iter().map(|&i| weights[i]).collect();
    // The resamples are refitted as the calibration was: with the directions when they joined.
    let oriented: Option<(Vec<[Vector3<f64>; 2]>, f64)> =
        orientation.as_ref().filter(|o| o.used).and_then(|o| {
            let n: Option<Vec<_>> = used.iter().map(|&i| pairs[i].normals).collect();
            n.map(|n| (n, o.sigma_deg))
        });
    let point_weights: Vec<f64> = used
        .iter()
        .map(|&i| point_weight(sigma, tcp_var[i]))
        .collect();
    let refit = match &oriented {
        Some((normals, sigma_deg)) => Refit::WithDirections {
            point_weights: &point_weights,
            normals,
            dir_weight: 1.0 / sigma_deg.to_radians().powi(2),
        },
        None => Refit::Points {
            weights: settings.weighted.then_some(w_used.as_slice()),
            with_scale,
        },
    };
    let uncertainty = bootstrap(
        &s_used,
        &r_used,
        &refit,
        &transform,
        settings.bootstrap,
        crate::seed::derive_path(settings.seed, &[crate::seed::Stream::Bootstrap as u64]),
    );
    let pair_fits = pairs
        .iter()
        .enumerate()
        .map(|(i, p)| PairFit {
            name: p.name.clone(),
            residual_mm: residual(i),
            excluded: excluded[i],
            normal_residual_deg: p.normals.map(|n| normal_angle_deg(&transform, &n)),
        })
        .collect();
    Ok(Calibration {
        transform,
        mapping,
        models,
        orientation,
        rmse_mm,
        pairs: pair_fits,
        spread_mm: sv,
        uncertainty,
        warnings,
    })
}
