//! The flange: nominal geometry (ISO 9409-1), shared with the virtual scanner, and the TCP
//! pipeline that finds the centre of its centring hole in a scan.

pub mod edge;
pub mod error;
pub mod evidence;
pub mod face;
pub mod hole;
pub mod iso9409;
pub mod pattern;
pub mod pose;
pub mod quality;
pub mod scan;
pub mod settings;
pub mod tcp;

pub use error::{CircleSamples, Degeneracy, EdgeMethod, EdgeSamples, TcpError};
pub use iso9409::{FlangeSpec, UnknownFlange};
pub use pose::{flange_pose, resolve_rolls, FlangePose};
pub use tcp::{
    clean_points, measure_cleaned, measure_tcp, EdgeChoice, Method, TcpEstimate, TcpSettings,
};
