//! The entry point: samples in, one method's transforms, residuals and standard errors out.

use super::algebra::{log_rotation, motions, nearest_rotation, rot};
use crate::calib::bootstrap::std_dev;
use nalgebra::{Isometry3, Matrix3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Fewest samples any method solves from.
pub const MIN_SAMPLES: usize = 3;

/// Fewest samples the bootstrap estimates standard errors from.
pub const MIN_BOOTSTRAP_SAMPLES: usize = 6;

/// Relative rotations smaller than this (deg) give no rotation axis.
const MIN_MOTION_DEG: f64 = 0.5;

/// Below this spread of the motions' rotation axes (deg) the problem has no unique solution.
pub const DEGENERATE_SPREAD_DEG: f64 = 1.0;

/// Below this spread (deg) the result is poorly determined: a warning.
pub const WEAK_SPREAD_DEG: f64 = 10.0;

/// Where the sensor is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Setup {
    /// Fixed beside the robot, the target on the flange: solves `sensor_to_base`.
    EyeToHand,
    /// On the flange, the target fixed: solves `sensor_to_flange`.
    EyeInHand,
}

impl Setup {
    /// `eye-to-hand` or `eye-in-hand`.
    pub fn name(self) -> &'static str {
        match self {
            Setup::EyeToHand => "eye-to-hand",
            Setup::EyeInHand => "eye-in-hand",
        }
    }

    /// The JSON key of the sensor's transform.
    pub fn sensor_key(self) -> &'static str {
        match self {
            Setup::EyeToHand => "sensor_to_base",
            Setup::EyeInHand => "sensor_to_flange",
        }
    }

    /// The JSON key of the target's transform.
    pub fn target_key(self) -> &'static str {
        match self {
            Setup::EyeToHand => "target_to_flange",
            Setup::EyeInHand => "target_to_base",
        }
    }
}

impl std::str::FromStr for Setup {
    type Err = String;

    fn from_str(s: &str) -> Result<Setup, String> {
        match s.trim().to_ascii_lowercase().replace('_', "-").as_str() {
            "eye-to-hand" => Ok(Setup::EyeToHand),
            "eye-in-hand" => Ok(Setup::EyeInHand),
            _ => Err(format!("expected eye-to-hand or eye-in-hand, found '{s}'")),
        }
    }
}

/// A hand-eye solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Tsai–Lenz 1989 (AX = XB).
    Tsai,
    /// Park–Martin 1994 (AX = XB).
    Park,
    /// Horaud–Dornaika 1995 (AX = XB).
    Horaud,
    /// Andreff–Horaud–Espiau 1999 (AX = XB).
    Andreff,
    /// Daniilidis 1999 (AX = XB).
    Daniilidis,
    /// Shah 2013 (AX = ZB).
    Shah,
    /// Li–Wang–Wu 2010 (AX = ZB).
    Li,
}

impl Method {
    /// Every method, in the order they are reported.
    pub const ALL: [Method; 7] = [
        Method::Tsai,
        Method::Park,
        Method::Horaud,
        Method::Andreff,
        Method::Daniilidis,
        Method::Shah,
        Method::Li,
    ];

    /// Its name on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Method::Tsai => "tsai",
            Method::Park => "park",
            Method::Horaud => "horaud",
            Method::Andreff => "andreff",
            Method::Daniilidis => "daniilidis",
            Method::Shah => "shah",
            Method::Li => "li",
        }
    }

    /// `all`, one method's name or a comma list of them.
    pub fn parse_list(s: &str) -> Result<Vec<Method>, String> {
        if s.trim().eq_ignore_ascii_case("all") {
            return Ok(Method::ALL.to_vec());
        }
        s.split(',')
            .map(|m| {
                m.parse::<Method>()
                    .map_err(|e| e.replace(" or li,", ", li or all,"))
            })
            .collect()
    }

    /// Whether it solves AX = ZB (and so estimates the target's transform itself).
    pub fn robot_world(self) -> bool {
        matches!(self, Method::Shah | Method::Li)
    }
}

impl std::str::FromStr for Method {
    type Err = String;

    fn from_str(s: &str) -> Result<Method, String> {
        let s = s.trim().to_ascii_lowercase();
        Method::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                format!("expected tsai, park, horaud, andreff, daniilidis, shah or li, found '{s}'")
            })
    }
}

/// One sample: the robot's flange pose and the target's pose in the sensor.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Its name.
    pub name: String,
    /// flange_to_base (F → B, mm) as the robot reports it.
    pub robot: Isometry3<f64>,
    /// target_to_sensor (T → S, mm) as the sensor measured it.
    pub sensor: Isometry3<f64>,
}

