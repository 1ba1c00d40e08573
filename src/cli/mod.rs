//! Command-line definitions (clap) and the dispatch to one module per subcommand. Lives in the
//! binary so clap and anyhow never reach the library.

/// `println!` that returns the write error instead of panicking, so `flangecal … | head` ends
/// quietly when the pipe closes (see `main`).
macro_rules! outln {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        writeln!(std::io::stdout().lock(), $($arg)*)?;
    }};
}

mod apply;
mod calibrate;
mod convert;
mod demo;
mod export;
mod handeye;
mod info;
mod ring;
mod simulate;
mod study;
mod tcp;

use clap::{Parser, Subcommand};
use flangecal::io::{Format, ReadOptions, Units};
use std::path::PathBuf;

/// flangecal — markerless scanner-to-robot calibration from point clouds of the robot flange.
#[derive(Debug, Parser)]
#[command(name = "flangecal", version, about, long_about = None)]
pub struct Cli {
    /// Machine-readable JSON on stdout instead of text.
    #[arg(long, global = true)]
    pub json: bool,

    /// Seed of every random choice (same input and seed, same output).
    #[arg(long, global = true, default_value_t = 0)]
    pub seed: u64,

    #[command(subcommand)]
    pub command: Command,
}

/// Options shared by every command that reads a cloud.
#[derive(Debug, clap::Args)]
pub struct ReadArgs {
    /// Unit of the file's coordinates: m, mm or in (default: mm; metres for E57, as its
    /// standard says).
    #[arg(long, value_parser = str::parse::<Units>)]
    pub units: Option<Units>,
    /// Read the input as this format (ply, xyz, las, laz, pcd, e57) instead of detecting it.
    #[arg(long, value_parser = str::parse::<Format>)]
    pub input_format: Option<Format>,
    /// E57 only: read just this scan (0-based) instead of all of them.
    #[arg(long)]
    pub scan: Option<usize>,
}

