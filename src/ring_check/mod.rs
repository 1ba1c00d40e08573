//! The setting-ring accuracy check: the bore of a certified ring measured with the TCP
//! pipeline's machinery, repeated with derived seeds as the published check does, and judged
//! against the certified diameter.
//!
//! Per cloud: the cloud is cleaned once; the top face, the bore edge and the bore circle are then
//! measured `repeat` times, each with its own seed (MSAC sampling, subsampling), on that cleaned
//! cloud. The diameter and centre are reported as mean ± standard deviation over the repeats
//! (the layout of the published Table 2), with the diameter's error against the nominal. Where
//! the bore wall is in view, a cylinder fitted to it gives a second diameter ([`wall`]). Several
//! scans of one ring position give the scan-to-scan repeatability too.

pub mod wall;

use crate::flange::{clean_points, measure_cleaned, TcpError, TcpSettings};
use nalgebra::{Point3, Vector3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::time::Instant;
pub use wall::{fit_wall, Wall, WallFit};

/// What steers the check.
#[derive(Debug, Clone)]
pub struct RingCheckSettings {
    /// Certified bore diameter (mm).
    pub nominal_diameter_mm: f64,
    /// Largest accepted |mean diameter − nominal| per cloud (mm).
    pub tolerance_mm: f64,
    /// Measurements per cloud, each with its own derived seed (at least 1).
    pub repeat: usize,
    /// The pipeline's settings (method, cleaning, gate); its seed is the base seed.
    pub tcp: TcpSettings,
    /// Also fit the bore wall.
    pub wall: bool,
}

/// Mean and sample standard deviation.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Spread {
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (0 for one value).
    pub std: f64,
}

impl Spread {
    /// Of `values` (at least one).
    pub fn of(values: &[f64]) -> Spread {
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let var = if values.len() > 1 {
            values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)
        } else {
            0.0
        };
        Spread {
            mean,
            std: var.sqrt(),
        }
    }
}

/// One cloud's result.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RingPosition {
    /// The cloud (as given).
    pub cloud: String,
    /// Points read.
    pub points: usize,
    /// Repeats that gave a measurement.
    pub repeats: usize,
    /// Mean bore diameter over the repeats (mm).
    #[serde(rename = "diameter_mean")]
    pub diameter_mean_mm: f64,
    /// Its standard deviation over the repeats (mm).
    #[serde(rename = "diameter_std")]
    pub diameter_std_mm: f64,
    /// Mean bore centre (scanner frame, mm).
    #[serde(rename = "center_mean")]
    pub center_mean_mm: Point3<f64>,
    /// Standard deviation of the centre per coordinate over the repeats (scanner frame, mm).
    #[serde(rename = "center_std")]
    pub center_std_mm: Vector3<f64>,
    /// diameter_mean − nominal (mm).
    pub diameter_error_mm: f64,
    /// Standard error of one measurement's diameter from its fit (mm).
    #[serde(rename = "diameter_fit_std")]
    pub diameter_fit_std_mm: f64,
    /// Edge points, coverage and fit RMS of the first repeat.
    pub ring_points: usize,
    /// Angular coverage of the edge (deg).
    pub coverage_deg: f64,
    /// RMS of the circle fit (mm).
    #[serde(rename = "fit_rms")]
    pub fit_rms_mm: f64,
    /// Quality gate of the first repeat (`ok`, `failed` names, `reasons`).
    pub quality: crate::flange::quality::Quality,
    /// Within tolerance and the gate passed.
    pub pass: bool,
    /// The bore wall's diameter, where the wall is in view.
    pub wall: Option<Wall>,
    /// Wall-clock time for this cloud's repeats (s; not in the JSON, which depends only on the
    /// inputs and the seed).
    #[serde(skip)]
    pub time_s: f64,
    /// The first repeat's measurement, with its debug data, for the report's picture (not in
    /// the JSON).
    #[serde(skip)]
    pub first: Option<Box<crate::flange::TcpEstimate>>,
}

/// Repeatability over several scans of one ring position.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ScanToScan {
    /// Scans.
    pub scans: usize,
    /// Mean and standard deviation of the scans' mean diameters (mm).
    pub diameter: Spread,
    /// Mean and standard deviation of the scans' mean centres per coordinate (mm).
    pub center: [Spread; 3],
}

