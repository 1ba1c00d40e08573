//! The faces' normals fitted with the points (`--orientation on`) against simulated pairs with a
//! known truth: positions over the scanner's volume, the robot's TCP with σ 0.02 mm per axis and
//! its flange z axis with 0.01° or 0.02° of angular noise per axis, the scanner's TCP with 3 µm,
//! the face normal tilted up to 20° from the scanner axis. The rotation error against the truth
//! with the directions and without, over 20 seeds, for 4 and for 13 positions.

use flangecal::calib::{calibrate, CalibSettings, Correspondence, Orientation};
use nalgebra::{Isometry3, Point3, Rotation3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

fn truth() -> Isometry3<f64> {
    Isometry3::new(
        Vector3::new(900.0, -300.0, 1100.0),
        Vector3::new(2.2, 0.3, -0.4),
    )
}

/// A unit vector turned from `v` by a random small rotation of σ `sigma_deg` per axis.
fn jitter(v: Vector3<f64>, sigma_deg: f64, rng: &mut ChaCha8Rng) -> Vector3<f64> {
    let d = Normal::new(0.0, sigma_deg.to_radians()).unwrap();
    let axis = Vector3::new(d.sample(rng), d.sample(rng), d.sample(rng));
    Rotation3::new(axis) * v
}

fn pairs(n: usize, seed: u64, dir_sigma_deg: f64) -> Vec<Correspondence> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let robot = Normal::new(0.0, 0.02).unwrap();
    let scanner = Normal::new(0.0, 0.003).unwrap();
    let t = truth();
    (0..n)
        .map(|k| {
            let s = Point3::new(
                rng.random_range(-130.0..130.0),
                rng.random_range(-107.5..107.5),
                rng.random_range(690.0..830.0),
            );
            // The face faces the scanner (−z), tilted up to 20° about a random horizontal axis.
            let tilt = rng.random_range(0.0..20f64).to_radians();
            let az = rng.random_range(0.0..std::f64::consts::TAU);
            let normal = UnitQuaternion::from_axis_angle(
                &nalgebra::Unit::new_normalize(Vector3::new(az.cos(), az.sin(), 0.0)),
                tilt,
            ) * -Vector3::z();
            let noise = |d: &Normal<f64>, rng: &mut ChaCha8Rng| {
                Vector3::new(d.sample(rng), d.sample(rng), d.sample(rng))
            };
            let z_axis = jitter(t.rotation * normal, dir_sigma_deg, &mut rng);
            Correspondence {
                name: format!("p{k:02}"),
                scanner: s + noise(&scanner, &mut rng),
                robot: t * s + noise(&robot, &mut rng),
                scanner_std_mm: None,
                normals: Some([normal, z_axis]),
            }
        })
        .collect()
}

/// Mean rotation error (deg) against the truth over 20 seeds with directions of noise
/// `dir_sigma_deg`, weighted by `given` σ (deg) or by the estimated one; and the mean σ used.
fn rotation_error_deg(
    n: usize,
    dir_sigma_deg: f64,
    given: Option<f64>,
    orientation: Orientation,
) -> (f64, f64) {
    let settings = CalibSettings {
        orientation,
        orientation_sigma_deg: given,
        bootstrap: 20,
        ..CalibSettings::default()
    };
    let (mut err, mut sigma) = (0.0, 0.0);
    for seed in 0..20 {
        let cal = calibrate(&pairs(n, seed, dir_sigma_deg), &settings).unwrap();
        err += (cal.transform.rotation.inverse() * truth().rotation.to_rotation_matrix())
            .angle()
            .to_degrees()
            / 20.0;
        sigma += cal.orientation.unwrap().sigma_deg / 20.0;
    }
    (err, sigma)
}

#[test]
fn the_directions_cut_the_rotation_error_of_few_positions_and_do_not_hurt_many() {
    // (positions, direction noise in deg, largest ratio with / without): the 0.6 asked for
    // holds with 0.01° of direction noise (measured 0.51 and 0.55); with 0.02° four positions
    // gain less (measured 0.69).
    for (n, sigma, limit) in [
        (4, 0.01, 0.6),
        (13, 0.01, 1.0),
        (4, 0.02, 0.75),
        (13, 0.02, 1.0),
    ] {
        let (with, _) = rotation_error_deg(n, sigma, Some(sigma), Orientation::On);
        let (without, _) = rotation_error_deg(n, sigma, Some(sigma), Orientation::Off);
        println!("{n} positions, {sigma}°: rotation error {with:.5}° with the directions, {without:.5}° without");
        assert!(
            with <= limit * without,
            "{n}, {sigma}°: {with:.5}° against {without:.5}°"
        );
    }
}

