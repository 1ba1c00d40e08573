//! Least-squares similarity and rigid transforms between corresponding point sets: Umeyama,
//! "Least-squares estimation of transformation parameters between two point patterns", IEEE
//! PAMI 13(4), 1991 (Kabsch's solution with the reflection guard, plus the optional scale).
//!
//! Minimises Σ wᵢ |yᵢ − (c R xᵢ + t)|² over the rotation R (det +1), translation t and, when
//! asked, the scale c (otherwise c = 1). With centroids μ, variance σ²ₓ and cross-covariance
//! Σ = U D Vᵀ of the weighted, centred points: R = U S Vᵀ with S = diag(1, 1, sign(det U det V)),
//! c = tr(D S) / σ²ₓ, t = μ_y − c R μ_x.

use nalgebra::{DMatrix, DVector, Matrix3, Point3, Rotation3, Vector3};

/// A similarity transform p ↦ c R p + t (rigid when c = 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Similarity {
    /// Rotation (det +1).
    pub rotation: Rotation3<f64>,
    /// Translation (mm).
    pub translation: Vector3<f64>,
    /// Scale (1 for a rigid transform).
    pub scale: f64,
}

impl Similarity {
    /// Applies the transform.
    pub fn apply(&self, p: &Point3<f64>) -> Point3<f64> {
        Point3::from(self.rotation * p.coords * self.scale + self.translation)
    }

    /// The 4×4 homogeneous matrix, row-major (scale folded into the upper 3×3).
    pub fn to_rows(&self) -> [[f64; 4]; 4] {
        let m = self.rotation.matrix() * self.scale;
        let t = self.translation;
        [
            [m[(0, 0)], m[(0, 1)], m[(0, 2)], t.x],
            [m[(1, 0)], m[(1, 1)], m[(1, 2)], t.y],
            [m[(2, 0)], m[(2, 1)], m[(2, 2)], t.z],
            [0.0, 0.0, 0.0, 1.0],
        ]
    }
}

/// Why no transform can be fitted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RigidError {
    /// The two sets differ in size, or hold fewer than three points.
    #[error("need at least 3 corresponding point pairs of equal count, got {source_points} and {target_points}")]
    Count {
        /// Source points.
        source_points: usize,
        /// Target points.
        target_points: usize,
    },
    /// The source points are collinear (or coincide): the rotation about their line is free.
    #[error("the source points are collinear: the rotation is not determined")]
    Collinear,
    /// A weight is negative or not finite, or all are zero.
    #[error("weights must be finite, non-negative and not all zero")]
    Weights,
}

/// Umeyama's estimate in any dimension m: `source` and `target` are m × n matrices of column
/// points. Returns (R, t, c). Needs n ≥ m, and the centred source of rank ≥ m − 1 (for m = 3:
/// not collinear).
pub fn umeyama(
    source: &DMatrix<f64>,
    target: &DMatrix<f64>,
    weights: Option<&[f64]>,
    with_scale: bool,
) -> Result<(DMatrix<f64>, DVector<f64>, f64), RigidError> {
    let (m, n) = source.shape();
    if n < m.max(3) || target.shape() != (m, n) || weights.is_some_and(|w| w.len() != n) {
        return Err(RigidError::Count {
            source_points: n,
            target_points: target.ncols(),
        });
    }
    let w: Vec<f64> = weights.map_or_else(|| vec![1.0; n], |w| w.to_vec());
    let wsum: f64 = w.iter().sum();
    if w.iter().any(|v| !v.is_finite() || *v < 0.0) || wsum <= 0.0 {
        return Err(RigidError::Weights);
    }
    let wv = DVector::from_vec(w.clone());
    let mx = source * &wv / wsum;
    let my = target * &wv / wsum;
    let mut cov = DMatrix::<f64>::zeros(m, m);
    let mut spread = DMatrix::<f64>::zeros(m, m);
    let mut var_x = 0.0;
    for (k, wk) in w.iter().enumerate() {
        let dx = source.column(k) - &mx;
        let dy = target.column(k) - &my;
        cov += &dy * dx.transpose() * *wk;
        spread += &dx * dx.transpose() * *wk;
        var_x += dx.norm_squared() * wk;
    }
    cov /= wsum;
    var_x /= wsum;
    let mut sv: Vec<f64> = spread.singular_values().iter().copied().collect();
    sv.sort_by(|a, b| b.total_cmp(a));
    if m >= 2 && sv[m - 2] <= 1e-12 * sv[0].max(1e-300) {
        return Err(RigidError::Collinear);
    }
    let svd = cov.clone().svd(true, true);
    let (u, v_t) = (svd.u.expect("computed"), svd.v_t.expect("computed"));
    // nalgebra orders singular values descending, so the reflection guard flips the smallest.
    let mut s = DMatrix::<f64>::identity(m, m);
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
    if u.determinant() * v_t.determinant() < 0.0 {
        s[(order[m - 1], order[m - 1])] = -1.0;
    }
    let r = &u * &s * &v_t;
    let scale = if with_scale {
        (0..m)
            .map(|k| svd.singular_values[k] * s[(k, k)])
            .sum::<f64>()
            / var_x
    } else {
        1.0
    };
    let t = &my - &r * &mx * scale;
    Ok((r, t, scale))
}

