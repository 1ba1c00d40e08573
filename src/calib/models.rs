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
    /// Rigid, then a tensor-product cubic B-spline correction field (ridge; its control grid
    /// chosen by leave-one-out).
    Bspline,
}

impl ModelKind {
    /// Every model, simplest first (the order of the one-standard-error rule).
    pub const ALL: [ModelKind; 5] = [
        ModelKind::Rigid,
        ModelKind::Similarity,
        ModelKind::Affine,
        ModelKind::Poly2,
        ModelKind::Bspline,
    ];

    /// Its lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            ModelKind::Rigid => "rigid",
            ModelKind::Similarity => "similarity",
            ModelKind::Affine => "affine",
            ModelKind::Poly2 => "poly2",
            ModelKind::Bspline => "bspline",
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
            ModelKind::Bspline => 6 + 3 * Basis::Bspline { intervals: 2 }.terms(),
        }
    }

    /// Fewest pairs it is fitted to: enough that leave-one-out still leaves it determined with
    /// redundancy (a rigid fit from 3 pairs has none).
    pub fn min_positions(self) -> usize {
        match self {
            ModelKind::Rigid | ModelKind::Similarity => 4,
            ModelKind::Affine => 6,
            ModelKind::Poly2 | ModelKind::Bspline => 12,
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
                format!("unknown model '{s}'; expected rigid, similarity, affine, poly2 or bspline")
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

/// The functions of a correction field, of u = (p_S − centre) / half-extent per axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Basis {
    /// The 10 monomials 1, x, y, z, x², y², z², xy, xz, yz.
    Poly2,
    /// Tensor-product uniform cubic B-splines on [−1, 1]³ with `intervals` per axis:
    /// (intervals + 3)³ functions, index (i · m + j) · m + k for m = intervals + 3; u is clamped
    /// to the box (constant beyond it).
    Bspline {
        /// Knot intervals per axis.
        intervals: usize,
    },
}

impl Basis {
    /// Its number of functions.
    pub fn terms(self) -> usize {
        match self {
            Basis::Poly2 => POLY2_TERMS,
            Basis::Bspline { intervals } => (intervals + 3).pow(3),
        }
    }

    /// Its functions at `u`.
    fn values(self, u: &Vector3<f64>) -> Vec<f64> {
        match self {
            Basis::Poly2 => monomials(u).to_vec(),
            Basis::Bspline { intervals } => {
                let m = intervals + 3;
                let along: Vec<(usize, [f64; 4])> =
                    (0..3).map(|k| bspline(u[k], intervals)).collect();
                let mut out = vec![0.0; m * m * m];
                for (a, wa) in along[0].1.iter().enumerate() {
                    for (b, wb) in along[1].1.iter().enumerate() {
                        for (c, wc) in along[2].1.iter().enumerate() {
                            let (i, j, k) = (along[0].0 + a, along[1].0 + b, along[2].0 + c);
                            out[(i * m + j) * m + k] = wa * wb * wc;
                        }
                    }
                }
                out
            }
        }
    }
}

/// The four uniform cubic B-splines that are not zero at `u` (clamped to [−1, 1]) on
/// `intervals` knot intervals: the index of the first, and their values (summing to 1).
fn bspline(u: f64, intervals: usize) -> (usize, [f64; 4]) {
    let t = (u.clamp(-1.0, 1.0) + 1.0) / 2.0 * intervals as f64;
    let i = (t.floor() as usize).min(intervals - 1);
    let f = t - i as f64;
    let g = 1.0 - f;
    (
        i,
        [
            g * g * g / 6.0,
            (3.0 * f * f * f - 6.0 * f * f + 4.0) / 6.0,
            (-3.0 * f * f * f + 3.0 * f * f + 3.0 * f + 1.0) / 6.0,
            f * f * f / 6.0,
        ],
    )
}

/// A correction field Σ_k c_k φ_k(u), u = (p_S − centre) / half-extent per axis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Field {
    /// Its functions.
    pub basis: Basis,
    /// Centre of the normalisation (scanner frame, mm).
    pub center_mm: [f64; 3],
    /// Half-extent of the normalisation per axis (mm).
    pub half_extent_mm: [f64; 3],
    /// The ridge penalty chosen.
    pub lambda: f64,
    /// Its effective number of terms per axis (the trace of the ridge's hat matrix, at most
    /// the basis's functions).
    pub effective_terms: f64,
    /// Coefficients (mm), one row per function of the basis, one column per base axis.
    pub coefficients_mm: Vec<[f64; 3]>,
}

