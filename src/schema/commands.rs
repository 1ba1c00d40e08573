//! The small documents of the commands that report on files rather than measure:
//! `flangecal.info/1` (`info --json`), `flangecal.convert/1` (`convert --json`),
//! `flangecal.export/1` (`export --json`) and `flangecal.demo/1` (`demo --json`).

use super::Document;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// `flangecal.info/1`: what a cloud file holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InfoDoc {
    /// `flangecal.info/1`.
    pub schema: String,
    /// The file.
    pub file: PathBuf,
    /// Format name (`ply`, `las`, `laz`, `e57`, `pcd`, `xyz`, …).
    pub format: String,
    /// The format's variant (encoding, version, point format).
    pub flavour: String,
    /// Points read.
    pub points: usize,
    /// Points the header declares, where it declares a count.
    pub declared: Option<u64>,
    /// Records dropped (non-finite or marked invalid).
    pub dropped: u64,
    /// Of them, non-finite.
    pub dropped_non_finite: u64,
    /// Of them, marked invalid by the format.
    pub dropped_invalid: u64,
    /// The units the coordinates were read in (`mm`, `m`, `in`, …); points are held in mm.
    pub units: String,
    /// True when the units were assumed, not given or declared.
    pub units_assumed: bool,
    /// Smallest x, y, z (mm).
    pub bounds_min: [f64; 3],
    /// Largest x, y, z (mm).
    pub bounds_max: [f64; 3],
    /// Per-point attributes besides x, y, z.
    pub attributes: Vec<String>,
    /// The reader's warnings.
    pub warnings: Vec<String>,
}

impl InfoDoc {
    /// The document of the cloud `loaded` (its bounds; all zero for an empty cloud, which the
    /// readers refuse).
    pub fn of(loaded: &crate::io::LoadedCloud) -> InfoDoc {
        let r = &loaded.report;
        let (lo, hi) = loaded
            .cloud
            .bounds()
            .map_or(([0.0; 3], [0.0; 3]), |b| (b.min.into(), b.max.into()));
        InfoDoc {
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
            bounds_min: lo,
            bounds_max: hi,
            attributes: r.attribute_names.clone(),
            warnings: r.warnings.clone(),
        }
    }
}

impl Document for InfoDoc {
    const KIND: &'static str = "info";
}

/// `flangecal.convert/1`: a cloud written in another format.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConvertDoc {
    /// `flangecal.convert/1`.
    pub schema: String,
    /// The file read.
    pub input: PathBuf,
    /// The file written.
    pub output: PathBuf,
    /// Points written.
    pub points: usize,
    /// Records dropped on reading.
    pub dropped: u64,
    /// Per-point attributes carried over.
    pub attributes: Vec<String>,
}

impl Document for ConvertDoc {
    const KIND: &'static str = "convert";
}

/// `flangecal.export/1`: a calibration's transform in another program's format.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ExportDoc {
    /// `flangecal.export/1`.
    pub schema: String,
    /// The calibration.json read.
    pub calibration: PathBuf,
    /// The format's name.
    pub format: String,
    /// True when base → scanner was written instead of scanner → base.
    pub inverted: bool,
    /// The text in that format.
    pub text: String,
}

impl Document for ExportDoc {
    const KIND: &'static str = "export";
}

/// `flangecal.apply/1`: points mapped into the robot base frame by a calibration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ApplyDoc {
    /// `flangecal.apply/1`.
    pub schema: String,
    /// The calibration.json read.
    pub calibration: PathBuf,
    /// The scanner-frame points read.
    pub input: PathBuf,
    /// The base-frame points written.
    pub output: PathBuf,
    /// The model used.
    pub model: crate::calib::ModelKind,
    /// Points mapped.
    pub points: usize,
    /// Of them, outside the scanner-frame box the model was fitted in.
    pub outside: usize,
    /// The reader's warnings, and one when points lie outside the box.
    pub warnings: Vec<String>,
}

impl Document for ApplyDoc {
    const KIND: &'static str = "apply";
}

/// The demo's headline figures against the simulated truth.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Headline {
    /// Mean and worst TCP centre error over the positions (µm).
    pub tcp_error_um: [f64; 2],
    /// Worst error of the calibration over the measuring volume's corners (mm).
    pub calibration_worst_mm: f64,
    /// Rotation error of the calibration (deg).
    pub calibration_rotation_deg: f64,
    /// Smallest k reaching 0.1 mm in 95 % of subsets.
    pub recommended_k_0_1mm: Option<usize>,
    /// Worst ring diameter error (µm); null when no ring scan gave a measurement.
    pub ring_error_um: Option<f64>,
    /// Wall-clock time (s; printed, not in the document, which depends only on inputs and seed).
    #[serde(skip)]
    pub time_s: f64,
}

/// `flangecal.demo/1`: where the demo wrote its reports, and its headline figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DemoDoc {
    /// `flangecal.demo/1`.
    pub schema: String,
    /// The folder written.
    pub out: PathBuf,
    /// The figures.
    pub headline: Headline,
}

impl Document for DemoDoc {
    const KIND: &'static str = "demo";
}
