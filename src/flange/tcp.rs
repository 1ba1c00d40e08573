//! One flange scan to its TCP: the centre of the centring-hole edge on the face plane (scanner
//! frame, mm). Stages: optional crop and voxel thinning and outlier removal, plane extraction and
//! face choice ([`super::face`]), coarse hole ([`super::hole`]), edge ([`super::ring`]), quality
//! gate ([`super::quality`]).

use super::face::{select_face, FaceSelection, FaceSettings};
use super::quality::{Figures, Quality, QualityLimits};
use super::ring::{coverage_deg, locate_edge, outer_circle, paper_circle, paper_ring, EdgeSetup};
use super::FlangeSpec;
use crate::filter::{radius_outliers, statistical_outliers, voxel_thin, Crop};
use crate::geometry::{fit_circle_geometric, fit_plane, Circle3};
use crate::spatial::Tree;
use nalgebra::{Point3, Vector3};
use serde::Serialize;
use std::time::Instant;

/// Why a scan gave no TCP at all (a measurement failure, exit code 1).
#[derive(Debug, Clone, thiserror::Error)]
#[non_exhaustive]
pub enum TcpError {
    /// Too few points to work with.
    #[error("too few points: {found}, at least {needed} needed")]
    TooFewPoints {
        /// Points there.
        found: usize,
        /// Points needed.
        needed: usize,
    },
    /// No plane was found.
    #[error("no plane found among {points} points (inlier threshold {threshold_mm} mm)")]
    NoPlane {
        /// Points searched.
        points: usize,
        /// The threshold used.
        threshold_mm: f64,
    },
    /// Planes were found but none has a hole like the centring hole.
    #[error("no plane with a hole like the centring hole; planes seen: {planes}")]
    NoHole {
        /// The planes and why each was rejected.
        planes: String,
    },
    /// The edge could not be located.
    #[error("the hole edge could not be located: {0}")]
    NoEdge(String),
    /// The data are degenerate (collinear, no circle).
    #[error("degenerate data: {0}")]
    Degenerate(String),
}

/// The edge-location method.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "lowercase", tag = "name")]
pub enum Method {
    /// Ray-projected pair midpoints, geometric fit (the default; see [`super::ring`]).
    Improved,
    /// The published phases 1–3, for comparison and reproduction.
    Paper,
    /// The earlier published variant: the outer flange circle of this known radius (mm).
    Outer {
        /// Radius of the flange's outer circle (mm).
        radius_mm: f64,
    },
}

/// Outlier removal before the fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "lowercase", tag = "filter")]
pub enum Clean {
    /// None.
    None,
    /// Statistical: mean distance to the k nearest neighbours above mean + α σ.
    Statistical {
        /// Neighbours.
        k: usize,
        /// Multiplier of σ.
        alpha: f64,
    },
    /// Radius: fewer than `min_neighbours` within `radius_mm`.
    Radius {
        /// Radius (mm).
        radius_mm: f64,
        /// Neighbours needed.
        min_neighbours: usize,
    },
}

/// Everything that steers one TCP measurement.
#[derive(Debug, Clone)]
pub struct TcpSettings {
    /// Method.
    pub method: Method,
    /// Nominal flange, when known.
    pub flange: Option<FlangeSpec>,
    /// The scanner's viewpoint in the cloud's frame (mm; the origin for scanner exports).
    pub viewpoint: Point3<f64>,
    /// Keep only this region.
    pub crop: Option<Crop>,
    /// Thin to one point per voxel of this size (mm).
    pub voxel_mm: Option<f64>,
    /// Outlier removal (default: none for the improved method, statistical k = 16, α = 2 for
    /// the paper's).
    pub clean: Option<Clean>,
    /// MSAC plane threshold (mm).
    pub plane_threshold_mm: f64,
    /// Most planes extracted when looking for the face.
    pub max_planes: usize,
    /// Circle samples of the paper's phase 2.
    pub paper_samples: usize,
    /// The quality gate.
    pub limits: QualityLimits,
    /// Seed of every random choice.
    pub seed: u64,
}

