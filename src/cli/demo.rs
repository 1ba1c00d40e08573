//! `flangecal demo`: the whole job on simulated data (see [`flangecal::pipeline::demo`]).

use super::{at_least_one, positive_mm};
use flangecal::pipeline::demo::{run_demo, DemoSettings, DemoStage};
use flangecal::schema::{to_json, DemoDoc, Document};
use std::path::PathBuf;
use std::time::Instant;

#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// Output folder (refused when it holds files unless --force).
    #[arg(long, default_value = "reports/demo")]
    pub out: PathBuf,
    /// Point spacing of the simulated scans at 760 mm (mm).
    #[arg(long, default_value_t = 0.12, value_parser = positive_mm, allow_negative_numbers = true)]
    pub spacing: f64,
    /// Repeats per ring scan.
    #[arg(long, default_value_t = 100, value_parser = at_least_one)]
    pub repeat: usize,
    /// Replace the files of an earlier demo in --out.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: &DemoArgs, json: bool, seed: u64) -> anyhow::Result<()> {
    let t0 = Instant::now();
    let bar = |stage: DemoStage| super::progress_bar(stage.label(), json);
    let bars = [
        bar(DemoStage::SimulateFlange),
        bar(DemoStage::SimulateRing),
        bar(DemoStage::MeasureTcps),
        bar(DemoStage::MeasureRings),
    ];
    let settings = DemoSettings {
        out: args.out.clone(),
        spacing_mm: args.spacing,
        repeat: args.repeat,
        seed,
    };
    let mut d = run_demo(
        &settings,
        args.force,
        &|stage, done, total| bars[stage as usize](done, total),
        &super::print_warnings,
    )?;
    d.headline.time_s = t0.elapsed().as_secs_f64();
    if json {
        let doc = DemoDoc {
            schema: DemoDoc::schema(),
            out: args.out.clone(),
            headline: d.headline,
        };
        outln!("{}", to_json(&doc).trim_end());
    } else {
        let text = flangecal::report::text::demo_text(
            &d.headline,
            d.truth.positions.len(),
            flangecal::sim::ScannerModel::default().volume_mm,
            d.calibration.rmse_mm,
            &d.ring,
            &args.out,
        );
        outln!("{}", text.trim_end());
    }
    Ok(())
}
