//! `flangecal apply CALIBRATION IN OUT`: scanner-frame points into the robot base frame with the
//! calibration's model.

use super::{print_warnings, ReadArgs};
use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct ApplyArgs {
    /// A calibration.json written by `flangecal calibrate --out`.
    pub calibration: PathBuf,
    /// The points in the scanner frame: any cloud format, or a CSV/XYZ of x,y,z.
    pub input: PathBuf,
    /// Where to write them in the robot base frame (format from the extension).
    pub output: PathBuf,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Overwrite the output if it exists.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: &ApplyArgs, json: bool) -> anyhow::Result<()> {
    let done = flangecal::pipeline::apply_calibration(
        &args.calibration,
        &args.input,
        &args.output,
        &args.read.options(true),
        args.force,
    )?;
    print_warnings(&done.warnings);
    if json {
        outln!("{}", flangecal::schema::to_json(&done).trim_end());
        return Ok(());
    }
    let (n, model) = (done.points, done.model.name());
    let (cal, out) = (args.calibration.display(), args.output.display());
    outln!("mapped {n} points with the {model} model of {cal} to {out}");
    Ok(())
}
