//! The demo: a simulated 13-position ISO 9409-1-50 session and a 5-position setting ring,
//! calibrated, studied and checked, with every document and the report, and the headline
//! figures against the simulated truth.

use super::{measure_session, read_clouds, PipelineError};
use crate::calib::{default_ks, run_study, CalibSettings, Study, StudyError, StudySettings};
use crate::flange::{FlangeSpec, TcpSettings};
use crate::report::{
    calibration_section, ring_pictures, ring_section, study_section, Report, Section, Table,
};
use crate::ring_check::{check_ring, RingCheck, RingCheckSettings};
use crate::schema::{to_json, CalibrationDoc, Headline, RingDoc, SchemaError, StudyDoc};
use crate::seed::{derive_path, Stream};
use crate::sim::compare::{rotation_error_deg, tcp_errors_um, worst_over_volume};
use crate::sim::{generate, FlangeModel, Part, RingModel, ScannerModel, SessionSpec, SimError};
use crate::sim::{RobotError, Truth};
use nalgebra::Point3;
use std::path::{Path, PathBuf};

/// The demo's nominal flange.
pub const DEMO_FLANGE: &str = "ISO 9409-1-50-4-M6";
/// Flange positions of the demo session.
pub const FLANGE_POSITIONS: usize = 13;
/// Setting-ring positions.
pub const RING_POSITIONS: usize = 5;

/// What the demo is asked for.
#[derive(Debug, Clone)]
pub struct DemoSettings {
    /// Folder of the simulated scans, the documents and the report.
    pub out: PathBuf,
    /// Point spacing of the simulated scans at the working distance (mm).
    pub spacing_mm: f64,
    /// Repeats per ring scan.
    pub repeat: usize,
    /// The seed of everything.
    pub seed: u64,
}

/// The demo's stages, for progress.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DemoStage {
    /// Simulating the flange positions.
    SimulateFlange,
    /// Simulating the ring positions.
    SimulateRing,
    /// Measuring the flange TCPs.
    MeasureTcps,
    /// Measuring the ring scans.
    MeasureRings,
}

impl DemoStage {
    /// A label for a progress bar (all of one width).
    pub fn label(self) -> &'static str {
        match self {
            DemoStage::SimulateFlange => "simulating flange positions",
            DemoStage::SimulateRing => "simulating ring positions  ",
            DemoStage::MeasureTcps => "measuring TCPs             ",
            DemoStage::MeasureRings => "measuring rings            ",
        }
    }
}