/// The whole check.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RingCheck {
    /// Certified bore diameter (mm).
    #[serde(rename = "nominal_diameter")]
    pub nominal_diameter_mm: f64,
    /// Tolerance (mm).
    pub tolerance_mm: f64,
    /// Method name (`improved`, `paper`).
    pub method: String,
    /// Repeats per cloud requested.
    pub repeat: usize,
    /// Per cloud.
    pub positions: Vec<RingPosition>,
    /// Clouds that gave no measurement, with the reason.
    pub failures: Vec<RingFailure>,
    /// Worst |mean − nominal| over the clouds measured (mm); null when none was.
    pub diameter_error_mm: Option<f64>,
    /// Mean of the clouds' errors (mm); null when none was measured.
    pub mean_error_mm: Option<f64>,
    /// Every cloud measured, within tolerance, and through the gate.
    pub pass: bool,
    /// When the clouds are scans of one position: their scan-to-scan repeatability.
    pub scan_to_scan: Option<ScanToScan>,
}

/// A cloud without a measurement.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RingFailure {
    /// The cloud.
    pub cloud: String,
    /// Why.
    pub reason: String,
}

/// The seed of repeat `r` of cloud `k`.
pub fn repeat_seed(seed: u64, cloud: usize, r: usize) -> u64 {
    crate::seed::derive_path(
        seed,
        &[crate::seed::Stream::Ring as u64, cloud as u64, r as u64],
    )
}

/// Measures one cloud (`points` in the scanner frame, mm; `k` its index, for the seeds).
pub fn check_cloud(
    name: &str,
    points: &[Point3<f64>],
    k: usize,
    settings: &RingCheckSettings,
) -> Result<RingPosition, TcpError> {
    let t0 = Instant::now();
    let cleaned = clean_points(points, &settings.tcp);
    let runs: Vec<Result<crate::flange::TcpEstimate, TcpError>> = (0..settings.repeat.max(1))
        .into_par_iter()
        .map(|r| {
            let tcp = TcpSettings {
                seed: repeat_seed(settings.tcp.seed, k, r),
                ..settings.tcp.clone()
            };
            // Only the first repeat's debug data (its points) is kept, for the wall fit and the
            // picture: 100 repeats of a large scan would otherwise hold them all at once.
            measure_cleaned(&cleaned, points.len(), &tcp).map(|mut e| {
                if r > 0 {
                    e.debug = Default::default();
                }
                e
            })
        })
        .collect();
    // The first repeat's failure is the cloud's; later failures only reduce the count.
    let first = match &runs[0] {
        Ok(e) => e.clone(),
        Err(e) => return Err(e.clone()),
    };
    let ok: Vec<&crate::flange::TcpEstimate> =
        runs.iter().filter_map(|r| r.as_ref().ok()).collect();
    let diameters: Vec<f64> = ok.iter().map(|e| e.diameter_mm).collect();
    let d = Spread::of(&diameters);
    let centre: Vec<Spread> = (0..3)
        .map(|i| Spread::of(&ok.iter().map(|e| e.center[i]).collect::<Vec<_>>()))
        .collect();
    let wall = settings.wall.then(|| {
        let circle = first.debug.circle.expect("a measurement has its circle");
        fit_wall(
            &cleaned,
            &circle,
            &settings.tcp.viewpoint.unwrap_or_else(Point3::origin),
            3.0 * first.spacing_mm,
            3.0 * first.plane_rms_mm,
            repeat_seed(settings.tcp.seed, k, usize::MAX),
        )
    });
    let error = d.mean - settings.nominal_diameter_mm;
    Ok(RingPosition {
        cloud: name.to_string(),
        points: points.len(),
        repeats: ok.len(),
        diameter_mean_mm: d.mean,
        diameter_std_mm: d.std,
        center_mean_mm: Point3::new(centre[0].mean, centre[1].mean, centre[2].mean),
        center_std_mm: Vector3::new(centre[0].std, centre[1].std, centre[2].std),
        diameter_error_mm: error,
        diameter_fit_std_mm: 2.0 * first.radius_std_mm,
        ring_points: first.ring_points,
        coverage_deg: first.coverage_deg,
        fit_rms_mm: first.fit_rms_mm,
        pass: error.abs() <= settings.tolerance_mm && first.quality.ok,
        quality: first.quality.clone(),
        wall,
        time_s: t0.elapsed().as_secs_f64(),
        first: Some(Box::new(first)),
    })
}

