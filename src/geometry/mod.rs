//! Geometric primitives and their least-squares fits (mm, f64): planes, 3D circles, cylinders,
//! surface normals, rigid and similarity transforms.

pub mod circle;
pub mod cylinder;
pub mod lm;
pub mod normals;
pub mod plane;
pub mod rigid;
pub mod rotation;

pub use circle::{fit_circle_algebraic, fit_circle_geometric, Circle3, CircleFit};
pub use cylinder::{cylinder_from_normals, fit_cylinder, Cylinder, CylinderFit};
pub use normals::estimate_normals;
pub use plane::{fit_plane, fit_plane_refs, Plane, PlaneFit};
pub use rigid::{fit_similarity, RigidError, Similarity};
