//! `flangecal ring CLOUD... --nominal 39.996`: the setting-ring accuracy and repeatability check.

use super::{print_warnings, progress_bar, report, write_outputs, MeasurementFailed, ReadArgs};
use flangecal::flange::{Method, TcpSettings};
use flangecal::pipeline::read_clouds;
use flangecal::report::{file_entry, ring_section};
use flangecal::ring_check::{check_ring, time_one_repeat, RingCheck, RingCheckSettings, Wall};
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RingMethod {
    /// Ray-projected lattice nodes across the edge, geometric fit (default).
    Improved,
    /// The published pipeline (Đalić et al. 2024), for comparison.
    Paper,
}

#[derive(Debug, clap::Args)]
pub struct RingArgs {
    /// Scans of the setting ring (one per position, or several of one position with
    /// --same-position).
    #[arg(required = true)]
    pub clouds: Vec<PathBuf>,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Certified bore diameter (mm).
    #[arg(long, value_parser = super::positive_mm)]
    pub nominal: f64,
    /// Measurements per cloud, each with its own derived seed (the published check used 100).
    #[arg(long, default_value_t = 100, value_parser = super::at_least_one)]
    pub repeat: usize,
    /// Largest accepted |mean diameter − nominal| per cloud (mm).
    #[arg(long, default_value_t = 0.010, value_parser = super::non_negative)]
    pub tolerance: f64,
    /// Edge-location method.
    #[arg(long, value_enum, default_value_t = RingMethod::Improved)]
    pub method: RingMethod,
    /// The clouds are scans of one ring position: also report scan-to-scan repeatability.
    #[arg(long)]
    pub same_position: bool,
    /// Skip the cylinder fit of the bore wall.
    #[arg(long)]
    pub no_wall: bool,
    /// Write ring.json, report.md, report.html and the charts (SVG) into this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Run even when the check is estimated to take more than a minute; with --out, overwrite
    /// the files there.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: &RingArgs, json: bool, seed: u64) -> anyhow::Result<()> {
    let settings = RingCheckSettings {
        nominal_diameter_mm: args.nominal,
        tolerance_mm: args.tolerance,
        repeat: args.repeat,
        tcp: TcpSettings {
            method: match args.method {
                RingMethod::Improved => Method::Improved,
                RingMethod::Paper => Method::Paper,
            },
            seed,
            ..TcpSettings::default()
        },
        wall: !args.no_wall,
    };
    let clouds = read_clouds(&args.clouds, &args.read.options(false), &print_warnings)?;
    let views: Vec<(String, &[nalgebra::Point3<f64>])> = clouds
        .iter()
        .map(|(n, c)| (n.clone(), c.points.as_slice()))
        .collect();
    // One repeat of the first cloud, timed, gives the estimate of the whole check.
    let one = time_one_repeat(views[0].1, &settings);
    let threads = rayon::current_num_threads().max(1) as f64;
    let estimate_s = one * (args.repeat as f64 / threads).max(1.0) * views.len() as f64;
    if estimate_s > BUDGET_S && !args.force {
        anyhow::bail!(
            "{} repeats of {} clouds would take about {} (one repeat took {one:.2} s); lower --repeat, or pass --force to run it",
            args.repeat,
            views.len(),
            duration(estimate_s)
        );
    }
    if estimate_s > 10.0 && !json {
        eprintln!(
            "note: about {} for {} repeats of {} clouds",
            duration(estimate_s),
            args.repeat,
            views.len()
        );
    }
    let check = check_ring(
        &views,
        &settings,
        args.same_position,
        &progress_bar("measuring rings", json),
    );
    let doc = flangecal::schema::RingDoc::new(args.clouds.clone(), check);
    let text = flangecal::schema::to_json(&doc);
    let check = doc.check;
    if let Some(dir) = &args.out {
        let mut inputs: Vec<(String, String)> = args
            .clouds
            .iter()
            .enumerate()
            .map(|(i, c)| file_entry(&format!("cloud {}", i + 1), c))
            .collect();
        inputs.push((
            "settings".into(),
            format!(
                "nominal {} mm, tolerance {} mm, repeat {}, method {}, same position {}, wall fit {}",
                args.nominal, args.tolerance, args.repeat, check.method, args.same_position, !args.no_wall
            ),
        ));
        let report = report(
            "flangecal setting-ring check",
            inputs,
            vec![ring_section(&check)],
            seed,
        );
        let documents = vec![("ring.json".to_string(), text.clone())];
        write_outputs(dir, documents, &report, args.force)?;
    }
    if json {
        outln!("{}", text.trim_end());
    } else {
        print_table(&check)?;
    }
    if !check.pass {
        return Err(MeasurementFailed(verdict(&check)).into());
    }
    Ok(())
}

