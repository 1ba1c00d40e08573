//! The bolt-hole pattern of a known flange on a face: evidence that a plane with a centring
//! hole is the flange face and not another part with a hole of that size, and the pattern's roll
//! about the face normal (modulo its symmetry).
//!
//! The pattern (ISO 9409-1: `bolt_count` holes of the thread's diameter, evenly spaced on the
//! pitch circle) is laid over the face's occupancy grid about the centring hole's centre at
//! every roll a quarter cell of arc apart. A bolt hole is *judged* where the ring just outside
//! its nominal diameter is face, and *found* where, besides, its inside holds no face points
//! out to the bore of a tapped hole ([`FlangeSpec::bolt_bore_diameter_mm`], the thread's minor
//! diameter: a tapped M6 hole shows 5 mm, not 6). The roll kept is the
//! middle of those at which the most holes are empty.

use super::edge::boundary::innermost;
use super::hole::Occupancy;
use super::iso9409::FlangeSpec;
use nalgebra::{Point2, Vector2};
use std::f64::consts::TAU;

/// The bolt holes of a flange's pattern seen on a face.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BoltPattern {
    /// Bolt holes in the pattern.
    pub expected: usize,
    /// Of them, those with face all round (where a hole can be told from a gap in the scan).
    pub judged: usize,
    /// Of the judged, those found empty where the pattern puts them.
    pub found: usize,
    /// The pattern's roll (deg) in the face's plane coordinates, from their first axis towards
    /// the second: the first bolt hole's angle less its nominal angle, in [0, 360 / expected).
    pub roll_deg: f64,
}

/// The pattern of `spec` about `center` (plane coordinates, mm) on `grid`; `None` when a bolt
/// hole is too small against the grid's cells to be judged (radius under 2.5 cells).
pub fn find_bolt_pattern(
    grid: &Occupancy,
    center: &Point2<f64>,
    spec: &FlangeSpec,
) -> Option<BoltPattern> {
    let cell = grid.cell_mm();
    let hole_r = spec.bolt_diameter_mm / 2.0;
    let pitch_r = spec.pitch_circle_mm / 2.0;
    if spec.bolt_count == 0 || hole_r < 2.5 * cell {
        return None;
    }
    let directions = |n: usize| -> Vec<Vector2<f64>> {
        (0..n)
            .map(|k| {
                let a = k as f64 * TAU / n as f64;
                Vector2::new(a.cos(), a.sin())
            })
            .collect()
    };
    let (d8, d16) = (directions(8), directions(16));
    let inner = spec.bolt_bore_diameter_mm() / 2.0 - 1.5 * cell;
    let inside = [0.0, 0.5 * inner, inner];
    let around = [hole_r + 1.5 * cell, hole_r + 2.5 * cell];
    // (emptiness of the inside, judged) of each hole at roll `phi`.
    let holes_at = |phi: f64| -> Vec<(f64, bool)> {
        spec.bolt_angles_rad()
            .iter()
            .map(|a| {
                let at = center + Vector2::new((a + phi).cos(), (a + phi).sin()) * pitch_r;
                let judged = grid.fill(&at, &around, &d16) >= 0.5;
                (1.0 - grid.fill(&at, &inside, &d8), judged)
            })
            .collect()
    };
    let symmetry = TAU / spec.bolt_count as f64;
    let steps = ((symmetry * pitch_r / (0.25 * cell)).ceil() as usize).max(8);
    let scores: Vec<f64> = (0..steps)
        .map(|k| {
            holes_at(k as f64 * symmetry / steps as f64)
                .iter()
                .filter(|h| h.1)
                .map(|h| h.0)
                .sum()
        })
        .collect();
    let best = scores.iter().copied().fold(f64::MIN, f64::max);
    // The middle of the best rolls: the mean of their directions on the pattern's circle.
    let mean = scores
        .iter()
        .enumerate()
        .filter(|(_, &s)| s >= best - 1e-9)
        .fold(Vector2::zeros(), |acc: Vector2<f64>, (k, _)| {
            let a = k as f64 / steps as f64 * TAU;
            acc + Vector2::new(a.cos(), a.sin())
        });
    let phi = mean.y.atan2(mean.x).rem_euclid(TAU) / TAU * symmetry;
    let holes = holes_at(phi);
    Some(BoltPattern {
        expected: spec.bolt_count,
        judged: holes.iter().filter(|h| h.1).count(),
        found: holes.iter().filter(|h| h.1 && h.0 >= 0.9).count(),
        roll_deg: phi.to_degrees(),
    })
}

