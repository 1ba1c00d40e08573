//! The flange's full pose in the scanner frame from one scan: origin the TCP, z the face normal,
//! x the bolt-hole pattern's axis. A pattern of n holes places x only up to a turn of 360°/n:
//! [`resolve_rolls`] settles that with a reference direction per scan (the robot's reported
//! flange x axis mapped into the scanner), the constant offset between the pattern and the
//! robot's flange frame taken out first.

use super::tcp::{BoltHoles, TcpEstimate};
use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// The flange's pose from one scan.
#[derive(Debug, Clone, PartialEq)]
pub struct FlangePose {
    /// flange_to_scanner (mm): origin the TCP, z the face normal, x the pattern's axis.
    pub pose: Isometry3<f64>,
    /// Standard error of the roll about the normal (deg), from the fitted holes.
    pub roll_std_deg: Option<f64>,
    /// Holes in the pattern: x is one of that many directions 360°/n apart.
    pub symmetry: usize,
    /// Whether a reference chose among them ([`resolve_rolls`]).
    pub resolved: bool,
}

/// The frame of `center`, `normal` and the x axis `x` (made orthogonal to the normal).
fn frame(center: &Point3<f64>, normal: &Vector3<f64>, x: &Vector3<f64>) -> Isometry3<f64> {
    let z = normal.normalize();
    let x = (x - z * x.dot(&z)).normalize();
    let y = z.cross(&x);
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    Isometry3::from_parts(
        Translation3::from(center.coords),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

/// The pose of `tcp` with its bolt holes `holes` (unresolved: x as the pattern placed it).
pub fn flange_pose(tcp: &TcpEstimate, holes: &BoltHoles) -> FlangePose {
    FlangePose {
        pose: frame(&tcp.center, &tcp.normal, &holes.x_axis),
        roll_std_deg: holes.roll_std_deg,
        symmetry: holes.expected.max(1),
        resolved: false,
    }
}

/// The signed angle (rad) about `n` from `a` to `b`.
fn angle_about(n: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.cross(b).dot(n).atan2(a.dot(b))
}

/// Settles each pose's 360°/n ambiguity with `reference[i]`, the direction (scanner frame) the
/// flange's x axis is expected along in scan i: the pattern's offset from the references, the
/// circular mean over all scans modulo 360°/n, is taken out, and each x turned by the multiple
/// of 360°/n that brings it nearest to its reference plus that offset. Returns the offset (deg)
/// and, per scan, how far its pattern lies from reference + offset (deg, the roll's scatter).
pub fn resolve_rolls(poses: &mut [FlangePose], reference: &[Vector3<f64>]) -> (f64, Vec<f64>) {
    let n = poses.first().map_or(1, |p| p.symmetry) as f64;
    let step = std::f64::consts::TAU / n;
    let turns: Vec<f64> = poses
        .iter()
        .zip(reference)
        .map(|(p, r)| {
            let z = p.pose.rotation * Vector3::z();
            angle_about(&z, r, &(p.pose.rotation * Vector3::x()))
        })
        .collect();
    let (sx, sy) = turns.iter().fold((0.0, 0.0), |(a, b), t| {
        (a + (n * t).cos(), b + (n * t).sin())
    });
    let offset = sy.atan2(sx) / n;
    let mut scatter = Vec::with_capacity(poses.len());
    for (p, t) in poses.iter_mut().zip(&turns) {
        // The multiple of the step nearest to (offset − t), and what is left.
        let k = ((offset - t) / step).round();
        let left = t + k * step - offset;
        scatter.push(left.to_degrees());
        let z = p.pose.rotation * Vector3::z();
        let turn = UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(z), k * step);
        p.pose.rotation = turn * p.pose.rotation;
        p.resolved = true;
    }
    (offset.to_degrees(), scatter)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quarter_turn_ambiguity_is_settled_by_the_references() {
        // Four scans of a 4-hole flange whose x axes the pattern placed k × 90° off, the
        // pattern 20° from the robot's x: after resolving, every x is its reference turned 20°.
        let n = Vector3::new(0.1, -0.2, 1.0).normalize();
        let refs: Vec<Vector3<f64>> = (0..4)
            .map(|k| {
                let r =
                    Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(n), 0.7 * k as f64);
                r * (Vector3::x() - n * n.x).normalize()
            })
            .collect();
        let mut poses: Vec<FlangePose> = refs
            .iter()
            .enumerate()
            .map(|(k, r)| {
                let turn = Rotation3::from_axis_angle(
                    &nalgebra::Unit::new_normalize(n),
                    (20.0f64 + 90.0 * k as f64).to_radians(),
                );
                FlangePose {
                    pose: frame(&Point3::origin(), &n, &(turn * r)),
                    roll_std_deg: Some(0.1),
                    symmetry: 4,
                    resolved: false,
                }
            })
            .collect();
        let (offset, scatter) = resolve_rolls(&mut poses, &refs);
        assert!((offset - 20.0).abs() < 1e-9, "{offset}");
        assert!(scatter.iter().all(|s| s.abs() < 1e-9), "{scatter:?}");
        for (p, r) in poses.iter().zip(&refs) {
            let x = p.pose.rotation * Vector3::x();
            assert!((angle_about(&n, r, &x).to_degrees() - 20.0).abs() < 1e-9);
            assert!(p.resolved);
        }
    }
}
