//! The virtual structured-light scanner: a pinhole camera at the origin of `S` looking along +z
//! with a pixel grid that gives the requested point spacing at the working distance. Each pixel
//! casts one ray into the [`Scene`]; the clean depths then get the effects of a real sensor:
//! depth noise along the ray growing with the incidence angle (σ = σ₀ / cos θ), dropouts past a
//! maximum incidence, flying pixels between foreground and background at depth jumps (the others
//! on the nearer surface of a jump optionally lifted towards the scanner: a structured-light
//! edge artefact), a fraction of gross outliers, the measuring volume, and optional
//! quantisation of the coordinates.
//!
//! Realism beyond an ideal pinhole: radial lens distortion (a non-uniform ray grid:
//! `distortion` k₁ moves a pixel at angle tan θ from the axis to tan θ (1 + k₁ tan² θ)), and a
//! second camera `baseline_mm` along x whose points are merged into the first camera's frame,
//! as two-camera structured-light systems export them (two interleaved lattices, no single
//! viewpoint).
//!
//! Randomness is drawn per image row from a generator seeded by (seed, row), and rows are
//! processed in parallel and collected in order, so the same scene and seed give the same
//! cloud on any number of threads.

use super::parts::{Hit, Scene};
use super::surface::Label;
use crate::cloud::{Attribute, PointCloud};
use nalgebra::{Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rayon::prelude::*;

/// Sensor settings (mm and degrees).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ScannerModel {
    /// Point spacing at the working distance (mm).
    pub spacing_mm: f64,
    /// Working distance: the centre of the measuring volume along z (mm).
    pub working_distance_mm: f64,
    /// Measuring volume (x, y, z extents in mm), centred at (0, 0, working distance).
    pub volume_mm: [f64; 3],
    /// Depth noise σ₀ along the ray at normal incidence (mm).
    pub noise_mm: f64,
    /// Incidence angle past which a surface returns no point (deg).
    pub max_incidence_deg: f64,
    /// Probability that a pixel at a depth jump becomes a flying pixel.
    pub flying_probability: f64,
    /// Depth difference between neighbouring pixels that counts as a jump (mm).
    pub jump_mm: f64,
    /// A pixel on the nearer surface of a depth jump that is not made a flying pixel is moved
    /// this far towards the scanner along its ray (mm): the edge artefact ("lip") of a
    /// structured-light scanner; 0 for none.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub edge_lift_mm: f64,
    /// Fraction of points made gross outliers.
    pub outlier_fraction: f64,
    /// Gross outliers move along the ray by 0.5 mm up to this (mm), either way.
    pub outlier_range_mm: f64,
    /// Round coordinates to this step (mm), or not at all.
    pub quantisation_mm: Option<f64>,
    /// Extra border (mm) around the target object's bounding sphere that the scan window covers.
    pub margin_mm: f64,
    /// Radial lens distortion k₁ (unitless, on tan θ): 0 for an ideal pinhole.
    pub distortion: f64,
    /// A second camera this far along x (mm), merged into the first camera's frame; none.
    pub baseline_mm: Option<f64>,
}

impl Default for ScannerModel {
    fn default() -> Self {
        ScannerModel {
            spacing_mm: 0.10,
            working_distance_mm: 760.0,
            volume_mm: [260.0, 215.0, 140.0],
            noise_mm: 0.015,
            max_incidence_deg: 75.0,
            flying_probability: 0.3,
            jump_mm: 1.0,
            edge_lift_mm: 0.0,
            outlier_fraction: 0.0,
            outlier_range_mm: 5.0,
            quantisation_mm: None,
            margin_mm: 15.0,
            distortion: 0.0,
            baseline_mm: None,
        }
    }
}

/// Whether a setting is 0 (left out of the written settings, so that files without it stay as
/// they were).
fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

impl ScannerModel {
    /// An ideal sensor: no noise, dropouts only at grazing incidence, no flying pixels or outliers.
    pub fn noise_free(spacing_mm: f64) -> Self {
        ScannerModel {
            spacing_mm,
            noise_mm: 0.0,
            flying_probability: 0.0,
            outlier_fraction: 0.0,
            ..Default::default()
        }
    }

    /// True when `p` (scanner frame, mm) lies inside the measuring volume.
    pub fn in_volume(&self, p: &Point3<f64>) -> bool {
        let [vx, vy, vz] = self.volume_mm;
        p.x.abs() <= vx / 2.0
            && p.y.abs() <= vy / 2.0
            && (p.z - self.working_distance_mm).abs() <= vz / 2.0
    }
}

