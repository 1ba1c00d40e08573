//! A lip: the face's own pixels at the edge lifted above the face band.
//!
//! A structured-light scanner may pull the pixels on the near surface of a depth jump towards
//! itself (the decoded pattern smeared across the jump): along the hole's edge the face's last
//! pixels then lie above the face, each on its own ray. Where that lift exceeds the face band
//! (3.5 σ: a 32 µm lip at 6 µm noise), the band loses the edge's own pixels wherever the edge is
//! a depth jump — mostly on the side of the hole nearer the scanner, where the face runs into
//! the hole's bottom, not into a wall it sees — and both edge methods put that side a pixel out:
//! an independent simulator's 63 mm flange at 0.2 mm spacing was 16–20 µm off towards the
//! scanner at 6–8 of its standard errors, every gate passed (docs/TUNING.md).
//!
//! Nothing of a bare flange lies above its face at the hole, so points just above the band
//! there are the face's, lifted (or an outlier, as anywhere on the face). The test: the points
//! within a millimetre above the band that lie within two spacings of the edge circle, against
//! the rate of such points on the face beyond it. Where the ring holds significantly more
//! (five Poisson standard errors, and at least `MIN_POINTS`) and their median height lies at
//! least σ above the band — a level of its own, not a tail of noise (which beyond the band's
//! 3.5 σ has its median 0.2 σ further out; a real scan's edge, noisier than its face, showed 27
//! such points a median 0.3 σ beyond the band) — they are the lip, and points up to the face
//! band's width above their median height count as face points at the edge.

use super::super::hole::PlaneFrame;
use super::profile::ROLL_OFF_MAX_MM;
use super::quantile;
use nalgebra::{Point2, Point3};

/// Fewest lifted points for a lip.
const MIN_POINTS: usize = 20;

/// How many Poisson standard errors of the face's own rate the ring's count must exceed it by.
const MIN_SIGNIFICANCE: f64 = 5.0;

/// The lifted pixels seen at the edge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lip {
    /// Points within [`ROLL_OFF_MAX_MM`] above the face band within two spacings of the edge.
    pub points: usize,
    /// How many such points the face's own rate beyond the edge gives that ring.
    pub expected: f64,
    /// Their median height above the face plane (mm).
    pub height_mm: f64,
    /// Points up to this height above the face plane count as face points near the edge (mm):
    /// the median height and the face band's width above it.
    pub ceiling_mm: f64,
}

/// The lip of `points` at the edge circle `(c, r)` (plane coordinates of `frame`, mm), with
/// face band `band_mm`, depth noise `noise_mm` and point spacing `spacing_mm`; None where the
/// ring holds no more points above the band than the face does, or no level of their own above
/// it (see the module docs).
pub fn edge_lip(
    points: &[Point3<f64>],
    frame: &PlaneFrame,
    (c, r): (Point2<f64>, f64),
    (band_mm, noise_mm, spacing_mm): (f64, f64, f64),
) -> Option<Lip> {
    let s = spacing_mm;
    let (ring, face) = ((r - 2.0 * s, r + 2.0 * s), (r + 3.0 * s, r + 10.0 * s));
    let mut heights = Vec::new();
    let mut on_face = 0usize;
    for p in points {
        let h = frame.plane.signed_distance(p);
        if h <= band_mm || h > band_mm + ROLL_OFF_MAX_MM {
            continue;
        }
        let d = (frame.to_2d(p) - c).norm();
        if d >= ring.0 && d < ring.1 {
            heights.push(h);
        } else if d >= face.0 && d < face.1 {
            on_face += 1;
        }
    }
    let area = |(a, b): (f64, f64)| b * b - a.max(0.0).powi(2);
    let expected = on_face as f64 * area(ring) / area(face);
    let n = heights.len();
    if n < MIN_POINTS || (n as f64) < expected + MIN_SIGNIFICANCE * (expected + 1.0).sqrt() {
        return None;
    }
    heights.sort_by(f64::total_cmp);
    let height_mm = quantile(&heights, 0.5);
    if height_mm < band_mm + noise_mm {
        return None;
    }
    Some(Lip {
        points: n,
        expected,
        height_mm,
        ceiling_mm: height_mm + band_mm,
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

    /// A face z = 500 (normal +z) around a hole of radius 20 mm on a 0.2 mm grid with 6 µm
    /// noise, with its points within `lip_width` mm outside the edge lifted by `lip` mm, and
    /// an outlier 0.3 mm above the face every 50th point.
    fn face(lip: f64, lip_width: f64) -> (Vec<Point3<f64>>, PlaneFrame) {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let noise = Normal::new(0.0, 0.006).unwrap();
        let mut pts = Vec::new();
        for i in -130..=130 {
            for j in -130..=130 {
                let (x, y) = (0.2 * i as f64, 0.2 * j as f64);
                let r = x.hypot(y);
                if r >= 20.0 {
                    let mut z = 500.0 + noise.sample(&mut rng);
                    if r < 20.0 + lip_width {
                        z += lip;
                    }
                    if (i * 261 + j) % 50 == 0 {
                        z += 0.3;
                    }
                    pts.push(Point3::new(x, y, z));
                }
            }
        }
        let centre = Point3::new(0.0, 0.0, 500.0);
        let plane = Plane::through(&centre, &Vector3::z());
        let eye = Point3::new(-200.0, 0.0, 1200.0);
        (pts, PlaneFrame::new(plane, &centre, &eye))
    }

    #[test]
    fn lifted_edge_pixels_are_a_lip_and_the_faces_outliers_are_not() {
        let band = 3.5 * 0.006;
        let (pts, frame) = face(0.032, 0.1);
        let c = frame.to_2d(&Point3::new(0.0, 0.0, 500.0));
        let lip = edge_lip(&pts, &frame, (c, 20.05), (band, 0.006, 0.2)).expect("a lip");
        // About a half of the 628 edge pixels are within 0.1 mm of the edge.
        assert!(lip.points > 150, "{lip:?}");
        assert!((lip.height_mm - 0.032).abs() < 0.004, "{lip:?}");
        assert!((lip.ceiling_mm - lip.height_mm - band).abs() < 1e-12);
        // The outliers alone (every 50th point, within the ring as on the face) are no lip.
        let (pts, frame) = face(0.0, 0.0);
        assert_eq!(edge_lip(&pts, &frame, (c, 20.05), (band, 0.006, 0.2)), None);
        // Nor is a lift to the band's edge: the band keeps most of those pixels, and the ones
        // it loses are the noise's tail.
        let (pts, frame) = face(band, 0.1);
        assert_eq!(edge_lip(&pts, &frame, (c, 20.05), (band, 0.006, 0.2)), None);
    }
}
