//! What a scan shows about how it was taken, and so which edge method it supports.
//!
//! A structured-light scanner measures along the ray of each pixel, so its depth noise moves
//! every point along that ray. Projected along the rays from the right viewpoint onto the face
//! plane, the points fall back onto the pixel lattice exactly; projected orthogonally (or along
//! the rays of a wrong viewpoint) the noise smears them across it. The lattice's sharpness is
//! measured by second differences: for a face point p and its nearest neighbour q, a regular
//! lattice has a point at 2q − p; the distance from there to the nearest point, in spacings, is
//! 0 for a perfect lattice, about √6 × the lateral noise for a smeared one, and large for clouds
//! without a lattice (resampled, merged from two cameras). Its 80th percentile is the misfit:
//! two merged lattices line up by chance in patches where their offset is small, which a median
//! would count as a lattice. Comparing it along
//! the viewpoint's rays and orthogonally confirms or contradicts the viewpoint; no scanner
//! metadata is needed. Points behind the face seen through the opening show whether the hole
//! was open to the scanner (a full export) or cut away (a face-only export).

use super::hole::PlaneFrame;
use crate::spatial::Tree;
use nalgebra::{Point2, Point3};
use serde::{Deserialize, Serialize};

/// How the scan relates to the viewpoint it is assumed to be seen from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ViewpointCheck {
    /// The rays from the viewpoint put the points on a sharper lattice than orthogonal
    /// projection does: the scan was seen from there.
    Confirmed,
    /// They put them on a blurrier one: the scan was not seen from there.
    Contradicted,
    /// The two are alike (a face seen nearly straight on, or no lattice): no verdict.
    Unclear,
}

/// The evidence gathered from one scan.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Evidence {
    /// Lattice misfit along the viewpoint's rays: 80th percentile of the second-difference
    /// distance in spacings (0 for a perfect lattice); `None` when too few face points.
    pub lattice_ray: Option<f64>,
    /// The same for orthogonal projection.
    pub lattice_orthogonal: Option<f64>,
    /// Whether the scan shows a regular lattice at all (a misfit under 0.15 spacing either way).
    pub lattice: bool,
    /// The viewpoint's verdict.
    pub viewpoint: ViewpointCheck,
    /// Points behind the face whose rays cross the face plane well inside the hole (at least
    /// four spacings inside the coarse edge): the hole bottom, its wall, the robot behind.
    pub seen_through: usize,
}

/// A lattice misfit below this (in spacings) counts as a regular lattice.
const LATTICE_MISFIT: f64 = 0.15;

/// The lattice misfit (spacings) that rounding every coordinate to `step_mm` causes by itself on
/// a lattice of `spacing_mm`: each point moves by a uniform error of σ = step/√12 per axis, a
/// second difference combines three points (σ√6 per axis), and the 80th percentile of the
/// length of such a 2D error is √(−2 ln 0.2) ≈ 1.79 times that: about 1.27 × step / spacing.
pub fn rounding_misfit(step_mm: f64, spacing_mm: f64) -> f64 {
    let sigma = step_mm / 12f64.sqrt();
    (-2.0 * 0.2f64.ln()).sqrt() * 6f64.sqrt() * sigma / spacing_mm
}

/// Whether rounding the coordinates to `step_mm` alone would blur a true lattice of
/// `spacing_mm` past the lattice misfit limit (a step above about 0.12 spacing). A lattice
/// measured sharper than that is the rounding's own regular pattern against the scanner's
/// (aliasing: rounded to 0.1 mm, a 0.12 mm lattice measured as sharp as 0.00001 spacing in one
/// simulated scan), not a pixel lattice the lattice method could stand on.
pub fn rounding_hides_lattice(step_mm: f64, spacing_mm: f64) -> bool {
    rounding_misfit(step_mm, spacing_mm) >= LATTICE_MISFIT
}

/// The 80th percentile of the second-difference misfit (in spacings `s`) of the 2D points
/// `pts`, sampling every point up to 3000.
fn lattice_misfit(pts: &[Point2<f64>], s: f64) -> Option<f64> {
    if pts.len() < 50 {
        return None;
    }
    let tree = Tree::new(&pts.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>());
    let step = (pts.len() / 3000).max(1);
    let mut misfit: Vec<f64> = pts
        .iter()
        .step_by(step)
        .filter_map(|p| {
            let nn = tree.nearest(&[p.x, p.y], 2);
            let &(j, d) = nn.get(1)?;
            if d <= 0.0 || d > 3.0 * s {
                return None;
            }
            let q = pts[j] + (pts[j] - p);
            let found = tree.nearest(&[q.x, q.y], 1);
            found.first().map(|&(_, e)| e / s)
        })
        .collect();
    if misfit.len() < 30 {
        return None;
    }
    misfit.sort_by(f64::total_cmp);
    Some(misfit[misfit.len() * 4 / 5])
}