impl ReadArgs {
    /// The library's read options; `keep_attributes` as the command needs.
    pub fn options(&self, keep_attributes: bool) -> ReadOptions {
        ReadOptions {
            units: self.units,
            scan: self.scan,
            keep_attributes,
            format: self.input_format,
        }
    }
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// What a reader finds in a cloud: format, points, bounds (mm), attributes, dropped records.
    #[command(
        after_help = "Examples:\n  flangecal info clouds/flange_session/p01.laz\n  flangecal info scan.xyz --units m --json\n  flangecal info site.e57 --scan 1"
    )]
    Info(info::InfoArgs),
    /// Rewrite a cloud in another format (from the output's extension), coordinates in mm.
    #[command(
        after_help = "Examples:\n  flangecal convert scan.e57 scan.ply\n  flangecal convert scan.xyz scan.las --units m --force"
    )]
    Convert(convert::ConvertArgs),
    /// scanner_to_base from every position of a session, with residuals and uncertainty.
    #[command(
        after_help = "Examples:\n  flangecal calibrate clouds/flange_session/session.toml\n  flangecal calibrate session.toml --out reports/cal --json\n  flangecal calibrate ../shared/real/photoneo-aubo/session.toml --robot-repeatability 0.2 --model auto --orientation auto\n  flangecal calibrate session.csv --flange 50 --robot-repeatability 0.03 --scale\n\nExit codes: 0 ok; 1 fewer than 4 positions pass their quality gates (each reason listed), or the fit is inconsistent with the robot repeatability (too many outliers, residuals far beyond it; the message says what the data suggest); 2 bad input (manifest, clouds, too few or coincident or collinear positions, non-finite or out-of-range coordinates, a unit mix-up)."
    )]
    Calibrate(calibrate::CalibrateArgs),
    /// Leave-k-out over subsets of positions: how many positions, and which, for a given accuracy.
    #[command(
        after_help = "Examples:\n  flangecal study clouds/flange_session/session.toml --k 4..10\n  flangecal study reports/cal/calibration.json --thresholds 0.05,0.1\n  flangecal study pairs.csv --k 4,6,8 --json   # CSV: name,sx,sy,sz,rx,ry,rz\n  flangecal study calibration.json --k 12 --model affine\n  flangecal study session.toml --solvers all --orderings 50 --out reports/convergence\n\nA study estimated to take more than a minute (or 4 GB) is refused with the estimate unless --force."
    )]
    Study(study::StudyArgs),
    /// The TCP of one flange scan: centre of the centring-hole edge, normal, radius, quality.
    #[command(
        after_help = "Examples:\n  flangecal tcp clouds/flange_session/p01.laz --flange \"ISO 9409-1-50-4-M6\"\n  flangecal tcp scan.ply --json --save-debug /tmp/debug\n  flangecal tcp scan.ply --flange 50 --plot face.svg   # a picture of the measurement\n  flangecal tcp scan.ply --method paper\n  flangecal tcp ../shared/real/photoneo-aubo/a01.pcd --units m\n  flangecal tcp scan.ply --edge boundary   # viewpoint-free: resampled, merged or moved clouds\n\nExit codes: 0 ok; 1 no TCP found or the quality gate failed (the result is still printed); 2 bad input."
    )]
    Tcp(tcp::TcpArgs),
    /// The whole job on simulated data: session + ring, calibrate, study, ring check, reports.
    #[command(
        after_help = "Examples:\n  flangecal demo\n  flangecal demo --out /tmp/demo --seed 3 --force\n  flangecal demo --spacing 0.2 --repeat 20   # faster\n\nWrites session/ and ring/ (simulated scans with truth.json), calibration.json, study.json, ring.json, report.md, report.html and the charts (SVG) into --out."
    )]
    Demo(demo::DemoArgs),
    /// The calibration's transform as a robot controller or framework takes a frame.
    #[command(
        after_help = "Formats: matrix (4x4 row-major, mm), quaternion (x y z mm, qw qx qy qz), kuka (X Y Z A B C, Z-Y'-X''), abb (wobjdata uframe, q1 = w), ur (p[x,y,z m, rotation vector rad]), fanuc (X Y Z W P R), yaskawa (X Y Z Rx Ry Rz), ros (static_transform_publisher + tf2 YAML, m).\n\nExamples:\n  flangecal export reports/demo/calibration.json --format kuka\n  flangecal export calibration.json --format ros --invert"
    )]
    Export(export::ExportArgs),
    /// Map scanner-frame points into the robot base frame with a calibration's model.
    #[command(
        after_help = "Examples:\n  flangecal apply reports/cal/calibration.json part_scan.ply part_in_base.ply\n  flangecal apply calibration.json points.csv points_base.csv --force\n\nA warning counts the points outside the box of the positions the model was fitted to."
    )]
    Apply(apply::ApplyArgs),
    /// Pose-based hand-eye calibration (AX = XB, AX = ZB) from a CSV of robot and sensor poses.
    #[command(
        name = "handeye",
        after_help = "Examples:\n  flangecal handeye poses.csv\n  flangecal handeye poses.csv --convergence 50 --out reports/handeye\n  flangecal handeye poses.csv --method park --setup eye-in-hand --json\n  flangecal handeye poses.csv --method tsai,daniilidis,shah --bootstrap 500\n\nHeader: name,robot_x_mm,robot_y_mm,robot_z_mm,robot_qx,robot_qy,robot_qz,robot_qw,sensor_x_mm,sensor_y_mm,sensor_z_mm,sensor_qx,sensor_qy,sensor_qz,sensor_qw (robot: flange pose in the base; sensor: target pose in the sensor; quaternions x y z w; or robot_rx_rad,robot_ry_rad,robot_rz_rad and the same for sensor_ for rotation vectors).\n\nExit codes: 0 solved; 2 bad input (a malformed row, a non-unit quaternion, fewer than 3 samples, rotations all about one axis)."
    )]
    HandEye(handeye::HandEyeArgs),
    /// Setting-ring check: bore diameter and centre, mean ± std over repeats, against the nominal.
    #[command(
        after_help = "Examples:\n  flangecal ring clouds/ring/p01.laz --nominal 39.996\n  flangecal ring p1.ply p2.ply p3.ply p4.ply p5.ply --nominal 39.996 --repeat 100 --tolerance 0.010 --out reports/ring\n  flangecal ring scan*.ply --nominal 39.996 --same-position   # scan-to-scan repeatability\n  flangecal ring p1.ply --nominal 39.996 --method paper\n\nA check estimated (from one timed repeat) to take more than a minute is refused unless --force.\n\nExit codes: 0 every cloud within tolerance; 1 a cloud outside tolerance, failing its quality gate or giving no measurement (the table is still printed); 2 bad input."
    )]
    Ring(ring::RingArgs),
    /// Virtual scanner: simulated flange or setting-ring scans with ground truth.
    #[command(
        after_help = "Examples:\n  flangecal simulate --out /tmp/session --positions 13 --seed 1\n  flangecal simulate --kind ring --out /tmp/ring --positions 5\n  flangecal simulate --out /tmp/hard --flange 31.5 --tilt 35 --background --occlude 0:90 --outliers 0.05\n  flangecal simulate --out /tmp/real-like --spacing 0.5 --noise 0.06 --round 0.5 --face-only 1"
    )]
    Simulate(simulate::SimulateArgs),
}

/// Runs the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Info(args) => info::run(&args, cli.json),
        Command::Convert(args) => convert::run(&args, cli.json),
        Command::Simulate(args) => simulate::run(&args, cli.json, cli.seed),
        Command::Tcp(args) => tcp::run(&args, cli.json, cli.seed),
        Command::Calibrate(args) => calibrate::run(&args, cli.json, cli.seed),
        Command::Study(args) => study::run(&args, cli.json, cli.seed),
        Command::Ring(args) => ring::run(&args, cli.json, cli.seed),
        Command::Export(args) => export::run(&args, cli.json),
        Command::Apply(args) => apply::run(&args, cli.json),
        Command::HandEye(args) => handeye::run(&args, cli.json, cli.seed),
        Command::Demo(args) => demo::run(&args, cli.json, cli.seed),
    }
}

