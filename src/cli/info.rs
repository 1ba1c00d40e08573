//! `flangecal info CLOUD`: what the reader found in a file.

use super::{print_warnings, CloudPath, ReadArgs};
use flangecal::io::read_cloud;
use flangecal::schema::{to_json, Document, InfoDoc};

#[derive(Debug, clap::Args)]
pub struct InfoArgs {
    /// The point-cloud file (PLY, LAS/LAZ, E57, PCD, XYZ/ASC/TXT/CSV/PTS).
    pub cloud: CloudPath,
    #[command(flatten)]
    pub read: ReadArgs,
}

pub fn run(args: &InfoArgs, json: bool) -> anyhow::Result<()> {
    let loaded = read_cloud(&args.cloud, &args.read.options(false))?;
    let r = &loaded.report;
    let b = loaded
        .cloud
        .bounds()
        .expect("read_cloud refuses empty clouds");
    print_warnings(&r.warnings);
    if json {
        let doc = InfoDoc {
            schema: InfoDoc::schema(),
            file: r.path.clone(),
            format: r.format.name().into(),
            flavour: r.flavour.clone(),
            points: loaded.cloud.len(),
            declared: r.declared,
            dropped: r.dropped(),
            dropped_non_finite: r.dropped_non_finite,
            dropped_invalid: r.dropped_invalid,
            units: r.units.as_str().into(),
            units_assumed: r.units_assumed,
            bounds_min: [b.min.x, b.min.y, b.min.z],
            bounds_max: [b.max.x, b.max.y, b.max.z],
            attributes: r.attribute_names.clone(),
            warnings: r.warnings.clone(),
        };
        outln!("{}", to_json(&doc).trim_end());
        return Ok(());
    }
    outln!("file        {}", r.path.display());
    outln!("format      {} ({})", r.format, r.flavour);
    let declared = r
        .declared
        .map(|d| format!(", header declares {d}"))
        .unwrap_or_default();
    outln!("points      {}{declared}", loaded.cloud.len());
    outln!(
        "dropped     {} ({} non-finite, {} marked invalid)",
        r.dropped(),
        r.dropped_non_finite,
        r.dropped_invalid
    );
    let assumed = if r.units_assumed {
        ", assumed; --units to change"
    } else {
        ""
    };
    outln!("units       read as {}{assumed}; shown in mm", r.units);
    for (axis, lo, hi) in [
        ("x", b.min.x, b.max.x),
        ("y", b.min.y, b.max.y),
        ("z", b.min.z, b.max.z),
    ] {
        outln!(
            "bounds {axis}    {lo:.4} .. {hi:.4} mm (extent {:.4})",
            hi - lo
        );
    }
    outln!("diagonal    {:.4} mm", b.diagonal_mm());
    let attrs = if r.attribute_names.is_empty() {
        "none".to_string()
    } else {
        r.attribute_names.join(", ")
    };
    outln!("attributes  {attrs}");
    Ok(())
}
