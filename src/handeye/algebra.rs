//! The small pieces of linear algebra the hand-eye solvers share: skew matrices, Kronecker
//! products, least squares by SVD, the nearest rotation, quaternions with w ≥ 0, and the relative
//! motions of a set of poses.

use crate::geometry::rotation::{orthonormalise, quaternion_wxyz, rotation_vector};
use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Quaternion, Rotation3, Translation3, UnitQuaternion,
    Vector3, Vector4,
};

/// The skew-symmetric matrix \[v\]× (so that \[v\]× w = v × w).
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The Kronecker product a ⊗ b of two 3 × 3 matrices (9 × 9): with row-major vec,
/// vec(a X bᵀ) = (a ⊗ b) vec(X).
pub fn kron3(a: &Matrix3<f64>, b: &Matrix3<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(9, 9, |r, c| a[(r / 3, c / 3)] * b[(r % 3, c % 3)])
}

/// I₃ ⊗ vᵀ (3 × 9): with row-major vec, (I₃ ⊗ vᵀ) vec(M) = M v.
pub fn kron_identity_row(v: &Vector3<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(3, 9, |r, c| if c / 3 == r { v[c % 3] } else { 0.0 })
}

/// The least-squares solution of a x = b, by SVD of a with its columns scaled to unit norm (the
/// solution is the same; the rounding is not, where columns mix rotations, ~1, and mm, ~1000);
/// `None` when a column is zero or the decomposition fails.
pub fn least_squares(a: &DMatrix<f64>, b: &DVector<f64>) -> Option<DVector<f64>> {
    let norms: Vec<f64> = a.column_iter().map(|c| c.norm()).collect();
    if norms.iter().any(|n| n.is_nan() || *n <= 0.0) {
        return None;
    }
    let mut scaled = a.clone();
    for (mut c, n) in scaled.column_iter_mut().zip(&norms) {
        c /= *n;
    }
    let svd = scaled.svd(true, true);
    let largest = svd.singular_values.max();
    let y = svd.solve(b, largest * 1e-12).ok()?;
    Some(DVector::from_fn(y.len(), |i, _| y[i] / norms[i]))
}

/// The 3 × 3 matrix of a 9-vector read row by row.
pub fn unvec_rows(v: &[f64]) -> Matrix3<f64> {
    Matrix3::from_row_slice(&v[..9])
}

/// The nearest rotation (Frobenius) to `m` scaled to unit determinant: U diag(1, 1, ±1) Vᵀ of
/// its SVD, the sign on its smallest singular value (Andreff et al. 1999, eq. 15), by
/// [`orthonormalise`] of `m` times the sign of its determinant. `None` when `m` is singular.
pub fn nearest_rotation(m: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let det = m.determinant();
    if !det.is_finite() || det.abs() < 1e-12 * m.norm().powi(3).max(f64::MIN_POSITIVE) {
        return None;
    }
    Some(orthonormalise(&(m * det.signum())))
}

/// The unit quaternion (w, x, y, z) of `r` with w ≥ 0 ([`quaternion_wxyz`]).
pub fn quaternion(r: &Matrix3<f64>) -> Vector4<f64> {
    Vector4::from(quaternion_wxyz(r))
}

/// The rotation of the unit quaternion `q` = (w, x, y, z) (normalised first).
pub fn rotation_of(q: &Vector4<f64>) -> Matrix3<f64> {
    let q = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
    *q.to_rotation_matrix().matrix()
}

/// The rotation vector (axis × angle, rad) of `r`, angle in [0, π] ([`rotation_vector`]).
pub fn log_rotation(r: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::from(rotation_vector(r))
}

/// An isometry from a rotation matrix and a translation.
pub fn isometry(r: &Matrix3<f64>, t: &Vector3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::from(*t),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r)),
    )
}

/// The rotation matrix of an isometry.
pub fn rot(x: &Isometry3<f64>) -> Matrix3<f64> {
    *x.rotation.to_rotation_matrix().matrix()
}

/// One relative motion: `a` X = X `b`.
#[derive(Debug, Clone, Copy)]
pub struct Motion {
    /// The robot side: G_j⁻¹ G_i.
    pub a: Isometry3<f64>,
    /// The sensor side: C_j C_i⁻¹.
    pub b: Isometry3<f64>,
}

/// Every pair i < j of the poses `g` (robot side, G_i X C_i constant) and `c` (sensor side): the
/// motions A = G_j⁻¹ G_i, B = C_j C_i⁻¹ with A X = X B (Tsai and Lenz 1989, eqs. 6–7).
pub fn motions(g: &[Isometry3<f64>], c: &[Isometry3<f64>]) -> Vec<Motion> {
    let mut out = Vec::with_capacity(g.len() * g.len().saturating_sub(1) / 2);
    for i in 0..g.len() {
        for j in i + 1..g.len() {
            out.push(Motion {
                a: g[j].inverse() * g[i],
                b: c[j] * c[i].inverse(),
            });
        }
    }
    out
}

/// The translation of AX = XB once R is known: (R_A − I) t = R t_B − t_A over every motion, by
/// least squares (Tsai and Lenz 1989, eq. 15; the same step in Park–Martin and Horaud–Dornaika).
pub fn translation_given_rotation(motions: &[Motion], r: &Matrix3<f64>) -> Option<Vector3<f64>> {
    let k = motions.len();
    let mut a = DMatrix::zeros(3 * k, 3);
    let mut b = DVector::zeros(3 * k);
    for (m, mo) in motions.iter().enumerate() {
        let ra = rot(&mo.a) - Matrix3::identity();
        let rhs = r * mo.b.translation.vector - mo.a.translation.vector;
        a.view_mut((3 * m, 0), (3, 3)).copy_from(&ra);
        b.rows_mut(3 * m, 3).copy_from(&rhs);
    }
    least_squares(&a, &b).map(|t| Vector3::new(t[0], t[1], t[2]))
}
