//! An edge sampled two ways at once: one circle, and how far the centre would move if the two
//! kinds of sample had radii of their own (concentric circles a fitted offset apart).
//!
//! Both edge methods meet this. The lattice method's pairs of neighbouring nodes find where the
//! face ends, its pairs across mixed pixels the depth jump, which on a rolled-off rim lies
//! further in. The boundary method's two halves of the hole, split across the direction to the
//! scanner, are sampled differently: where the scanner mixes the pixels that straddle the edge,
//! the half nearer it (where it looks over the edge into the hole) loses its edge pixels and lies
//! up to a pixel further out; on real face-only exports that half's points near the edge rise
//! above the face and it lies further in. Either way the kinds keep to different sides of the
//! hole, so one circle through both is pulled towards the side where the outer kind prevails.
//! The offset is fitted with the circle ([`fit_offset_circle`]); [`OffsetPolicy`] says whether
//! its circle replaces the one circle where the offset is plainly more than the sampling's own
//! scatter, and what the centre owes to the model is added to its standard errors.

use super::super::error::{CircleSamples, Degeneracy, TcpError};
use super::super::hole::PlaneFrame;
use super::profile::plane_std;
use crate::geometry::{fit_circle_geometric, fit_offset_circle, Circle3, CircleFit};
use nalgebra::{Point2, Point3, Vector2, Vector3};

/// Samples of each kind needed to fit how far apart the kinds lie: as many as a circle needs,
/// and a tenth of the samples.
const MIN_PER_KIND: usize = 20;

/// The least offset between the two kinds that is kept (in spacings; and more than three of its
/// standard errors). Lattice pairs on sharp edges gave −0.31 to +0.17 spacings (the most with 90
/// % of the pixels mixed at 0.3 mm and 40 µm noise), where the rim rolls off −0.44 to −1.05
/// (docs/TUNING.md).
const OFFSET_MIN_SPACINGS: f64 = 0.4;

/// From this offset (in spacings) on, the two kinds may find two edges (a roll-off narrower
/// than a pixel gave −0.29 between lattice pairs, sharp edges up to 0.17 and, once, −0.31; the
/// boundary method's halves −0.11 to +0.09 on simulated exports with sharp edges): how far
/// fitting the offset moves the centre is added to its standard errors.
const OFFSET_AMBIGUOUS_SPACINGS: f64 = 0.2;

/// Edge samples of two kinds.
pub struct TwoKinds<'a> {
    /// The samples (plane coordinates, mm).
    pub points: &'a [Point2<f64>],
    /// Whether each sample is of the second kind.
    pub second: &'a [bool],
}

/// What becomes of a clear offset between the kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OffsetPolicy {
    /// Where the offset is more than `OFFSET_MIN_SPACINGS` and three of its standard errors,
    /// the circle is the first kind's with the offset fitted, and the standard errors take what
    /// that centre differs from the first kind's alone; smaller offsets as for `Report`.
    KeepWhereClear,
    /// The circle is always the one through all; from `OFFSET_AMBIGUOUS_SPACINGS` on, how far
    /// the offset would move its centre is added to the standard errors.
    Report,
}

/// The circle of two kinds of edge samples and what the offset between them does to it.
pub struct TwoKindFit {
    /// The circle (the first kind's, with the offset where it is kept).
    pub fit: CircleFit,
    /// How much farther out the second kind lies (mm; 0 where not kept).
    pub offset: f64,
    /// How far the offset moves the centre (scanner frame, mm): kept, its centre less that of
    /// the first kind alone; left out, the centre it would give less that of one circle through
    /// all where it is at least `OFFSET_AMBIGUOUS_SPACINGS`; else zero.
    pub model_shift: Vector3<f64>,
}