/// The pattern's roll refined from the bolt holes' own centres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RefinedRoll {
    /// The roll (deg, as [`BoltPattern::roll_deg`]), in [0, 360 / bolts).
    pub roll_deg: f64,
    /// Its standard error (deg) from the scatter of the holes' angles; `None` with fewer than
    /// two holes fitted.
    pub roll_std_deg: Option<f64>,
    /// Bolt holes whose centres were fitted.
    pub holes: usize,
}

/// The roll of the pattern of `spec` about the TCP `center` (plane coordinates, mm), refined
/// from the face points `face` (plane coordinates) around each bolt hole where the coarse
/// pattern (`coarse_roll_deg`) puts one: the innermost face point of each of 24 bins about the
/// hole is a boundary sample, a circle fitted to them (geometric, Huber weights of 0.3
/// spacing `s`) gives the hole's centre, and the roll is the mean of the holes' angular offsets
/// from their nominal angles. Holes with fewer than 12 samples, or whose fitted radius is below
/// three quarters of the nominal or above it by more than a rounded rim's width
/// ([`super::quality::MAX_RIM_MM`]), are left out. `None` when no hole could be fitted.
pub fn refine_roll(
    face: impl IntoIterator<Item = Point2<f64>>,
    center: &Point2<f64>,
    spec: &FlangeSpec,
    coarse_roll_deg: f64,
    s: f64,
) -> Option<RefinedRoll> {
    const BINS: usize = 24;
    let hole_r = spec.bolt_diameter_mm / 2.0;
    let pitch_r = spec.pitch_circle_mm / 2.0;
    let reach = hole_r + 3.0 * s;
    let symmetry = TAU / spec.bolt_count as f64;
    let coarse = coarse_roll_deg.to_radians();
    // Only the annulus of the pitch circle holds the holes' surroundings.
    let annulus: Vec<Point2<f64>> = face
        .into_iter()
        .filter(|q| ((q - center).norm() - pitch_r).abs() <= reach)
        .collect();
    let mut offsets = Vec::new();
    for a in spec.bolt_angles_rad() {
        let mut at = center + Vector2::new((a + coarse).cos(), (a + coarse).sin()) * pitch_r;
        let mut fitted = None;
        for _ in 0..2 {
            let samples: Vec<nalgebra::Point3<f64>> =
                innermost(&annulus, &at, (0.5 * hole_r, reach), BINS, 0.0)
                    .into_iter()
                    .map(|i| nalgebra::Point3::new(annulus[i].x, annulus[i].y, 0.0))
                    .collect();
            if samples.len() < 12 {
                fitted = None;
                break;
            }
            let start = crate::geometry::Circle3 {
                center: nalgebra::Point3::new(at.x, at.y, 0.0),
                normal: nalgebra::Vector3::z(),
                radius_mm: hole_r,
            };
            fitted = crate::geometry::fit_circle_geometric(&samples, Some(start), Some(0.3 * s))
                .filter(|f| {
                    (0.75 * hole_r..=hole_r + super::quality::MAX_RIM_MM)
                        .contains(&f.circle.radius_mm)
                });
            let Some(f) = &fitted else { break };
            at = Point2::new(f.circle.center.x, f.circle.center.y);
        }
        if fitted.is_some() {
            let d = at - center;
            let offset = d.y.atan2(d.x) - a - coarse;
            // Wrapped into (−π, π]: the hole's offset from where the coarse roll put it.
            offsets.push(offset - TAU * (offset / TAU).round());
        }
    }
    if offsets.is_empty() {
        return None;
    }
    let n = offsets.len() as f64;
    let mean = offsets.iter().sum::<f64>() / n;
    let roll_std_deg = (offsets.len() >= 2).then(|| {
        let var = offsets.iter().map(|o| (o - mean).powi(2)).sum::<f64>() / (n - 1.0);
        (var / n).sqrt().to_degrees()
    });
    Some(RefinedRoll {
        roll_deg: (coarse + mean).rem_euclid(symmetry).to_degrees(),
        roll_std_deg,
        holes: offsets.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A flange face of `spec` on a square lattice of `step` about (3, −2): the annulus from
    /// the centring hole to the outer rim, less the bolt holes (of the nominal diameter) turned
    /// by `roll` rad that are listed in `drilled` (a plate without the others).
    fn face(spec: &FlangeSpec, step: f64, roll: f64, drilled: &[usize]) -> Vec<Point2<f64>> {
        face_with_holes(spec, step, roll, drilled, spec.bolt_diameter_mm)
    }

    /// [`face`] with the bolt holes of diameter `hole_d` (mm).
    fn face_with_holes(
        spec: &FlangeSpec,
        step: f64,
        roll: f64,
        drilled: &[usize],
        hole_d: f64,
    ) -> Vec<Point2<f64>> {
        let c = Point2::new(3.0, -2.0);
        let n = (spec.outer_diameter_mm / 2.0 / step) as i64 + 1;
        let bolts: Vec<Point2<f64>> = spec
            .bolt_angles_rad()
            .iter()
            .map(|a| {
                c + Vector2::new((a + roll).cos(), (a + roll).sin()) * spec.pitch_circle_mm / 2.0
            })
            .collect();
        let mut pts = Vec::new();
        for i in -n..=n {
            for j in -n..=n {
                let p = c + Vector2::new(i as f64 * step, j as f64 * step);
                let r = (p - c).norm();
                let in_bolt = drilled
                    .iter()
                    .any(|&k| (p - bolts[k]).norm() < hole_d / 2.0);
                if r >= spec.centring_radius_mm() && r <= spec.outer_diameter_mm / 2.0 && !in_bolt {
                    pts.push(p);
                }
            }
        }
        pts
    }

    #[test]
    fn finds_the_bolt_holes_and_the_roll_of_the_pattern() {
        let spec = FlangeSpec::from_designation("50").unwrap();
        for (step, roll_deg) in [(0.12, 17.0), (0.5, 71.5), (0.3, 0.0)] {
            let pts = face(&spec, step, f64::to_radians(roll_deg), &[0, 1, 2, 3]);
            let grid = Occupancy::new(&pts, 2.0 * step);
            let p = find_bolt_pattern(&grid, &Point2::new(3.0, -2.0), &spec).unwrap();
            assert_eq!((p.expected, p.judged, p.found), (4, 4, 4), "{step}: {p:?}");
            // Good to about a cell of arc on the pitch circle.
            let tol = (2.0 * 2.0 * step / 25.0).to_degrees();
            let off = (p.roll_deg - roll_deg + 45.0).rem_euclid(90.0) - 45.0;
            assert!(
                off.abs() < tol,
                "{step}: roll {:.2}° for {roll_deg}°",
                p.roll_deg
            );
        }
    }

    #[test]
    fn tapped_holes_that_show_only_their_thread_bore_are_found() {
        // A tapped M6 hole shows its minor diameter, 5 mm: at 0.12 mm spacing the test of its
        // inside out to 6 mm less 1.5 cells found face there (0 of 4 found, and a warning that
        // the face had none of the flange's bolt holes).
        let spec = FlangeSpec::from_designation("50").unwrap();
        assert_eq!(spec.bolt_bore_diameter_mm(), 5.0);
        for (step, roll_deg) in [(0.12, 17.0), (0.25, 40.0), (0.45, 71.5)] {
            let pts = face_with_holes(
                &spec,
                step,
                f64::to_radians(roll_deg),
                &[0, 1, 2, 3],
                spec.bolt_bore_diameter_mm(),
            );
            let grid = Occupancy::new(&pts, 2.0 * step);
            let p = find_bolt_pattern(&grid, &Point2::new(3.0, -2.0), &spec).unwrap();
            assert_eq!((p.judged, p.found), (4, 4), "{step}: {p:?}");
            let c = Point2::new(3.0, -2.0);
            let r = refine_roll(pts.iter().copied(), &c, &spec, p.roll_deg, step).unwrap();
            let off = (r.roll_deg - roll_deg + 45.0).rem_euclid(90.0) - 45.0;
            assert_eq!(r.holes, 4, "{step}");
            assert!(
                off.abs() < (0.2 * step / 25.0).to_degrees(),
                "{step}: {off:.4}°"
            );
        }
    }

    #[test]
    fn the_holes_own_centres_refine_the_roll_to_a_fraction_of_a_cell() {
        let spec = FlangeSpec::from_designation("50").unwrap();
        for (step, roll_deg) in [(0.12, 17.3), (0.5, 71.5)] {
            let pts = face(&spec, step, f64::to_radians(roll_deg), &[0, 1, 2, 3]);
            let c = Point2::new(3.0, -2.0);
            let coarse = find_bolt_pattern(&Occupancy::new(&pts, 2.0 * step), &c, &spec).unwrap();
            let r = refine_roll(pts.iter().copied(), &c, &spec, coarse.roll_deg, step).unwrap();
            let off = (r.roll_deg - roll_deg + 45.0).rem_euclid(90.0) - 45.0;
            println!(
                "spacing {step}: coarse {:.3}°, refined {:.4}° ± {:.4}° for {roll_deg}°",
                coarse.roll_deg,
                r.roll_deg,
                r.roll_std_deg.unwrap()
            );
            assert_eq!(r.holes, 4);
            // A tenth of a cell of arc on the 25 mm pitch radius.
            assert!(off.abs() < (0.2 * step / 25.0).to_degrees(), "{off:.4}°");
        }
    }

    #[test]
    fn a_plate_without_bolt_holes_shows_none_and_a_partial_face_is_judged_where_seen() {
        let spec = FlangeSpec::from_designation("50").unwrap();
        let grid = Occupancy::new(&face(&spec, 0.2, 0.0, &[]), 0.4);
        let p = find_bolt_pattern(&grid, &Point2::new(3.0, -2.0), &spec).unwrap();
        assert_eq!((p.judged, p.found), (4, 0), "{p:?}");
        // Two holes drilled of four: found 2.
        let grid = Occupancy::new(&face(&spec, 0.2, 0.3, &[0, 2]), 0.4);
        let p = find_bolt_pattern(&grid, &Point2::new(3.0, -2.0), &spec).unwrap();
        assert_eq!((p.judged, p.found), (4, 2), "{p:?}");
        // Half the face cut away (x < 3): the holes there cannot be judged.
        let half: Vec<Point2<f64>> = face(&spec, 0.2, 0.0, &[0, 1, 2, 3])
            .into_iter()
            .filter(|p| p.x > 3.0)
            .collect();
        let p =
            find_bolt_pattern(&Occupancy::new(&half, 0.4), &Point2::new(3.0, -2.0), &spec).unwrap();
        assert_eq!((p.judged, p.found), (2, 2), "{p:?}");
        // A grid too coarse for an M6 hole: not judged at all.
        assert!(
            find_bolt_pattern(&Occupancy::new(&half, 1.5), &Point2::new(3.0, -2.0), &spec)
                .is_none()
        );
    }
}
