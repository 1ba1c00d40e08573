//! `scanner_to_base` from the TCPs of a session: P_r = R P_s + t by least squares (Umeyama;
//! optionally weighted by each TCP's standard error, optionally with a scale), after dropping
//! positions whose scan failed its quality gate and, in robust mode, positions whose residual is
//! far beyond the robot's repeatability (one at a time, worst first). Uncertainty by a seeded
//! bootstrap over the positions used.

use crate::flange::{measure_tcp, TcpSettings};
use crate::geometry::{fit_similarity, RigidError, Similarity};
use crate::io::{read_cloud, CloudError, ReadOptions, Session, SessionError};
use nalgebra::{Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// How to calibrate.
#[derive(Debug, Clone)]
pub struct CalibOptions {
    /// Settings of every TCP measurement (its seed is combined with the position index).
    pub tcp: TcpSettings,
    /// Robot repeatability σ per axis (mm); sets the robust threshold.
    pub robot_repeatability_mm: f64,
    /// Exclude positions whose residual exceeds `outlier_factor` × repeatability × √3.
    pub robust: bool,
    /// Multiple of the expected residual norm beyond which a position is an outlier.
    pub outlier_factor: f64,
    /// Weight each pair by 1 / (σ_TCP² + σ_robot²).
    pub weighted: bool,
    /// Estimate a scale too.
    pub with_scale: bool,
    /// Bootstrap resamples for the uncertainty.
    pub bootstrap: usize,
    /// Seed of the bootstrap.
    pub seed: u64,
}

impl Default for CalibOptions {
    fn default() -> Self {
        CalibOptions {
            tcp: TcpSettings::default(),
            robot_repeatability_mm: 0.02,
            robust: true,
            outlier_factor: 5.0,
            weighted: false,
            with_scale: false,
            bootstrap: 500,
            seed: 0,
        }
    }
}

/// One position of the calibration.
#[derive(Debug, Clone, Serialize)]
pub struct PositionResult {
    /// Name.
    pub name: String,
    /// Cloud file.
    pub cloud: PathBuf,
    /// Measured TCP in the scanner frame (mm), if measured.
    pub tcp_scanner: Option<[f64; 3]>,
    /// Reported TCP in the base frame (mm).
    pub tcp_robot: [f64; 3],
    /// Robot TCP minus the transformed scanner TCP (mm), if measured.
    pub residual_mm: Option<[f64; 3]>,
    /// Whether the position was used in the final fit.
    pub used: bool,
    /// Why not, when not.
    pub reason: Option<String>,
    /// Each edge point's angle around the fitted circle and radial residual (deg, mm), for
    /// the report (not serialised).
    #[serde(skip)]
    pub edge_residuals: Vec<(f64, f64)>,
    /// The fitted edge radius (mm), for the report (not serialised).
    #[serde(skip)]
    pub edge_radius_mm: Option<f64>,
}

/// Standard errors of the result (bootstrap over the positions used).
#[derive(Debug, Clone, Serialize)]
pub struct Uncertainty {
    /// Of the translation (mm, per axis of the base frame).
    pub translation_mm: [f64; 3],
    /// Of the rotation: small-angle rotation vector about the base axes (deg).
    pub rotation_deg: [f64; 3],
    /// Of a point at the centre of the positions, transformed (mm, per base axis).
    pub point_mm: [f64; 3],
    /// That point, in the scanner frame (mm).
    pub point_scanner: [f64; 3],
    /// Resamples used.
    pub resamples: usize,
}

/// The calibration.
#[derive(Debug, Clone, Serialize)]
pub struct Calibration {
    /// scanner_to_base, 4 × 4 row-major.
    pub scanner_to_base: [[f64; 4]; 4],
    /// Scale (1 unless estimated) and its deviation from 1 in ppm.
    pub scale: f64,
    /// (scale − 1) × 10⁶.
    pub scale_ppm: f64,
    /// RMS residual norm of the positions used (mm).
    pub rmse_mm: f64,
    /// Every position.
    pub positions: Vec<PositionResult>,
    /// Singular values of the centred scanner TCPs used (mm): how well the set spans 3D.
    pub spread_mm: [f64; 3],
    /// Standard errors.
    pub uncertainty: Uncertainty,
    /// Warnings (nearly coplanar positions …).
    pub warnings: Vec<String>,
    /// The fitted transform (not serialised; `scanner_to_base` carries it).
    #[serde(skip)]
    pub transform: Option<Similarity>,
}

/// Why a calibration could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CalibError {
    /// The manifest is bad.
    #[error(transparent)]
    Session(#[from] SessionError),
    /// A cloud could not be read.
    #[error(transparent)]
    Cloud(#[from] CloudError),
    /// Too few usable positions, or they do not span space.
    #[error("{0}")]
    Geometry(String),
    /// The fit failed.
    #[error(transparent)]
    Rigid(#[from] RigidError),
}

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Singular values (descending) of the centred points.
fn spread(points: &[Point3<f64>]) -> [f64; 3] {
    let n = points.len() as f64;
    let c = points.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n;
    let m = nalgebra::DMatrix::from_fn(points.len(), 3, |r, k| points[r][k] - c[k]);
    let mut sv: Vec<f64> = m.singular_values().iter().copied().collect();
    sv.sort_by(|a, b| b.total_cmp(a));
    [
        sv[0],
        sv.get(1).copied().unwrap_or(0.0),
        sv.get(2).copied().unwrap_or(0.0),
    ]
}

/// Fits with the positions flagged in `use_mask`.
fn fit(
    scanner: &[Option<Point3<f64>>],
    robot: &[Point3<f64>],
    weights: &[f64],
    mask: &[bool],
    opts: &CalibOptions,
) -> Result<Similarity, CalibError> {
    let idx: Vec<usize> = (0..mask.len()).filter(|&i| mask[i]).collect();
    let s: Vec<Point3<f64>> = idx
        .iter()
        .map(|&i| scanner[i].expect("used positions are measured"))
        .collect();
    let r: Vec<Point3<f64>> = idx.iter().map(|&i| robot[i]).collect();
    let w: Vec<f64> = idx.iter().map(|&i| weights[i]).collect();
    Ok(fit_similarity(
        &s,
        &r,
        opts.weighted.then_some(w.as_slice()),
        opts.with_scale,
    )?)
}

/// Calibrates the session at `manifest`; `progress(done, total)` is called as TCPs finish.
pub fn calibrate(
    manifest: &Path,
    opts: &CalibOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Calibration, CalibError> {
    let session = Session::read(manifest)?;
    let units = session.units;
    let total = session.positions.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    // TCPs in parallel; each position's seed is derived from its index, never from a thread.
    let measured: Vec<Result<Result<crate::flange::TcpEstimate, String>, CloudError>> = session
        .positions
        .par_iter()
        .enumerate()
        .map(|(k, p)| {
            let cloud = read_cloud(
                &Session::cloud_path(manifest, p),
                &ReadOptions {
                    units: Some(units),
                    keep_attributes: false,
                    ..Default::default()
                },
            )?;
            let settings = TcpSettings {
                seed: opts.tcp.seed.wrapping_mul(1_000_003).wrapping_add(k as u64),
                ..opts.tcp.clone()
            };
            let r = measure_tcp(&cloud.cloud.points, &settings).map_err(|e| e.to_string());
            progress(
                done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1,
                total,
            );
            Ok(r)
        })
        .collect();
    let to_mm = units.to_mm();
    let robot: Vec<Point3<f64>> = session
        .positions
        .iter()
        .map(|p| Point3::from(Vector3::from(p.robot_tcp) * to_mm))
        .collect();
    let mut scanner: Vec<Option<Point3<f64>>> = Vec::with_capacity(total);
    let mut reasons: Vec<Option<String>> = Vec::with_capacity(total);
    let mut weights = Vec::with_capacity(total);
    // Per position: the edge points' (angle, radial residual) and the fitted radius.
    type EdgeData = (Vec<(f64, f64)>, Option<f64>);
    let mut edges: Vec<EdgeData> = Vec::with_capacity(total);
    for m in measured {
        let m = m?;
        edges.push(match &m {
            Ok(t) => t.debug.circle.map_or((Vec::new(), None), |c| {
                (
                    crate::flange::ring::radial_residuals(&t.debug.ring, &c),
                    Some(c.radius_mm),
                )
            }),
            Err(_) => (Vec::new(), None),
        });
        match m {
            Ok(t) if t.quality.ok => {
                scanner.push(Some(Point3::from(t.center)));
                reasons.push(None);
                let s2 = Vector3::from(t.center_std).norm_squared()
                    + 3.0 * opts.robot_repeatability_mm.powi(2);
                weights.push(1.0 / s2.max(1e-12));
            }
            Ok(t) => {
                scanner.push(Some(Point3::from(t.center)));
                reasons.push(Some(format!(
                    "quality gate failed: {}",
                    t.quality.reasons.join("; ")
                )));
                weights.push(0.0);
            }
            Err(e) => {
                scanner.push(None);
                reasons.push(Some(format!("no TCP: {e}")));
                weights.push(0.0);
            }
        }
    }
    let mut mask: Vec<bool> = reasons.iter().map(|r| r.is_none()).collect();
    let check_geometry = |mask: &[bool]| -> Result<[f64; 3], CalibError> {
        let pts: Vec<Point3<f64>> = (0..total)
            .filter(|&i| mask[i])
            .map(|i| scanner[i].expect("measured"))
            .collect();
        if pts.len() < 4 {
            return Err(CalibError::Geometry(format!(
                "{} usable positions; at least 4 non-coplanar ones are needed",
                pts.len()
            )));
        }
        let sv = spread(&pts);
        if sv[1] < 1e-6 * sv[0].max(1e-9) {
            return Err(CalibError::Geometry("the usable positions are collinear: the rotation about their line is not determined; add positions off that line".into()));
        }
        Ok(sv)
    };
    check_geometry(&mask)?;
    let mut transform = fit(&scanner, &robot, &weights, &mask, opts)?;
    if opts.robust {
        // Expected residual norm for three independent axes of σ: σ √3.
        let limit = opts.outlier_factor * opts.robot_repeatability_mm * 3f64.sqrt();
        loop {
            let worst = (0..total)
                .filter(|&i| mask[i])
                .map(|i| {
                    (
                        i,
                        (robot[i] - transform.apply(&scanner[i].expect("measured"))).norm(),
                    )
                })
                .max_by(|a, b| a.1.total_cmp(&b.1));
            let Some((i, e)) = worst else { break };
            if e <= limit || mask.iter().filter(|m| **m).count() <= 4 {
                break;
            }
            // Leave it out only if the others agree without it.
            let mut trial = mask.clone();
            trial[i] = false;
            if check_geometry(&trial).is_err() {
                break;
            }
            let t2 = fit(&scanner, &robot, &weights, &trial, opts)?;
            let loo = (robot[i] - t2.apply(&scanner[i].expect("measured"))).norm();
            mask = trial;
            reasons[i] = Some(format!("residual {e:.3} mm ({loo:.3} mm left out) exceeds {limit:.3} mm ({} × the {:.3} mm repeatability × √3)", opts.outlier_factor, opts.robot_repeatability_mm));
            transform = t2;
        }
    }
    let sv = check_geometry(&mask)?;
    let mut warnings = Vec::new();
    if sv[2] < 0.1 * sv[1] {
        warnings.push(format!("the positions are nearly coplanar (spread {:.1}, {:.1}, {:.1} mm): the transform is poorly determined across that plane; add positions above and below it", sv[0], sv[1], sv[2]));
    }
    let used: Vec<usize> = (0..total).filter(|&i| mask[i]).collect();
    let rmse = (used
        .iter()
        .map(|&i| (robot[i] - transform.apply(&scanner[i].expect("measured"))).norm_squared())
        .sum::<f64>()
        / used.len() as f64)
        .sqrt();
    let centre = Point3::from(
        used.iter().fold(Vector3::zeros(), |a, &i| {
            a + scanner[i].expect("measured").coords
        }) / used.len() as f64,
    );
    let uncertainty = bootstrap(&scanner, &robot, &weights, &used, &transform, &centre, opts)?;
    let positions = session
        .positions
        .iter()
        .enumerate()
        .map(|(i, p)| PositionResult {
            name: p.name.clone(),
            cloud: p.cloud.clone(),
            tcp_scanner: scanner[i].map(|s| [s.x, s.y, s.z]),
            tcp_robot: [robot[i].x, robot[i].y, robot[i].z],
            residual_mm: scanner[i].map(|s| arr(&(robot[i] - transform.apply(&s)))),
            used: mask[i],
            reason: reasons[i].clone(),
            edge_residuals: std::mem::take(&mut edges[i].0),
            edge_radius_mm: edges[i].1,
        })
        .collect();
    Ok(Calibration {
        scanner_to_base: transform.to_rows(),
        scale: transform.scale,
        scale_ppm: (transform.scale - 1.0) * 1e6,
        rmse_mm: rmse,
        positions,
        spread_mm: sv,
        uncertainty,
        warnings,
        transform: Some(transform),
    })
}

/// Standard errors by resampling the used positions with replacement (seeded).
fn bootstrap(
    scanner: &[Option<Point3<f64>>],
    robot: &[Point3<f64>],
    weights: &[f64],
    used: &[usize],
    base: &Similarity,
    centre: &Point3<f64>,
    opts: &CalibOptions,
) -> Result<Uncertainty, CalibError> {
    let mut rng = ChaCha8Rng::seed_from_u64(opts.seed ^ 0xb007);
    let mut t_samples = Vec::new();
    let mut r_samples = Vec::new();
    let mut p_samples = Vec::new();
    let base_point = base.apply(centre);
    for _ in 0..opts.bootstrap {
        let pick: Vec<usize> = (0..used.len())
            .map(|_| used[rng.random_range(0..used.len())])
            .collect();
        let s: Vec<Point3<f64>> = pick
            .iter()
            .map(|&i| scanner[i].expect("measured"))
            .collect();
        let r: Vec<Point3<f64>> = pick.iter().map(|&i| robot[i]).collect();
        let w: Vec<f64> = pick.iter().map(|&i| weights[i]).collect();
        // Resamples that repeat too few distinct positions are degenerate: skip them.
        let Ok(t) = fit_similarity(
            &s,
            &r,
            opts.weighted.then_some(w.as_slice()),
            opts.with_scale,
        ) else {
            continue;
        };
        t_samples.push(t.translation);
        r_samples.push((t.rotation * base.rotation.inverse()).scaled_axis());
        p_samples.push(t.apply(centre) - base_point);
    }
    let sd = |v: &[Vector3<f64>]| -> [f64; 3] {
        let n = v.len().max(2) as f64;
        let m = v.iter().fold(Vector3::zeros(), |a, x| a + x) / n;
        let var = v
            .iter()
            .fold(Vector3::zeros(), |a, x| a + (x - m).component_mul(&(x - m)))
            / (n - 1.0);
        [var.x.sqrt(), var.y.sqrt(), var.z.sqrt()]
    };
    let rot = sd(&r_samples);
    Ok(Uncertainty {
        translation_mm: sd(&t_samples),
        rotation_deg: [
            rot[0].to_degrees(),
            rot[1].to_degrees(),
            rot[2].to_degrees(),
        ],
        point_mm: sd(&p_samples),
        point_scanner: [centre.x, centre.y, centre.z],
        resamples: t_samples.len(),
    })
}
