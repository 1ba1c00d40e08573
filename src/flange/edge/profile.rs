//! The rim-profile refinement of the hole's centre, where the rim rolls off.
//!
//! A rounded or chamfered rim is a surface of revolution about the centring hole's axis: at
//! every depth d below the face its points lie at one distance g(d) from the axis, whatever the
//! profile. The edge methods use only where the face ends (the first depth beyond the face
//! band), where a rounded rim's slope is shallow, so that depth noise moves the edge far along
//! the face. The roll-off's own points, down to where the rim is no longer seen all round,
//! carry much more: this module fits the axis's position in the face plane (2 unknowns) and the
//! profile g (a piecewise-linear function of depth, one unknown per knot) to them together, by
//! Gauss–Newton with Huber weights on the residuals ρᵢ − g(dᵢ), where ρᵢ is a point's distance
//! from the axis.
//!
//! It applies only where the scan shows a roll-off seen all round: depth slices (two noise σ
//! thick) are taken from the face band down, and the profile is fitted over the slices, from
//! the top, each of whose points fill at least [`MIN_SECTORS`] of [`SECTORS`] equal sectors of
//! the circle. A sharp edge has no such slice: below the face only the far side's wall is seen
//! (and a few mixed pixels at the near side), which fills at most about half of the sectors. A
//! depth seen on one side only is never used, which also keeps the visible wall, whose distance
//! from the axis would tell nothing but the profile there, out of the fit.
//!
//! Depth is measured orthogonally from the face plane and the distance from the axis in the
//! plane, so the fit itself does not depend on the viewpoint. Depth noise along a tilted ray
//! moves a point across the axis as often one way as the other, but the points a depth slice
//! selects by their noisy depth are not a fair sample where the density of depths changes
//! (most where one side's rim ends before the others'); where the viewpoint is known, how far
//! taking each point's expected share of that off would move the axis is in the standard
//! errors ([`super::depth_selection`]).

