//! The earlier published variant, for comparison: the outer flange circle of known radius.

use super::super::error::{CircleSamples, Degeneracy, TcpError};
use super::super::hole::PlaneFrame;
use crate::geometry::{fit_circle_geometric, Circle3};
use nalgebra::{Point2, Point3};

/// The earlier published variant, for comparison: the outer circle of the face, of known radius
/// `radius_mm`, found by MSAC on the face's boundary cells (radius within ±5 % of the known
/// one), then fitted geometrically to the face points within two spacings of it. Returns the
/// circle and the points it was fitted to.
pub fn outer_circle(
    face: &[Point3<f64>],
    frame: &PlaneFrame,
    spacing_mm: f64,
    radius_mm: f64,
    seed: u64,
) -> Result<(Circle3, Vec<Point3<f64>>), TcpError> {
    let flat: Vec<Point2<f64>> = face.iter().map(|p| frame.to_2d(p)).collect();
    let grid = super::super::hole::Occupancy::new(&flat, 2.0 * spacing_mm);
    let boundary = grid.boundary();
    let window = 0.05 * radius_mm;
    let found = crate::consensus::Msac::<crate::consensus::Circle2Model>::new(1.5 * grid.cell_mm())
        .seed(seed)
        .iterations(100, 3000)
        .fit(&boundary, |m| (m.radius_mm - radius_mm).abs() <= window)
        .ok_or(TcpError::NoOuterCircle {
            radius_mm,
            window_mm: window,
        })?;
    let rim: Vec<Point3<f64>> = face
        .iter()
        .zip(&flat)
        .filter(|(_, q)| {
            ((*q - found.model.center).norm() - found.model.radius_mm).abs() <= 2.0 * spacing_mm
        })
        .map(|(p, _)| p - frame.plane.normal * frame.plane.signed_distance(p))
        .collect();
    let start = Circle3 {
        center: frame.to_3d(&found.model.center),
        normal: frame.plane.normal,
        radius_mm: found.model.radius_mm,
    };
    let fit = fit_circle_geometric(&rim, Some(start), Some(0.5 * spacing_mm)).ok_or(
        TcpError::Degenerate(Degeneracy::NoCircle(CircleSamples::OuterRim)),
    )?;
    Ok((
        Circle3 {
            normal: frame.plane.normal,
            ..fit.circle
        },
        rim,
    ))
}