/// What happened to the rays of one scan.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ScanStats {
    /// Rays cast (pixels of the window).
    pub rays: u64,
    /// Rays that hit something.
    pub hits: u64,
    /// Hits dropped for an incidence angle past the maximum.
    pub dropped_incidence: u64,
    /// Hits at a depth jump (candidates for flying pixels).
    pub at_jumps: u64,
    /// Flying pixels made.
    pub flying: u64,
    /// Gross outliers made.
    pub outliers: u64,
    /// Points dropped outside the measuring volume.
    pub outside_volume: u64,
}

/// One simulated scan.
#[derive(Debug, Clone)]
pub struct Scan {
    /// The points (scanner frame, mm), in image row order.
    pub cloud: PointCloud,
    /// For each point, the surface its ray hit.
    pub labels: Vec<Label>,
    /// For each point, whether it was made a flying pixel or a gross outlier (off its surface).
    pub disturbed: Vec<bool>,
    /// Counts.
    pub stats: ScanStats,
}

impl Scan {
    /// The cloud with a `label` attribute holding each point's [`Label::code`] (debug output).
    pub fn labelled_cloud(&self) -> PointCloud {
        let mut c = self.cloud.clone();
        c.attributes.push(Attribute {
            name: "label".into(),
            values: self.labels.iter().map(|l| l.code() as f64).collect(),
        });
        c
    }
}

/// One point as the sensor reports it, with what it came from.
struct Sensed {
    point: Point3<f64>,
    label: Label,
    disturbed: bool,
}

impl ScanStats {
    fn add(&mut self, o: &ScanStats) {
        self.rays += o.rays;
        self.hits += o.hits;
        self.dropped_incidence += o.dropped_incidence;
        self.at_jumps += o.at_jumps;
        self.flying += o.flying;
        self.outliers += o.outliers;
        self.outside_volume += o.outside_volume;
    }
}

