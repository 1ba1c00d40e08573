//! The flange orientation a robot controller reports, in the conventions its exports use: a
//! quaternion (x, y, z, w, named), a rotation matrix, KUKA A B C (deg, Z-Y'-X''), an ABB
//! quaternion (w first, q1..q4), a UR rotation vector (rad), Fanuc W P R (deg, fixed X-Y-Z,
//! i.e. Rz(R) Ry(P) Rx(W)). Each maps the flange frame `F` into the base frame `B`; its third
//! column is the flange z axis in `B`.

use crate::geometry::rotation::{rot_x, rot_y, rot_z};
use nalgebra::{Matrix3, Rotation3, Unit, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// The flange orientation in `B`, as the manifest gives it (one key of an inline table, e.g.
/// `robot_pose = { kuka_abc_deg = [90, 0, 180] }`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum RobotPose {
    /// A unit quaternion, x y z w.
    QuaternionXyzw([f64; 4]),
    /// A rotation matrix, row by row.
    Matrix([[f64; 3]; 3]),
    /// KUKA A B C (deg): Rz(A) Ry(B) Rx(C).
    KukaAbcDeg([f64; 3]),
    /// ABB's quaternion q1 q2 q3 q4 = w x y z.
    AbbQuaternionWxyz([f64; 4]),
    /// Universal Robots' rotation vector rx ry rz (rad): axis × angle.
    UrRotationVectorRad([f64; 3]),
    /// Fanuc W P R (deg): Rz(R) Ry(P) Rx(W).
    FanucWprDeg([f64; 3]),
}

/// Quaternions and matrices may depart from a rotation by this much (rounding in exports).
const TOLERANCE: f64 = 1e-3;

impl RobotPose {
    /// The rotation `F` → `B`, or what is wrong with the numbers.
    pub fn rotation(&self) -> Result<Matrix3<f64>, String> {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        let quaternion = |w: f64, x: f64, y: f64, z: f64| {
            let q = nalgebra::Quaternion::new(w, x, y, z);
            if !finite(&[w, x, y, z]) || (q.norm() - 1.0).abs() > TOLERANCE {
                return Err(format!(
                    "the quaternion {:?} is not of unit length (length {:.6})",
                    [w, x, y, z],
                    q.norm()
                ));
            }
            Ok(*UnitQuaternion::from_quaternion(q)
                .to_rotation_matrix()
                .matrix())
        };
        let deg = |v: &[f64; 3]| -> Result<[f64; 3], String> {
            if finite(v) {
                Ok(v.map(f64::to_radians))
            } else {
                Err(format!("the angles {v:?} are not all finite"))
            }
        };
        match self {
            RobotPose::QuaternionXyzw([x, y, z, w]) => quaternion(*w, *x, *y, *z),
            RobotPose::AbbQuaternionWxyz([w, x, y, z]) => quaternion(*w, *x, *y, *z),
            RobotPose::Matrix(rows) => {
                let m = Matrix3::from_fn(|i, j| rows[i][j]);
                let off = (m.transpose() * m - Matrix3::identity()).abs().max();
                // NaN entries make `off` NaN, which is not within the tolerance either.
                let rotation = off <= TOLERANCE && m.determinant() > 0.0;
                if !finite(m.as_slice()) || !rotation {
                    return Err(format!(
                        "the matrix {rows:?} is not a rotation (|MᵀM − I| = {off:.2e}, det {:.6})",
                        m.determinant()
                    ));
                }
                Ok(m)
            }
            RobotPose::KukaAbcDeg(abc) => {
                let [a, b, c] = deg(abc)?;
                Ok(rot_z(a) * rot_y(b) * rot_x(c))
            }
            RobotPose::FanucWprDeg(wpr) => {
                let [w, p, r] = deg(wpr)?;
                Ok(rot_z(r) * rot_y(p) * rot_x(w))
            }
            RobotPose::UrRotationVectorRad(v) => {
                if !finite(v) {
                    return Err(format!("the rotation vector {v:?} is not finite"));
                }
                let v = Vector3::from(*v);
                Ok(match Unit::try_new(v, 1e-15) {
                    Some(axis) => *Rotation3::from_axis_angle(&axis, v.norm()).matrix(),
                    None => Matrix3::identity(),
                })
            }
        }
    }