/// The rigid transform mapping the points `source` onto `target` and, at once, the unit
/// directions `source_dirs` onto `target_dirs`: it minimises Σ wᵢ |yᵢ − R xᵢ − t|² +
/// Σ vⱼ |bⱼ − R aⱼ|² (a direction's residual is its angle in radians, for small angles), so
/// with wᵢ = 1/σᵢ² (mm⁻²) and vⱼ = 1/σⱼ² (rad⁻²) each term counts by its uncertainty. The
/// rotation is the SVD solution of H = Σ wᵢ (yᵢ − ȳ)(xᵢ − x̄)ᵀ + Σ vⱼ bⱼ aⱼᵀ (reflection
/// guarded), t = ȳ − R x̄ with weighted centroids: the directions do not move them.
pub fn fit_rigid_with_directions(
    source: &[Point3<f64>],
    target: &[Point3<f64>],
    point_weights: &[f64],
    source_dirs: &[Vector3<f64>],
    target_dirs: &[Vector3<f64>],
    dir_weights: &[f64],
) -> Result<Similarity, RigidError> {
    let n = source.len();
    if n < 3
        || target.len() != n
        || point_weights.len() != n
        || source_dirs.len() != target_dirs.len()
        || dir_weights.len() != source_dirs.len()
    {
        return Err(RigidError::Count {
            source_points: n,
            target_points: target.len(),
        });
    }
    let all = point_weights.iter().chain(dir_weights);
    let wsum: f64 = point_weights.iter().sum();
    if all.clone().any(|v| !v.is_finite() || *v < 0.0) || wsum <= 0.0 {
        return Err(RigidError::Weights);
    }
    let centroid = |p: &[Point3<f64>]| {
        p.iter()
            .zip(point_weights)
            .fold(Vector3::zeros(), |a, (p, w)| a + p.coords * *w)
            / wsum
    };
    let (mx, my) = (centroid(source), centroid(target));
    let mut h = Matrix3::zeros();
    for ((x, y), w) in source.iter().zip(target).zip(point_weights) {
        h += (y.coords - my) * (x.coords - mx).transpose() * *w;
    }
    for ((a, b), v) in source_dirs.iter().zip(target_dirs).zip(dir_weights) {
        h += b * a.transpose() * *v;
    }
    let svd = h.svd(true, true);
    let (u, v_t) = (svd.u.expect("computed"), svd.v_t.expect("computed"));
    let sv = svd.singular_values;
    // Rank 2 fixes a rotation (the guard settles the third axis); rank 1 leaves one free.
    let mut sorted = [sv[0], sv[1], sv[2]];
    sorted.sort_by(|a, b| b.total_cmp(a));
    let determined = sorted[1] > 1e-12 * sorted[0];
    if !determined {
        return Err(RigidError::Collinear);
    }
    let mut s = Matrix3::identity();
    if u.determinant() * v_t.determinant() < 0.0 {
        s[(sv.imin(), sv.imin())] = -1.0;
    }
    let rotation = Rotation3::from_matrix_unchecked(u * s * v_t);
    Ok(Similarity {
        rotation,
        translation: my - rotation * mx,
        scale: 1.0,
    })
}

/// Fits the 3D transform mapping `source` onto `target` (see the module docs); `weights`
/// default to 1, `with_scale` estimates c. Centred sums keep points far from the origin
/// (10⁶ mm) precise.
pub fn fit_similarity(
    source: &[Point3<f64>],
    target: &[Point3<f64>],
    weights: Option<&[f64]>,
    with_scale: bool,
) -> Result<Similarity, RigidError> {
    let as_matrix = |p: &[Point3<f64>]| DMatrix::from_fn(3, p.len(), |r, c| p[c][r]);
    if source.len() != target.len() {
        return Err(RigidError::Count {
            source_points: source.len(),
            target_points: target.len(),
        });
    }
    let (r, t, scale) = umeyama(&as_matrix(source), &as_matrix(target), weights, with_scale)?;
    let rotation = Rotation3::from_matrix_unchecked(Matrix3::from_fn(|i, j| r[(i, j)]));
    Ok(Similarity {
        rotation,
        translation: Vector3::new(t[0], t[1], t[2]),
        scale,
    })
}

