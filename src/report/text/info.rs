//! The text of `flangecal info`.

use super::join;
use crate::schema::InfoDoc;

/// What the reader found (`doc`): format, points, dropped records, units, bounds (mm) and
/// attributes.
pub fn info_text(doc: &InfoDoc) -> String {
    let declared = doc
        .declared
        .map(|d| format!(", header declares {d}"))
        .unwrap_or_default();
    let assumed = if doc.units_assumed {
        ", assumed; --units to change"
    } else {
        ""
    };
    let mut out = vec![
        format!("file        {}", doc.file.display()),
        format!("format      {} ({})", doc.format, doc.flavour),
        format!("points      {}{declared}", doc.points),
        format!(
            "dropped     {} ({} non-finite, {} marked invalid)",
            doc.dropped, doc.dropped_non_finite, doc.dropped_invalid
        ),
        format!("units       read as {}{assumed}; shown in mm", doc.units),
    ];
    let (lo, hi) = (doc.bounds_min, doc.bounds_max);
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        out.push(format!(
            "bounds {axis}    {:.4} .. {:.4} mm (extent {:.4})",
            lo[k],
            hi[k],
            hi[k] - lo[k]
        ));
    }
    let diagonal = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f64>().sqrt();
    out.push(format!("diagonal    {diagonal:.4} mm"));
    let attrs = if doc.attributes.is_empty() {
        "none".to_string()
    } else {
        doc.attributes.join(", ")
    };
    out.push(format!("attributes  {attrs}"));
    join(out)
}
