//! Planes and their total-least-squares fit (orthogonal distances, via the eigenvector of the
//! smallest eigenvalue of the centred scatter matrix).

use nalgebra::{Matrix3, Point3, SymmetricEigen, Vector3};

/// The plane n · p = offset_mm, |n| = 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// Unit normal.
    pub normal: Vector3<f64>,
    /// Signed distance of the plane from the origin along `normal` (mm).
    pub offset_mm: f64,
}

impl Plane {
    /// The plane through `point` with `normal` (normalised here).
    pub fn through(point: &Point3<f64>, normal: &Vector3<f64>) -> Plane {
        let n = normal.normalize();
        Plane {
            normal: n,
            offset_mm: n.dot(&point.coords),
        }
    }

    /// Signed distance of `p` from the plane, positive on the side `normal` points to (mm).
    pub fn signed_distance(&self, p: &Point3<f64>) -> f64 {
        self.normal.dot(&p.coords) - self.offset_mm
    }

    /// Orthogonal projection of `p` onto the plane (mm).
    pub fn project(&self, p: &Point3<f64>) -> Point3<f64> {
        p - self.normal * self.signed_distance(p)
    }

    /// The same plane with its normal flipped.
    pub fn flipped(&self) -> Plane {
        Plane {
            normal: -self.normal,
            offset_mm: -self.offset_mm,
        }
    }

    /// The plane oriented so that `viewpoint` is on its positive side.
    pub fn facing(&self, viewpoint: &Point3<f64>) -> Plane {
        if self.signed_distance(viewpoint) >= 0.0 {
            *self
        } else {
            self.flipped()
        }
    }

    /// Where the line from `viewpoint` through `p` meets the plane, or `None` when the line is
    /// parallel to it.
    pub fn intersect_ray(&self, viewpoint: &Point3<f64>, p: &Point3<f64>) -> Option<Point3<f64>> {
        let d = p - viewpoint;
        let denom = self.normal.dot(&d);
        if denom.abs() < 1e-12 * d.norm() {
            return None;
        }
        let t = (self.offset_mm - self.normal.dot(&viewpoint.coords)) / denom;
        Some(viewpoint + d * t)
    }

    /// Two unit vectors spanning the plane, with `e1 × e2 = normal`.
    pub fn basis(&self) -> (Vector3<f64>, Vector3<f64>) {
        let n = self.normal;
        let helper = if n.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let e1 = (helper - n * n.dot(&helper)).normalize();
        (e1, n.cross(&e1))
    }
}

/// A plane fitted to points, with its residual statistics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneFit {
    /// The plane.
    pub plane: Plane,
    /// Centroid of the points (mm).
    pub centroid: Point3<f64>,
    /// Root mean square orthogonal distance (mm).
    pub rms_mm: f64,
    /// Number of points.
    pub n: usize,
}

/// Total-least-squares plane through `points` (at least 3, not collinear); `None` otherwise.
/// Coordinates are centred first, so points far from the origin (10⁶ mm) lose nothing.
pub fn fit_plane(points: &[Point3<f64>]) -> Option<PlaneFit> {
    fit_plane_of(points.len(), |i| &points[i])
}

/// [`fit_plane`] of points given by reference (no copy of them is made).
pub fn fit_plane_refs(points: &[&Point3<f64>]) -> Option<PlaneFit> {
    fit_plane_of(points.len(), |i| points[i])
}

/// [`fit_plane`] of the points of `points` at `indices` (no copy of them is made).
pub fn fit_plane_indexed(points: &[Point3<f64>], indices: &[usize]) -> Option<PlaneFit> {
    fit_plane_of(indices.len(), |i| &points[indices[i]])
}

fn fit_plane_of<'a>(len: usize, at: impl Fn(usize) -> &'a Point3<f64>) -> Option<PlaneFit> {
    if len < 3 {
        return None;
    }
    let n = len as f64;
    // Two passes: the centroid, then the scatter about it.
    let centroid = Point3::from((0..len).fold(Vector3::zeros(), |a, i| a + at(i).coords) / n);
    let mut m = Matrix3::zeros();
    for i in 0..len {
        let d = at(i) - centroid;
        m += d * d.transpose();
    }
    let eig = SymmetricEigen::new(m);
    let (imin, imax) = eig
        .eigenvalues
        .iter()
        .enumerate()
        .fold((0, 0), |(lo, hi), (i, &v)| {
            (
                if v < eig.eigenvalues[lo] { i } else { lo },
                if v > eig.eigenvalues[hi] { i } else { hi },
            )
        });
    let mid = 3 - imin - imax;
    // Collinear (or coincident) points span no plane.
    if imin == imax || eig.eigenvalues[mid] <= 1e-18 * eig.eigenvalues[imax].max(1e-300) {
        return None;
    }
    let normal = eig.eigenvectors.column(imin).into_owned().normalize();
    let plane = Plane::through(&centroid, &normal);
    let rms_mm = (eig.eigenvalues[imin].max(0.0) / n).sqrt();
    Some(PlaneFit {
        plane,
        centroid,
        rms_mm,
        n: len,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_tilted_plane_far_from_the_origin() {
        let n = Vector3::new(0.3, -0.2, 0.93).normalize();
        let (e1, e2) = Plane::through(&Point3::origin(), &n).basis();
        let c = Point3::new(1.0e6, -2.0e6, 5.0e5);
        let pts: Vec<_> = (0..400)
            .map(|k| {
                let (u, v) = ((k % 20) as f64 * 1.7 - 15.0, (k / 20) as f64 * 1.3 - 12.0);
                let noise = ((k * 7919) % 13) as f64 / 13.0 - 0.5;
                c + e1 * u + e2 * v + n * noise * 1e-3
            })
            .collect();
        let f = fit_plane(&pts).unwrap();
        assert!(f.plane.normal.dot(&n).abs() > 1.0 - 1e-9);
        assert!(f.plane.signed_distance(&c).abs() < 1e-3);
        assert!(f.rms_mm < 1e-3);
        assert!(fit_plane(&[
            Point3::origin(),
            Point3::new(1.0, 1.0, 1.0),
            Point3::new(2.0, 2.0, 2.0)
        ])
        .is_none());
    }

    #[test]
    fn ray_intersection_and_orientation() {
        let p = Plane::through(&Point3::new(0.0, 0.0, 760.0), &Vector3::new(0.0, 0.0, 1.0));
        let hit = p
            .intersect_ray(&Point3::origin(), &Point3::new(10.0, 5.0, 800.0))
            .unwrap();
        assert!((hit - Point3::new(9.5, 4.75, 760.0)).norm() < 1e-12);
        assert!(p.facing(&Point3::origin()).normal.z < 0.0);
    }
}
