//! Li–Wang–Wu: A. Li, L. Wang and D. Wu, "Simultaneous robot-world and hand-eye calibration using
//! dual-quaternions and Kronecker product", International Journal of Physical Sciences 5(10),
//! 1530–1536, 2010. For A_i X = Z B_i, rotations and translations together, linear in
//! (vec R_X, vec R_Z, t_X, t_Z) (their eq. 19): (R_Aᵢ ⊗ I₃) vec R_X − (I₃ ⊗ R_Bᵢᵀ) vec R_Z = 0 and
//! (I₃ ⊗ t_Bᵢᵀ) vec R_Z − R_Aᵢ t_X + t_Z = t_Aᵢ, by least squares; then each R replaced by the
//! nearest rotation.

use super::algebra::{
    isometry, kron3, kron_identity_row, least_squares, nearest_rotation, rot, unvec_rows,
};
use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Vector3};

/// (X, Z) of A_i X = Z B_i; `None` when the system cannot be solved.
pub fn solve(
    a: &[Isometry3<f64>],
    b: &[Isometry3<f64>],
) -> Option<(Isometry3<f64>, Isometry3<f64>)> {
    let n = a.len();
    let mut m = DMatrix::zeros(12 * n, 24);
    let mut rhs = DVector::zeros(12 * n);
    let i3 = Matrix3::identity();
    for (i, (ai, bi)) in a.iter().zip(b).enumerate() {
        let r0 = 12 * i;
        m.view_mut((r0, 0), (9, 9)).copy_from(&kron3(&rot(ai), &i3));
        m.view_mut((r0, 9), (9, 9))
            .copy_from(&(-kron3(&i3, &rot(bi).transpose())));
        m.view_mut((r0 + 9, 9), (3, 9))
            .copy_from(&kron_identity_row(&bi.translation.vector));
        m.view_mut((r0 + 9, 18), (3, 3)).copy_from(&(-rot(ai)));
        m.view_mut((r0 + 9, 21), (3, 3)).copy_from(&i3);
        rhs.rows_mut(r0 + 9, 3).copy_from(&ai.translation.vector);
    }
    let x = least_squares(&m, &rhs)?;
    let rx = nearest_rotation(&unvec_rows(&x.as_slice()[0..9]))?;
    let rz = nearest_rotation(&unvec_rows(&x.as_slice()[9..18]))?;
    Some((
        isometry(&rx, &Vector3::new(x[18], x[19], x[20])),
        isometry(&rz, &Vector3::new(x[21], x[22], x[23])),
    ))
}