use super::super::hole::PlaneFrame;
use super::depth_selection::{depth_offsets, noise_gain, Ray};
use crate::geometry::huber_weight;
use nalgebra::{DMatrix, DVector, Matrix2, Matrix3x2, Point2, Point3, Vector2, Vector3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The deepest roll-off looked for below the face (mm): rounded and chamfered rims of flanges
/// and setting rings run up to about 1 mm.
pub const ROLL_OFF_MAX_MM: f64 = 1.0;

/// Sectors the circle is split into to tell whether a depth slice is seen all round.
pub const SECTORS: usize = 36;

/// A depth slice is seen all round when its points fall in at least this many of the
/// [`SECTORS`] (34 of 36: an occasional sector may be empty on a complete rim).
pub const MIN_SECTORS: usize = 34;

/// Depth slices are this many noise σ thick (a point's depth is good to about one σ).
const SLICE_SIGMAS: f64 = 2.0;

/// Most depth slices (knot intervals of the profile); at low noise the slices thicken instead.
const MAX_SLICES: usize = 32;

/// Most Gauss–Newton iterations of the plain fit.
const PLAIN_ITERATIONS: usize = 50;

/// Most Gauss–Newton iterations with the depth-selection offsets: they follow the profile's
/// slope one iteration behind, so the last digits come linearly.
const MAX_ITERATIONS: usize = 200;

/// Iterations over which the level of the rim's depth noise is taken from the residuals (then
/// held, so that the iteration settles).
const NOISE_LEVEL_ITERATIONS: usize = 8;

/// The largest step, in the axis's standard errors, of a cycle of two states that is taken as
/// settled: where a point's Huber weight flips from one step to the next the fit can go back
/// and forth for good (an independent simulator's face-only round, 0.12 µm apart at a 9 µm
/// standard error: the corrected fit ran out of iterations and its term left the standard
/// errors).
const CYCLE_MAX_STEP_SIGMAS: f64 = 0.1;

/// Huber's constant, in robust σ of the residuals.
const HUBER_SIGMAS: f64 = 2.0;

/// What the refinement needs.
#[derive(Debug, Clone, Copy)]
pub struct ProfileSetup {
    /// The face plane (normal towards the viewpoint) and its plane coordinates.
    pub frame: PlaneFrame,
    /// The edge circle's centre (plane coordinates, mm) and radius (mm).
    pub edge: (Point2<f64>, f64),
    /// Points within this distance of the face plane are face points (mm).
    pub face_band_mm: f64,
    /// The face's noise σ (mm).
    pub noise_mm: f64,
    /// The scan's point spacing on the face (mm).
    pub spacing_mm: f64,
    /// Where the rays come from (the cloud's frame, mm); `None` where the scan contradicts the
    /// viewpoint, and then the points are taken as the depths select them
    /// ([`super::depth_selection`]).
    pub viewpoint: Option<Point3<f64>>,
}

/// The fitted roll-off.
#[derive(Debug, Clone, PartialEq)]
pub struct RimProfile {
    /// The axis's position in the face plane (plane coordinates, mm).
    pub center: Point2<f64>,
    /// Its covariance (plane coordinates, mm²), from the weighted normal equations.
    pub center_cov: Matrix2<f64>,
    /// Where the upper and lower halves of the slices disagree on the axis, the farther of
    /// their axes less this one's (plane coordinates, mm; see `axis_drift`).
    pub axis_drift_mm: Option<Vector2<f64>>,
    /// How far taking each point's expected depth-selection error off would move the axis
    /// (plane coordinates, mm; [`super::depth_selection`]). How the scanner's noise grows with
    /// incidence is modelled, not known, so the axis is not moved: this is in the standard
    /// errors. `None` without a viewpoint, or where the corrected fit failed.
    pub depth_selection_mm: Option<Vector2<f64>>,
    /// Depth range below the face the profile was fitted over (mm).
    pub depth_mm: (f64, f64),
    /// Depth slices in it, each seen all round.
    pub slices: usize,
    /// Points fitted.
    pub points: usize,
    /// Robust σ of the residuals ρ − g(d) (mm).
    pub rms_mm: f64,
    /// How fast the profile runs in towards the axis in its top slice, |dg/dd| (mm per mm of
    /// depth): a depth error δ moves the point where the face ends by δ × this.
    pub top_slope: f64,
    /// Gauss–Newton iterations.
    pub iterations: usize,
}

/// The rim-profile refinement of the centre (this module): whether it was used,
/// why (not), and its fit where there was one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RimProfileReport {
    /// True when the TCP is the roll-off's axis, not the edge circle's centre.
    pub used: bool,
    /// Why (not).
    pub reason: String,
    /// Depth range below the face the profile was fitted over (mm); null without a fit.
    pub depth_mm: Option<[f64; 2]>,
    /// Roll-off points fitted.
    pub points: usize,
    /// Robust σ of the points' distances from the fitted profile (mm); null without a fit.
    #[serde(rename = "rms")]
    pub rms_mm: Option<f64>,
    /// Distance of the axis from the edge circle's centre in the face plane (mm); null without
    /// a fit.
    #[serde(rename = "shift")]
    pub shift_mm: Option<f64>,
    /// Where the upper and lower halves of the roll-off's depth disagree on the axis, how far
    /// the farther half's axis lies from the whole fit's (mm; in the standard errors); null
    /// where they agree or without a fit.
    #[serde(rename = "axis_drift")]
    pub axis_drift_mm: Option<f64>,
    /// How far taking off each point's expected error from its selection by a noisy depth
    /// would move the axis (mm; in the standard errors); null without a viewpoint or a fit.
    #[serde(rename = "depth_selection")]
    pub depth_selection_mm: Option<f64>,
}

