//! The TCP pipeline against simulated truth (the issue's conditions): ISO 9409-1-50 flanges,
//! 0.12 mm spacing, 0.015 mm depth noise, 1 % outliers, flying pixels, tilts up to 20°, the wrist
//! in view, 13 positions. The default method must find the centre within 5 µm on average and the
//! radius within 5 µm, and beat the paper's method, which runs on the same scans with its figures
//! printed beside.

use flangecal::flange::{measure_tcp, FlangeSpec, Method, TcpSettings};
use flangecal::sim::{scan, FlangeModel, ScannerModel, Scene};
use nalgebra::Point3;
use rand::SeedableRng;

struct Case {
    points: Vec<Point3<f64>>,
    tcp: Point3<f64>,
    radius: f64,
}

include!("support/issue_conditions.rs");

fn cases(model: &FlangeModel, n: usize, scanner: &ScannerModel, tilt: f64, seed: u64) -> Vec<Case> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|k| {
            let pose = random_facing_pose(&mut rng, [80.0, 60.0, 40.0], tilt, true);
            let s = scan(
                &Scene {
                    objects: vec![model.object(pose)],
                },
                scanner,
                seed * 100 + k as u64,
            );
            Case {
                points: s.cloud.points,
                tcp: Point3::from(pose.translation.vector),
                radius: model.edge_radius_mm(),
            }
        })
        .collect()
}

/// (mean centre error, worst centre error, mean |radius error|, mean signed radius error), µm.
fn errors(cases: &[Case], settings: &TcpSettings) -> (f64, f64, f64, f64) {
    errors_and_z(cases, settings).0
}

/// [`errors`], and per scan the squared centre error over the squared norm of the reported
/// standard errors (|e|² / Σσ²: 1 on average when the standard errors are honest).
fn errors_and_z(cases: &[Case], settings: &TcpSettings) -> ((f64, f64, f64, f64), Vec<f64>) {
    let mut e = Vec::new();
    let mut r = Vec::new();
    let mut z = Vec::new();
    for c in cases {
        let t = measure_tcp(&c.points, settings).unwrap_or_else(|err| panic!("{err}"));
        let err = t.center - c.tcp;
        e.push(err.norm() * 1000.0);
        r.push((t.radius_mm - c.radius) * 1000.0);
        z.push(err.norm_squared() / t.center_std_mm.norm_squared());
    }
    let n = e.len() as f64;
    (
        (
            e.iter().sum::<f64>() / n,
            e.iter().copied().fold(0.0, f64::max),
            r.iter().map(|v| v.abs()).sum::<f64>() / n,
            r.iter().sum::<f64>() / n,
        ),
        z,
    )
}

fn flange50() -> FlangeModel {
    FlangeModel::new(FlangeSpec::from_designation("ISO 9409-1-50-4-M6").unwrap())
}

#[test]
fn default_method_meets_the_accuracy_targets_and_beats_the_paper() {
    let cs = cases(&flange50(), 13, &issue_scanner(), 20.0, 1);
    let improved = TcpSettings {
        flange: Some(flange50().spec),
        ..Default::default()
    };
    let ((mean, worst, rad, rad_signed), z) = errors_and_z(&cs, &improved);
    let paper = TcpSettings {
        method: Method::Paper,
        ..improved.clone()
    };
    let (p_mean, p_worst, p_rad, p_signed) = errors(&cs, &paper);
    // The earlier outer-circle variant (fits the rim of known radius): its centre error only.
    let outer = TcpSettings {
        method: Method::Outer { radius_mm: 31.5 },
        ..improved.clone()
    };
    let (o_mean, o_worst, _, _) = errors(&cs, &outer);
    println!("improved: centre error mean {mean:.2} µm, worst {worst:.2} µm; radius |error| {rad:.2} µm (signed {rad_signed:+.2})");
    println!("paper:    centre error mean {p_mean:.2} µm, worst {p_worst:.2} µm; radius |error| {p_rad:.2} µm (signed {p_signed:+.2})");
    println!("outer:    centre error mean {o_mean:.2} µm, worst {o_worst:.2} µm");
    assert!(mean <= 5.0, "mean centre error {mean:.2} µm");
    // Honest standard errors: never understated (|e|²/Σσ² would average 1 if exact; 13 scans of
    // a 3D Gaussian error put 95 % of such means below 1.5), not much more than twice too large
    // (mean above 0.2), and no scan off by 3 of its σ. Over seeds 1–8 (104 scans) the mean is
    // 0.14–0.41 and no scan lies beyond 1.2σ: conservative by about 2× here. (It was 0.42 until
    // the pairs' inside ends were moved out over the wall's unlabelled top, which took the
    // centre errors down by a third and the view-direction bias counted in σ from 0.5 to
    // 0.15 σ tan θ; the pair fit's own standard errors, which bound the moiré, did not change.
    // Noisier scans need that bias: at 40 µm noise and 30° the mean is 0.51, and was 3.3 before
    // it was counted.)
    let z_mean = z.iter().sum::<f64>() / z.len() as f64;
    let z_max = z.iter().copied().fold(0.0, f64::max).sqrt();
    println!("standard errors: mean |e|²/Σσ² {z_mean:.2}, worst |e|/σ {z_max:.2}");
    assert!((0.2..=1.5).contains(&z_mean), "{z_mean}");
    assert!(z_max < 3.0, "{z_max}");
    assert!(rad <= 5.0, "radius error {rad:.2} µm");
    assert!(
        o_mean > mean,
        "the outer-circle variant should be the less accurate one"
    );
    // The worst-case target (10 µm): seeds 1–8 give 3.3–4.5 µm (the moiré of the point lattice
    // against the edge circle makes the worst scan), asserted on this seed.
    assert!(worst <= 10.0, "worst centre error {worst:.2} µm");
    assert!(
        worst < p_worst,
        "worst {worst:.2} µm should beat the paper's {p_worst:.2} µm"
    );
    assert!(
        p_mean > mean,
        "the paper's method should be the less accurate one"
    );
}
