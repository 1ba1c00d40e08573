//! Tsai–Lenz: R. Y. Tsai and R. K. Lenz, "A new technique for fully autonomous and efficient 3D
//! robotics hand/eye calibration", IEEE Transactions on Robotics and Automation 5(3), 345–358,
//! 1989. The rotation from the modified Rodrigues vectors P = 2 sin(θ/2) n of each motion:
//! [P_A + P_B]× P′ = P_B − P_A (eq. 12) by least squares, P = 2P′ / √(1 + |P′|²) (eq. 14); then
//! the translation (eq. 15). As in OpenCV since its pull request #24897 (J. Stechschulte, 2024),
//! motions whose |P| lies outside [0.3, 1.7] — rotations under 17.3° or over 116.4°, which carry
//! little of the axis and make the equations unstable — are left out of both steps.

use super::algebra::{least_squares, quaternion, rot, skew, translation_given_rotation, Motion};
use nalgebra::{DMatrix, DVector, Isometry3, Matrix3, Vector3};

/// 2 sin(θ/2) n of `r` (the vector part of its quaternion with w ≥ 0, doubled).
fn modified_rodrigues(r: &Matrix3<f64>) -> Vector3<f64> {
    let q = quaternion(r);
    2.0 * Vector3::new(q[1], q[2], q[3])
}

/// The range of |P| = 2 sin(θ/2) of the motions used.
const INFORMATIVE: std::ops::RangeInclusive<f64> = 0.3..=1.7;

/// X of A X = X B over `motions`; `None` when fewer than two motions are informative or the
/// equations cannot be solved.
pub fn solve(motions: &[Motion]) -> Option<Isometry3<f64>> {
    let kept: Vec<(Motion, Vector3<f64>, Vector3<f64>)> = motions
        .iter()
        .map(|mo| {
            (
                *mo,
                modified_rodrigues(&rot(&mo.a)),
                modified_rodrigues(&rot(&mo.b)),
            )
        })
        .filter(|(_, pa, pb)| INFORMATIVE.contains(&pa.norm()) && INFORMATIVE.contains(&pb.norm()))
        .collect();
    if kept.len() < 2 {
        return None;
    }
    let k = kept.len();
    let mut a = DMatrix::zeros(3 * k, 3);
    let mut b = DVector::zeros(3 * k);
    for (m, (_, pa, pb)) in kept.iter().enumerate() {
        a.view_mut((3 * m, 0), (3, 3)).copy_from(&skew(&(pa + pb)));
        b.rows_mut(3 * m, 3).copy_from(&(pb - pa));
    }
    let p_prime = least_squares(&a, &b)?;
    let p_prime = Vector3::new(p_prime[0], p_prime[1], p_prime[2]);
    let p = 2.0 * p_prime / (1.0 + p_prime.norm_squared()).sqrt();
    // The rotation of the quaternion (w, v = p/2): R = (1 − 2|v|²) I + 2 v vᵀ + 2w [v]×.
    let v = p / 2.0;
    let w = (1.0 - v.norm_squared()).max(0.0).sqrt();
    let r = Matrix3::identity() * (1.0 - 2.0 * v.norm_squared())
        + 2.0 * v * v.transpose()
        + 2.0 * w * skew(&v);
    let used: Vec<Motion> = kept.iter().map(|k| k.0).collect();
    let t = translation_given_rotation(&used, &r)?;
    Some(super::algebra::isometry(&r, &t))
}
