//! `flangecal ring CLOUD... --nominal 39.996`: the setting-ring accuracy and repeatability check.

use super::{print_warnings, progress_bar, MeasurementFailed, ReadArgs};
use flangecal::flange::{Method, TcpSettings};
use flangecal::pipeline::read_clouds;
use flangecal::report::{ring_pictures, ring_section};
use flangecal::ring_check::{check_ring, estimate_seconds, RingCheckSettings};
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
    #[arg(long, value_parser = super::positive_mm, allow_negative_numbers = true)]
    pub nominal: f64,
    /// Measurements per cloud, each with its own derived seed (the published check used 100).
    #[arg(long, default_value_t = 100, value_parser = super::at_least_one)]
    pub repeat: usize,
    /// Largest accepted |mean diameter − nominal| per cloud (mm).
    #[arg(long, default_value_t = 0.010, value_parser = super::non_negative, allow_negative_numbers = true)]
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
    let estimate_s = estimate_seconds(&views, &settings);
    let about = format!(
        "{} repeats of {} clouds would take about {}",
        args.repeat,
        views.len(),
        flangecal::report::text::duration(estimate_s)
    );
    if estimate_s > flangecal::calib::study::BUDGET_S && !args.force {
        anyhow::bail!("{about}; lower --repeat, or pass --force to run it");
    }
    if estimate_s > 10.0 && !json {
        eprintln!("note: {about}");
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
        let described = format!(
            "nominal {} mm, tolerance {} mm, repeat {}, method {}, same position {}, wall fit {}",
            args.nominal,
            args.tolerance,
            args.repeat,
            check.method,
            args.same_position,
            !args.no_wall
        );
        let inputs = flangecal::report::cloud_inputs(&args.clouds, described);
        let report = flangecal::report::Report::new(
            "flangecal setting-ring check",
            inputs,
            vec![ring_section(&check), ring_pictures(&check)],
            seed,
        );
        let documents = vec![("ring.json".to_string(), text.clone())];
        flangecal::pipeline::write_outputs(dir, documents, &report, args.force)?;
    }
    if json {
        outln!("{}", text.trim_end());
    } else {
        outln!("{}", flangecal::report::text::ring_text(&check).trim_end());
    }
    if !check.pass {
        return Err(MeasurementFailed(flangecal::report::text::ring_verdict(&check)).into());
    }
    Ok(())
}
