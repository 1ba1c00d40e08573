//! Models of the map from the scanner frame `S` to the robot base frame `B` (mm), fitted to
//! point pairs by linear least squares: `rigid` (6 parameters, the published method),
//! `similarity` (7: one scale too), `affine` (12: scale and shear of the scanner, linear robot
//! errors) and `poly2` (the rigid fit, then a smooth quadratic correction field of its residuals
//! over the measuring volume: 10 monomials of the normalised scanner coordinates per axis, by
//! ridge least squares with its λ chosen by leave-one-out on the calibration pairs only).

use super::correspondence::{spread_mm, Correspondence};
use crate::geometry::fit_similarity;
use nalgebra::{DMatrix, Matrix3, Point3, Vector3};
use serde::{Deserialize, Serialize};

/// A model's name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ModelKind {
    /// Rotation and translation.
    Rigid,
    /// Rotation, translation and one scale.
    Similarity,
    /// A general linear map and a translation.
    Affine,
    /// Rigid, then a quadratic correction field (ridge).
    Poly2,
}

impl ModelKind {
    /// Every model, simplest first (the order of the one-standard-error rule).
    pub const ALL: [ModelKind; 4] = [
        ModelKind::Rigid,
        ModelKind::Similarity,
        ModelKind::Affine,
        ModelKind::Poly2,
    ];

    /// Its lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Rigid => "rigid",
            ModelKind::Similarity => "similarity",
            ModelKind::Affine => "affine",
            ModelKind::Poly2 => "poly2",
        }
    }

    /// Its parameters (for poly2 the rigid six and the 30 coefficients, which the ridge
    /// penalty shrinks).
    pub fn parameters(self) -> usize {
        match self {
            ModelKind::Rigid => 6,
            ModelKind::Similarity => 7,
            ModelKind::Affine => 12,
            ModelKind::Poly2 => 6 + 3 * POLY2_TERMS,
        }
    }

    /// Fewest pairs it is fitted to: enough that leave-one-out still leaves it determined with
    /// redundancy (a rigid fit from 3 pairs has none).
    pub fn min_positions(self) -> usize {
        match self {
            ModelKind::Rigid | ModelKind::Similarity => 4,
            ModelKind::Affine => 6,
            ModelKind::Poly2 => 12,
        }
    }
}

impl std::str::FromStr for ModelKind {
    type Err = String;

    fn from_str(s: &str) -> Result<ModelKind, String> {
        ModelKind::ALL
            .into_iter()
            .find(|k| k.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| {
                format!("unknown model '{s}'; expected rigid, similarity, affine or poly2")
            })
    }
}

/// Why a model cannot be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// Too few pairs for its parameters.
    #[error("the {model} model needs at least {needed} positions, {found} are usable")]
    TooFew {
        /// The model.
        model: &'static str,
        /// Pairs needed.
        needed: usize,
        /// Pairs given.
        found: usize,
    },
    /// The positions do not span the directions the model needs.
    #[error("the {model} model cannot be determined: the positions span {spread_mm:.1} × {smallest_mm:.2} mm across their thinnest direction")]
    Undetermined {
        /// The model.
        model: &'static str,
        /// Their largest spread (mm).
        spread_mm: f64,
        /// Their smallest spread (mm).
        smallest_mm: f64,
    },
}

/// Quadratic monomials of poly2: 1, x, y, z, x², y², z², xy, xz, yz.
pub const POLY2_TERMS: usize = 10;

/// Ridge penalties tried for poly2 (on coordinates normalised to [−1, 1]).
const LAMBDAS: [f64; 9] = [1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.3, 1.0];

/// A fitted map from `S` to `B` (mm), with the scanner-frame box it was fitted in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mapping {
    /// Which model.
    pub name: ModelKind,
    /// The linear part, 4 × 4 row-major: p_B = M p_S (rigid, similarity, affine; poly2's rigid
    /// part).
    pub linear: [[f64; 4]; 4],
    /// poly2: the correction field, added to the linear part.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub field: Option<Field>,
    /// Smallest scanner coordinates of the pairs it was fitted to (mm).
    pub valid_min_mm: [f64; 3],
    /// Largest scanner coordinates of the pairs it was fitted to (mm).
    pub valid_max_mm: [f64; 3],
}

