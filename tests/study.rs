//! The leave-k-out study against a brute-force reference written plainly here (every subset by
//! bitmask, each fitted with the general Umeyama of geometry::rigid), its subset counts, and the
//! same result whatever the thread count.

use flangecal::calib::{run_study, Correspondence, StudySettings};
use flangecal::geometry::fit_similarity;
use flangecal::schema::{self, CalibrationDoc, StudyDoc};
use nalgebra::{Point3, Rotation3, Vector3};
use rand::{RngExt, SeedableRng};
use std::path::Path;

fn pairs(n: usize, noise_mm: f64, seed: u64) -> Vec<Correspondence> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let rot = Rotation3::from_euler_angles(0.4, -0.9, 2.2);
    let t = Vector3::new(900.0, -300.0, 850.0);
    (0..n)
        .map(|i| {
            let s = Point3::new(
                rng.random_range(-100.0..100.0),
                rng.random_range(-80.0..80.0),
                760.0 + rng.random_range(-50.0..50.0),
            );
            let noise = Vector3::new(
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            ) * noise_mm;
            Correspondence {
                name: format!("p{:02}", i + 1),
                scanner: s,
                robot: Point3::from(rot * s.coords + t + noise),
                scanner_std_mm: None,
                normals: None,
            }
        })
        .collect()
}

fn options(ks: Vec<usize>) -> StudySettings {
    StudySettings {
        ks,
        thresholds_mm: vec![0.01, 0.02, 0.05],
        max_subsets: 2_000_000,
        seed: 3,
        ..StudySettings::default()
    }
}

#[test]
fn n13_k4_to_10_runs_exactly_7722_subsets() {
    let s = run_study(&pairs(13, 0.02, 1), &options((4..=10).collect())).unwrap();
    assert_eq!(s.by_k.iter().map(|k| k.subsets).sum::<u64>(), 7722);
    assert!(s.by_k.iter().all(|k| !k.sampled));
    // More positions, smaller errors: the mean norm falls with k.
    assert!(s.by_k.first().unwrap().mean_norm_mm > s.by_k.last().unwrap().mean_norm_mm);
}

