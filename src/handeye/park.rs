//! Park–Martin: F. C. Park and B. J. Martin, "Robot sensor calibration: solving AX = XB on the
//! Euclidean group", IEEE Transactions on Robotics and Automation 10(5), 717–721, 1994. With the
//! rotation vectors α = log R_A, β = log R_B of each motion, M = Σ β αᵀ and R = (MᵀM)^−½ Mᵀ
//! (their eq. 16); then the translation by least squares.

use super::algebra::{isometry, log_rotation, rot, translation_given_rotation, Motion};
use nalgebra::{Isometry3, Matrix3};

/// X of A X = X B over `motions`; `None` when MᵀM is singular (motions about fewer than two
/// axes).
pub fn solve(motions: &[Motion]) -> Option<Isometry3<f64>> {
    let m = motions.iter().fold(Matrix3::zeros(), |acc, mo| {
        acc + log_rotation(&rot(&mo.b)) * log_rotation(&rot(&mo.a)).transpose()
    });
    let eig = (m.transpose() * m).symmetric_eigen();
    if eig.eigenvalues.iter().any(|l| l.is_nan() || *l <= 0.0) {
        return None;
    }
    let inv_sqrt = eig.eigenvectors
        * Matrix3::from_diagonal(&eig.eigenvalues.map(|l| 1.0 / l.sqrt()))
        * eig.eigenvectors.transpose();
    let r = inv_sqrt * m.transpose();
    let t = translation_given_rotation(motions, &r)?;
    Some(isometry(&r, &t))
}
