//! # flangecal
//!
//! Markerless eye-to-hand calibration of a 3D scanner to an industrial robot from point clouds of
//! the robot's bare ISO 9409-1 flange. Everything inside is in millimetres (f64); frames are
//! named `S` (scanner), `B` (robot base) and `F` (flange), and a transform is named for the
//! direction it maps points (`scanner_to_base`).
//!
//! This release provides the foundation: reading every common scanner export into a
//! [`PointCloud`] in mm, and writing clouds back out.
//!
//! ```no_run
//! use flangecal::io::{read_cloud, ReadOptions, Units};
//! let loaded = read_cloud(
//!     std::path::Path::new("clouds/flange.ply"),
//!     &ReadOptions { units: Some(Units::Mm), ..Default::default() },
//! )?;
//! println!("{} points, {} dropped", loaded.cloud.len(), loaded.report.dropped());
//! # Ok::<(), flangecal::io::CloudError>(())
//! ```

pub mod calib;
pub mod cloud;
pub mod consensus;
pub mod filter;
pub mod flange;
pub mod geometry;
pub mod io;
pub mod report;
pub mod ring_check;
pub mod seed;
pub mod sim;
pub mod spatial;

pub use cloud::{Attribute, Bounds, PointCloud};
