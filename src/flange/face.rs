//! Choosing the flange face among the planes of a scan. The dominant plane is not always the
//! face (a table behind it, the wrist shoulder, a wall), so planes are extracted in turn by MSAC
//! and the face is chosen by evidence: it faces the scanner, it has an empty circular hole of
//! plausible size (the nominal one when the flange is known), and of such candidates it is the
//! one whose hole is nearest the scanner. Every candidate is reported with the reason it was or
//! was not chosen.
//!
//! One surface is one plane: planes whose normals agree within 1° and whose offsets differ by
//! less than four noise σ are merged before the face is chosen (a threshold that is tight for
//! the scan's noise splits one face into slabs, and the slab nearest the scanner would win).

use super::error::{Degeneracy, TcpError};
use super::hole::{find_hole, spacings_mm, HoleGuess, Occupancy, PlaneFrame};
use super::iso9409::FlangeSpec;
use super::pattern::{find_bolt_pattern, BoltPattern};
use crate::consensus::{Msac, PlaneModel};
use crate::geometry::{fit_plane_indexed, Plane, PlaneFit};
use crate::seed::{derive_path, Stream};
use nalgebra::{Point2, Point3};
use rayon::prelude::*;

/// Settings of the plane extraction and face choice.
#[derive(Debug, Clone)]
pub struct FaceSettings {
    /// MSAC inlier threshold for plane extraction (mm).
    pub threshold_mm: f64,
    /// The scan's noise σ (mm): planes closer than 4σ (and parallel within 1°) are merged.
    pub noise_mm: f64,
    /// Most planes extracted.
    pub max_planes: usize,
    /// A plane needs at least this many inliers.
    pub min_plane_points: usize,
    /// The nominal flange, when known: its centring-hole radius bounds the hole searched for,
    /// and its bolt-hole pattern tells the flange face from other parts with such a hole.
    pub flange: Option<FlangeSpec>,
    /// The scanner's viewpoint (scanner frame, mm).
    pub viewpoint: Point3<f64>,
    /// Seed of the sampling.
    pub seed: u64,
}

/// One extracted plane and what was found on it.
#[derive(Debug, Clone)]
pub struct PlaneCandidate {
    /// The plane, normal towards the viewpoint.
    pub plane: Plane,
    /// Indices (into the cloud) of its inliers.
    pub inliers: Vec<usize>,
    /// RMS distance of the inliers from it (mm).
    pub rms_mm: f64,
    /// Angle between its normal and the direction to the viewpoint (deg).
    pub view_angle_deg: f64,
    /// Sampling spacing on it (mm): the larger of the nearest-neighbour distance and
    /// √(area per point) (the sampling spacing).
    pub spacing_mm: f64,
    /// Nearest-neighbour distance on it (mm): the step of a pixel lattice.
    pub lattice_step_mm: f64,
    /// The hole found in it, with the frame of its plane coordinates.
    pub hole: Option<(HoleGuess, PlaneFrame)>,
    /// The nominal flange's bolt holes about that hole (with a known flange whose bolt holes
    /// the point spacing resolves).
    pub bolts: Option<BoltPattern>,
    /// Distance from the viewpoint to the hole centre, or to the inliers' centroid (mm).
    pub distance_mm: f64,
    /// Why it was or was not chosen.
    pub verdict: String,
}

/// The planes seen and the one chosen as the flange face.
#[derive(Debug, Clone)]
pub struct FaceSelection {
    /// Every plane extracted, in extraction order.
    pub candidates: Vec<PlaneCandidate>,
    /// Index of the face among them.
    pub chosen: usize,
}

impl FaceSelection {
    /// The chosen face.
    pub fn face(&self) -> &PlaneCandidate {
        &self.candidates[self.chosen]
    }
}

/// Radius range a hole may have: nominal ± 20 %, or from 1.5 mm to 0.45 × the plane's extent.
fn radius_range(settings: &FaceSettings, extent_mm: f64) -> (f64, f64) {
    match settings.flange.as_ref().map(FlangeSpec::centring_radius_mm) {
        Some(r) => (0.8 * r, 1.2 * r),
        None => (1.5, 0.45 * extent_mm),
    }
}