/// poly2's correction field: Σ_k c_k φ_k(u), u = (p_S − centre) / half-extent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Field {
    /// Centre of the normalisation (scanner frame, mm).
    pub center_mm: [f64; 3],
    /// Half-extent of the normalisation (mm).
    pub half_extent_mm: f64,
    /// The ridge penalty chosen.
    pub lambda: f64,
    /// Its effective number of terms per axis (the trace of the ridge's hat matrix, at most
    /// [`POLY2_TERMS`]).
    pub effective_terms: f64,
    /// Coefficients (mm), one row per monomial (1, x, y, z, x², y², z², xy, xz, yz), one
    /// column per base axis.
    pub coefficients_mm: Vec<[f64; 3]>,
}

impl Field {
    fn monomials(&self, p: &Point3<f64>) -> [f64; POLY2_TERMS] {
        let c = Vector3::from(self.center_mm);
        let u = (p.coords - c) / self.half_extent_mm;
        monomials(&u)
    }

    /// The correction at `p` (base frame, mm).
    pub fn at(&self, p: &Point3<f64>) -> Vector3<f64> {
        let phi = self.monomials(p);
        (0..POLY2_TERMS).fold(Vector3::zeros(), |acc, k| {
            acc + Vector3::from(self.coefficients_mm[k]) * phi[k]
        })
    }
}

fn monomials(u: &Vector3<f64>) -> [f64; POLY2_TERMS] {
    let (x, y, z) = (u.x, u.y, u.z);
    [1.0, x, y, z, x * x, y * y, z * z, x * y, x * z, y * z]
}

impl Mapping {
    /// The parameters its residuals lose to the fit: the model's, with poly2's field counted by
    /// its effective terms.
    pub fn fitted_parameters(&self) -> f64 {
        match &self.field {
            Some(f) => 6.0 + 3.0 * f.effective_terms,
            None => self.name.parameters() as f64,
        }
    }

    /// The linear map `m` (4 × 4 rows) as a model `name` valid over the box of `scanner`.
    pub fn linear(name: ModelKind, m: [[f64; 4]; 4], scanner: &[Point3<f64>]) -> Mapping {
        let (lo, hi) = bounds(scanner);
        Mapping {
            name,
            linear: m,
            field: None,
            valid_min_mm: lo,
            valid_max_mm: hi,
        }
    }

    /// Maps `p` (scanner frame, mm) into the base frame (mm).
    pub fn apply(&self, p: &Point3<f64>) -> Point3<f64> {
        let m = &self.linear;
        let lin = Point3::from(Vector3::from_fn(|i, _| {
            m[i][0] * p.x + m[i][1] * p.y + m[i][2] * p.z + m[i][3]
        }));
        match &self.field {
            Some(f) => lin + f.at(p),
            None => lin,
        }
    }

    /// True when `p` lies in the box the model was fitted in, grown by `margin_mm`.
    pub fn covers(&self, p: &Point3<f64>, margin_mm: f64) -> bool {
        (0..3).all(|k| {
            p[k] >= self.valid_min_mm[k] - margin_mm && p[k] <= self.valid_max_mm[k] + margin_mm
        })
    }
}

/// Fits `kind` to `pairs` (all of them, equally weighted).
pub fn fit_model(kind: ModelKind, pairs: &[Correspondence]) -> Result<Mapping, ModelError> {
    let n = pairs.len();
    if n < kind.min_positions() {
        return Err(ModelError::TooFew {
            model: kind.name(),
            needed: kind.min_positions(),
            found: n,
        });
    }
    let s: Vec<Point3<f64>> = pairs.iter().map(|p| p.scanner).collect();
    let r: Vec<Point3<f64>> = pairs.iter().map(|p| p.robot).collect();
    let spread = spread_mm(&s);
    let undetermined = || ModelError::Undetermined {
        model: kind.name(),
        spread_mm: spread[0],
        smallest_mm: spread[2],
    };
    // A linear map or a field needs the positions to span all three directions.
    let spans = spread[2] > 1e-3 * spread[0]; // false for NaN too
    if kind >= ModelKind::Affine && !spans {
        return Err(undetermined());
    }
    let rigid = |scale: bool| fit_similarity(&s, &r, None, scale).map_err(|_| undetermined());
    let (linear, field) = match kind {
        ModelKind::Rigid => (rigid(false)?.to_rows(), None),
        ModelKind::Similarity => (rigid(true)?.to_rows(), None),
        ModelKind::Affine => (affine(&s, &r).ok_or_else(undetermined)?, None),
        ModelKind::Poly2 => return Ok(poly2_on(&rigid(false)?, pairs)),
    };
    Ok(Mapping {
        field,
        ..Mapping::linear(kind, linear, &s)
    })
}

