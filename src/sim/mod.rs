//! The virtual scanner: analytic part models ([`parts`]), exact ray casting ([`surface`]), a
//! structured-light sensor model ([`scanner`]) and the session generator ([`session`]) behind
//! `flangecal simulate`. Every accuracy claim of flangecal is tested against scans made here,
//! whose truth is known exactly.
//!
//! Ray casting is analytic rather than through a mesh library: the centring-hole edge of a
//! simulated flange is an exact circle, so the truth radius is exact too.

pub mod compare;
pub mod parts;
pub mod scanner;
pub mod session;
pub mod surface;

pub use parts::{background_plane, facing_pose, FlangeModel, Object, RingModel, Scene, Slots};
pub use scanner::{scan, Scan, ScanStats, ScannerModel};
pub use session::{
    generate, Export, Part, PartSettings, RobotError, SessionSpec, SimError, Truth, TruthPosition,
    TruthSettings,
};
pub use surface::Label;
