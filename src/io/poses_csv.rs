//! The poses CSV that `handeye` takes: one row per sample with the robot's flange pose in its base
//! (`flange_to_base`) and the target's pose in the sensor (`target_to_sensor`), mm. Columns by
//! name, in any order: `name`, `robot_x_mm`, `robot_y_mm`, `robot_z_mm` and either the quaternion
//! `robot_qx`, `robot_qy`, `robot_qz`, `robot_qw` or the rotation vector `robot_rx_rad`,
//! `robot_ry_rad`, `robot_rz_rad`; the same with `sensor_`. Lines starting with `#` are comments.
//! Every error names the file and the line.

use crate::handeye::Sample;
use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::path::Path;

/// The header of the quaternion form, as written.
pub const POSES_HEADER: [&str; 15] = [
    "name",
    "robot_x_mm",
    "robot_y_mm",
    "robot_z_mm",
    "robot_qx",
    "robot_qy",
    "robot_qz",
    "robot_qw",
    "sensor_x_mm",
    "sensor_y_mm",
    "sensor_z_mm",
    "sensor_qx",
    "sensor_qy",
    "sensor_qz",
    "sensor_qw",
];

/// A quaternion may depart from unit length by this much (rounding in exports); it is normalised.
pub const QUATERNION_TOLERANCE: f64 = 1e-3;

/// Why a poses file could not be read.
pub type PosesError = super::table::TableError;

/// How one side's rotation is given.
#[derive(Debug, Clone, Copy)]
enum RotationColumns {
    /// x, y, z, w.
    Quaternion([usize; 4]),
    /// rx, ry, rz (rad).
    Vector([usize; 3]),
}

/// Where one side's columns are.
#[derive(Debug, Clone, Copy)]
struct Side {
    translation: [usize; 3],
    rotation: RotationColumns,
}

/// The columns of `side` (`robot` or `sensor`) in the header `index`, or what is missing.
fn side_columns(index: &HashMap<String, usize>, side: &str) -> Result<Side, String> {
    let col = |suffix: &str| index.get(&format!("{side}_{suffix}")).copied();
    let all = |names: &[&str]| -> Option<Vec<usize>> { names.iter().map(|n| col(n)).collect() };
    let translation = all(&["x_mm", "y_mm", "z_mm"])
        .ok_or_else(|| format!("no {side}_x_mm, {side}_y_mm, {side}_z_mm columns"))?;
    let rotation = match (
        all(&["qx", "qy", "qz", "qw"]),
        all(&["rx_rad", "ry_rad", "rz_rad"]),
    ) {
        (Some(q), None) => RotationColumns::Quaternion([q[0], q[1], q[2], q[3]]),
        (None, Some(r)) => RotationColumns::Vector([r[0], r[1], r[2]]),
        (Some(_), Some(_)) => {
            return Err(format!(
                "both a quaternion and a rotation vector for the {side}: give one"
            ))
        }
        (None, None) => {
            return Err(format!(
                "no {side} rotation: expected {side}_qx, {side}_qy, {side}_qz, {side}_qw (x y z w) or {side}_rx_rad, {side}_ry_rad, {side}_rz_rad"
            ))
        }
    };
    Ok(Side {
        translation: [translation[0], translation[1], translation[2]],
        rotation,
    })
}

/// Reads the poses file at `path`.
pub fn read_poses(path: &Path) -> Result<Vec<Sample>, PosesError> {
    parse_poses(path, &super::table::read_text(path)?)
}

