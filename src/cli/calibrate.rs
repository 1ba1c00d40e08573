//! `flangecal calibrate SESSION`: scanner_to_base from every position of a session.

use super::{positive_mm, progress_bar};
use flangecal::calib::{CalibSettings, ModelChoice, Orientation};
use flangecal::pipeline::{measure_session, write_outputs};
use flangecal::report::{calibration_section, session_inputs, Report};
use flangecal::schema::to_json;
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
    #[arg(long, default_value_t = 0.02, value_parser = positive_mm, allow_negative_numbers = true)]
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
    /// Also estimate a scale factor (a scanner scale diagnostic, reported in ppm); the same as
    /// --model similarity.
    #[arg(long)]
    pub scale: bool,
    /// The model of scanner → base: rigid, similarity, affine, poly2 or bspline (rigid and a
    /// quadratic or B-spline correction field), or auto (the simplest within one standard error
    /// of the best cross-validated error). Every model's cross-validated error is reported.
    #[arg(long, default_value = "rigid", value_parser = str::parse::<ModelChoice>)]
    pub model: ModelChoice,
    /// Fit the faces' normals to the robot's flange z axes (robot_z_axis) with the points: off,
    /// on, or auto (on when every position has one and their σ is at most 0.5°).
    #[arg(long, default_value = "off", value_parser = str::parse::<Orientation>)]
    pub orientation: Orientation,
    /// σ of a normal's angle to the robot's z axis per component (deg), the directions'
    /// weight [default: estimated from the directions' residuals].
    #[arg(long, value_parser = positive_mm, allow_negative_numbers = true)]
    pub orientation_sigma: Option<f64>,
    /// Also solve the pose-based hand-eye methods (tsai, park, horaud, andreff, daniilidis,
    /// shah, li, a comma list or all) from each scan's full flange pose and the robot_pose of
    /// each position, and compare them with the point fit (needs --flange's bolt holes).
    #[arg(long, value_parser = super::handeye::parse_methods)]
    pub solver: Option<super::handeye::Methods>,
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
            model: self.model,
            orientation: self.orientation,
            orientation_sigma_deg: self.orientation_sigma,
            seed,
            ..CalibSettings::default()
        }
    }
}

pub fn run(args: &CalibrateArgs, json: bool, seed: u64) -> anyhow::Result<()> {
    let settings = args.settings(seed);
    let tcp = flangecal::flange::TcpSettings::for_session(args.flange.as_deref(), seed)?;
    let measured = measure_session(&args.session, &tcp, &progress_bar("measuring TCPs", json))?;
    let cal = measured.calibrate(&settings)?;
    let mut doc = measured.document(&cal, &settings);
    if let Some(methods) = &args.solver {
        let he = flangecal::handeye::HandEyeSettings {
            seed,
            ..Default::default()
        };
        doc.pose_based = Some(flangecal::pipeline::pose_based(
            &measured, &cal, &methods.0, &he,
        )?);
    }
    let text = to_json(&doc);
    if let Some(dir) = &args.out {
        let described = format!(
            "flange {}, robot repeatability {} mm, robust {}, weighted {}, scale {}, model {:?}",
            args.flange.as_deref().unwrap_or("(manifest)"),
            args.robot_repeatability,
            !args.no_robust,
            args.weighted,
            args.scale,
            args.model
        );
        let report = Report::new(
            "flangecal calibration",
            session_inputs(&args.session, &doc, described),
            vec![
                calibration_section(&doc, &measured.edge_profiles()),
                measured.pictures(&doc),
            ],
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
    let text = flangecal::report::text::calibration_text(&doc, args.scale);
    outln!("{}", text.trim_end());
    Ok(())
}