/// How to solve.
#[derive(Debug, Clone, PartialEq)]
pub struct HandEyeSettings {
    /// Leave out, one at a time, the sample whose deletion residual (under the solution of the
    /// others) exceeds `outlier_factor` × the median. Default on.
    pub robust: bool,
    /// Multiple of the median deletion residual (translation or rotation) beyond which a sample
    /// is an outlier. Default 4.
    pub outlier_factor: f64,
    /// Largest fraction of the samples robust exclusion may leave out. Default 0.25.
    pub max_excluded_fraction: f64,
    /// Bootstrap resamples. Default 200.
    pub bootstrap: usize,
    /// Seed of the bootstrap.
    pub seed: u64,
}

impl Default for HandEyeSettings {
    fn default() -> Self {
        HandEyeSettings {
            robust: true,
            outlier_factor: 4.0,
            max_excluded_fraction: 0.25,
            bootstrap: 200,
            seed: 0,
        }
    }
}

/// Why a hand-eye problem could not be solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum HandEyeError {
    /// Too few samples.
    #[error("{given} samples: hand-eye calibration needs at least {needed}")]
    TooFew {
        /// Samples given.
        given: usize,
        /// Samples needed.
        needed: usize,
    },
    /// The robot's rotations cannot determine the result.
    #[error("the robot's rotations cannot determine the result: {why}; add samples turned about other axes")]
    Degenerate {
        /// What is wrong with them.
        why: String,
    },
    /// The method's equations had no solution.
    #[error("{method}: the equations have no solution for these samples")]
    Unsolvable {
        /// The method's name.
        method: &'static str,
    },
}

impl HandEyeError {
    /// Whether the input, not the solver, is at fault (exit 2).
    pub fn is_input_error(&self) -> bool {
        matches!(
            self,
            HandEyeError::TooFew { .. } | HandEyeError::Degenerate { .. }
        )
    }
}

/// How much the robot's orientations vary over the samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotationSpread {
    /// The largest relative rotation between two samples (deg).
    pub largest_motion_deg: f64,
    /// The largest angle between the rotation axes (as lines) of two relative motions (deg).
    pub axes_spread_deg: f64,
}

/// One sample's part in a solution.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleResidual {
    /// The sample's name.
    pub name: String,
    /// Distance between where this sample puts the target and where the solution does (mm).
    pub translation_mm: f64,
    /// Angle between those two target orientations (deg).
    pub rotation_deg: f64,
    /// Why robust exclusion left it out, if it did.
    pub excluded: Option<String>,
}

/// Bootstrap standard errors, per axis; `None` where not estimated (`note` says why).
#[derive(Debug, Clone, PartialEq)]
pub struct HandEyeUncertainty {
    /// Of the sensor transform's translation (mm).
    pub translation_mm: Option<Vector3<f64>>,
    /// Of its rotation, as a small rotation vector (deg).
    pub rotation_deg: Option<Vector3<f64>>,
    /// Resamples that gave a solution.
    pub resamples: usize,
    /// Why something was not estimated.
    pub note: Option<String>,
}

/// One method's solution.
#[derive(Debug, Clone, PartialEq)]
pub struct HandEyeResult {
    /// The method.
    pub method: Method,
    /// `sensor_to_base` (eye-to-hand) or `sensor_to_flange` (eye-in-hand), mm.
    pub sensor: Isometry3<f64>,
    /// `target_to_flange` (eye-to-hand) or `target_to_base` (eye-in-hand), mm: the method's
    /// own estimate for AX = ZB, the mean over the samples used for AX = XB.
    pub target: Isometry3<f64>,
    /// Every sample, in input order.
    pub residuals: Vec<SampleResidual>,
    /// RMS translation residual of the samples used (mm).
    pub rms_translation_mm: f64,
    /// RMS rotation residual of the samples used (deg).
    pub rms_rotation_deg: f64,
    /// Standard errors of `sensor`.
    pub uncertainty: HandEyeUncertainty,
}

/// The robot side's poses G_i of the AX = XB form (G_i X C_i constant) for `setup`.
fn robot_side(samples: &[&Sample], setup: Setup) -> Vec<Isometry3<f64>> {
    samples
        .iter()
        .map(|s| match setup {
            Setup::EyeToHand => s.robot.inverse(),
            Setup::EyeInHand => s.robot,
        })
        .collect()
}

