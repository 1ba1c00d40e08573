//! Geometric primitives and their least-squares fits (mm, f64): planes, 3D circles, plane circles
//! with a radius offset for a second kind of point, cylinders,
//! surface normals, rigid and similarity transforms.

pub mod circle;
pub mod cylinder;
pub mod lm;
pub mod normals;
pub mod offset_circle;
pub mod plane;
pub mod rigid;
pub mod rotation;

pub use circle::{fit_circle_algebraic, fit_circle_geometric, Circle3, CircleFit};
pub use cylinder::{cylinder_from_normals, fit_cylinder, Cylinder, CylinderFit};
pub use normals::estimate_normals;
pub use offset_circle::{fit_offset_circle, OffsetCircle};
pub use plane::{fit_plane, fit_plane_indexed, fit_plane_refs, Plane, PlaneFit};
pub use rigid::{fit_rigid_with_directions, fit_similarity, isometry_rows, RigidError, Similarity};

/// Huber's weight of a residual `e` at threshold `k` (same unit): 1 within it, `k / |e|`
/// beyond (iteratively reweighted least squares).
pub fn huber_weight(e: f64, k: f64) -> f64 {
    if e.abs() <= k {
        1.0
    } else {
        k / e.abs()
    }
}

/// Standard errors `std` (per axis) with a possible systematic shift `shift` (per axis, same
/// unit) added in quadrature: what a model the fit could not rule out would move the estimate by.
pub fn with_shift(
    std: nalgebra::Vector3<f64>,
    shift: &nalgebra::Vector3<f64>,
) -> nalgebra::Vector3<f64> {
    std.zip_map(shift, f64::hypot)
}

/// A point from its text form "x,y,z" (mm; three finite numbers).
pub fn parse_point(s: &str) -> Result<nalgebra::Point3<f64>, String> {
    let v: Vec<f64> = s.split(',').filter_map(|t| t.trim().parse().ok()).collect();
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) && s.split(',').count() == 3 => {
            Ok(nalgebra::Point3::new(x, y, z))
        }
        _ => Err(format!("expected 3 comma-separated numbers, found '{s}'")),
    }
}
