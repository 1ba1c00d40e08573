//! Locating the centring-hole edge: one method per file, and what they share.
//!
//! - [`lattice`]: the scanner's pixel lattice, ray-projected onto the face plane, with nodes
//!   seen through the hole; unbiased pair midpoints refined by sector extremes. Needs the
//!   scan in the scanner's frame (rays from the viewpoint) and a regular lattice.
//! - [`boundary`]: the boundary of the face points themselves, for clouds without a lattice or
//!   a viewpoint (resampled, merged, face-only exports); where the viewpoint is known its
//!   points are moved along their rays onto the rim's surface ([`rim_surface`]).
//! - [`paper`]: the published pipeline of Đalić, Jovanović and Marić (2024), for comparison.
//! - [`outer`]: the earlier published variant that fits the outer circle of known radius.
//! - [`two_kinds`]: what both do where the edge is sampled two ways (one circle, and what a
//!   radius offset between the kinds does to it).
//! - [`profile`]: not an edge method but a refinement of the centre that follows either of the
//!   first two where the rim rolls off (rounded or chamfered) and the roll-off is seen all round.
//! - [`depth_selection`]: what selecting the roll-off's points by their noisy depth does to the
//!   rim profile (Tweedie's formula): each point's expected share of it, and how far taking it
//!   off would move the axis goes into the profile's standard errors.
//! - [`band_roll_off`]: whether the face band holds a rim's roll-off next to the edge, which
//!   moves the lattice method's circle towards the scanner (the boundary method then measures).
//! - [`lip`]: whether the face's pixels at the edge are lifted above the face band (a scanner's
//!   edge artefact); both edge methods then take them as face points.
//! - [`veil`]: whether the mixed pixels below the near side of the edge say that side's
//!   samples lost the edge's own pixels (the boundary method's standard errors then take it;
//!   the lattice method's where most of its near side's pairs span mixed pixels).
//! - [`smear`]: whether a smoothed depth image smears the edge along its near side (the
//!   centre's standard errors then take the smoothing's width, whichever method measured it).
//! - [`far_wall`]: with the nominal flange known, the hole's wall on the side away from the
//!   scanner fitted as an arc of the bore's radius, a check on the centre along the view that
//!   does not depend on the edge pixels (their difference enters the standard errors, and
//!   where the whole wall is plain the centre takes its axis along the view).
//! - [`beyond_bore`]: with the nominal flange known, whether the boundary method's edge lies
//!   beyond the bore while the near side shows nothing below the face band (no roll-off, no
//!   veil): edge pixels lost there, whose bound on the centre enters the standard errors.
//!
//! The choice between the first two is made per scan by evidence ([`super::evidence`]).

pub mod band_roll_off;
pub mod beyond_bore;
pub mod boundary;
pub mod depth_selection;
pub mod far_wall;
pub mod lattice;
pub mod lip;
pub mod outer;
pub mod paper;
pub mod profile;
pub mod rim_surface;
pub mod smear;
pub mod two_kinds;
pub mod veil;

use crate::geometry::{Circle3, Plane};
use nalgebra::Point3;

/// Which of the `bin_deg`-wide angular bins about `circle` hold a point of `points` (at least
/// 1° wide; the width is adjusted so whole bins fill the circle), and that width (deg).
fn occupied_bins(points: &[Point3<f64>], circle: &Circle3, bin_deg: f64) -> (Vec<bool>, f64) {
    let bins = (360.0 / bin_deg.max(1.0)).floor().max(1.0) as usize;
    let width = 360.0 / bins as f64;
    let (e1, e2) = Plane::through(&circle.center, &circle.normal).basis();
    let mut occupied = vec![false; bins];
    for p in points {
        let d = p - circle.center;
        let a = d.dot(&e2).atan2(d.dot(&e1)).to_degrees().rem_euclid(360.0);
        occupied[((a / width) as usize).min(bins - 1)] = true;
    }
    (occupied, width)
}

/// The `p` quantile of `sorted` (ascending, not empty), by linear interpolation between ranks
/// (the median of an even count the mean of the middle two).
fn quantile(sorted: &[f64], p: f64) -> f64 {
    let x = p * (sorted.len() - 1) as f64;
    let (k, t) = (x.floor() as usize, x.fract());
    let next = sorted[(k + 1).min(sorted.len() - 1)];
    (1.0 - t) * sorted[k] + t * next
}