/// Where sample `s` puts the target under `sensor`: target_to_flange (eye-to-hand) or
/// target_to_base (eye-in-hand).
fn target_of(s: &Sample, sensor: &Isometry3<f64>, setup: Setup) -> Isometry3<f64> {
    match setup {
        Setup::EyeToHand => s.robot.inverse() * sensor * s.sensor,
        Setup::EyeInHand => s.robot * sensor * s.sensor,
    }
}

/// The mean of poses: the nearest rotation to the sum of their rotations, the mean translation.
fn mean_pose(poses: &[Isometry3<f64>]) -> Option<Isometry3<f64>> {
    let n = poses.len() as f64;
    let r = nearest_rotation(&poses.iter().fold(Matrix3::zeros(), |a, p| a + rot(p)))?;
    let t = poses
        .iter()
        .fold(Vector3::zeros(), |a, p| a + p.translation.vector)
        / n;
    Some(super::algebra::isometry(&r, &t))
}

/// Whether every number of `x` is finite.
fn finite(x: &Isometry3<f64>) -> bool {
    x.translation
        .vector
        .iter()
        .chain(x.rotation.coords.iter())
        .all(|v| v.is_finite())
}

/// `method` on `samples` without exclusion: (sensor, target); `None` when it has no solution or
/// its solution is not finite.
pub(super) fn solve_once(
    samples: &[&Sample],
    setup: Setup,
    method: Method,
) -> Option<(Isometry3<f64>, Isometry3<f64>)> {
    solve_raw(samples, setup, method).filter(|(s, t)| finite(s) && finite(t))
}

/// `method` on `samples`, as its equations give it.
fn solve_raw(
    samples: &[&Sample],
    setup: Setup,
    method: Method,
) -> Option<(Isometry3<f64>, Isometry3<f64>)> {
    let c: Vec<Isometry3<f64>> = samples.iter().map(|s| s.sensor).collect();
    if method.robot_world() {
        // A_i X = Z B_i with A_i = target_to_sensor (S←T) and B_i = flange_to_base (eye-to-hand:
        // X = T←F, Z = S←B) or base_to_flange (eye-in-hand: X = T←B, Z = S←F).
        let b: Vec<Isometry3<f64>> = samples
            .iter()
            .map(|s| match setup {
                Setup::EyeToHand => s.robot,
                Setup::EyeInHand => s.robot.inverse(),
            })
            .collect();
        let (x, z) = match method {
            Method::Shah => super::shah::solve(&c, &b)?,
            _ => super::li::solve(&c, &b)?,
        };
        return Some((z.inverse(), x.inverse()));
    }
    let m = motions(&robot_side(samples, setup), &c);
    let sensor = match method {
        Method::Tsai => super::tsai::solve(&m)?,
        Method::Park => super::park::solve(&m)?,
        Method::Horaud => super::horaud::solve(&m)?,
        Method::Andreff => super::andreff::solve(&m)?,
        _ => super::daniilidis::solve(&m)?,
    };
    let targets: Vec<Isometry3<f64>> = samples
        .iter()
        .map(|s| target_of(s, &sensor, setup))
        .collect();
    Some((sensor, mean_pose(&targets)?))
}

/// (translation mm, rotation deg) of sample `s` against the solution.
pub(super) fn residual_of(
    s: &Sample,
    sensor: &Isometry3<f64>,
    target: &Isometry3<f64>,
    setup: Setup,
) -> (f64, f64) {
    let d = target.inverse() * target_of(s, sensor, setup);
    (
        d.translation.vector.norm(),
        log_rotation(&rot(&d)).norm().to_degrees(),
    )
}

/// The spread of the robot's rotations over `samples` for `setup`: refuses fewer than
/// [`MIN_SAMPLES`] samples and rotations that cannot determine the result.
pub fn check_rotations(samples: &[Sample], setup: Setup) -> Result<RotationSpread, HandEyeError> {
    if samples.len() < MIN_SAMPLES {
        return Err(HandEyeError::TooFew {
            given: samples.len(),
            needed: MIN_SAMPLES,
        });
    }
    let refs: Vec<&Sample> = samples.iter().collect();
    let g = robot_side(&refs, setup);
    let mut axes: Vec<(f64, Vector3<f64>)> = Vec::new();
    for i in 0..g.len() {
        for j in i + 1..g.len() {
            let v = log_rotation(&rot(&(g[j].inverse() * g[i])));
            axes.push((v.norm().to_degrees(), v));
        }
    }
    let largest_motion_deg = axes.iter().map(|a| a.0).fold(0.0, f64::max);
    if largest_motion_deg < MIN_MOTION_DEG {
        return Err(HandEyeError::Degenerate {
            why: format!("the flange orientations differ by {largest_motion_deg:.3}° at most"),
        });
    }
    // The largest rotations carry the axes best; 400 of them bound the work.
    axes.retain(|a| a.0 >= MIN_MOTION_DEG);
    axes.sort_by(|a, b| b.0.total_cmp(&a.0));
    axes.truncate(400);
    let mut spread: f64 = 0.0;
    for (k, a) in axes.iter().enumerate() {
        for b in &axes[k + 1..] {
            let cos = (a.1.dot(&b.1) / (a.1.norm() * b.1.norm())).abs().min(1.0);
            spread = spread.max(cos.acos().to_degrees());
        }
    }
    if spread < DEGENERATE_SPREAD_DEG {
        return Err(HandEyeError::Degenerate {
            why: format!(
                "every relative rotation is about one axis (their axes lie within {spread:.3}° of each other)"
            ),
        });
    }
    Ok(RotationSpread {
        largest_motion_deg,
        axes_spread_deg: spread,
    })
}

