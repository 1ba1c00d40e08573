//! `flangecal study INPUT`: leave-k-out over subsets of positions.

use super::positive_mm;
use flangecal::calib::{
    default_ks, estimate_cost, run_study_with_progress, CalibSettings, ModelKind, StudySettings,
    SubsetSizes,
};
use flangecal::pipeline::study_pairs;
use flangecal::report::{file_entry, study_section};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct StudyArgs {
    /// A session manifest (runs the TCP pipeline), a calibration.json (reuses its TCPs), or a
    /// pairs CSV `name,sx,sy,sz,rx,ry,rz` (scanner and robot TCP, mm).
    pub input: PathBuf,
    /// Subset sizes: "4..10", "4,6,8" or "5" (default 4..n−3).
    #[arg(long, value_parser = str::parse::<SubsetSizes>)]
    pub k: Option<SubsetSizes>,
    /// Error norms (mm) whose reach is counted.
    #[arg(long, value_delimiter = ',', default_value = "0.05,0.1,0.2,0.5,1.0", value_parser = positive_mm)]
    pub thresholds: Vec<f64>,
    /// Sample this many subsets when a size has more.
    #[arg(long, default_value_t = 2_000_000, value_parser = clap::value_parser!(u64).range(1..))]
    pub max_subsets: u64,
    /// σ per axis of the robot TCPs (mm), for the check that the pairs span space and, for a
    /// session, the calibration's outlier threshold.
    #[arg(long, default_value_t = 0.02, value_parser = positive_mm, allow_negative_numbers = true)]
    pub robot_repeatability: f64,
    /// Nominal flange when running a session (default: the manifest's).
    #[arg(long)]
    pub flange: Option<String>,
    /// The model each subset is calibrated with: rigid, similarity, affine, poly2 or bspline.
    #[arg(long, default_value = "rigid", value_parser = str::parse::<ModelKind>)]
    pub model: ModelKind,
    /// Run even when the study is estimated to take more than a minute or 4 GB of memory; with
    /// --out, overwrite the files there.
    #[arg(long)]
    pub force: bool,
    /// Instead of leave-k-out over point pairs: how these pose-based solvers (tsai, park,
    /// horaud, andreff, daniilidis, shah, li, a comma list or all) converge as samples are
    /// added, on a poses CSV or a session whose positions carry a robot_pose (as `handeye
    /// --convergence`; writes handeye.json with --out).
    #[arg(long, value_parser = super::handeye::parse_methods)]
    pub solvers: Option<super::handeye::Methods>,
    /// Random orderings of the samples for --solvers.
    #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u64).range(1..))]
    pub orderings: u64,
    /// eye-to-hand or eye-in-hand, for a poses CSV with --solvers (a session is eye-to-hand).
    #[arg(long, default_value = "eye-to-hand", value_parser = str::parse::<flangecal::handeye::Setup>)]
    pub setup: flangecal::handeye::Setup,
    /// Write study.json, report.md, report.html and the charts (SVG) into this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(args: &StudyArgs, json: bool, seed: u64) -> anyhow::Result<()> {
    let cal = CalibSettings {
        robot_repeatability_mm: args.robot_repeatability,
        seed,
        ..CalibSettings::default()
    };
    let tcp = flangecal::flange::TcpSettings::for_session(args.flange.as_deref(), seed)?;
    if let Some(methods) = &args.solvers {
        return solvers(args, &methods.0, &tcp, &cal, json, seed);
    }
    let pairs = study_pairs(
        &args.input,
        &tcp,
        &cal,
        &super::progress_bar("measuring TCPs", json),
    )?;
    let n = pairs.len();
    let ks = args.k.clone().map_or_else(|| default_ks(n), |s| s.0);
    let settings = StudySettings {
        ks: ks.clone(),
        thresholds_mm: args.thresholds.clone(),
        max_subsets: args.max_subsets,
        robot_repeatability_mm: args.robot_repeatability,
        seed,
        model: args.model,
    };
    let cost = estimate_cost(n, &ks, args.max_subsets, args.model);
    if let (Some(why), false) = (cost.over_budget(), args.force) {
        anyhow::bail!("{why}; lower --max-subsets or narrow --k, or pass --force to run it");
    }
    if cost.seconds > 5.0 && !json {
        let (subsets, seconds) = (cost.subsets, cost.seconds);
        eprintln!("note: {subsets} subsets, about {seconds:.0} s");
    }
    let study = run_study_with_progress(
        &pairs,
        &settings,
        &super::progress_bar("evaluating subsets", json),
    )?;
    let doc = flangecal::schema::StudyDoc::new(args.input.clone(), study);
    let text = flangecal::schema::to_json(&doc);
    let study = doc.study;
    if let Some(dir) = &args.out {
        let (t, max, model) = (&args.thresholds, args.max_subsets, args.model.name());
        let described = format!("k {ks:?}, thresholds {t:?} mm, max subsets {max}, model {model}");
        let inputs = vec![
            file_entry("input", &args.input),
            ("settings".into(), described),
        ];
        let report = flangecal::report::Report::new(
            "flangecal leave-k-out study",
            inputs,
            vec![study_section(&study)],
            seed,
        );
        let documents = vec![("study.json".to_string(), text.clone())];
        flangecal::pipeline::write_outputs(dir, documents, &report, args.force)?;
    }
    if json {
        outln!("{}", text.trim_end());
        return Ok(());
    }
    let text = flangecal::report::text::study_text(&study, n, &args.thresholds);
    outln!("{}", text.trim_end());
    Ok(())
}

/// `study --solvers`: the convergence of the pose-based solvers, as `handeye --convergence`.
fn solvers(
    args: &StudyArgs,
    methods: &[flangecal::handeye::Method],
    tcp: &flangecal::flange::TcpSettings,
    cal: &CalibSettings,
    json: bool,
    seed: u64,
) -> anyhow::Result<()> {
    let progress = super::progress_bar("measuring TCPs", json);
    let samples = flangecal::pipeline::study_samples(&args.input, tcp, cal, &progress)?;
    let settings = flangecal::handeye::HandEyeSettings {
        seed,
        ..Default::default()
    };
    let convergence = flangecal::handeye::ConvergenceSettings {
        orderings: args.orderings as usize,
        seed,
        ..Default::default()
    };
    let doc = flangecal::pipeline::handeye_document(
        &args.input,
        samples,
        args.setup,
        methods,
        &settings,
        Some(&convergence),
    )?;
    super::handeye::finish(
        &doc,
        &args.input,
        args.out.as_deref(),
        args.force,
        json,
        seed,
    )
}
