//! `flangecal calibrate SESSION`: scanner_to_base from every position of a session.

use super::{positive_mm, progress_bar, report, write_outputs};
use flangecal::calib::CalibSettings;
use flangecal::pipeline::measure_session;
use flangecal::report::{calibration_section, file_entry};
use flangecal::schema::{to_json, CalibrationDoc};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct CalibrateArgs {
    /// The session manifest (session.toml, or a CSV name,cloud,x,y,z[,nx,ny,nz]).
    pub session: PathBuf,
    /// Nominal flange (default: the manifest's `flange`).
    #[arg(long)]
    pub flange: Option<String>,
    /// σ per axis of the robot's reported TCP (mm): its repeatability, or its absolute accuracy
    /// over the volume where that is worse. Sets the outlier threshold and the consistency check.
    #[arg(long, default_value_t = 0.02, value_parser = positive_mm)]
    pub robot_repeatability: f64,
    /// Keep every measured position (no outlier rejection).
    #[arg(long)]
    pub no_robust: bool,
    /// Report a fit whose residuals are far beyond the repeatability as a warning, not a failure.
    #[arg(long)]
    pub accept_inconsistent: bool,
    /// Weight each position by its TCP's standard error and the robot repeatability.
    #[arg(long)]
    pub weighted: bool,
    /// Also estimate a scale factor (a scanner scale diagnostic, reported in ppm).
    #[arg(long)]
    pub scale: bool,
    /// Write calibration.json, report.md, report.html and the charts (SVG) into this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Overwrite the files in --out.
    #[arg(long)]
    pub force: bool,
}

impl CalibrateArgs {
    /// The calibration settings these arguments ask for.
    pub fn settings(&self, seed: u64) -> CalibSettings {
        CalibSettings {
            robot_repeatability_mm: self.robot_repeatability,
            robust: !self.no_robust,
            accept_inconsistent: self.accept_inconsistent,
            weighted: self.weighted,
            with_scale: self.scale,
            seed,
            ..CalibSettings::default()
        }
    }
}

/// The report's inputs: the manifest and every cloud with their hashes, and the settings.
pub fn calibration_inputs(
    session: &std::path::Path,
    cal: &CalibrationDoc,
    args: &CalibrateArgs,
) -> Vec<(String, String)> {
    let base = session.parent().unwrap_or(std::path::Path::new("."));
    let mut inputs = vec![file_entry("session", session)];
    inputs.extend(
        cal.positions
            .iter()
            .map(|p| file_entry(&format!("cloud {}", p.name), &base.join(&p.cloud))),
    );
    inputs.push((
        "settings".into(),
        format!(
            "flange {}, robot repeatability {} mm, robust {}, weighted {}, scale {}",
            args.flange.as_deref().unwrap_or("(manifest)"),
            args.robot_repeatability,
            !args.no_robust,
            args.weighted,
            args.scale
        ),
    ));
    inputs
}

pub fn run(args: &CalibrateArgs, json: bool, seed: u64) -> anyhow::Result<()> {
    let settings = args.settings(seed);
    let tcp = super::session_tcp(args.flange.as_deref(), seed)?;
    let measured = measure_session(&args.session, &tcp, &progress_bar("measuring TCPs", json))?;
    let cal = measured.calibrate(&settings)?;
    let doc = measured.document(&cal, &settings);
    let text = to_json(&doc);
    if let Some(dir) = &args.out {
        let report = report(
            "flangecal calibration",
            calibration_inputs(&args.session, &doc, args),
            vec![calibration_section(&doc, &measured.edge_profiles())],
            seed,
        );
        let documents = vec![("calibration.json".to_string(), text.clone())];
        write_outputs(dir, documents, &report, args.force)?;
    }
    for w in &doc.warnings {
        eprintln!("warning: {w}");
    }
    if json {
        outln!("{}", text.trim_end());
        return Ok(());
    }
    print_calibration(&doc, args.scale)
}

fn fmt3(v: &Option<[f64; 3]>, digits: usize) -> String {
    v.map_or("not estimated".into(), |v| {
        format!("{:.d$} {:.d$} {:.d$}", v[0], v[1], v[2], d = digits)
    })
}

fn print_calibration(doc: &CalibrationDoc, scale: bool) -> anyhow::Result<()> {
    outln!("scanner_to_base (4 × 4, mm):");
    for row in &doc.scanner_to_base {
        outln!(
            "  {:12.6} {:12.6} {:12.6} {:12.4}",
            row[0],
            row[1],
            row[2],
            row[3]
        );
    }
    if scale {
        outln!("scale        {:.9} ({:+.1} ppm)", doc.scale, doc.scale_ppm);
    }
    let used = doc.positions.iter().filter(|p| p.used).count();
    outln!(
        "rmse         {:.4} mm over {used} of {} positions",
        doc.rmse_mm,
        doc.positions.len()
    );
    let u = &doc.uncertainty;
    outln!(
        "std error    translation {} mm; rotation {}°",
        fmt3(&u.translation_mm, 4),
        fmt3(&u.rotation_deg, 5)
    );
    outln!(
        "             a point at the positions' centre: {} mm ({} resamples)",
        fmt3(&u.point_mm, 4),
        u.resamples
    );
    if let Some(note) = &u.note {
        outln!("             {note}");
    }
    outln!(
        "spread       {:.1} {:.1} {:.1} mm (singular values of the TCPs used)",
        doc.spread_mm[0],
        doc.spread_mm[1],
        doc.spread_mm[2]
    );
    for p in &doc.positions {
        let res = p
            .residual_mm
            .map(|r| format!("{:+.4} {:+.4} {:+.4} mm", r[0], r[1], r[2]))
            .unwrap_or_else(|| "-".into());
        let why = p
            .reason
            .as_deref()
            .map(|r| format!("  EXCLUDED: {r}"))
            .unwrap_or_default();
        outln!("  {:6} residual {res}{why}", p.name);
    }
    Ok(())
}