impl Method {
    /// Lower-case name (`improved`, `paper`, `outer`).
    pub fn name(&self) -> &'static str {
        match self {
            Method::Improved => "improved",
            Method::Paper => "paper",
            Method::Outer { .. } => "outer",
        }
    }
}

impl Default for TcpSettings {
    fn default() -> Self {
        TcpSettings {
            method: Method::Improved,
            flange: None,
            viewpoint: Point3::origin(),
            crop: None,
            voxel_mm: None,
            clean: None,
            plane_threshold_mm: 0.1,
            max_planes: 4,
            paper_samples: 1000,
            limits: QualityLimits::default(),
            seed: 0,
        }
    }
}

/// A plane seen while looking for the face.
#[derive(Debug, Clone, Serialize)]
pub struct PlaneReport {
    /// Unit normal (towards the scanner).
    pub normal: [f64; 3],
    /// Inliers.
    pub points: usize,
    /// RMS (mm).
    pub rms_mm: f64,
    /// Angle from facing the scanner (deg).
    pub view_angle_deg: f64,
    /// Radius of the hole found in it (mm).
    pub hole_radius_mm: Option<f64>,
    /// Whether it was chosen, and why (not).
    pub verdict: String,
}

/// Time spent per stage (s).
#[derive(Debug, Clone, Default, Serialize)]
pub struct Timings {
    /// Crop, thinning, outlier removal.
    pub clean_s: f64,
    /// Plane extraction, face choice, coarse hole.
    pub face_s: f64,
    /// Edge location and circle fit.
    pub edge_s: f64,
}

/// The TCP of one flange scan.
#[derive(Debug, Clone, Serialize)]
pub struct TcpEstimate {
    /// The method used.
    pub method: Method,
    /// TCP: centre of the centring-hole edge on the face plane (scanner frame, mm).
    pub center: [f64; 3],
    /// Face normal, towards the scanner.
    pub normal: [f64; 3],
    /// Edge radius (mm).
    pub radius: f64,
    /// Edge diameter (mm).
    pub diameter: f64,
    /// Points in the input.
    pub points_in: usize,
    /// Inliers of the face plane.
    pub face_points: usize,
    /// Points on the edge (pair midpoints, or the paper's ring points).
    pub ring_points: usize,
    /// RMS of the circle fit (mm).
    pub fit_rms: f64,
    /// Angular coverage of the edge (deg).
    pub coverage_deg: f64,
    /// Standard errors of the centre (mm), from the fit.
    pub center_std: [f64; 3],
    /// Standard error of the radius (mm).
    pub radius_std: f64,
    /// RMS of the face plane (mm).
    pub plane_rms: f64,
    /// Point spacing on the face (mm; along its coarser direction).
    pub spacing: f64,
    /// The planes seen.
    pub planes: Vec<PlaneReport>,
    /// The gate.
    pub quality: Quality,
    /// Stage timings.
    pub timings: Timings,
    /// Debug data (not serialised): face inliers, edge points, fitted circle.
    #[serde(skip)]
    pub debug: TcpDebug,
}

