//! The hole's wall on the side away from the scanner, against the nominal bore: a check on the
//! centre that does not depend on how the scanner treats the pixels at the edge.
//!
//! Where a scanner mixes or drops the pixels whose footprint straddles a depth jump (a
//! footprint averaged over its sub-rays, an interpolated depth map), the side of the hole
//! nearer the scanner, where the face runs into the deep hole, loses its edge pixels, and a
//! face-only export keeps no trace of them (their depths lie past its cut). The side away from
//! the scanner, where the face runs into the wall it sees, keeps its own. That side's edge
//! then lies where it is and the near side's up to half a footprint out, which a circle's
//! centre and radius absorb whole: on an independent simulator's face-only exports with every
//! jump pixel mixed the centre lay 24–144 µm (0.13–0.38 spacings) towards the scanner at 12–53
//! of its standard errors, every gate passed, and no shape of the edge showed it
//! (docs/TUNING.md, sessions 38–40).
//!
//! The wall below the edge on the far side is seen going down from it, each point where its
//! ray meets it, and it is the bore: a cylinder of the nominal radius (the centring hole is
//! made to H7) about the hole's axis, whatever the rim above it does. So its points within the
//! first millimetre below the face band, fitted as an arc of the bore's radius, give the axis
//! along the view independently of the edge pixels. The wall is taken as evidence only where
//! it is plainly a cylinder:
//! - at least [`MIN_POINTS`] points, taken from [`DEPTH_FROM_BAND_SIGMAS`] noise σ below the
//!   band (so that noise does not choose which of the wall's top points enter);
//! - their robust scatter about the arc at most [`MAX_SCATTER_PER_LATERAL_NOISE`] of the
//!   lateral noise σ tan θ that depth noise along the rays gives them, and
//!   [`SCATTER_FLOOR_SPACINGS`] of a spacing (a roll-off or mixed pixels on the far side
//!   scatter far more);
//! - the arcs of its upper and lower halves in depth agree along the view to within
//!   [`HALVES_SIGMAS`] of their combined standard errors or [`HALVES_FLOOR_SPACINGS`] of a
//!   spacing (a rounded or chamfered rim's roll-off, where it reaches the wall, puts the upper
//!   half further out: the real Photoneo scans' halves lay 65–310 µm apart).
//!
//! Where the whole is not plain, its top may be what is disturbed (the pixels where the face
//! meets the wall mixed, a roll-off's foot): its lower half in depth alone is fitted again and
//! taken where it is plain by the same tests, as weaker evidence ([`WallPart::LowerHalf`]): a
//! chamfer's foot can pass for the bore there.
//!
//! The wall's own standard error along the view is its fit's, half its halves' difference, and
//! a quarter of the bore's tolerance (the arc's radius is the middle of the H7 zone, a quarter
//! of IT7 above the nominal). Where the centre and the wall's axis lie more than
//! [`AGREEMENT_SIGMAS`] of their combined standard errors apart along the view, either may be
//! the one that is off, and their difference goes into the centre's standard errors there;
//! where the wall was plain as a whole, the pipeline also takes its axis along the view (where
//! such a wall disagreed on the simulated scans, it was the nearer in 14 of 15; its lower half
//! alone in 2 of 5).

use super::super::hole::PlaneFrame;
use super::super::scan::robust_sigma;
use super::quantile;
use super::veil::below_band;
use crate::geometry::huber_weight;
use nalgebra::{Matrix2, Point2, Point3, Vector2};

/// Fewest wall points taken as evidence.
pub const MIN_POINTS: usize = 30;

/// The wall's points are taken from this many noise σ below the face band down.
pub const DEPTH_FROM_BAND_SIGMAS: f64 = 2.0;

/// The largest robust scatter of the wall's points about its arc, in lateral noise σ tan θ.
/// The ray-traced face-only walls of sharp rims scattered 0.9–2.5 of it; where a roll-off or
/// the far side's mixed pixels entered, 3–35 (docs/TUNING.md).
pub const MAX_SCATTER_PER_LATERAL_NOISE: f64 = 2.5;

/// ...plus this share of the point spacing (where the lateral noise is small, the wall's top
/// pixels still scatter by a little of a pixel).
pub const SCATTER_FLOOR_SPACINGS: f64 = 0.02;

/// The upper and lower halves' arcs may lie this many combined standard errors apart...
pub const HALVES_SIGMAS: f64 = 3.0;

