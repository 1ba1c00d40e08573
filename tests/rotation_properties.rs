//! Property tests (proptest, fixed seed) of the rotation conventions of `geometry::rotation`:
//! for any rotation, the quaternion, the rotation vector and the Z-Y′-X″ Euler angles each
//! rebuild the same matrix, with the documented ranges and signs; and `orthonormalise` returns
//! a proper rotation nearest a perturbed one.

use flangecal::geometry::rotation::{
    euler_zyx_deg, orthonormalise, quaternion_wxyz, rot_x, rot_y, rot_z, rotation_vector,
};
use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn config() -> Config {
    Config {
        cases: 512,
        rng_seed: RngSeed::Fixed(20261215),
        failure_persistence: None,
        ..Config::default()
    }
}

/// Any rotation: a unit axis (from a non-degenerate vector) and an angle in [0, π].
fn rotation() -> impl Strategy<Value = Matrix3<f64>> {
    (
        prop::array::uniform3(-1.0f64..1.0),
        0.0f64..=std::f64::consts::PI,
    )
        .prop_filter("a usable axis", |(v, _)| Vector3::from(*v).norm() > 1e-3)
        .prop_map(|(v, angle)| {
            Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(Vector3::from(v)), angle)
                .into_inner()
        })
}

fn close(a: &Matrix3<f64>, b: &Matrix3<f64>) -> bool {
    (a - b).abs().max() < 1e-12
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn the_quaternion_rebuilds_the_rotation_with_w_not_negative(r in rotation()) {
        let [w, x, y, z] = quaternion_wxyz(&r);
        prop_assert!(w >= 0.0);
        prop_assert!(((w * w + x * x + y * y + z * z) - 1.0).abs() < 1e-12);
        let q = UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z));
        prop_assert!(close(&q.to_rotation_matrix().into_inner(), &r));
    }

    #[test]
    fn the_rotation_vector_rebuilds_the_rotation_with_an_angle_up_to_a_half_turn(r in rotation()) {
        let v = Vector3::from(rotation_vector(&r));
        prop_assert!(v.norm() <= std::f64::consts::PI + 1e-12);
        prop_assert!(close(&Rotation3::new(v).into_inner(), &r));
    }

    #[test]
    fn the_euler_angles_rebuild_the_rotation_as_rz_ry_rx(r in rotation()) {
        let [a, b, c] = euler_zyx_deg(&r);
        prop_assert!((-90.0..=90.0).contains(&b));
        prop_assert!((-180.0..=180.0).contains(&a) && (-180.0..=180.0).contains(&c));
        let back = rot_z(a.to_radians()) * rot_y(b.to_radians()) * rot_x(c.to_radians());
        // Near gimbal lock the angles lose digits (b's sine is within 1e-12 of ±1).
        prop_assert!((back - r).abs().max() < 1e-9, "{:?}", [a, b, c]);
    }

    #[test]
    fn orthonormalise_returns_the_proper_rotation_nearest_a_perturbed_one(
        r in rotation(),
        noise in prop::array::uniform9(-1e-4f64..1e-4),
    ) {
        let m = r + Matrix3::from_row_slice(&noise);
        let o = orthonormalise(&m);
        prop_assert!((o.transpose() * o - Matrix3::identity()).abs().max() < 1e-12);
        prop_assert!((o.determinant() - 1.0).abs() < 1e-12);
        // No farther from the perturbed matrix than the rotation it came from.
        prop_assert!((o - m).norm() <= (r - m).norm() + 1e-12);
    }
}