/// Angular coverage of `points` about `circle` (deg): the total width of the occupied bins, with
/// bins `bin_deg` wide (at least 1°; callers pass a few point spacings of arc, so sparse but
/// complete edges count as complete).
pub fn coverage_deg(points: &[Point3<f64>], circle: &Circle3, bin_deg: f64) -> f64 {
    let (occupied, width) = occupied_bins(points, circle, bin_deg);
    occupied.iter().filter(|b| **b).count() as f64 * width
}

/// The gaps of that coverage: runs of empty bins as (start, end) angles (deg, in the plane basis
/// of the circle's normal, [`Plane::basis`]; a run across 0° ends above 360°). Their widths add
/// up to 360° less [`coverage_deg`].
pub fn coverage_gaps(points: &[Point3<f64>], circle: &Circle3, bin_deg: f64) -> Vec<(f64, f64)> {
    let (occupied, width) = occupied_bins(points, circle, bin_deg);
    let n = occupied.len();
    let Some(first_full) = occupied.iter().position(|b| *b) else {
        return vec![(0.0, 360.0)];
    };
    // Walk once round from an occupied bin, so a run across 0° is one gap.
    let mut gaps = Vec::new();
    let mut start = None;
    for k in 1..=n {
        let i = first_full + k;
        match (occupied[i % n], start) {
            (false, None) => start = Some(i),
            (true, Some(s)) => {
                gaps.push((s as f64 * width, i as f64 * width));
                start = None;
            }
            _ => {}
        }
    }
    gaps.into_iter()
        .map(|(a, b)| {
            let shift = (a / 360.0).floor() * 360.0;
            (a - shift, b - shift)
        })
        .collect()
}

/// Each point's angle around `circle` (deg, in the plane basis of its normal,
/// [`Plane::basis`]) and radial residual (distance from the axis − radius, mm).
pub fn radial_residuals(points: &[Point3<f64>], circle: &Circle3) -> Vec<(f64, f64)> {
    let (e1, e2) = Plane::through(&circle.center, &circle.normal).basis();
    points
        .iter()
        .map(|p| {
            let d = p - circle.center;
            let (x, y) = (d.dot(&e1), d.dot(&e2));
            (
                y.atan2(x).to_degrees().rem_euclid(360.0),
                x.hypot(y) - circle.radius_mm,
            )
        })
        .collect()
}

/// The median residual of `residuals` (angle in deg, residual) in each `bin_deg`-wide angular
/// bin that holds one: (bin centre in deg, median).
pub fn median_by_angle(residuals: &[(f64, f64)], bin_deg: f64) -> Vec<(f64, f64)> {
    let bins = (360.0 / bin_deg.max(1.0)).floor().max(1.0) as usize;
    let width = 360.0 / bins as f64;
    let mut by_bin: Vec<Vec<f64>> = vec![Vec::new(); bins];
    for &(a, r) in residuals {
        by_bin[((a / width) as usize).min(bins - 1)].push(r);
    }
    by_bin
        .iter_mut()
        .enumerate()
        .filter(|(_, r)| !r.is_empty())
        .map(|(b, r)| {
            r.sort_by(f64::total_cmp);
            let m = r.len() / 2;
            let median = if r.len() % 2 == 1 {
                r[m]
            } else {
                0.5 * (r[m - 1] + r[m])
            };
            ((b as f64 + 0.5) * width, median)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn radial_residuals_binned_by_angle() {
        let circle = Circle3 {
            center: Point3::new(10.0, -5.0, 700.0),
            normal: Vector3::new(0.0, 0.3, 1.0).normalize(),
            radius_mm: 20.0,
        };
        let (e1, e2) = Plane::through(&circle.center, &circle.normal).basis();
        // 0.01 mm outside on the first half turn, 0.02 mm inside on the second; none in 350–360°.
        let points: Vec<Point3<f64>> = (0..350)
            .map(|d| {
                let a = (d as f64 + 0.5).to_radians();
                let r = if d < 180 { 20.01 } else { 19.98 };
                circle.center + (e1 * a.cos() + e2 * a.sin()) * r
            })
            .collect();
        let profile = median_by_angle(&radial_residuals(&points, &circle), 10.0);
        assert_eq!(profile.len(), 35);
        for (angle, residual) in profile {
            let expect = if angle < 180.0 { 0.01 } else { -0.02 };
            assert!((residual - expect).abs() < 1e-9, "{angle}: {residual}");
        }
    }
}