#[test]
fn statistics_match_a_brute_force_reference() {
    let ps = pairs(8, 0.03, 2);
    let study = run_study(&ps, &options(vec![4, 5, 6])).unwrap();
    for ks in &study.by_k {
        let k = ks.k;
        let mut errs: Vec<(Vector3<f64>, f64, Vec<usize>)> = Vec::new();
        // Every subset by bitmask, in lexicographic order of its sorted members.
        let mut subsets: Vec<Vec<usize>> = (0u32..1 << ps.len())
            .filter(|m| m.count_ones() as usize == k)
            .map(|m| (0..ps.len()).filter(|i| m & (1 << i) != 0).collect())
            .collect();
        subsets.sort();
        for sel in subsets {
            let src: Vec<Point3<f64>> = sel.iter().map(|&i| ps[i].scanner).collect();
            let dst: Vec<Point3<f64>> = sel.iter().map(|&i| ps[i].robot).collect();
            let t = fit_similarity(&src, &dst, None, false).unwrap();
            let held: Vec<usize> = (0..ps.len()).filter(|i| !sel.contains(i)).collect();
            let mean = held.iter().fold(Vector3::zeros(), |a, &j| {
                a + (ps[j].robot - t.apply(&ps[j].scanner))
            }) / held.len() as f64;
            errs.push((mean, mean.norm(), sel));
        }
        let m = errs.len() as f64;
        assert_eq!(ks.subsets as usize, errs.len());
        let mean = errs.iter().fold(Vector3::zeros(), |a, e| a + e.0) / m;
        let mean_abs = errs.iter().fold(Vector3::zeros(), |a, e| a + e.0.abs()) / m;
        for a in 0..3 {
            assert!((ks.mean_error_mm[a] - mean[a]).abs() < 1e-9);
            assert!((ks.mean_abs_error_mm[a] - mean_abs[a]).abs() < 1e-9);
        }
        let mut norms: Vec<f64> = errs.iter().map(|e| e.1).collect();
        assert!((ks.mean_norm_mm - norms.iter().sum::<f64>() / m).abs() < 1e-9);
        assert!(
            (ks.rms_norm_mm - (norms.iter().map(|v| v * v).sum::<f64>() / m).sqrt()).abs() < 1e-9
        );
        norms.sort_by(f64::total_cmp);
        assert!((ks.max_norm_mm - norms[norms.len() - 1]).abs() < 1e-9);
        // Percentiles by linear interpolation between order statistics.
        let pct = |q: f64| {
            let pos = q * (norms.len() - 1) as f64;
            let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
            norms[lo] + (norms[hi] - norms[lo]) * (pos - lo as f64)
        };
        assert!(
            (ks.p50_norm_mm - pct(0.5)).abs() < 1e-9
                && (ks.p95_norm_mm - pct(0.95)).abs() < 1e-9
                && (ks.p25_norm_mm - pct(0.25)).abs() < 1e-9
                && (ks.p75_norm_mm - pct(0.75)).abs() < 1e-9
                && (ks.min_norm_mm - pct(0.0)).abs() < 1e-9
        );
        for t in [0.01, 0.02, 0.05] {
            let frac = norms.iter().filter(|&&v| v < t).count() as f64 / m;
            assert!((ks.p_below[&format!("{t}")] - frac).abs() < 1e-12);
        }
        let best = errs.iter().min_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
        let names: Vec<String> = best.2.iter().map(|&i| ps[i].name.clone()).collect();
        assert_eq!(ks.best_subset.0, names);
        assert!((ks.best_subset.1 - best.1).abs() < 1e-9);
    }
}

#[test]
fn noise_free_pairs_have_no_error_and_the_result_ignores_threads() {
    let clean = run_study(&pairs(9, 0.0, 4), &options(vec![4, 6])).unwrap();
    assert!(clean.by_k.iter().all(|k| k.max_norm_mm < 1e-9));
    let ps = pairs(12, 0.02, 5);
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| run_study(&ps, &options((4..=9).collect())).unwrap());
    let many = rayon::ThreadPoolBuilder::new()
        .num_threads(4)
        .build()
        .unwrap()
        .install(|| run_study(&ps, &options((4..=9).collect())).unwrap());
    assert_eq!(
        serde_json::to_string(&one).unwrap(),
        serde_json::to_string(&many).unwrap()
    );
}

#[test]
fn sampling_above_the_limit_and_bad_sizes() {
    let ps = pairs(20, 0.02, 6);
    let opts = StudySettings {
        max_subsets: 1000,
        ..options(vec![10])
    };
    let a = run_study(&ps, &opts).unwrap();
    assert_eq!((a.by_k[0].subsets, a.by_k[0].sampled), (1000, true));
    let b = run_study(&ps, &opts).unwrap();
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap(),
        "seeded"
    );
    assert!(run_study(&ps, &options(vec![3])).is_err());
    assert!(run_study(&ps, &options(vec![20])).is_err());
}

