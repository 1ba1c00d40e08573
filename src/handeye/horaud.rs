//! Horaud–Dornaika: R. Horaud and F. Dornaika, "Hand-eye calibration", The International Journal
//! of Robotics Research 14(3), 195–210, 1995. The rotation's quaternion q minimises
//! Σ |q_A q − q q_B|² = qᵀ (Σ (Q(q_A) − W(q_B))ᵀ (Q(q_A) − W(q_B))) q (their appendix A: Q and W
//! multiply from the left and from the right): the eigenvector of the smallest eigenvalue; then
//! the translation by least squares.

use super::algebra::{isometry, quaternion, rot, rotation_of, translation_given_rotation, Motion};
use nalgebra::{Isometry3, Matrix4, Vector4};

/// Q(r): r ∗ p = Q(r) p for quaternions (w, x, y, z).
fn left(r: &Vector4<f64>) -> Matrix4<f64> {
    let (w, x, y, z) = (r[0], r[1], r[2], r[3]);
    Matrix4::new(w, -x, -y, -z, x, w, -z, y, y, z, w, -x, z, -y, x, w)
}

/// W(r): p ∗ r = W(r) p for quaternions (w, x, y, z).
fn right(r: &Vector4<f64>) -> Matrix4<f64> {
    let (w, x, y, z) = (r[0], r[1], r[2], r[3]);
    Matrix4::new(w, -x, -y, -z, x, w, z, -y, y, -z, w, x, z, y, -x, w)
}

/// X of A X = X B over `motions`; `None` when the translation cannot be solved.
pub fn solve(motions: &[Motion]) -> Option<Isometry3<f64>> {
    let a = motions.iter().fold(Matrix4::zeros(), |acc, mo| {
        let d = left(&quaternion(&rot(&mo.a))) - right(&quaternion(&rot(&mo.b)));
        acc + d.transpose() * d
    });
    let eig = a.symmetric_eigen();
    let q = eig.eigenvectors.column(eig.eigenvalues.imin()).into_owned();
    let r = rotation_of(&q);
    let t = translation_given_rotation(motions, &r)?;
    Some(isometry(&r, &t))
}
