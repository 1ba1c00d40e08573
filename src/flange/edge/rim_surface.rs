//! The rim's surface pooled round the hole, and face points moved along their rays onto it.
//!
//! A scanner's depth noise moves each point along its own ray, and so across the face plane by
//! the noise × tan θ. The face band admits a point of a rounded or chamfered rim's roll-off only
//! where that noise lifted it into the band, and the same noise moved it along the in-plane view
//! direction towards the scanner, on both sides of the hole alike: the boundary's circle moved
//! towards the scanner by about that lift × sin θ (docs/TUNING.md, session 31). Every point's
//! ray is known where the viewpoint is, and so is, from all the points round the hole together,
//! the surface the rays struck: depth below the face against distance from the hole's axis
//! (the median depth of thin rings about the current centre, made non-increasing outwards). A
//! point moved along its ray to where the ray meets that surface keeps none of its own noise.
//!
//! Where the surface falls off a step within the ray's reach (a sharp edge's wall), the pooled
//! rings cannot resolve it: the point keeps its orthogonal projection, which is right for the
//! face beside a sharp edge and for the wall's top alike.
//!
//! Where the surface is tilted (the roll-off), the scanner samples it more densely in the plane
//! on the side of the hole whose rim faces it and more sparsely on the other: the sampling gap
//! between the band's innermost point and the band's edge scales by the factor
//! [`OnSurface::gap_factor`].

use nalgebra::{Point2, Point3, Vector2};

use super::super::hole::PlaneFrame;

/// Thin rings of the pooled surface per point spacing.
const RINGS_PER_SPACING: f64 = 8.0;

/// Fewest points for a ring's depth.
const MIN_RING_POINTS: usize = 5;

/// A point's true position lies within this many depth noise σ of it along its ray.
const RAY_REACH_SIGMAS: f64 = 4.0;

/// Depth given to radii inside the innermost ring seen (mm): nothing there (the hole).
const INSIDE_DEPTH_MM: f64 = 1e3;

/// The most the in-plane sampling of a tilted rim is taken to be thinner than the face's (a
/// surface seen nearly edge-on).
const MAX_GAP_FACTOR: f64 = 4.0;

/// Depth below the face plane (mm) against distance from the hole's axis (mm), pooled round the
/// hole.
#[derive(Debug, Clone)]
pub struct RimSurface {
    /// Plane coordinates of the axis (mm).
    center: Point2<f64>,
    /// Distance from the axis of the first ring's inner edge (mm).
    from_mm: f64,
    /// Width of a ring (mm).
    ring_mm: f64,
    /// Depth of each ring (mm): non-increasing outwards.
    depth_mm: Vec<f64>,
}

impl RimSurface {
    /// The surface of `points` (plane coordinates and depth below the face, mm) about `center`
    /// between the distances `(from, to)` (mm) from it, in rings of an eighth of the spacing
    /// `spacing_mm`: each ring's median depth, then the least-squares non-increasing fit to
    /// them (pooled adjacent violators, weighted by the rings' counts). Rings of fewer than 5
    /// points take the next ring outwards' depth; inside the innermost ring seen lies the hole.
    pub fn pooled(
        points: &[(Point2<f64>, f64)],
        center: Point2<f64>,
        (from, to): (f64, f64),
        spacing_mm: f64,
    ) -> Self {
        let ring_mm = spacing_mm / RINGS_PER_SPACING;
        let n = ((to - from) / ring_mm).ceil().max(1.0) as usize;
        let mut rings: Vec<Vec<f64>> = vec![Vec::new(); n];
        for (q, d) in points {
            let r = (q - center).norm();
            if r >= from && r < to {
                rings[(((r - from) / ring_mm) as usize).min(n - 1)].push(*d);
            }
        }
        // (depth, weight, first ring, last ring) of the pooled blocks.
        let mut blocks: Vec<(f64, f64, usize, usize)> = Vec::new();
        for (i, ring) in rings.iter_mut().enumerate() {
            if ring.len() < MIN_RING_POINTS {
                continue;
            }
            ring.sort_by(f64::total_cmp);
            blocks.push((ring[ring.len() / 2], ring.len() as f64, i, i));
            while let [.., (d1, w1, first, _), (d2, w2, _, last)] = blocks[..] {
                if d1 >= d2 {
                    break;
                }
                blocks.truncate(blocks.len() - 2);
                blocks.push(((d1 * w1 + d2 * w2) / (w1 + w2), w1 + w2, first, last));
            }
        }
        let mut depth_mm = vec![f64::NAN; n];
        for &(d, _, first, last) in &blocks {
            depth_mm[first..=last].fill(d);
        }
        let seen = depth_mm.iter().position(|d| !d.is_nan()).unwrap_or(n);
        depth_mm[..seen].fill(INSIDE_DEPTH_MM);
        let mut outer = 0.0;
        for d in depth_mm.iter_mut().rev() {
            if d.is_nan() {
                *d = outer;
            }
            outer = *d;
        }
        RimSurface {
            center,
            from_mm: from,
            ring_mm,
            depth_mm,
        }
    }

