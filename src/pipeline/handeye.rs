//! `handeye`: a poses CSV in, every method asked for solved, one typed document out.

use crate::handeye::{
    check_rotations, exclusions, solve_hand_eye, solve_hand_eye_excluding, HandEyeError,
    HandEyeResult, HandEyeSettings, Method, Setup, WEAK_SPREAD_DEG,
};
use crate::io::{read_poses, PosesError};
use crate::schema::{
    Document, HandEyeDoc, HandEyeResidualDoc, HandEyeResultDoc, HandEyeUncertaintyDoc,
    RotationSpreadDoc,
};
use std::path::Path;

/// Why `handeye` or `study --solvers` could not run: bad input (exit 2), or a session whose
/// measurement failed (exit 1, as `calibrate`).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum HandEyeRunError {
    /// The poses file.
    #[error(transparent)]
    File(#[from] PosesError),
    /// The session could not be measured or calibrated.
    #[error(transparent)]
    Session(#[from] Box<super::PipelineError>),
    /// The session's positions lack full poses.
    #[error(transparent)]
    Poses(#[from] PoseBasedError),
    /// The samples cannot determine a result.
    #[error("{path}: {cause}")]
    Samples {
        /// The poses file.
        path: std::path::PathBuf,
        /// Why.
        cause: HandEyeError,
    },
}

/// The document's entry for one method's result.
fn result_doc(r: &HandEyeResult, setup: Setup) -> HandEyeResultDoc {
    let rows = crate::geometry::isometry_rows;
    let (sensor, target) = (Some(rows(&r.sensor)), Some(rows(&r.target)));
    let eye_to_hand = setup == Setup::EyeToHand;
    HandEyeResultDoc {
        method: r.method.name().into(),
        sensor_to_base: if eye_to_hand { sensor } else { None },
        sensor_to_flange: if eye_to_hand { None } else { sensor },
        target_to_flange: if eye_to_hand { target } else { None },
        target_to_base: if eye_to_hand { None } else { target },
        rms_translation_mm: Some(r.rms_translation_mm),
        rms_rotation_deg: Some(r.rms_rotation_deg),
        residuals: r
            .residuals
            .iter()
            .map(|s| HandEyeResidualDoc {
                name: s.name.clone(),
                translation_mm: s.translation_mm,
                rotation_deg: s.rotation_deg,
                used: s.excluded.is_none(),
                reason: s.excluded.clone(),
            })
            .collect(),
        uncertainty: Some(HandEyeUncertaintyDoc {
            translation_mm: r.uncertainty.translation_mm.map(Into::into),
            rotation_deg: r.uncertainty.rotation_deg.map(Into::into),
            resamples: r.uncertainty.resamples,
            note: r.uncertainty.note.clone(),
        }),
        error: None,
    }
}

/// Reads the poses CSV at `path` and solves it for `setup` with each of `methods`; a method
/// whose equations have no solution gets an entry with its `error`. Refuses (typed errors, exit
/// 2) a malformed file, fewer than 3 samples and rotations that cannot determine the result.
pub fn run_handeye(
    path: &Path,
    setup: Setup,
    methods: &[Method],
    settings: &HandEyeSettings,
    convergence: Option<&crate::handeye::ConvergenceSettings>,
) -> Result<HandEyeDoc, HandEyeRunError> {
    let samples = read_poses(path)?;
    handeye_document(path, samples, setup, methods, settings, convergence)
}

/// `samples`, read from `path`, solved for `setup` with each of `methods` (as [`run_handeye`]).
pub fn handeye_document(
    path: &Path,
    samples: Vec<crate::handeye::Sample>,
    setup: Setup,
    methods: &[Method],
    settings: &HandEyeSettings,
    convergence: Option<&crate::handeye::ConvergenceSettings>,
) -> Result<HandEyeDoc, HandEyeRunError> {
    let samples_err = |cause| HandEyeRunError::Samples {
        path: path.to_path_buf(),
        cause,
    };
    let spread = check_rotations(&samples, setup).map_err(samples_err)?;
    let mut warnings = Vec::new();
    if spread.axes_spread_deg < WEAK_SPREAD_DEG {
        warnings.push(format!(
            "the rotation axes of the robot's motions lie within {:.2}° of each other: the rotation about them is poorly determined; add samples turned about other axes",
            spread.axes_spread_deg
        ));
    }
    if let Some(w) = setup_check(&samples, setup, settings) {
        warnings.push(w);
    }
    if let Some(w) = unit_check(&samples) {
        warnings.push(w);
    }
    let excluded = exclusions(&samples, setup, settings);
    let mut results = Vec::new();
    for &method in methods {
        match solve_hand_eye_excluding(&samples, setup, method, settings, &excluded) {
            Ok(r) => {
                let left_out: Vec<&str> = r
                    .residuals
                    .iter()
                    .filter(|s| s.excluded.is_some())
                    .map(|s| s.name.as_str())
                    .collect();
                if !left_out.is_empty() {
                    warnings.push(format!(
                        "{}: left out {} sample(s) that disagree with the rest: {}",
                        method.name(),
                        left_out.len(),
                        left_out.join(", ")
                    ));
                }
                results.push(result_doc(&r, setup));
            }
            Err(e @ HandEyeError::Unsolvable { .. }) => results.push(HandEyeResultDoc {
                method: method.name().into(),
                sensor_to_base: None,
                sensor_to_flange: None,
                target_to_flange: None,
                target_to_base: None,
                rms_translation_mm: None,
                rms_rotation_deg: None,
                residuals: Vec::new(),
                uncertainty: None,
                error: Some(e.to_string()),
            }),
            Err(e) => return Err(samples_err(e)),
        }
    }
    Ok(HandEyeDoc {
        schema: HandEyeDoc::schema(),
        input: path.to_path_buf(),
        setup: setup.name().into(),
        samples: samples.len(),
        rotations: RotationSpreadDoc {
            largest_motion_deg: spread.largest_motion_deg,
            axes_spread_deg: spread.axes_spread_deg,
        },
        results,
        convergence: convergence
            .and_then(|c| convergence_docs(&samples, setup, methods, c, &mut warnings))
            .unwrap_or_default(),
        warnings,
    })
}

/// The convergence curves as documents; `None`, with a warning, when there are too few samples.
fn convergence_docs(
    samples: &[crate::handeye::Sample],
    setup: Setup,
    methods: &[Method],
    c: &crate::handeye::ConvergenceSettings,
    warnings: &mut Vec<String>,
) -> Option<Vec<crate::schema::ConvergenceDoc>> {
    let Some(curves) = crate::handeye::convergence(samples, setup, methods, c) else {
        warnings.push(format!(
            "convergence not studied: {} samples, it needs 5 (3 to solve on, 2 to validate)",
            samples.len()
        ));
        return None;
    };
    let finite = |v: f64| v.is_finite().then_some(v);
    Some(
        curves
            .into_iter()
            .map(|m| crate::schema::ConvergenceDoc {
                method: m.method.name().into(),
                validation: m.validation,
                orderings: c.orderings,
                points: m
                    .points
                    .iter()
                    .map(|p| crate::schema::ConvergencePointDoc {
                        n: p.n,
                        mean_mm: finite(p.mean_mm).filter(|_| p.solved > 0),
                        p95_mm: finite(p.p95_mm),
                        mean_deg: finite(p.mean_deg).filter(|_| p.solved > 0),
                        solved: p.solved,
                    })
                    .collect(),
            })
            .collect(),
    )
}

/// A warning when the samples fit the other setup far better (Park–Martin, RMS translation
/// residual under a third): a wrong `--setup`, or robot poses given as base_to_flange instead of
/// flange_to_base, which is the same mix-up.
fn setup_check(
    samples: &[crate::handeye::Sample],
    setup: Setup,
    settings: &HandEyeSettings,
) -> Option<String> {
    let other = match setup {
        Setup::EyeToHand => Setup::EyeInHand,
        Setup::EyeInHand => Setup::EyeToHand,
    };
    let quick = HandEyeSettings {
        bootstrap: 0,
        ..settings.clone()
    };
    let rms = |s| {
        solve_hand_eye(samples, s, Method::Park, &quick)
            .ok()
            .map(|r| r.rms_translation_mm)
    };
    let (this, that) = (rms(setup)?, rms(other)?);
    (that < this / 3.0).then(|| {
        format!(
            "the samples fit {} far better than {} (RMS residual {that:.4} mm against {this:.4} mm): check --setup, and that the robot poses are flange_to_base (the flange's pose in the base), not its inverse",
            other.name(),
            setup.name()
        )
    })
}

/// Why the pose-based solvers could not run on a session (bad input: exit 2).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PoseBasedError {
    /// Too few positions carry a full pose on both sides.
    #[error("{path}: the pose-based solvers need a robot_pose and the flange's bolt holes (--flange) at 3 or more usable positions; {usable} have both{why}")]
    TooFewPoses {
        /// The manifest.
        path: std::path::PathBuf,
        /// Positions with both.
        usable: usize,
        /// What the others lack.
        why: String,
    },
    /// The samples cannot determine a result.
    #[error("{path}: {cause} (the point fit, without --solver, needs no rotation)")]
    Samples {
        /// The manifest.
        path: std::path::PathBuf,
        /// Why.
        cause: HandEyeError,
    },
}

/// A session's positions as hand-eye samples.
struct SessionSamples {
    samples: Vec<crate::handeye::Sample>,
    /// Each one's scanner TCP (mm).
    tcps: Vec<nalgebra::Point3<f64>>,
    /// The pattern's offset from the robot's x axis (deg).
    roll_offset_deg: f64,
    /// Each one's roll about that offset (deg).
    roll_scatter_deg: Vec<f64>,
}

/// The session's usable positions with a full pose on both sides as hand-eye samples: the
/// robot's flange pose, and the scan's flange pose ([`crate::flange::flange_pose`]) with its
/// 360°/n ambiguity settled by the robot's x axis mapped into the scanner by `point`'s rotation.
fn session_samples(
    m: &super::MeasuredSession,
    point: &crate::geometry::Similarity,
) -> Result<SessionSamples, PoseBasedError> {
    let mut poses = Vec::new();
    let mut refs = Vec::new();
    let mut robot = Vec::new();
    let mut lacking = Vec::new();
    for p in m.positions.iter().filter(|p| p.unusable_reason().is_none()) {
        let Ok(t) = &p.tcp else { continue };
        match (t.bolt_holes, p.robot_rotation) {
            (Some(b), Some(r)) => {
                poses.push(crate::flange::flange_pose(t, &b));
                refs.push(point.rotation.inverse() * (r * nalgebra::Vector3::x()));
                let r = nalgebra::Rotation3::from_matrix_unchecked(r);
                robot.push((
                    p.name.clone(),
                    nalgebra::Isometry3::from_parts(
                        nalgebra::Translation3::from(p.robot_tcp_mm.coords),
                        nalgebra::UnitQuaternion::from_rotation_matrix(&r),
                    ),
                ));
            }
            (b, r) => lacking.push(format!(
                "{} lacks {}",
                p.name,
                match (b, r) {
                    (None, None) => "bolt holes and a robot_pose",
                    (None, _) => "bolt holes",
                    _ => "a robot_pose",
                }
            )),
        }
    }
    if poses.len() < crate::handeye::MIN_SAMPLES {
        return Err(PoseBasedError::TooFewPoses {
            path: m.manifest.clone(),
            usable: poses.len(),
            why: if lacking.is_empty() {
                String::new()
            } else {
                format!(": {}", lacking.join(", "))
            },
        });
    }
    let (offset, scatter) = crate::flange::resolve_rolls(&mut poses, &refs);
    let tcps = poses
        .iter()
        .map(|p| p.pose.translation.vector.into())
        .collect();
    let samples = poses
        .into_iter()
        .zip(robot)
        .map(|(p, (name, r))| crate::handeye::Sample {
            name,
            robot: r,
            sensor: p.pose,
        })
        .collect();
    Ok(SessionSamples {
        samples,
        tcps,
        roll_offset_deg: offset,
        roll_scatter_deg: scatter,
    })
}

/// The pose-based `methods` on the measured session `m` beside its point calibration `cal`
/// (eye-to-hand: the scanner is the sensor, the flange the target): each method's result, its
/// held-out TCP error, and how its rotation and its placement of the TCPs' centroid compare
/// with the point fit's.
pub fn pose_based(
    m: &super::MeasuredSession,
    cal: &crate::calib::Calibration,
    methods: &[Method],
    settings: &HandEyeSettings,
) -> Result<crate::schema::PoseBasedDoc, PoseBasedError> {
    let point = &cal.transform;
    let SessionSamples {
        samples,
        tcps,
        roll_offset_deg: offset,
        roll_scatter_deg: scatter,
    } = session_samples(m, point)?;
    let samples_err = |cause| PoseBasedError::Samples {
        path: m.manifest.clone(),
        cause,
    };
    let spread = check_rotations(&samples, Setup::EyeToHand).map_err(samples_err)?;
    let mut warnings = Vec::new();
    if spread.axes_spread_deg < WEAK_SPREAD_DEG {
        warnings.push(format!(
            "the rotation axes of the robot's motions lie within {:.2}° of each other: the pose-based rotation is poorly determined",
            spread.axes_spread_deg
        ));
    }
    let centroid = tcps
        .iter()
        .fold(nalgebra::Vector3::zeros(), |a, p| a + p.coords)
        / tcps.len() as f64;
    let point_sigma = cal.uncertainty.rotation_deg.map(|v| v.norm());
    let quick = HandEyeSettings {
        bootstrap: 0,
        robust: false,
        ..settings.clone()
    };
    let excluded = exclusions(&samples, Setup::EyeToHand, settings);
    let mut results = Vec::new();
    for &method in methods {
        let r =
            match solve_hand_eye_excluding(&samples, Setup::EyeToHand, method, settings, &excluded)
            {
                Ok(r) => r,
                Err(e) => return Err(samples_err(e)),
            };
        // Held out: each sample's TCP against the solution of the others (the samples the
        // robust exclusion kept).
        let kept: Vec<usize> = (0..samples.len())
            .filter(|&i| r.residuals[i].excluded.is_none())
            .collect();
        let errors: Vec<f64> = kept
            .iter()
            .filter_map(|&i| {
                let others: Vec<crate::handeye::Sample> = kept
                    .iter()
                    .filter(|&&j| j != i)
                    .map(|&j| samples[j].clone())
                    .collect();
                let x = solve_hand_eye(&others, Setup::EyeToHand, method, &quick).ok()?;
                Some(
                    (x.sensor * tcps[i] - samples[i].robot.translation.vector)
                        .coords
                        .norm(),
                )
            })
            .collect();
        let rotation = (r.sensor.rotation.to_rotation_matrix().inverse() * point.rotation)
            .angle()
            .to_degrees();
        let here = r.sensor * nalgebra::Point3::from(centroid);
        let offset_mm = (here - point.apply(&nalgebra::Point3::from(centroid))).norm();
        let agrees = point_sigma
            .zip(r.uncertainty.rotation_deg.map(|v| v.norm()))
            .map(|(a, b)| rotation <= 3.0 * (a * a + b * b).sqrt());
        results.push(crate::schema::PoseMethodDoc {
            result: result_doc(&r, Setup::EyeToHand),
            loo_mean_mm: (!errors.is_empty())
                .then(|| errors.iter().sum::<f64>() / errors.len() as f64),
            rotation_vs_points_deg: Some(rotation),
            offset_vs_points_mm: Some(offset_mm),
            agrees_with_points: agrees,
        });
    }
    Ok(crate::schema::PoseBasedDoc {
        samples: samples.len(),
        rotations: RotationSpreadDoc {
            largest_motion_deg: spread.largest_motion_deg,
            axes_spread_deg: spread.axes_spread_deg,
        },
        roll_offset_deg: offset,
        roll_scatter_rms_deg: (scatter.iter().map(|x| x * x).sum::<f64>() / scatter.len() as f64)
            .sqrt(),
        results,
        warnings,
    })
}

/// True when `text` starts (after comments and blank lines) with a poses header (robot_ and
/// sensor_ columns).
fn looks_like_poses(text: &str) -> bool {
    text.lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .is_some_and(|l| {
            let l = l.to_ascii_lowercase();
            l.contains("robot_x_mm") && l.contains("sensor_x_mm")
        })
}

/// Hand-eye samples from `path`: a poses CSV as it is, or a session (measured with `tcp`,
/// calibrated by points with `cal` to settle each scan's roll) as its full flange poses.
pub fn study_samples(
    path: &Path,
    tcp: &crate::flange::TcpSettings,
    cal: &crate::calib::CalibSettings,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<crate::handeye::Sample>, HandEyeRunError> {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    if looks_like_poses(&text) {
        return Ok(crate::io::parse_poses(path, &text)?);
    }
    let m = super::measure_session(path, tcp, progress).map_err(Box::new)?;
    let calibration = m.calibrate(cal).map_err(Box::new)?;
    Ok(session_samples(&m, &calibration.transform)?.samples)
}

/// A warning when the robot's positions and the sensor's target positions spread over scales
/// more than 20 × apart: a robot exported in metres (or the sensor's), not mm. (The two spreads
/// differ only by lever arms in a consistent set, a few times at most.)
fn unit_check(samples: &[crate::handeye::Sample]) -> Option<String> {
    let spread = |t: &dyn Fn(&crate::handeye::Sample) -> nalgebra::Vector3<f64>| {
        let n = samples.len() as f64;
        let mean = samples
            .iter()
            .fold(nalgebra::Vector3::zeros(), |a, s| a + t(s))
            / n;
        (samples
            .iter()
            .map(|s| (t(s) - mean).norm_squared())
            .sum::<f64>()
            / n)
            .sqrt()
    };
    let robot = spread(&|s| s.robot.translation.vector);
    let sensor = spread(&|s| s.sensor.translation.vector);
    let ratio = robot / sensor;
    (ratio.is_finite() && !(1.0 / 20.0..=20.0).contains(&ratio)).then(|| {
        format!(
            "the robot's positions spread over {robot:.4} and the sensor's target positions over {sensor:.4} (RMS about their means): {ratio:.3e} ×; are both in mm (not one in metres)?"
        )
    })
}