/// poly2 on the rigid (or similarity) fit `base` of `pairs`: the ridge field of its residuals
/// added to it (for a calibration whose rigid part was fitted robustly, weighted or with the
/// directions; [`fit_model`] fits its own). Needs [`ModelKind::min_positions`] pairs.
pub fn poly2_on(base: &crate::geometry::Similarity, pairs: &[Correspondence]) -> Mapping {
    let s: Vec<Point3<f64>> = pairs.iter().map(|p| p.scanner).collect();
    let residuals: Vec<Vector3<f64>> = pairs
        .iter()
        .map(|p| p.robot - base.apply(&p.scanner))
        .collect();
    Mapping {
        field: Some(ridge_field(&s, &residuals)),
        ..Mapping::linear(ModelKind::Poly2, base.to_rows(), &s)
    }
}

/// The smallest and largest coordinates of `points` (mm).
fn bounds(points: &[Point3<f64>]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    (lo, hi)
}

/// The affine map p_B = A p_S + t by least squares about the centroids (precise far from the
/// origin), as 4 × 4 rows; none when the centred scanner points are rank-deficient.
fn affine(s: &[Point3<f64>], r: &[Point3<f64>]) -> Option<[[f64; 4]; 4]> {
    let n = s.len() as f64;
    let cs = s.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n;
    let cr = r.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n;
    let (mut sxx, mut sxy) = (Matrix3::zeros(), Matrix3::zeros());
    for (p, q) in s.iter().zip(r) {
        let (x, y) = (p.coords - cs, q.coords - cr);
        sxx += x * x.transpose();
        sxy += y * x.transpose();
    }
    let a = sxy * sxx.try_inverse()?;
    let t = cr - a * cs;
    if !a.iter().chain(t.iter()).all(|v| v.is_finite()) {
        return None;
    }
    Some([
        [a[(0, 0)], a[(0, 1)], a[(0, 2)], t.x],
        [a[(1, 0)], a[(1, 1)], a[(1, 2)], t.y],
        [a[(2, 0)], a[(2, 1)], a[(2, 2)], t.z],
        [0.0, 0.0, 0.0, 1.0],
    ])
}

/// The ridge field of `residuals` at `s`: for each λ of [`LAMBDAS`], the leave-one-out
/// residuals in closed form (e_i / (1 − H_ii)); the λ with the smallest mean LOO norm.
fn ridge_field(s: &[Point3<f64>], residuals: &[Vector3<f64>]) -> Field {
    let n = s.len();
    let c = s.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n as f64;
    let half = s
        .iter()
        .map(|p| (p.coords - c).abs().max())
        .fold(0.0, f64::max)
        .max(1e-9);
    let f = DMatrix::from_fn(n, POLY2_TERMS, |i, k| {
        monomials(&((s[i].coords - c) / half))[k]
    });
    let y = DMatrix::from_fn(n, 3, |i, a| residuals[i][a]);
    let ftf = f.transpose() * &f;
    let fty = f.transpose() * &y;
    let solve = |lambda: f64| {
        let m = &ftf + DMatrix::identity(POLY2_TERMS, POLY2_TERMS) * lambda;
        let inv = m.cholesky()?.inverse();
        let w = &inv * &fty;
        let fitted = &f * &w;
        let trace: f64 = (0..n)
            .map(|i| (f.row(i) * &inv * f.row(i).transpose())[(0, 0)])
            .sum();
        let loo: f64 = (0..n)
            .map(|i| {
                let h = (f.row(i) * &inv * f.row(i).transpose())[(0, 0)];
                let e = Vector3::from_fn(|a, _| y[(i, a)] - fitted[(i, a)]);
                e.norm() / (1.0 - h).max(1e-9)
            })
            .sum::<f64>()
            / n as f64;
        Some((loo, lambda, w, trace))
    };
    let (_, lambda, w, effective_terms) = LAMBDAS
        .iter()
        .filter_map(|&l| solve(l))
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .expect("a positive ridge penalty makes the system positive definite");
    Field {
        center_mm: c.into(),
        half_extent_mm: half,
        lambda,
        effective_terms,
        coefficients_mm: (0..POLY2_TERMS)
            .map(|k| [w[(k, 0)], w[(k, 1)], w[(k, 2)]])
            .collect(),
    }
}

