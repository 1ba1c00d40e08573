//! Shah: M. Shah, "Solving the robot-world/hand-eye calibration problem using the Kronecker
//! product", Journal of Mechanisms and Robotics 5(3), 031007, 2013. For A_i X = Z B_i: the
//! rotations from the leading singular vectors of Σ R_Bᵢ ⊗ R_Aᵢ (each reshaped by columns and
//! replaced by the nearest rotation), then both translations by one least-squares solve of
//! −R_Aᵢ t_X + t_Z = t_Aᵢ − R_Z t_Bᵢ.

use super::algebra::{isometry, kron3, least_squares, nearest_rotation, rot};
use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Vector3};

/// (X, Z) of A_i X = Z B_i; `None` when the system cannot be solved.
pub fn solve(
    a: &[Isometry3<f64>],
    b: &[Isometry3<f64>],
) -> Option<(Isometry3<f64>, Isometry3<f64>)> {
    let n = a.len();
    let t = a.iter().zip(b).fold(DMatrix::zeros(9, 9), |acc, (ai, bi)| {
        acc + kron3(&rot(bi), &rot(ai))
    });
    let svd = t.svd(true, true);
    let (u, vt) = (svd.u?, svd.v_t?);
    let k = svd.singular_values.imax();
    // Column-major reshapes: X(j, i) = v(3i + j), Z(j, i) = u(3i + j).
    let rx = Matrix3::from_fn(|j, i| vt[(k, 3 * i + j)]);
    let rz = Matrix3::from_fn(|j, i| u[(3 * i + j, k)]);
    let (rx, rz) = (nearest_rotation(&rx)?, nearest_rotation(&rz)?);
    let mut m = DMatrix::zeros(3 * n, 6);
    let mut rhs = DVector::zeros(3 * n);
    for (i, (ai, bi)) in a.iter().zip(b).enumerate() {
        m.view_mut((3 * i, 0), (3, 3)).copy_from(&(-rot(ai)));
        m.view_mut((3 * i, 3), (3, 3))
            .copy_from(&Matrix3::identity());
        rhs.rows_mut(3 * i, 3)
            .copy_from(&(ai.translation.vector - rz * bi.translation.vector));
    }
    let x = least_squares(&m, &rhs)?;
    Some((
        isometry(&rx, &Vector3::new(x[0], x[1], x[2])),
        isometry(&rz, &Vector3::new(x[3], x[4], x[5])),
    ))
}
