#![warn(missing_docs)]
//! # flangecal
//!
//! Markerless eye-to-hand calibration of a 3D scanner to an industrial robot from point clouds of
//! the robot's bare ISO 9409-1 flange. Everything inside is in millimetres (f64); frames are
//! named `S` (scanner), `B` (robot base) and `F` (flange), and a transform is named for the
//! direction it maps points (`scanner_to_base`).
//!
//! The parts, in the order data flows: [`io`] reads every common scanner export into a
//! [`PointCloud`] in mm; [`flange`] finds the TCP of one flange scan (face plane by
//! [`consensus`] MSAC, the centring-hole edge, a geometric circle fit, a quality gate);
//! [`calib`] solves `scanner_to_base` from the positions of a session and runs the leave-k-out
//! study; [`ring_check`] proves the chain on a setting ring; [`report`] writes reports and
//! controller exports; [`sim`] is the virtual scanner the tests measure against.
//!
//! ```no_run
//! use flangecal::flange::{measure_tcp, TcpSettings};
//! use flangecal::io::{read_cloud, ReadOptions};
//! let loaded = read_cloud(
//!     std::path::Path::new("clouds/flange_session/p01.laz"),
//!     &ReadOptions::default(),
//! )?;
//! let tcp = measure_tcp(&loaded.cloud.points, &TcpSettings::default())?;
//! println!("TCP {:?} mm (scanner frame), gate ok: {}", tcp.center, tcp.quality.ok);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod calib;
pub mod cloud;
pub mod consensus;
pub mod filter;
pub mod flange;
pub mod geometry;
pub mod handeye;
pub mod io;
pub mod pipeline;
pub mod report;
pub mod ring_check;
pub mod schema;
pub mod seed;
pub mod sim;
pub mod spatial;

pub use cloud::{Attribute, Bounds, PointCloud};