/// Solves `samples` with `method` for `setup`: robust exclusion ([`find_outliers`], as
/// `settings` says), every sample's residual, bootstrap standard errors. Call
/// [`check_rotations`] first for the input checks; this refuses too few samples too.
pub fn solve_hand_eye(
    samples: &[Sample],
    setup: Setup,
    method: Method,
    settings: &HandEyeSettings,
) -> Result<HandEyeResult, HandEyeError> {
    if samples.len() < MIN_SAMPLES {
        return Err(HandEyeError::TooFew {
            given: samples.len(),
            needed: MIN_SAMPLES,
        });
    }
    let excluded = exclusions(samples, setup, settings);
    solve_hand_eye_excluding(samples, setup, method, settings, &excluded)
}

/// The samples every method leaves out: [`find_outliers`] with `settings.robust`, else none.
pub fn exclusions(
    samples: &[Sample],
    setup: Setup,
    settings: &HandEyeSettings,
) -> Vec<Option<String>> {
    if settings.robust {
        find_outliers(samples, setup, settings)
    } else {
        vec![None; samples.len()]
    }
}

/// [`solve_hand_eye`] with the samples `excluded` (each with why) already chosen, e.g. once by
/// [`find_outliers`] for several methods.
pub fn solve_hand_eye_excluding(
    samples: &[Sample],
    setup: Setup,
    method: Method,
    settings: &HandEyeSettings,
    excluded: &[Option<String>],
) -> Result<HandEyeResult, HandEyeError> {
    if samples.len() < MIN_SAMPLES || excluded.len() != samples.len() {
        return Err(HandEyeError::TooFew {
            given: samples.len(),
            needed: MIN_SAMPLES,
        });
    }
    let unsolvable = HandEyeError::Unsolvable {
        method: method.name(),
    };
    let used: Vec<&Sample> = samples
        .iter()
        .zip(excluded)
        .filter(|(_, e)| e.is_none())
        .map(|(s, _)| s)
        .collect();
    let (sensor, target) = solve_once(&used, setup, method).ok_or(unsolvable)?;
    let residuals: Vec<SampleResidual> = samples
        .iter()
        .zip(excluded)
        .map(|(s, e)| {
            let (t, r) = residual_of(s, &sensor, &target, setup);
            SampleResidual {
                name: s.name.clone(),
                translation_mm: t,
                rotation_deg: r,
                excluded: e.clone(),
            }
        })
        .collect();
    let kept: Vec<&SampleResidual> = residuals.iter().filter(|r| r.excluded.is_none()).collect();
    let rms = |f: fn(&SampleResidual) -> f64| {
        (kept.iter().map(|r| f(r).powi(2)).sum::<f64>() / kept.len() as f64).sqrt()
    };
    let k = Method::ALL.iter().position(|m| *m == method).unwrap_or(0) as u64;
    let uncertainty = bootstrap(
        &used,
        setup,
        method,
        &sensor,
        settings.bootstrap,
        crate::seed::derive_path(settings.seed, &[crate::seed::Stream::HandEye as u64, k]),
    );
    Ok(HandEyeResult {
        method,
        sensor,
        target,
        rms_translation_mm: rms(|r| r.translation_mm),
        rms_rotation_deg: rms(|r| r.rotation_deg),
        residuals,
        uncertainty,
    })
}

/// Residuals below these never count as outliers (mm, deg): rounding, not disagreement.
const RESIDUAL_FLOOR: (f64, f64) = (1e-6, 1e-6);

