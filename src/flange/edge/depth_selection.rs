//! What selecting the roll-off's points by their observed depth does to the rim profile.
//!
//! The rim profile ([`super::profile`]) fits a point's distance from the axis against its depth
//! below the face, and takes the points of a range of depths. Depth is observed with noise, so
//! the points observed at a depth d are not a fair sample of the rim at d: by Tweedie's formula
//! a point observed at d lies, in expectation, σ² ∂ ln p/∂d shallower than observed (p the
//! density of the observed depths, σ the depth noise), and so was carried down by the noise
//! wherever the density falls with depth. The error lies along the point's ray; on a tilted ray
//! it also moves the point across the plane, inwards on the hole's side nearer the scanner and
//! outwards on the far side, and the profile, which runs in towards the axis with depth, moves
//! away from it. Where one side's rim ends (the scanner's incidence limit, a depth jump whose
//! pixels are lost) its density falls steeply where the others' does not, and the axis moved
//! towards that side: our simulator's 63 mm flange at 0.17 mm spacing with 70 µm noise, an
//! 0.85 mm round and every jump pixel flying, 41–57 µm off, a third of the scans beyond 3 of
//! their standard errors (docs/TUNING.md, session 45).
//!
//! This module gives each point the expected part of its residual: the density's slope from a
//! kernel over the depths of its sector of the circle ([`depth_offsets`]), shrunk by that
//! estimate's own noise; the rim's depth noise from the face's, grown as 1 / cos of the
//! incidence on the rim's surface ([`noise_gain`], the incidence from the profile's slope and
//! the ray), its level taken from the fit's residuals. The profile fitted with those parts
//! taken off has its axis where the noise model holds (that family: 18.5 µm mean), but not
//! where it does not (an independent simulator's noise that does not grow with incidence, edge
//! pixels lifted within the face band, sparse scans seen nearly face-on), so the profile keeps
//! its axis and puts how far the correction would move it into its standard errors.

use nalgebra::{Point3, Vector2, Vector3};
use rayon::prelude::*;

/// The kernel's reach, in noise σ.
const KERNEL_REACH_SIGMAS: f64 = 4.0;

/// Sectors of the circle whose points' depths make one density: the density changes round the
/// circle (one side's rim ends first), and a sector must hold enough points for its slope.
const DENSITY_SECTORS: usize = 12;

/// The least cosine of the incidence on the rim taken for its noise (66°): the noise is not
/// taken to grow more than 2.5-fold. How it grows is the scanner's; on an independent
/// simulator's scans whose noise does not grow with incidence at all, a model grown to 4-fold
/// (75°) moved centres further than it mended (docs/TUNING.md, session 45).
const MIN_COS_INCIDENCE: f64 = 0.4;

/// A point's ray as the face plane sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    /// The ray's direction in the plane over its component along the face normal (plane
    /// coordinates): how far a depth error δ moves the point across the plane, per δ.
    pub lean: Vector2<f64>,
    /// The cosine of the ray's angle to the face normal.
    pub along: f64,
}

impl Ray {
    /// The ray from `viewpoint` to `p`, against the face plane of `normal` and in-plane axes
    /// `e1`, `e2`.
    pub fn new(
        p: &Point3<f64>,
        viewpoint: &Point3<f64>,
        normal: &Vector3<f64>,
        (e1, e2): (&Vector3<f64>, &Vector3<f64>),
    ) -> Self {
        let ray = (p - viewpoint).normalize();
        let along = ray.dot(normal).abs().max(1e-9);
        Ray {
            lean: Vector2::new(ray.dot(e1), ray.dot(e2)) / along,
            along,
        }
    }

    /// Along the face normal: where the viewpoint is not known, depth errors are taken to move
    /// nothing across the plane (and the profile takes no offsets).
    pub fn normal() -> Self {
        Ray {
            lean: Vector2::zeros(),
            along: 1.0,
        }
    }
}

/// For each query (its angle about the axis, rad, and its observed depth, mm), σ² ∂ ln p/∂d at
/// its depth, σ = `noise_mm` the face's depth noise and p the density of the observed depths of
/// `density`'s points in its sector (angle and depth; face and roll-off points alike): the mean
/// depth about the query's under a Gaussian kernel of width σ, less the query's (mm; negative
/// where the density falls with depth). Each is shrunk by its own noise: with v = σ² Σk²/(Σk)²
/// the variance of a kernel mean over about as many points as the kernel weights count, the
/// offset is m² / (m² + v) × m, so that a sector too sparsely seen to show its slope gives
/// little.
pub fn depth_offsets(queries: &[(f64, f64)], density: &[(f64, f64)], noise_mm: f64) -> Vec<f64> {
    let sector = |a: f64| {
        let t = a.rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU;
        ((t * DENSITY_SECTORS as f64) as usize).min(DENSITY_SECTORS - 1)
    };
    let mut depths = vec![Vec::new(); DENSITY_SECTORS];
    for &(a, d) in density {
        depths[sector(a)].push(d);
    }
    for d in &mut depths {
        d.sort_by(f64::total_cmp);
    }
    let reach = KERNEL_REACH_SIGMAS * noise_mm;
    let two_var = 2.0 * noise_mm * noise_mm;
    queries
        .par_iter()
        .map(|&(angle, depth)| {
            let own = &depths[sector(angle)];
            let from = own.partition_point(|&d| d < depth - reach);
            let weighted = || {
                own[from..]
                    .iter()
                    .take_while(move |&&d| d <= depth + reach)
                    .map(move |&d| ((-(d - depth).powi(2) / two_var).exp(), d - depth))
            };
            let (w, w2, wd) = weighted().fold((0.0, 0.0, 0.0), |(w, w2, wd), (k, x)| {
                (w + k, w2 + k * k, wd + k * x)
            });
            if w <= 0.0 {
                return 0.0;
            }
            let mean = wd / w;
            // The kernel mean of depths spread about as wide as the kernel, over the kernel's
            // effective number of points.
            let var = noise_mm * noise_mm * w2 / (w * w);
            let m2 = mean * mean;
            if m2 > 0.0 {
                mean * m2 / (m2 + var)
            } else {
                0.0
            }
        })
        .collect()
}

