//! The hand-eye solvers against synthetic poses with a known truth: noise-free (every method
//! recovers the transforms to 1e-9 mm and rad), with noise (the bootstrap's standard errors
//! match the error), with an outlier (excluded), degenerate inputs (refused), and against
//! OpenCV's own results on the same noisy poses.

use flangecal::handeye::{
    check_rotations, convergence, solve_hand_eye, ConvergenceSettings, HandEyeError,
    HandEyeSettings, Method, Sample, Setup,
};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// The truth: the sensor's transform and the target's.
struct Truth {
    sensor: Isometry3<f64>,
    target: Isometry3<f64>,
}

fn truth(setup: Setup) -> Truth {
    match setup {
        // sensor_to_base: 1.2 m in front of the robot looking back; target_to_flange: 60 mm out.
        Setup::EyeToHand => Truth {
            sensor: Isometry3::new(
                Vector3::new(1200.0, -150.0, 900.0),
                Vector3::new(0.3, -2.0, 0.4),
            ),
            target: Isometry3::new(Vector3::new(10.0, -5.0, 60.0), Vector3::new(0.05, 0.1, 0.7)),
        },
        // sensor_to_flange: 80 mm off the flange; target_to_base: on the table.
        Setup::EyeInHand => Truth {
            sensor: Isometry3::new(
                Vector3::new(40.0, -80.0, 55.0),
                Vector3::new(0.1, -0.2, 1.2),
            ),
            target: Isometry3::new(
                Vector3::new(700.0, 100.0, -20.0),
                Vector3::new(0.0, 0.1, 2.0),
            ),
        },
    }
}

/// `n` flange poses over the reach, each turned up to `turn_deg` about a random axis from a
/// reference orientation; the sensor's poses from the truth, with noise `noise` (mm, deg) on the
/// sensor side.
fn samples(setup: Setup, n: usize, seed: u64, turn_deg: f64, noise: (f64, f64)) -> Vec<Sample> {
    let t = truth(setup);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let reference = UnitQuaternion::from_scaled_axis(Vector3::new(3.0, 0.2, 0.0));
    let dt = Normal::new(0.0, noise.0.max(1e-300)).unwrap();
    let dr = Normal::new(0.0, noise.1.to_radians().max(1e-300)).unwrap();
    (0..n)
        .map(|k| {
            let axis = Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            )
            .normalize();
            let turn = UnitQuaternion::from_scaled_axis(
                axis * rng.random_range(5.0..turn_deg).to_radians(),
            );
            let robot = Isometry3::from_parts(
                Translation3::new(
                    rng.random_range(400.0..700.0),
                    rng.random_range(-200.0..200.0),
                    rng.random_range(300.0..600.0),
                ),
                turn * reference,
            );
            let exact = match setup {
                Setup::EyeToHand => t.sensor.inverse() * robot * t.target,
                Setup::EyeInHand => t.sensor.inverse() * robot.inverse() * t.target,
            };
            let jitter = Isometry3::new(
                Vector3::from_fn(|_, _| {
                    if noise.0 > 0.0 {
                        dt.sample(&mut rng)
                    } else {
                        0.0
                    }
                }),
                Vector3::from_fn(|_, _| {
                    if noise.1 > 0.0 {
                        dr.sample(&mut rng)
                    } else {
                        0.0
                    }
                }),
            );
            Sample {
                name: format!("s{k:02}"),
                robot,
                sensor: exact * jitter,
            }
        })
        .collect()
}

fn errors(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    let d = a.inverse() * b;
    (d.translation.vector.norm(), d.rotation.angle())
}

