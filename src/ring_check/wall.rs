//! A second bore diameter from the bore wall: MSAC with the normal-based cylinder model on the
//! points below the top face near the edge circle, then a geometric cylinder fit.
//!
//! Only the part of the wall that faces the scanner is seen, and only when the ring is tilted
//! enough for the scanner to look into the bore (a wall seen at grazing incidence past the
//! sensor's limit returns nothing), so the fit often has a short arc: its diameter is reported
//! beside the edge diameter with its own standard error, never instead of it.

use crate::consensus::{CylinderModel, Model, Msac, OrientedPoint};
use crate::flange::edge::coverage_deg;
use crate::geometry::{estimate_normals, fit_cylinder, Circle3};
use nalgebra::Point3;
use serde::{Deserialize, Serialize};

/// Fewest wall points (candidates and consensus) for a wall fit.
pub const MIN_WALL_POINTS: usize = 200;
/// Smallest arc of the wall (deg) for a wall fit. A radius from an arc of half-angle α turns a
/// systematic radial error e of the points (the wall is seen at grazing incidence, where depth
/// noise runs nearly along it) into about 2e/α² of radius: under 90° of arc that is more than
/// 3×, and on simulated rings shorter arcs gave diameters far outside their standard errors
/// (docs/TUNING.md).
pub const MIN_WALL_ARC_DEG: f64 = 90.0;

/// The wall fit, or why there is none.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Wall {
    /// A cylinder was fitted to the visible wall.
    Fitted(WallFit),
    /// No usable wall in the scan.
    NotSeen {
        /// Why not, with the figures.
        reason: String,
    },
}

/// A cylinder fitted to the visible bore wall.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct WallFit {
    /// Bore diameter from the cylinder (mm).
    #[serde(rename = "diameter")]
    pub diameter_mm: f64,
    /// Its standard error from the fit (mm).
    #[serde(rename = "diameter_std")]
    pub diameter_std_mm: f64,
    /// Points on the wall (final band).
    pub points: usize,
    /// RMS of the orthogonal distances (mm).
    pub rms_mm: f64,
    /// Arc of the wall covered (deg).
    pub arc_deg: f64,
    /// Angle between the cylinder axis and the top-face normal (deg).
    pub axis_angle_deg: f64,
}

/// The most common depth (0.5 mm bins) of points nearer the axis than `inside_mm` and deeper
/// than `min_depth_mm` (at least 50 of them in the bin), or `None`.
fn bottom_depth(cyl: &[(f64, f64)], inside_mm: f64, min_depth_mm: f64) -> Option<f64> {
    let mut bins = std::collections::BTreeMap::<i64, usize>::new();
    for &(depth, radial) in cyl {
        if radial < inside_mm && depth > min_depth_mm {
            *bins.entry((depth / 0.5).floor() as i64).or_default() += 1;
        }
    }
    let (&bin, &count) = bins.iter().max_by_key(|(&b, &c)| (c, -b))?;
    (count >= 50).then_some(bin as f64 * 0.5)
}

