//! The setting-ring check against simulated rings (the issue's conditions): bore 39.996 mm,
//! OD 71, width 15, on a table, 0.12 mm spacing, 0.015 mm depth noise, 1 % outliers, flying
//! pixels, tilts up to 20°, five positions. The default method must find every position's mean
//! diameter near the nominal with a repeat spread under 2 µm; the paper's method runs on the
//! same scans with its (much larger) error printed beside.

use flangecal::flange::{Method, TcpSettings};
use flangecal::ring_check::{check_cloud, summarise, RingCheckSettings, RingPosition, Wall};
use flangecal::sim::{facing_pose, scan, RingModel, Scene};
use nalgebra::{Isometry3, Point3, Vector3};
use rand::SeedableRng;

const NOMINAL: f64 = 39.996;

include!("support/issue_conditions.rs");

fn ring_scan(pose: Isometry3<f64>, scan_seed: u64) -> Vec<Point3<f64>> {
    let scene = Scene {
        objects: vec![RingModel::default().object(pose)],
    };
    scan(&scene, &issue_scanner(), scan_seed).cloud.points
}

fn check(points: &[Point3<f64>], k: usize, method: Method) -> RingPosition {
    let settings = RingCheckSettings {
        repeat: 10,
        tcp: TcpSettings {
            method,
            ..TcpSettings::default()
        },
        ..RingCheckSettings::default()
    };
    check_cloud(&format!("p{k}"), points, k, &settings).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn five_simulated_positions_meet_the_accuracy_targets_and_beat_the_paper() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let scans: Vec<(Isometry3<f64>, Vec<Point3<f64>>)> = (0..5)
        .map(|k| {
            let pose = random_facing_pose(&mut rng, [60.0, 40.0, 30.0], 20.0, false);
            (pose, ring_scan(pose, 700 + k))
        })
        .collect();
    let mut improved = Vec::new();
    let mut paper = Vec::new();
    for (k, (pose, pts)) in scans.iter().enumerate() {
        let p = check(pts, k, Method::Improved);
        let q = check(pts, k, Method::Paper);
        let centre_err = (p.center_mean_mm - Point3::from(pose.translation.vector)).norm();
        let wall = match &p.wall {
            Some(Wall::Fitted(w)) => format!(
                "wall {:+.1} ± {:.1} µm",
                (w.diameter_mm - NOMINAL) * 1e3,
                w.diameter_std_mm * 1e3
            ),
            _ => "wall not in view".into(),
        };
        println!(
            "position {k}: improved {:+.1} µm (std {:.2} µm, centre {:.1} µm), paper {:+.1} µm (std {:.2} µm), {wall}",
            p.diameter_error_mm * 1e3,
            p.diameter_std_mm * 1e3,
            centre_err * 1e3,
            q.diameter_error_mm * 1e3,
            q.diameter_std_mm * 1e3,
        );
        assert!(p.quality.ok, "{:?}", p.quality.reasons);
        assert!(
            p.diameter_std_mm < 0.002,
            "repeat spread {} mm",
            p.diameter_std_mm
        );
        assert!(
            centre_err < 0.010,
            "bore centre {centre_err} mm from the truth"
        );
        if let Some(Wall::Fitted(w)) = &p.wall {
            assert!(
                (w.diameter_mm - NOMINAL).abs() < 0.02,
                "wall diameter {}",
                w.diameter_mm
            );
        }
        improved.push(p);
        paper.push(q);
    }
    let mean_abs = |v: &[RingPosition]| {
        v.iter().map(|p| p.diameter_error_mm.abs()).sum::<f64>() / v.len() as f64
    };
    let worst = improved
        .iter()
        .map(|p| p.diameter_error_mm.abs())
        .fold(0.0, f64::max);
    println!(
        "improved: mean |error| {:.1} µm, worst {:.1} µm; paper: mean |error| {:.1} µm",
        mean_abs(&improved) * 1e3,
        worst * 1e3,
        mean_abs(&paper) * 1e3
    );
    // The target: every position within 5 µm (this set: worst 2.6 µm; two other simulated sets
    // of five, seeds 1 and 3 of `simulate --kind ring --spacing 0.12`: worst 1.1 and 3.8 µm).
    assert!(
        mean_abs(&improved) <= 0.005,
        "mean |error| {} mm",
        mean_abs(&improved)
    );
    assert!(worst <= 0.005, "worst position {worst} mm");
    assert!(
        paper.iter().all(|q| q.diameter_error_mm > 0.03),
        "the paper's ring runs large"
    );
    let settings = RingCheckSettings::default();
    let verdict = summarise(improved, Vec::new(), &settings, false);
    assert!(verdict.pass);
    assert!(!summarise(paper, Vec::new(), &settings, false).pass);
}

