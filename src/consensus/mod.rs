//! Robust model estimation by consensus: a [`Model`] trait that plane, circle and cylinder
//! models implement, and the [`Msac`] estimator that knows nothing of any model.

pub mod models;
mod msac;

pub use models::{Circle2Model, Circle3Model, CylinderModel, OrientedPoint, PlaneModel};
pub use msac::{Consensus, Msac};

/// A geometric model fitted by consensus.
pub trait Model: Sized + Clone {
    /// The data type (a 3D point for planes, a 2D point for in-plane circles).
    type Point: Clone;
    /// Points in a minimal sample.
    const SAMPLE_SIZE: usize;
    /// The model through a minimal sample, or `None` when the sample is degenerate (collinear
    /// points for a plane or circle) or violates the model's own limits.
    fn from_sample(sample: &[&Self::Point]) -> Option<Self>;
    /// Distance of `p` from the model (mm).
    fn distance(&self, p: &Self::Point) -> f64;
    /// Least-squares refit to a consensus set.
    fn refine(inliers: &[&Self::Point]) -> Option<Self>;
}
