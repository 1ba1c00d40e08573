//! The faces' normals and the robot's flange z axes in the rigid fit: each position adds a
//! direction pair (normal in `S` ↔ z axis in `B`) to its point pair, weighted by the directions'
//! σ. That σ is the user's, or estimated from the directions' own residuals by variance
//! component estimation (Helmert; Förstner 1979): σ² = Σ |z − R n|² / r, with r the
//! directions' redundancy (their 2 per position less the part of the rotation they determine),
//! iterated with the fit until it settles.

use super::calibrate::CalibSettings;
use super::correspondence::Correspondence;
use super::error::CalibError;
use crate::geometry::{fit_rigid_with_directions, RigidError, Similarity};
use nalgebra::{Matrix3, Point3, Vector3};
use serde::{Deserialize, Serialize};

/// The largest estimated σ of the directions (deg) that a robot's orientation repeatability and
/// a fitted face normal can explain; beyond it `auto` leaves them out (a pose convention or tool
/// frame mix-up is the likelier cause).
pub const MAX_ESTIMATED_SIGMA_DEG: f64 = 0.5;

/// The smallest σ (deg) the estimate returns: directions that agree better still carry no more
/// weight than this.
pub const SIGMA_FLOOR_DEG: f64 = 0.001;

/// Whether the directions (face normal in `S`, flange z axis in `B`) join the fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Orientation {
    /// Points only (the published method).
    Off,
    /// Points and directions, each weighted by its σ; every position used must have both.
    On,
    /// On when every position used has both, the fit is rigid, and the directions agree with
    /// the points: their estimated σ at most [`MAX_ESTIMATED_SIGMA_DEG`] or, with a σ given,
    /// the points-only fit's normal residuals within 3 σ RMS; off otherwise, with a warning
    /// saying why.
    Auto,
}

impl std::str::FromStr for Orientation {
    type Err = String;

    fn from_str(s: &str) -> Result<Orientation, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "off" => Ok(Orientation::Off),
            "on" => Ok(Orientation::On),
            "auto" => Ok(Orientation::Auto),
            _ => Err(format!("expected on, off or auto, found '{s}'")),
        }
    }
}

/// How the directions fitted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrientationFit {
    /// Whether they joined the fit.
    pub used: bool,
    /// The σ per component they were (or would be) weighted with (deg).
    pub sigma_deg: f64,
    /// Whether that σ was estimated from their residuals (else it was given).
    #[serde(default)]
    pub sigma_estimated: bool,
    /// RMS angle between each face normal mapped into `B` and the robot's z axis (deg), under
    /// the final transform.
    pub normal_rms_deg: f64,
    /// The largest such angle (deg).
    pub normal_max_deg: f64,
}

/// The weight (mm⁻²) of a point pair beside directions: 1 / its σ² per axis, from the robot's
/// σ and the TCP's variance `tcp_var` (mm², over its three axes).
pub(super) fn point_weight(sigma_mm: f64, tcp_var: f64) -> f64 {
    1.0 / (sigma_mm * sigma_mm + tcp_var / 3.0)
}

/// The angle (deg) between the face normal `n[0]` mapped by `t` and the robot's z axis `n[1]`.
pub(super) fn normal_angle_deg(t: &Similarity, n: &[Vector3<f64>; 2]) -> f64 {
    (t.rotation * n[0]).angle(&n[1]).to_degrees()
}

/// The points and directions of the positions fitted together.
struct Observations {
    scanner: Vec<Point3<f64>>,
    robot: Vec<Point3<f64>>,
    /// Per position (mm⁻²).
    point_weights: Vec<f64>,
    normals: Vec<Vector3<f64>>,
    z_axes: Vec<Vector3<f64>>,
}

impl Observations {
    /// The rigid fit with every direction weighted by σ `sigma_deg`.
    fn fit(&self, sigma_deg: f64) -> Result<Similarity, RigidError> {
        let v = vec![1.0 / sigma_deg.to_radians().powi(2); self.normals.len()];
        fit_rigid_with_directions(
            &self.scanner,
            &self.robot,
            &self.point_weights,
            &self.normals,
            &self.z_axes,
            &v,
        )
    }

    /// Σ |z − R n|² (rad²) under `t`.
    fn direction_sum_sq(&self, t: &Similarity) -> f64 {
        self.normals
            .iter()
            .zip(&self.z_axes)
            .map(|(n, z)| (z - t.rotation * n).norm_squared())
            .sum()
    }

    /// The directions' redundancy under `t` with σ `sigma_deg`: 2 per direction less
    /// tr(N⁻¹ N_d), the rotation's normal matrix N = N_points + N_directions (the translation
    /// decouples about the weighted centroid).
    fn direction_redundancy(&self, t: &Similarity, sigma_deg: f64) -> f64 {
        let wsum: f64 = self.point_weights.iter().sum();
        let centroid = self
            .scanner
            .iter()
            .zip(&self.point_weights)
            .fold(Vector3::zeros(), |a, (p, w)| a + p.coords * *w)
            / wsum;
        let cross_gram =
            |q: Vector3<f64>| Matrix3::identity() * q.norm_squared() - q * q.transpose();
        let n_points = self
            .scanner
            .iter()
            .zip(&self.point_weights)
            .fold(Matrix3::zeros(), |a, (p, w)| {
                a + cross_gram(t.rotation * (p.coords - centroid)) * *w
            });
        let v = 1.0 / sigma_deg.to_radians().powi(2);
        let n_dirs = self
            .normals
            .iter()
            .fold(Matrix3::zeros(), |a, n| a + cross_gram(t.rotation * n) * v);
        let share = (n_points + n_dirs)
            .try_inverse()
            .map_or(0.0, |inv| (inv * n_dirs).trace());
        2.0 * self.normals.len() as f64 - share
    }