/// Pixel window (column and row ranges, inclusive) covering the target objects.
fn window(scene: &Scene, model: &ScannerModel) -> (i64, i64, i64, i64) {
    let pitch = model.spacing_mm / model.working_distance_mm;
    let (mut u0, mut u1, mut v0, mut v1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for obj in scene.objects.iter().filter(|o| o.target) {
        let c = obj.pose.translation.vector;
        let r = obj.bound_radius_mm.min(c.z * 0.9) + model.margin_mm;
        for corner in 0..8 {
            let p = c + Vector3::new(
                if corner & 1 == 0 { -r } else { r },
                if corner & 2 == 0 { -r } else { r },
                if corner & 4 == 0 { -r } else { r },
            );
            let z = p.z.max(1.0);
            u0 = u0.min(p.x / z);
            u1 = u1.max(p.x / z);
            v0 = v0.min(p.y / z);
            v1 = v1.max(p.y / z);
        }
    }
    (
        (u0 / pitch).floor() as i64,
        (u1 / pitch).ceil() as i64,
        (v0 / pitch).floor() as i64,
        (v1 / pitch).ceil() as i64,
    )
}

/// Scans `scene` with `model`; the same inputs and `seed` give the same scan.
pub fn scan(scene: &Scene, model: &ScannerModel, seed: u64) -> Scan {
    let first = scan_one(scene, model, seed);
    let Some(b) = model.baseline_mm else {
        return first;
    };
    // The second camera at (b, 0, 0) sees the scene shifted by −b; its points are shifted
    // back into the first camera's frame and appended.
    let shift = nalgebra::Translation3::new(-b, 0.0, 0.0);
    let moved = Scene {
        objects: scene
            .objects
            .iter()
            .map(|o| super::parts::Object {
                pose: shift * o.pose,
                ..o.clone()
            })
            .collect(),
    };
    let second = scan_one(
        &moved,
        model,
        crate::seed::derive_path(seed, &[crate::seed::Stream::SimCamera as u64]),
    );
    let mut points = first.cloud.points;
    points.extend(
        second
            .cloud
            .points
            .iter()
            .map(|p| Point3::new(p.x + b, p.y, p.z)),
    );
    let mut stats = first.stats;
    stats.add(&second.stats);
    Scan {
        cloud: PointCloud::from_points(points),
        labels: first.labels.into_iter().chain(second.labels).collect(),
        disturbed: first
            .disturbed
            .into_iter()
            .chain(second.disturbed)
            .collect(),
        stats,
    }
}

/// One camera's scan.
fn scan_one(scene: &Scene, model: &ScannerModel, seed: u64) -> Scan {
    let pitch = model.spacing_mm / model.working_distance_mm;
    let (i0, i1, j0, j1) = window(scene, model);
    let width = (i1 - i0 + 1).max(0) as usize;
    let k1 = model.distortion;
    let dir = |i: i64, j: i64| {
        let (u, v) = (i as f64 * pitch, j as f64 * pitch);
        let f = 1.0 + k1 * (u * u + v * v);
        Vector3::new(u * f, v * f, 1.0).normalize()
    };
    // Pass 1: clean depths, no randomness.
    let clean: Vec<Vec<Option<Hit>>> = (j0..=j1)
        .into_par_iter()
        .map(|j| (i0..=i1).map(|i| scene.cast(&dir(i, j))).collect())
        .collect();
    let cos_max = model.max_incidence_deg.to_radians().cos();
    let rows = clean.len();
    // Pass 2: the sensor's effects, one generator per row.
    let per_row: Vec<(Vec<Sensed>, ScanStats)> = (0..rows)
        .into_par_iter()
        .map(|r| {
            let j = j0 + r as i64;
            let mut rng = ChaCha8Rng::seed_from_u64(crate::seed::derive_path(
                seed,
                &[crate::seed::Stream::SimRow as u64, j as u64],
            ));
            let mut out = Vec::new();
            let mut st = ScanStats {
                rays: width as u64,
                ..Default::default()
            };
            for c in 0..width {
                let Some(hit) = clean[r][c] else { continue };
                st.hits += 1;
                if hit.cos_incidence < cos_max {
                    st.dropped_incidence += 1;
                    continue;
                }
                let neighbours = [
                    (c > 0).then(|| clean[r][c - 1]).flatten(),
                    clean[r].get(c + 1).copied().flatten(),
                    (r > 0).then(|| clean[r - 1][c]).flatten(),
                    clean.get(r + 1).and_then(|row| row[c]),
                ];
                let jump = neighbours
                    .iter()
                    .flatten()
                    .map(|n| n.t)
                    .filter(|t| (t - hit.t).abs() > model.jump_mm)
                    .max_by(f64::total_cmp);
                let mut t = hit.t;
                let mut disturbed = false;
                // Draw every random number in a fixed order whatever the branch, so one pixel's
                // fate does not shift the numbers of the next.
                let u_fly: f64 = rng.random();
                let u_frac: f64 = rng.random();
                let gauss: f64 = rng.sample(StandardNormal);
                let u_out: f64 = rng.random();
                let u_mag: f64 = rng.random();
                let u_sign: bool = rng.random();
                if let Some(other) = jump {
                    st.at_jumps += 1;
                    if u_fly < model.flying_probability {
                        let (fg, bg) = (t.min(other), t.max(other));
                        t = fg + u_frac * (bg - fg);
                        st.flying += 1;
                        disturbed = true;
                    } else if t < other {
                        t -= model.edge_lift_mm;
                    }
                }
                t += gauss * model.noise_mm / hit.cos_incidence.max(0.2);
                if u_out < model.outlier_fraction {
                    let mag = 0.5 + u_mag * (model.outlier_range_mm - 0.5).max(0.0);
                    t += if u_sign { mag } else { -mag };
                    st.outliers += 1;
                    disturbed = true;
                }
                let mut p = Point3::from(dir(i0 + c as i64, j) * t);
                if !model.in_volume(&p) {
                    st.outside_volume += 1;
                    continue;
                }
                if let Some(q) = model.quantisation_mm {
                    p = p.map(|v| (v / q).round() * q);
                }
                out.push(Sensed {
                    point: p,
                    label: hit.label,
                    disturbed,
                });
            }
            (out, st)
        })
        .collect();
    let mut stats = ScanStats::default();
    let mut points = Vec::new();
    let mut labels = Vec::new();
    let mut disturbed = Vec::new();
    for (row, st) in per_row {
        stats.add(&st);
        for s in row {
            points.push(s.point);
            labels.push(s.label);
            disturbed.push(s.disturbed);
        }
    }
    Scan {
        cloud: PointCloud::from_points(points),
        labels,
        disturbed,
        stats,
    }
}
