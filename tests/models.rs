//! The calibration models against simulated pairs with a known truth: 13 positions spread over
//! the scanner's 260 × 215 × 140 mm volume at 760 mm, the robot's reported TCP with σ 0.02 mm
//! per axis, the scanner's with 3 µm; a rigid truth, alone or with a systematic robot error
//! (`sim::RobotError`: the sag model, an affine field). "Error against the truth" is the mean
//! distance between where the calibration and the truth put 1,000 points of the volume;
//! the noise floor is the rigid fit's on the same positions and noise without the systematic
//! error.

use flangecal::calib::{calibrate, CalibSettings, Correspondence, ModelChoice, ModelKind};
use flangecal::sim::RobotError;
use nalgebra::{Isometry3, Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// The true scanner_to_base: the scanner 1.2 m in front of the robot, looking back at it.
fn truth() -> Isometry3<f64> {
    Isometry3::new(
        Vector3::new(900.0, -300.0, 1100.0),
        Vector3::new(2.2, 0.3, -0.4),
    )
}

fn volume_points(rng: &mut ChaCha8Rng, n: usize) -> Vec<Point3<f64>> {
    (0..n)
        .map(|_| {
            Point3::new(
                rng.random_range(-130.0..130.0),
                rng.random_range(-107.5..107.5),
                rng.random_range(690.0..830.0),
            )
        })
        .collect()
}

/// 13 pairs of seed `seed`: the same positions and noise whatever `error`.
fn pairs(seed: u64, error: RobotError) -> Vec<Correspondence> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let robot = Normal::new(0.0, 0.02).unwrap();
    let scanner = Normal::new(0.0, 0.003).unwrap();
    let t = truth();
    volume_points(&mut rng, 13)
        .into_iter()
        .enumerate()
        .map(|(k, s)| {
            let base = t * s;
            let noise = |d: &Normal<f64>, rng: &mut ChaCha8Rng| {
                Vector3::new(d.sample(rng), d.sample(rng), d.sample(rng))
            };
            let reported = base + noise(&robot, &mut rng) + error.at(&base);
            Correspondence::new(format!("p{k:02}"), s + noise(&scanner, &mut rng), reported)
        })
        .collect()
}

fn settings(model: ModelChoice) -> CalibSettings {
    CalibSettings {
        model,
        // The systematic errors below reach 0.1 mm: the outlier limit stays above them.
        robot_repeatability_mm: 0.05,
        accept_inconsistent: true,
        bootstrap: 50,
        ..CalibSettings::default()
    }
}

/// Mean distance (mm) between where `cal` and the truth with `error` put points of the volume.
fn error_against_truth(cal: &flangecal::calib::Calibration, error: RobotError) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(12345);
    let pts = volume_points(&mut rng, 1000);
    pts.iter()
        .map(|p| {
            let b = truth() * p;
            (cal.mapping.apply(p) - (b + error.at(&b))).norm()
        })
        .sum::<f64>()
        / pts.len() as f64
}

#[test]
fn auto_keeps_rigid_without_a_systematic_error() {
    let kept: Vec<ModelKind> = (0..20)
        .map(|seed| {
            calibrate(&pairs(seed, RobotError::None), &settings(ModelChoice::Auto))
                .unwrap()
                .mapping
                .name
        })
        .collect();
    let rigid = kept.iter().filter(|k| **k == ModelKind::Rigid).count();
    println!("auto chose {kept:?}");
    assert!(rigid >= 19, "rigid in {rigid} of 20 seeds");
}

#[test]
fn auto_follows_a_systematic_robot_error_that_rigid_cannot() {
    // Errors of a size the 13 positions can resolve against σ 0.02 mm (the simulator's default
    // sag, 0.1 mm at 1 m, moves the volume's points by less than the noise floor).
    let cases = [
        ("sag 0.5 mm at 1 m", RobotError::Sag { mm_at_1m: 0.5 }),
        (
            "affine 0.5 mm per metre",
            RobotError::Affine {
                matrix: [[5e-4, -2e-4, 0.0], [1e-4, -4e-4, 2e-4], [-2e-4, 3e-4, 5e-4]],
                offset_mm: [0.0; 3],
            },
        ),
    ];
    let seeds = 10;
    for (what, error) in cases {
        // Per seed: the noise floor of the model auto chose (that model fitted to the same
        // positions and noise without the systematic error) and of rigid.
        let (mut auto_floor, mut rigid_floor, mut auto, mut rigid) = (0.0, 0.0, 0.0, 0.0);
        let mut chosen = Vec::new();
        for seed in 0..seeds {
            let (clean, p) = (pairs(seed, RobotError::None), pairs(seed, error));
            let fit = |pairs: &[Correspondence], m| calibrate(pairs, &settings(m)).unwrap();
            let a = fit(&p, ModelChoice::Auto);
            let kind = a.mapping.name;
            chosen.push(kind);
            auto += error_against_truth(&a, error);
            auto_floor +=
                error_against_truth(&fit(&clean, ModelChoice::Fixed(kind)), RobotError::None);
            let r = ModelChoice::Fixed(ModelKind::Rigid);
            rigid += error_against_truth(&fit(&p, r), error);
            rigid_floor += error_against_truth(&fit(&clean, r), RobotError::None);
        }
        let n = seeds as f64;
        let (auto, auto_floor, rigid, rigid_floor) =
            (auto / n, auto_floor / n, rigid / n, rigid_floor / n);
        println!(
            "{what}: auto chose {chosen:?}; auto {auto:.4} mm (its floor {auto_floor:.4}), rigid {rigid:.4} mm (its floor {rigid_floor:.4})"
        );
        assert!(
            chosen.iter().all(|k| *k != ModelKind::Rigid),
            "{what}: {chosen:?}"
        );
        assert!(
            auto <= 1.2 * auto_floor,
            "{what}: auto {auto:.4} against its floor {auto_floor:.4}"
        );
        assert!(
            rigid > 1.2 * rigid_floor,
            "{what}: rigid {rigid:.4} against its floor {rigid_floor:.4}"
        );
    }
}

#[test]
fn a_similarity_that_auto_chooses_is_fitted_as_one() {
    // A scanner scale error of 500 ppm and no noise: auto takes similarity (the simplest model
    // that follows it), and the calibration maps with the scale, not with the rigid fit.
    let t = truth();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let pairs: Vec<Correspondence> = volume_points(&mut rng, 13)
        .into_iter()
        .enumerate()
        .map(|(k, s)| {
            Correspondence::new(format!("p{k:02}"), s, t * Point3::from(s.coords * 1.0005))
        })
        .collect();
    let cal = calibrate(&pairs, &settings(ModelChoice::Auto)).unwrap();
    assert_eq!(cal.mapping.name, ModelKind::Similarity);
    let worst = cal
        .pairs
        .iter()
        .map(|p| p.residual_mm.norm())
        .fold(0.0, f64::max);
    assert!(worst < 1e-6, "{worst} mm");
}
