//! `flangecal calibrate SESSION`: scanner_to_base from every position of a session.

use super::{document, progress_bar, report, write_outputs, MeasurementFailed};
use flangecal::calib::{calibrate, CalibOptions, Calibration};
use flangecal::flange::{FlangeSpec, TcpSettings};
use flangecal::io::Session;
use flangecal::report::{calibration_section, file_entry};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct CalibrateArgs {
    /// The session manifest (session.toml, or a CSV name,cloud,x,y,z[,nx,ny,nz]).
    pub session: PathBuf,
    /// Nominal flange (default: the manifest's `flange`).
    #[arg(long)]
    pub flange: Option<String>,
    /// Robot repeatability σ per axis (mm): sets the outlier threshold.
    #[arg(long, default_value_t = 0.02)]
    pub robot_repeatability: f64,
    /// Keep every measured position (no outlier rejection).
    #[arg(long)]
    pub no_robust: bool,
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

/// The report's inputs: the manifest and every cloud with their hashes, and the settings.
pub fn calibration_inputs(
    session: &std::path::Path,
    cal: &Calibration,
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
    let designation = match &args.flange {
        Some(f) => Some(f.clone()),
        None => Session::read(&args.session)?.flange,
    };
    let flange = designation
        .as_deref()
        .map(FlangeSpec::from_designation)
        .transpose()?;
    let opts = CalibOptions {
        tcp: TcpSettings {
            flange,
            seed,
            ..TcpSettings::default()
        },
        robot_repeatability_mm: args.robot_repeatability,
        robust: !args.no_robust,
        weighted: args.weighted,
        with_scale: args.scale,
        seed,
        ..CalibOptions::default()
    };
    let progress = progress_bar("measuring TCPs", json);
    let cal = calibrate(&args.session, &opts, &progress)?;
    let text = document("flangecal.calibration/1", "session", &args.session, &cal)?;
    if let Some(dir) = &args.out {
        let report = report(
            "flangecal calibration",
            calibration_inputs(&args.session, &cal, args),
            vec![calibration_section(&cal)],
            seed,
        );
        let documents = vec![("calibration.json".to_string(), text.clone())];
        write_outputs(dir, documents, &report, args.force)?;
    }
    for w in &cal.warnings {
        eprintln!("warning: {w}");
    }
    if json {
        outln!("{}", text.trim_end());
    } else {
        outln!("scanner_to_base (4 × 4, mm):");
        for row in &cal.scanner_to_base {
            outln!(
                "  {:12.6} {:12.6} {:12.6} {:12.4}",
                row[0],
                row[1],
                row[2],
                row[3]
            );
        }
        if args.scale {
            outln!("scale        {:.9} ({:+.1} ppm)", cal.scale, cal.scale_ppm);
        }
        let used = cal.positions.iter().filter(|p| p.used).count();
        outln!(
            "rmse         {:.4} mm over {used} of {} positions",
            cal.rmse_mm,
            cal.positions.len()
        );
        let u = &cal.uncertainty;
        outln!(
            "std error    translation {:.4} {:.4} {:.4} mm; rotation {:.5} {:.5} {:.5}°",
            u.translation_mm[0],
            u.translation_mm[1],
            u.translation_mm[2],
            u.rotation_deg[0],
            u.rotation_deg[1],
            u.rotation_deg[2]
        );
        outln!(
            "             a point at the positions' centre: {:.4} {:.4} {:.4} mm ({} resamples)",
            u.point_mm[0],
            u.point_mm[1],
            u.point_mm[2],
            u.resamples
        );
        outln!(
            "spread       {:.1} {:.1} {:.1} mm (singular values of the TCPs used)",
            cal.spread_mm[0],
            cal.spread_mm[1],
            cal.spread_mm[2]
        );
        for p in &cal.positions {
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
    }
    if cal.positions.iter().all(|p| !p.used) {
        return Err(MeasurementFailed("no position usable".into()).into());
    }
    Ok(())
}