/// A measurement or check that ran but failed (exit code 1), as opposed to bad input (2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct MeasurementFailed(pub String);

/// Exit code for an error: 1 for a failed measurement, 2 for everything else (bad input, usage).
pub fn exit_code(e: &anyhow::Error) -> u8 {
    let measurement = e.downcast_ref::<MeasurementFailed>().is_some()
        || e.downcast_ref::<flangecal::flange::TcpError>()
            .is_some_and(|e| e.is_measurement_failure())
        || e.downcast_ref::<flangecal::pipeline::PipelineError>()
            .is_some_and(|e| e.is_measurement_failure())
        || e.downcast_ref::<flangecal::calib::CalibError>()
            .is_some_and(|e| e.is_measurement_failure())
        || e.downcast_ref::<flangecal::pipeline::demo::DemoError>()
            .is_some_and(|e| e.is_measurement_failure())
        || matches!(
            e.downcast_ref::<flangecal::pipeline::HandEyeRunError>(),
            Some(flangecal::pipeline::HandEyeRunError::Session(p)) if p.is_measurement_failure()
        );
    if measurement {
        1
    } else {
        2
    }
}

/// The command-line option that would address `e`, when there is one.
pub fn hint(e: &anyhow::Error) -> Option<String> {
    let calib = e
        .downcast_ref::<flangecal::calib::CalibError>()
        .or_else(
            || match e.downcast_ref::<flangecal::pipeline::PipelineError>() {
                Some(flangecal::pipeline::PipelineError::Calib(c)) => Some(c),
                _ => None,
            },
        )?;
    calib
        .suggested_repeatability_mm()
        .map(|mm| format!("to accept residuals of this size, pass --robot-repeatability {mm:.2}"))
}

/// The options of `flags` (given?, name) that were given, for an error naming them: their names
/// joined by ", ", and whether there is one only (for the verb's number); `None` when none was.
fn given_options(flags: &[(bool, &str)]) -> Option<(String, bool)> {
    let given: Vec<&str> = flags
        .iter()
        .filter_map(|&(given, name)| given.then_some(name))
        .collect();
    (!given.is_empty()).then(|| (given.join(", "), given.len() == 1))
}

/// A number from `s` that passes `ok`, else "expected `what`, found …".
fn number<T: std::str::FromStr>(s: &str, ok: impl Fn(&T) -> bool, what: &str) -> Result<T, String> {
    s.trim()
        .parse::<T>()
        .ok()
        .filter(ok)
        .ok_or_else(|| format!("expected {what}, found '{s}'"))
}

/// A clap value parser: a positive, finite number (of mm, unless the option says otherwise).
pub fn positive_mm(s: &str) -> Result<f64, String> {
    number(s, |v: &f64| v.is_finite() && *v > 0.0, "a positive number")
}

/// A clap value parser: a finite number ≥ 0.
pub fn non_negative(s: &str) -> Result<f64, String> {
    number(s, |v: &f64| v.is_finite() && *v >= 0.0, "a number ≥ 0")
}

/// A clap value parser: a fraction in [0, 1].
pub fn fraction(s: &str) -> Result<f64, String> {
    let what = "a fraction between 0 and 1";
    number(s, |v| (0.0..=1.0).contains(v), what)
}

/// A clap value parser: an angle in degrees within [0, 360].
pub fn degrees(s: &str) -> Result<f64, String> {
    let what = "an angle between 0 and 360 degrees";
    number(s, |v| (0.0..=360.0).contains(v), what)
}

/// A clap value parser: an angle in degrees within [0, 90].
pub fn right_angle(s: &str) -> Result<f64, String> {
    let what = "an angle between 0 and 90 degrees";
    number(s, |v| (0.0..=90.0).contains(v), what)
}

/// A clap value parser: a count of at least 1.
pub fn at_least_one(s: &str) -> Result<usize, String> {
    number(s, |v| *v >= 1, "a whole number of at least 1")
}

/// A progress callback drawing an indicatif bar "`label` [====  ] done/total elapsed" on stderr
/// while stderr is a terminal and `quiet` is false (e.g. with `--json`); nothing otherwise.
pub fn progress_bar(label: &'static str, quiet: bool) -> impl Fn(usize, usize) + Sync {
    use std::io::IsTerminal;
    let shown = !quiet && std::io::stderr().is_terminal();
    let bar = std::sync::OnceLock::<indicatif::ProgressBar>::new();
    move |done: usize, total: usize| {
        if !shown {
            return;
        }
        let b = bar.get_or_init(|| {
            let b = indicatif::ProgressBar::new(total as u64);
            if let Ok(style) =
                indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} {elapsed}")
            {
                b.set_style(style.progress_chars("=> "));
            }
            b.set_message(label);
            b
        });
        b.set_position(done as u64);
        if done >= total {
            b.finish_and_clear();
        }
    }
}

/// Prints the reader's warnings to stderr, one per line.
pub fn print_warnings(warnings: &[String]) {
    for w in warnings {
        eprintln!("warning: {w}");
    }
}

/// Path argument type shared by subcommands.
pub type CloudPath = PathBuf;