/// The rim profile's axis is taken as the TCP only where it agrees with the edge circle's
/// centre to within this many combined standard errors (a roll-off that is not a surface of
/// revolution about the hole's axis fails it).
pub const RIM_PROFILE_AGREEMENT_SIGMAS: f64 = 5.0;

/// Whether the rim profile `fit` (of `setup`) is used, and why (not): its axis must agree with
/// the edge circle's centre (standard error `edge_std_mm`, mm) to within
/// [`RIM_PROFILE_AGREEMENT_SIGMAS`] combined standard errors.
pub fn judge_rim_profile(
    fit: Option<RimProfile>,
    setup: &ProfileSetup,
    edge_std_mm: f64,
) -> (RimProfileReport, Option<RimProfile>) {
    let Some(fit) = fit else {
        return (
            RimProfileReport {
                used: false,
                reason: format!(
                    "no depth below the face band seen all round (in {} of {} sectors): a sharp edge, or a rim too sparsely or partly seen",
                    MIN_SECTORS,
                    SECTORS
                ),
                depth_mm: None,
                points: 0,
                rms_mm: None,
                shift_mm: None,
                axis_drift_mm: None,
                depth_selection_mm: None,
            },
            None,
        );
    };
    let shift = (fit.center - setup.edge.0).norm();
    let std = fit.center_cov.trace().max(0.0).sqrt();
    let limit = RIM_PROFILE_AGREEMENT_SIGMAS * edge_std_mm.hypot(std);
    let used = shift <= limit;
    let reason = if used {
        format!(
            "the roll-off is seen all round; its axis is {:.4} mm from the edge circle's centre (within {} combined standard errors)",
            shift, RIM_PROFILE_AGREEMENT_SIGMAS
        )
    } else {
        format!(
            "its axis is {:.4} mm from the edge circle's centre, more than {} combined standard errors ({:.4} mm): the roll-off is not a surface of revolution about the hole",
            shift, RIM_PROFILE_AGREEMENT_SIGMAS, limit
        )
    };
    (
        RimProfileReport {
            used,
            reason,
            depth_mm: Some([fit.depth_mm.0, fit.depth_mm.1]),
            points: fit.points,
            rms_mm: Some(fit.rms_mm),
            shift_mm: Some(shift),
            axis_drift_mm: fit.axis_drift_mm.map(|d| d.norm()),
            depth_selection_mm: fit.depth_selection_mm.map(|d| d.norm()),
        },
        used.then_some(fit),
    )
}

/// Standard errors along the scanner axes (mm) of a point of `frame`'s plane whose plane
/// coordinates have covariance `cov` (mm²).
pub fn plane_std(frame: &PlaneFrame, cov: &Matrix2<f64>) -> Vector3<f64> {
    let e = Matrix3x2::from_columns(&[frame.e1, frame.e2]);
    let full = e * cov * e.transpose();
    Vector3::new(full[(0, 0)], full[(1, 1)], full[(2, 2)]).map(|v| v.max(0.0).sqrt())
}

/// A point of the roll-off: plane coordinates relative to the edge centre (mm), depth below
/// the face (mm), its ray, and how much shallower than observed it lies in expectation, at the
/// face's noise (mm, [`depth_offsets`]; 0 without a viewpoint).
#[derive(Clone, Copy)]
struct RollPoint {
    q: Vector2<f64>,
    depth: f64,
    ray: Ray,
    shallower: f64,
}