#[test]
fn the_directions_sigma_estimated_from_their_residuals_gains_as_much() {
    // No σ given (the default): variance component estimation finds the directions' noise
    // from their residuals, and auto fits with them. The estimate's mean over 20 seeds is
    // within 0.7–1.3 × the truth, and the rotation error gains as with the true σ given.
    for (n, sigma, limit) in [
        (4, 0.01, 0.6),
        (13, 0.01, 1.0),
        (4, 0.02, 0.75),
        (13, 0.02, 1.0),
    ] {
        let (with, estimated) = rotation_error_deg(n, sigma, None, Orientation::Auto);
        let (without, _) = rotation_error_deg(n, sigma, None, Orientation::Off);
        println!("{n} positions, {sigma}°: σ estimated {estimated:.4}°; rotation error {with:.5}° with the directions, {without:.5}° without");
        assert!(
            (0.7 * sigma..=1.3 * sigma).contains(&estimated),
            "{n}, {sigma}°: σ estimated {estimated:.4}°"
        );
        assert!(
            with <= limit * without,
            "{n}, {sigma}°: {with:.5}° against {without:.5}°"
        );
    }
}

#[test]
fn the_bootstrap_refits_with_the_directions_and_stays_honest() {
    // With the directions the rotation's standard error shrinks with the rotation's error: over
    // 20 seeds of 13 positions (0.01° axis noise) the mean error against the truth stays within
    // 0.5–2 × the mean norm of the bootstrap's per-axis standard errors.
    let settings = CalibSettings {
        orientation: Orientation::On,
        orientation_sigma_deg: Some(0.01),
        bootstrap: 200,
        ..CalibSettings::default()
    };
    let (mut err, mut std) = (0.0, 0.0);
    for seed in 0..20 {
        let cal = calibrate(&pairs(13, seed, 0.01), &settings).unwrap();
        err += (cal.transform.rotation.inverse() * truth().rotation.to_rotation_matrix())
            .angle()
            .to_degrees()
            / 20.0;
        std += cal.uncertainty.rotation_deg.unwrap().norm() / 20.0;
    }
    println!("rotation error {err:.5}°, bootstrap σ {std:.5}°");
    assert!(
        err <= 2.0 * std && err >= 0.5 * std,
        "{err:.5}° against σ {std:.5}°"
    );
}

#[test]
fn on_without_robot_axes_is_refused_and_auto_falls_back_with_a_warning() {
    let mut p = pairs(6, 1, 0.02);
    p[2].normals = None;
    let on = CalibSettings {
        orientation: Orientation::On,
        ..CalibSettings::default()
    };
    let e = calibrate(&p, &on).unwrap_err();
    assert!(
        e.to_string()
            .contains("1 of the 6 positions used have no robot_z_axis"),
        "{e}"
    );
    // Axes that disagree by 1° are left out by auto, which says so.
    let mut q = pairs(6, 1, 0.02);
    for c in &mut q {
        let n = c.normals.unwrap();
        c.normals = Some([n[0], Rotation3::new(Vector3::new(0.0175, 0.0, 0.0)) * n[1]]);
    }
    let auto = CalibSettings {
        orientation: Orientation::Auto,
        ..CalibSettings::default()
    };
    let cal = calibrate(&q, &auto).unwrap();
    let o = cal.orientation.unwrap();
    assert!(!o.used && o.normal_rms_deg > 0.9, "{o:?}");
    assert!(
        cal.warnings
            .iter()
            .any(|w| w.contains("orientation left out")),
        "{:?}",
        cal.warnings
    );
    // With a scale, auto leaves the directions out and says why.
    let scaled = CalibSettings {
        orientation: Orientation::Auto,
        with_scale: true,
        ..CalibSettings::default()
    };
    let cal = calibrate(&pairs(6, 1, 0.02), &scaled).unwrap();
    assert!(!cal.orientation.unwrap().used);
    assert!(
        cal.warnings
            .iter()
            .any(|w| w.contains("a scale was fitted")),
        "{:?}",
        cal.warnings
    );
}
