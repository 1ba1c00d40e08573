//! The TCP pipeline on the issue's hard cases (a table larger than the face in view, a quarter of
//! the face occluded, 5 % outliers, an ISO 9409-1-31.5 flange at 35° tilt): the centre within
//! 10 µm, or a quality failure that says why; its invariance under rigid motions far from the
//! origin; a nearer plate with a hole of the centring hole's size, told from the flange by the
//! bolt-hole pattern; and clear failures for inputs that hold no flange.

use flangecal::flange::{measure_tcp, EdgeChoice, FlangeSpec, TcpError, TcpSettings};
use flangecal::sim::{background_plane, facing_pose, scan, FlangeModel, ScannerModel, Scene};
use nalgebra::{Isometry3, Point3, Vector3};
use rand::{RngExt, SeedableRng};

fn pose(at: Vector3<f64>, tilt_deg: f64, axis: Vector3<f64>, spin: f64) -> Isometry3<f64> {
    facing_pose(at, tilt_deg.to_radians(), axis, spin)
}

include!("support/issue_conditions.rs");

/// Centre error (µm) or the gate's failed checks.
fn outcome(
    model: &FlangeModel,
    scene: &Scene,
    p: &Isometry3<f64>,
    sc: &ScannerModel,
) -> Result<f64, Vec<String>> {
    outcome_with(model, scene, p, sc, EdgeChoice::Auto)
}

/// [`outcome`] with the edge method `edge`.
fn outcome_with(
    model: &FlangeModel,
    scene: &Scene,
    p: &Isometry3<f64>,
    sc: &ScannerModel,
    edge: EdgeChoice,
) -> Result<f64, Vec<String>> {
    let s = scan(scene, sc, 7);
    let settings = TcpSettings {
        flange: Some(model.spec.clone()),
        edge,
        ..Default::default()
    };
    let t = measure_tcp(&s.cloud.points, &settings).map_err(|e| vec![e.to_string()])?;
    let err = (t.center - Point3::from(p.translation.vector)).norm() * 1000.0;
    if t.quality.ok {
        Ok(err)
    } else {
        Err(t.quality.reasons)
    }
}

fn flange(d: &str) -> FlangeModel {
    FlangeModel::new(FlangeSpec::from_designation(d).unwrap())
}

/// A pose 750 mm from the scanner, 20 mm right and 15 mm down, tilted 15°.
fn tilted_at_750() -> Isometry3<f64> {
    pose(
        Vector3::new(20.0, -15.0, 750.0),
        15.0,
        Vector3::new(1.0, 0.4, 0.0),
        0.3,
    )
}