#[test]
fn every_method_recovers_noise_free_poses_exactly() {
    for setup in [Setup::EyeToHand, Setup::EyeInHand] {
        let t = truth(setup);
        let s = samples(setup, 8, 1, 60.0, (0.0, 0.0));
        check_rotations(&s, setup).unwrap();
        for method in Method::ALL {
            let r = solve_hand_eye(&s, setup, method, &HandEyeSettings::default()).unwrap();
            let (dt, dr) = errors(&r.sensor, &t.sensor);
            let (tt, tr) = errors(&r.target, &t.target);
            println!(
                "{} {}: sensor {dt:.2e} mm {dr:.2e} rad, target {tt:.2e} mm {tr:.2e} rad",
                setup.name(),
                method.name()
            );
            assert!(
                dt < 1e-9 && dr < 1e-9,
                "{} {}: {dt:e} mm, {dr:e} rad",
                setup.name(),
                method.name()
            );
            assert!(
                tt < 1e-9 && tr < 1e-9,
                "{} {}: target {tt:e} mm, {tr:e} rad",
                setup.name(),
                method.name()
            );
            assert!(r.residuals.iter().all(|x| x.excluded.is_none()));
        }
    }
}

/// The 4 × 4 row-major matrix at `v` as an isometry.
fn isometry_of(v: &serde_json::Value) -> Isometry3<f64> {
    let m: [[f64; 4]; 4] = serde_json::from_value(v.clone()).unwrap();
    let r = nalgebra::Matrix3::from_fn(|i, j| m[i][j]);
    Isometry3::from_parts(
        Translation3::new(m[0][3], m[1][3], m[2][3]),
        UnitQuaternion::from_matrix(&r),
    )
}

#[test]
fn every_method_agrees_with_opencv_on_noisy_poses() {
    // tests/data/handeye: 12 noisy samples per setup (0.2 mm, 0.05° on the sensor side) and what
    // OpenCV 5.1's calibrateHandEye / calibrateRobotWorldHandEye return for them
    // (make_opencv_vectors.py wrote both). Agreement to 1e-6 relative in translation and 1e-6
    // rad in rotation; measured 1e-13..1e-10.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/handeye");
    let cv: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("opencv.json")).unwrap()).unwrap();
    let settings = HandEyeSettings {
        robust: false,
        bootstrap: 0,
        ..HandEyeSettings::default()
    };
    for setup in [Setup::EyeToHand, Setup::EyeInHand] {
        let samples =
            flangecal::io::read_poses(&dir.join(format!("{}.csv", setup.name()))).unwrap();
        for method in Method::ALL {
            let ours = solve_hand_eye(&samples, setup, method, &settings).unwrap();
            let theirs = &cv[setup.name()][method.name()];
            let mut pairs = vec![(ours.sensor, isometry_of(&theirs[setup.sensor_key()]))];
            if method.robot_world() {
                pairs.push((ours.target, isometry_of(&theirs[setup.target_key()])));
            }
            for (a, b) in pairs {
                let dt = (a.translation.vector - b.translation.vector).norm()
                    / b.translation.vector.norm();
                let dr = (a.rotation.inverse() * b.rotation).angle();
                println!(
                    "{} {}: relative translation {dt:.1e}, rotation {dr:.1e} rad",
                    setup.name(),
                    method.name()
                );
                assert!(
                    dt < 1e-6 && dr < 1e-6,
                    "{} {}: {dt:e}, {dr:e} rad",
                    setup.name(),
                    method.name()
                );
            }
        }
    }
}