/// Fits the bore wall below the edge `circle` (normal towards the viewpoint) among `points`
/// (scanner frame, mm): candidates lie deeper than `min_depth_mm` below the face, above
/// whatever is seen through the bore, and within 1 mm of the edge radius; MSAC threshold
/// `threshold_mm`; `seed` drives the sampling.
pub fn fit_wall(
    points: &[Point3<f64>],
    circle: &Circle3,
    viewpoint: &Point3<f64>,
    min_depth_mm: f64,
    threshold_mm: f64,
    seed: u64,
) -> Wall {
    let n = circle.normal;
    // (depth below the face, distance from the axis) of every point.
    let cyl: Vec<(f64, f64)> = points
        .iter()
        .map(|p| {
            let d = p - circle.center;
            let depth = -d.dot(&n);
            (depth, (d + n * depth).norm())
        })
        .collect();
    // Whatever is seen through the bore (a table, a fixture) ends the wall: its depth is the
    // most common depth (0.5 mm bins) of the points well inside the bore.
    let bottom = bottom_depth(&cyl, circle.radius_mm - 1.0, min_depth_mm);
    let deepest = bottom.map_or(f64::INFINITY, |b| b - 0.5);
    let candidates: Vec<Point3<f64>> = points
        .iter()
        .zip(&cyl)
        .filter(|(_, &(depth, radial))| {
            depth >= min_depth_mm && depth <= deepest && (radial - circle.radius_mm).abs() <= 1.0
        })
        .map(|(p, _)| *p)
        .collect();
    if candidates.len() < MIN_WALL_POINTS {
        return Wall::NotSeen {
            reason: format!(
                "{} points on the bore wall below the face ({MIN_WALL_POINTS} needed): the wall is not in view",
                candidates.len()
            ),
        };
    }
    let oriented: Vec<OrientedPoint> = candidates
        .iter()
        .zip(estimate_normals(&candidates, 12, viewpoint))
        .filter_map(|(p, normal)| {
            normal.map(|normal| OrientedPoint {
                position: *p,
                normal,
            })
        })
        .collect();
    let r0 = circle.radius_mm;
    let max_tilt = 5f64.to_radians().sin();
    let Some(consensus) = Msac::<CylinderModel>::new(threshold_mm)
        .seed(seed)
        .fit(&oriented, |m| {
            (m.0.radius_mm - r0).abs() <= 0.5 && m.0.axis.cross(&n).norm() <= max_tilt
        })
    else {
        return Wall::NotSeen {
            reason: format!(
                "no cylinder within 0.5 mm of the edge radius among {} points near the bore wall",
                oriented.len()
            ),
        };
    };
    let mut wall: Vec<Point3<f64>> = consensus
        .inliers
        .iter()
        .map(|&i| oriented[i].position)
        .collect();
    let axis_circle = Circle3 {
        center: consensus.model.0.axis_point,
        normal: consensus.model.0.axis,
        radius_mm: consensus.model.0.radius_mm,
    };
    let arc = coverage_deg(&wall, &axis_circle, 2.0);
    if wall.len() < MIN_WALL_POINTS || arc < MIN_WALL_ARC_DEG {
        return Wall::NotSeen {
            reason: format!(
                "the wall seen is too small to fit: {} points over {arc:.0}° ({MIN_WALL_POINTS} points and {MIN_WALL_ARC_DEG:.0}° needed)",
                wall.len()
            ),
        };
    }
    // Refit on every oriented point near the current cylinder (the consensus band depends on
    // the hypothesis it came from), three times, each band 3 RMS wide.
    let mut model = consensus.model;
    let mut fit = None;
    for _ in 0..3 {
        let Some(f) = fit_cylinder(&wall, model.0, Some(0.5 * threshold_mm)) else {
            break;
        };
        model = CylinderModel(f.cylinder);
        let band = (3.0 * f.rms_mm).max(0.5 * threshold_mm);
        let next: Vec<Point3<f64>> = oriented
            .iter()
            .filter(|p| model.distance(p) <= band)
            .map(|p| p.position)
            .collect();
        fit = Some((f, wall.len()));
        if next.len() < MIN_WALL_POINTS {
            break;
        }
        wall = next;
    }
    match fit {
        Some((fit, points)) => Wall::Fitted(WallFit {
            diameter_mm: 2.0 * fit.cylinder.radius_mm,
            diameter_std_mm: 2.0 * fit.radius_std_mm,
            points,
            rms_mm: fit.rms_mm,
            arc_deg: arc,
            axis_angle_deg: fit.cylinder.axis.dot(&n).abs().min(1.0).acos().to_degrees(),
        }),
        None => Wall::NotSeen {
            reason: "the wall points do not define a cylinder".into(),
        },
    }
}