/// What finishes in about a minute.
const BUDGET_S: f64 = 60.0;

/// `seconds` for a person: "40 s", "12 min", "17 h".
fn duration(seconds: f64) -> String {
    if seconds < 120.0 {
        format!("{seconds:.0} s")
    } else if seconds < 7200.0 {
        format!("{:.0} min", seconds / 60.0)
    } else {
        format!("{:.0} h", seconds / 3600.0)
    }
}

/// Why the check failed, in one line.
fn verdict(c: &RingCheck) -> String {
    let mut why = Vec::new();
    if !c.failures.is_empty() {
        why.push(format!("{} cloud(s) gave no measurement", c.failures.len()));
    }
    let out: Vec<&str> = c
        .positions
        .iter()
        .filter(|p| p.diameter_error_mm.abs() > c.tolerance_mm)
        .map(|p| p.cloud.as_str())
        .collect();
    if !out.is_empty() {
        why.push(format!(
            "outside ±{:.4} mm: {}",
            c.tolerance_mm,
            out.join(", ")
        ));
    }
    for p in c.positions.iter().filter(|p| !p.quality.ok) {
        why.push(format!(
            "{}: quality gate failed ({})",
            p.cloud,
            p.quality.failed_names()
        ));
    }
    format!("ring check failed: {}", why.join("; "))
}

fn print_table(c: &RingCheck) -> anyhow::Result<()> {
    outln!(
        "setting ring: nominal Ø {:.4} mm, tolerance ±{:.4} mm, method {}, {} repeats per cloud",
        c.nominal_diameter_mm,
        c.tolerance_mm,
        c.method,
        c.repeat
    );
    outln!(
        "{:<4} {:>20} {:>9} {:>22} {:>22} {:>22} {:>18}  cloud",
        "#",
        "diameter (mm)",
        "error µm",
        "centre x (mm)",
        "centre y (mm)",
        "centre z (mm)",
        "wall Ø (mm)"
    );
    for (i, p) in c.positions.iter().enumerate() {
        let wall = match &p.wall {
            Some(Wall::Fitted(w)) => format!("{:.4} ± {:.4}", w.diameter_mm, w.diameter_std_mm),
            Some(Wall::NotSeen { .. }) => "not in view".into(),
            None => "-".into(),
        };
        let flag = if p.pass { "" } else { "  FAIL" };
        outln!(
            "{:<4} {:>11.4} ± {:<6.4} {:>+9.1} {:>12.4} ± {:<7.4} {:>12.4} ± {:<7.4} {:>12.4} ± {:<7.4} {:>18}  {}{flag}",
            i + 1,
            p.diameter_mean_mm,
            p.diameter_std_mm,
            p.diameter_error_mm * 1000.0,
            p.center_mean_mm[0],
            p.center_std_mm[0],
            p.center_mean_mm[1],
            p.center_std_mm[1],
            p.center_mean_mm[2],
            p.center_std_mm[2],
            wall,
            p.cloud
        );
        if !p.quality.ok {
            for r in &p.quality.reasons {
                outln!("     quality: {r}");
            }
        }
    }
    for f in &c.failures {
        outln!("     {}: no measurement: {}", f.cloud, f.reason);
    }
    if let Some(s) = &c.scan_to_scan {
        outln!(
            "scan to scan ({} scans): Ø {:.4} ± {:.4} mm; centre ± {:.4} {:.4} {:.4} mm",
            s.scans,
            s.diameter.mean,
            s.diameter.std,
            s.center[0].std,
            s.center[1].std,
            s.center[2].std
        );
    }
    match (c.diameter_error_mm, c.mean_error_mm) {
        (Some(worst), Some(mean)) => outln!(
            "error        worst |mean − nominal| {:.1} µm, mean {:+.1} µm",
            worst * 1000.0,
            mean * 1000.0
        ),
        _ => outln!("error        no cloud gave a measurement"),
    }
    let time: f64 = c.positions.iter().map(|p| p.time_s).sum();
    outln!(
        "time         {time:.1} s for {} repeats",
        c.repeat * c.positions.len()
    );
    outln!("result       {}", if c.pass { "PASS" } else { "FAIL" });
    Ok(())
}