/// An isometry as the 4 × 4 row-major array of the JSON documents (mm).
pub fn isometry_rows(t: &nalgebra::Isometry3<f64>) -> [[f64; 4]; 4] {
    let m = t.to_homogeneous();
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_fix_the_rotation_that_collinear_points_leave_free() {
        let r = Rotation3::from_euler_angles(0.2, -0.5, 1.3);
        let t = Vector3::new(300.0, -20.0, 900.0);
        // Three collinear points leave the rotation about their line free; one direction off
        // that line fixes it.
        let src: Vec<Point3<f64>> = (0..3)
            .map(|k| Point3::new(10.0 * k as f64, 0.0, 700.0))
            .collect();
        let dst: Vec<Point3<f64>> = src.iter().map(|p| r * p + t).collect();
        let w = [1.0; 3];
        assert!(fit_rigid_with_directions(&src, &dst, &w, &[], &[], &[]).is_err());
        let a = Vector3::new(0.0, 0.3, 1.0).normalize();
        let fit = fit_rigid_with_directions(&src, &dst, &w, &[a], &[r * a], &[1e4]).unwrap();
        assert!((fit.rotation.matrix() - r.matrix()).abs().max() < 1e-9);
        assert!((fit.translation - t).norm() < 1e-7);
    }

    fn pts(v: &[[f64; 3]]) -> Vec<Point3<f64>> {
        v.iter().map(|p| Point3::new(p[0], p[1], p[2])).collect()
    }

    #[test]
    fn umeyama_published_example() {
        // Umeyama 1991, section IV (2D): x = (0,0), (1,0), (0,2); y = (0,0), (-1,0), (0,2).
        // Published: R = [[0.832, 0.555], [-0.555, 0.832]], c = 0.721, t = (-0.800, 0.400).
        let x = DMatrix::from_column_slice(2, 3, &[0.0, 0.0, 1.0, 0.0, 0.0, 2.0]);
        let y = DMatrix::from_column_slice(2, 3, &[0.0, 0.0, -1.0, 0.0, 0.0, 2.0]);
        let (r, t, c) = umeyama(&x, &y, None, true).unwrap();
        for (got, want) in [
            (r[(0, 0)], 0.832),
            (r[(0, 1)], 0.555),
            (r[(1, 0)], -0.555),
            (r[(1, 1)], 0.832),
            (c, 0.721),
            (t[0], -0.800),
            (t[1], 0.400),
        ] {
            assert!((got - want).abs() < 5e-4, "{got} vs {want}");
        }
        assert!((r.determinant() - 1.0).abs() < 1e-12);
        // Without scale: the same rotation (it does not depend on c), c = 1, and t = μy − R μx.
        let (r1, t1, c1) = umeyama(&x, &y, None, false).unwrap();
        assert!((&r1 - &r).norm() < 1e-12 && c1 == 1.0);
        let (mx, my) = (
            DVector::from_vec(vec![1.0 / 3.0, 2.0 / 3.0]),
            DVector::from_vec(vec![-1.0 / 3.0, 2.0 / 3.0]),
        );
        assert!((t1 - (my - &r * mx)).norm() < 1e-12);
    }

    #[test]
    fn noise_free_pairs_recover_the_transform_far_from_the_origin() {
        let truth = Similarity {
            rotation: Rotation3::from_euler_angles(0.3, -1.1, 2.0),
            translation: Vector3::new(1.0e6, -2.5e5, 7.0e5),
            scale: 1.0,
        };
        let src = pts(&[
            [10.0, 0.0, 760.0],
            [-80.0, 40.0, 700.0],
            [60.0, -70.0, 820.0],
            [5.0, 90.0, 790.0],
            [-30.0, -20.0, 740.0],
        ]);
        let dst: Vec<_> = src.iter().map(|p| truth.apply(p)).collect();
        let fit = fit_similarity(&src, &dst, None, false).unwrap();
        assert!((fit.rotation.matrix() - truth.rotation.matrix()).norm() < 1e-12);
        assert!((fit.translation - truth.translation).norm() < 1e-9 * 1e6);
        for (p, q) in src.iter().zip(&dst) {
            assert!(
                (fit.apply(p) - q).norm() < 1e-9,
                "{}",
                (fit.apply(p) - q).norm()
            );
        }
        let scaled: Vec<_> = src
            .iter()
            .map(|p| Point3::from(truth.apply(p).coords * 1.0))
            .collect();
        assert!((fit_similarity(&src, &scaled, None, true).unwrap().scale - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_reflected_target_still_gives_a_proper_rotation() {
        // The mirror image of a non-planar set: the best orthogonal map is a reflection; the
        // guard returns the best rotation instead.
        let src = pts(&[
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ]);
        let dst: Vec<_> = src.iter().map(|p| Point3::new(-p.x, p.y, p.z)).collect();
        let fit = fit_similarity(&src, &dst, None, false).unwrap();
        let m = fit.rotation.matrix();
        assert!((m.determinant() - 1.0).abs() < 1e-12);
        assert!((m.transpose() * m - Matrix3::identity()).norm() < 1e-12);
    }

    #[test]
    fn bad_inputs_are_errors() {
        let line = pts(&[
            [0.0, 0.0, 0.0],
            [1.0, 1.0, 1.0],
            [2.0, 2.0, 2.0],
            [3.0, 3.0, 3.0],
        ]);
        assert_eq!(
            fit_similarity(&line, &line, None, false),
            Err(RigidError::Collinear)
        );
        assert!(matches!(
            fit_similarity(&line[..2], &line[..2], None, false),
            Err(RigidError::Count { .. })
        ));
        assert_eq!(
            fit_similarity(&line, &line, Some(&[1.0, -1.0, 1.0, 1.0]), false),
            Err(RigidError::Weights)
        );
    }
}
