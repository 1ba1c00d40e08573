//! A smoothed depth image, and the smear of the hole's edge it makes.
//!
//! Scanner software may smooth its depth image before it exports the cloud, and a smoothing
//! blind to depth jumps mixes each pixel near the hole's edge with what lies behind the edge.
//! On the side of the hole nearer the scanner, where it looks over the edge into the hole, the
//! face's pixels there are pulled towards the recess's bottom, the jump's whole depth: over two
//! to three of the smoothing's widths the face leaves its band, and a ramp of points runs from
//! the face down into the hole all along that side. On the far side the face runs into the wall
//! it sees, a kink rather than a jump, and keeps its band nearly to the edge. So both edge
//! methods, and the rim profile that takes the ramp for a roll-off, put the centre towards the
//! scanner by about half to nine tenths of the smoothing's width: an independent simulator's
//! scans smoothed by a Gaussian of 0.5–1.5 pixels were 50–200 µm off at 0.12 and 0.45 mm
//! spacing, at up to 470 of their standard errors, with every gate passed (docs/TUNING.md).
//!
//! Such a smoothing shows in the noise: neighbouring points share it. The face's points are
//! taken where their rays cross the plane (the pixel lattice, whatever their depth noise: taken
//! orthogonally, the noise decides which of two nearly equidistant points is the nearest, and
//! the pairs chosen differ by more than the noise), and the correlation of their heights is
//! read between nearest neighbours against neighbours two to three spacings apart
//! ([`smoothing`]): at most 0.18 (2.4 of its standard errors) on 1,514 simulated scans of
//! independent noise, 0.24–0.65 smoothed over 0.5–0.8 pixels. Correlated noise alone does not
//! make a smear: the real Photoneo scans read −0.03 to +0.29, but their near side shows no ramp (a scanner may smooth
//! within surfaces only). So the smear is taken where the near side shows the ramp too: points
//! below the face band within a millimetre inside the edge in at least [`MIN_NEAR_COVER`] of
//! the near half's sectors (smoothed scans of either simulator: all of them; the real scans
//! 0.17–0.56; unsmoothed simulated face-only exports 0.06–0.78). Where both hold, the
//! smoothing's width is added to the centre's standard errors along the in-plane view
//! direction: the edge is not mended, its doubt is stated. Rounded coordinates correlate
//! neighbours too, and move where their rays cross: the correlation is not read there, nor
//! where the scan contradicts the viewpoint.

use super::super::hole::PlaneFrame;
use crate::spatial::PlaneGrid;
use nalgebra::{Point2, Point3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Sectors of the near half of the hole.
const NEAR_SECTORS: usize = 18;

/// The least share of the near half's sectors holding a point below the band (see the module
/// docs).
pub const MIN_NEAR_COVER: f64 = 0.9;

/// How far inside the edge circle (mm) the ramp's points are looked for: as deep into the
/// hole as a rim's roll-off is ([`super::profile::ROLL_OFF_MAX_MM`]).
const INSIDE_MM: f64 = 1.0;

/// How many of its standard errors (where there is none) the noise correlation must reach to
/// be taken for a smoothed depth image.
const CORRELATION_SIGNIFICANCE: f64 = 3.0;

/// Sample points of the correlation.
const SAMPLES: usize = 2000;

/// The face's points about the edge the correlation is read on: an annulus from this many
/// spacings outside the edge (beyond any smear) holding about [`ANNULUS_POINTS`].
const ANNULUS_FROM_SPACINGS: f64 = 3.0;

/// Points of that annulus (it widens on small holes and coarse scans to hold them).
const ANNULUS_POINTS: f64 = 8000.0;

/// What the face's noise says of a smoothed depth image, and what the near side of the edge
/// shows of it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Smoothing {
    /// The correlation of neighbouring face points' heights (see [`smoothing`]).
    pub noise_correlation: f64,
    /// Its standard error where the heights are independent.
    pub noise_correlation_std: f64,
    /// The width (mm, σ of a Gaussian) of the smoothing that correlates neighbours that much
    /// ([`smoothing_width`]), where the correlation is at least three of its standard errors.
    pub smoothing_mm: Option<f64>,
    /// The share of the near half's sectors holding a point below the face band within a
    /// millimetre inside the edge.
    pub near_cover: f64,
    /// Whether the smoothing's width is in the centre's standard errors (a smoothing, and the
    /// near side's ramp in at least [`MIN_NEAR_COVER`] of it).
    pub in_std: bool,
}