/// ...or this share of the point spacing (the wall's top pixels meet the edge within a pixel).
pub const HALVES_FLOOR_SPACINGS: f64 = 0.1;

/// The wall's axis and the centre disagree where they lie this many combined standard errors
/// apart along the view.
pub const AGREEMENT_SIGMAS: f64 = 3.0;

/// The first window about the nominal arc (in spacings): the centre may be a few tenths of a
/// spacing off along the view.
const FIRST_WINDOW_SPACINGS: f64 = 2.0;

/// Later windows: this many robust scatters about the fitted arc (at least as many lateral
/// noise σ, and [`MIN_WINDOW_SPACINGS`]).
const WINDOW_SCATTERS: f64 = 3.0;

/// The narrowest window (in spacings).
const MIN_WINDOW_SPACINGS: f64 = 0.05;

/// Rounds of fitting and narrowing the window.
const ROUNDS: usize = 4;

/// Huber's constant, in robust σ of the residuals.
const HUBER_SIGMAS: f64 = 2.0;

/// What the check needs.
#[derive(Debug, Clone, Copy)]
pub struct WallSetup {
    /// The face plane (normal towards the viewpoint) and its plane coordinates, whose first
    /// axis points towards the scanner.
    pub frame: PlaneFrame,
    /// The centre to check (plane coordinates, mm).
    pub centre: Point2<f64>,
    /// The bore's nominal radius (mm) and its diameter's tolerance IT7 (mm).
    pub bore: (f64, f64),
    /// The face band (mm): points within it of the face plane are face points.
    pub face_band_mm: f64,
    /// The face's depth noise σ (mm).
    pub noise_mm: f64,
    /// The face's point spacing (mm).
    pub spacing_mm: f64,
    /// The lateral noise σ tan θ of points seen at the view angle θ (mm).
    pub lateral_noise_mm: f64,
}

/// Which of the wall's points the arc was fitted to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WallPart {
    /// All of the wall's points within the first millimetre below the band: the wall was
    /// plain as a whole.
    Whole,
    /// Only those below the whole's median depth: the whole was not plain (its top disturbed
    /// by mixed pixels where the face meets it, or a roll-off's or chamfer's foot), its lower
    /// half was. Weaker evidence: a chamfer's foot can pass for the bore there.
    LowerHalf,
}

/// The far wall's arc, where it is plainly a cylinder.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FarWall {
    /// Which of the wall's points were fitted.
    pub part: WallPart,
    /// Wall points fitted.
    pub points: usize,
    /// The wall's axis less the centre, along the view (mm; negative: away from the scanner).
    pub offset_mm: f64,
    /// That offset's standard error from the wall's side (mm): its fit's, half its halves'
    /// difference, and a quarter of the bore's tolerance.
    pub std_mm: f64,
    /// The wall points' robust scatter about the arc (mm).
    pub scatter_mm: f64,
}

impl FarWall {
    /// Whether the wall disagrees with a centre of standard error `centre_std_mm` along the
    /// view (mm) past [`AGREEMENT_SIGMAS`].
    pub fn disagrees(&self, centre_std_mm: f64) -> bool {
        self.offset_mm.abs() > AGREEMENT_SIGMAS * centre_std_mm.hypot(self.std_mm)
    }
}

/// The far wall of the points `points` about the setup's centre, or None where fewer than
/// [`MIN_POINTS`] lie there or the wall is not plainly a cylinder (see the module docs).
pub fn far_wall(points: &[Point3<f64>], setup: &WallSetup) -> Option<FarWall> {
    let s = setup.spacing_mm;
    let (nominal, tolerance) = setup.bore;
    // The middle of the H7 zone: the diameter lies between the nominal and a tolerance above.
    let radius = nominal + 0.25 * tolerance;
    let top = setup.face_band_mm + DEPTH_FROM_BAND_SIGMAS * setup.noise_mm;
    let candidates: Vec<(Vector2<f64>, f64)> = points
        .iter()
        .filter_map(|p| {
            let depth = -setup.frame.plane.signed_distance(p);
            let q = setup.frame.to_2d(p) - setup.centre;
            (below_band(depth, setup.face_band_mm) && depth > top && q.x < 0.0)
                .then_some((q, depth))
        })
        .collect();
    let whole = fit_rounds(
        &candidates,
        Vector2::zeros(),
        FIRST_WINDOW_SPACINGS * s,
        radius,
        setup,
    )?;
    let arc = (radius, tolerance);
    if let Some(w) = plain(&whole, WallPart::Whole, arc, setup) {
        return Some(w);
    }
    // Where the whole is not plain, the wall's top may be what is disturbed (the pixels where
    // the face meets it mixed, a roll-off's foot): its lower half in depth alone, from the
    // whole's axis, plain by the same tests.
    let median = median_depth(&whole.wall);
    let lower: Vec<(Vector2<f64>, f64)> = candidates
        .iter()
        .filter(|(_, d)| *d > median)
        .copied()
        .collect();
    let part = fit_rounds(
        &lower,
        whole.fit.axis,
        narrowed_window(&whole.fit, setup),
        radius,
        setup,
    )?;
    plain(&part, WallPart::LowerHalf, arc, setup)
}

