//! `flangecal export CALIBRATION --format …`: the transform the way a controller takes a frame.

use flangecal::report::{export, split, ExportFormat};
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

/// Reads `scanner_to_base` from a calibration document, naming the file and key on error.
pub fn read_transform(path: &std::path::Path) -> anyhow::Result<[[f64; 4]; 4]> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| anyhow::anyhow!("{}: cannot read: {e}", path.display()))?;
    let doc: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        anyhow::anyhow!(
            "{}: not JSON (line {}, column {}): {e}",
            path.display(),
            e.line(),
            e.column()
        )
    })?;
    let bad = || {
        anyhow::anyhow!(
            "{}: expected \"scanner_to_base\" as 4 arrays of 4 finite numbers (a calibration.json)",
            path.display()
        )
    };
    let rows = doc
        .get("scanner_to_base")
        .and_then(|v| v.as_array())
        .ok_or_else(bad)?;
    if rows.len() != 4 {
        return Err(bad());
    }
    let mut m = [[0.0; 4]; 4];
    for (i, row) in rows.iter().enumerate() {
        let row = row.as_array().filter(|r| r.len() == 4).ok_or_else(bad)?;
        for (j, v) in row.iter().enumerate() {
            m[i][j] = v.as_f64().filter(|x| x.is_finite()).ok_or_else(bad)?;
        }
    }
    // A rigid transform: last row 0 0 0 1, the 3 × 3 part a rotation (to the rounding of a
    // file written with 6+ decimals); a scaled calibration (--scale) is refused, since no
    // controller frame holds a scale.
    let r = nalgebra::Matrix3::from_fn(|i, j| m[i][j]);
    let off = (r.transpose() * r - nalgebra::Matrix3::identity())
        .abs()
        .max();
    if m[3] != [0.0, 0.0, 0.0, 1.0] || off > 1e-5 || r.determinant() <= 0.0 {
        anyhow::bail!(
            "{}: scanner_to_base is not a rigid transform (|RᵀR − I| = {off:.2e}, det {:.6}, last row {:?}); a calibration with --scale cannot be exported as a frame",
            path.display(),
            r.determinant(),
            m[3]
        );
    }
    Ok(m)
}

pub fn run(args: &ExportArgs, json: bool) -> anyhow::Result<()> {
    let rows = read_transform(&args.calibration)?;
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
        let doc = serde_json::json!({
            "schema": "flangecal.export/1",
            "calibration": args.calibration,
            "format": name,
            "inverted": args.invert,
            "text": text,
        });
        outln!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        outln!("{}", text.trim_end());
    }
    Ok(())
}
