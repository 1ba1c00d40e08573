//! What a scan shows about itself before anything is measured on it: its point spacing and its
//! noise. Every threshold of the TCP pipeline is derived from these two figures rather than
//! fixed in millimetres, so the same pipeline serves a 0.1 mm-spacing lab scanner and a 0.5 mm
//! RGB-D camera.
//!
//! The dominant plane is found first with a provisional MSAC threshold of three times the
//! spacing a uniform sampling of the cloud's bounding area would have (generous: it only has to
//! catch one surface whole). Its residuals give the noise as σ = 1.4826 × MAD (the median
//! absolute deviation, robust to the rolled-off rims, holes and outliers that the provisional
//! band also catches), and the median nearest-neighbour distance of its points in the plane
//! gives the spacing.

use super::error::{Degeneracy, TcpError};
use super::hole::spacings_mm;
use crate::consensus::{Msac, PlaneModel};
use crate::geometry::Plane;
use crate::seed::{derive_path, Stream};
use nalgebra::{Point2, Point3};
use serde::{Deserialize, Serialize};

/// The scan's own figures.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ScanStats {
    /// Median distance between neighbouring points on the dominant plane (mm).
    #[serde(rename = "spacing_mm")]
    pub spacing_mm: f64,
    /// Robust σ of the dominant plane's points about it (mm).
    #[serde(rename = "noise_mm")]
    pub noise_mm: f64,
    /// Points of the dominant plane the figures come from.
    pub plane_points: usize,
}

/// Noise is taken as at least this fraction of the spacing, so that noise-free synthetic data
/// (σ = 0) still get positive thresholds.
const MIN_NOISE_SPACINGS: f64 = 0.01;

/// A plane's robust noise: 1.4826 × the median absolute deviation of the signed distances
/// (by selection, in linear time; all of them, so that one point more or less changes it only
/// by one order statistic).
pub fn robust_sigma(distances: &mut [f64]) -> f64 {
    if distances.is_empty() {
        return 0.0;
    }
    let d = distances;
    let mid = d.len() / 2;
    let median = *d.select_nth_unstable_by(mid, f64::total_cmp).1;
    for v in d.iter_mut() {
        *v = (*v - median).abs();
    }
    1.4826 * *d.select_nth_unstable_by(mid, f64::total_cmp).1
}

/// The spacing a uniform sampling of the cloud's two largest bounding-box extents would have
/// (mm): a first guess that needs no neighbour search.
fn area_spacing(points: &[Point3<f64>]) -> f64 {
    let (lo, hi) = points.iter().fold(
        (
            Point3::new(f64::MAX, f64::MAX, f64::MAX),
            Point3::new(f64::MIN, f64::MIN, f64::MIN),
        ),
        |(lo, hi), p| (lo.inf(p), hi.sup(p)),
    );
    let mut e = [hi.x - lo.x, hi.y - lo.y, hi.z - lo.z];
    e.sort_by(|a, b| b.total_cmp(a));
    (e[0] * e[1] / points.len() as f64).sqrt()
}

/// Estimates the spacing and noise of `points` (scanner frame, mm).
pub fn scan_stats(points: &[Point3<f64>], seed: u64) -> Result<ScanStats, TcpError> {
    let provisional = 3.0 * area_spacing(points);
    if !(provisional.is_finite() && provisional > 0.0) {
        return Err(TcpError::Degenerate(Degeneracy::NoArea));
    }
    let found = Msac::<PlaneModel>::new(provisional)
        .seed(derive_path(seed, &[Stream::Plane as u64, u64::MAX]))
        .score_sample(5_000)
        .iterations(50, 500)
        .fit(points, |_| true)
        .ok_or(TcpError::NoPlane {
            points: points.len(),
            threshold_mm: provisional,
        })?;
    let plane: Plane = found.model.0;
    // The noise about the plane and the spacing in it, each on its own core.
    let noise = || {
        let mut d: Vec<f64> = found
            .inliers
            .iter()
            .map(|&i| plane.signed_distance(&points[i]))
            .collect();
        robust_sigma(&mut d)
    };
    let spacings = || {
        let (e1, e2) = plane.basis();
        let origin = points[found.inliers[0]];
        let flat: Vec<Point2<f64>> = found
            .inliers
            .iter()
            .map(|&i| {
                let v = points[i] - origin;
                Point2::new(v.dot(&e1), v.dot(&e2))
            })
            .collect();
        spacings_mm(&flat, derive_path(seed, &[Stream::Spacing as u64]))
    };
    let (sigma, (step, sampling)) = rayon::join(noise, spacings);
    let spacing = step.max(sampling);
    if !spacing.is_finite() {
        return Err(TcpError::Degenerate(Degeneracy::NoSpacing));
    }
    Ok(ScanStats {
        spacing_mm: spacing,
        noise_mm: sigma.max(MIN_NOISE_SPACINGS * spacing),
        plane_points: found.inliers.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};

    #[test]
    fn spacing_and_noise_of_a_noisy_lattice() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let noise = Normal::new(0.0, 0.06).unwrap();
        let mut pts = Vec::new();
        for i in 0..200 {
            for j in 0..150 {
                let (x, y) = (i as f64 * 0.5, j as f64 * 0.5);
                pts.push(Point3::new(x, y, 400.0 + 0.1 * x + noise.sample(&mut rng)));
            }
        }
        // A rolled-off rim: 10 % of points up to 1 mm below the face.
        for k in 0..3000 {
            pts.push(Point3::new(
                k as f64 * 0.03,
                -1.0,
                400.0 - (k % 10) as f64 * 0.1,
            ));
        }
        let s = scan_stats(&pts, 1).unwrap();
        assert!(
            (s.spacing_mm - 0.5 * (1.0f64 + 0.01).sqrt()).abs() < 0.03,
            "{s:?}"
        );
        // The noise along the plane normal: 0.06 × cos(atan 0.1).
        assert!((s.noise_mm - 0.06 / 1.01f64.sqrt()).abs() < 0.006, "{s:?}");
    }
}
