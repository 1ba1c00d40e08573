//! The published pipeline (Đalić, Jovanović, Marić 2024, phases 1–3): C_f = centroid of the face inliers;
//! r_f = distance from C_f to its nearest face point; n_cp samples on the circle C_f + r_f
//! (sin a v1 + cos a v2) with v1, v2 the principal axes of the face; the nearest face point of
//! each sample is a ring point; the algebraic circle through the ring points is the result. The
//! ring points sit on material, never in the hole, so the radius comes out large by about half
//! the point spacing, and a visible wall shifts the centre.

use super::super::error::{Degeneracy, TcpError};
use crate::geometry::{fit_circle_algebraic, Circle3};
use crate::spatial::Tree;
use nalgebra::{Matrix3, Point3, SymmetricEigen, Vector3};

/// The ring of the paper's phases 1 and 2: (ring point indices into `face`, C_f, r_f).
pub fn paper_ring(
    face: &[Point3<f64>],
    tree: &Tree<3>,
    samples: usize,
) -> Result<(Vec<usize>, Point3<f64>, f64), TcpError> {
    if face.len() < 3 {
        return Err(TcpError::TooFewPoints {
            found: face.len(),
            needed: 3,
        });
    }
    let n = face.len() as f64;
    let cf = Point3::from(face.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n);
    let (_, rf) = tree.nearest(&[cf.x, cf.y, cf.z], 1)[0];
    // v1, v2: the principal axes (largest two singular directions of C_LP − C_f).
    let mut m = Matrix3::zeros();
    for p in face {
        let d = p - cf;
        m += d * d.transpose();
    }
    let eig = SymmetricEigen::new(m);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let v1 = eig.eigenvectors.column(order[0]).into_owned();
    let v2 = eig.eigenvectors.column(order[1]).into_owned();
    let mut ring = Vec::with_capacity(samples);
    for i in 0..samples {
        let a = i as f64 * std::f64::consts::TAU / samples as f64;
        let q = cf + (v1 * a.sin() + v2 * a.cos()) * rf;
        let (j, _) = tree.nearest(&[q.x, q.y, q.z], 1)[0];
        if !ring.contains(&j) {
            ring.push(j);
        }
    }
    Ok((ring, cf, rf))
}

/// The paper's phase 3 on the ring points: the algebraic circle.
pub fn paper_circle(ring: &[Point3<f64>]) -> Result<Circle3, TcpError> {
    fit_circle_algebraic(ring).ok_or(TcpError::Degenerate(Degeneracy::RingCollinear {
        points: ring.len(),
    }))
}
