//! `flangecal demo`: simulate a 13-position ISO 9409-1-50 session and a 5-position setting
//! ring, run calibrate, study and ring on them, write every report, and print the headline
//! numbers against the simulated truth.

use super::{at_least_one, positive_mm, report, write_outputs};
use flangecal::calib::{default_ks, run_study, CalibSettings, StudySettings};
use flangecal::flange::{FlangeSpec, TcpSettings};
use flangecal::pipeline::measure_session;
use flangecal::pipeline::read_clouds;
use flangecal::report::{calibration_section, ring_section, study_section, Section, Table};
use flangecal::ring_check::{check_ring, RingCheck, RingCheckSettings};
use flangecal::schema::{to_json, CalibrationDoc, DemoDoc, Document, Headline, RingDoc, StudyDoc};
use flangecal::sim::compare::{rotation_error_deg, worst_over_volume};
use flangecal::sim::{generate, FlangeModel, Part, RingModel, ScannerModel, SessionSpec, Truth};
use nalgebra::Point3;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// Output folder (refused when it holds files unless --force).
    #[arg(long, default_value = "reports/demo")]
    pub out: PathBuf,
    /// Point spacing of the simulated scans at 760 mm (mm).
    #[arg(long, default_value_t = 0.12, value_parser = positive_mm)]
    pub spacing: f64,
    /// Repeats per ring scan.
    #[arg(long, default_value_t = 100, value_parser = at_least_one)]
    pub repeat: usize,
    /// Replace the files of an earlier demo in --out.
    #[arg(long)]
    pub force: bool,
}

fn spec(part: Part, positions: usize, spacing: f64, seed: u64) -> SessionSpec {
    SessionSpec {
        part,
        positions,
        scanner: ScannerModel {
            spacing_mm: spacing,
            noise_mm: 0.015,
            outlier_fraction: 0.01,
            flying_probability: 0.3,
            ..ScannerModel::default()
        },
        tilt_deg: 20.0,
        robot_noise_mm: 0.02,
        robot_error: flangecal::sim::RobotError::None,
        background: false,
        format: flangecal::io::Format::Laz,
        export: Default::default(),
        seed,
    }
}

/// Refuses a folder that holds files unless `force`.
fn check_out(dir: &Path, force: bool) -> anyhow::Result<()> {
    if !force && dir.is_dir() && std::fs::read_dir(dir)?.next().is_some() {
        anyhow::bail!(
            "{}: holds files of an earlier run; pass --force to replace them or --out another folder",
            dir.display()
        );
    }
    Ok(())
}

fn headline_section(h: &Headline, truth: &Truth, ring: &RingCheck) -> Section {
    let k = h
        .recommended_k_0_1mm
        .map_or("not reached".to_string(), |k| k.to_string());
    Section {
        heading: "Headline (against the simulated truth)".into(),
        paragraphs: vec![format!(
            "A simulated {} session of {} positions and a {}-position setting ring (bore {:.3} mm), scanned at 0.015 mm depth noise with 1 % outliers and flying pixels, robot repeatability σ 0.02 mm per axis.",
            truth.flange.as_deref().unwrap_or("flange"),
            truth.positions.len(),
            ring.positions.len() + ring.failures.len(),
            ring.nominal_diameter_mm
        )],
        tables: vec![Table {
            header: vec!["figure".into(), "value".into()],
            rows: vec![
                vec!["TCP centre error, mean / worst".into(), format!("{:.1} / {:.1} µm", h.tcp_error_um[0], h.tcp_error_um[1])],
                vec!["calibration, worst over the measuring volume".into(), format!("{:.4} mm", h.calibration_worst_mm)],
                vec!["calibration, rotation error".into(), format!("{:.5}°", h.calibration_rotation_deg)],
                vec!["smallest k for < 0.1 mm in 95 % of subsets".into(), k],
                vec!["ring, worst |diameter − nominal|".into(), h.ring_error_um.map_or("no measurement".into(), |e| format!("{e:.1} µm"))],
            ],
        }],
        charts: Vec::new(),
    }
}

fn tcp_errors(cal: &CalibrationDoc, truth: &Truth) -> [f64; 2] {
    let errs: Vec<f64> = cal
        .positions
        .iter()
        .zip(&truth.positions)
        .filter_map(|(p, t)| {
            let m = Point3::from(p.tcp_scanner?);
            Some((m - Point3::from(t.tcp_scanner)).norm() * 1000.0)
        })
        .collect();
    let mean = errs.iter().sum::<f64>() / errs.len().max(1) as f64;
    [mean, errs.iter().copied().fold(0.0, f64::max)]
}