/// The wall points within a window about an arc, and the arc fitted to them.
struct WallFit {
    /// The points (plane coordinates relative to the centre, mm) and their depths below the
    /// face (mm).
    wall: Vec<(Vector2<f64>, f64)>,
    /// The arc.
    fit: ArcFit,
}

/// [`ROUNDS`] of taking the candidates within `window` (mm) of the arc of `radius` about the
/// axis, from `start`, and fitting the arc to them, the window narrowing to
/// [`narrowed_window`]; None where fewer than [`MIN_POINTS`] lie in a window.
fn fit_rounds(
    candidates: &[(Vector2<f64>, f64)],
    start: Vector2<f64>,
    window: f64,
    radius: f64,
    setup: &WallSetup,
) -> Option<WallFit> {
    let (mut axis, mut window) = (start, window);
    let mut last = None;
    for _ in 0..ROUNDS {
        let wall: Vec<(Vector2<f64>, f64)> = candidates
            .iter()
            .filter(|(q, _)| ((q - axis).norm() - radius).abs() < window)
            .copied()
            .collect();
        if wall.len() < MIN_POINTS {
            return None;
        }
        let qs: Vec<Vector2<f64>> = wall.iter().map(|(q, _)| *q).collect();
        let fit = fit_arc(&qs, axis, radius)?;
        axis = fit.axis;
        window = narrowed_window(&fit, setup);
        last = Some(WallFit { wall, fit });
    }
    last
}

/// The next window about a fitted arc (mm): [`WINDOW_SCATTERS`] of its scatter, at least as
/// many lateral noise σ, and [`MIN_WINDOW_SPACINGS`].
fn narrowed_window(fit: &ArcFit, setup: &WallSetup) -> f64 {
    (WINDOW_SCATTERS * fit.scatter)
        .max(WINDOW_SCATTERS * setup.lateral_noise_mm)
        .max(MIN_WINDOW_SPACINGS * setup.spacing_mm)
}

/// The median depth of wall points (mm).
fn median_depth(wall: &[(Vector2<f64>, f64)]) -> f64 {
    let mut depths: Vec<f64> = wall.iter().map(|(_, d)| *d).collect();
    depths.sort_by(f64::total_cmp);
    quantile(&depths, 0.5)
}

/// The wall fitted (`part` of it, to the arc of radius `arc.0` about the axis; `arc.1` the
/// bore diameter's tolerance IT7, mm), where it is plainly a cylinder: its scatter within the
/// limit and its upper and lower halves in depth agreeing along the view (see the module docs).
fn plain(
    wall: &WallFit,
    part: WallPart,
    (radius, tolerance): (f64, f64),
    setup: &WallSetup,
) -> Option<FarWall> {
    let s = setup.spacing_mm;
    let fit = &wall.fit;
    if fit.scatter
        > MAX_SCATTER_PER_LATERAL_NOISE * setup.lateral_noise_mm + SCATTER_FLOOR_SPACINGS * s
    {
        return None;
    }
    // The upper and lower halves in depth, each along the view only.
    let median = median_depth(&wall.wall);
    let half = |upper: bool| -> Option<(f64, f64)> {
        let qs: Vec<Vector2<f64>> = wall
            .wall
            .iter()
            .filter(|(_, d)| (*d <= median) == upper)
            .map(|(q, _)| *q)
            .collect();
        fit_along_view(&qs, fit.axis, radius)
    };
    let ((upper, upper_std), (lower, lower_std)) = (half(true)?, half(false)?);
    let apart = (upper - lower).abs();
    if apart > (HALVES_SIGMAS * upper_std.hypot(lower_std)).max(HALVES_FLOOR_SPACINGS * s) {
        return None;
    }
    Some(FarWall {
        part,
        points: wall.wall.len(),
        offset_mm: fit.axis.x,
        std_mm: fit
            .cov
            .m11
            .max(0.0)
            .sqrt()
            .hypot(0.5 * apart)
            .hypot(0.25 * tolerance),
        scatter_mm: fit.scatter,
    })
}