/// Gathers the evidence of `points` about the face plane of `frame`, for the viewpoint
/// `viewpoint`, face band `band_mm`, spacing `spacing_mm` and the coarse hole `coarse`
/// (centre in plane coordinates, radius, mm).
pub fn gather(
    points: &[Point3<f64>],
    frame: &PlaneFrame,
    viewpoint: &Point3<f64>,
    band_mm: f64,
    spacing_mm: f64,
    coarse: (Point2<f64>, f64),
) -> Evidence {
    let (c0, r0) = coarse;
    let s = spacing_mm;
    let plane = frame.plane;
    // Solid face just outside the edge: from 2 to 12 spacings beyond it.
    let annulus = |q: &Point2<f64>| {
        let r = (q - c0).norm();
        r >= r0 + 2.0 * s && r <= r0 + 12.0 * s
    };
    let mut ray = Vec::new();
    let mut ortho = Vec::new();
    let mut seen_ray = 0usize;
    let mut seen_ortho = 0usize;
    for p in points {
        let h = plane.signed_distance(p);
        let q_ray = plane.intersect_ray(viewpoint, p).map(|x| frame.to_2d(&x));
        let q_ortho = frame.to_2d(p);
        if h.abs() <= band_mm {
            if annulus(&q_ortho) {
                ortho.push(q_ortho);
            }
            if let Some(q) = q_ray.filter(|q| annulus(q)) {
                ray.push(q);
            }
        } else if h < -band_mm {
            let inside = |q: &Point2<f64>| (q - c0).norm() < r0 - 4.0 * s;
            seen_ortho += usize::from(inside(&q_ortho));
            seen_ray += usize::from(q_ray.is_some_and(|q| inside(&q)));
        }
    }
    let (lattice_ray, lattice_orthogonal) =
        rayon::join(|| lattice_misfit(&ray, s), || lattice_misfit(&ortho, s));
    let lattice = lattice_ray
        .into_iter()
        .chain(lattice_orthogonal)
        .any(|m| m < LATTICE_MISFIT);
    let viewpoint = match (lattice_ray, lattice_orthogonal) {
        (Some(r), Some(o)) if lattice && (r <= 0.7 * o || r <= 0.01) => ViewpointCheck::Confirmed,
        (Some(r), Some(o)) if lattice && r >= 1.3 * o && r > 0.01 => ViewpointCheck::Contradicted,
        (None, Some(o)) if o < LATTICE_MISFIT => ViewpointCheck::Contradicted,
        _ => ViewpointCheck::Unclear,
    };
    Evidence {
        lattice_ray,
        lattice_orthogonal,
        lattice,
        viewpoint,
        seen_through: if viewpoint == ViewpointCheck::Contradicted {
            seen_ortho
        } else {
            seen_ray
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// The misfit a lattice measures with independent uniform errors of width `step` per axis
    /// (the rounding's error, without its aliasing), against [`rounding_misfit`]'s formula.
    #[test]
    fn the_rounding_misfit_is_what_uniform_errors_of_its_width_give() {
        let s = 0.12;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for step in [0.01, 0.02, 0.04] {
            let mut pts = Vec::new();
            for i in 0..150 {
                for j in 0..150 {
                    let mut e = || (rng.random::<f64>() - 0.5) * step;
                    pts.push(Point2::new(i as f64 * s + e(), j as f64 * s + e()));
                }
            }
            let measured = lattice_misfit(&pts, s).unwrap();
            let predicted = rounding_misfit(step, s);
            println!("step {step}: measured {measured:.4}, predicted {predicted:.4}");
            assert!(
                (measured / predicted - 1.0).abs() < 0.15,
                "step {step}: measured {measured:.4}, predicted {predicted:.4}"
            );
        }
        // The limit it sets: a step of 0.12 spacing, about.
        assert!(!rounding_hides_lattice(0.11 * s, s));
        assert!(rounding_hides_lattice(0.125 * s, s));
    }
}
