//! The session manifest (DESIGN.md): which cloud was scanned at which robot position. TOML
//! (`session.toml`) or CSV (`name,cloud,x,y,z[,nx,ny,nz]`). Unknown keys, a missing cloud, a
//! duplicate name or a non-finite number are errors naming the key or line.

use super::Units;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// One robot position of a session.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Position {
    /// Unique name (e.g. `p01`).
    pub name: String,
    /// The cloud scanned there, relative to the manifest's folder.
    pub cloud: PathBuf,
    /// TCP in the robot base frame `B`, as the controller reports it (session units).
    pub robot_tcp: [f64; 3],
    /// Optional flange normal (unit z axis of `F`) in `B`; derived from `robot_pose` when only
    /// that is given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot_z_axis: Option<[f64; 3]>,
    /// Optional flange orientation in `B`, in a controller's convention.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot_pose: Option<super::robot_pose::RobotPose>,
}

/// A session manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Session {
    /// Unit of `robot_tcp` and, unless a cloud says otherwise, of the clouds.
    #[serde(default = "default_units")]
    pub units: Units,
    /// Nominal flange, e.g. `ISO 9409-1-50-4-M6`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flange: Option<String>,
    /// The positions.
    #[serde(rename = "position")]
    pub positions: Vec<Position>,
}

fn default_units() -> Units {
    Units::Mm
}

/// Errors of reading or writing a manifest.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SessionError {
    /// The file could not be read or written.
    #[error("{path}: {cause}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        cause: std::io::Error,
    },
    /// The manifest could not be written.
    #[error(transparent)]
    Write(Box<super::WriteError>),
    /// The TOML does not parse or has unknown or missing keys.
    #[error("{path}: {message}")]
    Toml {
        /// The file.
        path: PathBuf,
        /// The parser's message (with line and column, and the key).
        message: String,
    },
    /// A CSV line is malformed.
    #[error("{path}: line {line}: {message}")]
    Csv {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The manifest parses but is not usable.
    #[error("{path}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong, naming the position and key.
        message: String,
    },
}

/// robot_z_axis and robot_pose's z axis may differ by this much (deg; rounding in exports).
const MAX_AXIS_DISAGREEMENT_DEG: f64 = 0.01;

impl Session {
    /// Reads a manifest (TOML, or CSV by its `.csv` extension) and checks it: unique names,
    /// finite numbers, a unit normal where given, and every cloud present next to it.
    pub fn read(path: &Path) -> Result<Session, SessionError> {
        let text = std::fs::read_to_string(path).map_err(|cause| SessionError::Io {
            path: path.to_path_buf(),
            cause,
        })?;
        let session = Self::parse(path, &text)?;
        session.check_clouds(path)?;
        Ok(session)
    }

    /// Parses and checks the manifest text of `path` (CSV by its `.csv` extension, else TOML),
    /// without looking for the clouds.
    pub fn parse(path: &Path, text: &str) -> Result<Session, SessionError> {
        let is_csv = path
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
        let mut session = if is_csv {
            Self::parse_csv(path, text)?
        } else {
            toml::from_str(text).map_err(|e| SessionError::Toml {
                path: path.to_path_buf(),
                message: e.to_string().trim_end().replace('\n', " "),
            })?
        };
        session.check(path)?;
        for p in &mut session.positions {
            if let (None, Some(pose)) = (p.robot_z_axis, p.robot_pose) {
                p.robot_z_axis = pose.z_axis().ok();
            }
        }
        Ok(session)
    }

