//! One flange scan to its TCP: the centre of the centring-hole edge on the face plane (scanner
//! frame, mm). Stages: optional crop, voxel thinning and outlier removal; the scan's own spacing
//! and noise ([`super::scan`]), from which every threshold follows; plane extraction, merging
//! and face choice ([`super::face`]); the coarse hole ([`super::hole`]); the evidence of how the
//! scan was taken ([`super::evidence`]) and the edge method it supports ([`super::edge`]); the
//! quality gate ([`super::quality`]).

use super::edge::band_roll_off::band_roll_off;
use super::edge::beyond_bore::{
    beyond_bore, holds_below_band, RADIUS_SIGMAS as BEYOND_BORE_SIGMAS,
};
use super::edge::boundary::{gather_reach_mm, locate_boundary, BoundarySetup};
use super::edge::coverage_deg;
use super::edge::far_wall::{
    far_wall, WallPart, WallSetup, AGREEMENT_SIGMAS as FAR_WALL_AGREEMENT_SIGMAS,
};
use super::edge::lattice::{locate_edge, EdgeSetup};
use super::edge::lip::edge_lip;
use super::edge::outer::outer_circle;
use super::edge::paper::{paper_circle, paper_ring};
pub use super::edge::profile::RimProfileReport;
use super::edge::profile::{
    fit_rim_profile, judge_rim_profile, plane_std, ProfileSetup, AXIS_DRIFT_SIGMAS,
    MIN_SECTORS as PROFILE_MIN_SECTORS, SECTORS as PROFILE_SECTORS,
};
use super::edge::smear::{smoothing as edge_smoothing, Smoothing};
use super::edge::veil::{
    near_side_veil_of_midpoints, rising_share, NearSideVeil, VeilKind, VeilShare,
};
use super::error::{Degeneracy, EdgeMethod, TcpError};
use super::evidence::{gather, rounding_hides_lattice, rounding_misfit, Evidence, ViewpointCheck};
use super::face::{select_face, FaceSelection, FaceSettings, PlaneCandidate};
use super::quality::{AppliedLimits, Figures, Quality, QualityLimits};
use super::scan::{robust_sigma, scan_stats, settled_noise, ScanStats};
use super::FlangeSpec;
use crate::filter::{radius_outliers, statistical_outliers, voxel_thin, Crop};
use crate::geometry::{fit_circle_geometric, fit_plane, with_shift, Circle3, CircleFit};
use crate::seed::{derive_path, Stream};
use crate::spatial::Tree;
use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// The edge-location method.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", tag = "name")]
pub enum Method {
    /// flangecal's own: the lattice or the boundary method, as the scan's evidence supports
    /// ([`EdgeChoice`]).
    Improved,
    /// The published phases 1–3, for comparison and reproduction.
    Paper,
    /// The earlier published variant: the outer flange circle of this known radius (mm).
    Outer {
        /// Radius of the flange's outer circle (mm).
        radius_mm: f64,
    },
}

/// Which of flangecal's edge methods the improved method uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum EdgeChoice {
    /// By the scan's evidence: the lattice method where the scan shows a regular lattice seen
    /// from the viewpoint and something seen through the hole, the boundary method otherwise.
    Auto,
    /// Always the lattice method ([`super::edge::lattice`]).
    Lattice,
    /// Always the boundary method ([`super::edge::boundary`]).
    Boundary,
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

impl Clean {
    /// The paper's statistical outlier removal: k = 16, α = 2.
    pub const PAPER_SOR: Clean = Clean::Statistical { k: 16, alpha: 2.0 };
    /// Radius outlier removal: fewer than 4 neighbours within 0.5 mm.
    pub const RADIUS: Clean = Clean::Radius {
        radius_mm: 0.5,
        min_neighbours: 4,
    };
}

/// Everything that steers one TCP measurement.
#[derive(Debug, Clone)]
pub struct TcpSettings {
    /// Method.
    pub method: Method,
    /// The improved method's choice of edge method.
    pub edge: EdgeChoice,
    /// Whether the improved method refines the centre from a rounded or chamfered rim's
    /// roll-off where it is seen all round ([`super::edge::profile`]).
    pub rim_profile: bool,
    /// Nominal flange, when known.
    pub flange: Option<FlangeSpec>,
    /// The scanner's viewpoint in the cloud's frame (mm); `None`: the origin, as for a scanner
    /// export, which the scan's evidence then checks.
    pub viewpoint: Option<Point3<f64>>,
    /// Keep only this region.
    pub crop: Option<Crop>,
    /// Thin to one point per voxel of this size (mm).
    pub voxel_mm: Option<f64>,
    /// Outlier removal (default: none for the improved method, statistical k = 16, α = 2 for
    /// the paper's).
    pub clean: Option<Clean>,
    /// MSAC plane threshold (mm); `None`: 3.5 × the scan's noise σ.
    pub plane_threshold_mm: Option<f64>,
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

impl TcpSettings {
    /// The settings a session's positions are measured with: the default pipeline, the nominal
    /// flange `flange` names (an ISO 9409-1 designation or pitch circle; none: the manifest's),
    /// and `seed`.
    pub fn for_session(
        flange: Option<&str>,
        seed: u64,
    ) -> Result<TcpSettings, super::UnknownFlange> {
        Ok(TcpSettings {
            flange: flange.map(FlangeSpec::from_designation).transpose()?,
            seed,
            ..TcpSettings::default()
        })
    }
}

impl Default for TcpSettings {
    fn default() -> Self {
        TcpSettings {
            method: Method::Improved,
            edge: EdgeChoice::Auto,
            rim_profile: true,
            flange: None,
            viewpoint: None,
            crop: None,
            voxel_mm: None,
            clean: None,
            plane_threshold_mm: None,
            max_planes: 4,
            paper_samples: 1000,
            limits: QualityLimits::default(),
            seed: 0,
        }
    }
}

/// A plane's points are within this many noise σ of it (the MSAC threshold and the face band).
pub const BAND_SIGMAS: f64 = 3.5;

/// The nominal flange's bolt holes on the face (see [`super::pattern`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BoltHoles {
    /// Bolt holes in the pattern.
    pub expected: usize,
    /// Of them, those with face all round, where a hole can be told from a gap in the scan.
    pub judged: usize,
    /// Of the judged, those found empty where the pattern puts them.
    pub found: usize,
    /// Of the found, those whose centres were fitted to the face points around them.
    pub fitted: usize,
    /// The flange's x axis (scanner frame, unit, in the face plane) as the bolt holes place it:
    /// one of `expected` directions 360°/`expected` apart, which the pattern alone cannot tell.
    /// From the fitted holes' centres where any were fitted, else from the grid match.
    pub x_axis: Vector3<f64>,
    /// Standard error of the roll about the normal (deg), from the scatter of the fitted holes'
    /// angles; null with fewer than two fitted.
    pub roll_std_deg: Option<f64>,
}

/// A plane seen while looking for the face.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PlaneReport {
    /// Unit normal (scanner frame, towards the scanner).
    pub normal: Vector3<f64>,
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
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Timings {
    /// Crop, thinning, outlier removal.
    pub clean_s: f64,
    /// Scan statistics, plane extraction, face choice, coarse hole.
    pub face_s: f64,
    /// Evidence (with the face flatness, computed beside it), edge location and circle fit.
    pub edge_s: f64,
}

/// The edge method used and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EdgeUsed {
    /// The method.
    pub name: EdgeMethod,
    /// Why this one.
    pub reason: String,
}

/// The thresholds derived for this scan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Thresholds {
    /// MSAC plane threshold (mm).
    pub plane_mm: f64,
    /// Points within this distance of the face plane are face points (mm).
    pub face_band_mm: f64,
    /// Near the edge, points up to this height above the face plane are face points too (mm):
    /// the face band's, or where the edge's pixels are lifted above it (a lip), the lip's
    /// median height and the band above it.
    pub face_ceiling_mm: f64,
    /// The gate's limits.
    #[serde(flatten)]
    pub gate: AppliedLimits,
}

/// The viewpoint the rays were taken from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Viewpoint {
    /// Its position in the cloud's frame (mm).
    pub point: Point3<f64>,
    /// True when it was not given but assumed (the origin).
    pub assumed: bool,
}