/// One model's cross-validated errors on a set of pairs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelScore {
    /// The model.
    pub name: ModelKind,
    /// Its parameters.
    pub parameters: usize,
    /// Mean distance (mm) of each held-out robot TCP from where the model fitted without it
    /// puts it.
    pub cv_mean_mm: f64,
    /// Their RMS (mm).
    pub cv_rms_mm: f64,
    /// Their largest (mm).
    pub cv_max_mm: f64,
    /// Standard error of `cv_mean_mm` (mm).
    pub cv_se_mm: f64,
    /// Held-out errors by position (mm), in input order.
    #[serde(skip)]
    pub errors_mm: Vec<f64>,
}

/// Pairs up to which cross-validation leaves one out; beyond, 10 folds (position i in fold
/// i mod 10).
pub const LOO_UP_TO: usize = 40;

/// The cross-validated errors of `kind` on `pairs` (leave-one-out, or 10-fold beyond
/// [`LOO_UP_TO`] pairs): each fold fitted without its pairs, λ included.
pub fn cross_validate(kind: ModelKind, pairs: &[Correspondence]) -> Result<ModelScore, ModelError> {
    let n = pairs.len();
    if n < kind.min_positions() + 1 {
        return Err(ModelError::TooFew {
            model: kind.name(),
            needed: kind.min_positions() + 1,
            found: n,
        });
    }
    let folds = if n <= LOO_UP_TO { n } else { 10 };
    let mut errors = vec![0.0; n];
    for fold in 0..folds {
        let train: Vec<Correspondence> = (0..n)
            .filter(|i| i % folds != fold)
            .map(|i| pairs[i].clone())
            .collect();
        let m = fit_model(kind, &train)?;
        for i in (0..n).filter(|i| i % folds == fold) {
            errors[i] = (pairs[i].robot - m.apply(&pairs[i].scanner)).norm();
        }
    }
    let mean = errors.iter().sum::<f64>() / n as f64;
    let var = errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    Ok(ModelScore {
        name: kind,
        parameters: kind.parameters(),
        cv_mean_mm: mean,
        cv_rms_mm: (errors.iter().map(|e| e * e).sum::<f64>() / n as f64).sqrt(),
        cv_max_mm: errors.iter().copied().fold(0.0, f64::max),
        cv_se_mm: (var / n as f64).sqrt(),
        errors_mm: errors,
    })
}

/// Every model's score on `pairs` that can be cross-validated there, simplest first.
pub fn compare_models(pairs: &[Correspondence]) -> Vec<ModelScore> {
    ModelKind::ALL
        .into_iter()
        .filter_map(|k| cross_validate(k, pairs).ok())
        .collect()
}

/// Differences of mean error below this are no gain (mm): a nanometre, far below any scan.
const NO_GAIN_MM: f64 = 1e-6;

