//! A rim that rolls off within the face band, where the lattice method misplaces the edge.
//!
//! The lattice method takes each face point where its ray crosses the face plane
//! ([`super::lattice`]). A point struck d below the face crosses the plane d tan θ from where it
//! lies, towards the scanner. On a sharp edge the face points near the edge lie on the plane;
//! on a rim that rolls off (a round, a chamfer) the band holds the roll-off's points down to the
//! band's depth, and the face points next to the edge lie below the plane on both sides of the
//! hole: the circle moves towards the scanner by about their depth × tan θ. Where the roll-off
//! goes deeper than the band the rim profile measures the axis instead ([`super::profile`]);
//! where the band (3.5 σ) holds the roll-off down to its foot — a small round under much noise
//! — nothing did: an independent simulator's 0.34 mm rounds at 0.1 mm noise, 0.19 mm spacing and
//! tilts to 35° were 31–71 µm off towards the scanner at 3–15 of their standard errors, with
//! every gate passed (docs/TUNING.md). The boundary method moves each face point along its ray
//! onto the rim's surface ([`super::rim_surface`]), which takes that depth out.
//!
//! The test: the band's points whose rays cross the plane within a spacing outside the edge lie
//! on the face (their median depth 0 ± √(π/2) σ/√n) beside a sharp edge, and below it on a
//! roll-off — a ring whose median depth lies significantly below the face, and which holds the
//! face's density of points (one that lost its points to mixing holds what else lies in the
//! band). The ring is taken where the rays cross the plane, as the lattice method takes them.
//! There the wall's top, seen going down from the edge on the side of the hole away from the
//! scanner, lies inside the circle (its rays cross the plane above the opening), and a point's
//! depth noise does not move it; orthogonally projected, that noise moves points across the
//! plane, towards the hole where it is deep, and next to the edge no face point lies inwards to
//! be pushed out by shallow noise: a sharp edge's ring read 0.2 σ deep at 40 µm noise and tilts
//! to 30°, the far half's deeper still with the wall's top (docs/TUNING.md).

use super::super::hole::PlaneFrame;
use super::quantile;
use nalgebra::{Point2, Point3};

/// Fewest ring points for a median depth.
const MIN_POINTS: usize = 20;

/// How many of its standard errors (√(π/2) σ/√n) the ring's median depth must lie below the
/// face.
const MIN_SIGNIFICANCE: f64 = 3.0;

/// The least density of the ring's points against the face's beyond it: a roll-off within the
/// band keeps its points there; a ring that lost them (mixed pixels at a depth jump, every one
/// on our simulator's scans: 13 % of the face's density) holds what else lies in the band.
const MIN_DENSITY: f64 = 0.5;

/// The roll-off seen in the face band next to the edge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandRollOff {
    /// Face-band points whose rays cross the plane within a spacing outside the edge.
    pub points: usize,
    /// Their median depth below the face plane (mm).
    pub depth_mm: f64,
    /// How far the lattice method's circle is taken to have moved towards the scanner (mm):
    /// the edge's face points lie at about twice the ring's median depth (the ring holds the
    /// roll-off from the face down to them), × tan θ.
    pub centre_shift_mm: f64,
}