    /// Depth below the face (mm) at `r` mm from the axis: linear between the rings' middles.
    pub fn depth_at(&self, r: f64) -> f64 {
        if r < self.from_mm {
            return INSIDE_DEPTH_MM;
        }
        let x = (r - self.from_mm) / self.ring_mm - 0.5;
        let last = self.depth_mm.len() - 1;
        if x <= 0.0 {
            return self.depth_mm[0];
        }
        let i = x.floor() as usize;
        if i >= last {
            return self.depth_mm[last];
        }
        let f = x - i as f64;
        self.depth_mm[i] * (1.0 - f) + self.depth_mm[i + 1] * f
    }

    /// Where the ray of `point` meets the surface within reach of its depth noise `noise_mm`
    /// (σ along the face normal), or None where it meets none there or the surface falls off
    /// a step within that reach (see the module docs).
    pub fn onto(&self, point: &RayPoint, noise_mm: f64) -> Option<OnSurface> {
        if noise_mm <= 0.0 {
            return None;
        }
        let reach = RAY_REACH_SIGMAS * noise_mm;
        let at = |t: f64| point.q + point.along * (t - point.depth);
        // How far the surface lies below the ray's point at depth t.
        let below = |t: f64| self.depth_at((at(t) - self.center).norm()) - t;
        let (mut lo, mut hi) = (point.depth - reach, point.depth + reach);
        let (b_lo, b_hi) = (below(lo), below(hi));
        // A surface whose depth changes along the reach by more than the ray's own is a step.
        let step = ((b_lo + lo) - (b_hi + hi)).abs() > hi - lo;
        if step || b_lo.signum() == b_hi.signum() {
            return None;
        }
        // Bisection to a thousandth of a micrometre of depth.
        while hi - lo > 1e-6 {
            let mid = 0.5 * (lo + hi);
            if below(mid).signum() == b_lo.signum() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let q = at(0.5 * (lo + hi));
        let r = (q - self.center).norm();
        let outward = (q - self.center) / r;
        // The surface's slope d(depth)/d(distance from the axis), just outside the point.
        let slope =
            (self.depth_at(r + 2.0 * self.ring_mm) - self.depth_at(r)) / (2.0 * self.ring_mm);
        // In-plane density of a surface of that slope against the flat face's, seen along the
        // ray: |r·n| / (|n·N| |r·N|) = |1 − slope (along · outward)|.
        let thinning = 1.0 - slope * point.along.dot(&outward);
        Some(OnSurface {
            q,
            gap_factor: if thinning > 1.0 / MAX_GAP_FACTOR {
                1.0 / thinning
            } else {
                MAX_GAP_FACTOR
            },
        })
    }
}

/// A point with its ray, in plane coordinates.
#[derive(Debug, Clone, Copy)]
pub struct RayPoint {
    /// Its orthogonal projection (plane coordinates, mm).
    pub q: Point2<f64>,
    /// Its depth below the face plane (mm).
    pub depth: f64,
    /// How far its ray moves across the plane per mm of depth (plane coordinates).
    pub along: Vector2<f64>,
}

impl RayPoint {
    /// `p` (scanner frame) seen from `viewpoint`, or None where its ray runs within about 3° of
    /// the plane.
    pub fn new(frame: &PlaneFrame, p: &Point3<f64>, viewpoint: &Point3<f64>) -> Option<Self> {
        let ray = (p - viewpoint).normalize();
        let down = -ray.dot(&frame.plane.normal);
        (down > 0.05).then(|| RayPoint {
            q: frame.to_2d(p),
            depth: -frame.plane.signed_distance(p),
            along: Vector2::new(ray.dot(&frame.e1), ray.dot(&frame.e2)) / down,
        })
    }
}

/// A point moved along its ray onto the pooled surface.
#[derive(Debug, Clone, Copy)]
pub struct OnSurface {
    /// Where its ray meets the surface, projected onto the face plane (plane coordinates, mm).
    pub q: Point2<f64>,
    /// The in-plane sampling gap there against the flat face's (1 on the face).
    pub gap_factor: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Plane;
    use nalgebra::Vector3;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    /// Depth (mm) of a rim rounded with radius 0.5 mm into a hole of radius 15.75 mm at `r` mm
    /// from the axis (down to the wall at 0.5 mm).
    fn rounded(r: f64) -> f64 {
        let u = (16.25 - r).clamp(0.0, 0.5);
        0.5 - (0.25 - u * u).sqrt()
    }

