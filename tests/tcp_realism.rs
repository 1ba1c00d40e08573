//! The TCP pipeline on scans with what real scanners and their export software do
//! (`simulate` options): lens distortion, two cameras merged, output shuffled or resampled,
//! rounded or chamfered rims, face-only exports, edge pixels lifted towards the scanner, extra
//! cut-outs and slots in the face, and a sparse, noisy RGB-D-like sensor. Each case is an eight-position ISO 9409-1-50 session (tilts up to
//! 20°, 1 % outliers, flying pixels, the wrist in view), measured without any setting but the
//! nominal flange, against the simulated truth.
//!
//! The targets are a mean centre error ≤ 5 µm and a worst ≤ 10 µm at 0.12 mm spacing,
//! a mean ≤ 20 µm at 0.5 mm spacing with 0.06 mm noise and rounded rims, and the gate passing
//! every unoccluded scan. Where a case does not meet them, the bound asserted is a regression
//! guard about 1.25 × the worst of three sessions (seeds 5, 6, 7; 24 scans) measured when it was
//! set, and the case says so. (Four positions of one seed were once used here: their figures
//! moved by up to a factor of two with the simulator's seeds, so they said little.)

use flangecal::flange::{measure_tcp, FlangeSpec, TcpError, TcpEstimate, TcpSettings};
use flangecal::io::{read_cloud, Format, ReadOptions};
use flangecal::sim::{
    generate, Export, FlangeModel, Part, RobotError, ScannerModel, SessionSpec, Slots,
    TruthPosition,
};
use nalgebra::Point3;

struct Case {
    name: &'static str,
    flange: FlangeModel,
    scanner: ScannerModel,
    export: Export,
    /// (mean, worst) bounds on the centre error (µm).
    bounds: (f64, f64),
    /// Whether the bounds are the targets (else the measured figures, target missed).
    target: bool,
}

/// A case judged by its own test's assertions (its gate, its standard errors), not by bounds on
/// its centre errors.
fn judged_by_its_test(
    name: &'static str,
    flange: FlangeModel,
    scanner: ScannerModel,
    export: Export,
) -> Case {
    Case {
        name,
        flange,
        scanner,
        export,
        bounds: (f64::INFINITY, f64::INFINITY),
        target: false,
    }
}

fn flange() -> FlangeModel {
    FlangeModel::new(FlangeSpec::from_designation("ISO 9409-1-50-4-M6").unwrap())
}

fn sensor(spacing_mm: f64, noise_mm: f64) -> ScannerModel {
    ScannerModel {
        spacing_mm,
        noise_mm,
        outlier_fraction: 0.01,
        flying_probability: 0.3,
        ..ScannerModel::default()
    }
}

/// An eight-position session of `part` seen by `scanner`: tilts up to 20°, the robot's
/// repeatability 0.02 mm, no table, binary PLY, a plain export (a test names what it changes).
fn session(part: Part, scanner: ScannerModel, seed: u64) -> SessionSpec {
    SessionSpec {
        part,
        positions: 8,
        scanner,
        tilt_deg: 20.0,
        robot_noise_mm: 0.02,
        robot_axis_noise_deg: 0.0,
        robot_error: RobotError::None,
        background: false,
        format: Format::Ply,
        export: Export::default(),
        seed,
    }
}

/// Position `k` of the session `spec`, generated into a folder of its own: its name, its
/// cloud's points and its TCP (scanner frame, mm).
fn position(spec: &SessionSpec, k: usize) -> (String, Vec<Point3<f64>>, Point3<f64>) {
    let dir = tempfile::tempdir().unwrap();
    let truth = generate(spec, dir.path(), true, &|_, _| {}).unwrap();
    let p = &truth.positions[k];
    let cloud = read_cloud(&dir.path().join(&p.cloud), &ReadOptions::default()).unwrap();
    (
        p.name.clone(),
        cloud.cloud.points,
        Point3::from(p.tcp_scanner),
    )
}

/// The TCP of `points` measured with the nominal flange `flange` and every other setting left
/// as it is.
fn measured_with(points: &[Point3<f64>], flange: &FlangeSpec) -> TcpEstimate {
    measure_tcp(
        points,
        &TcpSettings {
            flange: Some(flange.clone()),
            ..TcpSettings::default()
        },
    )
    .unwrap()
}

/// The first position of a two-position session of `model` seen by `scanner` (tilts up to
/// `tilt_deg`, exported as `export`, from `seed`), measured with its nominal flange: its name,
/// the estimate and its TCP (scanner frame, mm).
fn first_of_two(
    model: &FlangeModel,
    scanner: ScannerModel,
    export: Export,
    tilt_deg: f64,
    seed: u64,
) -> (String, TcpEstimate, Point3<f64>) {
    let spec = SessionSpec {
        positions: 2,
        tilt_deg,
        export,
        ..session(Part::Flange(model.clone()), scanner, seed)
    };
    let (name, points, tcp) = position(&spec, 0);
    (name, measured_with(&points, &model.spec), tcp)
}

/// One position measured.
struct Measured {
    /// Centre error (µm).
    error_um: f64,
    /// Whether it passed its gate.
    passed: bool,
    /// Its edge method.
    edge: &'static str,
    /// The centre's standard error (µm, the norm of the three).
    std_um: f64,
    /// Its warnings.
    warnings: Vec<String>,
}

impl Measured {
    /// Whether one of its warnings says `what`.
    fn warns(&self, what: &str) -> bool {
        self.warnings.iter().any(|w| w.contains(what))
    }
}

/// Every position of `case` measured, at tilts up to 20°.
fn measure(case: &Case) -> Vec<Measured> {
    measure_at(case, 20.0)
}

/// [`measure`] at tilts up to `tilt_deg`.
fn measure_at(case: &Case, tilt_deg: f64) -> Vec<Measured> {
    measure_exported(case, tilt_deg, &|points| points)
}

/// [`measure_at`] with each scan's points passed through `export` before they are measured.
fn measure_exported(
    case: &Case,
    tilt_deg: f64,
    export: &dyn Fn(Vec<Point3<f64>>) -> Vec<Point3<f64>>,
) -> Vec<Measured> {
    measure_transformed(case, tilt_deg, &|points, _| export(points))
}

/// An export of a position's points that also knows its truth (the face plane).
type TruthExport<'a> = &'a dyn Fn(Vec<Point3<f64>>, &TruthPosition) -> Vec<Point3<f64>>;