    /// The flange z axis in `B` (unit).
    pub fn z_axis(&self) -> Result<[f64; 3], String> {
        let r = self.rotation()?;
        Ok(r.column(2).normalize().into())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn z(p: RobotPose) -> [f64; 3] {
        p.z_axis().unwrap().map(|v| (v * 1e9).round() / 1e9 + 0.0)
    }

    #[test]
    fn every_convention_on_hand_worked_rotations() {
        let s = std::f64::consts::FRAC_1_SQRT_2;
        // A quarter turn about x takes z to −y, in every convention that can say it.
        let quarter_x = [0.0, -1.0, 0.0];
        assert_eq!(z(RobotPose::QuaternionXyzw([s, 0.0, 0.0, s])), quarter_x);
        assert_eq!(z(RobotPose::AbbQuaternionWxyz([s, s, 0.0, 0.0])), quarter_x);
        assert_eq!(z(RobotPose::KukaAbcDeg([0.0, 0.0, 90.0])), quarter_x);
        assert_eq!(z(RobotPose::FanucWprDeg([90.0, 0.0, 0.0])), quarter_x);
        assert_eq!(
            z(RobotPose::UrRotationVectorRad([
                std::f64::consts::FRAC_PI_2,
                0.0,
                0.0
            ])),
            quarter_x
        );
        assert_eq!(
            z(RobotPose::Matrix([
                [1.0, 0.0, 0.0],
                [0.0, 0.0, -1.0],
                [0.0, 1.0, 0.0]
            ])),
            quarter_x
        );
        // A quarter turn about y takes z to +x; about z leaves it.
        assert_eq!(z(RobotPose::KukaAbcDeg([0.0, 90.0, 0.0])), [1.0, 0.0, 0.0]);
        assert_eq!(z(RobotPose::FanucWprDeg([0.0, 90.0, 0.0])), [1.0, 0.0, 0.0]);
        assert_eq!(z(RobotPose::KukaAbcDeg([90.0, 0.0, 0.0])), [0.0, 0.0, 1.0]);
        // KUKA A B C = 0 90 90: Rz(0) Ry(90) Rx(90); z goes to Ry(90)(0, −1, 0) = (0, −1, 0).
        assert_eq!(
            z(RobotPose::KukaAbcDeg([0.0, 90.0, 90.0])),
            [0.0, -1.0, 0.0]
        );
        // Fanuc W P R = 90 0 90: Rz(90) Rx(90); z goes to Rz(90)(0, −1, 0) = (1, 0, 0).
        assert_eq!(
            z(RobotPose::FanucWprDeg([90.0, 0.0, 90.0])),
            [1.0, 0.0, 0.0]
        );
        // A tool pointing down (UR's usual rx = π): z goes to −z.
        assert_eq!(
            z(RobotPose::UrRotationVectorRad([
                std::f64::consts::PI,
                0.0,
                0.0
            ])),
            [0.0, 0.0, -1.0]
        );
    }

    #[test]
    fn numbers_that_are_no_rotation_are_refused() {
        assert!(RobotPose::QuaternionXyzw([0.0, 0.0, 0.0, 2.0])
            .rotation()
            .is_err());
        assert!(
            RobotPose::Matrix([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]])
                .rotation()
                .is_err()
        );
        assert!(RobotPose::KukaAbcDeg([f64::NAN, 0.0, 0.0])
            .rotation()
            .is_err());
        let toml: Result<RobotPose, _> = toml::from_str("kuka_abc = [1, 2, 3]");
        assert!(toml.is_err(), "an unknown convention is named");
    }
}
