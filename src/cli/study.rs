//! `flangecal study INPUT`: leave-k-out over subsets of positions.

use super::positive_mm;
use flangecal::calib::{
    default_ks, run_study_with_progress, subsets_evaluated, threshold_key, CalibSettings,
    StudySettings,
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
    #[arg(long, value_parser = parse_k)]
    pub k: Option<Sizes>,
    /// Error norms (mm) whose reach is counted.
    #[arg(long, value_delimiter = ',', default_value = "0.05,0.1,0.2,0.5,1.0", value_parser = positive_mm)]
    pub thresholds: Vec<f64>,
    /// Sample this many subsets when a size has more.
    #[arg(long, default_value_t = 2_000_000, value_parser = clap::value_parser!(u64).range(1..))]
    pub max_subsets: u64,
    /// σ per axis of the robot TCPs (mm), for the check that the pairs span space and, for a
    /// session, the calibration's outlier threshold.
    #[arg(long, default_value_t = 0.02, value_parser = positive_mm)]
    pub robot_repeatability: f64,
    /// Nominal flange when running a session (default: the manifest's).
    #[arg(long)]
    pub flange: Option<String>,
    /// Run even when the study is estimated to take more than a minute or 4 GB of memory; with
    /// --out, overwrite the files there.
    #[arg(long)]
    pub force: bool,
    /// Write study.json, report.md, report.html and the charts (SVG) into this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The subset sizes of `--k`.
#[derive(Debug, Clone)]
pub struct Sizes(pub Vec<usize>);

/// Parses "4..10", "4..=10", "4,6,8" or "5"; an empty range is an error.
fn parse_k(text: &str) -> Result<Sizes, String> {
    let bad = || format!("expected \"4..10\", \"4,6,8\" or \"5\", found '{text}'");
    let ks: Vec<usize> = if let Some((a, b)) = text.split_once("..") {
        let a: usize = a.trim().parse().map_err(|_| bad())?;
        let b: usize = b
            .trim()
            .trim_start_matches('=')
            .parse()
            .map_err(|_| bad())?;
        if b < a {
            return Err(format!(
                "the range {text} is empty (it runs from {a} down to {b})"
            ));
        }
        (a..=b).collect()
    } else {
        text.split(',')
            .map(|v| v.trim().parse().map_err(|_| bad()))
            .collect::<Result<_, _>>()?
    };
    Ok(Sizes(ks))
}

/// What finishes in about a minute on a 2-core machine: the study evaluates about 3 M subsets
/// per second for 20 positions (README), slower for more.
const BUDGET_S: f64 = 60.0;
const BUDGET_BYTES: f64 = 4e9;
const SECONDS_PER_SUBSET_AT_20: f64 = 0.35e-6;

/// Estimated seconds and bytes of a study of `n` pairs over `ks`.
fn estimate(n: usize, ks: &[usize], max_subsets: u64) -> (f64, f64, u64) {
    let counts: Vec<u64> = ks
        .iter()
        .map(|&k| subsets_evaluated(n, k, max_subsets))
        .collect();
    let total = counts.iter().fold(0u64, |a, &c| a.saturating_add(c));
    let seconds = total as f64 * SECONDS_PER_SUBSET_AT_20 * (n as f64 / 20.0).max(1.0);
    // Each subset keeps its error norm (8 bytes) until its size's statistics are taken.
    let bytes = counts.iter().copied().max().unwrap_or(0) as f64 * 8.0;
    (seconds, bytes, total)
}

pub fn run(args: &StudyArgs, json: bool, seed: u64) -> anyhow::Result<()> {
    let cal = CalibSettings {
        robot_repeatability_mm: args.robot_repeatability,
        seed,
        ..CalibSettings::default()
    };
    let tcp = super::session_tcp(args.flange.as_deref(), seed)?;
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
    };
    let (seconds, bytes, total) = estimate(n, &ks, args.max_subsets);
    if (seconds > BUDGET_S || bytes > BUDGET_BYTES) && !args.force {
        anyhow::bail!(
            "the study would evaluate {total} subsets (about {seconds:.0} s and {:.1} GB on 2 cores), more than the {BUDGET_S:.0} s / {:.0} GB budget; lower --max-subsets or narrow --k, or pass --force to run it",
            bytes / 1e9,
            BUDGET_BYTES / 1e9
        );
    }
    if seconds > 5.0 && !json {
        eprintln!("note: {total} subsets, about {seconds:.0} s");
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
        let mut inputs = vec![file_entry("input", &args.input)];
        inputs.push((
            "settings".into(),
            format!(
                "k {:?}, thresholds {:?} mm, max subsets {}",
                ks, args.thresholds, args.max_subsets
            ),
        ));
        let report = super::report(
            "flangecal leave-k-out study",
            inputs,
            vec![study_section(&study)],
            seed,
        );
        let documents = vec![("study.json".to_string(), text.clone())];
        super::write_outputs(dir, documents, &report, args.force)?;
    }
    if json {
        outln!("{}", text.trim_end());
        return Ok(());
    }
    outln!("{n} positions; error = norm of the mean held-out residual (mm)");
    let head: Vec<String> = args.thresholds.iter().map(|t| format!("<{t}")).collect();
    outln!(
        "{:>3} {:>9} {:>8} {:>8} {:>8} {:>8}  {}",
        "k",
        "subsets",
        "mean",
        "p50",
        "p95",
        "max",
        head.join("  ")
    );
    for s in &study.by_k {
        let frac: Vec<String> = args
            .thresholds
            .iter()
            .map(|t| format!("{:>5.1}%", 100.0 * s.p_below[&threshold_key(*t)]))
            .collect();
        let mark = if s.sampled { "*" } else { " " };
        outln!(
            "{:>3} {:>8}{mark} {:>8.4} {:>8.4} {:>8.4} {:>8.4}  {}",
            s.k,
            s.subsets,
            s.mean_norm_mm,
            s.p50_norm_mm,
            s.p95_norm_mm,
            s.max_norm_mm,
            frac.join(" ")
        );
    }
    for (t, k) in &study.recommended_k {
        match k {
            Some(k) => outln!("below {t} mm in 95 % of subsets from k = {k}"),
            None => outln!("below {t} mm in 95 % of subsets: not reached by any k studied"),
        }
    }
    outln!(
        "best subset  {} ({:.4} mm)",
        study.best_subset.0.join(" "),
        study.best_subset.1
    );
    outln!(
        "worst subset {} ({:.4} mm)",
        study.worst_subset.0.join(" "),
        study.worst_subset.1
    );
    Ok(())
}
