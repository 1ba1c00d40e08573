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
//!
//! A file may also round its coordinates to a coarse step (an XYZ export with one decimal, a
//! LAS file with a 0.1 mm scale): the step is read off the coordinates themselves (the least
//! difference between distinct values of an axis, when nearly all values are whole multiples of
//! it) and reported where it is at least a hundredth of the spacing. The noise is then taken as
//! at least the rounding's own σ, q/√12: a dominant plane lined up with the axes (a wall facing
//! the scanner) rounds to one value and shows none, while the face at an angle to them scatters
//! by that much (thresholds from the wall's zero split a rounded face into terraces).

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
    /// Robust σ of the dominant plane's points about it (mm), and at least the coordinates'
    /// rounding σ q/√12 where they are rounded.
    #[serde(rename = "noise_mm")]
    pub noise_mm: f64,
    /// Points of the dominant plane the figures come from.
    pub plane_points: usize,
    /// The step the file's coordinates are rounded to (mm), where it is at least 1 % of the
    /// spacing ([`coordinate_step_mm`]); `None` for unrounded coordinates.
    #[serde(default)]
    pub quantisation_mm: Option<f64>,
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

/// Rounds of [`settled_noise`] at most.
const SETTLING_ROUNDS: usize = 12;

/// The robust noise σ (mm) of a surface from the signed distances `distances` (mm) of its
/// points from its plane, once it no longer depends on the band it is measured in: from `start`
/// (mm), σ ← 1.4826 × the MAD of the distances within `band_sigmas` σ of the plane, until it
/// changes by less than 1 %.
///
/// A plane's MSAC inliers lie within its threshold, and where that threshold came from a
/// quieter surface than the plane's own (a table behind a noisier face) their MAD is the band's,
/// not the surface's: a band of ±t nearly uniformly filled gives a robust σ of about 0.74 t, so
/// each round of a 3.5 σ band widens it about 2.6 times until it holds the surface's scatter,
/// and where it already does the first round returns about what it started from.
pub fn settled_noise(distances: &[f64], start: f64, band_sigmas: f64) -> f64 {
    let mut sigma = start;
    for _ in 0..SETTLING_ROUNDS {
        let band = band_sigmas * sigma;
        let mut within: Vec<f64> = distances
            .iter()
            .copied()
            .filter(|d| d.abs() <= band)
            .collect();
        let next = robust_sigma(&mut within);
        let settled = (next - sigma).abs() <= 0.01 * sigma;
        sigma = next.max(start);
        if settled {
            break;
        }
    }
    sigma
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
    let quantisation_mm =
        coordinate_step_mm(points).filter(|&q| q >= REPORTED_STEP_SPACINGS * spacing);
    Ok(ScanStats {
        spacing_mm: spacing,
        // A plane lined up with the coordinate axes rounds to one value and shows no scatter at
        // all; the face, at an angle to them, scatters by the rounding's σ q/√12 about its plane.
        noise_mm: sigma
            .max(MIN_NOISE_SPACINGS * spacing)
            .max(quantisation_mm.map_or(0.0, |q| q / 12f64.sqrt())),
        plane_points: found.inliers.len(),
        quantisation_mm,
    })
}

/// A rounding step finer than this fraction of the spacing is not reported (a float32 file's
/// own resolution, say).
const REPORTED_STEP_SPACINGS: f64 = 0.01;

/// Coordinates sampled per axis to find their rounding step.
const STEP_SAMPLE: usize = 4096;

/// The step (mm) the coordinates of `points` are rounded to: of each axis, the least difference
/// between distinct values of an evenly spaced sample of the points, where at least 99 % of the
/// values are whole multiples of it (to 0.1 %) from the least one; the largest of the three
/// axes' steps. `None` unless all three axes are rounded (a lattice of points lined up with two
/// axes, as synthetic data may be, is not a rounding) or when an axis has fewer than 16 distinct
/// values.
pub fn coordinate_step_mm(points: &[Point3<f64>]) -> Option<f64> {
    let stride = (points.len() / STEP_SAMPLE).max(1);
    let steps: Vec<Option<f64>> = (0..3)
        .map(|axis| {
            let mut v: Vec<f64> = points.iter().step_by(stride).map(|p| p[axis]).collect();
            v.sort_by(f64::total_cmp);
            v.dedup();
            if v.len() < 16 {
                return None;
            }
            let step = v
                .windows(2)
                .map(|w| w[1] - w[0])
                .fold(f64::INFINITY, f64::min);
            let whole = v
                .iter()
                .filter(|&&x| {
                    let k = (x - v[0]) / step;
                    (k - k.round()).abs() <= 1e-3
                })
                .count();
            (whole as f64 >= 0.99 * v.len() as f64).then_some(step)
        })
        .collect();
    steps
        .into_iter()
        .collect::<Option<Vec<f64>>>()
        .map(|s| s.into_iter().fold(0.0, f64::max))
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
        // x and y lie on a 0.5 mm grid, z does not: not a rounding of the file.
        assert_eq!(s.quantisation_mm, None, "{s:?}");
    }

    /// A tilted noisy plane sampled along rays (no coordinate on a grid), and its coordinates.
    fn tilted_noisy_plane() -> Vec<Point3<f64>> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let noise = Normal::new(0.0, 0.02).unwrap();
        let mut pts = Vec::new();
        for i in -150..150 {
            for j in -150..150 {
                let (u, v) = (i as f64 * 1.6e-4, j as f64 * 1.6e-4);
                let t = 700.0 / (1.0 + 0.3 * u) + noise.sample(&mut rng);
                pts.push(Point3::new(u * t, v * t, t));
            }
        }
        pts
    }

    #[test]
    fn the_rounding_step_of_the_coordinates_is_found_and_none_claimed_for_unrounded_ones() {
        let pts = tilted_noisy_plane();
        assert_eq!(coordinate_step_mm(&pts), None);
        for step in [0.1, 0.025, 0.001] {
            let rounded: Vec<Point3<f64>> = pts
                .iter()
                .map(|p| p.map(|c| (c / step).round() * step))
                .collect();
            let found = coordinate_step_mm(&rounded).expect("rounded coordinates");
            assert!(
                (found - step).abs() < 1e-9 * step.max(1.0),
                "{step}: {found}"
            );
        }
        // Written as metres with 4 decimals and read back scaled to mm: 0.1 mm.
        let metres: Vec<Point3<f64>> = pts
            .iter()
            .map(|p| p.map(|c| (c / 1000.0 * 1e4).round() / 1e4 * 1000.0))
            .collect();
        let found = coordinate_step_mm(&metres).expect("rounded coordinates");
        assert!((found - 0.1).abs() < 1e-9, "{found}");
        // One axis rounded is not enough.
        let one: Vec<Point3<f64>> = pts
            .iter()
            .map(|p| Point3::new((p.x / 0.1).round() * 0.1, p.y, p.z))
            .collect();
        assert_eq!(coordinate_step_mm(&one), None);
    }
}