/// Why the demo could not run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DemoError {
    /// The output folder holds files of an earlier run and replacing them was not allowed.
    #[error(
        "{0}: holds files of an earlier run; pass --force to replace them or --out another folder"
    )]
    NotEmpty(PathBuf),
    /// The output folder could not be read.
    #[error("{path}: cannot read the folder: {cause}")]
    Folder {
        /// The folder.
        path: PathBuf,
        /// What the operating system said.
        cause: std::io::Error,
    },
    /// Simulating failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// Measuring, calibrating or writing failed.
    #[error(transparent)]
    Pipeline(#[from] PipelineError),
    /// The calibration document could not give its pairs.
    #[error(transparent)]
    Schema(#[from] SchemaError),
    /// The study failed.
    #[error(transparent)]
    Study(#[from] StudyError),
}

impl DemoError {
    /// True for a measurement that ran and failed (exit code 1).
    pub fn is_measurement_failure(&self) -> bool {
        matches!(self, DemoError::Pipeline(e) if e.is_measurement_failure())
    }
}

/// Everything the demo made.
#[derive(Debug, Clone)]
pub struct DemoOutcome {
    /// The headline figures against the truth (its `time_s` is left at 0 for the caller).
    pub headline: Headline,
    /// The flange session's truth.
    pub truth: Truth,
    /// The calibration document.
    pub calibration: CalibrationDoc,
    /// The study of the calibration's used positions.
    pub study: Study,
    /// The setting-ring check.
    pub ring: RingCheck,
}

fn spec(part: Part, positions: usize, spacing_mm: f64, seed: u64) -> SessionSpec {
    SessionSpec {
        part,
        positions,
        scanner: ScannerModel {
            spacing_mm,
            noise_mm: 0.015,
            outlier_fraction: 0.01,
            flying_probability: 0.3,
            ..ScannerModel::default()
        },
        tilt_deg: 20.0,
        robot_noise_mm: 0.02,
        robot_axis_noise_deg: 0.0,
        robot_error: RobotError::None,
        background: false,
        format: crate::io::Format::Laz,
        export: Default::default(),
        seed,
    }
}

/// Refuses a folder that holds files unless `overwrite`.
fn check_out(dir: &Path, overwrite: bool) -> Result<(), DemoError> {
    let holds_files = dir.is_dir()
        && std::fs::read_dir(dir)
            .map_err(|cause| DemoError::Folder {
                path: dir.to_path_buf(),
                cause,
            })?
            .next()
            .is_some();
    if holds_files && !overwrite {
        return Err(DemoError::NotEmpty(dir.to_path_buf()));
    }
    Ok(())
}

/// Runs the demo into `settings.out` (refused when it holds files unless `overwrite`):
/// simulates, calibrates, studies, checks the ring and writes session/, ring/,
/// calibration.json, study.json, ring.json and the report. `progress(stage, done, total)` is
/// called as each stage advances; `warnings` gets the readers' warnings.
pub fn run_demo(
    settings: &DemoSettings,
    overwrite: bool,
    progress: &(dyn Fn(DemoStage, usize, usize) + Sync),
    warnings: &dyn Fn(&[String]),
) -> Result<DemoOutcome, DemoError> {
    let (out, seed) = (&settings.out, settings.seed);
    check_out(out, overwrite)?;
    let flange =
        FlangeSpec::from_designation(DEMO_FLANGE).expect("the demo's flange is in the table");
    let (session_dir, ring_dir) = (out.join("session"), out.join("ring"));
    let ring_seed = derive_path(seed, &[Stream::SimRing as u64]);
    let flange_spec = spec(
        Part::Flange(FlangeModel::new(flange.clone())),
        FLANGE_POSITIONS,
        settings.spacing_mm,
        seed,
    );
    let truth = generate(&flange_spec, &session_dir, true, &|d, t| {
        progress(DemoStage::SimulateFlange, d, t)
    })?;
    let ring_spec = spec(
        Part::Ring(RingModel::default()),
        RING_POSITIONS,
        settings.spacing_mm,
        ring_seed,
    );
    let ring_truth = generate(&ring_spec, &ring_dir, true, &|d, t| {
        progress(DemoStage::SimulateRing, d, t)
    })?;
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
    let measured = measure_session(&manifest, &tcp, &|d, t| {
        progress(DemoStage::MeasureTcps, d, t)
    })?;
    let calibration = measured.calibrate(&cal_settings)?;
    let cal = measured.document(&calibration, &cal_settings);
    let pairs = cal.used_pairs(&manifest)?;
    let study_settings = StudySettings {
        ks: default_ks(pairs.len()),
        seed,
        ..StudySettings::default()
    };
    let study = run_study(&pairs, &study_settings)?;
    let ring_settings = RingCheckSettings {
        repeat: settings.repeat,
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
    let clouds = read_clouds(&ring_clouds, &Default::default(), warnings)?;
    let views: Vec<(String, &[Point3<f64>])> = clouds
        .iter()
        .map(|(n, c)| (n.clone(), c.points.as_slice()))
        .collect();
    let ring = check_ring(&views, &ring_settings, false, &|d, t| {
        progress(DemoStage::MeasureRings, d, t)
    });
    let true_t = truth
        .scanner_to_base
        .expect("a flange session has its transform");
    let scanner = ScannerModel::default();
    let headline = Headline {
        tcp_error_um: tcp_errors_um(
            &cal.positions
                .iter()
                .map(|p| p.tcp_scanner)
                .collect::<Vec<_>>(),
            &truth,
        ),
        calibration_worst_mm: worst_over_volume(
            &true_t,
            &cal.scanner_to_base,
            scanner.volume_mm,
            scanner.working_distance_mm,
        ),
        calibration_rotation_deg: rotation_error_deg(&true_t, &cal.scanner_to_base),
        recommended_k_0_1mm: study.recommended_k.get("0.1").copied().flatten(),
        ring_error_um: ring.diameter_error_mm.map(|e| e * 1000.0),
        time_s: 0.0,
    };
    let inputs = vec![
        (
            "session".into(),
            format!("{} (simulated, seed {seed})", manifest.display()),
        ),
        (
            "ring scans".into(),
            format!("{} (simulated, seed {ring_seed})", ring_dir.display()),
        ),
        (
            "settings".into(),
            format!(
                "spacing {} mm, {FLANGE_POSITIONS} flange positions, {RING_POSITIONS} ring positions, {} ring repeats",
                settings.spacing_mm, settings.repeat
            ),
        ),
    ];
    let report = Report::new(
        "flangecal demo: calibration, study and setting-ring check",
        inputs,
        vec![
            headline_section(&headline, &truth, &ring),
            calibration_section(&cal, &measured.edge_profiles()),
            measured.pictures(&cal),
            study_section(&study),
            ring_section(&ring),
            ring_pictures(&ring),
        ],
        seed,
    );
    let outcome = DemoOutcome {
        headline,
        truth,
        calibration: cal,
        study,
        ring,
    };
    let documents = vec![
        (
            "calibration.json".to_string(),
            to_json(&outcome.calibration),
        ),
        (
            "study.json".to_string(),
            to_json(&StudyDoc::new(manifest, outcome.study.clone())),
        ),
        (
            "ring.json".to_string(),
            to_json(&RingDoc::new(ring_clouds, outcome.ring.clone())),
        ),
    ];
    super::write_outputs(out, documents, &report, true)?;
    Ok(outcome)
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
        figures: Vec::new(),
    }
}