/// The circle of the edge samples `samples` from `start` (a circle and the offset), for samples
/// `spacing` (mm) apart. The offset is fitted where both kinds are many; fitted always, it only
/// loosened the centre where the kinds keep to opposite sides. One circle through all (offset
/// 0) unless `policy` keeps a clear offset. `what` names the samples in the error where no
/// circle fits.
pub fn fit_two_kinds(
    samples: &TwoKinds,
    (circle, offset): (&Circle3, f64),
    frame: &PlaneFrame,
    spacing: f64,
    what: CircleSamples,
    policy: OffsetPolicy,
) -> Result<TwoKindFit, TcpError> {
    let s = spacing;
    let TwoKinds { points, second } = *samples;
    let seconds = second.iter().filter(|k| **k).count();
    let fewer = seconds.min(second.len() - seconds);
    let start = (frame.to_2d(&circle.center), circle.radius_mm, offset);
    let apart = (fewer >= MIN_PER_KIND.max(second.len() / 10))
        .then(|| fit_offset_circle(points, second, start, 0.3 * s))
        .flatten();
    let points: Vec<Point3<f64>> = points.iter().map(|m| frame.to_3d(m)).collect();
    let one = fit_circle_geometric(&points, Some(*circle), Some(0.3 * s))
        .ok_or(TcpError::Degenerate(Degeneracy::NoCircle(what)))?;
    let kept = apart.filter(|f| {
        policy == OffsetPolicy::KeepWhereClear
            && f.offset_mm.abs() > (OFFSET_MIN_SPACINGS * s).max(3.0 * f.offset_std_mm)
    });
    // What the centre owes to the offset: kept, against the circle of the first kind alone
    // (which does not rest on the two kinds' circles being concentric); left out but more than
    // moiré, against the circle with it.
    let model_shift = match (kept, apart) {
        (Some(f), _) => {
            let first: Vec<Point3<f64>> = points
                .iter()
                .zip(second)
                .filter(|(_, k)| !**k)
                .map(|(m, _)| *m)
                .collect();
            let alone = fit_circle_geometric(&first, Some(*circle), Some(0.3 * s)).unwrap_or(one);
            frame.to_3d(&f.center) - alone.circle.center
        }
        (None, Some(f)) if f.offset_mm.abs() > OFFSET_AMBIGUOUS_SPACINGS * s => {
            frame.to_3d(&f.center) - one.circle.center
        }
        _ => Vector3::zeros(),
    };
    Ok(match kept {
        Some(f) => TwoKindFit {
            fit: CircleFit {
                circle: Circle3 {
                    center: frame.to_3d(&f.center),
                    normal: frame.plane.normal,
                    radius_mm: f.radius_mm,
                },
                rms_mm: f.rms_mm,
                center_std_mm: plane_std(frame, &f.center_cov),
                radius_std_mm: f.radius_std_mm,
                iterations: f.iterations,
            },
            offset: f.offset_mm,
            model_shift,
        },
        None => TwoKindFit {
            fit: one,
            offset: 0.0,
            model_shift,
        },
    })
}

/// The circle of the edge samples `points` (plane coordinates) from `circle`, and what a radius
/// of its own for those on the half of the hole nearer `viewpoint` (across the in-plane
/// direction from the circle's centre to it) would do to its centre ([`OffsetPolicy::Report`]).
/// Without a viewpoint, or seen along the normal, there is no near half: one circle.
pub fn fit_halves(
    points: &[Point2<f64>],
    circle: &Circle3,
    frame: &PlaneFrame,
    viewpoint: Option<&Point3<f64>>,
    spacing: f64,
    what: CircleSamples,
) -> Result<TwoKindFit, TcpError> {
    let c = frame.to_2d(&circle.center);
    let towards = viewpoint.map(|o| {
        let d = o - circle.center;
        Vector2::new(d.dot(&frame.e1), d.dot(&frame.e2))
    });
    let near: Vec<bool> = points
        .iter()
        .map(|q| towards.is_some_and(|t| (q - c).dot(&t) > 0.0))
        .collect();
    fit_two_kinds(
        &TwoKinds {
            points,
            second: &near,
        },
        (circle, 0.0),
        frame,
        spacing,
        what,
        OffsetPolicy::Report,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Plane;

    /// A circle of radius 10 mm about the origin of the face z = 500 (seen from the origin),
    /// sampled every 2°, the half x > 0 at radius 10.5: two kinds 0.5 mm apart.
    fn halves() -> (PlaneFrame, Vec<Point2<f64>>, Vec<bool>) {
        let plane = Plane::through(&Point3::new(0.0, 0.0, 500.0), &Vector3::z());
        let frame = PlaneFrame::new(plane, &Point3::new(0.0, 0.0, 500.0), &Point3::origin());
        let (mut points, mut second) = (Vec::new(), Vec::new());
        for k in 0..180 {
            let a = (k as f64 * 2.0 + 1.0).to_radians();
            let outer = a.cos() > 0.0;
            let r = if outer { 10.5 } else { 10.0 };
            points.push(frame.to_2d(&Point3::new(r * a.cos(), r * a.sin(), 500.0)));
            second.push(outer);
        }
        (frame, points, second)
    }

    #[test]
    fn a_clear_offset_is_kept_or_reported_as_the_policy_says() {
        let (frame, points, second) = halves();
        let samples = TwoKinds {
            points: &points,
            second: &second,
        };
        let start = Circle3 {
            center: Point3::new(0.1, 0.0, 500.0),
            normal: Vector3::z(),
            radius_mm: 10.2,
        };
        let fit = |policy| {
            fit_two_kinds(
                &samples,
                (&start, 0.0),
                &frame,
                0.5,
                CircleSamples::Boundary,
                policy,
            )
            .unwrap()
        };
        let kept = fit(OffsetPolicy::KeepWhereClear);
        assert!((kept.fit.circle.center - Point3::new(0.0, 0.0, 500.0)).norm() < 1e-6);
        assert!(
            (kept.offset - 0.5).abs() < 1e-6 && (kept.fit.circle.radius_mm - 10.0).abs() < 1e-6
        );
        // One circle through both halves is pulled towards the outer one by about 2δ/π.
        let reported = fit(OffsetPolicy::Report);
        let c = reported.fit.circle.center;
        assert_eq!(reported.offset, 0.0);
        assert!(c.x > 0.25 && c.x < 0.4, "one circle's centre {c}");
        // What the offset would do to the centre: back to the origin.
        assert!((c + reported.model_shift - Point3::new(0.0, 0.0, 500.0)).norm() < 1e-6);
    }
}