/// What one point of the cloud holds for [`smoothing`].
enum Found {
    /// A face point of the annulus: where its ray crosses the plane, and its height.
    Face([f64; 2], f64),
    /// A point below the band by the near side's edge, in this sector of the near half.
    Near(usize),
}

/// The noise correlation of the face points `flat` (where their rays cross the plane, plane
/// coordinates, mm) with heights `heights` (mm): from [`SAMPLES`] distinct seeded points (all
/// of them where there are fewer), 1 − median (h − h₁)² / median (h − h₁₆)² over each one's
/// nearest two and its 15th and 16th neighbours. Returns it, its standard error where the heights are independent (each median
/// of n χ²₁-distributed values scatters by 2.33 / √n of itself), the nearest neighbours'
/// median distance (mm) and the far ones' in nearest ones; None with too few points.
fn noise_correlation(
    flat: &[[f64; 2]],
    heights: &[f64],
    seed: u64,
) -> Option<(f64, f64, f64, f64)> {
    const K: usize = 16;
    if flat.len() <= 4 * K {
        return None;
    }
    let grid = PlaneGrid::new(flat);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut close, mut far) = (Vec::new(), Vec::new());
    let (mut step, mut reach) = (Vec::new(), Vec::new());
    let mut near = Vec::with_capacity(K + 1);
    // Distinct sample points (the first of a seeded partial shuffle), so that each median's
    // values are as many as its standard error counts.
    let mut order: Vec<usize> = (0..flat.len()).collect();
    let samples = SAMPLES.min(flat.len());
    for k in 0..samples {
        order.swap(k, rng.random_range(k..flat.len()));
    }
    for &i in &order[..samples] {
        grid.nearest(&flat[i], K + 1, &mut near);
        if near.len() <= K || near[1].0 <= 0.0 {
            continue;
        }
        let apart = |k: usize| (heights[i] - heights[near[k].1]).powi(2);
        close.extend([apart(1), apart(2)]);
        far.extend([apart(K - 1), apart(K)]);
        step.push(near[1].0);
        reach.push(near[K].0 / near[1].0);
    }
    if reach.is_empty() {
        return None;
    }
    let median = |v: &mut Vec<f64>| {
        let mid = v.len() / 2;
        *v.select_nth_unstable_by(mid, f64::total_cmp).1
    };
    let (close, far) = (median(&mut close), median(&mut far));
    (far > 0.0).then(|| {
        (
            1.0 - close / far,
            2.327 * (2.0 / samples as f64).sqrt(),
            median(&mut step),
            median(&mut reach),
        )
    })
}

