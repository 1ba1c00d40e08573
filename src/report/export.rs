//! The calibration's transform written the way each robot controller or framework takes a frame.
//!
//! `scanner_to_base` maps p_S to p_B = R p_S + t, so it is the pose of the scanner frame in the
//! robot base: origin t (mm), axes the columns of R. That is what a controller's base / user /
//! work-object frame holds. `--invert` exports base_to_scanner instead.

use crate::geometry::rotation::{euler_zyx_deg, orthonormalise, quaternion_wxyz, rotation_vector};
use nalgebra::{Matrix3, Matrix4, Vector3};
use std::fmt::Write as _;

/// An export format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportFormat {
    /// 4 × 4 homogeneous matrix, row-major, mm.
    Matrix,
    /// Position (mm) and unit quaternion (w, x, y, z).
    Quaternion,
    /// KUKA base frame: X, Y, Z (mm), A, B, C (deg; Z-Y′-X″).
    Kuka,
    /// ABB work object user frame: x, y, z (mm), q1..q4 (q1 = w).
    Abb,
    /// Universal Robots pose: x, y, z (m), rotation vector rx, ry, rz (rad).
    Ur,
    /// Fanuc user frame: X, Y, Z (mm), W, P, R (deg; fixed X, Y, Z).
    Fanuc,
    /// Yaskawa (Motoman) user frame: X, Y, Z (mm), Rx, Ry, Rz (deg; fixed X, Y, Z).
    Yaskawa,
    /// ROS 2 `static_transform_publisher` arguments (m, quaternion) and a tf2 YAML.
    Ros,
}

impl ExportFormat {
    /// Every format with its command-line name.
    pub const ALL: [(&'static str, ExportFormat); 8] = [
        ("matrix", ExportFormat::Matrix),
        ("quaternion", ExportFormat::Quaternion),
        ("kuka", ExportFormat::Kuka),
        ("abb", ExportFormat::Abb),
        ("ur", ExportFormat::Ur),
        ("fanuc", ExportFormat::Fanuc),
        ("yaskawa", ExportFormat::Yaskawa),
        ("ros", ExportFormat::Ros),
    ];
}

/// Rotation and translation (mm) of a 4 × 4 row-major transform, the rotation made exactly
/// orthonormal; the inverse when `invert`.
pub fn split(rows: &[[f64; 4]; 4], invert: bool) -> (Matrix3<f64>, Vector3<f64>) {
    let m = Matrix4::from_fn(|i, j| rows[i][j]);
    let r = orthonormalise(&m.fixed_view::<3, 3>(0, 0).into_owned());
    let t = Vector3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]);
    if invert {
        (r.transpose(), -(r.transpose() * t))
    } else {
        (r, t)
    }
}