/// The roll-off's axis and profile, or `None` where no depth slice below the face band is seen
/// all round (a sharp edge, a sparse or partly seen rim) or the fit is degenerate.
pub fn fit_rim_profile(pts: &[Point3<f64>], setup: &ProfileSetup) -> Option<RimProfile> {
    let (c0, r0) = setup.edge;
    let band = setup.face_band_mm;
    if !(setup.noise_mm > 0.0 && band > 0.0 && r0 > 0.0) {
        return None;
    }
    let slice = (SLICE_SIGMAS * setup.noise_mm).max(ROLL_OFF_MAX_MM / MAX_SLICES as f64);
    let reach = 4.0 * setup.spacing_mm;
    let (inner, outer) = ((r0 - ROLL_OFF_MAX_MM - reach).max(0.0), r0 + reach);
    let frame = &setup.frame;
    let ray_of = |p: &Point3<f64>| {
        setup.viewpoint.map_or_else(Ray::normal, |v| {
            Ray::new(p, &v, &frame.plane.normal, (&frame.e1, &frame.e2))
        })
    };
    // The points in the ring about the edge from a margin above the band to one below the
    // roll-off's depths: the roll-off's candidates, and with the margin (the depth noise's
    // reach) the density of their observed depths, face points included.
    let margin = 4.0 * setup.noise_mm;
    let about: Vec<(Vector2<f64>, f64, &Point3<f64>)> = pts
        .par_iter()
        .filter_map(|p| {
            let depth = -frame.plane.signed_distance(p);
            if depth <= band - margin || depth >= band + ROLL_OFF_MAX_MM + margin {
                return None;
            }
            let q = frame.to_2d(p) - c0;
            (inner..=outer).contains(&q.norm()).then_some((q, depth, p))
        })
        .collect();
    let candidates: Vec<RollPoint> = about
        .iter()
        .filter(|(_, depth, _)| *depth > band && *depth < band + ROLL_OFF_MAX_MM)
        .map(|&(q, depth, p)| RollPoint {
            q,
            depth,
            ray: ray_of(p),
            shallower: 0.0,
        })
        .collect();
    let slices = slices_seen_all_round(&candidates, band, slice);
    if slices == 0 {
        return None;
    }
    let bottom = band + slices as f64 * slice;
    let roll: Vec<RollPoint> = candidates
        .into_iter()
        .filter(|p| p.depth < bottom)
        .collect();
    // The fit takes the points as the depths selected them; fitted again with each point's
    // expected selection error taken off, it says how far that may have moved the axis (in the
    // standard errors).
    let fit = fit_axis_and_profile(&roll, band, slice, slices, setup.noise_mm)?;
    let axis_drift_mm = axis_drift(&roll, band, slice, slices, fit.shift, setup.noise_mm);
    let depth_selection_mm = setup
        .viewpoint
        .and_then(|_| {
            let density: Vec<(f64, f64)> = about
                .iter()
                .filter(|(_, depth, _)| *depth < bottom + margin)
                .map(|(q, depth, _)| (q.y.atan2(q.x), *depth))
                .collect();
            let queries: Vec<(f64, f64)> =
                roll.iter().map(|p| (p.q.y.atan2(p.q.x), p.depth)).collect();
            let corrected: Vec<RollPoint> = roll
                .iter()
                .zip(depth_offsets(&queries, &density, setup.noise_mm))
                // Tweedie's σ² ∂ ln p/∂d is how much deeper the true depth lies: minus that.
                .map(|(p, o)| RollPoint {
                    shallower: -o,
                    ..*p
                })
                .collect();
            fit_axis_and_profile(&corrected, band, slice, slices, setup.noise_mm)
        })
        .map(|corrected| corrected.shift - fit.shift);
    Some(RimProfile {
        center: c0 + fit.shift,
        axis_drift_mm,
        depth_selection_mm,
        center_cov: fit.cov,
        depth_mm: (band, bottom),
        slices,
        points: roll.len(),
        rms_mm: fit.sigma,
        top_slope: fit.top_slope,
        iterations: fit.iterations,
    })
}