/// The one-standard-error rule: the simplest of `scores` whose mean error is within one
/// standard error of the best mean (or within a nanometre); none when `scores` is empty.
pub fn one_standard_error(scores: &[ModelScore]) -> Option<ModelKind> {
    let best = scores
        .iter()
        .min_by(|a, b| a.cv_mean_mm.total_cmp(&b.cv_mean_mm))?;
    scores
        .iter()
        .filter(|s| s.cv_mean_mm <= best.cv_mean_mm + best.cv_se_mm.max(NO_GAIN_MM))
        .min_by_key(|s| s.name)
        .map(|s| s.name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Vector3};

    fn grid_pairs(map: impl Fn(&Point3<f64>) -> Point3<f64>) -> Vec<Correspondence> {
        let mut out = Vec::new();
        for i in 0..3 {
            for j in 0..3 {
                for k in 0..2 {
                    let p = Point3::new(
                        -100.0 + 100.0 * i as f64,
                        -80.0 + 80.0 * j as f64 + 7.0 * k as f64,
                        700.0 + 120.0 * k as f64 + 5.0 * i as f64,
                    );
                    out.push(Correspondence::new(format!("p{i}{j}{k}"), p, map(&p)));
                }
            }
        }
        out
    }

    #[test]
    fn each_model_recovers_a_map_of_its_own_form_exactly() {
        let r = Rotation3::from_euler_angles(0.3, -0.2, 1.1);
        let t = Vector3::new(400.0, -250.0, 90.0);
        let a =
            r.matrix() * Matrix3::new(1.001, 0.0005, 0.0, 0.0, 0.999, -0.0003, 0.0002, 0.0, 1.0);
        let affine_map = |p: &Point3<f64>| Point3::from(a * p.coords + t);
        let pairs = grid_pairs(affine_map);
        let m = fit_model(ModelKind::Affine, &pairs).unwrap();
        let q = Point3::new(12.0, -34.0, 760.0);
        assert!((m.apply(&q) - affine_map(&q)).norm() < 1e-9);
        // The rigid model cannot follow the shear; affine's held-out error is nil.
        let scores = compare_models(&pairs);
        assert_eq!(scores.len(), 4, "18 pairs: every model");
        let get = |k| scores.iter().find(|s| s.name == k).unwrap().cv_mean_mm;
        assert!(get(ModelKind::Affine) < 1e-9 && get(ModelKind::Rigid) > 0.05);
        assert_eq!(one_standard_error(&scores), Some(ModelKind::Affine));
        // A rigid map: every model fits it, and the rule keeps the simplest.
        let rigid_pairs = grid_pairs(|p| Point3::from(r * p.coords + t));
        let scores = compare_models(&rigid_pairs);
        assert!(scores.iter().all(|s| s.cv_max_mm < 1e-6), "{scores:?}");
        assert_eq!(one_standard_error(&scores), Some(ModelKind::Rigid));
    }

    #[test]
    fn poly2_follows_a_quadratic_sag_that_the_linear_models_cannot() {
        let sag = |p: &Point3<f64>| {
            let d = p.x / 100.0;
            Point3::new(p.x, p.y, p.z - 0.15 * d * d)
        };
        let pairs = grid_pairs(sag);
        let scores = compare_models(&pairs);
        let get = |k| scores.iter().find(|s| s.name == k).unwrap().cv_mean_mm;
        println!("{scores:?}");
        assert!(get(ModelKind::Poly2) < 0.2 * get(ModelKind::Affine));
        assert_eq!(one_standard_error(&scores), Some(ModelKind::Poly2));
        // Its JSON reads back to the same mapping.
        let m = fit_model(ModelKind::Poly2, &pairs).unwrap();
        let back: Mapping = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
        let q = Point3::new(55.0, 20.0, 780.0);
        assert!((back.apply(&q) - m.apply(&q)).norm() < 1e-9);
        assert!(m.covers(&q, 0.0) && !m.covers(&Point3::new(500.0, 0.0, 760.0), 10.0));
    }

    #[test]
    fn too_few_or_coplanar_positions_are_refused_with_the_count_needed() {
        let flat: Vec<Correspondence> = (0..8)
            .map(|i| {
                let p = Point3::new((i % 4) as f64 * 50.0, (i / 4) as f64 * 60.0, 700.0);
                Correspondence::new(format!("p{i}"), p, p)
            })
            .collect();
        assert!(matches!(
            fit_model(ModelKind::Affine, &flat),
            Err(ModelError::Undetermined { .. })
        ));
        let e = fit_model(ModelKind::Poly2, &flat).unwrap_err();
        assert_eq!(
            e.to_string(),
            "the poly2 model needs at least 12 positions, 8 are usable"
        );
    }
}