/// An arc of fixed radius fitted to wall points.
struct ArcFit {
    /// Its axis (plane coordinates relative to the centre, mm).
    axis: Vector2<f64>,
    /// The points' robust scatter about it (mm).
    scatter: f64,
    /// The axis's covariance (mm²).
    cov: Matrix2<f64>,
}

/// Gauss–Newton with Huber weights on |qᵢ − a| − `radius` over the axis a, from `start`; None
/// where the normal equations are singular.
fn fit_arc(qs: &[Vector2<f64>], start: Vector2<f64>, radius: f64) -> Option<ArcFit> {
    let mut axis = start;
    for _ in 0..30 {
        let (normal, rhs, _) = normal_equations(qs, axis, radius);
        let step = normal.try_inverse()? * rhs;
        axis += step;
        if step.norm() < 1e-9 {
            break;
        }
    }
    let (normal, _, scatter) = normal_equations(qs, axis, radius);
    Some(ArcFit {
        axis,
        scatter,
        cov: normal.try_inverse()? * scatter * scatter,
    })
}

/// The Huber-weighted normal equations of the arc's axis at `axis`, and the residuals' robust
/// scatter (1.4826 × their median absolute deviation) the weights take.
fn normal_equations(
    qs: &[Vector2<f64>],
    axis: Vector2<f64>,
    radius: f64,
) -> (Matrix2<f64>, Vector2<f64>, f64) {
    let residuals: Vec<f64> = qs.iter().map(|q| (q - axis).norm() - radius).collect();
    let scatter = robust_scatter(&residuals);
    let mut normal = Matrix2::zeros();
    let mut rhs = Vector2::zeros();
    for (q, r) in qs.iter().zip(&residuals) {
        let d = q - axis;
        let j = -d / d.norm().max(1e-12);
        let w = huber_weight(*r, HUBER_SIGMAS * scatter);
        normal += w * j * j.transpose();
        rhs -= w * j * *r;
    }
    (normal, rhs, scatter)
}

/// The arc's axis moved along the view only (the first plane axis) from `axis`, and its
/// standard error (mm): Gauss–Newton on the first unknown of [`normal_equations`]; None where
/// fewer than two points are given.
fn fit_along_view(qs: &[Vector2<f64>], axis: Vector2<f64>, radius: f64) -> Option<(f64, f64)> {
    if qs.len() < 2 {
        return None;
    }
    let mut at = axis;
    let mut info = 0.0;
    let mut scatter = 0.0;
    for _ in 0..30 {
        let (normal, rhs, s) = normal_equations(qs, at, radius);
        if normal.m11 <= 0.0 {
            return None;
        }
        (info, scatter) = (normal.m11, s);
        let step = rhs.x / normal.m11;
        at.x += step;
        if step.abs() < 1e-9 {
            break;
        }
    }
    Some((at.x, scatter / info.sqrt()))
}