/// Parses `text`, the content of the poses file `path`.
pub fn parse_poses(path: &Path, text: &str) -> Result<Vec<Sample>, PosesError> {
    let err = |line: u64, message: String| super::table::line_error(path, line, message);
    let mut header: Option<(Vec<String>, usize, Side, Side)> = None;
    let mut out: Vec<Sample> = Vec::new();
    let mut seen: HashMap<String, u64> = HashMap::new();
    for (line, record) in super::table::records(path, text)? {
        let Some((names, name_col, robot, sensor)) = &header else {
            let names: Vec<String> = record.iter().map(|s| s.to_ascii_lowercase()).collect();
            let index: HashMap<String, usize> = names
                .iter()
                .enumerate()
                .map(|(i, n)| (n.clone(), i))
                .collect();
            let name_col = index.get("name").copied();
            let sides = side_columns(&index, "robot")
                .and_then(|r| side_columns(&index, "sensor").map(|s| (r, s)));
            match (name_col, sides) {
                (Some(n), Ok((r, s))) => header = Some((names, n, r, s)),
                (_, Err(why)) => {
                    return Err(err(
                        line,
                        format!("expected a header like '{}': {why}", POSES_HEADER.join(",")),
                    ))
                }
                (None, _) => {
                    return Err(err(
                        line,
                        format!(
                            "expected a header like '{}': no name column",
                            POSES_HEADER.join(",")
                        ),
                    ))
                }
            }
            continue;
        };
        if record.len() != names.len() {
            return Err(err(
                line,
                format!(
                    "expected {} fields as in the header, found {}",
                    names.len(),
                    record.len()
                ),
            ));
        }
        let name = record[*name_col].to_string();
        if name.is_empty() {
            return Err(err(line, "the name is empty".into()));
        }
        if let Some(first) = seen.insert(name.clone(), line) {
            return Err(err(
                line,
                format!("the name '{name}' is used on line {first} already"),
            ));
        }
        let number = |c: usize| super::table::number(path, line, &names[c], &record[c]);
        let pose = |side: &Side, what: &str| -> Result<Isometry3<f64>, PosesError> {
            let t = Translation3::new(
                number(side.translation[0])?,
                number(side.translation[1])?,
                number(side.translation[2])?,
            );
            let r = match side.rotation {
                RotationColumns::Quaternion([x, y, z, w]) => {
                    let q = Quaternion::new(number(w)?, number(x)?, number(y)?, number(z)?);
                    if (q.norm() - 1.0).abs() > QUATERNION_TOLERANCE {
                        return Err(err(
                            line,
                            format!(
                                "the {what} quaternion (x y z w) {:?} is not of unit length (length {:.6})",
                                [q.i, q.j, q.k, q.w],
                                q.norm()
                            ),
                        ));
                    }
                    UnitQuaternion::from_quaternion(q)
                }
                RotationColumns::Vector([x, y, z]) => UnitQuaternion::from_scaled_axis(
                    Vector3::new(number(x)?, number(y)?, number(z)?),
                ),
            };
            Ok(Isometry3::from_parts(t, r))
        };
        out.push(Sample {
            name,
            robot: pose(robot, "robot")?,
            sensor: pose(sensor, "sensor")?,
        });
    }
    if header.is_none() {
        return Err(err(
            0,
            format!("no header: expected '{}'", POSES_HEADER.join(",")),
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Vec<Sample>, PosesError> {
        parse_poses(Path::new("poses.csv"), text)
    }

    #[test]
    fn the_quaternion_header_and_the_rotation_vector_variant_read_the_same_pose() {
        let q = format!(
            "{}\n# a comment\ns1,100,200,300,0,0,0.7071067811865476,0.7071067811865476,1,2,3,0,0,0,1\n",
            POSES_HEADER.join(",")
        );
        let v = "name,robot_x_mm,robot_y_mm,robot_z_mm,robot_rx_rad,robot_ry_rad,robot_rz_rad,sensor_x_mm,sensor_y_mm,sensor_z_mm,sensor_qx,sensor_qy,sensor_qz,sensor_qw\ns1,100,200,300,0,0,1.5707963267948966,1,2,3,0,0,0,1\n";
        let (a, b) = (parse(&q).unwrap(), parse(v).unwrap());
        assert_eq!(a.len(), 1);
        assert!((a[0].robot.inverse() * b[0].robot).rotation.angle() < 1e-12);
        // A quarter turn about z takes x to y.
        let p = a[0].robot * nalgebra::Point3::new(1.0, 0.0, 0.0);
        assert!((p - nalgebra::Point3::new(100.0, 201.0, 300.0)).norm() < 1e-12);
    }

    #[test]
    fn bad_rows_are_located() {
        let h = POSES_HEADER.join(",");
        let e = parse(&format!("{h}\ns1,0,0,0,0,0,0,1.1,0,0,0,0,0,0,1\n")).unwrap_err();
        assert!(
            e.to_string().contains("line 2") && e.to_string().contains("not of unit length"),
            "{e}"
        );
        let e = parse(&format!("{h}\ns1,0,0,0,0,0,0,1,0,0,x,0,0,0,1\n")).unwrap_err();
        assert!(e.to_string().contains("'sensor_z_mm', found 'x'"), "{e}");
        let e = parse(&format!(
            "{h}\ns1,0,0,0,0,0,0,1,0,0,0,0,0,0,1\ns1,0,0,0,0,0,0,1,0,0,0,0,0,0,1\n"
        ))
        .unwrap_err();
        assert!(
            e.to_string().contains("line 3") && e.to_string().contains("line 2 already"),
            "{e}"
        );
        let e = parse("name,robot_x_mm\n").unwrap_err();
        assert!(
            e.to_string().contains("line 1") && e.to_string().contains("robot_y_mm"),
            "{e}"
        );
        let e = parse(&format!("{h}\ns1,0,0,0\n")).unwrap_err();
        assert!(e.to_string().contains("expected 15 fields"), "{e}");
    }
}
