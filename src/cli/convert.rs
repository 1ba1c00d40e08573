//! `flangecal convert IN OUT`: rewrite a cloud in the format the output extension names.

use super::{print_warnings, CloudPath, ReadArgs};
use flangecal::io::{read_cloud, write_cloud, WriteOptions};
use flangecal::schema::{to_json, ConvertDoc, Document};

#[derive(Debug, clap::Args)]
pub struct ConvertArgs {
    /// The input cloud.
    pub input: CloudPath,
    /// The output file; its extension (ply, xyz, txt, asc, csv, pts, pcd, las, laz, e57) sets the format.
    pub output: CloudPath,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Overwrite the output if it exists.
    #[arg(long)]
    pub force: bool,
}

pub fn run(args: &ConvertArgs, json: bool) -> anyhow::Result<()> {
    let loaded = read_cloud(&args.input, &args.read.options(true))?;
    print_warnings(&loaded.report.warnings);
    write_cloud(
        &args.output,
        &loaded.cloud,
        &WriteOptions {
            overwrite: args.force,
        },
    )?;
    if json {
        let doc = ConvertDoc {
            schema: ConvertDoc::schema(),
            input: args.input.clone(),
            output: args.output.clone(),
            points: loaded.cloud.len(),
            dropped: loaded.report.dropped(),
            attributes: loaded.cloud.attribute_names(),
        };
        outln!("{}", to_json(&doc).trim_end());
    } else {
        outln!(
            "wrote {} points (mm) from {} to {}",
            loaded.cloud.len(),
            args.input.display(),
            args.output.display()
        );
    }
    Ok(())
}