/// The residuals' robust scatter (1.4826 × their median absolute deviation, [`robust_sigma`]),
/// at least 1e-7 mm.
fn robust_scatter(v: &[f64]) -> f64 {
    robust_sigma(&mut v.to_vec()).max(1e-7)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Plane;
    use nalgebra::Vector3;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal, Uniform};

    /// Points of a bore of radius 15.75 mm about the origin below the face z = 0 (normal +z),
    /// on the side away from a scanner towards +x (angles 110°–250°), every 0.5° and 0.02 mm of
    /// depth from 0.05 to 1.1 mm, their distance from the axis `profile(depth)` scattered by
    /// 3 µm (a seeded draw).
    fn far_side(mut profile: impl FnMut(f64) -> f64) -> Vec<Point3<f64>> {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let lateral = Normal::new(0.0, 0.003).unwrap();
        let mut pts = Vec::new();
        for k in 0..=280 {
            let a = (110.0 + 0.5 * k as f64).to_radians();
            for m in 0..=52 {
                let depth = 0.05 + 0.02 * m as f64;
                let rho = profile(depth) + lateral.sample(&mut rng);
                pts.push(Point3::new(rho * a.cos(), rho * a.sin(), -depth));
            }
        }
        pts
    }

    /// The check about `centre` (plane coordinates, mm) of an ISO 9409-1-50 bore (Ø 31.5 H7,
    /// IT7 25 µm): 0.15 mm spacing, 14 µm noise (a band of 3.5 σ), 3 µm lateral noise.
    fn setup(centre: Point2<f64>) -> WallSetup {
        WallSetup {
            frame: PlaneFrame {
                origin: Point3::origin(),
                e1: Vector3::x(),
                e2: Vector3::y(),
                plane: Plane::through(&Point3::origin(), &Vector3::z()),
            },
            centre,
            bore: (15.75, 0.025),
            face_band_mm: 0.049,
            noise_mm: 0.014,
            spacing_mm: 0.15,
            lateral_noise_mm: 0.003,
        }
    }

    #[test]
    fn a_sharp_bore_gives_the_axis_along_the_view_whatever_the_edge_said() {
        let wall = far_side(|_| 15.75);
        // An edge centre 60 µm towards the scanner (the near side's pixels lost): the wall's
        // axis lies that far back, to within what the bore's tolerance allows (the arc is a
        // quarter of IT7 larger than the nominal, which moves its axis about 8 µm towards the
        // scanner here), and disagrees with a centre of 5 µm standard error.
        let off = far_wall(&wall, &setup(Point2::new(0.06, 0.01))).expect("a plain wall");
        assert!(off.points > 5000, "{off:?}");
        assert!((off.offset_mm + 0.06).abs() < 0.0125, "{off:?}");
        assert!(off.std_mm >= 0.25 * 0.025 && off.std_mm < 0.008, "{off:?}");
        assert!(off.disagrees(0.005));
        // The centre where the axis is: within the tolerance's allowance, no disagreement.
        let on = far_wall(&wall, &setup(Point2::origin())).expect("a plain wall");
        assert!(on.offset_mm.abs() < 0.0125, "{on:?}");
        assert!(!on.disagrees(0.005), "{on:?}");
        // Too few points (a sliver of the arc) say nothing.
        let sliver: Vec<Point3<f64>> = wall.iter().take(29).copied().collect();
        assert_eq!(far_wall(&sliver, &setup(Point2::origin())), None);
    }

    #[test]
    fn a_rims_roll_off_down_the_first_millimetre_is_not_taken_for_the_wall() {
        // A 1.2 mm rounded rim (tangent to the face and the bore): within the first millimetre
        // below the band every point lies on the roll-off, further out the higher it is.
        let r = 1.2;
        let rolled = far_side(|d: f64| 15.75 + r - (r * r - (r - d.min(r)).powi(2)).sqrt());
        assert_eq!(far_wall(&rolled, &setup(Point2::new(0.06, 0.0))), None);
        // A 0.3 mm chamfer above the bore: the wall below it is a cylinder again, and the
        // window narrows onto it (the chamfer's points lie outside the arc), giving the axis.
        let chamfered = far_side(|d: f64| 15.75 + (0.3 - d).max(0.0));
        let w = far_wall(&chamfered, &setup(Point2::new(0.06, 0.0))).expect("the bore below");
        assert!((w.offset_mm + 0.06).abs() < 0.0125, "{w:?}");
        assert_eq!(w.part, WallPart::Whole);
    }

    #[test]
    fn a_wall_whose_top_is_mixed_is_taken_from_its_lower_half() {
        // The wall's top pixels mix it with the face beside it: down to 0.5 mm every one lies
        // 30–60 µm further out (a random share). The whole is not plain; its lower half is the
        // bore, plain, and gives the axis, as weaker evidence.
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let share = Uniform::new(0.03, 0.06).unwrap();
        let mixed = far_side(|d: f64| 15.75 + if d < 0.5 { share.sample(&mut rng) } else { 0.0 });
        let w = far_wall(&mixed, &setup(Point2::new(0.06, 0.0))).expect("the lower half");
        assert_eq!(w.part, WallPart::LowerHalf);
        assert!((w.offset_mm + 0.06).abs() < 0.0125, "{w:?}");
        assert!(w.disagrees(0.005));
        // A sharp bore is plain as a whole.
        let sharp = far_wall(&far_side(|_| 15.75), &setup(Point2::origin())).expect("plain");
        assert_eq!(sharp.part, WallPart::Whole);
    }
}