/// The text of `format` for rotation `r` and translation `t` (mm). `parent` and `child` name
/// the frames (ROS frame ids; a comment elsewhere).
pub fn export(
    format: ExportFormat,
    r: &Matrix3<f64>,
    t: &Vector3<f64>,
    parent: &str,
    child: &str,
) -> String {
    // Rounding residue (1e-16) would print as "-0.000"; values that small are zero.
    let z = |x: f64| if x.abs() < 1e-12 { 0.0 } else { x };
    let r = &r.map(z);
    let t = &t.map(z);
    let mut s = String::new();
    let [a, b, c] = euler_zyx_deg(r).map(z);
    let [qw, qx, qy, qz] = quaternion_wxyz(r).map(z);
    match format {
        ExportFormat::Matrix => {
            let _ = writeln!(s, "# {child} to {parent}, 4 x 4 row-major, mm");
            for i in 0..3 {
                let _ = writeln!(
                    s,
                    "{:.9} {:.9} {:.9} {:.6}",
                    r[(i, 0)],
                    r[(i, 1)],
                    r[(i, 2)],
                    t[i]
                );
            }
            let _ = writeln!(s, "0 0 0 1");
        }
        ExportFormat::Quaternion => {
            let _ = writeln!(s, "# {child} in {parent}: x y z (mm) qw qx qy qz");
            let _ = writeln!(
                s,
                "{:.6} {:.6} {:.6} {qw:.9} {qx:.9} {qy:.9} {qz:.9}",
                t.x, t.y, t.z
            );
        }
        ExportFormat::Kuka => {
            let _ = writeln!(
                s,
                "; {child} in {parent} (BASE_DATA), mm and deg, A-B-C = Z-Y'-X''"
            );
            let _ = writeln!(
                s,
                "{{X {:.4},Y {:.4},Z {:.4},A {a:.5},B {b:.5},C {c:.5}}}",
                t.x, t.y, t.z
            );
        }
        ExportFormat::Abb => {
            let _ = writeln!(
                s,
                "! {child} in {parent}: uframe [[x,y,z],[q1,q2,q3,q4]], mm"
            );
            let _ = writeln!(
                s,
                "PERS wobjdata wobj_scanner := [FALSE, TRUE, \"\", [[{:.4},{:.4},{:.4}],[{qw:.9},{qx:.9},{qy:.9},{qz:.9}]], [[0,0,0],[1,0,0,0]]];",
                t.x, t.y, t.z
            );
        }
        ExportFormat::Ur => {
            let [rx, ry, rz] = rotation_vector(r).map(z);
            let _ = writeln!(
                s,
                "# {child} in {parent}: p[x, y, z (m), rx, ry, rz (rad, rotation vector)]"
            );
            let _ = writeln!(
                s,
                "p[{:.7}, {:.7}, {:.7}, {rx:.9}, {ry:.9}, {rz:.9}]",
                t.x / 1000.0,
                t.y / 1000.0,
                t.z / 1000.0
            );
        }
        ExportFormat::Fanuc | ExportFormat::Yaskawa => {
            // The same fixed-axis angles (about x, y, z), under each vendor's names.
            let (comment, [lx, ly, lz]) = match format {
                ExportFormat::Fanuc => ("!", ["W", "P", "R"]),
                _ => ("//", ["Rx", "Ry", "Rz"]),
            };
            let _ = writeln!(
                s,
                "{comment} {child} in {parent}: user frame X Y Z (mm) {lx} {ly} {lz} (deg)"
            );
            let _ = writeln!(
                s,
                "X {:.4} Y {:.4} Z {:.4} {lx} {c:.5} {ly} {b:.5} {lz} {a:.5}",
                t.x, t.y, t.z
            );
        }
        ExportFormat::Ros => {
            let (x, y, z) = (t.x / 1000.0, t.y / 1000.0, t.z / 1000.0);
            let _ = writeln!(s, "# ROS 2 (metres, quaternion x y z w)");
            let _ = writeln!(
                s,
                "ros2 run tf2_ros static_transform_publisher --x {x:.7} --y {y:.7} --z {z:.7} --qx {qx:.9} --qy {qy:.9} --qz {qz:.9} --qw {qw:.9} --frame-id {parent} --child-frame-id {child}"
            );
            let _ = writeln!(s, "---");
            let _ = writeln!(
                s,
                "header:\n  frame_id: {parent}\nchild_frame_id: {child}\ntransform:"
            );
            let _ = writeln!(s, "  translation: {{x: {x:.7}, y: {y:.7}, z: {z:.7}}}");
            let _ = writeln!(
                s,
                "  rotation: {{x: {qx:.9}, y: {qy:.9}, z: {qz:.9}, w: {qw:.9}}}"
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::rotation::{rot_x, rot_y, rot_z};

    /// The hand-worked example: the scanner turned 90° about the base z axis, then 180° about
    /// its own x (so it looks down), at (1000, 200, 800) mm.
    fn example() -> (Matrix3<f64>, Vector3<f64>) {
        let r = rot_z(std::f64::consts::FRAC_PI_2) * rot_x(std::f64::consts::PI);
        (r, Vector3::new(1000.0, 200.0, 800.0))
    }

    #[test]
    fn hand_worked_example_in_every_format() {
        let (r, t) = example();
        // By hand: Rz(90°)·Rx(180°) = [[0,1,0],[1,0,0],[0,0,-1]]; quaternion = qz(90°)·qx(180°)
        // = (cos45, 0, 0, sin45)·(0, 1, 0, 0) = (0, cos45, sin45, 0); rotation vector: angle π
        // about (1, 1, 0)/√2; Euler Z-Y'-X'' = (90, 0, 180).
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let out = |f| export(f, &r, &t, "base", "scanner");
        assert_eq!(
            out(ExportFormat::Matrix)
                .lines()
                .skip(1)
                .collect::<Vec<_>>(),
            [
                "0.000000000 1.000000000 0.000000000 1000.000000",
                "1.000000000 0.000000000 0.000000000 200.000000",
                "0.000000000 0.000000000 -1.000000000 800.000000",
                "0 0 0 1"
            ]
        );
        assert!(out(ExportFormat::Quaternion).contains(&format!(
            "1000.000000 200.000000 800.000000 0.000000000 {h:.9} {h:.9} 0.000000000"
        )));
        assert!(out(ExportFormat::Kuka)
            .contains("{X 1000.0000,Y 200.0000,Z 800.0000,A 90.00000,B 0.00000,C 180.00000}"));
        assert!(out(ExportFormat::Fanuc)
            .contains("X 1000.0000 Y 200.0000 Z 800.0000 W 180.00000 P 0.00000 R 90.00000"));
        assert!(out(ExportFormat::Yaskawa).contains("Rx 180.00000 Ry 0.00000 Rz 90.00000"));
        assert!(out(ExportFormat::Abb).contains(&format!(
            "[[1000.0000,200.0000,800.0000],[0.000000000,{h:.9},{h:.9},0.000000000]]"
        )));
        let pi_h = std::f64::consts::PI * h;
        assert!(out(ExportFormat::Ur).contains(&format!(
            "p[1.0000000, 0.2000000, 0.8000000, {pi_h:.9}, {pi_h:.9}, 0.000000000]"
        )));
        let ros = out(ExportFormat::Ros);
        assert!(ros.contains("--x 1.0000000 --y 0.2000000 --z 0.8000000"));
        assert!(ros.contains(&format!(
            "--qx {h:.9} --qy {h:.9} --qz 0.000000000 --qw 0.000000000"
        )));
        assert!(ros.contains("--frame-id base --child-frame-id scanner"));
        assert!(ros.contains("translation: {x: 1.0000000, y: 0.2000000, z: 0.8000000}"));
    }

    #[test]
    fn inverse_maps_base_points_back_and_euler_reproduces_the_matrix() {
        let r = rot_z(0.4) * rot_y(-0.2) * rot_x(0.9);
        let t = Vector3::new(10.0, -20.0, 700.0);
        let mut rows = [[0.0; 4]; 4];
        for i in 0..3 {
            for j in 0..3 {
                rows[i][j] = r[(i, j)];
            }
            rows[i][3] = t[i];
        }
        rows[3][3] = 1.0;
        let (ri, ti) = split(&rows, true);
        let p = Vector3::new(1.0, 2.0, 3.0);
        assert!((ri * (r * p + t) + ti - p).norm() < 1e-12);
        let [a, b, c] = euler_zyx_deg(&r);
        assert!((a - 0.4f64.to_degrees()).abs() < 1e-9);
        assert!((b + 0.2f64.to_degrees()).abs() < 1e-9);
        assert!((c - 0.9f64.to_degrees()).abs() < 1e-9);
    }
}