/// The TCP of one flange scan.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TcpEstimate {
    /// The method used.
    pub method: Method,
    /// The edge method used and why.
    pub edge: EdgeUsed,
    /// TCP: centre of the centring-hole edge on the face plane (scanner frame, mm).
    pub center: Point3<f64>,
    /// Face normal (scanner frame, unit), towards the scanner.
    pub normal: Vector3<f64>,
    /// Edge radius (mm).
    #[serde(rename = "radius")]
    pub radius_mm: f64,
    /// Edge diameter (mm).
    #[serde(rename = "diameter")]
    pub diameter_mm: f64,
    /// Points in the input.
    pub points_in: usize,
    /// Inliers of the face plane.
    pub face_points: usize,
    /// Points on the edge (pair midpoints, boundary samples, or the paper's ring points).
    pub ring_points: usize,
    /// RMS of the circle fit (mm).
    #[serde(rename = "fit_rms")]
    pub fit_rms_mm: f64,
    /// Angular coverage of the edge (deg).
    pub coverage_deg: f64,
    /// Standard errors of the centre (mm), from the fit (the rim profile's where it is used).
    #[serde(rename = "center_std")]
    pub center_std_mm: Vector3<f64>,
    /// Standard error of the radius (mm).
    #[serde(rename = "radius_std")]
    pub radius_std_mm: f64,
    /// RMS of the face plane (mm).
    #[serde(rename = "plane_rms")]
    pub plane_rms_mm: f64,
    /// Departure of the face from its plane: RMS of a quadric fit's difference from it (mm).
    pub flatness_mm: f64,
    /// Point spacing on the face (mm; along its coarser direction).
    #[serde(rename = "spacing")]
    pub spacing_mm: f64,
    /// The scan's own spacing and noise.
    pub scan: ScanStats,
    /// The thresholds derived from them.
    pub thresholds: Thresholds,
    /// What the scan shows about how it was taken (the improved method only).
    pub evidence: Option<Evidence>,
    /// The rim-profile refinement (the improved method only, unless switched off).
    #[serde(default)]
    pub rim_profile: Option<RimProfileReport>,
    /// What the face's noise shows of a smoothed depth image and the near side of the edge of
    /// its smear (the improved method only, on unrounded coordinates from an uncontradicted
    /// viewpoint; where both show it, the smoothing's width is in the standard errors).
    #[serde(default)]
    pub smoothing: Option<Smoothing>,
    /// The viewpoint.
    pub viewpoint: Viewpoint,
    /// The planes seen.
    pub planes: Vec<PlaneReport>,
    /// The nominal flange's bolt holes on the face (with a known flange whose bolt holes the
    /// point spacing resolves).
    pub bolt_holes: Option<BoltHoles>,
    /// The gate.
    pub quality: Quality,
    /// Things a person should know (a contradicted viewpoint …).
    pub warnings: Vec<String>,
    /// Stage timings (left out of JSON unless asked for: they differ run to run).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timings: Option<Timings>,
    /// Debug data (not serialised): face inliers, edge points, fitted circle.
    #[serde(skip)]
    pub debug: TcpDebug,
}

/// Most points of the other planes kept in [`TcpDebug::others`] (a large background plane would
/// otherwise hold millions of points in every session position's result).
pub const MAX_OTHERS: usize = 100_000;

/// What `--save-debug` writes.
#[derive(Debug, Clone, Default)]
pub struct TcpDebug {
    /// Face inliers (scanner frame).
    pub face: Vec<Point3<f64>>,
    /// The inliers of the other planes found (scanner frame), every k-th of them so that at most
    /// [`MAX_OTHERS`] are kept: for pictures only.
    pub others: Vec<Point3<f64>>,
    /// Edge points (pair midpoints, boundary samples or ring points).
    pub ring: Vec<Point3<f64>>,
    /// The fitted circle.
    pub circle: Option<Circle3>,
}

/// The inliers of the planes of `sel` that are not the face, every k-th so that at most
/// [`MAX_OTHERS`] are returned.
fn other_planes(sel: &FaceSelection, pts: &[Point3<f64>]) -> Vec<Point3<f64>> {
    let others = || {
        sel.candidates
            .iter()
            .enumerate()
            .filter(|(k, _)| *k != sel.chosen)
            .flat_map(|(_, c)| c.inliers.iter().map(|&i| pts[i]))
    };
    let step = others().count().div_ceil(MAX_OTHERS).max(1);
    others().step_by(step).collect()
}

/// Applies the crop, voxel thinning and outlier removal of `settings` (the first, deterministic
/// stage of [`measure_tcp`]); [`measure_cleaned`] does the rest, so repeated measurements with
/// other seeds can share one cleaned cloud.
pub fn clean_points<'a>(
    points: &'a [Point3<f64>],
    settings: &TcpSettings,
) -> std::borrow::Cow<'a, [Point3<f64>]> {
    let filter = settings.clean.unwrap_or(match settings.method {
        Method::Paper => Clean::PAPER_SOR,
        Method::Improved | Method::Outer { .. } => Clean::None,
    });
    if settings.crop.is_none() && settings.voxel_mm.is_none() && filter == Clean::None {
        return std::borrow::Cow::Borrowed(points);
    }
    let mut pts: Vec<Point3<f64>> = match &settings.crop {
        Some(c) => points.iter().filter(|p| c.contains(p)).copied().collect(),
        None => points.to_vec(),
    };
    if let Some(v) = settings.voxel_mm {
        pts = voxel_thin(&pts, v).into_iter().map(|i| pts[i]).collect();
    }
    if filter == Clean::None || pts.is_empty() {
        return std::borrow::Cow::Owned(pts);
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
    std::borrow::Cow::Owned(
        pts.into_iter()
            .zip(keep)
            .filter(|(_, k)| *k)
            .map(|(p, _)| p)
            .collect(),
    )
}

fn plane_reports(sel: &FaceSelection) -> Vec<PlaneReport> {
    sel.candidates
        .iter()
        .map(|c| PlaneReport {
            normal: c.plane.normal,
            points: c.inliers.len(),
            rms_mm: c.rms_mm,
            view_angle_deg: c.view_angle_deg,
            hole_radius_mm: c.hole.as_ref().map(|(h, _)| h.radius_mm),
            verdict: c.verdict.clone(),
        })
        .collect()
}

/// What the face choice leaves a person to check: other planes with a hole of the chosen one's
/// size (within 20 %) and no flange to tell them apart by, or a known flange none of whose bolt
/// holes is on the chosen face.
fn face_warnings(sel: &FaceSelection, flange: Option<&FlangeSpec>) -> Vec<String> {
    let face = sel.face();
    let radius = face.hole.as_ref().map_or(0.0, |(h, _)| h.radius_mm);
    let alike = sel
        .candidates
        .iter()
        .enumerate()
        .filter(|(i, c)| {
            *i != sel.chosen
                && c.hole
                    .as_ref()
                    .is_some_and(|(h, _)| (h.radius_mm / radius - 1.0).abs() <= 0.2)
        })
        .count();
    let mut out = Vec::new();
    match (flange, face.bolts) {
        (None, _) if alike > 0 => out.push(format!(
            "{} planes have a hole of about {radius:.1} mm radius; the nearest to the scanner was taken as the flange face (with the nominal flange given, its bolt-hole pattern decides)",
            alike + 1
        )),
        (Some(f), Some(b)) if b.judged >= 2 && b.found == 0 => out.push(format!(
            "none of the {} bolt holes of {f} is on the chosen face ({} places judged): check that the face is the flange's and the designation is right",
            b.expected, b.judged
        )),
        _ => {}
    }
    out
}

/// Measures the TCP of one flange scan (points in the scanner frame, mm).
///
/// Errors are measurement failures with their reason (no plane, no hole, no edge, too few
/// points); a result whose quality gate failed is returned with `quality.ok == false`.
pub fn measure_tcp(
    points: &[Point3<f64>],
    settings: &TcpSettings,
) -> Result<TcpEstimate, TcpError> {
    settings.validate()?;
    let t0 = Instant::now();
    let pts = clean_points(points, settings);
    let clean_s = t0.elapsed().as_secs_f64();
    let mut estimate = measure_valid(&pts, points.len(), settings)?;
    if let Some(t) = &mut estimate.timings {
        t.clean_s = clean_s;
    }
    Ok(estimate)
}

