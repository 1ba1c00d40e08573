//! `flangecal info CLOUD`: what the reader found in a file.

use super::{print_warnings, CloudPath, ReadArgs};
use flangecal::io::read_cloud;
use flangecal::schema::{to_json, InfoDoc};

#[derive(Debug, clap::Args)]
pub struct InfoArgs {
    /// The point-cloud file (PLY, LAS/LAZ, E57, PCD, XYZ/ASC/TXT/CSV/PTS).
    pub cloud: CloudPath,
    #[command(flatten)]
    pub read: ReadArgs,
}

pub fn run(args: &InfoArgs, json: bool) -> anyhow::Result<()> {
    let loaded = read_cloud(&args.cloud, &args.read.options(false))?;
    print_warnings(&loaded.report.warnings);
    let doc = InfoDoc::of(&loaded);
    if json {
        outln!("{}", to_json(&doc).trim_end());
    } else {
        outln!("{}", flangecal::report::text::info_text(&doc).trim_end());
    }
    Ok(())
}
