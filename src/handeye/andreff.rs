//! Andreff–Horaud–Espiau: N. Andreff, R. Horaud and B. Espiau, "On-line hand-eye calibration",
//! Second International Conference on 3-D Digital Imaging and Modeling (3DIM'99), 430–436, 1999.
//! Rotation and translation together, linear in vec(R) and t (their eq. 10):
//! (I₉ − R_A ⊗ R_B) vec R = 0 and (I₃ ⊗ t_Bᵀ) vec R + (I₃ − R_A) t = t_A, by least squares; then R
//! is replaced by the nearest rotation (eq. 15) and t kept.

use super::algebra::{
    isometry, kron3, kron_identity_row, least_squares, nearest_rotation, rot, unvec_rows, Motion,
};
use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Vector3};

/// X of A X = X B over `motions`; `None` when the system cannot be solved.
pub fn solve(motions: &[Motion]) -> Option<Isometry3<f64>> {
    let k = motions.len();
    let mut a = DMatrix::zeros(12 * k, 12);
    let mut b = DVector::zeros(12 * k);
    for (m, mo) in motions.iter().enumerate() {
        let (ra, rb) = (rot(&mo.a), rot(&mo.b));
        let r0 = 12 * m;
        a.view_mut((r0, 0), (9, 9))
            .copy_from(&(DMatrix::identity(9, 9) - kron3(&ra, &rb)));
        a.view_mut((r0 + 9, 0), (3, 9))
            .copy_from(&kron_identity_row(&mo.b.translation.vector));
        a.view_mut((r0 + 9, 9), (3, 3))
            .copy_from(&(Matrix3::identity() - ra));
        b.rows_mut(r0 + 9, 3).copy_from(&mo.a.translation.vector);
    }
    let x = least_squares(&a, &b)?;
    let r = nearest_rotation(&unvec_rows(x.as_slice()))?;
    Some(isometry(&r, &Vector3::new(x[9], x[10], x[11])))
}