/// The departure of `points` from their `frame`'s plane (mm): the RMS over the points of a
/// least-squares quadric z = a x² + b xy + c y² + d x + e y + f (plane coordinates about the
/// centroid) — zero for a flat face, the sag for a bent one, whatever the noise.
fn flatness(points: &[Point3<f64>], frame: &super::hole::PlaneFrame) -> f64 {
    if points.len() < 10 {
        return 0.0;
    }
    let q: Vec<(f64, f64, f64)> = points
        .iter()
        .map(|p| {
            let v = frame.to_2d(p);
            (v.x, v.y, frame.plane.signed_distance(p))
        })
        .collect();
    let n = q.len() as f64;
    let (mx, my) = q
        .iter()
        .fold((0.0, 0.0), |a, p| (a.0 + p.0 / n, a.1 + p.1 / n));
    let row = |x: f64, y: f64| {
        nalgebra::SVector::<f64, 6>::from_column_slice(&[x * x, x * y, y * y, x, y, 1.0])
    };
    // Scaled to the extent so the normal equations stay well conditioned.
    let scale = q
        .iter()
        .map(|p| (p.0 - mx).abs().max((p.1 - my).abs()))
        .fold(1e-9, f64::max);
    let mut ata = nalgebra::SMatrix::<f64, 6, 6>::zeros();
    let mut atb = nalgebra::SVector::<f64, 6>::zeros();
    for &(x, y, z) in &q {
        let r = row((x - mx) / scale, (y - my) / scale);
        // The upper triangle only (the lower one is its mirror, filled below).
        for i in 0..6 {
            for j in i..6 {
                ata[(i, j)] += r[i] * r[j];
            }
        }
        atb += r * z;
    }
    for i in 0..6 {
        for j in 0..i {
            ata[(i, j)] = ata[(j, i)];
        }
    }
    let Some(c) = ata.lu().solve(&atb) else {
        return 0.0;
    };
    // The quadric's departure from the best plane through the same points.
    let plane_part = |x: f64, y: f64| c[3] * x + c[4] * y + c[5];
    // In place of the points' coordinates (a second buffer of the face's size is not needed).
    let mut quad = q;
    for p in &mut quad {
        let (u, v) = ((p.0 - mx) / scale, (p.1 - my) / scale);
        *p = (u, v, row(u, v).dot(&c) - plane_part(u, v));
    }
    // Remove the plane that best fits the pure quadratic part (a tilt and offset are not sag).
    let mut a3 = nalgebra::Matrix3::<f64>::zeros();
    let mut b3 = nalgebra::Vector3::<f64>::zeros();
    for &(u, v, z) in &quad {
        let r = nalgebra::Vector3::new(u, v, 1.0);
        a3 += r * r.transpose();
        b3 += r * z;
    }
    let p = a3.lu().solve(&b3).unwrap_or_else(nalgebra::Vector3::zeros);
    (quad
        .iter()
        .map(|&(u, v, z)| (z - (p[0] * u + p[1] * v + p[2])).powi(2))
        .sum::<f64>()
        / n)
        .sqrt()
}

/// The located edge, whatever the method: its circle, fit figures and samples.
struct Located {
    /// The edge circle and its fit statistics.
    fit: CircleFit,
    samples: Vec<Point3<f64>>,
    /// The samples' lateral noise on a clean edge (mm), for the fit-RMS limit.
    lateral_noise_mm: f64,
    /// Samples the method takes on a whole, clean edge.
    expected_samples: usize,
    /// The sampling scale the gate judges the edge by (mm).
    spacing_mm: f64,
    /// The longest arc between neighbouring samples on a whole, clean edge (mm): the coverage
    /// bins are at least twice as wide, so a complete edge leaves none empty.
    sample_arc_mm: f64,
    used: EdgeUsed,
    /// The boundary method's finding that the near side lost its edge pixels to mixing.
    near_side_veil: Option<NearSideVeil>,
    /// The boundary method's count of points below the face band under the near half of the
    /// edge, per edge pixel ([`super::edge::veil::near_side_density`]).
    near_side_density: Option<f64>,
}

impl Located {
    /// The edge of a published method (`name`), which gives a circle but no uncertainty: its
    /// RMS and standard errors are the geometric fit's statistics at that circle (no iteration
    /// taken), comparable with flangecal's own.
    fn published(
        name: EdgeMethod,
        circle: Circle3,
        samples: Vec<Point3<f64>>,
        lateral_noise_mm: f64,
        expected_samples: usize,
        spacing_mm: f64,
    ) -> Located {
        let stats = fit_circle_geometric(&samples, Some(circle), None);
        let fit_rms_mm = (samples
            .iter()
            .map(|p| circle.distance(p).powi(2))
            .sum::<f64>()
            / samples.len().max(1) as f64)
            .sqrt();
        let (center_std_mm, radius_std_mm) = stats
            .map_or((Vector3::repeat(f64::NAN), f64::NAN), |s| {
                (s.center_std_mm, s.radius_std_mm)
            });
        Located {
            fit: CircleFit {
                circle,
                rms_mm: fit_rms_mm,
                center_std_mm,
                radius_std_mm,
                iterations: 0,
            },
            samples,
            lateral_noise_mm,
            expected_samples,
            spacing_mm,
            sample_arc_mm: spacing_mm,
            near_side_veil: None,
            near_side_density: None,
            used: EdgeUsed {
                name,
                reason: "asked for".into(),
            },
        }
    }
}

/// The lattice method's systematic error along the in-plane view direction, in units of the
/// face points' lateral noise σ tan θ. Where the hole wall is seen (the side away from the
/// scanner), its points from the face band's floor down to 2σ below the face are left unlabelled
/// (neither face nor behind), and the pairs' inside ends are moved out over that strip
/// ([`super::edge::lattice`]); what is left along the view is 0.07–0.13 σ tan θ at 40 µm noise
/// and tilts to 30° (it was 0.5 before the ends were moved: docs/TUNING.md).
const LATTICE_VIEW_BIAS: f64 = 0.15;

/// Where the face band holds a rim's roll-off ([`super::edge::band_roll_off`]) and the shift it
/// would give the lattice method's centre exceeds this share of that centre's standard error,
/// the boundary method measures the scan: an independent simulator's 0.34 mm rounds at 0.1 mm
/// noise were 31–71 µm off with the lattice method at 3–15 standard errors, honest with the
/// boundary method; below that share the shift is small beside the lattice's own scatter
/// (docs/TUNING.md).
const ROLL_OFF_SHIFT_SHARE: f64 = 0.5;

/// A veil of mixed pixels below the near side that counts by at least this share
/// ([`super::edge::veil::VeilShare`]) is more likely than not, and a warning says what it says;
/// below it, its term is in the standard errors without one.
const VEIL_WARNING_SHARE: f64 = 0.5;

/// Above this share of the lattice method's pairs on the side of the hole away from the scanner
/// spanning points off any surface on to a surface beyond
/// ([`super::edge::lattice::Edge::far_span_share`]), the wall there was not resolved and the
/// boundary method measures the scan: "most of them". Of 4,575 simulated scans 41 exceed it,
/// faces near facing a scanner that returned their wall at grazing incidence (centres 57 µm off
/// on average, 13 µm by the boundary method; docs/TUNING.md).
const FAR_SPAN_LIMIT: f64 = 0.5;

/// Above this share of the lattice method's pairs on the side of the hole nearer the scanner
/// spanning mixed pixels ([`super::edge::lattice::Edge::near_span_share`]), the boundary method
/// that [`FAR_SPAN_LIMIT`] sends a scan to has lost the jump's pixels there ("most of them"): a
/// ray-traced face within 3° of facing the scanner, every jump pixel mixed, 0.67–0.70 and
/// boundary centres 15–22 µm off at 2 µm standard errors; our simulator's 30 % mixed, 0.44–0.53.
const NEAR_MIXED_LIMIT: f64 = 0.5;

/// From this share of the lattice's pairs on the near side spanning mixed pixels up to
/// [`NEAR_MIXED_LIMIT`], the veil below that side counts in part ([`near_pairs_share`]). At
/// sparse spacings and large noise the share does not tell how many jump pixels are mixed: our
/// simulator's sharp rims with every one flying gave 0.42–0.99, with 30 % 0.15–0.57, and rims
/// rolled off without any 0–0.45 (sharp ones without: at most 0.05); a 31.5 mm flange at 0.33
/// mm with 72 µm noise and every jump pixel flying, at 0.42 and 0.49, was 135 and 168 µm off at
/// 4.5 and 5.6 standard errors (docs/TUNING.md, session 46).
const NEAR_MIXED_FROM: f64 = 0.25;

/// How far the veil below the near side counts by the lattice's own evidence, the share
/// `near_span_share` of its pairs there spanning mixed pixels: 1 above [`NEAR_MIXED_LIMIT`], 0
/// up to [`NEAR_MIXED_FROM`], in proportion between.
fn near_pairs_share(near_span_share: f64) -> f64 {
    rising_share(near_span_share, NEAR_MIXED_FROM, NEAR_MIXED_LIMIT)
}