/// Where the axes of the upper and lower halves of the roll-off's slices differ by more than
/// [`AXIS_DRIFT_SIGMAS`] of their combined standard errors, the one of the two farther from the
/// whole fit's axis (`whole`, its shift from the edge centre), less that axis (mm, plane
/// coordinates): how far off the whole fit is if that half is the right one. `None` where they
/// agree, or with fewer than 4 slices.
///
/// A surface of revolution has one axis at every depth. Where a scanner lifts the pixels next
/// to a depth jump towards itself (a structured-light edge artefact), the side of the hole
/// nearer the scanner has such pixels all down the roll-off's lower part, where its surface
/// turns away from the rays; they lie inside the profile there, in the direction a shift of
/// the axis would put them, so no residual shows them, but the lower slices' axis moves away
/// from the scanner and the upper ones' does not (our simulator: a 0.65 mm round, 5 µm noise,
/// pixels lifted 48 µm: the axis 3.8 µm off at a standard error of 0.5 µm; docs/TUNING.md).
/// Which half is right the scan does not say, so it is a term of the standard errors.
fn axis_drift(
    roll: &[RollPoint],
    band: f64,
    slice: f64,
    slices: usize,
    whole: Vector2<f64>,
    noise: f64,
) -> Option<Vector2<f64>> {
    if slices < 4 {
        return None;
    }
    let upper_slices = slices / 2;
    let split = band + upper_slices as f64 * slice;
    let (upper, lower): (Vec<RollPoint>, Vec<RollPoint>) =
        roll.iter().copied().partition(|p| p.depth < split);
    let up = fit_axis_and_profile(&upper, band, slice, upper_slices, noise)?;
    let down = fit_axis_and_profile(&lower, split, slice, slices - upper_slices, noise)?;
    let drift = up.shift - down.shift;
    let m2 = (up.cov + down.cov)
        .try_inverse()
        .map(|inv| (drift.transpose() * inv * drift)[(0, 0)])?;
    (m2 > AXIS_DRIFT_SIGMAS * AXIS_DRIFT_SIGMAS).then(|| {
        let (a, b) = (up.shift - whole, down.shift - whole);
        if a.norm() >= b.norm() {
            a
        } else {
            b
        }
    })
}

/// How many combined standard errors apart the upper and lower halves' axes must lie for the
/// drift between them to count (`axis_drift`).
pub const AXIS_DRIFT_SIGMAS: f64 = 3.0;

/// How many `slice`-thick depth slices from `top` down are, each, seen all round.
fn slices_seen_all_round(points: &[RollPoint], top: f64, slice: f64) -> usize {
    let count = ((ROLL_OFF_MAX_MM / slice).floor() as usize).max(1);
    let mut sectors = vec![[false; SECTORS]; count];
    for p in points {
        let k = ((p.depth - top) / slice) as usize;
        if k < count {
            let a = p.q.y.atan2(p.q.x).rem_euclid(std::f64::consts::TAU);
            let s = ((a / std::f64::consts::TAU * SECTORS as f64) as usize).min(SECTORS - 1);
            sectors[k][s] = true;
        }
    }
    sectors
        .iter()
        .take_while(|s| s.iter().filter(|b| **b).count() >= MIN_SECTORS)
        .count()
}

/// The axis's shift from the edge centre and the fit's figures.
struct AxisFit {
    shift: Vector2<f64>,
    cov: Matrix2<f64>,
    sigma: f64,
    top_slope: f64,
    iterations: usize,
}