#[test]
fn several_scans_of_one_position_give_the_scan_to_scan_repeatability() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let pose = random_facing_pose(&mut rng, [60.0, 40.0, 30.0], 20.0, false);
    let positions: Vec<RingPosition> = (0..4)
        .map(|k| check(&ring_scan(pose, 900 + k as u64), k, Method::Improved))
        .collect();
    let check = summarise(positions, Vec::new(), &RingCheckSettings::default(), true);
    let s = check.scan_to_scan.expect("scan-to-scan figures");
    println!(
        "scan to scan: Ø {:.4} ± {:.4} mm, centre ± {:.4} {:.4} {:.4} mm",
        s.diameter.mean, s.diameter.std, s.center[0].std, s.center[1].std, s.center[2].std
    );
    assert_eq!(s.scans, 4);
    // New noise, same lattice: the scans differ by noise only, a few µm.
    assert!(
        s.diameter.std > 0.0 && s.diameter.std < 0.004,
        "{}",
        s.diameter.std
    );
    assert!(s.center.iter().all(|c| c.std < 0.004));
    assert!((s.diameter.mean - NOMINAL).abs() < 0.006);
}

#[test]
fn the_same_seed_gives_the_same_result_and_the_wall_needs_a_view_into_the_bore() {
    let head_on = facing_pose(Vector3::new(5.0, -3.0, 760.0), 0.0, Vector3::x(), 0.0);
    let pts = ring_scan(head_on, 3);
    let a = check(&pts, 0, Method::Improved);
    let b = check(&pts, 0, Method::Improved);
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
    match &a.wall {
        Some(Wall::NotSeen { reason }) => assert!(!reason.is_empty()),
        other => panic!("a head-on scan shows no wall: {other:?}"),
    }
}

#[test]
fn a_ring_seen_straight_on_with_mixed_edge_pixels_states_its_doubt() {
    // 90 % of the pixels at depth jumps mixed, rings nearly facing the scanner (tilts up to 5°):
    // the bore wall lies past the incidence limit and returns nothing, so next to it only the
    // face's side of the jump is mixed, and a pair across such pixels puts the edge half a pixel
    // out. The diameters come out too large: here +5.7 to +20.9 µm, and +5.2 µm mean, up to +18,
    // over ten scans of `simulate --kind ring --flying 0.9`; the standard errors from the pairs
    // alone were 2.1–2.6 µm here (mean |e|²/σ² 30.6; 18 on those ten). What taking the edge
    // between the last mixed pixel and the empty node would do is now in the standard errors
    // (moving it put a flange 109 µm off, see docs/TUNING.md): here 21–57 µm, mean |e|²/σ²
    // 0.16, the diameters unchanged — honest but larger than need be. The target (errors within
    // 5 µm) is not met.
    let scanner = flangecal::sim::ScannerModel {
        flying_probability: 0.9,
        ..issue_scanner()
    };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let mut z = Vec::new();
    for k in 0..6 {
        let pose = random_facing_pose(&mut rng, [60.0, 40.0, 30.0], 5.0, false);
        let scene = Scene {
            objects: vec![RingModel::default().object(pose)],
        };
        let points = scan(&scene, &scanner, 900 + k).cloud.points;
        let t = flangecal::flange::measure_tcp(&points, &TcpSettings::default()).unwrap();
        let (e, sd) = (t.diameter_mm - NOMINAL, 2.0 * t.radius_std_mm);
        println!(
            "scan {k}: diameter {:+.1} µm, standard error {:.1} µm, gate {}",
            e * 1e3,
            sd * 1e3,
            t.quality.ok
        );
        assert_eq!(t.edge.name.name(), "lattice");
        z.push((e / sd).powi(2));
    }
    let mean = z.iter().sum::<f64>() / z.len() as f64;
    println!("mean |e|²/σ² {mean:.2}");
    assert!(mean <= 1.0, "mean |e|²/σ² {mean:.2}");
}