/// Checks every cloud of `clouds` (name, points in the scanner frame in mm) in turn (cloud `k`
/// gets the seeds of index `k`), calls `progress(done, total)` after each, and judges them with
/// [`summarise`]. A cloud that gives no measurement is a failure with its reason.
pub fn check_ring(
    clouds: &[(String, &[Point3<f64>])],
    settings: &RingCheckSettings,
    same_position: bool,
    progress: &dyn Fn(usize, usize),
) -> RingCheck {
    let (mut positions, mut failures) = (Vec::new(), Vec::new());
    for (k, (name, points)) in clouds.iter().enumerate() {
        match check_cloud(name, points, k, settings) {
            Ok(p) => positions.push(p),
            Err(e) => failures.push(RingFailure {
                cloud: name.clone(),
                reason: e.to_string(),
            }),
        }
        progress(k + 1, clouds.len());
    }
    summarise(positions, failures, settings, same_position)
}

/// Seconds the whole check of `clouds` would take on this machine, estimated before it starts
/// from one repeat of the first cloud, timed ([`time_one_repeat`]); 0 for no clouds.
pub fn estimate_seconds(clouds: &[(String, &[Point3<f64>])], settings: &RingCheckSettings) -> f64 {
    let Some((_, first)) = clouds.first() else {
        return 0.0;
    };
    let one = time_one_repeat(first, settings);
    let threads = rayon::current_num_threads().max(1) as f64;
    one * (settings.repeat as f64 / threads).max(1.0) * clouds.len() as f64
}

/// Seconds one repeat of one cloud takes: the measurement of `points` with the first repeat's
/// seed, timed (for the estimate of a long check before it starts).
pub fn time_one_repeat(points: &[Point3<f64>], settings: &RingCheckSettings) -> f64 {
    let t0 = Instant::now();
    let cleaned = clean_points(points, &settings.tcp);
    let tcp = TcpSettings {
        seed: repeat_seed(settings.tcp.seed, 0, 0),
        ..settings.tcp.clone()
    };
    let _ = measure_cleaned(&cleaned, points.len(), &tcp);
    t0.elapsed().as_secs_f64()
}

/// Judges the measured clouds: pass when every cloud was measured, passed its gate and lies
/// within tolerance. `same_position` adds the scan-to-scan repeatability.
pub fn summarise(
    positions: Vec<RingPosition>,
    failures: Vec<RingFailure>,
    settings: &RingCheckSettings,
    same_position: bool,
) -> RingCheck {
    let measured = !positions.is_empty();
    let worst = measured.then(|| {
        positions
            .iter()
            .map(|p| p.diameter_error_mm.abs())
            .fold(0.0, f64::max)
    });
    let mean_error = measured.then(|| {
        positions.iter().map(|p| p.diameter_error_mm).sum::<f64>() / positions.len() as f64
    });
    let scan_to_scan = (same_position && positions.len() > 1).then(|| {
        let of = |f: &dyn Fn(&RingPosition) -> f64| {
            Spread::of(&positions.iter().map(f).collect::<Vec<_>>())
        };
        ScanToScan {
            scans: positions.len(),
            diameter: of(&|p| p.diameter_mean_mm),
            center: [
                of(&|p| p.center_mean_mm[0]),
                of(&|p| p.center_mean_mm[1]),
                of(&|p| p.center_mean_mm[2]),
            ],
        }
    });
    RingCheck {
        nominal_diameter_mm: settings.nominal_diameter_mm,
        tolerance_mm: settings.tolerance_mm,
        method: settings.tcp.method.name().into(),
        repeat: settings.repeat,
        pass: failures.is_empty() && !positions.is_empty() && positions.iter().all(|p| p.pass),
        diameter_error_mm: worst,
        mean_error_mm: mean_error,
        positions,
        failures,
        scan_to_scan,
    }
}

impl Default for RingCheckSettings {
    fn default() -> Self {
        RingCheckSettings {
            nominal_diameter_mm: 39.996,
            tolerance_mm: 0.010,
            repeat: 100,
            tcp: TcpSettings::default(),
            wall: true,
        }
    }
}