/// Gauss–Newton on ρᵢ(c) − g(dᵢ) with g piecewise linear on knots `top + k slice`,
/// k = 0 ..= `slices`; Huber weights from the second iteration on.
fn fit_axis_and_profile(
    points: &[RollPoint],
    top: f64,
    slice: f64,
    slices: usize,
    face_noise: f64,
) -> Option<AxisFit> {
    let unknowns = 2 + slices + 1;
    if points.len() < 2 * unknowns {
        return None;
    }
    // Each point's two hat functions: the knot below it and its weight (the one above takes
    // the rest).
    let hats: Vec<(usize, f64)> = points
        .iter()
        .map(|p| {
            let t = (p.depth - top) / slice;
            let k = (t.floor() as usize).min(slices - 1);
            (k, 1.0 - (t - k as f64))
        })
        .collect();
    let mut shift = Vector2::zeros();
    let mut profile = DVector::<f64>::zeros(slices + 1);
    let mut residuals = vec![0.0; points.len()];
    let mut scale = f64::INFINITY;
    // The rim's depth noise over what the face's and the incidence give (at most 1: the
    // residuals, fitted, show less than the noise they had, never more; where they show more,
    // it is something else than noise).
    let mut noise_level = 1.0;
    // Without offsets the fit is the plain one (it settles in a few iterations); with them the
    // noise level is taken over the first iterations and the offsets follow the slope.
    let corrected = points.iter().any(|p| p.shallower != 0.0);
    let (settle, most) = if corrected {
        (NOISE_LEVEL_ITERATIONS, MAX_ITERATIONS)
    } else {
        (2, PLAIN_ITERATIONS)
    };
    let mut normal = DMatrix::<f64>::zeros(unknowns, unknowns);
    // The axis's step before this one, to tell a cycle of two states ([`CYCLE_MAX_STEP_SIGMAS`]).
    let mut last_step = Vector2::zeros();
    for iteration in 1..=most {
        normal.fill(0.0);
        let mut rhs = DVector::<f64>::zeros(unknowns);
        let huber = HUBER_SIGMAS * scale;
        let (mut seen, mut expected) = (0.0, 0.0);
        for (i, (p, &(k, h))) in points.iter().zip(&hats).enumerate() {
            let v = p.q - shift;
            let rho = v.norm();
            if rho <= 0.0 {
                continue;
            }
            // A depth error δ moves the point δ × its ray's radial lean from the axis and the
            // profile δ × its slope (`depth_selection`): the residual by δ κ. Its expected δ,
            // the point's shallower depth at the face's noise scaled to the rim's, comes off.
            let mut r = rho - (h * profile[k] + (1.0 - h) * profile[k + 1]);
            if corrected {
                let slope = (profile[k + 1] - profile[k]) / slice;
                let kappa = p.ray.lean.dot(&v) / rho - slope;
                let gain = noise_gain(&p.ray, kappa, slope);
                r -= p.shallower * noise_level * gain * kappa;
                if r.abs() <= huber {
                    seen += r * r;
                    expected += gain * kappa * kappa;
                }
            }
            residuals[i] = r;
            let w = huber_weight(r, huber);
            // ∂r/∂shift = −v/ρ, ∂r/∂g_k = −h, ∂r/∂g_{k+1} = −(1 − h).
            let a = [
                (0, -v.x / rho),
                (1, -v.y / rho),
                (2 + k, -h),
                (3 + k, h - 1.0),
            ];
            for &(m, am) in &a {
                rhs[m] -= w * am * r;
                for &(n, an) in &a {
                    normal[(m, n)] += w * am * an;
                }
            }
        }
        if (2..=NOISE_LEVEL_ITERATIONS).contains(&iteration) && expected > 0.0 {
            noise_level = (seen / (expected * face_noise * face_noise)).min(1.0);
        }
        let mut spread: Vec<f64> = residuals.clone();
        scale = super::super::scan::robust_sigma(&mut spread).max(f64::MIN_POSITIVE);
        let chol = normal.clone().cholesky()?;
        let step = chol.solve(&rhs);
        let ds = Vector2::new(step[0], step[1]);
        let covariance = || {
            let inverse = chol.inverse();
            Matrix2::new(
                inverse[(0, 0)],
                inverse[(0, 1)],
                inverse[(1, 0)],
                inverse[(1, 1)],
            ) * (scale * scale)
        };
        // Two states the fit goes back and forth between, a small part of its standard error
        // apart: settled halfway.
        let cycle = (iteration > settle && (ds + last_step).norm() < 1e-7)
            .then(covariance)
            .filter(|cov| ds.norm() < CYCLE_MAX_STEP_SIGMAS * cov.trace().max(0.0).sqrt());
        let taken = if cycle.is_some() { 0.5 } else { 1.0 };
        shift += ds * taken;
        for k in 0..=slices {
            profile[k] += step[2 + k] * taken;
        }
        last_step = ds;
        if iteration > settle && (ds.norm() < 1e-7 || cycle.is_some()) {
            let cov = cycle.unwrap_or_else(covariance);
            return Some(AxisFit {
                shift,
                cov,
                sigma: scale,
                top_slope: ((profile[1] - profile[0]) / slice).abs(),
                iterations: iteration,
            });
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Plane;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A face at z = 0 (normal +z) with a hole of radius `r` about `axis`, sampled on a square
    /// grid of `step`, its rim rolled off by a 45° chamfer `chamfer` mm deep (0: a sharp edge),
    /// and the wall seen on the +x side only, down to 1.2 mm; depth noise `noise` (mm).
    fn rim(axis: Point2<f64>, r: f64, chamfer: f64, step: f64, noise: f64) -> Vec<Point3<f64>> {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut pts = Vec::new();
        let n = (2.0 * (r + 3.0) / step) as i64;
        for i in -n..=n {
            for j in -n..=n {
                let q = Point2::new(i as f64 * step * 0.5, j as f64 * step * 0.5);
                let rho = (q - axis).norm();
                let z = if rho >= r + chamfer {
                    0.0
                } else if rho >= r {
                    -(r + chamfer - rho)
                } else {
                    continue;
                };
                pts.push(Point3::new(
                    q.x,
                    q.y,
                    z + noise * rng.random_range(-1.7..1.7),
                ));
            }
        }
        // The far wall: 1.2 mm of it on the +x half.
        let turns = (std::f64::consts::PI * r / step) as usize;
        for k in 0..turns {
            let a = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * k as f64 / turns as f64;
            for m in 1..=(1.2 / step) as usize {
                let z = -chamfer - m as f64 * step;
                pts.push(Point3::new(
                    axis.x + r * a.cos(),
                    axis.y + r * a.sin(),
                    z + noise * rng.random_range(-1.7..1.7),
                ));
            }
        }
        pts
    }

    fn setup(edge: Point2<f64>, r: f64, noise: f64) -> ProfileSetup {
        let plane = Plane::through(&Point3::origin(), &Vector3::z());
        ProfileSetup {
            frame: PlaneFrame {
                origin: Point3::origin(),
                e1: Vector3::x(),
                e2: Vector3::y(),
                plane,
            },
            edge: (edge, r),
            face_band_mm: 3.5 * noise,
            noise_mm: noise,
            spacing_mm: 0.06,
            viewpoint: None,
        }
    }

    #[test]
    fn a_chamfer_seen_all_round_gives_the_axis_whatever_the_edge_guess() {
        let axis = Point2::new(0.0123, -0.0071);
        let pts = rim(axis, 15.75, 0.5, 0.12, 0.015);
        // The edge circle is off by 20 µm and 0.3 mm too large: the profile absorbs the radius.
        let got = fit_rim_profile(&pts, &setup(Point2::new(0.03, 0.0), 16.05, 0.015))
            .expect("a chamfer seen all round");
        let err = (got.center - axis).norm();
        assert!(err < 0.002, "axis off by {err} mm");
        assert!(got.slices >= 5, "{} slices", got.slices);
        // A 45° chamfer runs in by one millimetre per millimetre of depth.
        assert!((got.top_slope - 1.0).abs() < 0.1, "slope {}", got.top_slope);
        // The standard error is of the size of the error, not orders away.
        let std = got.center_cov.trace().sqrt();
        assert!(std > 1e-5 && std < 0.003, "std {std}");
        // The wall, seen on one side only, is left out: the fit stops above it.
        assert!(
            got.depth_mm.1 <= 0.5 + 0.03 + 3.5 * 0.015,
            "{:?}",
            got.depth_mm
        );
    }

    #[test]
    fn an_axis_that_drifts_down_the_roll_off_is_found() {
        let axis = Point2::new(0.0123, -0.0071);
        let plain = rim(axis, 15.75, 0.5, 0.12, 0.015);
        let s = setup(Point2::new(0.03, 0.0), 16.05, 0.015);
        let got = fit_rim_profile(&plain, &s).expect("a chamfer seen all round");
        assert_eq!(got.axis_drift_mm, None, "one axis at every depth");
        // The lower part of the chamfer on the −x side pulled 30 µm in towards the axis, as a
        // scanner's lift of the pixels next to a depth jump does.
        let lifted: Vec<Point3<f64>> = plain
            .iter()
            .map(|p| {
                let v = Point2::new(p.x, p.y) - axis;
                if p.z < -0.3 && p.z > -0.5 && v.x < 0.0 {
                    let inward = v.normalize() * 0.03;
                    Point3::new(p.x - inward.x, p.y - inward.y, p.z)
                } else {
                    *p
                }
            })
            .collect();
        let got = fit_rim_profile(&lifted, &s).expect("a chamfer seen all round");
        let drift = got.axis_drift_mm.expect("the lower half's axis moves");
        // The lower half's axis moves towards +x, away from the points pulled in, and takes
        // the whole fit's more than half way with it: the upper half's is the farther.
        assert!(drift.x < -0.002 && drift.x > -0.03, "{drift:?}");
        assert!(drift.y.abs() < 0.3 * drift.x.abs(), "{drift:?}");
        let (report, _) = judge_rim_profile(Some(got), &s, 0.002);
        assert_eq!(report.axis_drift_mm, Some(drift.norm()));
    }

    #[test]
    fn an_axis_far_from_the_edge_centre_is_reported_not_used() {
        let s = setup(Point2::new(0.0, 0.0), 15.75, 0.015);
        let fit = |x: f64| RimProfile {
            center: Point2::new(x, 0.0),
            center_cov: Matrix2::identity() * 0.001f64.powi(2),
            axis_drift_mm: None,
            depth_selection_mm: None,
            depth_mm: (0.05, 0.3),
            slices: 8,
            points: 1000,
            rms_mm: 0.02,
            top_slope: 1.0,
            iterations: 5,
        };
        // Edge std 2 µm, profile 1.4 µm: the limit is 5 × 2.45 µm = 12.2 µm.
        let (near, kept) = judge_rim_profile(Some(fit(0.010)), &s, 0.002);
        assert!(near.used && kept.is_some(), "{}", near.reason);
        assert_eq!(near.shift_mm, Some(0.010));
        let (far, dropped) = judge_rim_profile(Some(fit(0.015)), &s, 0.002);
        assert!(!far.used && dropped.is_none());
        assert!(
            far.reason.contains("not a surface of revolution"),
            "{}",
            far.reason
        );
        let (none, _) = judge_rim_profile(None, &s, 0.002);
        assert!(!none.used && none.depth_mm.is_none() && none.reason.contains("seen all round"));
    }

    #[test]
    fn plane_standard_errors_map_onto_the_scanner_axes() {
        let s = setup(Point2::new(0.0, 0.0), 15.75, 0.015);
        let cov = Matrix2::new(4.0, 0.0, 0.0, 9.0);
        assert_eq!(plane_std(&s.frame, &cov), Vector3::new(2.0, 3.0, 0.0));
    }

    #[test]
    fn a_sharp_edge_with_a_one_sided_wall_has_no_profile() {
        let axis = Point2::new(0.0, 0.0);
        let pts = rim(axis, 15.75, 0.0, 0.12, 0.015);
        assert_eq!(
            fit_rim_profile(&pts, &setup(axis, 15.75, 0.015)),
            None,
            "only the far wall lies below the face"
        );
    }
}