/// Extracts up to `max_planes` planes by MSAC, each from the points the earlier ones left;
/// returns their inlier index sets.
fn extract_planes(points: &[Point3<f64>], settings: &FaceSettings) -> Vec<Vec<usize>> {
    // The points no plane has taken yet, and their indices into `points` (the first plane is
    // searched in `points` itself; later ones in the remainder, shrunk in place).
    let mut remaining: Vec<usize> = Vec::new();
    let mut rest: Vec<Point3<f64>> = Vec::new();
    let mut planes = Vec::new();
    for k in 0..settings.max_planes {
        let subset: &[Point3<f64>] = if k == 0 { points } else { &rest };
        if subset.len() < settings.min_plane_points.max(3) {
            break;
        }
        let msac = Msac::<PlaneModel>::new(settings.threshold_mm)
            .seed(derive_path(
                settings.seed,
                &[Stream::Plane as u64, k as u64],
            ))
            .score_sample(5_000)
            .iterations(50, 1000);
        let Some(found) = msac.fit(subset, |_| true) else {
            break;
        };
        if found.inliers.len() < settings.min_plane_points {
            break;
        }
        let index = |j: usize| if k == 0 { j } else { remaining[j] };
        let inliers: Vec<usize> = found.inliers.iter().map(|&j| index(j)).collect();
        let mut taken = vec![false; subset.len()];
        for &j in &found.inliers {
            taken[j] = true;
        }
        if k == 0 {
            remaining = Vec::with_capacity(points.len() - found.inliers.len());
            remaining.extend((0..points.len()).filter(|&i| !taken[i]));
            rest = remaining.iter().map(|&i| points[i]).collect();
        } else {
            keep_untaken(&mut remaining, &taken);
            keep_untaken(&mut rest, &taken);
        }
        planes.push(inliers);
    }
    planes
}

/// Keeps the elements of `v` whose flag in `taken` is false, in order.
fn keep_untaken<T>(v: &mut Vec<T>, taken: &[bool]) {
    let mut j = 0;
    v.retain(|_| {
        j += 1;
        !taken[j - 1]
    });
}

/// Merges planes that are one surface: normals within 1°, each centroid within 4σ of the other
/// plane. Merged sets keep the order of their first member. Each set comes back with its
/// least-squares fit (`None` for a degenerate set).
fn merge_planes(
    points: &[Point3<f64>],
    mut planes: Vec<Vec<usize>>,
    noise_mm: f64,
) -> Vec<(Vec<usize>, Option<PlaneFit>)> {
    let fit_of = |set: &[usize]| fit_plane_indexed(points, set);
    let mut fits: Vec<Option<PlaneFit>> = planes.iter().map(|set| fit_of(set)).collect();
    let max_sin = 1f64.to_radians().sin();
    loop {
        let mut pair = None;
        'search: for i in 0..planes.len() {
            for j in i + 1..planes.len() {
                let (Some(a), Some(b)) = (&fits[i], &fits[j]) else {
                    continue;
                };
                let parallel = a.plane.normal.cross(&b.plane.normal).norm() <= max_sin;
                let close = a.plane.signed_distance(&b.centroid).abs() <= 4.0 * noise_mm
                    && b.plane.signed_distance(&a.centroid).abs() <= 4.0 * noise_mm;
                if parallel && close {
                    pair = Some((i, j));
                    break 'search;
                }
            }
        }
        let Some((i, j)) = pair else {
            return planes.into_iter().zip(fits).collect();
        };
        let moved = planes.remove(j);
        fits.remove(j);
        planes[i].extend(moved);
        fits[i] = fit_of(&planes[i]);
    }
}