#[test]
fn the_bootstrap_is_honest_and_an_outlier_is_left_out() {
    // 15 samples with 0.2 mm and 0.05° of sensor noise: over 10 seeds the mean translation error
    // of Park against the truth is within 0.5–2 × the mean norm of its bootstrap standard errors.
    let setup = Setup::EyeToHand;
    let t = truth(setup);
    let (mut err, mut std) = (0.0, 0.0);
    for seed in 0..10 {
        let s = samples(setup, 15, 100 + seed, 60.0, (0.2, 0.05));
        let r = solve_hand_eye(&s, setup, Method::Park, &HandEyeSettings::default()).unwrap();
        err += errors(&r.sensor, &t.sensor).0 / 10.0;
        std += r.uncertainty.translation_mm.unwrap().norm() / 10.0;
    }
    println!("translation error {err:.4} mm, bootstrap σ {std:.4} mm");
    assert!(
        err <= 2.0 * std && err >= 0.5 * std,
        "{err:.4} against {std:.4}"
    );
    // A sample whose sensor pose is 5 or 20 mm off is left out, with the reason, for every
    // method, and every method's result stays within 3 × its own standard error of the truth
    // (measured: 0.64–0.76 mm against σ 0.84–1.2 mm; Li 1.06 mm against 4.7).
    for off in [5.0, 20.0] {
        let mut s = samples(setup, 12, 7, 60.0, (0.2, 0.05));
        s[4].sensor = Isometry3::translation(off, 0.0, 0.0) * s[4].sensor;
        for method in Method::ALL {
            let r = solve_hand_eye(&s, setup, method, &HandEyeSettings::default()).unwrap();
            let out: Vec<&str> = r
                .residuals
                .iter()
                .filter(|x| x.excluded.is_some())
                .map(|x| x.name.as_str())
                .collect();
            assert_eq!(out, ["s04"], "{}: {out:?}", method.name());
            assert!(r.residuals[4]
                .excluded
                .as_ref()
                .unwrap()
                .contains("more than 4 × the median"));
            let (e, sigma) = (
                errors(&r.sensor, &t.sensor).0,
                r.uncertainty.translation_mm.unwrap().norm(),
            );
            assert!(
                e < 3.0 * sigma,
                "{}: {e:.3} mm, σ {sigma:.3}",
                method.name()
            );
        }
    }
}

#[test]
fn degenerate_rotations_and_too_few_samples_are_refused() {
    let setup = Setup::EyeToHand;
    let s = samples(setup, 6, 3, 60.0, (0.0, 0.0));
    assert!(matches!(
        check_rotations(&s[..2], setup),
        Err(HandEyeError::TooFew {
            given: 2,
            needed: 3
        })
    ));
    // Every flange orientation turned about the base z axis only (a SCARA).
    let t = truth(setup);
    let one_axis: Vec<Sample> = (0..6)
        .map(|k| {
            let robot = Isometry3::new(
                Vector3::new(500.0 + 20.0 * k as f64, 10.0 * k as f64, 400.0),
                Vector3::z() * (0.3 * k as f64),
            );
            Sample {
                name: format!("s{k}"),
                robot,
                sensor: t.sensor.inverse() * robot * t.target,
            }
        })
        .collect();
    let e = check_rotations(&one_axis, setup).unwrap_err();
    assert!(e.to_string().contains("about one axis"), "{e}");
    assert!(e.is_input_error());
    // No rotation at all.
    let still: Vec<Sample> = one_axis
        .iter()
        .map(|s| Sample {
            robot: Isometry3::translation(s.robot.translation.x, s.robot.translation.y, 400.0),
            ..s.clone()
        })
        .collect();
    let e = check_rotations(&still, setup).unwrap_err();
    assert!(e.to_string().contains("differ by 0.000° at most"), "{e}");
}

#[test]
fn the_held_out_error_falls_as_samples_are_added() {
    // 20 samples with 0.2 mm and 0.05° of noise, 30 orderings, 5 held out: every method's mean
    // held-out error with all 15 others is under half its error with 3; the same seed gives the
    // same curves; fewer than 5 samples give none.
    let setup = Setup::EyeToHand;
    let s = samples(setup, 20, 11, 60.0, (0.2, 0.05));
    let settings = ConvergenceSettings {
        orderings: 30,
        ..ConvergenceSettings::default()
    };
    let curves = convergence(&s, setup, &Method::ALL, &settings).unwrap();
    for c in &curves {
        let (first, last) = (c.points.first().unwrap(), c.points.last().unwrap());
        println!(
            "{}: n {} {:.3} mm → n {} {:.3} mm",
            c.method.name(),
            first.n,
            first.mean_mm,
            last.n,
            last.mean_mm
        );
        assert_eq!((first.n, last.n, last.solved), (3, 15, 30));
        assert!(last.mean_mm < 0.5 * first.mean_mm, "{}", c.method.name());
    }
    assert_eq!(
        curves,
        convergence(&s, setup, &Method::ALL, &settings).unwrap()
    );
    assert!(convergence(&s[..4], setup, &Method::ALL, &settings).is_none());
}