/// The width σ (in nearest-neighbour spacings) of a Gaussian smoothing of independent noise
/// whose noise correlation ([`smoothing`]) is `c` with the far neighbours `far` spacings away: the smoothed
/// noise's autocorrelation at distance d is exp(−d² / 4σ²), so
/// c = 1 − (1 − e^(−1/4σ²)) / (1 − e^(−far²/4σ²)). None where no width gives `c`.
pub fn smoothing_width(c: f64, far: f64) -> Option<f64> {
    if !(c > 0.0 && c < 1.0 && far > 1.0) {
        return None;
    }
    let of = |sigma: f64| {
        let a = 1.0 / (4.0 * sigma * sigma);
        1.0 - (1.0 - (-a).exp()) / (1.0 - (-far * far * a).exp())
    };
    // c grows with σ: bisection between a hundredth of a spacing and a hundred spacings.
    let (mut lo, mut hi) = (0.01f64, 100.0f64);
    if c <= of(lo) || c >= of(hi) {
        return None;
    }
    while hi / lo > 1.0 + 1e-9 {
        let mid = (lo * hi).sqrt();
        if of(mid) < c {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some((lo * hi).sqrt())
}

/// What `points` show of a smoothed depth image about the edge circle `(c, r)` (plane
/// coordinates of `frame`, mm) seen from `viewpoint`, with face band `band_mm` and point spacing
/// `spacing_mm` (see the module docs): the face's noise correlation, read on an annulus from 3
/// spacings outside the edge holding about 8000 points, and the share of the near half's
/// sectors holding a point below the band from a millimetre inside the edge to a spacing
/// outside it. None where the face has too few points for the correlation.
pub fn smoothing(
    points: &[Point3<f64>],
    frame: &PlaneFrame,
    (c, r): (Point2<f64>, f64),
    (band_mm, spacing_mm): (f64, f64),
    viewpoint: &Point3<f64>,
    seed: u64,
) -> Option<Smoothing> {
    let from = r + ANNULUS_FROM_SPACINGS * spacing_mm;
    let to = (from * from + ANNULUS_POINTS * spacing_mm * spacing_mm / std::f64::consts::PI).sqrt();
    // A point's crossing lies its height × tan θ from its orthogonal projection: within the
    // band, at most 4 band widths off for rays up to 76° from the normal, which the rays about
    // the hole of a face seen within 60° of it are (beyond that, no prefilter).
    let centre = frame.to_3d(&c);
    let slack = if (centre - viewpoint)
        .normalize()
        .dot(&frame.plane.normal)
        .abs()
        > 0.5
    {
        4.0 * band_mm
    } else {
        f64::INFINITY
    };
    let towards = frame.to_2d(viewpoint) - c;
    let towards = (towards.norm() > 0.0).then(|| towards.normalize());
    // Nothing farther than this from the edge's centre (mm) counts.
    let farthest = (to + slack).max(r + spacing_mm);
    let found: Vec<Found> = points
        .par_iter()
        .filter_map(|p| {
            if (p - centre).norm_squared() > farthest * farthest {
                return None;
            }
            let h = frame.plane.signed_distance(p);
            if h.abs() <= band_mm {
                let d = (frame.to_2d(p) - c).norm();
                if d < from - slack || d >= to + slack {
                    return None;
                }
                let q = frame.to_2d(&frame.plane.intersect_ray(viewpoint, p)?);
                let d = (q - c).norm();
                (d >= from && d < to).then_some(Found::Face([q.x, q.y], h))
            } else if -h > band_mm {
                let q = frame.to_2d(p) - c;
                let d = q.norm();
                let t = towards?;
                // The angle from the in-plane direction to the scanner, across the near half.
                let along = q.dot(&t);
                if d < r - INSIDE_MM || d > r + spacing_mm || along <= 0.0 {
                    return None;
                }
                let angle = (q.x * t.y - q.y * t.x).atan2(along) + std::f64::consts::FRAC_PI_2;
                let k = ((angle / std::f64::consts::PI) * NEAR_SECTORS as f64) as usize;
                Some(Found::Near(k.min(NEAR_SECTORS - 1)))
            } else {
                None
            }
        })
        .collect();
    let (mut flat, mut heights) = (Vec::new(), Vec::new());
    let mut seen = [false; NEAR_SECTORS];
    for f in found {
        match f {
            Found::Face(q, h) => {
                flat.push(q);
                heights.push(h);
            }
            Found::Near(k) => seen[k] = true,
        }
    }
    let (correlation, std, step, far) = noise_correlation(&flat, &heights, seed)?;
    let smoothing_mm = (correlation >= CORRELATION_SIGNIFICANCE * std)
        .then(|| smoothing_width(correlation, far))
        .flatten()
        .map(|w| w * step);
    let near_cover = seen.iter().filter(|s| **s).count() as f64 / NEAR_SECTORS as f64;
    Some(Smoothing {
        noise_correlation: correlation,
        noise_correlation_std: std,
        smoothing_mm,
        near_cover,
        in_std: smoothing_mm.is_some() && near_cover >= MIN_NEAR_COVER,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Plane;
    use nalgebra::Vector3;
    use rand_distr::{Distribution, Normal};

    /// A face z = 500 (normal +z) around a hole of radius 10 mm, its pixels' rays crossing it
    /// on a 0.2 mm grid, seen from 300 mm aside along −x (the near side is x < 0), with 10 µm
    /// of noise along the rays smoothed over `sigma_px` pixels (none: independent), and a ramp
    /// below the face within 0.3 mm inside the edge over the arc `ramp` (radians from the
    /// direction to the scanner, either way).
    fn face(sigma_px: f64, ramp: f64) -> (Vec<Point3<f64>>, PlaneFrame, Point3<f64>) {
        let n = 161;
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let noise = Normal::new(0.0, 0.01).unwrap();
        let white: Vec<f64> = (0..n * n).map(|_| noise.sample(&mut rng)).collect();
        let reach = (3.0 * sigma_px).ceil() as i64;
        let kernel: Vec<f64> = (-reach..=reach)
            .map(|k| (-0.5 * (k as f64 / sigma_px.max(1e-9)).powi(2)).exp())
            .collect();
        let at = |i: i64, j: i64| {
            white[(i.clamp(0, n as i64 - 1) * n as i64 + j.clamp(0, n as i64 - 1)) as usize]
        };
        let eye = Point3::new(-300.0, 0.0, 1200.0);
        let mut pts = Vec::new();
        for i in 0..n as i64 {
            for j in 0..n as i64 {
                let (x, y) = (0.2 * (i - 80) as f64, 0.2 * (j - 80) as f64);
                let r = x.hypot(y);
                let (mut sum, mut weight) = (0.0, 0.0);
                for (a, ka) in (-reach..=reach).zip(&kernel) {
                    for (b, kb) in (-reach..=reach).zip(&kernel) {
                        sum += ka * kb * at(i + a, j + b);
                        weight += ka * kb;
                    }
                }
                let off = y.atan2(-x).abs();
                // Each point on its pixel's ray, the height above the face along it.
                let node = Point3::new(x, y, 500.0);
                let on_ray = |h: f64| {
                    let u = (node - eye).normalize();
                    node - u * (h / -u.z)
                };
                if r >= 10.0 {
                    pts.push(on_ray(sum / weight));
                } else if r > 9.7 && off <= ramp {
                    pts.push(on_ray(-3.0 * (10.0 - r)));
                }
            }
        }
        let centre = Point3::new(0.0, 0.0, 500.0);
        let plane = Plane::through(&centre, &Vector3::z());
        (pts, PlaneFrame::new(plane, &centre, &eye), eye)
    }

    #[test]
    fn a_smoothed_face_with_a_ramp_all_along_its_near_side_is_smeared() {
        let half = std::f64::consts::FRAC_PI_2;
        let figures = (0.035, 0.2);
        let edge = |frame: &PlaneFrame| (frame.to_2d(&Point3::new(0.0, 0.0, 500.0)), 10.0);
        // Independent noise: no smoothing, whatever the near side shows.
        let (pts, frame, eye) = face(0.0, half);
        let s = smoothing(&pts, &frame, edge(&frame), figures, &eye, 1).unwrap();
        assert!(
            s.noise_correlation.abs() < 3.0 * s.noise_correlation_std,
            "{s:?}"
        );
        assert_eq!((s.smoothing_mm, s.in_std), (None, false), "{s:?}");
        assert_eq!(s.near_cover, 1.0);
        // Smoothed over a pixel: the width found (the autocorrelation's model, 0.2 mm) and,
        // with the ramp all along the near side, in the standard errors.
        let (pts, frame, eye) = face(1.0, half);
        let s = smoothing(&pts, &frame, edge(&frame), figures, &eye, 1).unwrap();
        let w = s.smoothing_mm.expect("a smoothing");
        assert!((w - 0.2).abs() < 0.05, "{s:?}");
        assert!(s.in_std, "{s:?}");
        // The ramp only over the middle third of the near side: not a smear.
        let (pts, frame, eye) = face(1.0, std::f64::consts::FRAC_PI_6);
        let s = smoothing(&pts, &frame, edge(&frame), figures, &eye, 1).unwrap();
        assert!(s.smoothing_mm.is_some() && !s.in_std, "{s:?}");
        assert!(s.near_cover < MIN_NEAR_COVER, "{s:?}");
    }

    #[test]
    fn the_smoothing_width_inverts_the_correlation_of_a_gaussian() {
        for sigma in [0.3, 0.7, 1.5] {
            let a = 1.0 / (4.0f64 * sigma * sigma);
            let c = 1.0 - (1.0 - (-a).exp()) / (1.0 - (-5.0 * a).exp());
            let w = smoothing_width(c, 5f64.sqrt()).unwrap();
            assert!((w - sigma).abs() < 1e-6, "{sigma}: {w}");
        }
        assert_eq!(smoothing_width(0.0, 2.0), None);
        assert_eq!(smoothing_width(-0.2, 2.0), None);
    }
}