/// The samples that disagree with the rest, each with why: one at a time, the sample whose
/// deletion residual (its residual under the Park–Martin solution of the others, so that a bad
/// sample cannot hide by pulling the solution towards itself) exceeds `outlier_factor` × the
/// median of them, translation or rotation; at most `max_excluded_fraction` of the samples, and
/// [`MIN_SAMPLES`] always kept. The same samples are left out for every method, so that their
/// results compare; Park–Martin judges because its rotation is the least pulled by one bad
/// sample (Li's linear solution, for one, spreads a 20 mm error over every residual).
pub fn find_outliers(
    samples: &[Sample],
    setup: Setup,
    settings: &HandEyeSettings,
) -> Vec<Option<String>> {
    let mut excluded: Vec<Option<String>> = vec![None; samples.len()];
    let max_excluded = ((settings.max_excluded_fraction * samples.len() as f64).floor() as usize)
        .min(samples.len().saturating_sub(MIN_SAMPLES + 1));
    for _ in 0..max_excluded {
        match worst_outlier(samples, &excluded, setup, settings) {
            Some((i, why)) => excluded[i] = Some(why),
            None => break,
        }
    }
    excluded
}

/// The used sample furthest beyond `outlier_factor` × the median deletion residual, with why;
/// `None` when every one is within.
fn worst_outlier(
    samples: &[Sample],
    excluded: &[Option<String>],
    setup: Setup,
    settings: &HandEyeSettings,
) -> Option<(usize, String)> {
    let used: Vec<usize> = (0..samples.len())
        .filter(|&i| excluded[i].is_none())
        .collect();
    let res: Vec<(usize, f64, f64)> = used
        .iter()
        .filter_map(|&i| {
            let others: Vec<&Sample> = used
                .iter()
                .filter(|&&j| j != i)
                .map(|&j| &samples[j])
                .collect();
            let (sensor, target) = solve_once(&others, setup, Method::Park)?;
            let (t, r) = residual_of(&samples[i], &sensor, &target, setup);
            Some((i, t, r))
        })
        .collect();
    if res.is_empty() {
        return None;
    }
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let mt = median(res.iter().map(|r| r.1).collect()).max(RESIDUAL_FLOOR.0);
    let mr = median(res.iter().map(|r| r.2).collect()).max(RESIDUAL_FLOOR.1);
    let f = settings.outlier_factor;
    let (i, t, r) = res.into_iter().max_by(|a, b| {
        (a.1 / mt)
            .max(a.2 / mr)
            .total_cmp(&(b.1 / mt).max(b.2 / mr))
    })?;
    if t > f * mt {
        Some((
            i,
            format!(
                "translation residual {t:.4} mm without it, more than {f} × the median {mt:.4} mm"
            ),
        ))
    } else if r > f * mr {
        Some((
            i,
            format!("rotation residual {r:.4}° without it, more than {f} × the median {mr:.4}°"),
        ))
    } else {
        None
    }
}

/// Bootstrap standard errors of `base` over the samples `used`.
fn bootstrap(
    used: &[&Sample],
    setup: Setup,
    method: Method,
    base: &Isometry3<f64>,
    resamples: usize,
    seed: u64,
) -> HandEyeUncertainty {
    let n = used.len();
    let none = |note: String| HandEyeUncertainty {
        translation_mm: None,
        rotation_deg: None,
        resamples: 0,
        note: Some(note),
    };
    if n < MIN_BOOTSTRAP_SAMPLES {
        return none(format!(
            "not estimated: {n} samples used, the bootstrap needs at least {MIN_BOOTSTRAP_SAMPLES}"
        ));
    }
    if resamples < 2 {
        return none("not estimated: no bootstrap resamples were asked for".into());
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut t, mut r) = (Vec::new(), Vec::new());
    for _ in 0..resamples {
        let pick: Vec<&Sample> = (0..n).map(|_| used[rng.random_range(0..n)]).collect();
        let mut distinct: Vec<&str> = pick.iter().map(|s| s.name.as_str()).collect();
        distinct.sort_unstable();
        distinct.dedup();
        if distinct.len() < MIN_SAMPLES {
            continue;
        }
        let Some((sensor, _)) = solve_once(&pick, setup, method) else {
            continue;
        };
        t.push(sensor.translation.vector);
        r.push(log_rotation(&rot(&(sensor * base.inverse()))));
    }
    if t.len() < 2 {
        return none(format!(
            "not estimated: only {} of {resamples} resamples could be solved",
            t.len()
        ));
    }
    HandEyeUncertainty {
        translation_mm: Some(std_dev(&t)),
        rotation_deg: Some(std_dev(&r).map(f64::to_degrees)),
        resamples: t.len(),
        note: None,
    }
}