/// The variance of a roll-off point's depth noise over the face's, where the noise along a ray
/// grows as 1 / cos of the incidence (σ₀ / cos θ, σ₀ the face's scatter about its plane): the
/// rim's surface there has the profile's `slope` dg/dd (distance from the axis per depth), the
/// ray `ray`, and a depth error moves the point's residual by `kappa` per mm (its radial lean
/// less the slope). The incidence's cosine is taken at least 0.4.
pub fn noise_gain(ray: &Ray, kappa: f64, slope: f64) -> f64 {
    let cos_incidence =
        (ray.along * kappa.abs() / (1.0 + slope * slope).sqrt()).max(MIN_COS_INCIDENCE);
    (ray.along / cos_incidence).powi(2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    #[test]
    fn where_the_true_depths_end_the_offsets_follow_tweedies_formula() {
        // True depths uniform on [0, 1] mm in one sector, none deeper, observed with 50 µm noise:
        // well above the end the density is flat (no offset); at the end itself the points
        // observed there lie, in expectation, about 0.8 σ shallower (the mean of a Gaussian
        // truncated at its middle: σ √(2/π)); past it, more.
        let noise = 0.05;
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let gauss = Normal::new(0.0, noise).unwrap();
        let density: Vec<(f64, f64)> = (0..200_000)
            .map(|i| (0.1, i as f64 / 200_000.0 + gauss.sample(&mut rng)))
            .collect();
        let got = depth_offsets(&[(0.1, 0.5), (0.1, 1.0), (0.1, 1.05)], &density, noise);
        assert!(got[0].abs() < 0.002, "flat: {:.4}", got[0]);
        // The kernel (width σ) smooths the density: σ² ∂ ln(p ∗ N(σ)) at the end is
        // −σ √(2/π) / √2 … of the order of half σ.
        assert!(
            (-0.8 * noise..=-0.3 * noise).contains(&got[1]),
            "at the end: {:.4}",
            got[1]
        );
        assert!(got[2] < got[1], "past the end: {:.4} {:.4}", got[2], got[1]);
    }

    #[test]
    fn a_sector_too_sparse_to_show_its_slope_gives_little_offset() {
        // Sectors of ten points of a flat density: the kernel mean about a point is noise. Were
        // it Gaussian with the variance v the shrinking takes, m² / (m² + v) × m would keep
        // E[z⁶ / (z² + 1)²] ≈ 0.47 of its mean square; more, and v is too small.
        let noise = 0.05;
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let gauss = Normal::new(0.0, 0.1).unwrap();
        let (mut raw2, mut got2) = (0.0, 0.0);
        for _ in 0..200 {
            let density: Vec<(f64, f64)> = (0..10)
                .map(|_| (0.1, 0.5 + gauss.sample(&mut rng)))
                .collect();
            let (w, wd) = density
                .iter()
                .filter(|(_, d)| (d - 0.5_f64).abs() <= KERNEL_REACH_SIGMAS * noise)
                .fold((0.0, 0.0), |(w, wd), &(_, d)| {
                    let k = (-(d - 0.5_f64).powi(2) / (2.0 * noise * noise)).exp();
                    (w + k, wd + k * (d - 0.5))
                });
            if w > 0.0 {
                raw2 += (wd / w).powi(2);
            }
            got2 += depth_offsets(&[(0.1, 0.5)], &density, noise)[0].powi(2);
        }
        assert!(
            got2 < 0.5 * raw2,
            "rms {:.4} against {:.4}",
            (got2 / 200.0).sqrt(),
            (raw2 / 200.0).sqrt()
        );
    }

    #[test]
    fn the_noise_grows_where_the_rim_turns_away_from_the_ray() {
        // Face-on (slope → ∞: the rim's top is the face) the gain is that of the ray's own
        // angle; where the rim is a wall seen at grazing incidence it is capped.
        let ray = Ray {
            lean: Vector2::new(0.0, 0.0),
            along: 1.0,
        };
        assert!((noise_gain(&ray, 1e6, -1e6) - 1.0).abs() < 1e-6);
        let wall = noise_gain(&ray, 0.0, 0.0);
        assert!((wall - 6.25).abs() < 1e-9, "{wall}");
        // A 45° chamfer seen along the normal: incidence 45°, twice the variance.
        let chamfer = noise_gain(&ray, 1.0, -1.0);
        assert!((chamfer - 2.0).abs() < 1e-9, "{chamfer}");
    }
}
