//! What flangecal writes for people and for robot controllers: reports (Markdown with SVG
//! charts beside it, and one self-contained HTML page) of calibrations, studies and ring
//! checks, and the transform in controller conventions ([`mod@export`]).

pub mod document;
pub mod export;
pub mod face_plot;
pub mod handeye;
pub mod inputs;
pub mod pictures;
#[cfg(feature = "png")]
pub mod raster;
pub mod sections;
pub mod svg;
pub mod text;

pub use document::{utc_timestamp, Figure, Report, Section, Table};
pub use export::{export, split, ExportFormat};
pub use handeye::handeye_section;
pub use inputs::{cloud_inputs, file_entry, file_sha256, generated_now, session_inputs};
pub use pictures::{pictures_section, ring_pictures, Pictured};
pub use sections::{calibration_section, ring_section, study_section, EdgeProfile};