/// The edge method the evidence supports, and why; `rounding` is the coordinates' rounding step
/// and the lattice step (mm) where the step hides a lattice ([`rounding_hides_lattice`]).
fn choose_edge(
    requested: EdgeChoice,
    ev: &Evidence,
    expected_inside: usize,
    rounding: Option<(f64, f64)>,
) -> EdgeUsed {
    let lattice = |reason: String| EdgeUsed {
        name: EdgeMethod::Lattice,
        reason,
    };
    let boundary = |reason: String| EdgeUsed {
        name: EdgeMethod::Boundary,
        reason,
    };
    match requested {
        EdgeChoice::Lattice => return lattice("asked for".into()),
        EdgeChoice::Boundary => return boundary("asked for".into()),
        EdgeChoice::Auto => {}
    }
    let misfit = |m: Option<f64>| m.map_or("-".into(), |m| format!("{m:.3}"));
    if let Some((step, spacing)) = rounding {
        return boundary(format!(
            "the coordinates are rounded to {step:.4} mm ({:.2} spacing): the rounding alone would blur a pixel lattice to a misfit of {:.2} spacing, so the lattice measured ({} along the rays, {} orthogonally) is the rounding's own pattern",
            step / spacing,
            rounding_misfit(step, spacing),
            misfit(ev.lattice_ray),
            misfit(ev.lattice_orthogonal)
        ));
    }
    if !ev.lattice {
        return boundary(format!(
            "no regular point lattice (second-difference misfit {} spacing along the rays, {} orthogonally)",
            misfit(ev.lattice_ray),
            misfit(ev.lattice_orthogonal)
        ));
    }
    if ev.viewpoint == ViewpointCheck::Contradicted {
        return boundary(format!(
            "the viewpoint does not fit the scan (lattice misfit {} spacing along its rays, {} orthogonally)",
            misfit(ev.lattice_ray),
            misfit(ev.lattice_orthogonal)
        ));
    }
    if ev.seen_through < expected_inside {
        return boundary(format!(
            "nothing seen through the hole ({} points behind the face inside it, {} expected of a full scan): a face-only export",
            ev.seen_through, expected_inside
        ));
    }
    lattice(format!(
        "a regular lattice (misfit {} spacing along the rays, {} orthogonally) seen from the viewpoint, {} points seen through the hole",
        misfit(ev.lattice_ray),
        misfit(ev.lattice_orthogonal),
        ev.seen_through
    ))
}

/// The plane extraction's and face choice's settings for a cloud of `points` points with the
/// figures `stats`: the MSAC threshold 3.5 σ (or `settings.plane_threshold_mm`), planes of at
/// least 1 % of the points (and 100), the viewpoint (the origin unless given).
pub fn face_settings(points: usize, stats: &ScanStats, settings: &TcpSettings) -> FaceSettings {
    FaceSettings {
        threshold_mm: settings
            .plane_threshold_mm
            .unwrap_or(BAND_SIGMAS * stats.noise_mm),
        noise_mm: stats.noise_mm,
        max_planes: settings.max_planes,
        min_plane_points: (points / 100).max(100),
        flange: settings.flange.clone(),
        viewpoint: settings.viewpoint.unwrap_or_else(Point3::origin),
        seed: settings.seed,
    }
}

/// The face's noise is taken as its own, and the planes extracted again, where it is more than
/// this many times the dominant plane's.
pub const FACE_NOISE_MISMATCH: f64 = 1.5;

/// The face's inliers' noise, as a multiple of the dominant plane's, from which the face's own
/// noise is measured (see [`noisier_face`]).
const SETTLE_FROM: f64 = 1.25;

/// The robust noise σ (mm) of `face`'s inliers about its plane (uncut where the plane
/// threshold held the face's scatter; see [`noisier_face`]).
fn inlier_noise(pts: &[Point3<f64>], face: &PlaneCandidate) -> f64 {
    let mut d: Vec<f64> = face
        .inliers
        .iter()
        .map(|&i| face.plane.signed_distance(&pts[i]))
        .collect();
    robust_sigma(&mut d)
}

/// The chosen face's own noise σ (mm) where it is more than [`FACE_NOISE_MISMATCH`] times
/// `scan_noise` (the dominant plane's, which set the thresholds), from its inliers' noise
/// `inliers` (mm): measured in a band about the face's plane that widens until the noise no
/// longer depends on it, over the points within the face's extent about its hole
/// ([`settled_noise`]). None where the two agree.
fn noisier_face(
    pts: &[Point3<f64>],
    face: &PlaneCandidate,
    inliers: f64,
    scan_noise: f64,
) -> Option<f64> {
    // The inliers lie within 3.5 σ of the dominant plane's noise: a face 1.5 times as noisy
    // shows about 1.46 σ of it there (a normal cut at ±2.3 of its own σ), a much noisier one
    // about 2.6 (the band nearly uniformly filled), and one that agrees about 1: only from
    // [`SETTLE_FROM`] on is the band widened.
    if inliers <= SETTLE_FROM * scan_noise {
        return None;
    }
    let (hole, frame) = face.hole.as_ref()?;
    let from_hole = |p: &Point3<f64>| (frame.to_2d(p) - hole.center).norm();
    let extent = face
        .inliers
        .iter()
        .map(|&i| from_hole(&pts[i]))
        .fold(0.0, f64::max);
    let distances: Vec<f64> = pts
        .iter()
        .filter(|p| from_hole(p) <= extent)
        .map(|p| face.plane.signed_distance(p))
        .collect();
    let noise = settled_noise(&distances, inliers, BAND_SIGMAS);
    (noise > FACE_NOISE_MISMATCH * scan_noise).then_some(noise)
}

/// [`measure_tcp`] after its cleaning stage: `pts` is the output of [`clean_points`] for these
/// settings, `points_in` the size of the cloud before it (reported as `points_in`).
pub fn measure_cleaned(
    pts: &[Point3<f64>],
    points_in: usize,
    settings: &TcpSettings,
) -> Result<TcpEstimate, TcpError> {
    settings.validate()?;
    measure_valid(pts, points_in, settings)
}

