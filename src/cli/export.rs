//! `flangecal export CALIBRATION --format …`: the transform the way a controller takes a frame.

use super::print_warnings;
use flangecal::report::{export, split, ExportFormat};
use flangecal::schema::{CalibrationDoc, Document, ExportDoc};
use std::path::PathBuf;

fn parse_format(s: &str) -> Result<ExportFormat, String> {
    ExportFormat::ALL
        .iter()
        .find(|(name, _)| name.eq_ignore_ascii_case(s))
        .map(|(_, f)| *f)
        .ok_or_else(|| {
            let names: Vec<&str> = ExportFormat::ALL.iter().map(|(n, _)| *n).collect();
            format!("unknown format '{s}'; expected one of {}", names.join(", "))
        })
}

#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// A calibration.json written by `flangecal calibrate --out`.
    pub calibration: PathBuf,
    /// matrix, quaternion, kuka, abb, ur, fanuc, yaskawa or ros.
    #[arg(long, value_parser = parse_format)]
    pub format: ExportFormat,
    /// Export base_to_scanner instead of scanner_to_base.
    #[arg(long)]
    pub invert: bool,
}

pub fn run(args: &ExportArgs, json: bool) -> anyhow::Result<()> {
    let doc: CalibrationDoc = flangecal::schema::read(&args.calibration)?;
    let rows = doc.rigid_rows(&args.calibration)?;
    print_warnings(doc.export_note(&args.calibration).as_slice());
    let (r, t) = split(&rows, args.invert);
    let (parent, child) = if args.invert {
        ("scanner", "base")
    } else {
        ("base", "scanner")
    };
    let text = export(args.format, &r, &t, parent, child);
    if json {
        let name = ExportFormat::ALL
            .iter()
            .find(|(_, f)| *f == args.format)
            .map_or("", |(n, _)| *n);
        let doc = ExportDoc {
            schema: ExportDoc::schema(),
            calibration: args.calibration.clone(),
            format: name.into(),
            inverted: args.invert,
            text,
        };
        outln!("{}", flangecal::schema::to_json(&doc).trim_end());
    } else {
        outln!("{}", text.trim_end());
    }
    Ok(())
}