#[test]
fn a_table_larger_than_the_face_is_not_taken_for_it() {
    let m = flange("50");
    let p = tilted_at_750();
    let scene = Scene {
        objects: vec![m.object(p), background_plane(810.0, 400.0)],
    };
    let err = outcome(&m, &scene, &p, &issue_scanner()).expect("measured");
    println!("table in view: centre error {err:.2} µm");
    assert!(err <= 10.0, "{err:.2} µm");
    // Its picture greys the table around the face (decimated to at most MAX_OTHERS points).
    let settings = TcpSettings {
        flange: Some(m.spec.clone()),
        ..Default::default()
    };
    let t = measure_tcp(&scan(&scene, &issue_scanner(), 7).cloud.points, &settings).unwrap();
    let kept = t.debug.others.len();
    assert!(
        kept > 1000 && kept <= flangecal::flange::tcp::MAX_OTHERS,
        "{kept}"
    );
    let svg = flangecal::report::face_plot::face_plot_svg(
        &t,
        "table.ply",
        None,
        flangecal::report::face_plot::PLOT_CELLS,
    );
    let others = svg
        .split(r#"class="others""#)
        .nth(1)
        .expect("the others drawn");
    let cells = others[..others.find("/>").unwrap()].matches("h0").count();
    assert!(cells > 1000, "{cells} grey cells");
}

/// A flat plate with a 31.5 mm hole (the centring hole's size) and no bolt holes, 40 mm nearer
/// the scanner than the flange and beside it: on a 0.12 mm grid at z = 710 mm about (85, −15).
fn decoy_plate() -> Vec<Point3<f64>> {
    let mut out = Vec::new();
    for i in -230..=230 {
        for j in -230..=230 {
            let (x, y) = (i as f64 * 0.12, j as f64 * 0.12);
            if (15.75..=27.0).contains(&x.hypot(y)) {
                out.push(Point3::new(85.0 + x, -15.0 + y, 710.0));
            }
        }
    }
    out
}

#[test]
fn a_nearer_plate_with_a_centring_sized_hole_is_told_from_the_flange_by_its_bolt_holes() {
    let m = flange("50");
    let p = tilted_at_750();
    let scene = Scene {
        objects: vec![m.object(p)],
    };
    let mut points = scan(&scene, &issue_scanner(), 7).cloud.points;
    points.extend(decoy_plate());
    let truth = Point3::from(p.translation.vector);
    // Without the nominal flange the nearest plane with such a hole is taken, and said so.
    let blind = measure_tcp(&points, &TcpSettings::default()).expect("measured");
    println!("without --flange: {:?} {:?}", blind.center, blind.warnings);
    assert!(
        blind
            .warnings
            .iter()
            .any(|w| w.contains("2 planes have a hole of about 15.")),
        "{:?}",
        blind.warnings
    );
    // With it, the bolt-hole pattern picks the flange.
    let settings = TcpSettings {
        flange: Some(m.spec.clone()),
        ..Default::default()
    };
    let t = measure_tcp(&points, &settings).expect("measured");
    let err = (t.center - truth).norm() * 1000.0;
    let b = t.bolt_holes.expect("bolt holes judged");
    println!(
        "with the flange: centre error {err:.2} µm, bolt holes {b:?}, planes {:?}",
        t.planes.iter().map(|p| &p.verdict).collect::<Vec<_>>()
    );
    assert!(t.quality.ok && err <= 10.0, "{err:.2} µm, {:?}", t.quality);
    assert_eq!((b.found, b.expected), (4, 4));
    // The bolt holes' fitted centres place the flange's x axis, modulo the pattern's 90°
    // symmetry (measured: 0.002°).
    let (x, n) = (p.rotation * Vector3::x(), t.normal);
    let measured = b.x_axis;
    let turn = x
        .cross(&measured)
        .dot(&n)
        .atan2(x.dot(&measured))
        .to_degrees();
    let off = (turn + 45.0).rem_euclid(90.0) - 45.0;
    println!("flange x axis off by {off:.3}° (mod 90°)");
    assert!(off.abs() < 0.05, "x axis turned {turn:.3}° from the truth");
    assert_eq!(b.fitted, 4);
    assert!(t.warnings.is_empty(), "{:?}", t.warnings);
    assert!(
        t.planes
            .iter()
            .any(|p| p.verdict.contains("0 of its 4 bolt holes")),
        "{:?}",
        t.planes
    );
}

#[test]
fn five_percent_outliers() {
    let m = flange("50");
    let p = pose(
        Vector3::new(-40.0, 25.0, 770.0),
        12.0,
        Vector3::new(0.2, 1.0, 0.0),
        1.1,
    );
    let err = outcome(
        &m,
        &Scene {
            objects: vec![m.object(p)],
        },
        &p,
        &issue_scanner_with_outliers(0.05),
    )
    .expect("measured");
    println!("5 % outliers: centre error {err:.2} µm");
    assert!(err <= 10.0, "{err:.2} µm");
}

/// An ISO 9409-1-50 flange with a quarter of its face hidden, and its pose.
fn occluded_quarter() -> (FlangeModel, Isometry3<f64>) {
    let mut m = flange("50");
    m.occluded_sector_rad = Some((0.0, std::f64::consts::FRAC_PI_2));
    let p = pose(
        Vector3::new(10.0, 10.0, 760.0),
        10.0,
        Vector3::new(1.0, -0.3, 0.0),
        0.0,
    );
    (m, p)
}

#[test]
fn a_quarter_of_the_face_occluded_fails_the_gate_naming_the_coverage() {
    let (m, p) = occluded_quarter();
    // Both edge methods: the boundary method's coverage bins are wider (its samples are a bin
    // apart), which must not let a hidden quarter through.
    for edge in [EdgeChoice::Auto, EdgeChoice::Boundary] {
        match outcome_with(
            &m,
            &Scene {
                objects: vec![m.object(p)],
            },
            &p,
            &issue_scanner(),
            edge,
        ) {
            Ok(err) => {
                panic!("{edge:?}: a quarter of the edge hidden, and the gate passed ({err:.2} µm)")
            }
            Err(reasons) => {
                println!("occluded quarter, {edge:?}: {reasons:?}");
                assert!(
                    reasons
                        .iter()
                        .any(|r| r.contains("the edge is seen over") && r.contains("occluded")),
                    "{edge:?}: {reasons:?}"
                );
            }
        }
    }
}

#[test]
fn the_picture_of_an_occluded_scan_shows_its_coverage_gaps() {
    use flangecal::report::face_plot::{face_plot_svg, gaps_deg};
    let (m, p) = occluded_quarter();
    let points = scan(
        &Scene {
            objects: vec![m.object(p)],
        },
        &issue_scanner(),
        7,
    )
    .cloud
    .points;
    let settings = TcpSettings {
        flange: Some(m.spec.clone()),
        ..Default::default()
    };
    let t = measure_tcp(&points, &settings).unwrap();
    let gaps = gaps_deg(&t);
    let missing: f64 = gaps.iter().map(|(a, b)| b - a).sum();
    println!("gaps {gaps:?}, coverage {:.1}°", t.coverage_deg);
    // The arcs drawn are the coverage the gate judged: they add up to what it misses.
    assert!((missing - (360.0 - t.coverage_deg)).abs() < 1e-9);
    assert!(gaps.iter().any(|(a, b)| b - a >= 60.0), "{gaps:?}");
    let svg = face_plot_svg(
        &t,
        "occluded.ply",
        Some(m.spec.centring_radius_mm()),
        flangecal::report::face_plot::PLOT_CELLS,
    );
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert_eq!(svg.matches(r#"class="gap""#).count(), gaps.len());
    assert!(
        svg.contains("quality FAILED: coverage"),
        "the caption names the failure"
    );
    assert!(svg.contains(r#"class="nominal""#));
    // A whole edge has no gap to draw.
    let whole = flange("50");
    let points = scan(
        &Scene {
            objects: vec![whole.object(p)],
        },
        &issue_scanner(),
        7,
    )
    .cloud
    .points;
    let t = measure_tcp(&points, &settings).unwrap();
    assert!(
        t.quality.ok && gaps_deg(&t).is_empty(),
        "{:?}",
        gaps_deg(&t)
    );
}

#[test]
fn small_flange_at_35_degrees() {
    let m = flange("31.5");
    let p = pose(
        Vector3::new(0.0, -30.0, 740.0),
        35.0,
        Vector3::new(0.7, 0.7, 0.0),
        0.5,
    );
    match outcome(
        &m,
        &Scene {
            objects: vec![m.object(p)],
        },
        &p,
        &issue_scanner(),
    ) {
        Ok(err) => {
            println!("ISO 9409-1-31.5 at 35°: centre error {err:.2} µm");
            assert!(err <= 10.0, "{err:.2} µm");
        }
        Err(reasons) => panic!("expected a measurement, got {reasons:?}"),
    }
}

#[test]
fn rigid_motions_far_from_the_origin_move_the_result_by_the_same_motion() {
    let m = flange("50");
    let p = pose(
        Vector3::new(15.0, 5.0, 760.0),
        14.0,
        Vector3::new(1.0, 1.0, 0.0),
        0.7,
    );
    let s = scan(
        &Scene {
            objects: vec![m.object(p)],
        },
        &issue_scanner(),
        3,
    );
    let base = TcpSettings {
        flange: Some(m.spec.clone()),
        ..Default::default()
    };
    let t0 = measure_tcp(&s.cloud.points, &base).unwrap();
    let motions = [
        Isometry3::new(
            Vector3::new(1.0e6, -2.0e6, 5.0e5),
            Vector3::new(0.3, -1.2, 2.0),
        ),
        Isometry3::new(
            Vector3::new(-3.0e5, 7.0e5, 1.0e6),
            Vector3::new(-2.5, 0.4, 0.1),
        ),
        Isometry3::new(
            Vector3::new(250.0, 40.0, -900.0),
            Vector3::new(0.0, 3.0, 0.0),
        ),
    ];
    // And a property over random rigid motions: seeded, translations up to 10⁶ mm per axis,
    // rotations of any axis and angle.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(99);
    let random: Vec<Isometry3<f64>> = (0..8)
        .map(|_| {
            let t = Vector3::from_fn(|_, _| rng.random_range(-1.0e6..1.0e6));
            let axis = Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0)).normalize();
            Isometry3::new(t, axis * rng.random_range(0.0..std::f64::consts::PI))
        })
        .collect();
    for g in motions.into_iter().chain(random) {
        let moved: Vec<Point3<f64>> = s.cloud.points.iter().map(|q| g * q).collect();
        let settings = TcpSettings {
            viewpoint: Some(g * Point3::origin()),
            ..base.clone()
        };
        let t = measure_tcp(&moved, &settings).unwrap();
        let expect = g * Point3::from(t0.center);
        let d = (t.center - expect).norm();
        assert!(d < 1e-6, "centre moved by {d} mm more than the motion");
        let n = g.rotation * Vector3::from(t0.normal);
        assert!(t.normal.dot(&n) > 1.0 - 1e-12);
        assert!((t.radius_mm - t0.radius_mm).abs() < 1e-6);
    }
}

#[test]
fn inputs_without_a_flange_fail_with_the_reason() {
    // Too few points.
    let few: Vec<Point3<f64>> = (0..50).map(|k| Point3::new(k as f64, 0.0, 700.0)).collect();
    assert!(matches!(
        measure_tcp(&few, &TcpSettings::default()),
        Err(TcpError::TooFewPoints { .. })
    ));
    // All points collinear.
    let line: Vec<Point3<f64>> = (0..5000)
        .map(|k| Point3::new(k as f64 * 0.01, k as f64 * 0.02, 700.0))
        .collect();
    let e = measure_tcp(&line, &TcpSettings::default()).unwrap_err();
    assert!(
        matches!(e, TcpError::NoPlane { .. } | TcpError::Degenerate(_)),
        "{e}"
    );
    // A flat disc with no hole.
    let disc: Vec<Point3<f64>> = (-200..=200)
        .flat_map(|i| {
            (-200..=200).map(move |j| Point3::new(i as f64 * 0.15, j as f64 * 0.15, 760.0))
        })
        .filter(|p| p.x.hypot(p.y) < 30.0)
        .collect();
    let e = measure_tcp(&disc, &TcpSettings::default()).unwrap_err();
    assert!(
        matches!(e, TcpError::NoHole { .. }) && e.to_string().contains("no empty circular hole"),
        "{e}"
    );
    // Scattered points in a box: no plane worth the name.
    let mut state = 12345u64;
    let mut rnd = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let cloud: Vec<Point3<f64>> = (0..20_000)
        .map(|_| Point3::new(rnd() * 100.0, rnd() * 100.0, 700.0 + rnd() * 100.0))
        .collect();
    // Either no plane or hole is found, or the "edge" fails the gate and says why (its slab of
    // random points is as thick as their spacing: too coarse to resolve any circle).
    match measure_tcp(&cloud, &TcpSettings::default()) {
        Err(e) => assert!(
            matches!(e, TcpError::NoPlane { .. } | TcpError::NoHole { .. }),
            "{e}"
        ),
        Ok(t) => assert!(
            !t.quality.ok
                && t.quality
                    .failed
                    .contains(&flangecal::flange::quality::Check::Resolution),
            "{:?}",
            t.quality
        ),
    }
}

/// A file whose coordinates are rounded to a step near the point spacing (an XYZ export with one
/// decimal, a LAS file with a 0.1 mm scale): the rounding's own regular pattern must not be
/// taken for the scanner's pixel lattice. Rounded to 0.1 mm, a 0.12 mm lattice scan once went to
/// the lattice method on a sharp-looking aliasing pattern and came out 29 µm off with a stated
/// standard error of 3.8 µm (|e|²/σ² = 12 over 16 scans). The step is found, reported and
/// warned of, the boundary method is used, and its standard errors cover the errors.
/// The flange `m` alone at a random pose facing the scanner (tilted up to `tilt_deg`), its
/// scene, and settings naming it.
fn lone_flange(
    m: &FlangeModel,
    rng: &mut rand_chacha::ChaCha8Rng,
    tilt_deg: f64,
) -> (Isometry3<f64>, Scene, TcpSettings) {
    let p = random_facing_pose(rng, [40.0, 30.0, 20.0], tilt_deg, true);
    let scene = Scene {
        objects: vec![m.object(p)],
    };
    let settings = TcpSettings {
        flange: Some(m.spec.clone()),
        ..Default::default()
    };
    (p, scene, settings)
}

/// Never a silent wrong answer: scan `k`'s centre, `error_mm` off with standard error `std_mm`,
/// does not pass the gate (`gate_ok`) when it is off by more than 4 of them and more than
/// `floor_mm`.
fn assert_not_silently_wrong(k: usize, error_mm: f64, std_mm: f64, gate_ok: bool, floor_mm: f64) {
    assert!(
        !gate_ok || error_mm <= (4.0 * std_mm).max(floor_mm),
        "scan {k}: {:.1} µm off, standard error {:.1} µm, gate passed",
        error_mm * 1000.0,
        std_mm * 1000.0
    );
}

/// `n` lone flanges `m` at tilts up to `tilt_deg` (poses from `pose_seed`), scanned by
/// `scanner` (scan seeds from `scan_seed`) and measured by the lattice method: each pose with
/// its measurement.
fn lattice_measurements(
    m: &FlangeModel,
    scanner: &ScannerModel,
    pose_seed: u64,
    scan_seed: u64,
    n: u64,
    tilt_deg: f64,
) -> Vec<(Isometry3<f64>, flangecal::flange::TcpEstimate)> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(pose_seed);
    (0..n)
        .map(|k| {
            let (p, scene, settings) = lone_flange(m, &mut rng, tilt_deg);
            let t = measure_tcp(
                &scan(&scene, scanner, scan_seed + k).cloud.points,
                &settings,
            )
            .unwrap();
            assert_eq!(t.edge.name.name(), "lattice", "scan {k}: {}", t.edge.reason);
            (p, t)
        })
        .collect()
}

#[test]
fn coordinates_rounded_near_the_spacing_are_found_and_measured_with_honest_errors() {
    let m = flange("ISO 9409-1-50-4-M6");
    let rounded = ScannerModel {
        quantisation_mm: Some(0.1),
        ..issue_scanner()
    };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(41);
    let mut ratios = Vec::new();
    for k in 0..6 {
        let (p, scene, settings) = lone_flange(&m, &mut rng, 20.0);
        let truth = Point3::from(p.translation.vector);
        // The same scan unrounded: no step claimed, the lattice method as before.
        let plain = measure_tcp(
            &scan(&scene, &issue_scanner(), 20 + k).cloud.points,
            &settings,
        )
        .unwrap();
        assert_eq!(plain.scan.quantisation_mm, None, "scan {k}");
        assert_eq!(plain.edge.name.name(), "lattice", "scan {k}");
        let t = measure_tcp(&scan(&scene, &rounded, 20 + k).cloud.points, &settings).unwrap();
        let step = t.scan.quantisation_mm.expect("the rounding step is found");
        assert!((step - 0.1).abs() < 1e-9, "scan {k}: step {step}");
        assert_eq!(
            t.edge.name.name(),
            "boundary",
            "scan {k}: {}",
            t.edge.reason
        );
        assert!(
            t.edge.reason.contains("rounded to 0.1000 mm"),
            "{}",
            t.edge.reason
        );
        assert!(
            t.warnings
                .iter()
                .any(|w| w.contains("rounded to 0.1000 mm")),
            "{:?}",
            t.warnings
        );
        assert!(t.quality.ok, "scan {k}: {:?}", t.quality.reasons);
        let e = (t.center - truth).norm() * 1000.0;
        let sd = t.center_std_mm.norm() * 1000.0;
        println!("rounded to 0.1 mm, scan {k}: centre error {e:.1} µm, std {sd:.1} µm");
        assert!(e <= 35.0, "scan {k}: {e:.1} µm");
        ratios.push(e * e / (sd * sd));
    }
    let mean = ratios.iter().sum::<f64>() / ratios.len() as f64;
    println!("mean |e|²/σ² {mean:.2}");
    assert!(
        mean <= 3.0,
        "standard errors understate: mean |e|²/σ² {mean:.2}"
    );
}

#[test]
fn mixed_pixels_at_depth_jumps_do_not_move_the_edge() {
    // A depth jump mixes the pixels beside it (their depth anywhere between the face and what
    // is behind): 60 % of them at tilts to 30°, and every one (an interpolated depth map) at
    // tilts to 20°. Where the wall is hidden every jump is at the edge, so the edge's side nearer
    // the scanner lost most of its neighbour pairs; the ones left were those whose mixed pixel
    // crowded with the hole bottom's points into a "surface", half a pixel out, and a sector's
    // extreme node could be such a pixel. On these scans, 60 % / all mixed, mean / worst µm:
    // 10.8 / 20.7 and 56-ish before any of it; 5.3 / 7.6 and 37.2 / 51.9 (gate passed) once
    // pairs spanned the mixed pixels, a surface behind had to hold its point and the sectors had
    // to agree with the pairs' circle; 6.1 / 10.9 and 4.9 / 6.7 since sectors of nearly only
    // spanning pairs take their mean midpoint (which costs the 60 % scans a little: tilts to 30°
    // are beyond the targets' 20°); 4.4 / 7.4 and 4.2 / 6.8 since the pairs' inside ends allow
    // for the wall's unlabelled top (the next test).
    let m = flange("ISO 9409-1-50-4-M6");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(43);
    for (probability, tilt, mean_bound, worst_bound) in
        [(0.6, 30.0, 6.0, 10.0), (1.0, 20.0, 6.0, 10.0)]
    {
        let mixed = ScannerModel {
            flying_probability: probability,
            ..issue_scanner()
        };
        let mut errors = Vec::new();
        for k in 0..6 {
            let (p, scene, settings) = lone_flange(&m, &mut rng, tilt);
            let t = measure_tcp(&scan(&scene, &mixed, 60 + k).cloud.points, &settings).unwrap();
            assert_eq!(t.edge.name.name(), "lattice", "scan {k}: {}", t.edge.reason);
            assert!(t.quality.ok, "scan {k}: {:?}", t.quality.reasons);
            errors.push((t.center - Point3::from(p.translation.vector)).norm() * 1000.0);
        }
        let mean = errors.iter().sum::<f64>() / errors.len() as f64;
        let worst = errors.iter().cloned().fold(0.0, f64::max);
        println!("{probability} of the jump pixels mixed: centre error mean {mean:.1} µm, worst {worst:.1} µm ({errors:.1?})");
        assert!(
            mean <= mean_bound && worst <= worst_bound,
            "{probability} mixed: mean {mean:.1}, worst {worst:.1} µm"
        );
    }
}

#[test]
fn the_top_of_the_wall_just_below_the_face_does_not_pull_the_edge_in() {
    // Where the scanner sees the hole wall (the far side of the hole), the wall's points less
    // than 2σ below the face are not taken for inside nodes, so the node across from the last
    // face node is inside only when the edge lies at least the wall's run to that depth out from
    // it: taking the node for the edge put that side's edge half a run in, and the centre
    // towards the scanner by about σ·tan(tilt). These scans (40 µm noise, tilts to 30°): centre
    // error mean / worst 4.7 / 20.7 µm and +3.1 µm mean towards the scanner before; 1.7 / 3.8
    // and −1.1 since the pair's inside end is out from the node by that run.
    let noisy = ScannerModel {
        noise_mm: 0.04,
        flying_probability: 0.0,
        outlier_fraction: 0.0,
        ..issue_scanner()
    };
    let (mut errors, mut towards) = (Vec::new(), Vec::new());
    for (k, (p, t)) in lattice_measurements(&flange("ISO 9409-1-50-4-M6"), &noisy, 47, 80, 8, 30.0)
        .into_iter()
        .enumerate()
    {
        assert!(t.quality.ok, "scan {k}: {:?}", t.quality.reasons);
        let truth = Point3::from(p.translation.vector);
        let e = (t.center - truth) * 1000.0;
        // The face plane's direction towards the scanner (at the origin).
        let n = p.rotation * Vector3::z();
        let v = -truth.coords.normalize();
        let u = (v - n * v.dot(&n)).normalize();
        errors.push(e.norm());
        towards.push(e.dot(&u));
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let worst = errors.iter().cloned().fold(0.0, f64::max);
    println!(
        "centre error mean {:.1} µm, worst {worst:.1} µm, towards the scanner {:+.1} µm mean",
        mean(&errors),
        mean(&towards)
    );
    assert!(
        mean(&towards).abs() <= 2.0 && mean(&errors) <= 3.0 && worst <= 8.0,
        "mean {:.1}, worst {worst:.1}, towards the scanner {:+.1} µm",
        mean(&errors),
        mean(&towards)
    );
}

#[test]
fn a_veil_of_mixed_pixels_is_not_taken_for_a_surface_behind_the_face() {
    // At 0.3 mm spacing the mixed pixels of a deep depth jump (90 % of them; 40 µm noise) lie
    // close enough along the edge to pass as a surface: a plane that holds the rays. The pairs
    // that took such a pixel of the face's edge row for an inside node put the near side of the
    // edge up to half a pixel out, and the centre up to 120 µm towards the scanner with the gate
    // passed. A surface the scanner sees goes on to the next node in; a veil does not. These
    // six scans: 39–109 µm before (the fourth 5.6 of its standard errors off, gate passed);
    // 8–36 µm since, 21.2 mean, none beyond 2.1 standard errors (1.1 with the offset between
    // the two kinds of pairs in them).
    let coarse = ScannerModel {
        spacing_mm: 0.3,
        noise_mm: 0.04,
        flying_probability: 0.9,
        ..issue_scanner()
    };
    let mut errors = Vec::new();
    for (k, (p, t)) in lattice_measurements(&flange("ISO 9409-1-50-4-M6"), &coarse, 53, 90, 6, 20.0)
        .into_iter()
        .enumerate()
    {
        let e = (t.center - Point3::from(p.translation.vector)).norm();
        let sd = t.center_std_mm.norm();
        println!(
            "scan {k}: centre error {:.1} µm, standard error {:.1} µm, gate {}",
            e * 1000.0,
            sd * 1000.0,
            t.quality.ok
        );
        assert_not_silently_wrong(k, e, sd, t.quality.ok, 0.020);
        errors.push(e * 1000.0);
    }
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    println!("centre error mean {mean:.1} µm ({errors:.1?})");
    assert!(mean <= 30.0, "mean {mean:.1} µm");
}

#[test]
fn pairs_across_mixed_pixels_at_a_rolled_off_rim_do_not_pull_the_centre_away_from_the_scanner() {
    // At 0.25 mm spacing a 0.3 mm chamfer is about a pixel wide. Where the scanner looks over
    // the edge into the hole, the pairs across its mixed pixels (60 % of them) find the depth
    // jump at the chamfer's foot; where it sees the wall, the pairs of neighbours find where the
    // face ends, half a pixel and more out. One circle through both kinds put the centre of
    // these eight scans 47–113 µm off (82.0 mean, +75.1 away from the scanner), 3–7 standard
    // errors, every gate passed. With the offset between the two kinds fitted with the circle:
    // 5.0–21.8 µm, 12.2 mean, −4.3 away, none beyond 1.6 standard errors.
    let m = FlangeModel {
        chamfer_mm: 0.3,
        ..flange("ISO 9409-1-50-4-M6")
    };
    let coarse = ScannerModel {
        spacing_mm: 0.25,
        flying_probability: 0.6,
        ..issue_scanner()
    };
    let (mut errors, mut away) = (Vec::new(), Vec::new());
    for (k, (p, t)) in lattice_measurements(&m, &coarse, 59, 100, 8, 20.0)
        .into_iter()
        .enumerate()
    {
        let truth = Point3::from(p.translation.vector);
        let e = t.center - truth;
        let sd = t.center_std_mm.norm();
        // The face plane's direction away from the scanner (at the origin).
        let n = p.rotation * Vector3::z();
        let v = truth.coords.normalize();
        let u = (v - n * v.dot(&n)).normalize();
        println!(
            "scan {k}: centre error {:.1} µm ({:+.1} away from the scanner), standard error {:.1} µm, gate {}, {}",
            e.norm() * 1000.0,
            e.dot(&u) * 1000.0,
            sd * 1000.0,
            t.quality.ok,
            t.rim_profile.as_ref().map_or("-", |r| r.reason.as_str())
        );
        assert_not_silently_wrong(k, e.norm(), sd, t.quality.ok, 0.020);
        errors.push(e.norm() * 1000.0);
        away.push(e.dot(&u) * 1000.0);
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    println!(
        "centre error mean {:.1} µm, away from the scanner {:+.1} µm mean",
        mean(&errors),
        mean(&away)
    );
    assert!(
        mean(&errors) <= 16.0 && mean(&away).abs() <= 10.0,
        "mean {:.1} µm, away from the scanner {:+.1} µm",
        mean(&errors),
        mean(&away)
    );
}

#[test]
fn a_rim_rounded_over_less_than_a_pixel_is_measured_within_its_standard_errors() {
    // A 0.2 mm round at 0.12 mm spacing puts the pairs across mixed pixels about a quarter of a
    // pixel inside the pairs of neighbours: too little to be told from the lattice's moiré, so
    // no offset is kept, and the one circle through both is pulled away from the scanner. On two
    // of these 16 scans the rim profile's axis, right, disagreed with that circle by more than
    // their standard errors allowed and was refused: 36.8 and 26.1 µm off at 7.2 and 5.4
    // standard errors with the gate passed (7.5 µm mean). How far fitting the offset would move
    // the centre is now in the edge circle's standard errors: the rim profile is used on all 16,
    // 1.9–8.1 µm, 4.2 mean.
    let m = FlangeModel {
        round_mm: 0.2,
        ..flange("ISO 9409-1-50-4-M6")
    };
    let mut errors = Vec::new();
    for (k, (p, t)) in lattice_measurements(&m, &issue_scanner(), 61, 110, 16, 20.0)
        .into_iter()
        .enumerate()
    {
        let e = (t.center - Point3::from(p.translation.vector)).norm();
        let sd = t.center_std_mm.norm();
        println!(
            "scan {k}: centre error {:.1} µm, standard error {:.1} µm, gate {}, rim profile {}",
            e * 1000.0,
            sd * 1000.0,
            t.quality.ok,
            t.rim_profile.as_ref().is_some_and(|r| r.used)
        );
        assert_not_silently_wrong(k, e, sd, t.quality.ok, 0.010);
        errors.push(e * 1000.0);
    }
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    println!("centre error mean {mean:.1} µm");
    assert!(mean <= 6.0, "mean {mean:.1} µm");
}

/// Eight lone ISO 9409-1-50 flanges within 5° of the scanner's axis (poses from seed 53), scanned
/// by `scanner` (scan seeds from 60): each measurement with its centre error (mm), printed under
/// `label`, and none silently wrong.
fn faces_nearly_facing_the_scanner(
    scanner: &ScannerModel,
    label: &str,
) -> Vec<(flangecal::flange::TcpEstimate, f64)> {
    let m = flange("ISO 9409-1-50-4-M6");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(53);
    (0..8)
        .map(|k| {
            let (p, scene, settings) = lone_flange(&m, &mut rng, 5.0);
            let t = measure_tcp(&scan(&scene, scanner, 60 + k).cloud.points, &settings).unwrap();
            let e = (t.center - Point3::from(p.translation.vector)).norm();
            println!(
                "{label}scan {k}: {} method, centre error {:.1} µm, std {:.1} µm",
                t.edge.name.name(),
                e * 1000.0,
                t.center_std_mm.norm() * 1000.0
            );
            assert_not_silently_wrong(k as usize, e, t.center_std_mm.norm(), t.quality.ok, 0.010);
            (t, e)
        })
        .collect()
}

#[test]
fn a_wall_seen_at_grazing_incidence_behind_a_face_nearly_facing_the_scanner_is_not_taken_for_mixed_pixels(
) {
    // A face within 5° of the scanner's axis, scanned by a scanner that still returns points at
    // 89° incidence: the hole wall on the side away from the scanner is seen at grazing
    // incidence, its rows a spacing / sin θ apart down the wall (1–3 mm), too far apart for the
    // lattice method's surface test, so its pairs there spanned the wall's first rows as if they
    // were mixed pixels: centres 37.5 µm off on average, 97 µm the worst (16 scans), all towards
    // the scanner. Such scans go to the boundary method, which takes the wall's points where
    // they are.
    let scanner = ScannerModel {
        max_incidence_deg: 89.0,
        ..issue_scanner()
    };
    let measured = faces_nearly_facing_the_scanner(&scanner, "");
    let mut switched = 0;
    for (t, _) in &measured {
        if t.edge.name.name() == "boundary" {
            assert!(
                t.edge.reason.contains("grazing incidence"),
                "{}",
                t.edge.reason
            );
            assert!(
                t.warnings
                    .iter()
                    .any(|w| w.contains("did not resolve the hole wall")),
                "{:?}",
                t.warnings
            );
            switched += 1;
        }
    }
    let errors: Vec<f64> = measured.iter().map(|(_, e)| e * 1000.0).collect();
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    let worst = errors.iter().copied().fold(0.0, f64::max);
    println!("{switched} of 8 to the boundary method; mean {mean:.1} µm, worst {worst:.1} µm");
    assert!(switched >= 4, "{switched} of 8 switched");
    assert!(
        mean <= 8.0 && worst <= 15.0,
        "mean {mean:.1} µm, worst {worst:.1} µm"
    );
    // With every pixel at a depth jump mixed as well (an interpolated depth map), the boundary
    // method loses the near side's jump pixels: where most of the lattice method's pairs there
    // span mixed pixels, the two methods' difference is in the standard errors (an independent
    // ray-traced simulator's faces within 3°: 15–22 µm off at 2 µm before, docs/TUNING.md).
    let mixed = ScannerModel {
        flying_probability: 1.0,
        ..scanner
    };
    let measured = faces_nearly_facing_the_scanner(&mixed, "every jump pixel mixed, ");
    let stated = measured
        .iter()
        .filter(|(t, _)| t.edge.reason.contains("two methods' centres"))
        .count();
    let mean = measured
        .iter()
        .map(|(t, e)| (e / t.center_std_mm.norm()).powi(2))
        .sum::<f64>()
        / measured.len() as f64;
    println!("every jump pixel mixed: mean |e|²/σ² {mean:.2}");
    assert!(stated >= 1, "no scan stated the two methods' difference");
    // 4.5 without the difference in the standard errors (17–44 µm at 9–23 µm).
    assert!(
        mean <= 1.5,
        "standard errors understate: mean |e|²/σ² {mean:.2}"
    );
}