    /// The face z = 500 (normal +z, towards the scanner) seen from 150 mm aside and 700 mm
    /// above (12° off its normal), and that viewpoint.
    fn seen_aside() -> (PlaneFrame, Point3<f64>) {
        let plane = Plane::through(&Point3::new(0.0, 0.0, 500.0), &Vector3::z());
        let eye = Point3::new(-150.0, 0.0, 1200.0);
        (
            PlaneFrame::new(plane, &Point3::new(0.0, 0.0, 500.0), &eye),
            eye,
        )
    }

    #[test]
    fn rim_points_go_back_along_their_rays_to_the_surface() {
        // A rounded rim seen 12° off its normal, 20 µm depth noise along each ray: moved onto
        // the pooled surface, the points lie far closer to where their rays struck it than
        // their orthogonal projections (0.3 against 4.2 µm RMS), and their errors average out.
        let (frame, eye) = seen_aside();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let noise = Normal::new(0.0, 0.02).unwrap();
        let (mut truth, mut cloud) = (Vec::new(), Vec::new());
        for i in 0..4000 {
            let t = std::f64::consts::TAU * i as f64 / 4000.0;
            for k in 0..12 {
                let r = 15.9 + 0.05 * k as f64 + 0.013 * (i % 7) as f64;
                let p = Point3::new(r * t.cos(), r * t.sin(), 500.0 - rounded(r));
                let ray = (p - eye).normalize();
                truth.push(p);
                cloud.push(p + ray * noise.sample(&mut rng));
            }
        }
        let rays: Vec<RayPoint> = cloud
            .iter()
            .map(|p| RayPoint::new(&frame, p, &eye).unwrap())
            .collect();
        let pooled: Vec<_> = rays.iter().map(|p| (p.q, p.depth)).collect();
        let c = frame.to_2d(&Point3::new(0.0, 0.0, 500.0));
        let surface = RimSurface::pooled(&pooled, c, (15.5, 16.8), 0.1);
        let (mut moved, mut err_sum, mut orth_sq, mut sq) = (0, Vector2::zeros(), 0.0, 0.0);
        for (p, t) in rays.iter().zip(&truth) {
            if let Some(on) = surface.onto(p, 0.02) {
                let e = on.q - frame.to_2d(t);
                moved += 1;
                err_sum += e;
                sq += e.norm_squared();
                orth_sq += (p.q - frame.to_2d(t)).norm_squared();
            }
        }
        assert!(
            moved > cloud.len() * 9 / 10,
            "{moved} of {} moved",
            cloud.len()
        );
        let (rms, orth_rms) = ((sq / moved as f64).sqrt(), (orth_sq / moved as f64).sqrt());
        let mean = err_sum / moved as f64;
        assert!(
            rms < 0.2 * orth_rms,
            "rms {rms:.4} against {orth_rms:.4} mm orthogonally"
        );
        assert!(mean.norm() < 0.0005, "mean error {mean:?} mm");
    }

    #[test]
    fn a_step_keeps_the_orthogonal_projection() {
        // A sharp edge: the face down to r = 15.75, then the wall to 1 mm; a face point just
        // outside the edge is not moved along its ray into the step, one farther out is.
        let (frame, eye) = seen_aside();
        let mut pooled = Vec::new();
        for i in 0..2000 {
            let t = std::f64::consts::TAU * i as f64 / 2000.0;
            let q = |r: f64| frame.to_2d(&Point3::new(r * t.cos(), r * t.sin(), 500.0));
            for k in 0..20 {
                pooled.push((q(15.76 + 0.05 * k as f64), 0.0));
            }
            for k in 0..10 {
                pooled.push((q(15.75), 0.1 * k as f64));
            }
        }
        let c = frame.to_2d(&Point3::new(0.0, 0.0, 500.0));
        let surface = RimSurface::pooled(&pooled, c, (15.0, 17.0), 0.1);
        for r in [15.752, 15.76] {
            let p = RayPoint::new(&frame, &Point3::new(-r, 0.0, 499.99), &eye).unwrap();
            assert!(surface.onto(&p, 0.02).is_none(), "moved at r = {r}");
        }
        let far = RayPoint::new(&frame, &Point3::new(-16.5, 0.0, 499.99), &eye).unwrap();
        let on = surface.onto(&far, 0.02).expect("the face is a surface");
        assert!((on.q - far.q).norm() > 0.0 && on.gap_factor == 1.0);
        assert!((frame.to_3d(&on.q) - Point3::new(-16.5, 0.0, 500.0)).norm() < 0.005);
    }
}
