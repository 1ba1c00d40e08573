//! `flangecal handeye POSES.csv`: the pose-based solvers on anyone's robot and sensor poses.

use super::print_warnings;
use flangecal::handeye::{ConvergenceSettings, HandEyeSettings, Method, Setup};
use std::path::PathBuf;

/// The methods asked for.
#[derive(Debug, Clone)]
pub struct Methods(pub Vec<Method>);

/// `all`, one method or a comma list.
pub fn parse_methods(s: &str) -> Result<Methods, String> {
    Method::parse_list(s).map(Methods)
}

#[derive(Debug, clap::Args)]
pub struct HandEyeArgs {
    /// One row per sample: name, the robot's flange pose in its base and the target's pose in
    /// the sensor (mm; quaternions x y z w, or rotation vectors in rad).
    pub poses: PathBuf,
    /// tsai, park, horaud, andreff, daniilidis (AX = XB), shah, li (AX = ZB), a comma list, or
    /// all.
    #[arg(long, default_value = "all", value_parser = parse_methods)]
    pub method: Methods,
    /// eye-to-hand (sensor fixed, target on the flange: solves sensor_to_base) or eye-in-hand
    /// (sensor on the flange, target fixed: solves sensor_to_flange).
    #[arg(long, default_value = "eye-to-hand", value_parser = str::parse::<Setup>)]
    pub setup: Setup,
    /// Bootstrap resamples for the standard errors.
    #[arg(long, default_value_t = 200)]
    pub bootstrap: usize,
    /// Keep every sample (no robust exclusion).
    #[arg(long)]
    pub no_robust: bool,
    /// Also study each method's held-out error as samples are added, over this many random
    /// orderings (a quarter of the samples validates).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub convergence: Option<u64>,
    /// Write handeye.json, report.md, report.html and the charts (SVG) into this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Overwrite the files in --out.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: &HandEyeArgs, json: bool, seed: u64) -> anyhow::Result<()> {
    let settings = HandEyeSettings {
        robust: !args.no_robust,
        bootstrap: args.bootstrap,
        seed,
        ..HandEyeSettings::default()
    };
    let convergence = args.convergence.map(|orderings| ConvergenceSettings {
        orderings: orderings as usize,
        seed,
        ..ConvergenceSettings::default()
    });
    let doc = flangecal::pipeline::run_handeye(
        &args.poses,
        args.setup,
        &args.method.0,
        &settings,
        convergence.as_ref(),
    )?;
    finish(
        &doc,
        &args.poses,
        args.out.as_deref(),
        args.force,
        json,
        seed,
    )
}

/// Prints the hand-eye document `doc` (of `input`) and, with `out`, writes it and its report.
pub fn finish(
    doc: &flangecal::schema::HandEyeDoc,
    input: &std::path::Path,
    out: Option<&std::path::Path>,
    force: bool,
    json: bool,
    seed: u64,
) -> anyhow::Result<()> {
    print_warnings(&doc.warnings);
    let text = flangecal::schema::to_json(doc);
    if let Some(dir) = out {
        let report = flangecal::report::Report::new(
            "flangecal hand-eye calibration",
            vec![flangecal::report::file_entry("poses", input)],
            vec![flangecal::report::handeye_section(doc)],
            seed,
        );
        let documents = vec![("handeye.json".to_string(), text.clone())];
        flangecal::pipeline::write_outputs(dir, documents, &report, force)?;
    }
    if json {
        outln!("{}", text.trim_end());
    } else {
        outln!("{}", flangecal::report::text::handeye_text(doc).trim_end());
    }
    Ok(())
}
