//! One robot position as the calibration sees it: the TCP measured in the scanner frame `S` and
//! the TCP the robot reported in its base frame `B`, both in mm. The calibration, the study and
//! every later model work on slices of these; how they were obtained (a session of scans, a
//! calibration.json, a pairs CSV) is the pipeline's business.

use nalgebra::{Point3, Vector3};

/// A point pair: the same physical TCP seen in `S` and reported in `B`.
#[derive(Debug, Clone, PartialEq)]
pub struct Correspondence {
    /// The position's name (unique within a set).
    pub name: String,
    /// TCP in the scanner frame `S` (mm).
    pub scanner: Point3<f64>,
    /// TCP in the robot base frame `B`, as the controller reports it (mm).
    pub robot: Point3<f64>,
    /// Standard error of `scanner` per axis of `S` (mm), when the measurement gave one.
    pub scanner_std_mm: Option<Vector3<f64>>,
    /// The face normal measured in `S` (unit, towards the scanner) and the flange z axis the
    /// robot reported in `B` (unit), when the session has it.
    pub normals: Option<[Vector3<f64>; 2]>,
}

impl Correspondence {
    /// A pair without a stated scanner uncertainty.
    pub fn new(name: impl Into<String>, scanner: Point3<f64>, robot: Point3<f64>) -> Self {
        Correspondence {
            name: name.into(),
            scanner,
            robot,
            scanner_std_mm: None,
            normals: None,
        }
    }
}

pub use crate::cloud::MAX_COORDINATE_MM;

/// Which point set a check speaks of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PointSet {
    /// The TCPs measured in the scanner frame.
    Scanner,
    /// The TCPs reported by the robot.
    Robot,
}

impl std::fmt::Display for PointSet {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            PointSet::Scanner => "scanner",
            PointSet::Robot => "robot",
        })
    }
}

/// Singular values (descending, mm) of the centred points: how far the set extends along its
/// three principal directions. Zero for fewer than two points.
pub fn spread_mm(points: &[Point3<f64>]) -> [f64; 3] {
    if points.len() < 2 {
        return [0.0; 3];
    }
    let n = points.len() as f64;
    let c = points.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n;
    let scatter = points.iter().fold(nalgebra::Matrix3::zeros(), |a, p| {
        let d = p.coords - c;
        a + d * d.transpose()
    });
    // The scatter matrix is symmetric: its eigenvalues are the squared singular values.
    let mut ev: Vec<f64> = nalgebra::SymmetricEigen::new(scatter)
        .eigenvalues
        .iter()
        .map(|v| v.max(0.0).sqrt())
        .collect();
    ev.sort_by(|a, b| b.total_cmp(a));
    [ev[0], ev[1], ev[2]]
}
