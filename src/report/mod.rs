//! What flangecal writes for people and for robot controllers: the transform in controller
//! conventions ([`export`]).

pub mod export;

pub use export::{export, split, ExportFormat};