/// [`measure_cleaned`] with `settings` already validated.
fn measure_valid(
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
    let viewpoint = settings.viewpoint.unwrap_or_else(Point3::origin);
    let stats = scan_stats(pts, settings.seed)?;
    let nominal = settings.flange.as_ref().map(|f| f.centring_radius_mm());
    let first_settings = face_settings(pts.len(), &stats, settings);
    let first = select_face(pts, &first_settings)?;
    let first_noise = inlier_noise(pts, first.face());
    // Where the face scatters well beyond the dominant plane's noise (a quiet table behind a
    // noisier face), that noise's thresholds cut the face into slabs: the planes are extracted
    // again with the face's own.
    let (sel, face_settings, noisier_face, inliers_noise) =
        match noisier_face(pts, first.face(), first_noise, stats.noise_mm) {
            Some(noise) => {
                let again = face_settings(
                    pts.len(),
                    &ScanStats {
                        noise_mm: noise,
                        ..stats
                    },
                    settings,
                );
                match select_face(pts, &again) {
                    Ok(sel) => {
                        let inliers = inlier_noise(pts, sel.face());
                        (sel, again, Some((noise, true)), inliers)
                    }
                    Err(_) => (first, first_settings, Some((noise, false)), first_noise),
                }
            }
            None => (first, first_settings, None, first_noise),
        };
    let plane_threshold = face_settings.threshold_mm;
    let face = sel.face();
    let (hole, frame0) = face.hole.expect("the chosen face has a hole");
    // The face's own noise, and its plane refitted to the points within the band of it.
    let face_pts: Vec<Point3<f64>> = face.inliers.iter().map(|&i| pts[i]).collect();
    let face_noise = inliers_noise.max(0.01 * face.spacing_mm);
    let band = BAND_SIGMAS * face_noise;
    let mut tight: Vec<Point3<f64>> = Vec::with_capacity(face_pts.len());
    tight.extend(
        face_pts
            .iter()
            .filter(|p| face.plane.signed_distance(p).abs() <= band),
    );
    let refit = fit_plane(&tight).ok_or(TcpError::Degenerate(Degeneracy::FaceCollinear))?;
    let plane = refit.plane.facing(&viewpoint);
    let frame = super::hole::PlaneFrame::new(plane, &frame0.to_3d(&hole.center), &viewpoint);
    let coarse_center = frame.to_2d(&frame0.to_3d(&hole.center));
    let t2 = Instant::now();
    let mut warnings = Vec::new();
    if let Some((noise, again)) = noisier_face {
        warnings.push(format!(
            "the face scatters by {noise:.4} mm about its plane, more than {FACE_NOISE_MISMATCH} × the {:.4} mm of the dominant plane ({} points) that set the plane thresholds: {}",
            stats.noise_mm,
            stats.plane_points,
            if again {
                format!("the planes were extracted again with a threshold of {plane_threshold:.4} mm from the face's own noise")
            } else {
                "extracted again with the face's own noise, no face was found, so the first extraction's face is measured: it may be a slab of the face".to_string()
            }
        ));
    }
    // The coordinates' rounding step where it alone would blur a pixel lattice of the face's
    // step past the lattice limit.
    let hiding_rounding = stats
        .quantisation_mm
        .filter(|&q| rounding_hides_lattice(q, face.lattice_step_mm));
    if let Some(q) = hiding_rounding {
        warnings.push(format!(
            "the file's coordinates are rounded to {q:.4} mm ({:.2} of the point spacing): every point is off by up to {:.4} mm per axis; an export with more decimals (or a finer LAS scale) keeps the scanner's own resolution",
            q / face.lattice_step_mm,
            q / 2.0
        ));
    }
    // The face's flatness and the edge's evidence, each on its own core.
    let (flatness_mm, evidence) = rayon::join(
        || flatness(&tight, &frame),
        || {
            (settings.method == Method::Improved).then(|| {
                gather(
                    pts,
                    &frame,
                    &viewpoint,
                    band,
                    face.lattice_step_mm,
                    (coarse_center, hole.radius_mm),
                )
            })
        },
    );
    if let Some(ev) = &evidence {
        if ev.viewpoint == ViewpointCheck::Contradicted {
            warnings.push(format!(
                "the scan does not look as if seen from {} ({:.1}, {:.1}, {:.1}) mm: along its rays the point lattice is blurrier ({} spacing) than orthogonally ({}); the viewpoint-free boundary method is used{}",
                if settings.viewpoint.is_some() { "the given viewpoint" } else { "the origin of its frame" },
                viewpoint.x,
                viewpoint.y,
                viewpoint.z,
                ev.lattice_ray.map_or("-".into(), |m| format!("{m:.3}")),
                ev.lattice_orthogonal.map_or("-".into(), |m| format!("{m:.3}")),
                if settings.viewpoint.is_some() { "" } else { "; pass the scanner's position in the cloud's frame with --viewpoint if it is known" }
            ));
        }
    }
    // The view angle: from the viewpoint, unless the scan contradicts it; then from the
    // orthogonal smear of the lattice (√6 × σ tan θ, in spacings), where there is a lattice.
    let to_view = (viewpoint - frame.to_3d(&coarse_center)).normalize();
    let view_cos = plane.normal.dot(&to_view).abs().min(1.0);
    let tan_view = match evidence {
        Some(ev) if ev.viewpoint == ViewpointCheck::Contradicted => ev
            .lattice_orthogonal
            .map(|m| m * face.lattice_step_mm / (6f64.sqrt() * face_noise))
            .unwrap_or(view_cos.acos().tan()),
        _ => view_cos.acos().tan(),
    };
    let view_angle_deg = tan_view.atan().to_degrees();
    // The lattice's coarser step on the face (the finer one stretched by the view angle), and
    // the sampling spacing for everything that is not the lattice method's.
    let spacing = face.lattice_step_mm * (1.0 + tan_view * tan_view).sqrt().min(1.0 / 0.3);
    let circumference_spacings = (std::f64::consts::TAU * hole.radius_mm / spacing).ceil() as usize;
    // The face's pixels at the edge lifted above the band (a scanner's edge artefact): both
    // edge methods take them as face points.
    let lip = (settings.method == Method::Improved)
        .then(|| {
            edge_lip(
                pts,
                &frame,
                (coarse_center, hole.radius_mm),
                (band, face_noise, face.spacing_mm),
            )
        })
        .flatten();
    let face_ceiling = lip.map_or(band, |l| l.ceiling_mm);
    if let Some(l) = lip {
        warnings.push(format!(
            "the face's pixels at the hole's edge lie lifted above the face band ({} points within two spacings of the edge, {:.0} expected there from the face's own rate beyond it; a median {:.4} mm above the face): an edge artefact of the scanner; up to {:.4} mm above the face they count as face points at the edge",
            l.points, l.expected, l.height_mm, l.ceiling_mm
        ));
    }
    // The boundary method on this scan, with the evidence gathered.
    let boundary = |used: EdgeUsed, ev: &Evidence| -> Result<Located, TcpError> {
        let setup = BoundarySetup {
            frame,
            face_band_mm: band,
            face_ceiling_mm: face_ceiling,
            spacing_mm: face.spacing_mm,
            coarse: (coarse_center, hole.radius_mm),
            // Orthogonal projection moves each face point by its depth noise × tan θ.
            lateral_noise_mm: face_noise * tan_view,
            noise_mm: face_noise,
            viewpoint: (ev.viewpoint != ViewpointCheck::Contradicted).then_some(viewpoint),
            // Rounded coordinates hide a lattice but keep the pixels as they are.
            pixels_kept: ev.lattice || hiding_rounding.is_some(),
        };
        let edge = locate_boundary(pts, &setup)?;
        Ok(Located {
            fit: edge.fit,
            samples: edge.samples,
            lateral_noise_mm: setup.lateral_noise_mm,
            expected_samples: edge.bins,
            spacing_mm: face.spacing_mm,
            // One sample per bin (each partition's bins are whole).
            sample_arc_mm: std::f64::consts::TAU * edge.fit.circle.radius_mm / edge.bins as f64,
            used,
            near_side_veil: edge.near_side_veil,
            near_side_density: edge.near_side_density,
        })
    };
    // The boundary method's edge measured alongside the lattice method's, to check it by.
    let mut alongside: Option<Located> = None;
    let mut located = match settings.method {
        Method::Improved => {
            let ev = evidence.expect("gathered for the improved method");
            // A full scan sees about one lattice node per spacing² of the opening beyond four
            // spacings inside the edge; a tenth of that ring is plenty of evidence.
            let inner = (hole.radius_mm - 4.0 * spacing).max(0.0);
            let expected_inside = ((0.1 * std::f64::consts::PI * inner * inner)
                / (spacing * face.spacing_mm))
                .ceil()
                .max(30.0) as usize;
            let rounding = hiding_rounding.map(|q| (q, face.lattice_step_mm));
            let used = choose_edge(settings.edge, &ev, expected_inside, rounding);
            let boundary = |used: EdgeUsed| boundary(used, &ev);
            if used.name == EdgeMethod::Lattice {
                let setup = EdgeSetup {
                    frame,
                    viewpoint,
                    face_band_mm: band,
                    face_ceiling_mm: face_ceiling,
                    spacing_mm: spacing,
                    face_spacing_mm: face.lattice_step_mm,
                    coarse: (coarse_center, hole.radius_mm),
                };
                // Chosen by the evidence, the lattice method is checked against the boundary
                // method, measured alongside it (on the second core where the first waits).
                let (lattice_edge, mut other) = rayon::join(
                    || locate_edge(pts, &setup),
                    || {
                        (settings.edge == EdgeChoice::Auto).then(|| {
                            boundary(EdgeUsed {
                                name: EdgeMethod::Boundary,
                                reason: String::new(),
                            })
                        })
                    },
                );
                // Where the lattice method, chosen by the evidence, cannot be trusted: a
                // warning naming `what` was wrong, and the boundary method with the reason.
                let mut fall_back = |what: String, why: String| {
                    warnings.push(format!("{what}; the boundary method was used instead"));
                    let used = EdgeUsed {
                        name: EdgeMethod::Boundary,
                        reason: format!("{}, but {why}", used.reason),
                    };
                    match other.take() {
                        Some(measured) => measured.map(|b| Located { used, ..b }),
                        None => boundary(used),
                    }
                };
                match lattice_edge {
                    // Chosen by the evidence, the lattice method may not have resolved the
                    // wall on the side away from the scanner (seen at grazing incidence, its
                    // rows too far apart): the boundary method takes the wall's points where
                    // they are. Asked for, the lattice's answer stands.
                    Ok(edge)
                        if settings.edge == EdgeChoice::Auto
                            && edge.far_span_share.is_some_and(|f| f > FAR_SPAN_LIMIT) =>
                    {
                        let share = 100.0 * edge.far_span_share.unwrap_or(0.0);
                        let mut located = fall_back(
                            format!(
                                "the lattice method did not resolve the hole wall on the side away from the scanner ({share:.0} % of the pairs there span points off any surface)"
                            ),
                            format!(
                                "on the side of the hole away from the scanner, where the face runs into the wall without a depth jump, {share:.0} % of the lattice method's pairs span points off any surface: the wall seen at grazing incidence, its rows further apart than the surface test reaches"
                            ),
                        )?;
                        // Where most of the pixels at the depth jump on the near side are mixed
                        // too, the boundary method's face band loses them and its edge lies
                        // out there: neither answer can be trusted over the other, and their
                        // difference goes into the standard errors.
                        if let Some(near) = edge.near_span_share.filter(|&n| n > NEAR_MIXED_LIMIT) {
                            let apart = edge.fit.circle.center - located.fit.circle.center;
                            located.fit.center_std_mm =
                                with_shift(located.fit.center_std_mm, &apart);
                            located.used.reason.push_str(&format!(
                                "; {:.0} % of the pairs on the side nearer the scanner span mixed pixels, which the boundary method loses: the two methods' centres, {:.4} mm apart, are in the standard errors",
                                100.0 * near,
                                apart.norm()
                            ));
                        }
                        located
                    }
                    Ok(edge) => {
                        alongside = other.take().and_then(Result::ok);
                        // Where taking the face nodes over a noisy wall as the wall's moves the
                        // centre by a material part of its standard error, a warning says so.
                        if let Some((nodes, shift)) = edge.wall_tops {
                            warnings.push(format!(
                                "{nodes} face points next to the edge lie over the hole wall (their rays meet the plane of the wall's points round them below the face: a wall seen at grazing incidence, whose noise reaches the face band); taken as the wall's they move the centre {shift:.4} mm, which is in its standard errors"
                            ));
                        }
                        // Where most of the pairs on the side nearer the scanner span mixed
                        // pixels, the veil below that side's edge says whether its midpoints
                        // lie out ([`super::edge::veil`]), in the standard errors along the view;
                        // where fewer do, it counts in part ([`near_pairs_share`]).
                        let mut fit = edge.fit;
                        let pairs = edge.near_span_share.map_or(0.0, near_pairs_share);
                        let veil = (pairs > 0.0)
                            .then(|| {
                                near_side_veil_of_midpoints(
                                    pts,
                                    &frame,
                                    (&fit.circle, &edge.midpoints),
                                    (
                                        coarse_center,
                                        hole.radius_mm,
                                        gather_reach_mm(face.spacing_mm),
                                    ),
                                    (face.spacing_mm, band),
                                    &viewpoint,
                                )
                            })
                            .flatten()
                            .map(|v| NearSideVeil {
                                share: VeilShare { pairs, ..v.share },
                                ..v
                            });
                        if let Some(v) = veil.as_ref().filter(|v| v.plain()) {
                            fit.center_std_mm =
                                frame.with_view_term(fit.center_std_mm, v.centre_shift_mm());
                        }
                        Located {
                            fit,
                            samples: edge.midpoints,
                            lateral_noise_mm: 0.0,
                            expected_samples: circumference_spacings,
                            spacing_mm: spacing,
                            sample_arc_mm: spacing,
                            used,
                            near_side_veil: veil,
                            near_side_density: None,
                        }
                    }
                    // Chosen by the evidence, the lattice method may still find too few
                    // samples of the edge (a merged cloud whose second camera's points sit
                    // between the first's lattice nodes): the boundary method needs no
                    // lattice. Asked for, its error stands.
                    Err(e @ TcpError::TooFewEdgeSamples { .. })
                        if settings.edge == EdgeChoice::Auto =>
                    {
                        fall_back(
                            format!("the lattice method failed ({e})"),
                            format!("the lattice method found too few samples of the edge ({e})"),
                        )?
                    }
                    Err(e) => return Err(e),
                }
            } else {
                boundary(used)?
            }
        }
        Method::Paper => {
            let tree = Tree::new(&face_pts.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>());
            let (idx, _, _) = paper_ring(&face_pts, &tree, settings.paper_samples)?;
            let ring: Vec<Point3<f64>> = idx.iter().map(|&i| face_pts[i]).collect();
            let c = paper_circle(&ring)?;
            Located::published(
                EdgeMethod::Paper,
                c,
                ring,
                face_noise * tan_view,
                circumference_spacings,
                spacing,
            )
        }
        Method::Outer { radius_mm } => {
            let (c, rim) =
                outer_circle(&face_pts, &frame, face.spacing_mm, radius_mm, settings.seed)?;
            Located::published(
                EdgeMethod::Outer,
                c,
                rim,
                face_noise * tan_view,
                circumference_spacings,
                spacing,
            )
        }
    };
    // The rim profile about a located edge, judged for the improved method where it is applied
    // or where the lattice method, chosen by the evidence, may hand over below (that choice
    // does not depend on whether the profile is applied).
    let profile_of = |located: &Located| match settings.method {
        Method::Improved
            if settings.rim_profile
                || (settings.edge == EdgeChoice::Auto
                    && located.used.name == EdgeMethod::Lattice) =>
        {
            let circle = located.fit.circle;
            let setup = ProfileSetup {
                frame,
                edge: (frame.to_2d(&circle.center), circle.radius_mm),
                face_band_mm: band,
                noise_mm: face_noise,
                spacing_mm: face.spacing_mm,
                viewpoint: evidence
                    .as_ref()
                    .is_none_or(|ev| ev.viewpoint != ViewpointCheck::Contradicted)
                    .then_some(viewpoint),
            };
            let fit = fit_rim_profile(pts, &setup);
            let axis = fit.as_ref().map(|f| frame.to_3d(&f.center));
            let (report, refined) =
                judge_rim_profile(fit, &setup, located.fit.center_std_mm.norm());
            (Some(report), refined, axis)
        }
        _ => (None, None, None),
    };
    let (mut rim_profile, mut refined, mut profile_axis) = profile_of(&located);
    // Chosen by the evidence, the lattice method takes the face points where their rays cross
    // the plane; where the band holds a rim's roll-off that the rim profile does not measure,
    // that moves its circle towards the scanner, and the boundary method measures instead.
    // Asked for, the lattice's answer stands.
    let roll_off = evidence
        .filter(|_| {
            settings.edge == EdgeChoice::Auto
                && located.used.name == EdgeMethod::Lattice
                && refined.is_none()
        })
        .and_then(|ev| {
            let c = frame.to_2d(&located.fit.circle.center);
            band_roll_off(
                pts,
                &frame,
                (c, located.fit.circle.radius_mm),
                (band, face_noise, face.spacing_mm),
                &viewpoint,
            )
            .filter(|b| b.centre_shift_mm > ROLL_OFF_SHIFT_SHARE * located.fit.center_std_mm.norm())
            .map(|b| (b, ev))
        });
    if let Some((b, ev)) = roll_off {
        let why = format!(
            "the face band's points whose rays cross the plane within a spacing outside the edge lie a median {:.4} mm below the face ({} points): the band holds a rim's roll-off, whose points the lattice method takes where their rays cross the plane, which would move its centre about {:.4} mm towards the scanner",
            b.depth_mm, b.points, b.centre_shift_mm
        );
        warnings.push(format!("{why}; the boundary method was used instead"));
        let used = EdgeUsed {
            name: EdgeMethod::Boundary,
            reason: format!("{}, but {why}", located.used.reason),
        };
        // Measured alongside the lattice method where it measured at all.
        located = match alongside.take() {
            Some(other) => Located { used, ..other },
            None => boundary(used, &ev)?,
        };
        (rim_profile, refined, profile_axis) = profile_of(&located);
    }
    if !settings.rim_profile {
        (rim_profile, refined, profile_axis) = (None, None, None);
    }
    if let Some(v) = located
        .near_side_veil
        .as_ref()
        .filter(|v| v.share.total() >= VEIL_WARNING_SHARE)
    {
        let samples = match located.used.name {
            EdgeMethod::Lattice => "pair midpoints",
            _ => "boundary samples",
        };
        let lie = match v.kind {
            VeilKind::Straddling => format!(
                "meet the face plane a median {:.3} mm inside that side's {samples}",
                v.excess_mm
            ),
            VeilKind::Inside => format!(
                "meet the face plane in a strip {:.3} mm wide inside that side's {samples} and not among them, as if the face pixels of that strip were all mixed; its inner end lies {:.3} mm inside them",
                v.width_mm, v.excess_mm
            ),
        };
        let follow = if v.share.depth < 1.0 {
            "their depths following their radii in part, as mixed pixels over a rim's roll-off would"
        } else {
            "their depths not following their radii as a rim's roll-off would"
        };
        let mut short = Vec::new();
        if v.share.count < 1.0 {
            short.push("fewer than a plain veil's density, by less than their count's scatter");
        }
        if v.share.excess < 1.0 {
            short.push(
                "that side's samples less far beyond them than where every edge pixel is lost",
            );
        }
        if v.share.pairs < 1.0 {
            short.push("fewer than most of the lattice's pairs on that side spanning mixed pixels");
        }
        let counted = if v.share.total() < 1.0 {
            format!(
                ", counted at {:.0} %: {}",
                100.0 * v.share.total(),
                if short.is_empty() {
                    "a veil over a roll-off".to_string()
                } else {
                    short.join("; ")
                }
            )
        } else {
            String::new()
        };
        warnings.push(format!(
            "the edge pixels on the side of the hole nearer the scanner look mixed with what lies beyond (an interpolated depth map): followed up their rays, the {} points just below the face there ({follow}: rank correlation {:+.2}) {lie}, so that side may lie out by as much and the centre {:.3} mm towards the scanner (in the standard errors{counted})",
            v.points,
            v.depth_rank_correlation,
            v.centre_shift_mm()
        ));
    }
    let circle = located.fit.circle;
    // Where the rim profile was fitted but its axis disagrees with the edge circle's centre past
    // the agreement limit, either may be the one that is off: a roll-off that is not a surface
    // of revolution about the hole, or an edge moved by what lies on the roll-off (our
    // simulator's 0.67 mm rounds with the edge pixels lifted 0.1 mm, within the face band: the
    // edge 64–70 µm off at 10 µm standard errors, the profile's axis 53–59 µm from it,
    // docs/TUNING.md). Their difference goes into the standard errors.
    let disagreement = profile_axis
        .filter(|_| rim_profile.as_ref().is_some_and(|r| !r.used))
        .map(|axis| axis - circle.center);
    if let Some(drift) = refined.as_ref().and_then(|r| r.axis_drift_mm) {
        warnings.push(format!(
            "the rim's roll-off does not keep one axis down its depth: the axes of its upper and lower halves lie more than {} of their combined standard errors apart (as where a scanner lifts the pixels next to a depth jump towards itself); the farther lies {:.4} mm from the whole roll-off's axis, which is in the standard errors",
            AXIS_DRIFT_SIGMAS,
            drift.norm()
        ));
    }
    if let Some(report) = rim_profile
        .as_ref()
        .filter(|r| !r.used && r.depth_mm.is_some())
    {
        warnings.push(format!(
            "the rim profile's axis was not used: {}; the two centres' difference is in the standard errors",
            report.reason
        ));
    }
    let t3 = Instant::now();
    let bolt_holes = face.bolts.zip(settings.flange.as_ref()).map(|(b, spec)| {
        // The coarse roll of the pattern (a grid match), refined from the holes' own centres
        // fitted to the face points about each, all in the face candidate's plane coordinates.
        let refined = (b.found > 0)
            .then(|| {
                super::pattern::refine_roll(
                    tight.iter().map(|p| frame0.to_2d(p)),
                    &frame0.to_2d(&circle.center),
                    spec,
                    b.roll_deg,
                    face.spacing_mm,
                )
            })
            .flatten();
        let roll = refined.map_or(b.roll_deg, |r| r.roll_deg).to_radians();
        let x = frame0.e1 * roll.cos() + frame0.e2 * roll.sin();
        BoltHoles {
            expected: b.expected,
            judged: b.judged,
            found: b.found,
            fitted: refined.map_or(0, |r| r.holes),
            x_axis: (x - plane.normal * x.dot(&plane.normal)).normalize(),
            roll_std_deg: refined.and_then(|r| r.roll_std_deg),
        }
    });
    warnings.extend(face_warnings(&sel, settings.flange.as_ref()));
    let normal = if circle.normal.dot(&plane.normal) >= 0.0 {
        circle.normal
    } else {
        -circle.normal
    };
    // Bins of four point spacings of arc (the edge samples cluster with the lattice's moiré,
    // and narrower bins leave empty ones on complete edges), at least twice the arc between
    // the method's samples, and at least 5°.
    let coverage_bin_deg = ((4.0 * located.spacing_mm).max(2.0 * located.sample_arc_mm)
        / circle.radius_mm)
        .to_degrees()
        .max(5.0);
    let coverage = coverage_deg(&located.samples, &circle, coverage_bin_deg);
    let (quality, gate) = settings.limits.judge(&Figures {
        // The outer circle is compared with the one it was searched for, concentric with the
        // hole; every other method's circle is the hole's.
        coarse_radius_mm: match settings.method {
            Method::Outer { radius_mm } => radius_mm,
            _ => hole.radius_mm,
        },
        coarse_shift_mm: (frame.to_2d(&circle.center) - coarse_center).norm(),
        // Where the rim profile's axis is the TCP, its roll-off's points measure it (seen all
        // round in every depth slice, as for the coverage below), whatever share of the edge
        // the edge method's samples kept: a rounded rim's lattice pairs are few where the
        // roll-off takes the band's edge away.
        ring_points: refined.as_ref().map_or(located.samples.len(), |r| {
            located.samples.len().max(r.points)
        }),
        expected_ring_points: located.expected_samples,
        // Where the rim profile's axis is the TCP, its roll-off is seen in at least 34 of 36
        // sectors of every depth slice fitted: no occluder hides more than that from the
        // estimate, whatever the edge method's samples missed.
        coverage_deg: match refined {
            Some(_) => coverage.max(360.0 * PROFILE_MIN_SECTORS as f64 / PROFILE_SECTORS as f64),
            None => coverage,
        },
        coverage_bin_deg,
        fit_rms_mm: located.fit.rms_mm,
        // Where the rim rolls off, the depth noise also moves the point where the face ends,
        // by the profile's slope there.
        lateral_noise_mm: refined.as_ref().map_or(located.lateral_noise_mm, |r| {
            located.lateral_noise_mm.hypot(face_noise * r.top_slope)
        }),
        spacing_mm: located.spacing_mm,
        noise_mm: face_noise,
        flatness_mm,
        view_angle_deg,
        radius_mm: circle.radius_mm,
        nominal_radius_mm: match settings.method {
            Method::Outer { radius_mm } => Some(radius_mm),
            _ => nominal,
        },
    });
    // Each edge method's standard errors with its systematic error along the in-plane view
    // direction added in quadrature (the fits' own statistics leave it out): the boundary
    // method's and the rim profile's is about the points' lateral noise σ tan θ (what their
    // centres are measured to be off by along that direction: README, docs/TUNING.md); the
    // lattice method's [`LATTICE_VIEW_BIAS`] of it.
    let center_std_mm = match &refined {
        // The roll-off's points are orthogonal projections, as the boundary method's face
        // points are: their lateral noise σ tan θ lies along the view, and the axis was measured
        // 0.8–2 σ tan θ towards the scanner at 15–30 µm noise, tilts to 30° and 0–90 % mixed
        // pixels, none without noise (docs/TUNING.md).
        // The near side's veil of mixed pixels, where one was found, says that side may lie out
        // whichever estimator takes the edge: its term stays.
        // How far the depth selection's correction would move the axis is in them too: its
        // noise model is the scanner's, not known.
        Some(r) => frame.with_view_term(
            [r.axis_drift_mm, r.depth_selection_mm]
                .iter()
                .flatten()
                .fold(plane_std(&frame, &r.center_cov), |std, d| {
                    with_shift(std, &(frame.e1 * d.x + frame.e2 * d.y))
                }),
            (face_noise * tan_view).hypot(
                located
                    .near_side_veil
                    .as_ref()
                    .filter(|v| v.plain())
                    .map_or(0.0, NearSideVeil::centre_shift_mm),
            ),
        ),
        None if located.used.name == EdgeMethod::Boundary => {
            frame.with_view_term(located.fit.center_std_mm, located.lateral_noise_mm)
        }
        None if located.used.name == EdgeMethod::Lattice => frame.with_view_term(
            located.fit.center_std_mm,
            LATTICE_VIEW_BIAS * face_noise * tan_view,
        ),
        None => located.fit.center_std_mm,
    };
    let center_std_mm = disagreement.map_or(center_std_mm, |d| with_shift(center_std_mm, &d));
    // Where the scanner smooths its depth image and the near side shows the smear all along it,
    // the edge may lie out there by about the smoothing's width, whichever estimator took it.
    // Rounded coordinates correlate neighbours' heights too, and move their crossings: there
    // the correlation says nothing of a smoothing (our simulator's rounded exports read −4.2 to
    // +0.94 against at most +0.18 unrounded: docs/TUNING.md); nor along the rays of a viewpoint
    // the scan contradicts.
    let viewpoint_holds = settings.method == Method::Improved
        && evidence
            .as_ref()
            .is_none_or(|ev| ev.viewpoint != ViewpointCheck::Contradicted);
    let read = viewpoint_holds && stats.quantisation_mm.is_none();
    let smoothing = read
        .then(|| {
            edge_smoothing(
                pts,
                &frame,
                (frame.to_2d(&circle.center), circle.radius_mm),
                (band, face.spacing_mm),
                &viewpoint,
                derive_path(settings.seed, &[Stream::Smoothing as u64]),
            )
        })
        .flatten();
    let smear = smoothing
        .filter(|s| s.in_std)
        .and_then(|s| s.smoothing_mm.map(|w| (w, s)));
    let center_std_mm = smear.map_or(center_std_mm, |(w, _)| {
        frame.with_view_term(center_std_mm, w)
    });
    if let Some((w, s)) = smear {
        warnings.push(format!(
            "the scanner smooths its depth image (neighbouring face points share their noise: correlation {:.2}, as a smoothing over {w:.4} mm) and the side of the hole nearer the scanner shows the smeared depth jump in {:.0} % of its arc: the edge there may lie out by about that width, which is in the standard errors along the view",
            s.noise_correlation,
            100.0 * s.near_cover
        ));
    }
    // With the nominal flange known, the hole's wall on the side away from the scanner, an arc
    // of the bore's radius, says where the axis lies along the view whatever the edge pixels
    // did ([`super::edge::far_wall`]). Where it disagrees with the centre, their difference is
    // in the standard errors along the view, since either may be the one that is off; and
    // where the wall was plain as a whole, the centre takes its axis along the view (on the
    // simulated scans where such a wall disagreed it was the nearer in 14 of 15; where only its
    // lower half was plain, in 2 of 5: docs/TUNING.md).
    let center = refined
        .as_ref()
        .map_or(circle.center, |r| frame.to_3d(&r.center));
    let far_wall = settings
        .flange
        .as_ref()
        .filter(|_| viewpoint_holds)
        .and_then(|spec| {
            far_wall(
                pts,
                &WallSetup {
                    frame,
                    centre: frame.to_2d(&center),
                    bore: (spec.centring_radius_mm(), spec.centring_tolerance_mm()),
                    face_band_mm: band,
                    noise_mm: face_noise,
                    spacing_mm: face.spacing_mm,
                    lateral_noise_mm: face_noise * tan_view,
                },
            )
        })
        .filter(|w| w.disagrees(frame.view_std(&center_std_mm)));
    let center = far_wall
        .filter(|w| w.part == WallPart::Whole)
        .map_or(center, |w| center + frame.e1 * w.offset_mm);
    let center_std_mm = far_wall.map_or(center_std_mm, |w| {
        frame.with_view_term(center_std_mm, w.offset_mm)
    });
    if let Some(w) = far_wall {
        let (fitted, verdict) = match w.part {
            WallPart::Whole => (
                "",
                "the centre along the view is the wall's axis, and the difference is in the standard errors there",
            ),
            WallPart::LowerHalf => (
                ", its lower half in depth (the whole was not plain)",
                "the difference is in the standard errors along the view",
            ),
        };
        warnings.push(format!(
            "the hole's wall on the side away from the scanner ({} points within the first millimetre below the face band{fitted}, scattered {:.4} mm about it), fitted as an arc of the nominal bore's radius (the middle of its H7 zone), puts the hole's axis {:+.4} mm from the centre along the view (± {:.4} mm), more than {} combined standard errors: the edge pixels on the side nearer the scanner may be mixed or lost (a footprint over the edge averaged, an interpolated depth map), or the bore off its nominal: {verdict}",
            w.points, w.scatter_mm, w.offset_mm, w.std_mm, FAR_WALL_AGREEMENT_SIGMAS
        ));
    }
    // With the nominal flange known, a boundary edge beyond the bore whose near side shows
    // nothing below the face band (no roll-off, no veil) lost edge pixels there
    // ([`super::edge::beyond_bore`]): what that would do to the centre goes into the standard
    // errors along the view. Not where the rim profile measured the centre, where a plain veil
    // already took that side (one that counts only in part leaves the rest of the doubt to
    // this), or where the far wall said where the axis lies; and only where
    // the cloud holds points below the band somewhere (the walls of the holes, the outer rim):
    // an export cut at the face band shows nothing below the near side whatever the rim.
    let beyond = settings
        .flange
        .as_ref()
        .filter(|_| {
            refined.is_none()
                && located.near_side_veil.is_none_or(|v| !v.plain())
                && far_wall.is_none()
        })
        .zip(located.near_side_density)
        .and_then(|(spec, density)| {
            beyond_bore(
                (circle.radius_mm, located.fit.radius_std_mm),
                (spec.centring_radius_mm(), spec.centring_tolerance_mm()),
                (density, located.spacing_mm),
            )
        })
        .filter(|_| holds_below_band(pts, &frame.plane, band));
    let center_std_mm = beyond.map_or(center_std_mm, |b| {
        frame.with_view_term(center_std_mm, b.centre_shift_mm())
    });
    // A veil that counts only in part, last ([`NearSideVeil::plain`]).
    let center_std_mm = located
        .near_side_veil
        .as_ref()
        .filter(|v| !v.plain())
        .map_or(center_std_mm, |v| {
            frame.with_view_term(center_std_mm, v.centre_shift_mm())
        });
    // Chosen by the evidence, the lattice method measured the edge where the face points' rays
    // cross the plane, between pairs of lattice nodes; the boundary method measures the same
    // edge from the same face points as the face's innermost points. Where their centres lie
    // further apart than their combined standard errors, one of the two models does not hold
    // there, and which cannot be told: their difference goes into the standard errors (where
    // the rim profile gives the centre, the edge only seeds it).
    let cross_check = alongside
        .filter(|_| located.used.name == EdgeMethod::Lattice && refined.is_none())
        .map(|b| {
            let std = frame.with_view_term(b.fit.center_std_mm, b.lateral_noise_mm);
            (b.fit.circle.center - circle.center, std.norm())
        })
        .filter(|(apart, std)| apart.norm() > center_std_mm.norm().hypot(*std));
    let center_std_mm = cross_check.map_or(center_std_mm, |(apart, _)| {
        with_shift(center_std_mm, &apart)
    });
    if let Some((apart, std)) = cross_check {
        warnings.push(format!(
            "the boundary method's centre (the face's innermost points, ± {:.4} mm) lies {:.4} mm from the lattice method's, more than their combined standard errors: one of the two models does not hold on this scan, and their difference is in the standard errors",
            std,
            apart.norm()
        ));
    }
    if let Some(b) = beyond {
        warnings.push(format!(
            "the edge's radius, {:.4} mm, lies {:.4} mm beyond the top of the nominal bore's H7 zone (less {} of its standard errors), while the side of the hole nearer the scanner shows nothing below the face band ({:.2} points per edge pixel) that would put the face's edge outside the bore, as a rim's roll-off would: that side may have lost its edge pixels (mixed with the hole's depth and cut from a face-only export), which would move the centre up to {:.4} mm towards the scanner (in the standard errors)",
            circle.radius_mm,
            b.excess_mm,
            BEYOND_BORE_SIGMAS,
            b.near_density,
            b.centre_shift_mm()
        ));
    }
    Ok(TcpEstimate {
        method: settings.method,
        edge: located.used,
        center,
        normal,
        radius_mm: circle.radius_mm,
        diameter_mm: 2.0 * circle.radius_mm,
        points_in,
        face_points: face.inliers.len(),
        ring_points: located.samples.len(),
        fit_rms_mm: located.fit.rms_mm,
        coverage_deg: coverage,
        center_std_mm,
        radius_std_mm: located.fit.radius_std_mm,
        plane_rms_mm: refit.rms_mm,
        flatness_mm,
        spacing_mm: located.spacing_mm,
        scan: stats,
        thresholds: Thresholds {
            plane_mm: plane_threshold,
            face_band_mm: band,
            face_ceiling_mm: face_ceiling,
            gate,
        },
        evidence,
        rim_profile,
        smoothing,
        viewpoint: Viewpoint {
            point: viewpoint,
            assumed: settings.viewpoint.is_none(),
        },
        planes: plane_reports(&sel),
        bolt_holes,
        quality,
        warnings,
        timings: Some(Timings {
            clean_s: 0.0,
            face_s: (t2 - t1).as_secs_f64(),
            edge_s: (t3 - t2).as_secs_f64(),
        }),
        debug: TcpDebug {
            others: other_planes(&sel, pts),
            face: face_pts,
            ring: located.samples,
            circle: Some(circle),
        },
    })
}