/// [`measure_exported`] with an export that also knows the position's truth.
fn measure_transformed(case: &Case, tilt_deg: f64, export: TruthExport) -> Vec<Measured> {
    let dir = tempfile::tempdir().unwrap();
    let spec = SessionSpec {
        tilt_deg,
        export: case.export,
        ..session(Part::Flange(case.flange.clone()), case.scanner.clone(), 5)
    };
    let truth = generate(&spec, dir.path(), true, &|_, _| {}).unwrap();
    truth
        .positions
        .iter()
        .map(|p| {
            let cloud = read_cloud(&dir.path().join(&p.cloud), &ReadOptions::default()).unwrap();
            let t = measure_tcp(
                &export(cloud.cloud.points, p),
                &TcpSettings {
                    flange: Some(case.flange.spec.clone()),
                    ..TcpSettings::default()
                },
            )
            .unwrap_or_else(|e| panic!("{} {}: {e}", case.name, p.name));
            Measured {
                error_um: (t.center - Point3::from(p.tcp_scanner)).norm() * 1000.0,
                passed: t.quality.ok,
                edge: t.edge.name.name(),
                std_um: t.center_std_mm.norm() * 1000.0,
                warnings: t.warnings,
            }
        })
        .collect()
}

/// That every position of `r` passed its gate with its centre within `sigmas` of its standard
/// errors.
fn each_passed_within(r: &[Measured], sigmas: f64) {
    for x in r {
        assert!(
            x.passed && x.error_um <= sigmas * x.std_um,
            "{} {:.1} µm off at {:.1}, gate {}",
            x.edge,
            x.error_um,
            x.std_um,
            x.passed
        );
    }
}

/// The mean of |e|²/σ² over the positions `r` of [`measure`], each printed.
fn mean_squared_z(r: &[Measured]) -> f64 {
    let z: Vec<f64> = r.iter().map(|x| (x.error_um / x.std_um).powi(2)).collect();
    for (k, (x, z)) in r.iter().zip(&z).enumerate() {
        println!(
            "scan {k}: centre error {:.1} µm, standard error {:.1} µm, |e|²/σ² {z:.1}, gate {}, edge {}",
            x.error_um, x.std_um, x.passed, x.edge
        );
    }
    let mean = z.iter().sum::<f64>() / z.len() as f64;
    println!("mean |e|²/σ² {mean:.2}");
    mean
}