/// What `--save-debug` writes.
#[derive(Debug, Clone, Default)]
pub struct TcpDebug {
    /// Face inliers (scanner frame).
    pub face: Vec<Point3<f64>>,
    /// Edge points (pair midpoints or ring points).
    pub ring: Vec<Point3<f64>>,
    /// The fitted circle.
    pub circle: Option<Circle3>,
}

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Applies the crop, voxel thinning and outlier removal of `settings` (the first, deterministic
/// stage of [`measure_tcp`]); [`measure_cleaned`] does the rest, so repeated measurements with
/// other seeds can share one cleaned cloud.
pub fn clean_points(points: &[Point3<f64>], settings: &TcpSettings) -> Vec<Point3<f64>> {
    let mut pts: Vec<Point3<f64>> = match &settings.crop {
        Some(c) => points.iter().filter(|p| c.contains(p)).copied().collect(),
        None => points.to_vec(),
    };
    if let Some(v) = settings.voxel_mm {
        pts = voxel_thin(&pts, v).into_iter().map(|i| pts[i]).collect();
    }
    let filter = settings.clean.unwrap_or(match settings.method {
        Method::Paper => Clean::Statistical { k: 16, alpha: 2.0 },
        Method::Improved | Method::Outer { .. } => Clean::None,
    });
    if filter == Clean::None || pts.is_empty() {
        return pts;
    }
    let tree = Tree::new(&pts.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>());
    let keep = match filter {
        Clean::Statistical { k, alpha } => statistical_outliers(&pts, &tree, k, alpha),
        Clean::Radius {
            radius_mm,
            min_neighbours,
        } => radius_outliers(&pts, &tree, radius_mm, min_neighbours),
        Clean::None => unreachable!(),
    };
    pts.into_iter()
        .zip(keep)
        .filter(|(_, k)| *k)
        .map(|(p, _)| p)
        .collect()
}

fn plane_reports(sel: &FaceSelection) -> Vec<PlaneReport> {
    sel.candidates
        .iter()
        .map(|c| PlaneReport {
            normal: arr(&c.plane.normal),
            points: c.inliers.len(),
            rms_mm: c.rms_mm,
            view_angle_deg: c.view_angle_deg,
            hole_radius_mm: c.hole.as_ref().map(|(h, _)| h.radius_mm),
            verdict: c.verdict.clone(),
        })
        .collect()
}

/// Measures the TCP of one flange scan (points in the scanner frame, mm).
///
/// Errors are measurement failures with their reason (no plane, no hole, no edge, too few
/// points); a result whose quality gate failed is returned with `quality.ok == false`.
pub fn measure_tcp(
    points: &[Point3<f64>],
    settings: &TcpSettings,
) -> Result<TcpEstimate, TcpError> {
    let t0 = Instant::now();
    let pts = clean_points(points, settings);
    let clean_s = t0.elapsed().as_secs_f64();
    let mut estimate = measure_cleaned(&pts, points.len(), settings)?;
    estimate.timings.clean_s = clean_s;
    Ok(estimate)
}

/// [`measure_tcp`] after its cleaning stage: `pts` is the output of [`clean_points`] for these
/// settings, `points_in` the size of the cloud before it (reported as `points_in`).
pub fn measure_cleaned(
    pts: &[Point3<f64>],
    points_in: usize,
    settings: &TcpSettings,
) -> Result<TcpEstimate, TcpError> {
    let t1 = Instant::now();
    if pts.len() < 100 {
        return Err(TcpError::TooFewPoints {
            found: pts.len(),
            needed: 100,
        });
    }
    let nominal = settings.flange.as_ref().map(|f| f.centring_radius_mm());
    let face_settings = FaceSettings {
        threshold_mm: settings.plane_threshold_mm,
        max_planes: settings.max_planes,
        min_plane_points: (pts.len() / 100).max(100),
        nominal_radius_mm: nominal,
        viewpoint: settings.viewpoint,
        seed: settings.seed,
    };
    let sel = select_face(pts, &face_settings)?;
    let face = sel.face();
    let (hole, frame0) = face.hole.expect("the chosen face has a hole");
    // Refit the face plane to the points within 3.5 × its RMS (at least 0.02 mm).
    let face_pts: Vec<Point3<f64>> = face.inliers.iter().map(|&i| pts[i]).collect();
    let band = (3.5 * face.rms_mm).max(0.02);
    let tight: Vec<Point3<f64>> = face_pts
        .iter()
        .filter(|p| face.plane.signed_distance(p).abs() <= band)
        .copied()
        .collect();
    let refit = fit_plane(&tight)
        .ok_or_else(|| TcpError::Degenerate("the face points are collinear".into()))?;
    let plane = refit.plane.facing(&settings.viewpoint);
    let frame =
        super::hole::PlaneFrame::new(plane, &frame0.to_3d(&hole.center), &settings.viewpoint);
    let coarse_center = frame.to_2d(&frame0.to_3d(&hole.center));
    let to_view = (settings.viewpoint - frame.to_3d(&coarse_center)).normalize();
    let cos_view = plane.normal.dot(&to_view).abs().max(0.3);
    let spacing = face.spacing_mm / cos_view;
    let t2 = Instant::now();
    let (circle, fit_rms, center_std, radius_std, ring, ring_points) = match settings.method {
        Method::Improved => {
            let setup = EdgeSetup {
                frame,
                viewpoint: settings.viewpoint,
                face_band_mm: band,
                spacing_mm: spacing,
                face_spacing_mm: face.spacing_mm,
                coarse: (coarse_center, hole.radius_mm),
            };
            let edge = locate_edge(pts, &setup)?;
            let n = edge.midpoints.len();
            (
                edge.fit.circle,
                edge.fit.rms_mm,
                edge.fit.center_std_mm,
                edge.fit.radius_std_mm,
                edge.midpoints,
                n,
            )
        }
        Method::Paper => {
            let tree = Tree::new(&face_pts.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>());
            let (idx, _, _) = paper_ring(&face_pts, &tree, settings.paper_samples)?;
            let ring: Vec<Point3<f64>> = idx.iter().map(|&i| face_pts[i]).collect();
            let c = paper_circle(&ring)?;
            // The paper reports no uncertainty; the geometric fit's statistics at its circle
            // (no iterations taken) give comparable RMS and standard errors.
            let stats = fit_circle_geometric(&ring, Some(c), None);
            let rms = (ring.iter().map(|p| c.distance(p).powi(2)).sum::<f64>() / ring.len() as f64)
                .sqrt();
            let (cs, rs) = stats.map_or((Vector3::repeat(f64::NAN), f64::NAN), |s| {
                (s.center_std_mm, s.radius_std_mm)
            });
            let n = ring.len();
            (c, rms, cs, rs, ring, n)
        }
        Method::Outer { radius_mm } => {
            let (c, rim) =
                outer_circle(&face_pts, &frame, face.spacing_mm, radius_mm, settings.seed)?;
            let stats = fit_circle_geometric(&rim, Some(c), None);
            let rms = (rim.iter().map(|p| c.distance(p).powi(2)).sum::<f64>()
                / rim.len().max(1) as f64)
                .sqrt();
            let (cs, rs) = stats.map_or((Vector3::repeat(f64::NAN), f64::NAN), |s| {
                (s.center_std_mm, s.radius_std_mm)
            });
            let n = rim.len();
            (c, rms, cs, rs, rim, n)
        }
    };
    let t3 = Instant::now();
    let normal = if circle.normal.dot(&plane.normal) >= 0.0 {
        circle.normal
    } else {
        -circle.normal
    };
    // Bins of four point spacings of arc, and at least 5°: the edge samples cluster with the
    // lattice's moiré, and narrower bins left empty ones on complete edges (296° seen on an
    // unoccluded scan).
    let coverage = coverage_deg(
        &ring,
        &circle,
        (4.0 * spacing / circle.radius_mm).to_degrees().max(5.0),
    );
    let quality = settings.limits.judge(&Figures {
        ring_points,
        coverage_deg: coverage,
        fit_rms_mm: fit_rms,
        spacing_mm: spacing,
        plane_rms_mm: refit.rms_mm,
        view_angle_deg: plane
            .normal
            .dot(&to_view)
            .abs()
            .min(1.0)
            .acos()
            .to_degrees(),
        radius_mm: circle.radius_mm,
        nominal_radius_mm: match settings.method {
            Method::Outer { radius_mm } => Some(radius_mm),
            _ => nominal,
        },
    });
    Ok(TcpEstimate {
        method: settings.method,
        center: [circle.center.x, circle.center.y, circle.center.z],
        normal: arr(&normal),
        radius: circle.radius_mm,
        diameter: 2.0 * circle.radius_mm,
        points_in,
        face_points: face.inliers.len(),
        ring_points,
        fit_rms,
        coverage_deg: coverage,
        center_std: arr(&center_std),
        radius_std,
        plane_rms: refit.rms_mm,
        spacing,
        planes: plane_reports(&sel),
        quality,
        timings: Timings {
            clean_s: 0.0,
            face_s: (t2 - t1).as_secs_f64(),
            edge_s: (t3 - t2).as_secs_f64(),
        },
        debug: TcpDebug {
            face: face_pts,
            ring,
            circle: Some(circle),
        },
    })
}
