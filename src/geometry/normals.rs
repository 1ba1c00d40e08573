//! Surface normals of a point set by local principal components.

use super::fit_plane;
use crate::spatial::Tree;
use nalgebra::{Point3, Vector3};
use rayon::prelude::*;

/// The unit normal at each point: the least-squares plane of its `k` nearest neighbours (the
/// point included), oriented towards `viewpoint` (scanner frame, mm). `None` where the
/// neighbourhood is degenerate (fewer than 3 points, collinear).
pub fn estimate_normals(
    points: &[Point3<f64>],
    k: usize,
    viewpoint: &Point3<f64>,
) -> Vec<Option<Vector3<f64>>> {
    let tree = Tree::new(&points.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>());
    points
        .par_iter()
        .map(|p| {
            let hood: Vec<Point3<f64>> = tree
                .nearest(&[p.x, p.y, p.z], k)
                .into_iter()
                .map(|(i, _)| points[i])
                .collect();
            let fit = fit_plane(&hood)?;
            Some(fit.plane.facing(viewpoint).normal)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normals_of_a_sphere_point_outwards_to_the_viewer() {
        // A cap of a sphere of radius 50 about the origin, seen from (0, 0, 200).
        let mut pts = Vec::new();
        for i in 0..40 {
            for j in 0..40 {
                let (a, b) = (i as f64 * 0.01 - 0.2, j as f64 * 0.01 - 0.2);
                pts.push(Point3::from(
                    Vector3::new(a.sin(), b.sin(), 1.0).normalize() * 50.0,
                ));
            }
        }
        let normals = estimate_normals(&pts, 10, &Point3::new(0.0, 0.0, 200.0));
        for (k, (p, n)) in pts.iter().zip(&normals).enumerate() {
            let cos = n.expect("a normal").dot(&p.coords.normalize());
            // Inside the cap the neighbourhood is centred; at its border it is one-sided and
            // the plane through it tilts by about its offset over the radius.
            let (i, j) = (k / 40, k % 40);
            let interior = (3..37).contains(&i) && (3..37).contains(&j);
            let limit = if interior { 1.0 - 1e-5 } else { 0.999 };
            assert!(cos > limit, "cos {cos} at {p}");
        }
    }
}