/// The roll-off within the face band (points within `band_mm` of the plane) next to the edge
/// circle `(c, r)` (plane coordinates, mm) of `points` seen from `viewpoint`,
/// with depth noise `noise_mm` and point spacing `spacing_mm` on the face; None where the
/// ring's points do not lie significantly below the face (see the module docs).
pub fn band_roll_off(
    points: &[Point3<f64>],
    frame: &PlaneFrame,
    (c, r): (Point2<f64>, f64),
    (band_mm, noise_mm, spacing_mm): (f64, f64, f64),
    viewpoint: &Point3<f64>,
) -> Option<BandRollOff> {
    let centre = frame.to_3d(&c);
    let to_scanner = viewpoint - centre;
    let height = to_scanner.dot(&frame.plane.normal);
    let towards = frame.to_2d(viewpoint) - c;
    if height <= 0.0 || towards.norm() == 0.0 {
        return None;
    }
    let tan_view = towards.norm() / height;
    let (ring, face) = (
        (r, r + spacing_mm),
        (r + 3.0 * spacing_mm, r + 6.0 * spacing_mm),
    );
    let mut depths = Vec::new();
    let mut on_face = 0usize;
    for p in points {
        let depth = -frame.plane.signed_distance(p);
        if depth.abs() > band_mm {
            continue;
        }
        // Where its ray crosses the plane, as the lattice method takes it: free of the point's
        // depth noise, which moves its orthogonal projection across the plane.
        let Some(q) = frame
            .plane
            .intersect_ray(viewpoint, p)
            .map(|x| frame.to_2d(&x))
        else {
            continue;
        };
        let d = (q - c).norm();
        if d >= ring.0 && d < ring.1 {
            depths.push(depth);
        } else if d >= face.0 && d < face.1 {
            on_face += 1;
        }
    }
    let n = depths.len();
    // Points per mm² of the ring against the face's beyond it.
    let area = |(a, b): (f64, f64)| b * b - a * a;
    let density = n as f64 * area(face) / (on_face.max(1) as f64 * area(ring));
    if n < MIN_POINTS || density < MIN_DENSITY {
        return None;
    }
    depths.sort_by(f64::total_cmp);
    let depth_mm = quantile(&depths, 0.5);
    // The median of n normal values scatters by √(π/2) σ/√n.
    let std_mm = std::f64::consts::FRAC_PI_2.sqrt() * noise_mm / (n as f64).sqrt();
    (depth_mm > MIN_SIGNIFICANCE * std_mm).then_some(BandRollOff {
        points: n,
        depth_mm,
        centre_shift_mm: 2.0 * depth_mm * tan_view,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Plane;
    use nalgebra::Vector3;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    /// Points of a face z = 500 (normal +z) around a hole of radius 15.75 mm on a 0.2 mm grid,
    /// dropping by `drop(r)` mm below the face at r mm from the axis, with 0.1 mm depth noise;
    /// the frame (seen from 300 mm aside, 31° off the normal) and the viewpoint.
    fn face(drop: impl Fn(f64) -> f64) -> (Vec<Point3<f64>>, PlaneFrame, Point3<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let noise = Normal::new(0.0, 0.1).unwrap();
        let mut pts = Vec::new();
        for i in -120..=120 {
            for j in -120..=120 {
                let (x, y) = (0.2 * i as f64, 0.2 * j as f64);
                let r = x.hypot(y);
                if (15.75..22.0).contains(&r) {
                    pts.push(Point3::new(x, y, 500.0 - drop(r) + noise.sample(&mut rng)));
                }
            }
        }
        let plane = Plane::through(&Point3::new(0.0, 0.0, 500.0), &Vector3::z());
        let eye = Point3::new(-300.0, 0.0, 1000.0);
        (
            pts,
            PlaneFrame::new(plane, &Point3::new(0.0, 0.0, 500.0), &eye),
            eye,
        )
    }

    #[test]
    fn a_round_within_the_band_is_seen_and_a_sharp_edge_is_not() {
        // A 0.34 mm round (its foot at 15.75 mm) under 0.1 mm noise, the band 0.35 mm: the
        // ring just outside an edge found at 15.85 mm lies 0.1 to 0 mm below the face.
        let round = |r: f64| {
            let u = (16.09 - r).clamp(0.0, 0.34);
            0.34 - (0.34f64.powi(2) - u * u).sqrt()
        };
        let (pts, frame, eye) = face(round);
        let c = frame.to_2d(&Point3::new(0.0, 0.0, 500.0));
        let found = band_roll_off(&pts, &frame, (c, 15.85), (0.35, 0.1, 0.2), &eye)
            .expect("the round is seen");
        assert!(found.points > 100, "{found:?}");
        assert!((0.02..0.1).contains(&found.depth_mm), "{found:?}");
        // tan 31° = 0.6: the shift is 2 × depth × 0.6.
        assert!((found.centre_shift_mm - 1.2 * found.depth_mm).abs() < 1e-3);
        let (pts, frame, eye) = face(|_| 0.0);
        assert_eq!(
            band_roll_off(&pts, &frame, (c, 15.75), (0.35, 0.1, 0.2), &eye),
            None
        );
    }
}