#[test]
fn what_real_scanners_do_does_not_break_the_tcp() {
    let at = |spacing, noise| sensor(spacing, noise);
    let cases = vec![
        Case {
            name: "lens distortion k1 = 0.3",
            flange: flange(),
            scanner: ScannerModel {
                distortion: 0.3,
                ..at(0.12, 0.015)
            },
            export: Export::default(),
            bounds: (5.0, 10.0),
            target: true,
        },
        Case {
            name: "output shuffled",
            flange: flange(),
            scanner: at(0.12, 0.015),
            export: Export {
                shuffle: true,
                ..Export::default()
            },
            bounds: (5.0, 10.0),
            target: true,
        },
        Case {
            name: "six extra 5 mm cut-outs, 2.5 mm land",
            flange: FlangeModel {
                extra_holes: Some((6, 5.0, 21.0)),
                ..flange()
            },
            scanner: at(0.12, 0.015),
            export: Export::default(),
            bounds: (5.0, 10.0),
            target: true,
        },
        Case {
            name: "six 5 mm radial slots, 0.75 mm land",
            flange: FlangeModel {
                slots: Some(Slots {
                    count: 6,
                    width_mm: 5.0,
                    from_mm: 16.5,
                    to_mm: 23.0,
                }),
                ..flange()
            },
            scanner: at(0.12, 0.015),
            export: Export::default(),
            bounds: (5.0, 10.0),
            target: true,
        },
        Case {
            name: "0.5 mm chamfer",
            flange: FlangeModel {
                chamfer_mm: 0.5,
                ..flange()
            },
            scanner: at(0.12, 0.015),
            export: Export::default(),
            bounds: (5.0, 10.0),
            target: true,
        },
        Case {
            name: "two cameras merged (120 mm baseline)",
            flange: flange(),
            scanner: ScannerModel {
                baseline_mm: Some(120.0),
                ..at(0.12, 0.015)
            },
            export: Export::default(),
            bounds: (5.0, 10.0),
            target: true,
        },
        Case {
            name: "0.5 mm rounded rim",
            flange: FlangeModel {
                round_mm: 0.5,
                ..flange()
            },
            scanner: at(0.12, 0.015),
            export: Export::default(),
            bounds: (5.0, 10.0),
            target: true,
        },
        Case {
            name: "1 mm rounded rim, face-only export",
            flange: FlangeModel {
                round_mm: 1.0,
                ..flange()
            },
            scanner: at(0.12, 0.015),
            export: Export {
                face_only_mm: Some(1.0),
                ..Export::default()
            },
            bounds: (5.0, 10.0),
            target: true,
        },
        Case {
            name: "face-only export (1 mm band)",
            flange: flange(),
            scanner: at(0.12, 0.015),
            export: Export {
                face_only_mm: Some(1.0),
                ..Export::default()
            },
            bounds: (5.0, 10.0),
            target: true,
        },
        Case {
            name: "edge pixels lifted 0.08 mm towards the scanner",
            flange: flange(),
            scanner: ScannerModel {
                edge_lift_mm: 0.08,
                ..at(0.12, 0.015)
            },
            export: Export::default(),
            // Before the lifted pixels were taken as face points 22.4 / 33.4 µm here (seeds 5–7:
            // 20.0 / 33.4 µm, mean |e|²/σ² 19.8); after, 1.7 / 3.7 µm (0.19).
            bounds: (5.0, 10.0),
            target: true,
        },
        Case {
            name: "edge pixels lifted 0.08 mm, face-only export",
            flange: flange(),
            scanner: ScannerModel {
                edge_lift_mm: 0.08,
                ..at(0.12, 0.015)
            },
            export: Export {
                face_only_mm: Some(1.0),
                ..Export::default()
            },
            // Before 56.9 / 68.9 µm here (seeds 5–7: 58.1 / 68.9 µm, mean |e|²/σ² 9.4); after,
            // 4.5 / 8.5 µm (0.88).
            bounds: (5.0, 10.0),
            target: true,
        },
        Case {
            name: "resampled to 0.15 mm cubes",
            flange: flange(),
            scanner: at(0.12, 0.015),
            export: Export {
                resample_mm: Some(0.15),
                ..Export::default()
            },
            // 3.6 / 5.8 µm here since the bins of a cloud without a pixel lattice are at most
            // 10 spacings wide (3.7 / 7.1 before; over seeds 5–7, 4.3 / 14.0 → 4.1 / 8.0).
            bounds: (5.0, 10.0),
            target: true,
        },
        Case {
            name: "0.5 mm spacing, 0.06 mm noise, 0.5 mm rounded rim, face-only",
            flange: FlangeModel {
                round_mm: 0.5,
                ..flange()
            },
            scanner: at(0.5, 0.06),
            export: Export {
                face_only_mm: Some(1.0),
                ..Export::default()
            },
            // Seeds 5–7 (24 scans): session means 25.3, 33.4, 34.6 µm, worst 73.9 (2026-12-24).
            bounds: (43.0, 92.0),
            target: false,
        },
        Case {
            name: "0.5 mm spacing, 0.06 mm noise, 0.5 mm rounded rim, full scan",
            flange: FlangeModel {
                round_mm: 0.5,
                ..flange()
            },
            scanner: at(0.5, 0.06),
            export: Export::default(),
            // The lattice method (the hole's inside is seen): seeds 5–7 (24 scans) session means
            // 60.2, 63.1, 55.3 µm, worst 98.9, mean |e|²/σ² 0.95 (2026-12-24). The boundary method
            // would give 31.2 / 72.8 here, but handing over to it by its smaller standard error or
            // wherever the band holds a roll-off was worse elsewhere (docs/TUNING.md, session 38).
            bounds: (79.0, 124.0),
            target: false,
        },
    ];
    let mut failures = Vec::new();
    for case in &cases {
        let r = measure(case);
        let errs: Vec<f64> = r.iter().map(|x| x.error_um).collect();
        let mean = errs.iter().sum::<f64>() / errs.len() as f64;
        let worst = errs.iter().copied().fold(0.0, f64::max);
        let methods: std::collections::BTreeSet<&str> = r.iter().map(|x| x.edge).collect();
        let passed = r.iter().filter(|x| x.passed).count();
        println!(
            "{:62} mean {mean:5.1} µm, worst {worst:5.1} µm, gate {passed}/{}, edge {methods:?}{}",
            case.name,
            r.len(),
            if case.target {
                ""
            } else {
                "  (issue target not met)"
            }
        );
        if mean > case.bounds.0 || worst > case.bounds.1 {
            failures.push(format!(
                "{}: mean {mean:.1} / worst {worst:.1} µm against {:?}",
                case.name, case.bounds
            ));
        }
        if passed != r.len() {
            failures.push(format!("{}: the gate failed an unoccluded scan", case.name));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn an_interpolated_depth_map_exported_face_only_or_resampled_states_its_doubt() {
    // Every pixel at a depth jump mixed (an interpolated depth map), exported face-only or
    // resampled into 0.15 mm cubes: the half of the hole nearer the scanner loses its edge
    // pixels (in the resampled cloud, the cells that take one in leave the face band), the far
    // half, where the wall is seen, keeps them, and the centre moves towards the scanner by up
    // to half a pixel. Face-only, these eight scans were 53–68 µm off at 5.5–8.5 standard errors
    // (mean |e|²/σ² 52), every gate passed; with what a radius of its own for the near half
    // would do in the standard errors, 2.87. The mixed pixels just below the near edge, followed
    // up their rays, meet the face plane about the edge, a pixel inside the near half's samples:
    // what that excess would do to the centre is now in the standard errors too, and a warning
    // says so. Seeds 5–6 (16 scans each), mean |e|²/σ² before → after: face-only 3.9 → 0.72,
    // resampled 9.5 → 0.74; the centres are unchanged (59.8 and 59.7 µm mean). The target,
    // centres within 5 µm, is not met. The bound is a guard at about 1.5 × the figures measured.
    let mixed = ScannerModel {
        flying_probability: 1.0,
        ..sensor(0.12, 0.015)
    };
    let exports = [
        (
            "face-only",
            Export {
                face_only_mm: Some(1.0),
                ..Export::default()
            },
        ),
        (
            "resampled",
            Export {
                resample_mm: Some(0.15),
                ..Export::default()
            },
        ),
    ];
    for (name, export) in exports {
        let case = judged_by_its_test(name, flange(), mixed.clone(), export);
        let r = measure(&case);
        let z = mean_squared_z(&r);
        println!("{name}: mean |e|²/σ² {z:.2}");
        assert!(
            r.iter().all(|x| x.edge == "boundary"),
            "{name}: the boundary method"
        );
        assert!(
            r.iter().all(|x| x.warns("look mixed")),
            "{name}: every scan says its near side's pixels look mixed"
        );
        assert!(z <= 1.2, "{name}: mean |e|²/σ² {z:.2}");
    }
}

#[test]
fn two_views_of_an_interpolated_depth_map_exported_face_only_state_their_doubt() {
    // An ISO 9409-1-100 flange seen by two cameras 83 mm apart, every pixel at a depth jump
    // mixed, 70 µm noise at 0.258 mm spacing, exported face-only (found by a random sweep of
    // our simulator): the near half loses its edge pixels and the centres lie 90–130 µm towards
    // the scanner. The veils of mixed pixels below the near edge were plain but thinner than
    // the density asked (the face band, 0.25 mm, leaves 0.75 mm of the export's 1 mm for them,
    // and two views' near sides differ), and six of the eight scans were silent (mean |e|²/σ²
    // 16.6). The density is now counted per millimetre of depth the cloud holds (5.05), and a
    // veil 0.8 spacings or more inside the near samples needs half of it (0.76, seven scans
    // flagged, the centres unchanged). The target is not met; the bound is a guard at about
    // 2.5 times the figure.
    let case = judged_by_its_test(
        "ISO 100, two cameras, every jump pixel mixed, 70 µm noise, face-only",
        FlangeModel::new(FlangeSpec::from_designation("ISO 9409-1-100-6-M8").unwrap()),
        ScannerModel {
            flying_probability: 1.0,
            baseline_mm: Some(83.0),
            ..sensor(0.258, 0.0707)
        },
        Export {
            face_only_mm: Some(1.0),
            ..Export::default()
        },
    );
    let r = measure_at(&case, 19.3);
    let z = mean_squared_z(&r);
    assert!(
        r.iter().filter(|x| x.warns("look mixed")).count() >= 6,
        "most scans say their near side's pixels look mixed"
    );
    assert!(z <= 2.0, "mean |e|²/σ² {z:.2}");
}

#[test]
fn a_noisy_wall_seen_at_grazing_incidence_states_its_doubt() {
    // 40 µm noise, and walls returned up to 85° incidence (the noise grows as 1 / cos i, up to
    // five times the face's): on the side of the hole away from the scanner the wall's top
    // reaches the face band, its points become face nodes over the opening, and the lattice
    // method's centres lie 11–14 µm off towards the scanner (seeds 5–6, 16 scans), at mean
    // |e|²/σ² 4.2 and 7.7, four of them at 11–21 standard errors with every gate passed. Where
    // face nodes lie over the wall's plane, the edge is located again with them taken as the
    // wall's and the centres' difference is in the standard errors: 1.10 and 1.39, the centres
    // unchanged. The target (5 µm) is not met; the bound is a guard at about twice seed 5's.
    let case = judged_by_its_test(
        "40 µm noise, walls returned to 85° incidence",
        flange(),
        ScannerModel {
            max_incidence_deg: 85.0,
            ..sensor(0.12, 0.04)
        },
        Export::default(),
    );
    let r = measure(&case);
    let z = mean_squared_z(&r);
    assert!(r.iter().all(|x| x.edge == "lattice"), "full scans");
    assert!(
        r.iter().any(|x| x.warns("lie over the hole wall")),
        "a scan says its face points lie over the wall"
    );
    assert!(r.iter().all(|x| x.passed), "the gate passes every scan");
    assert!(z <= 2.0, "mean |e|²/σ² {z:.2}");
}

#[test]
fn where_the_rim_profile_and_the_edge_disagree_their_difference_is_in_the_standard_errors() {
    // A 0.67 mm round, the edge pixels lifted 0.099 mm (within the face band at 31 µm noise, so
    // no lip is found), face-only, 0.15 mm spacing, tilts to 32°: on one scan the boundary
    // method's centre lay 72.5 µm off, away from the scanner, at about 11 µm standard errors,
    // and the rim profile's axis, 5 combined standard errors and more from it, was not used
    // (mean |e|²/σ² 5.78 over the eight). Either may be the one that is off, so their
    // difference is now in the standard errors: 0.50, the centres unchanged (on a 125 mm
    // flange 10.8 → 1.9); 0.33 since the depth selection's term (session 45). The bound is a
    // guard at about three times the figure.
    let case = judged_by_its_test(
        "0.67 mm round, edge pixels lifted 0.1 mm, face-only, tilts to 32°",
        FlangeModel {
            round_mm: 0.67,
            ..flange()
        },
        ScannerModel {
            edge_lift_mm: 0.099,
            flying_probability: 0.0,
            ..sensor(0.15, 0.0314)
        },
        Export {
            face_only_mm: Some(1.0),
            ..Export::default()
        },
    );
    let r = measure_at(&case, 32.0);
    let z = mean_squared_z(&r);
    assert!(
        r.iter()
            .any(|x| x.warns("the two centres' difference is in the standard errors")),
        "a scan says its rim profile and edge disagree"
    );
    assert!(z <= 1.5, "mean |e|²/σ² {z:.2}");
}

#[test]
fn a_rims_roll_off_whose_axis_drifts_with_depth_states_its_doubt() {
    // A 0.63 mm round seen at tilts to 11° with 5 µm noise and the pixels next to a depth jump
    // lifted 0.08 mm towards the scanner: on the side of the hole nearer the scanner those are
    // the roll-off's lower part, where it turns away from the rays (found by a random sweep of
    // our simulator). The rim profile's axis moved 5–8 µm away from the scanner at standard
    // errors of about 1 µm (mean |e|²/σ² 35.3 on seed 5, 29.8 on seed 6), every gate passed.
    // The axes of the roll-off's upper and lower halves disagree there, and the farther one's
    // distance from the whole fit's axis is now in the standard errors: 0.33 on both seeds,
    // the centres unchanged (6.3 / 7.3 µm; the 5 µm target is not met). The bound is a guard at
    // about three times the figure.
    let case = judged_by_its_test(
        "0.63 mm round, pixels at depth jumps lifted 0.08 mm, tilts to 11°",
        FlangeModel {
            round_mm: 0.63,
            ..flange()
        },
        ScannerModel {
            edge_lift_mm: 0.08,
            flying_probability: 0.0,
            max_incidence_deg: 85.9,
            ..sensor(0.14, 0.005)
        },
        Export::default(),
    );
    let r = measure_at(&case, 11.0);
    let z = mean_squared_z(&r);
    assert!(
        r.iter()
            .any(|x| x.warns("does not keep one axis down its depth")),
        "a scan says its roll-off's axis drifts"
    );
    assert!(r.iter().all(|x| x.passed), "the gate passes every scan");
    assert!(z <= 1.0, "mean |e|²/σ² {z:.2}");
}

#[test]
fn a_sparse_noisy_scan_with_mixed_edges_states_more_of_its_doubt() {
    // 0.4 mm spacing, 80 µm noise, 90 % of the pixels at depth jumps mixed, tilts up to 35° (an
    // RGB-D-like sensor close up; lattice method): at this noise mixed pixels pass for surfaces
    // on the half of the hole nearer the scanner, and the centres lie 42–232 µm off along the
    // view. With the lattice pairs' standard errors alone mean |e|²/σ² was 6.46 here; what a
    // radius of its own for the near half would do to the centre is now added: 4.10, the
    // centres unchanged, one scan still at 3.7 standard errors; 1.69 before session 39 (the
    // standard errors' other terms since). Where most of the near side's pairs span mixed
    // pixels, the veil below that side's edge, taken against the pairs' midpoints, now says
    // how far out they lie, in the standard errors: 0.71, five of the eight warned, the
    // centres unchanged. The bound is the sense of honest standard errors (a mean
    // about 1), which 1.69 did not meet.
    let case = judged_by_its_test(
        "0.4 mm, 80 µm noise, 90 % mixed, tilts to 35°",
        flange(),
        ScannerModel {
            flying_probability: 0.9,
            ..sensor(0.4, 0.08)
        },
        Export::default(),
    );
    let r = measure_at(&case, 35.0);
    let mean = mean_squared_z(&r);
    assert!(r.iter().all(|x| x.edge == "lattice"), "a full scan");
    assert!(
        r.iter()
            .any(|x| x.warns("pixels on the side of the hole nearer the scanner look mixed")),
        "the near side's veil is seen"
    );
    assert!(mean <= 1.2, "mean |e|²/σ² {mean:.2}");
}

#[test]
fn where_the_face_band_holds_a_rims_roll_off_the_boundary_method_measures_it() {
    // A 0.34 mm rounded rim under 0.1 mm noise at 0.185 mm spacing, tilts up to 35°: the face
    // band (3.5 σ) holds the roll-off down to its foot, so the rim profile has nothing below the
    // band to fit, and the lattice method, which takes each face point where its ray crosses
    // the plane, put all eight centres 52–107 µm towards the scanner, seven of them at 13–37 of
    // their standard errors (mean |e|²/σ² 19.6). Where the band's points whose rays cross the
    // plane just outside the edge lie below the face, the boundary method measures instead, and
    // its standard errors cover its error: all eight here, 8–95 µm off, mean |e|²/σ² 1.22 (an
    // independent simulator's scans of the same kind: 7.5 → 0.31). Honesty, not accuracy.
    let case = judged_by_its_test(
        "0.34 mm round, 0.1 mm noise, 0.185 mm, tilts to 35°",
        FlangeModel {
            round_mm: 0.34,
            ..flange()
        },
        sensor(0.185, 0.1),
        Export::default(),
    );
    let r = measure_at(&case, 35.0);
    let mean = mean_squared_z(&r);
    let handed_over: Vec<&Measured> = r
        .iter()
        .filter(|x| x.warns("holds a rim's roll-off"))
        .collect();
    assert_eq!(handed_over.len(), 8, "all handed over");
    for x in &handed_over {
        let z = (x.error_um / x.std_um).powi(2);
        assert!(
            x.edge == "boundary" && z <= 4.0,
            "{} off {:.1} µm at {:.1}",
            x.edge,
            x.error_um,
            x.std_um
        );
    }
    assert!(mean <= 2.0, "mean |e|²/σ² {mean:.2}");
}

#[test]
fn where_one_sides_roll_off_ends_first_the_rim_profile_states_its_doubt() {
    // A 63 mm flange with an 0.85 mm round under 70 µm noise at 0.171 mm spacing, every pixel at
    // a depth jump flying (found by a held-out sweep of our simulator, 2026-12-25): on the side
    // of the hole nearer the scanner the roll-off ends a slice below the face band (its last
    // pixels flown off, the rest past the incidence limit), and the points the depth slices
    // selected there had been carried down by the noise from further out on the profile, which
    // moved its axis about 40 µm towards the scanner: centres 41–57 µm off, mean 47.5 µm, one
    // of them at 3.8 of its standard errors, every gate passed. Taking each point's expected
    // share of that off (Tweedie's formula, `edge/depth_selection.rs`) would put them 11.7 µm
    // off on average, but on scans whose noise does not grow with incidence as modelled it
    // moves centres the wrong way; so how far it would move the axis is in the standard errors:
    // the centres unchanged, none beyond 2 of its standard errors. The bound is 3.
    let case = judged_by_its_test(
        "63 mm, 0.85 mm round, 70 µm noise, 0.171 mm, every jump pixel flying",
        FlangeModel {
            round_mm: 0.85,
            ..FlangeModel::new(FlangeSpec::from_designation("ISO 9409-1-63-6-M6").unwrap())
        },
        ScannerModel {
            flying_probability: 1.0,
            ..sensor(0.171, 0.07)
        },
        Export::default(),
    );
    let r = measure(&case);
    mean_squared_z(&r);
    let passed: Vec<&Measured> = r.iter().filter(|x| x.passed).collect();
    assert!(passed.len() >= 7, "{} of 8 pass", passed.len());
    for x in &passed {
        assert!(
            x.error_um <= 3.0 * x.std_um,
            "{:.1} µm off at {:.1}",
            x.error_um,
            x.std_um
        );
    }
}

#[test]
fn where_a_sparse_rims_veil_is_thin_or_lies_over_its_roll_off_the_centre_states_its_doubt() {
    // A 100 mm flange at 0.58 mm spacing resampled into 0.685 mm cubes, 77 µm noise, an 0.85 mm
    // round, every pixel at a depth jump flying, tilts to 26° (found by a held-out sweep of our
    // simulator, 2026-12-25). The near side loses its edge pixel (its roll-off within the face
    // band is about a pixel wide) while the far side keeps the roll-off's top: the centres lie
    // 107–258 µm off, towards the scanner. The mixed pixels below the near side say so, but at
    // this spacing they are few (in the sweep 34–47 against the 42–54 a plain veil needs) or
    // mixed with the roll-off's own points (rank correlation −0.38), and two of these eight
    // were at 3.2 and 4.9 of their standard errors, every gate passed. A veil short of the
    // density by less than two of its count's Poisson deviations, or over a roll-off, now
    // counts by its share: none beyond 1.3 of its standard errors. The bound is 3. The centres
    // themselves are as far off as before (no target for this kind).
    let case = judged_by_its_test(
        "100 mm, 0.85 mm round, 77 µm noise, 0.58 mm in 0.685 mm cubes, every jump pixel flying",
        FlangeModel {
            round_mm: 0.85,
            ..FlangeModel::new(FlangeSpec::from_designation("ISO 9409-1-100-6-M8").unwrap())
        },
        ScannerModel {
            flying_probability: 1.0,
            outlier_fraction: 0.0,
            distortion: 0.1,
            ..sensor(0.579, 0.0766)
        },
        Export {
            resample_mm: Some(0.685),
            ..Export::default()
        },
    );
    let r = measure_at(&case, 26.0);
    mean_squared_z(&r);
    each_passed_within(&r, 3.0);
}

#[test]
fn where_few_lattice_pairs_show_the_near_sides_mixed_pixels_its_veil_still_counts() {
    // A 31.5 mm flange at 0.33 mm spacing under 72 µm noise, a sharp rim, every pixel at a depth
    // jump flying, tilts to 28°, shuffled (found by a held-out sweep of our simulator,
    // 2026-12-25): the lattice method's pairs on the near side span mixed pixels less often than
    // most (0.42 and 0.49 on the sweep's two), so the veil below that side was not looked at:
    // here the centres lie 105–190 µm off, and four of these eight were at 3.3–7.3 of their
    // standard errors (mean |e|²/σ² 15.4), every gate passed. From a quarter of the pairs on,
    // the veil counts in part: none beyond 1.6 (mean 1.51). The bound is 3; the centres are as
    // far off as before.
    let case = judged_by_its_test(
        "31.5 mm, 0.33 mm, 72 µm noise, every jump pixel flying, tilts to 28°",
        FlangeModel::new(FlangeSpec::from_designation("ISO 9409-1-31.5-4-M5").unwrap()),
        ScannerModel {
            flying_probability: 1.0,
            outlier_fraction: 0.0,
            ..sensor(0.33, 0.0717)
        },
        Export {
            shuffle: true,
            ..Export::default()
        },
    );
    let r = measure_at(&case, 28.4);
    mean_squared_z(&r);
    each_passed_within(&r, 3.0);
}

#[test]
fn where_the_rim_profile_takes_the_centre_its_roll_off_seen_all_round_stands_for_the_coverage() {
    // A 0.96 mm round at 0.262 mm spacing under 80 µm noise, tilts up to 12°, shuffled (found
    // by a random sweep of an independent simulator, 2026-12-24): the rim profile, seen in at
    // least 34 of 36 sectors of every depth slice it fits, gives the centre, but the lattice
    // method's edge samples missed sectors, and two of these eight were refused for coverage
    // (280°, under 300°) at 29 and 46 µm off with standard errors of 22 and 25 µm. The
    // estimate the TCP comes from is seen all round: all eight pass, none beyond 4 of its
    // standard errors.
    let case = judged_by_its_test(
        "0.96 mm round, 80 µm noise, 0.262 mm, tilts to 12°",
        FlangeModel {
            round_mm: 0.96,
            ..flange()
        },
        sensor(0.262, 0.08),
        Export {
            shuffle: true,
            ..Export::default()
        },
    );
    let r = measure_at(&case, 12.0);
    mean_squared_z(&r);
    for (k, x) in r.iter().enumerate() {
        assert!(x.passed, "scan {k} refused");
        assert!(
            x.error_um <= 4.0 * x.std_um,
            "scan {k}: {:.1} µm off at {:.1}",
            x.error_um,
            x.std_um
        );
    }
}

#[test]
fn where_the_rim_profile_takes_the_centre_its_roll_off_points_stand_for_the_edge_samples() {
    // A 31.5 mm flange with a 0.88 mm round at 0.096 mm spacing under 21 µm noise, tilts to 8°
    // (found by a held-out sweep of our simulator, 2026-12-25): the rim profile, seen all round,
    // gives the centre, but the roll-off takes the face band's edge away from the lattice
    // method's pairs, and three of these eight kept fewer than a quarter of the samples a whole
    // edge gives (160 of 741 in the sweep): refused for it at 1.3–3.5 µm off. The estimate the
    // TCP comes from holds thousands of points: all eight pass, none beyond 4 of its standard
    // errors.
    let case = judged_by_its_test(
        "31.5 mm, 0.88 mm round, 21 µm noise, 0.096 mm, tilts to 8°",
        FlangeModel {
            round_mm: 0.88,
            ..FlangeModel::new(FlangeSpec::from_designation("ISO 9409-1-31.5-4-M5").unwrap())
        },
        ScannerModel {
            flying_probability: 0.6,
            ..sensor(0.096, 0.021)
        },
        Export::default(),
    );
    let r = measure_at(&case, 8.0);
    mean_squared_z(&r);
    each_passed_within(&r, 4.0);
}

#[test]
fn where_the_corrected_rim_profile_goes_back_and_forth_its_depth_selection_is_still_stated() {
    // A 63 mm flange with a 0.35 mm round at 0.166 mm spacing under 39 µm noise, the edge pixels
    // lifted 0.07 mm, resampled into 0.211 mm cubes (found by a held-out sweep of our simulator,
    // 2026-12-25). The rim profile gives the centre; fitted again with each point's expected
    // depth-selection error taken off, it went back and forth between two states, a small part
    // of a standard error apart, until it ran out of iterations, and the term it gives the
    // standard errors was left out (null in the JSON; 11.0 µm standard error at 10.8 µm off).
    // It now settles halfway between them (18.8 µm).
    let model = FlangeModel {
        round_mm: 0.35,
        ..FlangeModel::new(FlangeSpec::from_designation("ISO 9409-1-63-6-M6").unwrap())
    };
    let (name, t, tcp) = first_of_two(
        &model,
        ScannerModel {
            flying_probability: 0.0,
            edge_lift_mm: 0.07,
            ..sensor(0.166, 0.0394)
        },
        Export {
            resample_mm: Some(0.211),
            ..Export::default()
        },
        11.7,
        4921,
    );
    let profile = t
        .rim_profile
        .expect("the improved method judges a rim profile");
    let error_um = 1000.0 * (t.center - tcp).norm();
    println!(
        "{name}: {error_um:.1} µm off, standard error {:.1} µm, depth selection {:?} mm",
        1000.0 * t.center_std_mm.norm(),
        profile.depth_selection_mm
    );
    assert!(profile.used, "{}", profile.reason);
    assert!(
        profile.depth_selection_mm.is_some(),
        "the depth selection's term was left out"
    );
}

#[test]
fn where_the_two_edge_methods_disagree_the_lattice_methods_centre_states_the_difference() {
    // A 100 mm flange with a 0.74 mm chamfer at 0.188 mm spacing under 30 µm noise, tilted 35°,
    // shuffled (found by a held-out sweep of our simulator, 2026-12-25): the far side's chamfer
    // lies in the face band, the near side's is turned away, and the lattice method's centre
    // lay 27.7 µm off at 4.1 of its standard errors, its gate passed, with no term that saw it.
    // The boundary method, measured alongside, puts the centre 26 µm away (± 21 µm), more than
    // the two standard errors combined: the difference is now in the lattice method's standard
    // errors (6.7 → 26.9 µm).
    let model = FlangeModel {
        chamfer_mm: 0.74,
        ..FlangeModel::new(FlangeSpec::from_designation("ISO 9409-1-100-6-M8").unwrap())
    };
    let (name, t, tcp) = first_of_two(
        &model,
        ScannerModel {
            distortion: -0.05,
            ..sensor(0.188, 0.03)
        },
        Export {
            shuffle: true,
            ..Export::default()
        },
        34.7,
        4824,
    );
    let error_um = 1000.0 * (t.center - tcp).norm();
    let std_um = 1000.0 * t.center_std_mm.norm();
    println!(
        "{name}: {error_um:.1} µm off, standard error {std_um:.1} µm, edge {:?}",
        t.edge.name
    );
    assert!(t.quality.ok);
    assert!(
        error_um <= 3.0 * std_um,
        "{error_um:.1} µm off at {std_um:.1}"
    );
    assert!(
        t.warnings
            .iter()
            .any(|w| w.contains("the boundary method's centre")),
        "{:#?}",
        t.warnings
    );
}

#[test]
fn where_the_lattice_method_finds_no_pairs_the_boundary_method_measures_the_scan() {
    // Found by a random sweep of the realism options (2026-12-17): a 0.25 mm scan merged with
    // a second camera 80 mm along x, shuffled, a 0.4 mm rounded rim, a table behind. On its third
    // position the first camera's lattice is clear (the evidence chooses the lattice method),
    // but the second camera's face points sit between its nodes and no pair across the edge is
    // found: `tcp` used to fail with "only 0 point pairs straddle the hole edge". The boundary
    // method needs no lattice and measures it (20.3 µm off, standard error 10.4 µm; 17.8 µm when
    // this was written).
    let model = FlangeModel {
        round_mm: 0.4,
        ..flange()
    };
    let spec = SessionSpec {
        positions: 4,
        tilt_deg: 10.0,
        background: true,
        export: Export {
            shuffle: true,
            ..Export::default()
        },
        ..session(
            Part::Flange(model.clone()),
            ScannerModel {
                spacing_mm: 0.25,
                noise_mm: 0.01,
                flying_probability: 0.0,
                baseline_mm: Some(80.0),
                ..ScannerModel::default()
            },
            328,
        )
    };
    let (name, points, tcp) = position(&spec, 2);
    let t = measured_with(&points, &model.spec);
    let e = (t.center - tcp).norm();
    println!(
        "{}: {:.1} µm off, standard error {:.1} µm, edge {} ({})",
        name,
        e * 1000.0,
        t.center_std_mm.norm() * 1000.0,
        t.edge.name.name(),
        t.edge.reason
    );
    assert_eq!(t.edge.name.name(), "boundary");
    assert!(
        t.edge
            .reason
            .contains("lattice method found too few samples"),
        "{}",
        t.edge.reason
    );
    assert!(t
        .warnings
        .iter()
        .any(|w| w.contains("lattice method failed")));
    assert!(t.quality.ok, "{:?}", t.quality.reasons);
    assert!(e <= 4.0 * t.center_std_mm.norm(), "{e} mm off");
    // Asked for, the lattice method's error stands.
    let asked = measure_tcp(
        &points,
        &TcpSettings {
            edge: flangecal::flange::EdgeChoice::Lattice,
            flange: Some(model.spec.clone()),
            ..TcpSettings::default()
        },
    );
    assert!(
        matches!(asked, Err(TcpError::TooFewEdgeSamples { found: 0, .. })),
        "{asked:?}"
    );
}

#[test]
fn a_rounded_wall_facing_the_scanner_does_not_set_the_face_thresholds() {
    // Found after a random sweep of the realism options (2026-12-24) refused a rounded, then
    // resampled scan 2 mm off: coordinates rounded to 0.05 mm, 8 µm noise, a table behind the
    // flange facing the scanner. Lined up with the axes, the table rounds to one value and
    // shows no scatter at all; its noise set every threshold
    // (1.5 µm), and the face at an angle to the axes (scattered by the rounding's 14 µm) fell
    // apart into slabs smaller than a plane may be. On this position no face was found at all
    // ("no empty circular hole of plausible size" in the table, the only plane); without the
    // nominal flange the table, with the flange's shadow as its hole, was chosen and the gate
    // refused it (fit RMS, coverage). The noise is now at least the rounding's σ q/√12.
    let spec = SessionSpec {
        positions: 3,
        background: true,
        ..session(
            Part::Flange(flange()),
            ScannerModel {
                quantisation_mm: Some(0.05),
                ..sensor(0.15, 0.008)
            },
            11,
        )
    };
    let (name, points, tcp) = position(&spec, 2);
    let t = measured_with(&points, &flange().spec);
    let e = (t.center - tcp).norm();
    println!(
        "{}: noise {:.4} mm, face {} points, {:.1} µm off, standard error {:.1} µm, gate {:?}",
        name,
        t.scan.noise_mm,
        t.face_points,
        e * 1000.0,
        t.center_std_mm.norm() * 1000.0,
        t.quality.failed
    );
    assert!((t.scan.noise_mm - 0.05 / 12f64.sqrt()).abs() < 1e-3);
    assert!(t.quality.ok, "{:?}", t.quality.reasons);
    assert!(e < 0.010, "{:.1} µm off", e * 1000.0);
}

#[test]
fn where_the_rim_profile_takes_the_centre_the_near_sides_veil_stays_in_its_standard_errors() {
    // Found by a random sweep of the realism options (2026-12-24): a face-only export at
    // 0.06 mm spacing, 33 µm noise, coordinates rounded to 0.1 mm, a 0.3 mm chamfer, the face
    // 17° from the scanner. The veil test takes the points below the near edge for mixed
    // pixels and the rim profile refines the centre; the profile's standard errors used to
    // replace the boundary method's, veil term and all, while the warning said it was in them.
    let model = FlangeModel {
        chamfer_mm: 0.3,
        ..flange()
    };
    let spec = SessionSpec {
        positions: 2,
        tilt_deg: 27.0,
        export: Export {
            face_only_mm: Some(1.0),
            ..Export::default()
        },
        ..session(
            Part::Flange(model.clone()),
            ScannerModel {
                quantisation_mm: Some(0.1),
                flying_probability: 0.0,
                ..sensor(0.06, 0.033)
            },
            728,
        )
    };
    let (name, points, tcp) = position(&spec, 1);
    let t = measured_with(&points, &model.spec);
    let e = (t.center - tcp).norm();
    let std = t.center_std_mm.norm();
    println!(
        "{}: {:.1} µm off, standard error {:.1} µm, rim profile {:?}",
        name,
        e * 1000.0,
        std * 1000.0,
        t.rim_profile.as_ref().map(|r| r.used)
    );
    assert!(t.rim_profile.as_ref().is_some_and(|r| r.used));
    // The warning's own figure: how far the centre may lie towards the scanner (mm).
    let veil = t
        .warnings
        .iter()
        .find(|w| w.contains("look mixed"))
        .expect("the veil test fires on this scan");
    let shift: f64 = veil
        .split("and the centre ")
        .nth(1)
        .and_then(|rest| rest.split(" mm towards").next())
        .and_then(|x| x.parse().ok())
        .unwrap_or_else(|| panic!("no centre shift in {veil}"));
    assert!(shift > 0.005, "{veil}");
    assert!(
        std >= shift,
        "standard error {std} mm, the veil's {shift} mm"
    );
    assert!(t.quality.ok && e < 2.0 * std);
}

#[test]
fn a_quiet_table_behind_a_noisier_face_does_not_set_the_face_thresholds() {
    // A table is often quieter than the flange (white and matte against bare metal). Here the
    // face has 40 µm of noise and a table 60 mm behind it 5 µm, with five times the face's
    // points: the scan's noise was the table's, and the MSAC threshold from it (17 µm) cut the
    // face into slabs. The nearest slab, a fifth of the face, was measured: 36 µm off at a
    // standard error of 14 µm. The face's own noise now sets the thresholds: 1.4 µm.
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    let spec = SessionSpec {
        positions: 1,
        ..session(Part::Flange(flange()), sensor(0.12, 0.04), 21)
    };
    let (name, mut points, tcp) = position(&spec, 0);
    // The table: across the line of sight 60 mm behind the flange, tilted by 0.1 rad, on a
    // 0.2 mm grid 260 mm square, with the flange's shadow (45 mm about the line of sight
    // through the TCP) left out.
    let sight = tcp.coords.normalize();
    let a = sight.cross(&nalgebra::Vector3::x()).normalize();
    let b = sight.cross(&a);
    let origin = tcp + sight * 60.0;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let noise = Normal::new(0.0, 0.005).unwrap();
    let steps = 1300;
    for i in 0..steps {
        for j in 0..steps {
            let (u, v) = (
                (i as f64 - steps as f64 / 2.0) * 0.2,
                (j as f64 - steps as f64 / 2.0) * 0.2,
            );
            let q = origin + a * u + b * v - sight * (0.1 * u + noise.sample(&mut rng));
            let ray = q.coords.normalize();
            let nearest = ray * tcp.coords.dot(&ray);
            if (nearest - tcp.coords).norm() > 45.0 {
                points.push(q);
            }
        }
    }
    let t = measured_with(&points, &flange().spec);
    let e = (t.center - tcp).norm();
    println!(
        "{} + table: scan noise {:.4} mm, face {} points, {:.1} µm off, standard error {:.1} µm",
        name,
        t.scan.noise_mm,
        t.face_points,
        e * 1000.0,
        t.center_std_mm.norm() * 1000.0
    );
    assert!(t.scan.noise_mm < 0.01, "the table is the dominant plane");
    assert!(t.warnings.iter().any(|w| w.contains("extracted again")));
    assert!(t.quality.ok, "{:?}", t.quality.reasons);
    assert!(e < 0.010, "{:.1} µm off", e * 1000.0);
}

/// The points of a scan of our simulator (a pinhole camera at the origin, no distortion, one
/// camera) with its depth image smoothed over `sigma_px` pixels, blind to depth jumps: each
/// point's range replaced by the Gaussian-weighted mean of the ranges its neighbouring pixels
/// returned, along its own ray.
fn smoothed(points: Vec<Point3<f64>>, scanner: &ScannerModel, sigma_px: f64) -> Vec<Point3<f64>> {
    let pitch = scanner.spacing_mm / scanner.working_distance_mm;
    let pixel = |p: &Point3<f64>| {
        (
            (p.x / p.z / pitch).round() as i64,
            (p.y / p.z / pitch).round() as i64,
        )
    };
    let range: std::collections::HashMap<(i64, i64), f64> =
        points.iter().map(|p| (pixel(p), p.coords.norm())).collect();
    let reach = (3.0 * sigma_px).ceil() as i64;
    points
        .iter()
        .map(|p| {
            let (i, j) = pixel(p);
            let (mut sum, mut weight) = (0.0, 0.0);
            for a in -reach..=reach {
                for b in -reach..=reach {
                    if let Some(t) = range.get(&(i + a, j + b)) {
                        let w = (-((a * a + b * b) as f64) / (2.0 * sigma_px * sigma_px)).exp();
                        sum += w * t;
                        weight += w;
                    }
                }
            }
            Point3::from(p.coords.normalize() * (sum / weight))
        })
        .collect()
}

#[test]
fn a_depth_image_smoothed_across_the_holes_edge_states_its_doubt() {
    // Scanner software that smooths its depth image blind to depth jumps pulls the face's pixels
    // next to the hole towards the recess's bottom on the side nearer the scanner, and every
    // estimator puts the centre towards the scanner by about half the smoothing's width or more.
    // Here our simulator's scans (0.12 mm, 15 µm noise, flying pixels, outliers) with their
    // depth image smoothed over 0.8 pixels afterwards: the centres lie 60–183 µm off. Before the
    // smoothing was read off the face's noise, 6 of the 8 were silent (mean |e|²/σ² 55, every
    // gate passed; the independent simulator's smoothed scans: 130–470); now the smoothing's
    // width is in the standard errors on every scan: 0.72. The bound is a guard at about 2 × that;
    // the centres themselves are not mended (the target, 5 µm, is not met).
    let scanner = sensor(0.12, 0.015);
    let case = judged_by_its_test(
        "smoothed over 0.8 pixels",
        flange(),
        scanner.clone(),
        Export::default(),
    );
    let r = measure_exported(&case, 20.0, &|points| smoothed(points, &scanner, 0.8));
    let mean = mean_squared_z(&r);
    let said = r
        .iter()
        .filter(|x| x.warns("smooths its depth image"))
        .count();
    assert_eq!(said, r.len(), "the smear stated on every scan");
    assert!(mean <= 1.5, "mean |e|²/σ² {mean:.2}");
    // The same scans unsmoothed: no smoothing read.
    let r = measure(&case);
    assert!(r.iter().all(|x| !x.warns("smooths its depth image")));
}

/// The points of a scan of our simulator (a pinhole camera at the origin), exported face-only
/// (the points within 1 mm of the true face plane) by a scanner that lost the face's pixels
/// straddling the hole's edge where the face runs into the deep hole: the face points whose
/// rays cross the plane outside the true edge circle of radius `radius` by less than
/// `share` × `spacing` × (1 + cos φ) / 2 are left out, φ from the in-plane direction to the
/// scanner. That loss is the independent simulator's, whose pixels average their sub-rays: a
/// pixel on the near side that straddles the edge takes part of the recess's depth and falls
/// past the export's cut, one on the far side runs into the wall it sees and is kept (the
/// pattern fades round the hole as (1 + cos φ) / 2, which a circle's centre and radius absorb
/// whole).
fn near_side_pixels_lost_face_only(
    points: Vec<Point3<f64>>,
    truth: &TruthPosition,
    (radius, spacing, share): (f64, f64, f64),
) -> Vec<Point3<f64>> {
    let tcp = Point3::from(truth.tcp_scanner);
    let mut normal = nalgebra::Vector3::from(truth.normal_scanner);
    if normal.dot(&tcp.coords) > 0.0 {
        normal = -normal;
    }
    let towards = -tcp.coords - normal * normal.dot(&-tcp.coords);
    let towards = towards.normalize();
    points
        .into_iter()
        .filter(|p| {
            let crossing = p.coords * (tcp.coords.dot(&normal) / p.coords.dot(&normal));
            let q = crossing - tcp.coords;
            let r = q.norm();
            let cos = q.dot(&towards) / r.max(1e-12);
            let lost = r >= radius && r < radius + share * spacing * (1.0 + cos) / 2.0;
            !lost && (p - tcp).dot(&normal).abs() <= 1.0
        })
        .collect()
}

#[test]
fn a_face_only_export_that_lost_the_near_sides_edge_pixels_takes_the_far_wall_or_the_bore() {
    // A scanner whose pixels average their footprints loses, in a face-only export, the face's
    // pixels that straddle the edge on the side of the hole nearer the scanner and keeps the
    // far side's: the edge circle's centre moves towards the scanner, and no shape of the edge
    // shows it (an independent simulator's such scans were 24–144 µm off at 12–53 of their
    // standard errors, every gate passed). Here our simulator's scans of a 100 mm flange
    // (0.25 mm, 10 µm noise, no flying pixels, tilts to 30°) lose half a pixel so: 62–73 µm
    // off, |e|²/σ² 90–358 before (all eight silent). With the nominal flange, the bore's wall on
    // the far side, an arc of its radius, disagrees with the centre: the centre takes the
    // wall's axis along the view, and the difference is in the standard errors there. On the
    // seven that say so the centre comes within 8–10 µm (the arc's radius is the middle of the
    // H7 zone, a quarter of IT7 = 7.5 µm above this simulator's nominal bore, which moves the
    // axis about 1.2 times that along the view on a ±70° arc), at |e|²/σ² 0.03 at most. The
    // one that does not (tilted 9°: its wall lies past the scanner's incidence limit, too few
    // points) stays 62 µm off; its edge lies 48 µm beyond the top of the bore's H7 zone while
    // its near side shows nothing below the face band, and that bound (58 µm along the view)
    // is in its standard errors: |e|²/σ² 358 → 1.1. The bounds are guards.
    let spec = FlangeSpec::from_designation("ISO 9409-1-100-6-M8").unwrap();
    let radius = spec.centring_radius_mm();
    let scanner = ScannerModel {
        flying_probability: 0.0,
        ..sensor(0.25, 0.01)
    };
    let case = judged_by_its_test(
        "near side's edge pixels lost, face-only",
        FlangeModel::new(spec),
        scanner.clone(),
        Export::default(),
    );
    let r = measure_transformed(&case, 30.0, &|points, truth| {
        near_side_pixels_lost_face_only(points, truth, (radius, scanner.spacing_mm, 0.5))
    });
    let said: Vec<&Measured> = r
        .iter()
        .filter(|x| x.warns("an arc of the nominal bore's radius"))
        .collect();
    println!("{} of {} scans warned", said.len(), r.len());
    assert!(said.len() >= 6, "the far wall's disagreement stated");
    assert!(r.iter().all(|x| x.passed), "the gate passes every scan");
    let beyond = "beyond the top of the nominal bore's H7 zone";
    assert!(
        r.iter()
            .all(|x| x.warns("an arc of the nominal bore's radius") || x.warns(beyond)),
        "every scan states the far wall or the edge beyond the bore"
    );
    let z_all = mean_squared_z(&r);
    assert!(z_all <= 2.0, "mean |e|²/σ² {z_all:.2} over all the scans");
    // The wall's allowance for the bore's zone and its fit: 9 µm and a few more.
    for x in &said {
        assert!(
            x.error_um <= 15.0,
            "{:.1} µm off after the wall's axis",
            x.error_um
        );
    }
    let z = said
        .iter()
        .map(|x| (x.error_um / x.std_um).powi(2))
        .sum::<f64>()
        / said.len() as f64;
    assert!(z <= 2.0, "mean |e|²/σ² {z:.2} where stated");
}