/// Extracts up to `max_planes` planes, merges those that are one surface, and chooses the face.
pub fn select_face(
    points: &[Point3<f64>],
    settings: &FaceSettings,
) -> Result<FaceSelection, TcpError> {
    let planes = merge_planes(points, extract_planes(points, settings), settings.noise_mm);
    // Each plane is judged on its own (its seeds derive from its index), in parallel.
    let judge = |(k, (inliers, fit)): (usize, (Vec<usize>, Option<PlaneFit>))| -> Result<PlaneCandidate, TcpError> {
        let fit = fit.ok_or(TcpError::Degenerate(Degeneracy::PlaneCollinear))?;
        let seed = derive_path(settings.seed, &[Stream::Hole as u64, k as u64]);
        let plane = fit.plane.facing(&settings.viewpoint);
        let to_view = (settings.viewpoint - fit.centroid).normalize();
        let view_angle_deg = plane
            .normal
            .dot(&to_view)
            .clamp(-1.0, 1.0)
            .acos()
            .to_degrees();
        let frame = PlaneFrame::new(plane, &fit.centroid, &settings.viewpoint);
        let flat: Vec<Point2<f64>> = inliers.iter().map(|&i| frame.to_2d(&points[i])).collect();
        let (step, sampling) = spacings_mm(&flat, derive_path(seed, &[Stream::Spacing as u64]));
        let spacing = step.max(sampling);
        let (lo, hi) = flat.iter().fold(
            (
                Point2::new(f64::MAX, f64::MAX),
                Point2::new(f64::MIN, f64::MIN),
            ),
            |(lo, hi), p| (lo.inf(p), hi.sup(p)),
        );
        let extent = (hi.x - lo.x).min(hi.y - lo.y);
        let mut cand = PlaneCandidate {
            plane,
            inliers,
            rms_mm: fit.rms_mm,
            view_angle_deg,
            spacing_mm: spacing,
            lattice_step_mm: step,
            hole: None,
            bolts: None,
            distance_mm: (settings.viewpoint - fit.centroid).norm(),
            verdict: String::new(),
        };
        if view_angle_deg > 80.0 {
            cand.verdict = format!("seen edge-on ({view_angle_deg:.0}° from facing the scanner)");
        } else if spacing.is_finite() {
            let grid = Occupancy::new(&flat, 2.0 * spacing);
            match find_hole(&grid, radius_range(settings, extent), seed) {
                Some(h) => {
                    cand.distance_mm = (settings.viewpoint - frame.to_3d(&h.center)).norm();
                    cand.bolts = settings
                        .flange
                        .as_ref()
                        .and_then(|f| find_bolt_pattern(&grid, &h.center, f));
                    cand.hole = Some((h, frame));
                }
                None => cand.verdict = "no empty circular hole of plausible size".into(),
            }
        } else {
            cand.verdict = "too few distinct points to judge".into();
        }
        Ok(cand)
    };
    let mut candidates: Vec<PlaneCandidate> = planes
        .into_par_iter()
        .enumerate()
        .map(judge)
        .collect::<Result<_, _>>()?;
    if candidates.is_empty() {
        return Err(TcpError::NoPlane {
            points: points.len(),
            threshold_mm: settings.threshold_mm,
        });
    }
    // The plane showing most of the flange's bolt holes; of those, the nearest to the scanner.
    // A single empty spot where a bolt hole could be is no evidence: two are needed.
    let found = |c: &PlaneCandidate| match c.bolts {
        Some(b) if b.found >= 2 => b.found,
        _ => 0,
    };
    let chosen = candidates
        .iter()
        .enumerate()
        .filter(|(_, c)| c.hole.is_some())
        .min_by(|a, b| {
            found(b.1)
                .cmp(&found(a.1))
                .then(a.1.distance_mm.total_cmp(&b.1.distance_mm))
        })
        .map(|(i, _)| i);
    let Some(chosen) = chosen else {
        let seen = candidates
            .iter()
            .map(|c| format!("{} points: {}", c.inliers.len(), c.verdict))
            .collect::<Vec<_>>()
            .join("; ");
        return Err(TcpError::NoHole { planes: seen });
    };
    let face_distance = candidates[chosen].distance_mm;
    let face_found = found(&candidates[chosen]);
    for (i, c) in candidates.iter_mut().enumerate() {
        if let Some((h, _)) = &c.hole {
            let bolts = c.bolts.map_or(String::new(), |b| {
                format!(
                    ", {} of its {} bolt holes ({} judged)",
                    b.found, b.expected, b.judged
                )
            });
            c.verdict = if i == chosen {
                format!(
                    "chosen: faces the scanner, hole of radius {:.2} mm{bolts}{}",
                    h.radius_mm,
                    if face_found > 0 {
                        ""
                    } else {
                        ", nearest to the scanner"
                    }
                )
            } else if found(c) < face_found {
                format!(
                    "has a hole of radius {:.2} mm{bolts}, fewer of the flange's bolt holes than the face",
                    h.radius_mm
                )
            } else {
                format!(
                    "has a hole of radius {:.2} mm{bolts} but lies {:.1} mm further from the scanner",
                    h.radius_mm,
                    c.distance_mm - face_distance
                )
            };
        }
    }
    Ok(FaceSelection { candidates, chosen })
}