    fn parse_csv(path: &Path, text: &str) -> Result<Session, SessionError> {
        let err = |line: usize, message: String| SessionError::Csv {
            path: path.to_path_buf(),
            line,
            message,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let (hl, header) = lines
            .next()
            .ok_or_else(|| err(1, "expected a header 'name,cloud,x,y,z[,nx,ny,nz]'".into()))?;
        let cols: Vec<String> = header
            .split(',')
            .map(|c| c.trim().to_ascii_lowercase())
            .collect();
        if cols != ["name", "cloud", "x", "y", "z"]
            && cols != ["name", "cloud", "x", "y", "z", "nx", "ny", "nz"]
        {
            return Err(err(hl + 1, format!("expected the header 'name,cloud,x,y,z' or 'name,cloud,x,y,z,nx,ny,nz', found '{header}'")));
        }
        let mut positions = Vec::new();
        for (i, line) in lines {
            let f: Vec<&str> = line.split(',').map(str::trim).collect();
            if f.len() != cols.len() {
                return Err(err(
                    i + 1,
                    format!(
                        "expected {} fields ({}), found {}",
                        cols.len(),
                        cols.join(","),
                        f.len()
                    ),
                ));
            }
            let num = |k: usize| {
                f[k].parse::<f64>().map_err(|_| {
                    err(
                        i + 1,
                        format!("expected a number for '{}', found '{}'", cols[k], f[k]),
                    )
                })
            };
            positions.push(Position {
                name: f[0].to_string(),
                cloud: PathBuf::from(f[1]),
                robot_tcp: [num(2)?, num(3)?, num(4)?],
                robot_z_axis: if cols.len() == 8 {
                    Some([num(5)?, num(6)?, num(7)?])
                } else {
                    None
                },
                robot_pose: None,
            });
        }
        Ok(Session {
            units: Units::Mm,
            flange: None,
            positions,
        })
    }

    fn check(&self, path: &Path) -> Result<(), SessionError> {
        let invalid = |message: String| SessionError::Invalid {
            path: path.to_path_buf(),
            message,
        };
        if self.positions.is_empty() {
            return Err(invalid("no [[position]] entries".into()));
        }
        let mut seen = std::collections::HashSet::new();
        let mut clouds = std::collections::HashMap::new();
        for p in &self.positions {
            if p.name.trim().is_empty() {
                return Err(invalid(format!(
                    "a position (cloud {}) has an empty name; every position needs one",
                    p.cloud.display()
                )));
            }
            if p.cloud.as_os_str().is_empty() {
                return Err(invalid(format!("position '{}': cloud is empty", p.name)));
            }
            if !seen.insert(p.name.as_str()) {
                return Err(invalid(format!(
                    "position name '{}' appears twice; names must be unique",
                    p.name
                )));
            }
            if let Some(first) = clouds.insert(p.cloud.clone(), p.name.clone()) {
                return Err(invalid(format!(
                    "positions '{first}' and '{}' name the same cloud {}; each position needs its own scan",
                    p.name,
                    p.cloud.display()
                )));
            }
            if p.robot_tcp.iter().any(|v| !v.is_finite()) {
                return Err(invalid(format!(
                    "position '{}': robot_tcp must be three finite numbers, found {:?}",
                    p.name, p.robot_tcp
                )));
            }
            let limit = crate::cloud::MAX_COORDINATE_MM / self.units.to_mm();
            if p.robot_tcp.iter().any(|v| v.abs() > limit) {
                return Err(invalid(format!(
                    "position '{}': robot_tcp {:?} is more than {limit:e} {} from the robot's origin (a typo?)",
                    p.name, p.robot_tcp, self.units
                )));
            }
            if let Some(n) = p.robot_z_axis {
                let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                if !len.is_finite() || (len - 1.0).abs() > 1e-3 {
                    return Err(invalid(format!("position '{}': robot_z_axis must be a finite unit vector, found {n:?} (length {len})", p.name)));
                }
            }
            if let Some(pose) = p.robot_pose {
                let z = pose
                    .z_axis()
                    .map_err(|e| invalid(format!("position '{}': robot_pose: {e}", p.name)))?;
                if let Some(n) = p.robot_z_axis {
                    let angle = Vector3::from(n).angle(&Vector3::from(z)).to_degrees();
                    if angle > MAX_AXIS_DISAGREEMENT_DEG {
                        return Err(invalid(format!("position '{}': robot_z_axis {n:?} and the z axis of robot_pose {z:?} are {angle:.3}° apart; give one, or both of the same pose", p.name)));
                    }
                }
            }
        }
        Ok(())
    }

    /// Checks that every position's cloud is a file next to the manifest at `path`.
    fn check_clouds(&self, path: &Path) -> Result<(), SessionError> {
        for p in &self.positions {
            let cloud = Self::cloud_path(path, p);
            let problem = match std::fs::metadata(&cloud) {
                Ok(m) if m.is_dir() => "is a directory, not a cloud file",
                Ok(_) => continue,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => "not found",
                Err(_) => "cannot be read",
            };
            return Err(SessionError::Invalid {
                path: path.to_path_buf(),
                message: format!("position '{}': cloud {} {problem}", p.name, cloud.display()),
            });
        }
        Ok(())
    }

    /// Path of a position's cloud, given the manifest's path.
    pub fn cloud_path(manifest: &Path, position: &Position) -> PathBuf {
        manifest
            .parent()
            .unwrap_or(Path::new("."))
            .join(&position.cloud)
    }

    /// Writes the manifest as TOML.
    pub fn write_toml(&self, path: &Path) -> Result<(), SessionError> {
        let text = toml::to_string(self).map_err(|e| SessionError::Toml {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        super::write_file(path, text.as_bytes(), true).map_err(|e| SessionError::Write(Box::new(e)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir_with_clouds(names: &[&str]) -> tempfile::TempDir {
        let d = tempfile::tempdir().unwrap();
        for n in names {
            std::fs::write(d.path().join(n), "1 2 3\n").unwrap();
        }
        d
    }

    #[test]
    fn toml_round_trips_and_csv_reads_the_same() {
        let d = dir_with_clouds(&["a.xyz", "b.xyz"]);
        let s = Session {
            units: Units::Mm,
            flange: Some("ISO 9409-1-50-4-M6".into()),
            positions: vec![
                Position {
                    name: "p01".into(),
                    cloud: "a.xyz".into(),
                    robot_tcp: [412.1, -38.2, 265.0],
                    robot_z_axis: Some([0.0, 0.6, 0.8]),
                    robot_pose: None,
                },
                Position {
                    name: "p02".into(),
                    cloud: "b.xyz".into(),
                    robot_tcp: [1.0, 2.0, 3.0],
                    robot_z_axis: None,
                    robot_pose: None,
                },
            ],
        };
        let p = d.path().join("session.toml");
        s.write_toml(&p).unwrap();
        assert_eq!(Session::read(&p).unwrap(), s);
        let csv = d.path().join("s.csv");
        std::fs::write(
            &csv,
            "name,cloud,x,y,z\np01,a.xyz,412.1,-38.2,265\np02,b.xyz,1,2,3\n",
        )
        .unwrap();
        let c = Session::read(&csv).unwrap();
        assert_eq!(c.positions[0].robot_tcp, [412.1, -38.2, 265.0]);
        assert_eq!(c.positions[1].robot_z_axis, None);
    }

    #[test]
    fn a_robot_pose_gives_the_z_axis() {
        let text = "[[position]]\nname = \"p1\"\ncloud = \"a.xyz\"\nrobot_tcp = [1, 2, 3]\nrobot_pose = { kuka_abc_deg = [0, 90, 0] }\n";
        let s = Session::parse(Path::new("s.toml"), text).unwrap();
        let z = s.positions[0].robot_z_axis.unwrap();
        assert!((Vector3::from(z) - Vector3::x()).norm() < 1e-12, "{z:?}");
    }

    #[test]
    fn bad_manifests_name_the_key() {
        let d = dir_with_clouds(&["a.xyz"]);
        let cases = [
            ("[[position]]\nname = \"p1\"\ncloud = \"a.xyz\"\nrobot_tpc = [1, 2, 3]\n", "robot_tpc"),
            ("[[position]]\nname = \"p1\"\ncloud = \"gone.xyz\"\nrobot_tcp = [1, 2, 3]\n", "not found"),
            ("[[position]]\nname = \"p1\"\ncloud = \"a.xyz\"\nrobot_tcp = [1, 2, 3]\n[[position]]\nname = \"p1\"\ncloud = \"a.xyz\"\nrobot_tcp = [1, 2, 3]\n", "twice"),
            ("[[position]]\nname = \"p1\"\ncloud = \"a.xyz\"\nrobot_tcp = [1, nan, 3]\n", "finite"),
            ("[[position]]\nname = \"p1\"\ncloud = \"a.xyz\"\nrobot_tcp = [1, 2]\n", "robot_tcp"),
            ("units = \"furlong\"\n[[position]]\nname = \"p1\"\ncloud = \"a.xyz\"\nrobot_tcp = [1, 2, 3]\n", "units"),
            ("[[position]]\nname = \"p1\"\ncloud = \"a.xyz\"\nrobot_tcp = [1, 2, 3]\nrobot_pose = { quaternion_xyzw = [0, 0, 0, 2] }\n", "robot_pose: the quaternion"),
            ("[[position]]\nname = \"p1\"\ncloud = \"a.xyz\"\nrobot_tcp = [1, 2, 3]\nrobot_pose = { kuka_abc = [0, 0, 0] }\n", "kuka_abc"),
            ("[[position]]\nname = \"p1\"\ncloud = \"a.xyz\"\nrobot_tcp = [1, 2, 3]\nrobot_z_axis = [0, 0, 1]\nrobot_pose = { fanuc_wpr_deg = [90, 0, 0] }\n", "90.000° apart"),
        ];
        for (text, needle) in cases {
            let p = d.path().join("s.toml");
            std::fs::write(&p, text).unwrap();
            let e = Session::read(&p).unwrap_err().to_string();
            assert!(e.contains(needle) && e.contains("s.toml"), "{e}");
        }
        let p = d.path().join("s.csv");
        std::fs::write(&p, "name,cloud,x,y,z\np1,a.xyz,1,two,3\n").unwrap();
        let e = Session::read(&p).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("'two'"), "{e}");
    }
}