#[test]
fn cli_reads_a_calibration_json_and_a_pairs_csv_alike() {
    let dir = tempfile::tempdir().unwrap();
    let session =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("clouds/flange_session/session.toml");
    let bin = env!("CARGO_BIN_EXE_flangecal");
    let run = |args: &[&str]| std::process::Command::new(bin).args(args).output().unwrap();
    let out = dir.path().join("cal");
    assert!(run(&[
        "calibrate",
        session.to_str().unwrap(),
        "--out",
        out.to_str().unwrap()
    ])
    .status
    .success());
    let from_cal = run(&[
        "study",
        "--json",
        out.join("calibration.json").to_str().unwrap(),
        "--k",
        "4..6",
    ]);
    assert!(
        from_cal.status.success(),
        "{}",
        String::from_utf8_lossy(&from_cal.stderr)
    );
    let a: StudyDoc = schema::parse(
        Path::new("stdout"),
        &String::from_utf8(from_cal.stdout).unwrap(),
    )
    .unwrap();
    assert_eq!(a.study.n, 13);
    // The same pairs as a CSV give the same statistics.
    let cal: CalibrationDoc = schema::read(&out.join("calibration.json")).unwrap();
    let mut csv = String::from("name,sx,sy,sz,rx,ry,rz\n");
    for p in &cal.positions {
        let (s, r) = (p.tcp_scanner.unwrap(), p.tcp_robot);
        csv.push_str(&format!(
            "{},{},{},{},{},{},{}\n",
            p.name, s[0], s[1], s[2], r[0], r[1], r[2]
        ));
    }
    let pairs_csv = dir.path().join("pairs.csv");
    std::fs::write(&pairs_csv, csv).unwrap();
    let from_csv = run(&[
        "study",
        "--json",
        pairs_csv.to_str().unwrap(),
        "--k",
        "4..6",
    ]);
    let b: StudyDoc = schema::parse(
        Path::new("stdout"),
        &String::from_utf8(from_csv.stdout).unwrap(),
    )
    .unwrap();
    assert_eq!(a.study.by_k, b.study.by_k);
    assert_eq!(a.study.by_k[0].subsets, 715);
    // k = 4 mean validation error within the 0.05 mm on this session.
    assert!(a.study.by_k[0].mean_norm_mm <= 0.05);
    let bad = run(&["study", pairs_csv.to_str().unwrap(), "--k", "3..5"]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn subset_sizes_read_from_ranges_and_lists() {
    use flangecal::calib::SubsetSizes;
    let p = |t: &str| t.parse::<SubsetSizes>().map(|s| s.0);
    assert_eq!(p("4..6"), Ok(vec![4, 5, 6]));
    assert_eq!(p("4..=6"), Ok(vec![4, 5, 6]));
    assert_eq!(p("4, 6,8"), Ok(vec![4, 6, 8]));
    assert_eq!(p("5"), Ok(vec![5]));
    assert!(p("9..4").unwrap_err().contains("empty"));
    assert!(p("a..4").is_err() && p("4,x").is_err() && p("").is_err());
}

#[test]
fn a_study_with_a_model_calibrates_each_subset_with_it() {
    use flangecal::calib::{ModelKind, StudyError};
    // A scanner scale error of 0.1 % (1 mm per metre) on top of the rigid map: every affine
    // subset follows it exactly, every rigid one cannot.
    let scaled: Vec<Correspondence> = pairs(12, 0.0, 5)
        .into_iter()
        .map(|mut p| {
            p.scanner = Point3::from(p.scanner.coords * 1.001);
            p
        })
        .collect();
    let study = |model| {
        run_study(
            &scaled,
            &StudySettings {
                model,
                ..options(vec![6, 8])
            },
        )
    };
    let (rigid, affine) = (
        study(ModelKind::Rigid).unwrap(),
        study(ModelKind::Affine).unwrap(),
    );
    for (r, a) in rigid.by_k.iter().zip(&affine.by_k) {
        println!(
            "k {}: rigid max {:.5} mm, affine max {:.2e} mm",
            r.k, r.max_norm_mm, a.max_norm_mm
        );
        assert_eq!(r.subsets, a.subsets, "the same subsets");
        assert!(a.max_norm_mm < 1e-9 && r.mean_norm_mm > 1e-3);
    }
    // A size below what the model needs is refused, naming it.
    let e = run_study(
        &scaled,
        &StudySettings {
            model: ModelKind::Poly2,
            ..options(vec![6])
        },
    )
    .unwrap_err();
    assert!(
        matches!(e, StudyError::KTooSmallForModel { needed: 12, .. }),
        "{e}"
    );
}