pub fn run(args: &DemoArgs, json: bool, seed: u64) -> anyhow::Result<()> {
    let t0 = Instant::now();
    check_out(&args.out, args.force)?;
    let progress = |label: &'static str| super::progress_bar(label, json);
    let flange = FlangeSpec::from_designation("ISO 9409-1-50-4-M6")?;
    let session_dir = args.out.join("session");
    let ring_dir = args.out.join("ring");
    let ring_seed = flangecal::seed::derive_path(seed, &[flangecal::seed::Stream::SimRing as u64]);
    let truth = generate(
        &spec(
            Part::Flange(FlangeModel::new(flange.clone())),
            13,
            args.spacing,
            seed,
        ),
        &session_dir,
        true,
        &progress("simulating flange positions"),
    )?;
    let ring_truth = generate(
        &spec(Part::Ring(RingModel::default()), 5, args.spacing, ring_seed),
        &ring_dir,
        true,
        &progress("simulating ring positions  "),
    )?;
    let manifest = session_dir.join("session.toml");
    let tcp = TcpSettings {
        flange: Some(flange),
        seed,
        ..TcpSettings::default()
    };
    let cal_settings = CalibSettings {
        seed,
        ..CalibSettings::default()
    };
    let measured = measure_session(&manifest, &tcp, &progress("measuring TCPs             "))?;
    let calibration = measured.calibrate(&cal_settings)?;
    let cal = measured.document(&calibration, &cal_settings);
    let pairs = cal.used_pairs(&manifest)?;
    let study = run_study(
        &pairs,
        &StudySettings {
            ks: default_ks(pairs.len()),
            seed,
            ..StudySettings::default()
        },
    )?;
    let ring_settings = RingCheckSettings {
        repeat: args.repeat,
        tcp: TcpSettings {
            seed,
            ..TcpSettings::default()
        },
        ..RingCheckSettings::default()
    };
    let ring_clouds: Vec<PathBuf> = ring_truth
        .positions
        .iter()
        .map(|p| ring_dir.join(&p.cloud))
        .collect();
    let clouds = read_clouds(&ring_clouds, &Default::default(), &super::print_warnings)?;
    let views: Vec<(String, &[Point3<f64>])> = clouds
        .iter()
        .map(|(n, c)| (n.clone(), c.points.as_slice()))
        .collect();
    let ring = check_ring(
        &views,
        &ring_settings,
        false,
        &progress("measuring rings            "),
    );
    let true_t = truth
        .scanner_to_base
        .expect("a flange session has its transform");
    let scanner = ScannerModel::default();
    let headline = Headline {
        tcp_error_um: tcp_errors(&cal, &truth),
        calibration_worst_mm: worst_over_volume(
            &true_t,
            &cal.scanner_to_base,
            scanner.volume_mm,
            scanner.working_distance_mm,
        ),
        calibration_rotation_deg: rotation_error_deg(&true_t, &cal.scanner_to_base),
        recommended_k_0_1mm: study.recommended_k.get("0.1").copied().flatten(),
        ring_error_um: ring.diameter_error_mm.map(|e| e * 1000.0),
        time_s: t0.elapsed().as_secs_f64(),
    };
    let inputs = vec![
        (
            "session".into(),
            format!("{} (simulated, seed {seed})", manifest.display()),
        ),
        (
            "ring scans".into(),
            format!("{} (simulated, seed {})", ring_dir.display(), ring_seed),
        ),
        (
            "settings".into(),
            format!(
                "spacing {} mm, 13 flange positions, 5 ring positions, {} ring repeats",
                args.spacing, args.repeat
            ),
        ),
    ];
    let report = report(
        "flangecal demo: calibration, study and setting-ring check",
        inputs,
        vec![
            headline_section(&headline, &truth, &ring),
            calibration_section(&cal, &measured.edge_profiles()),
            study_section(&study),
            ring_section(&ring),
        ],
        seed,
    );
    let documents = vec![
        ("calibration.json".to_string(), to_json(&cal)),
        (
            "study.json".to_string(),
            to_json(&StudyDoc::new(manifest.clone(), study.clone())),
        ),
        (
            "ring.json".to_string(),
            to_json(&RingDoc::new(ring_clouds.clone(), ring.clone())),
        ),
    ];
    write_outputs(&args.out, documents, &report, true)?;
    if json {
        outln!(
            "{}",
            to_json(&DemoDoc {
                schema: DemoDoc::schema(),
                out: args.out.clone(),
                headline,
            })
            .trim_end()
        );
    } else {
        outln!("TCP accuracy      mean {:.1} µm, worst {:.1} µm over {} positions (vs the simulated truth)", headline.tcp_error_um[0], headline.tcp_error_um[1], truth.positions.len());
        outln!("calibration       worst {:.4} mm over the 260 × 215 × 140 mm volume, rotation {:.5}°, RMSE {:.4} mm", headline.calibration_worst_mm, headline.calibration_rotation_deg, cal.rmse_mm);
        outln!(
            "study             < 0.1 mm in 95 % of subsets from k = {}",
            headline
                .recommended_k_0_1mm
                .map_or("(not reached)".into(), |k| k.to_string())
        );
        outln!(
            "setting ring      worst |Ø − {:.3}| = {} over {} positions: {}",
            ring.nominal_diameter_mm,
            headline
                .ring_error_um
                .map_or("(no measurement)".into(), |e| format!("{e:.1} µm")),
            ring.positions.len(),
            if ring.pass { "PASS" } else { "FAIL" }
        );
        outln!(
            "reports           {}/report.html (and report.md, *.json, *.svg) in {:.1} s",
            args.out.display(),
            headline.time_s
        );
    }
    Ok(())
}
