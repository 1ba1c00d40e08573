//! Rotation conventions used by robot controllers and frameworks, each defined by its rotation
//! sequence: unit quaternions (w, x, y, z), rotation vectors (axis × angle, rad), and the Euler
//! angles R = Rz(a) · Ry(b) · Rx(c) (KUKA's A, B, C about Z, Y′, X″; the same matrix as fixed-axis
//! X, Y, Z rotations by c, b, a, which Fanuc calls W, P, R and Yaskawa Rx, Ry, Rz).

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

/// Elementary rotation about x by `a` rad.
pub fn rot_x(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// Elementary rotation about y by `a` rad.
pub fn rot_y(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// Elementary rotation about z by `a` rad.
pub fn rot_z(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// The nearest proper rotation to `m` in the Frobenius norm (U·diag(1, 1, ±1)·Vᵀ of its SVD;
/// removes the rounding of a matrix read from a file). Closed form, so a half turn is as exact
/// as any other rotation (nalgebra's iterative `Rotation3::from_matrix` starts at the identity
/// and stalls there).
pub fn orthonormalise(m: &Matrix3<f64>) -> Matrix3<f64> {
    let svd = m.svd(true, true);
    let (u, vt) = (svd.u.expect("u requested"), svd.v_t.expect("v_t requested"));
    let d = (u * vt).determinant().signum();
    u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * vt
}

/// `v` with its sign chosen so that its first component larger than 1e-12 in magnitude is
/// positive (q and −q, or the axes ±a of a half turn, are the same rotation).
fn canonical_sign<const N: usize>(v: [f64; N]) -> [f64; N] {
    let first = v.iter().copied().find(|x| x.abs() > 1e-12).unwrap_or(1.0);
    let s = if first < 0.0 { -1.0 } else { 1.0 };
    v.map(|x| if x.abs() <= 1e-15 { 0.0 } else { s * x })
}

/// Unit quaternion (w, x, y, z) of `r`, with w ≥ 0 (for a half turn, w = 0, the first non-zero
/// component positive).
pub fn quaternion_wxyz(r: &Matrix3<f64>) -> [f64; 4] {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
    let v = q.imag();
    canonical_sign([q.w, v.x, v.y, v.z])
}

/// Rotation vector of `r`: unit axis × angle (rad), angle in [0, π] (for a half turn, the axis
/// with its first non-zero component positive).
pub fn rotation_vector(r: &Matrix3<f64>) -> [f64; 3] {
    let [w, x, y, z] = quaternion_wxyz(r);
    let s = Vector3::new(x, y, z).norm();
    let angle = 2.0 * s.atan2(w);
    let v = if s > 0.0 {
        [x / s * angle, y / s * angle, z / s * angle]
    } else {
        [0.0; 3]
    };
    if (Vector3::from(v).norm() - std::f64::consts::PI).abs() < 1e-9 {
        canonical_sign(v)
    } else {
        v
    }
}

/// `deg` wrapped into (−180°, 180°].
fn wrap_deg(deg: f64) -> f64 {
    let w = deg.rem_euclid(360.0);
    if w > 180.0 + 1e-9 {
        w - 360.0
    } else if w > 180.0 - 1e-9 {
        180.0
    } else {
        w
    }
}

/// Euler angles (a, b, c) in degrees with r = Rz(a) · Ry(b) · Rx(c); b in [−90°, 90°]. At
/// b = ±90° (gimbal lock) c is set to 0 and a carries the whole rotation about z.
pub fn euler_zyx_deg(r: &Matrix3<f64>) -> [f64; 3] {
    let sb = (-r[(2, 0)]).clamp(-1.0, 1.0);
    let b = sb.asin();
    let (a, c) = if r[(2, 0)].abs() < 1.0 - 1e-12 {
        (r[(1, 0)].atan2(r[(0, 0)]), r[(2, 1)].atan2(r[(2, 2)]))
    } else {
        // r = Rz(a ∓ c)·Ry(±90°): only the difference is defined.
        ((-r[(0, 1)]).atan2(r[(1, 1)]), 0.0)
    };
    [
        wrap_deg(a.to_degrees()),
        b.to_degrees(),
        wrap_deg(c.to_degrees()),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Matrix3<f64>, b: &Matrix3<f64>) -> bool {
        (a - b).abs().max() < 1e-12
    }

    #[test]
    fn euler_angles_reproduce_their_defining_sequence() {
        for &(a, b, c) in &[
            (30.0, 20.0, 10.0),
            (-170.0, 45.0, 120.0),
            (90.0, -60.0, -30.0),
            (0.0, 0.0, 0.0),
        ] {
            let r =
                rot_z(f64::to_radians(a)) * rot_y(f64::to_radians(b)) * rot_x(f64::to_radians(c));
            let [a2, b2, c2] = euler_zyx_deg(&r);
            assert!(
                (a2 - a).abs() < 1e-9 && (b2 - b).abs() < 1e-9 && (c2 - c).abs() < 1e-9,
                "{a2} {b2} {c2}"
            );
        }
        // Gimbal lock: the matrix is still reproduced.
        let r = rot_z(0.3) * rot_y(std::f64::consts::FRAC_PI_2) * rot_x(0.1);
        let [a, b, c] = euler_zyx_deg(&r);
        let back = rot_z(a.to_radians()) * rot_y(b.to_radians()) * rot_x(c.to_radians());
        assert!(close(&back, &r));
    }

    #[test]
    fn quaternion_and_rotation_vector_of_a_quarter_turn_about_z() {
        let r = rot_z(std::f64::consts::FRAC_PI_2);
        let q = quaternion_wxyz(&r);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!(
            (q[0] - h).abs() < 1e-15
                && q[1].abs() < 1e-15
                && q[2].abs() < 1e-15
                && (q[3] - h).abs() < 1e-15
        );
        let v = rotation_vector(&r);
        assert!(
            v[0].abs() < 1e-15
                && v[1].abs() < 1e-15
                && (v[2] - std::f64::consts::FRAC_PI_2).abs() < 1e-15
        );
    }

    #[test]
    fn quaternion_matches_the_rotation_it_came_from() {
        let r = rot_z(0.7) * rot_y(-0.4) * rot_x(2.5);
        let [w, x, y, z] = quaternion_wxyz(&r);
        assert!(w >= 0.0 && ((w * w + x * x + y * y + z * z) - 1.0).abs() < 1e-14);
        let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z));
        assert!(close(&q.to_rotation_matrix().into_inner(), &r));
        assert!(close(&orthonormalise(&(r * 1.000001)), &r));
        let half = rot_z(0.3) * rot_x(std::f64::consts::PI);
        assert!(close(&orthonormalise(&half), &half));
        let v = rotation_vector(&r);
        let back = Rotation3::from_scaled_axis(Vector3::new(v[0], v[1], v[2])).into_inner();
        assert!(close(&back, &r));
    }

    #[test]
    fn rotation_vector_is_finite_at_and_near_the_identity() {
        // A product of a rotation and its inverse computed in floating point: the arccos of its
        // trace can be NaN; the quaternion logarithm is not.
        let a = Rotation3::from_euler_angles(0.3, -1.1, 2.0);
        let m = a.matrix() * a.matrix().transpose() * (1.0 + 1e-16);
        let v = Vector3::from(rotation_vector(&m));
        assert!(v.iter().all(|x| x.is_finite()) && v.norm() < 1e-12, "{v}");
        let small = Rotation3::from_scaled_axis(Vector3::new(1e-9, -2e-9, 3e-9));
        let v = Vector3::from(rotation_vector(small.matrix()));
        assert!((v - Vector3::new(1e-9, -2e-9, 3e-9)).norm() < 1e-18, "{v}");
    }
}