impl Field {
    fn normalised(&self, p: &Point3<f64>) -> Vector3<f64> {
        Vector3::from_fn(|k, _| (p[k] - self.center_mm[k]) / self.half_extent_mm[k])
    }

    /// The correction at `p` (base frame, mm).
    pub fn at(&self, p: &Point3<f64>) -> Vector3<f64> {
        let phi = self.basis.values(&self.normalised(p));
        phi.iter()
            .zip(&self.coefficients_mm)
            .fold(Vector3::zeros(), |acc, (v, c)| acc + Vector3::from(*c) * *v)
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
    check_determined(kind, pairs)?;
    let s: Vec<Point3<f64>> = pairs.iter().map(|p| p.scanner).collect();
    let r: Vec<Point3<f64>> = pairs.iter().map(|p| p.robot).collect();
    let refuse = || undetermined(kind, &s);
    let rigid = |scale: bool| fit_similarity(&s, &r, None, scale).map_err(|_| refuse());
    let (linear, field) = match kind {
        ModelKind::Rigid => (rigid(false)?.to_rows(), None),
        ModelKind::Similarity => (rigid(true)?.to_rows(), None),
        ModelKind::Affine => (affine(&s, &r).ok_or_else(refuse)?, None),
        ModelKind::Poly2 | ModelKind::Bspline => return Ok(field_on(kind, &rigid(false)?, pairs)),
    };
    Ok(Mapping {
        field,
        ..Mapping::linear(kind, linear, &s)
    })
}

/// poly2 or bspline (`kind`) on the rigid fit `base` of `pairs`: the ridge field of its
/// residuals added to it (for a calibration whose rigid part was fitted robustly, weighted or
/// with the directions; [`fit_model`] fits its own). Needs [`ModelKind::min_positions`] pairs.
pub fn field_on(
    kind: ModelKind,
    base: &crate::geometry::Similarity,
    pairs: &[Correspondence],
) -> Mapping {
    let s: Vec<Point3<f64>> = pairs.iter().map(|p| p.scanner).collect();
    let residuals: Vec<Vector3<f64>> = pairs
        .iter()
        .map(|p| p.robot - base.apply(&p.scanner))
        .collect();
    let bases: &[Basis] = if kind == ModelKind::Bspline {
        &[
            Basis::Bspline { intervals: 1 },
            Basis::Bspline { intervals: 2 },
        ]
    } else {
        &[Basis::Poly2]
    };
    Mapping {
        field: Some(ridge_field(&s, &residuals, bases)),
        ..Mapping::linear(kind, base.to_rows(), &s)
    }
}

/// Refuses what `kind` cannot be fitted to: fewer pairs than [`ModelKind::min_positions`], or
/// (for a linear map or a field) positions that do not span all three directions.
pub fn check_determined(kind: ModelKind, pairs: &[Correspondence]) -> Result<(), ModelError> {
    let n = pairs.len();
    if n < kind.min_positions() {
        return Err(ModelError::TooFew {
            model: kind.name(),
            needed: kind.min_positions(),
            found: n,
        });
    }
    let s: Vec<Point3<f64>> = pairs.iter().map(|p| p.scanner).collect();
    let spread = spread_mm(&s);
    let spans = spread[2] > 1e-3 * spread[0]; // false for NaN too
    if kind >= ModelKind::Affine && !spans {
        return Err(undetermined(kind, &s));
    }
    Ok(())
}

/// The error of `kind` on positions `s` that do not determine it, with their spread.
fn undetermined(kind: ModelKind, s: &[Point3<f64>]) -> ModelError {
    let spread = spread_mm(s);
    ModelError::Undetermined {
        model: kind.name(),
        spread_mm: spread[0],
        smallest_mm: spread[2],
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

/// The ridge field of `residuals` at `s`: for each basis of `bases` and each λ of
/// [`LAMBDAS`], the leave-one-out residuals in closed form (eᵢ / (1 − Hᵢᵢ)); the pair with the
/// smallest mean LOO norm. poly2 normalises by one half-extent (its largest), a B-spline by
/// the box of `s` per axis.
fn ridge_field(s: &[Point3<f64>], residuals: &[Vector3<f64>], bases: &[Basis]) -> Field {
    let n = s.len();
    let c = s.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n as f64;
    let per_axis = Vector3::from_fn(|k, _| {
        s.iter()
            .map(|p| (p[k] - c[k]).abs())
            .fold(0.0, f64::max)
            .max(1e-9)
    });
    let y = DMatrix::from_fn(n, 3, |i, a| residuals[i][a]);
    let mut best: Option<(f64, Field)> = None;
    for &basis in bases {
        let half = match basis {
            Basis::Poly2 => Vector3::repeat(per_axis.max()),
            Basis::Bspline { .. } => per_axis,
        };
        let p = basis.terms();
        let rows: Vec<Vec<f64>> = s
            .iter()
            .map(|q| basis.values(&(q.coords - c).component_div(&half)))
            .collect();
        let f = DMatrix::from_fn(n, p, |i, k| rows[i][k]);
        let ftf = f.transpose() * &f;
        let fty = f.transpose() * &y;
        for &lambda in &LAMBDAS {
            let Some(chol) = (&ftf + DMatrix::identity(p, p) * lambda).cholesky() else {
                continue;
            };
            let inv = chol.inverse();
            let w = &inv * &fty;
            let fitted = &f * &w;
            let h: Vec<f64> = (0..n)
                .map(|i| (f.row(i) * &inv * f.row(i).transpose())[(0, 0)])
                .collect();
            let loo = (0..n)
                .map(|i| {
                    let e = Vector3::from_fn(|a, _| y[(i, a)] - fitted[(i, a)]);
                    e.norm() / (1.0 - h[i]).max(1e-9)
                })
                .sum::<f64>()
                / n as f64;
            if best.as_ref().is_none_or(|(b, _)| loo < *b) {
                let field = Field {
                    basis,
                    center_mm: c.into(),
                    half_extent_mm: half.into(),
                    lambda,
                    effective_terms: h.iter().sum(),
                    coefficients_mm: (0..p).map(|k| [w[(k, 0)], w[(k, 1)], w[(k, 2)]]).collect(),
                };
                best = Some((loo, field));
            }
        }
    }
    best.expect("a positive ridge penalty makes the system positive definite")
        .1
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
        assert_eq!(scores.len(), 5, "18 pairs: every model");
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
    fn bspline_follows_a_smooth_field_and_reads_back() {
        // A wave along x that no quadratic follows, on 4 × 4 × 3 positions.
        let wave = |p: &Point3<f64>| Point3::new(p.x, p.y, p.z + 0.2 * (p.x / 60.0).sin());
        let mut pairs = Vec::new();
        for i in 0..4 {
            for j in 0..4 {
                for k in 0..3 {
                    let p = Point3::new(
                        -120.0 + 80.0 * i as f64 + 3.0 * k as f64,
                        -90.0 + 60.0 * j as f64,
                        700.0 + 60.0 * k as f64 + 2.0 * j as f64,
                    );
                    pairs.push(Correspondence::new(format!("p{i}{j}{k}"), p, wave(&p)));
                }
            }
        }
        let scores = compare_models(&pairs);
        let get = |k| scores.iter().find(|s| s.name == k).unwrap().cv_mean_mm;
        println!("{scores:?}");
        assert!(
            get(ModelKind::Bspline) < 0.5 * get(ModelKind::Poly2),
            "{scores:?}"
        );
        let m = fit_model(ModelKind::Bspline, &pairs).unwrap();
        let back: Mapping = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
        let q = Point3::new(15.0, 20.0, 760.0);
        assert!((back.apply(&q) - m.apply(&q)).norm() < 1e-9);
        // The B-splines of a point sum to one.
        let (_, w) = bspline(0.37, 2);
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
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