    /// The directions' σ (deg) by variance component estimation, and the fit weighted with it.
    fn estimate_sigma(&self, start: &Similarity) -> Result<(Similarity, f64), RigidError> {
        let n = self.normals.len() as f64;
        let mut sigma = (self.direction_sum_sq(start) / (2.0 * n))
            .sqrt()
            .to_degrees()
            .max(SIGMA_FLOOR_DEG);
        let mut fitted = self.fit(sigma)?;
        for _ in 0..100 {
            let r = self.direction_redundancy(&fitted, sigma).max(1.0);
            let next = (self.direction_sum_sq(&fitted) / r)
                .sqrt()
                .to_degrees()
                .max(SIGMA_FLOOR_DEG);
            let settled = (next - sigma).abs() <= 1e-4 * sigma;
            sigma = next;
            fitted = self.fit(sigma)?;
            if settled {
                break;
            }
        }
        Ok((fitted, sigma))
    }
}

/// With the directions of the positions `used` (as `settings.orientation` says), the rigid fit
/// of their points and directions together, each weighted by its σ (points: the robot's σ and
/// the TCP's variance `tcp_var`, per axis; directions: `orientation_sigma_deg`, or estimated);
/// else `transform` unchanged. Returns the transform and how the directions fit under it.
pub(super) fn fit_orientation(
    pairs: &[Correspondence],
    used: &[usize],
    transform: Similarity,
    with_scale: bool,
    tcp_var: &[f64],
    settings: &CalibSettings,
    warnings: &mut Vec<String>,
) -> Result<(Similarity, Option<OrientationFit>), CalibError> {
    let normals: Option<Vec<[Vector3<f64>; 2]>> = used.iter().map(|&i| pairs[i].normals).collect();
    let Some(normals) = normals else {
        if settings.orientation == Orientation::On {
            let missing = used.iter().filter(|&&i| pairs[i].normals.is_none()).count();
            return Err(CalibError::Setting {
                name: "orientation",
                value: format!(
                    "on, but {missing} of the {} positions used have no robot_z_axis",
                    used.len()
                ),
                expected: "a robot_z_axis for every position (or orientation off or auto)",
            });
        }
        return Ok((transform, None));
    };
    let summary = |t: &Similarity, used_dirs: bool, sigma_deg: f64| {
        let a: Vec<f64> = normals.iter().map(|n| normal_angle_deg(t, n)).collect();
        OrientationFit {
            used: used_dirs,
            sigma_deg,
            sigma_estimated: settings.orientation_sigma_deg.is_none(),
            normal_rms_deg: (a.iter().map(|x| x * x).sum::<f64>() / a.len() as f64).sqrt(),
            normal_max_deg: a.iter().copied().fold(0.0, f64::max),
        }
    };
    if settings.orientation == Orientation::On && with_scale {
        return Err(CalibError::Setting {
            name: "orientation",
            value: "on, with a scale".into(),
            expected: "a rigid fit (orientation and a scale cannot be fitted together)",
        });
    }
    let sigma = settings.robot_repeatability_mm;
    let obs = Observations {
        scanner: used.iter().map(|&i| pairs[i].scanner).collect(),
        robot: used.iter().map(|&i| pairs[i].robot).collect(),
        point_weights: used
            .iter()
            .map(|&i| point_weight(sigma, tcp_var[i]))
            .collect(),
        normals: normals.iter().map(|n| n[0]).collect(),
        z_axes: normals.iter().map(|n| n[1]).collect(),
    };
    let (fitted, sigma_deg) = match settings.orientation_sigma_deg {
        Some(s) => (obs.fit(s)?, s),
        None => obs.estimate_sigma(&transform)?,
    };
    let points_only = summary(&transform, false, sigma_deg);
    let use_dirs = match settings.orientation {
        Orientation::Off => false,
        Orientation::On => {
            if settings.orientation_sigma_deg.is_none() && sigma_deg > MAX_ESTIMATED_SIGMA_DEG {
                warnings.push(format!("the robot's flange z axes and the faces' normals disagree: their σ is estimated at {sigma_deg:.3}°, more than the {MAX_ESTIMATED_SIGMA_DEG}° a robot and a fitted face explain (check the pose convention and the tool frame); they carry little weight"));
            }
            true
        }
        Orientation::Auto => {
            let agree = match settings.orientation_sigma_deg {
                Some(s) => points_only.normal_rms_deg <= 3.0 * s,
                None => sigma_deg <= MAX_ESTIMATED_SIGMA_DEG,
            };
            if with_scale {
                warnings.push("orientation left out: a scale was fitted, and the directions join a rigid fit only".into());
            } else if !agree {
                let why = match settings.orientation_sigma_deg {
                    Some(s) => format!("more than 3 × the {s}° σ"),
                    None => format!("σ estimated at {sigma_deg:.3}°, more than the {MAX_ESTIMATED_SIGMA_DEG}° a robot and a fitted face explain (check the pose convention and the tool frame)"),
                };
                warnings.push(format!(
                    "orientation left out: the robot's flange z axes and the faces' normals disagree by {:.3}° RMS under the points-only fit, {why}",
                    points_only.normal_rms_deg
                ));
            }
            agree && !with_scale
        }
    };
    if !use_dirs {
        return Ok((transform, Some(points_only)));
    }
    Ok((fitted, Some(summary(&fitted, true, sigma_deg))))
}
