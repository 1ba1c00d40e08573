//! The veil of mixed pixels below the near side of the hole's edge, and where it says that
//! side's edge lies.
//!
//! Where a scanner mixes the pixels that straddle a depth jump (a time-of-flight camera, an
//! interpolated depth map), a pixel whose footprint covers the edge returns a depth between the
//! face and what lies beyond it. On the side of the hole nearer the scanner, where it looks over
//! the edge into the hole, those are the edge's own pixels. Where every one of them is mixed,
//! the face band loses them, and in a resampled cloud the cells that take one in leave the band
//! too. That side's boundary then lies up to a pixel out, and the centre moves towards the
//! scanner: 50–100 µm at 0.12 mm spacing, at two to three of its standard errors. The far side,
//! where the wall is seen going down from the edge, has no jump and keeps its pixels, unless
//! the wall's rows lie so far apart in depth that they are a jump too (0.3 mm spacing at tilts
//! under 17°): then both sides are out, and the near side's excess bounds how far the centre
//! moved rather than giving it.
//!
//! The mixed pixels themselves lie below the band, each on the ray through its pixel's centre.
//! Followed back up its ray to the face plane, one lands where its pixel looks at the plane:
//! within about half a pixel of the edge, on the face's side or the hole's. So the veil of them
//! within the first millimetre below the band straddles the edge, and its median crossing is
//! the near side's edge. The veil is taken as evidence only where it is plain:
//! - at least [`MIN_POINTS`] points, and [`MIN_PER_EDGE_PIXEL`] per edge pixel of the near half
//!   (per millimetre of depth the cloud holds below the band: an export may be cut short of it);
//! - depths that do not follow where the points cross: a rank correlation within
//!   ±[`MAX_DEPTH_RANK_CORRELATION`]. A rounded or chamfered rim's roll-off, the other thing
//!   below the band there, deepens inwards: −0.4 to −1 on simulated rims, against −0.1 to
//!   +0.17 for veils (docs/TUNING.md).
//!
//! Where the near side's samples lie more than [`MIN_EXCESS_SPACINGS`] of a spacing beyond the
//! veil's median, that side lost its edge pixels. With a share of them mixed, the widest bins
//! keep an unmixed one and the excess stayed within −0.3 to +0.25 spacings (once 0.35, at 51 %
//! mixed); with every one mixed it was mostly 0.55–1.0, on two scans of a random sweep 0.42 and
//! 0.47 (those scans 45.5 and 53.1 µm off at 3.4 and 13.4 µm standard errors): the limit lies
//! between. A veil [`THIN_VEIL_EXCESS_SPACINGS`] or more inside the samples needs only
//! [`THIN_VEIL_SHARE`] of the density: so far out, it is not the unmixed pixels' case; between
//! the two excesses the share needed falls in proportion (a veil 0.78 spacings inside at 0.92 of
//! the density is as plain as either end: our simulator's face-only scan of a 100 mm flange at
//! 0.33 mm was 96 µm off at |e|²/σ² 21 by the two ends alone; docs/TUNING.md, session 42). The
//! boundary method then adds what that excess would do to the centre to its standard errors.
//!
//! Short of plain, a veil still counts in part, by its share ([`NearSideVeil::share`], the
//! product of its parts; the lattice method adds a fourth, [`VeilShare::pairs`]):
//! - a count short of the density by less than [`COUNT_SIGMAS`] of its own Poisson deviation
//!   (√ of the count needed) is in proportion ([`count_share`]): a sparse scan's near half holds
//!   few edge pixels, and the count cannot tell a veil just under the density from a plain one;
//! - depths that follow their crossings more than a veil's but less than a roll-off's alone
//!   (|ρ| between [`MAX_DEPTH_RANK_CORRELATION`] and [`MIXED_DEPTH_RANK_CORRELATION`]) are a
//!   veil over a roll-off, in proportion ([`depth_share`]);
//! - an excess between [`SHARE_MIXED_EXCESS_SPACINGS`], as far as a share of mixed pixels puts
//!   the samples, and [`MIN_EXCESS_SPACINGS`] is in proportion ([`excess_share`]).
//!
//! Our simulator's 100 mm flange at 0.58 mm spacing in 0.685 mm cubes, with an 0.85 mm round and
//! every jump pixel flying, loses the near side's edge pixel (the roll-off within the band is
//! about a pixel wide) and its centres lie 87–318 µm off, mostly towards the scanner; their veils
//! held 34–47 points against 42–54 needed, or −0.38 of rank correlation, and five of 28 scans
//! lay at 2.5–4.9 of their standard errors, now within 1.3. A resampled 125 mm flange at 0.3 mm
//! with every jump pixel mixed lay 0.38 spacings beyond its veil: 73.9 µm off at 7.9 standard
//! errors, now 1.2. Over 810 scans of both simulators' sweeps the silent ones (gate passed, more
//! than 10 µm off at |e|²/Σσ² > 9) went 13 → 6, with the lattice's pairs as a fourth part
//! (`flange::tcp`); eight good scans were made at least twice as cautious as they needed. Of the
//! 27 real scans, 8 changed (their mean |e|²/Σσ², leave-one-out affine, 1.48 → 1.45). No centre
//! moved (docs/TUNING.md, session 46).
//!
//! A veil straddles the edge where a mixed pixel's depth does not depend on how much of its
//! footprint lies on the face (as for our simulator's flying pixels). Where the depth is the
//! footprint's mean (the independent ray-traced simulator's sub-rays), only pixels mostly on the
//! face lie within the first millimetre: their veil is a narrow strip on the face's side of the
//! edge, the face pixels of that strip are the ones the band lost, and the samples lie at its
//! outer end. So a veil found wholly inside the near half's samples is evidence too, where
//! - its crossings reach no further than [`STRIP_MAX_REACH_SPACINGS`] beyond the samples'
//!   median, and [`STRIP_MIN_INSIDE_SHARE`] of them lie inside it (with every jump pixel mixed
//!   the ray-traced strips reached −0.04 to +0.09 spacings, 67–98 % inside; where only a share
//!   is mixed, the veil's pixels lie among the face's: ours reached 0.42–0.92 spacings, the
//!   ray-traced full scans' were 4–45 % inside);
//! - it spans at most [`STRIP_MAX_WIDTH_SPACINGS`] between its 5th and 95th percentile
//!   crossings (the pixels of one edge row: 0.21–0.37 spacings; the roll-off of a sparse
//!   scan's rounded rim that passes the other tests 0.49–0.95, a straddling veil 1.3–2);
//! - its depths follow their crossings less closely than a roll-off's (|ρ| ≤
//!   [`STRIP_MAX_DEPTH_RANK_CORRELATION`]: a footprint deepens inwards too, more of it over the
//!   hole, but with the scatter of how each one meets the edge: −0.63 to +0.19, one −0.91;
//!   narrow roll-offs −0.98 to −1).
//!
//! Its excess is how far the samples lie beyond the strip's inner end (its 5th percentile), with
//! no least excess. On the ray-traced face-only exports with every jump pixel mixed (0.12–0.3 mm
//! spacing, 20–60 µm off along the view) each set's mean |e|²/σ² went from 13–42 to 0.5–1.8
//! (one 6.2: of its four scans, the one with ρ −0.91 is not taken), on its full scans averaged
//! into cubes from 4.1 and 17.6 to 0.85 and 1.1. Of 975 other scans (our simulator's sets and
//! sweeps, the ray-traced ones with a share of the pixels mixed, the real session) two show such
//! a strip, one of them a ray-traced full scan with every jump pixel mixed (docs/TUNING.md).
//!
//! The lattice method meets the same veil where the noise is large against the spacing: mixed
//! pixels on the near side then pass its surface test and end pairs half a pixel out, towards
//! the scanner. Where most of that side's pairs span mixed pixels (the lattice's own evidence
//! that its edge pixels are mixed) the veil is taken against its pair midpoints
//! ([`near_side_veil_of_midpoints`]), and what it says goes into the standard errors the same
//! way. Without that evidence a rounded rim's roll-off, whose noisy depths correlate with their
//! crossings by only −0.2 to −0.3, passed for a veil 1.5–1.65 spacings inside the midpoints on
//! scans 2.5–11.6 µm off (docs/TUNING.md, session 39).

use super::super::hole::PlaneFrame;
use super::profile::ROLL_OFF_MAX_MM;
use super::quantile;
use super::rim_surface::RayPoint;
use crate::geometry::Circle3;
use nalgebra::{Point2, Point3, Vector2};

/// Fewest veil points taken as evidence.
pub const MIN_POINTS: usize = 20;

/// Fewest veil points per edge pixel of the near half (its arc over the spacing) and millimetre
/// of depth below the face band that the cloud holds (see `depth_reach_share`) for a plain veil
/// (a few fewer count in part, [`count_share`]). With every
/// jump pixel mixed the simulated veils held 0.4–0.9, with 30 % mixed 0.13–0.24 (where they
/// say nothing: the widest bins keep an unmixed pixel) and two merged views 0.13–0.20.
pub const MIN_PER_EDGE_PIXEL: f64 = 0.3;

/// Largest rank correlation (either sign) between the veil points' depths and their distances
/// from the axis of a plain veil (see the module docs; up to [`MIXED_DEPTH_RANK_CORRELATION`]
/// it counts in part).
pub const MAX_DEPTH_RANK_CORRELATION: f64 = 0.3;

/// From this rank correlation (either sign) on, a window's depths follow their distances as a
/// rim's roll-off alone does, and the window is not taken for a veil; between
/// [`MAX_DEPTH_RANK_CORRELATION`] and this, it holds a veil over a roll-off, and its term is
/// weighted by the veil's share ([`depth_share`]). Roll-offs without mixed pixels at a plain
/// veil's density gave −0.83 to −0.98 (12 windows of four simulated sweeps); a 100 mm flange at 0.58 mm spacing with a
/// 0.85 mm round and every jump pixel mixed, 42 points of which about three quarters flew, gave
/// −0.38 (220 µm off, the veil's term 232 µm; docs/TUNING.md, session 46).
pub const MIXED_DEPTH_RANK_CORRELATION: f64 = 0.6;

/// Up to this excess (in spacings) of the near half's samples over a veil's median, a share of
/// mixed pixels explains it (−0.3 to +0.25 on our simulator's scans with 30–51 % of the jump
/// pixels mixed, once 0.35); from there to [`MIN_EXCESS_SPACINGS`] the veil counts in part
/// ([`excess_share`]): a resampled 125 mm flange at 0.3 mm with every jump pixel mixed lay 0.38
/// beyond its veil, 74 µm off at 7.9 standard errors (docs/TUNING.md, session 46).
pub const SHARE_MIXED_EXCESS_SPACINGS: f64 = 0.25;

/// A window's count below the density a plain veil needs by this many of its Poisson standard
/// deviations still counts in part ([`count_share`]).
pub const COUNT_SIGMAS: f64 = 2.0;

/// Least excess (in spacings) of the near half's samples over the veil's median that counts
/// wholly as a side that lost its edge pixels (see the module docs; less counts in part,
/// [`excess_share`]).
pub const MIN_EXCESS_SPACINGS: f64 = 0.4;

/// An excess (in spacings) at which a veil of [`THIN_VEIL_SHARE`] of [`MIN_PER_EDGE_PIXEL`]
/// counts too: where only a share of the jump pixels is mixed the excess stayed within 0.55
/// spacings (two merged views at 30 % mixed), and veils of every jump pixel mixed, thinned by
/// two views' differing near sides, lay 0.9–1.2 spacings inside the samples at 0.19–0.28 per
/// edge pixel (docs/TUNING.md).
pub const THIN_VEIL_EXCESS_SPACINGS: f64 = 0.8;

/// The share of [`MIN_PER_EDGE_PIXEL`] a veil [`THIN_VEIL_EXCESS_SPACINGS`] inside the samples
/// (or further) needs; at [`MIN_EXCESS_SPACINGS`] it needs the whole, and between the two the
/// share falls in proportion to the excess (at the 0.55 spacings that two merged views at 30 %
/// mixed reached, 0.81 of it: 0.24 per edge pixel against their 0.13–0.20).
pub const THIN_VEIL_SHARE: f64 = 0.5;

/// A veil that reaches no further than this (in spacings, its 95th percentile crossing) beyond
/// the near half's samples' median lies wholly inside them (see the module docs).
pub const STRIP_MAX_REACH_SPACINGS: f64 = 0.25;

/// At least this share of such a strip's crossings lies inside the near half's samples' median.
pub const STRIP_MIN_INSIDE_SHARE: f64 = 0.6;

/// The widest such strip (in spacings, between its 5th and 95th percentile crossings).
pub const STRIP_MAX_WIDTH_SPACINGS: f64 = 0.5;

/// Largest rank correlation (either sign) between such a strip's depths and their distances
/// from the axis.
pub const STRIP_MAX_DEPTH_RANK_CORRELATION: f64 = 0.8;

/// The veil points are those whose rays cross the face plane within this many spacings inside
/// the circle...
const INSIDE_SPACINGS: f64 = 2.0;

/// ...and this many outside it.
const OUTSIDE_SPACINGS: f64 = 1.0;

/// How a veil lies about the near side's edge (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VeilKind {
    /// Straddling the edge: its median crossing is the edge.
    Straddling,
    /// A narrow strip wholly inside the near half's samples: the face pixels the band lost.
    Inside,
}

/// A near side found to have lost its edge pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NearSideVeil {
    /// How the veil lies.
    pub kind: VeilKind,
    /// Veil points: mixed pixels below the band near the near half's edge.
    pub points: usize,
    /// Rank correlation of their depths with their distances from the axis.
    pub depth_rank_correlation: f64,
    /// How far the near half's samples' median lies beyond the veil's median crossing
    /// (straddling) or its 5th percentile crossing (inside) (mm).
    pub excess_mm: f64,
    /// Width of the veil between its 5th and 95th percentile crossings (mm).
    pub width_mm: f64,
    /// How far it counts ([`VeilShare`]): wholly where it is plain.
    pub share: VeilShare,
}

/// How far a veil counts as evidence, in four parts, each 1 where it is plain and less where it
/// falls short of plain by what the scan cannot tell (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VeilShare {
    /// Of its depths ([`depth_share`]): less where they follow their crossings in part, as a
    /// veil over a rim's roll-off does.
    pub depth: f64,
    /// Of its count ([`count_share`]): less where it is short of the density by less than
    /// [`COUNT_SIGMAS`] of the count's Poisson deviation.
    pub count: f64,
    /// Of its excess ([`excess_share`]): less where the near side's samples lie beyond it by
    /// less than [`MIN_EXCESS_SPACINGS`] but more than a share of mixed pixels leaves.
    pub excess: f64,
    /// Of the lattice method's own evidence that the near side's pixels are mixed (the share of
    /// its pairs there that span mixed pixels): less where fewer than most do. 1 for the
    /// boundary method, which has no pairs.
    pub pairs: f64,
}

impl VeilShare {
    /// Plain in every part.
    pub const PLAIN: VeilShare = VeilShare {
        depth: 1.0,
        count: 1.0,
        excess: 1.0,
        pairs: 1.0,
    };

    /// The share the veil counts by: the product of its parts.
    pub fn total(&self) -> f64 {
        self.depth * self.count * self.excess * self.pairs
    }
}

impl NearSideVeil {
    /// Whether it counts wholly. A veil that counts only in part adds its term to the centre's
    /// final standard errors and changes nothing that is decided against them on the way (the
    /// far wall's agreement, the lost pixels beyond the bore, the hand-over of a rolled-off
    /// band): so it never leaves a centre with smaller standard errors than it had without it.
    pub fn plain(&self) -> bool {
        self.share == VeilShare::PLAIN
    }
}

impl NearSideVeil {
    /// How far that side's excess would move the centre towards the scanner (mm, along the
    /// in-plane view direction): 2/π of it, a half circle's share, times the veil's share.
    pub fn centre_shift_mm(&self) -> f64 {
        std::f64::consts::FRAC_2_PI * self.excess_mm * self.share.total()
    }
}

/// The veil under the near half of the circle `(c, r)` (plane coordinates, mm) from `below`
/// (the points within the first millimetre below the face band, with their rays), against the
/// boundary samples `samples`; `towards` is the in-plane direction to the scanner and `spacing`
/// the face's point spacing (mm). None where the veil neither straddles the edge plainly with the
/// near side's samples more than [`MIN_EXCESS_SPACINGS`] beyond it, nor lies wholly inside them
/// (see the module docs).
pub fn near_side_veil(
    below: &[RayPoint],
    samples: &[Point2<f64>],
    (c, r): (Point2<f64>, f64),
    towards: Vector2<f64>,
    (spacing, band): (f64, f64),
) -> Option<NearSideVeil> {
    let (mut distances, depths) = near_window(below, (c, r), towards, spacing);
    if distances.len() < MIN_POINTS {
        return None;
    }
    let mut sampled: Vec<f64> = samples
        .iter()
        .filter(|q| (*q - c).dot(&towards) > 0.0)
        .map(|q| (q - c).norm())
        .collect();
    if sampled.is_empty() {
        return None;
    }
    let depth_rank_correlation = rank_correlation(&distances, &depths);
    sampled.sort_by(f64::total_cmp);
    let edge = quantile(&sampled, 0.5);
    distances.sort_by(f64::total_cmp);
    let (inner, outer) = (quantile(&distances, 0.05), quantile(&distances, 0.95));
    let found = |kind, excess_mm: f64, share: VeilShare| NearSideVeil {
        kind,
        points: distances.len(),
        depth_rank_correlation,
        excess_mm,
        width_mm: outer - inner,
        share,
    };
    let straddling = edge - quantile(&distances, 0.5);
    let needed = MIN_PER_EDGE_PIXEL * edge_pixels(below, r, (spacing, band));
    let count = distances.len() as f64;
    let thinning = rising_share(
        straddling / spacing,
        MIN_EXCESS_SPACINGS,
        THIN_VEIL_EXCESS_SPACINGS,
    );
    let required = (1.0 - (1.0 - THIN_VEIL_SHARE) * thinning) * needed;
    let share = VeilShare {
        depth: depth_share(depth_rank_correlation),
        count: count_share(count, required),
        excess: excess_share(straddling / spacing),
        ..VeilShare::PLAIN
    };
    if share == VeilShare::PLAIN {
        return Some(found(VeilKind::Straddling, straddling, share));
    }
    let strip = depth_rank_correlation.abs() <= STRIP_MAX_DEPTH_RANK_CORRELATION
        && outer <= edge + STRIP_MAX_REACH_SPACINGS * spacing
        && quantile(&distances, STRIP_MIN_INSIDE_SHARE) <= edge
        && outer - inner <= STRIP_MAX_WIDTH_SPACINGS * spacing
        && edge > inner;
    if strip {
        return Some(found(VeilKind::Inside, edge - inner, VeilShare::PLAIN));
    }
    (share.total() > 0.0).then(|| found(VeilKind::Straddling, straddling, share))
}

/// How far a window of `count` points below the near side counts as plain against the
/// `required` density's count: 1 from `required` on, 0 from [`COUNT_SIGMAS`] of its Poisson
/// scatter (√required) below, and in proportion between, where the count cannot tell a
/// thinner veil from a plain one (a sparse scan's near half holds few edge pixels: 150 at
/// 0.68 mm on a 63 mm bore, whose 44 points needed scatter by ±6.6).
pub fn count_share(count: f64, required: f64) -> f64 {
    rising_share(count, required - COUNT_SIGMAS * required.sqrt(), required)
}

/// How far a window below the near side, whose depths and distances from the axis have the rank
/// correlation `rho`, counts as a veil by its depths: 1 within ±[`MAX_DEPTH_RANK_CORRELATION`] (a
/// veil's depths do not follow where its rays cross), 0 from ±[`MIXED_DEPTH_RANK_CORRELATION`]
/// on (they follow as a roll-off's do), and in proportion between, where a veil lies over a
/// roll-off and the correlation is the mixture's.
pub fn depth_share(rho: f64) -> f64 {
    rising_share(
        -rho.abs(),
        -MIXED_DEPTH_RANK_CORRELATION,
        -MAX_DEPTH_RANK_CORRELATION,
    )
}

/// How far the near side's samples lying `excess` spacings beyond a veil's median say that side
/// lost its edge pixels: 1 from [`MIN_EXCESS_SPACINGS`] on, 0 up to
/// [`SHARE_MIXED_EXCESS_SPACINGS`] (as far as a share of mixed pixels has put them), and in
/// proportion between.
pub fn excess_share(excess: f64) -> f64 {
    rising_share(excess, SHARE_MIXED_EXCESS_SPACINGS, MIN_EXCESS_SPACINGS)
}

/// 0 up to `from`, 1 from `to` on, in proportion between (a step at `to` where they meet): how
/// far a figure `x` between what says nothing and what is plain counts.
pub fn rising_share(x: f64, from: f64, to: f64) -> f64 {
    if to <= from {
        return if x >= to { 1.0 } else { 0.0 };
    }
    ((x - from) / (to - from)).clamp(0.0, 1.0)
}

/// How many points of `below` (the points within the first millimetre below the face band
/// `band`, mm, with their rays) lie under the near half of the circle `(c, r)` (plane
/// coordinates, mm; `towards` the in-plane direction to the scanner), per edge pixel of that
/// half and millimetre of depth the cloud holds below the band: the density
/// [`MIN_PER_EDGE_PIXEL`] judges a veil by. Where a rim rolls off, its near side faces the
/// scanner and shows its roll-off there (simulated face-only rounds 0.6–0.7 median, chamfers
/// 1.2–1.9; a few sparse rounds less); a veil of mixed pixels shows there too (0.4–0.9 with
/// every jump pixel mixed, see [`MIN_PER_EDGE_PIXEL`]). A near side that shows neither is a
/// sharp rim's whose edge pixels were all kept or all cut away (the ray-traced sharp rims'
/// median 0.006; with every jump pixel mixed 0.22, 5th percentile 0.014: docs/TUNING.md,
/// session 42).
pub fn near_side_density(
    below: &[RayPoint],
    (c, r): (Point2<f64>, f64),
    towards: Vector2<f64>,
    (spacing, band): (f64, f64),
) -> f64 {
    near_window(below, (c, r), towards, spacing).0.len() as f64
        / edge_pixels(below, r, (spacing, band))
}

/// The distances from the axis `c` and the depths (mm) of the points of `below` whose rays
/// cross the face plane on the near half of the circle `(c, r)` (`towards` the scanner), from
/// [`INSIDE_SPACINGS`] spacings inside it to [`OUTSIDE_SPACINGS`] outside.
fn near_window(
    below: &[RayPoint],
    (c, r): (Point2<f64>, f64),
    towards: Vector2<f64>,
    spacing: f64,
) -> (Vec<f64>, Vec<f64>) {
    let (from, to) = (
        r - INSIDE_SPACINGS * spacing,
        r + OUTSIDE_SPACINGS * spacing,
    );
    below
        .iter()
        .map(|p| (p.q - p.along * p.depth, p.depth))
        .filter(|(x, _)| (x - c).dot(&towards) > 0.0)
        .map(|(x, depth)| ((x - c).norm(), depth))
        .filter(|(d, _)| *d >= from && *d <= to)
        .unzip()
}

/// The edge pixels of the near half of a circle of radius `r` (mm) at `spacing` (mm), times the
/// share of the first millimetre below the face band (`band`, mm) that `below` reaches.
fn edge_pixels(below: &[RayPoint], r: f64, (spacing, band): (f64, f64)) -> f64 {
    std::f64::consts::PI * r / spacing * depth_reach_share(below, band)
}

/// Whether a point `depth` mm below the face plane lies within the first millimetre below the
/// face band (`band`, mm), where a veil's points are looked for (as deep as a rim's roll-off).
pub fn below_band(depth: f64, band: f64) -> bool {
    depth > band && depth <= band + ROLL_OFF_MAX_MM
}

/// The veil under the near half of the lattice method's circle `circle` (scanner frame) from
/// the points of `points` within the first millimetre below the face band (`band`, mm) and
/// within `reach_mm` of the coarse edge `(c0, r0)` (plane coordinates of `frame`, mm; the
/// boundary method's reach, [`super::boundary::gather_reach_mm`]), followed up their rays from
/// `viewpoint`, against the pair midpoints `midpoints` (scanner frame); `spacing` is the face's
/// point spacing (mm). A pair's midpoint lies where the edge is, not a sampling gap beyond it
/// as a boundary sample does, so the excess over the veil's median counts at least as fully.
pub fn near_side_veil_of_midpoints(
    points: &[Point3<f64>],
    frame: &PlaneFrame,
    (circle, midpoints): (&Circle3, &[Point3<f64>]),
    (c0, r0, reach_mm): (Point2<f64>, f64, f64),
    (spacing, band): (f64, f64),
    viewpoint: &Point3<f64>,
) -> Option<NearSideVeil> {
    let below: Vec<RayPoint> = points
        .iter()
        .filter(|p| {
            below_band(-frame.plane.signed_distance(p), band)
                && ((frame.to_2d(p) - c0).norm() - r0).abs() <= reach_mm
        })
        .filter_map(|p| RayPoint::new(frame, p, viewpoint))
        .collect();
    let samples: Vec<Point2<f64>> = midpoints.iter().map(|m| frame.to_2d(m)).collect();
    let c = frame.to_2d(&circle.center);
    near_side_veil(
        &below,
        &samples,
        (c, circle.radius_mm),
        frame.to_2d(viewpoint) - c,
        (spacing, band),
    )
}

/// The share of the first millimetre below the face band (`band`, mm) that the points `below`
/// reach (their 99th percentile depth), at least a quarter. A veil's pixels lie at depths spread
/// from the face to what lies beyond the edge; an export cut at a depth (a face-only export's
/// 1 mm band, under a face band of 0.25 mm at 70 µm noise) keeps only those above it, and
/// [`MIN_PER_EDGE_PIXEL`] counts per millimetre of depth kept.
fn depth_reach_share(below: &[RayPoint], band: f64) -> f64 {
    let mut depths: Vec<f64> = below.iter().map(|p| p.depth).collect();
    if depths.is_empty() {
        return 1.0;
    }
    depths.sort_by(f64::total_cmp);
    ((quantile(&depths, 0.99) - band) / ROLL_OFF_MAX_MM).clamp(0.25, 1.0)
}

/// Spearman's rank correlation of `a` and `b` (equal lengths, at least 2; ties take their mean
/// rank): 0 where either is constant.
fn rank_correlation(a: &[f64], b: &[f64]) -> f64 {
    let (ra, rb) = (ranks(a), ranks(b));
    let n = ra.len() as f64;
    let mean = (n + 1.0) / 2.0;
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in ra.iter().zip(&rb) {
        let (dx, dy) = (x - mean, y - mean);
        sab += dx * dy;
        saa += dx * dx;
        sbb += dy * dy;
    }
    if saa > 0.0 && sbb > 0.0 {
        sab / (saa * sbb).sqrt()
    } else {
        0.0
    }
}

/// The ranks (1-based) of `v`, ties given their mean rank.
fn ranks(v: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..v.len()).collect();
    order.sort_by(|&i, &j| v[i].total_cmp(&v[j]));
    let mut out = vec![0.0; v.len()];
    let mut i = 0;
    while i < order.len() {
        let mut j = i;
        while j + 1 < order.len() && v[order[j + 1]] == v[order[i]] {
            j += 1;
        }
        let rank = (i + j) as f64 / 2.0 + 1.0;
        for &k in &order[i..=j] {
            out[k] = rank;
        }
        i = j + 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rank_correlation_matches_hand_worked_values() {
        // Spearman's textbook example (ten pairs, no ties): ρ = 1 − 6 Σd² / (n(n² − 1)).
        let iq = [
            106.0, 86.0, 100.0, 101.0, 99.0, 103.0, 97.0, 113.0, 112.0, 110.0,
        ];
        let tv = [7.0, 0.0, 27.0, 50.0, 28.0, 29.0, 20.0, 12.0, 6.0, 17.0];
        assert!((rank_correlation(&iq, &tv) - (-29.0 / 165.0)).abs() < 1e-12);
        // Monotone either way, whatever the spacing of the values; ties take their mean rank.
        let x = [1.0, 2.0, 4.0, 8.0];
        assert!((rank_correlation(&x, &[0.1, 0.2, 0.3, 9.0]) - 1.0).abs() < 1e-12);
        assert!((rank_correlation(&x, &[5.0, 3.0, 2.0, 1.0]) + 1.0).abs() < 1e-12);
        assert_eq!(ranks(&[3.0, 1.0, 3.0, 2.0]), vec![3.5, 1.0, 3.5, 2.0]);
        assert_eq!(rank_correlation(&x, &[2.0; 4]), 0.0);
    }

    /// Points below the face z = 0 (normal +z) seen from +x, 12° off the normal: `depth` (mm)
    /// and the distance (mm) from the origin at which their rays cross the face plane, on the
    /// +x half of a circle of radius 15.75.
    fn below(n: usize, crossing: impl Fn(usize) -> (f64, f64)) -> Vec<RayPoint> {
        let along = Vector2::new(-12f64.to_radians().tan(), 0.0);
        (0..n)
            .map(|k| {
                let (distance, depth) = crossing(k);
                let a = (k as f64 / n as f64 - 0.5) * 2.8;
                let x = Point2::new(distance * a.cos(), distance * a.sin());
                RayPoint {
                    q: x + along * depth,
                    depth,
                    along,
                }
            })
            .collect()
    }

    /// A fixed scramble of `k` into two numbers in [0, 1].
    fn scramble(k: usize) -> (f64, f64) {
        ((k * 37 % 101) as f64 / 100.0, (k * 53 % 97) as f64 / 96.0)
    }

    /// `n` points of [`below`] crossing at distances spread over `width` (mm) from `from`, at
    /// depths spread through the first millimetre, both by [`scramble`].
    fn scattered(n: usize, from: f64, width: f64) -> Vec<RayPoint> {
        below(n, |k| {
            let (u, v) = scramble(k);
            (from + width * u, 0.1 + 0.9 * v)
        })
    }

    /// Samples all round a circle of radius `near` on the +x half and 15.75 on the other.
    fn samples(near: f64) -> Vec<Point2<f64>> {
        (0..360)
            .map(|k| {
                let a = (k as f64 + 0.5).to_radians();
                let r = if a.cos() > 0.0 { near } else { 15.75 };
                Point2::new(r * a.cos(), r * a.sin())
            })
            .collect()
    }

    #[test]
    fn a_plain_veil_finds_the_near_sides_lost_pixels_and_a_roll_off_does_not() {
        let s = 0.12;
        let circle = (Point2::origin(), 15.75);
        let towards = Vector2::new(1.0, 0.0);
        // A veil: crossings spread ±half a pixel about the edge, depths at random through the
        // first millimetre (a fixed scramble), 300 points (0.7 per edge pixel of the half).
        let veil = scattered(300, 15.75 - 0.5 * s, s);
        // The near side's samples a pixel out: found, by the excess.
        let found = near_side_veil(&veil, &samples(15.75 + s), circle, towards, (s, 0.05)).unwrap();
        assert_eq!(found.points, 300);
        assert!(found.depth_rank_correlation.abs() < 0.1);
        assert!((found.excess_mm - s).abs() < 0.1 * s, "{found:?}");
        // The near side's samples where the veil says, or a quarter of a pixel out (as far as a
        // share of the pixels mixed has mostly put them): nothing lost; at 0.45 (every one mixed
        // has given as little as 0.38), all of it; between, in proportion.
        for (out, lost) in [
            (0.2, 0.0),
            (0.25, 0.0),
            (0.3, 1.0 / 3.0),
            (0.35, 2.0 / 3.0),
            (0.45, 1.0),
        ] {
            let found =
                near_side_veil(&veil, &samples(15.75 + out * s), circle, towards, (s, 0.05));
            let share = found.map_or(0.0, |v| v.share.excess);
            assert!(
                (share - lost).abs() < 0.1,
                "{out} of a pixel out: {found:?}"
            );
        }
        // As thin as 30 % of mixed pixels leave it (60 points, 0.15 per edge pixel), with the
        // samples 0.6 of a pixel out (such scans reached 0.55), or seen on the far side only:
        // no evidence.
        assert_eq!(
            near_side_veil(
                &veil[..60],
                &samples(15.75 + 0.6 * s),
                circle,
                towards,
                (s, 0.05)
            ),
            None
        );
        assert_eq!(
            near_side_veil(&veil, &samples(15.75 + s), circle, -towards, (s, 0.05)),
            None
        );
        // 80 points: 0.6 of their count's Poisson deviations short of the 86 the density needs
        // at that excess, which the count cannot tell from a plain veil: in part (0.68).
        let part = near_side_veil(
            &veil[..80],
            &samples(15.75 + 0.6 * s),
            circle,
            towards,
            (s, 0.05),
        )
        .unwrap();
        assert!(part.share.count > 0.0 && part.share.count < 1.0, "{part:?}");
        assert_eq!((part.share.depth, part.share.excess), (1.0, 1.0));
        // 80 points (0.21 per edge pixel of the half) through the first millimetre, the
        // samples 0.45 of a pixel out: too few (at that excess a veil needs 0.94 of the density,
        // 109 points, and 80 lie beyond two of that count's Poisson deviations).
        let thin = |top: f64| {
            below(80, |k| {
                let (u, v) = scramble(k);
                (15.75 - 0.5 * s + s * u, top + (1.0 - top) * v)
            })
        };
        let thin_face_band = 0.05;
        assert_eq!(
            near_side_veil(
                &thin(0.1),
                &samples(15.75 + 0.45 * s),
                circle,
                towards,
                (s, thin_face_band)
            ),
            None
        );
        // The same number under a face band of 0.25 mm in an export cut 1 mm below the face:
        // the veil had only 0.75 mm of depth to lie in, and is found.
        assert!(near_side_veil(
            &thin(0.25),
            &samples(15.75 + 0.45 * s),
            circle,
            towards,
            (s, 0.25)
        )
        .is_some());
        // Those 80 points further inside the near side's samples need less of the density
        // (0.75 of it at 0.6 of a pixel, half from 0.8 on): found at 0.6 and at a whole pixel.
        for out in [0.6, 1.0] {
            assert!(
                near_side_veil(
                    &thin(0.1),
                    &samples(15.75 + out * s),
                    circle,
                    towards,
                    (s, thin_face_band)
                )
                .is_some(),
                "{out} of a pixel out"
            );
        }
        // A rounded rim's roll-off in the same place deepens inwards: not a veil.
        let roll_off = below(300, |k| {
            let (u, _) = scramble(k);
            (15.75 - 1.5 * s * u, 0.1 + 0.5 * u)
        });
        assert_eq!(
            near_side_veil(&roll_off, &samples(15.75 + s), circle, towards, (s, 0.05)),
            None
        );
    }

    #[test]
    fn a_veil_over_a_roll_off_counts_by_its_share() {
        assert_eq!(depth_share(0.0), 1.0);
        assert_eq!(depth_share(-MAX_DEPTH_RANK_CORRELATION), 1.0);
        assert!((depth_share(0.45) - 0.5).abs() < 1e-12);
        assert!((depth_share(-0.45) - 0.5).abs() < 1e-12);
        assert_eq!(depth_share(-MIXED_DEPTH_RANK_CORRELATION), 0.0);
        assert_eq!(depth_share(-0.9), 0.0);
        let s = 0.12;
        let circle = (Point2::origin(), 15.75);
        let towards = Vector2::new(1.0, 0.0);
        // The veil of the test above, and below it a rounded rim's roll-off deepening inwards
        // from the edge (as a sparse scan's rim with every jump pixel mixed shows).
        let mut window = scattered(300, 15.75 - 0.5 * s, s);
        window.extend(below(ROLL_OFF_POINTS, |k| {
            let (u, _) = scramble(k);
            (15.75 + (0.5 - 2.4 * u) * s, 0.1 + 0.9 * u)
        }));
        let found =
            near_side_veil(&window, &samples(15.75 + s), circle, towards, (s, 0.05)).unwrap();
        let rho = found.depth_rank_correlation;
        assert!(
            rho < -MAX_DEPTH_RANK_CORRELATION && rho > -MIXED_DEPTH_RANK_CORRELATION,
            "{found:?}"
        );
        assert_eq!(found.kind, VeilKind::Straddling);
        assert_eq!(
            found.share,
            VeilShare {
                depth: depth_share(rho),
                ..VeilShare::PLAIN
            }
        );
        assert!(
            found.share.depth > 0.0 && found.share.depth < 1.0,
            "{found:?}"
        );
        assert!(
            (found.centre_shift_mm()
                - std::f64::consts::FRAC_2_PI * found.excess_mm * found.share.depth)
                .abs()
                < 1e-12
        );
        // The veil alone counts whole.
        let veil = near_side_veil(
            &window[..300],
            &samples(15.75 + s),
            circle,
            towards,
            (s, 0.05),
        );
        assert_eq!(veil.map(|v| v.share), Some(VeilShare::PLAIN));
    }

    /// Roll-off points under the veil of [`a_veil_over_a_roll_off_counts_by_its_share`].
    const ROLL_OFF_POINTS: usize = 250;

    #[test]
    fn a_narrow_strip_wholly_inside_the_near_samples_is_the_face_pixels_they_lost() {
        let s = 0.2;
        let circle = (Point2::origin(), 15.75);
        let towards = Vector2::new(1.0, 0.0);
        // As a depth averaged over each pixel's footprint leaves it: the pixels mostly on the
        // face, crossing within 0.28 spacings outside the edge, 50 of them (0.2 per edge pixel,
        // too few for a straddling veil), depths at random through the first millimetre.
        let strip = scattered(50, 15.75, 0.28 * s);
        // The near side's samples at the strip's outer end: it lost the strip.
        let edge = 15.75 + 0.3 * s;
        let found = near_side_veil(&strip, &samples(edge), circle, towards, (s, 0.05)).unwrap();
        assert_eq!(found.kind, VeilKind::Inside);
        let inner = 15.75 + 0.05 * 0.28 * s;
        assert!(
            (found.excess_mm - (edge - inner)).abs() < 0.01 * s,
            "{found:?}"
        );
        assert!(
            (found.width_mm - 0.9 * 0.28 * s).abs() < 0.01 * s,
            "{found:?}"
        );
        // The samples among the strip's crossings (some of the pixels there kept): nothing lost.
        assert_eq!(
            near_side_veil(
                &strip,
                &samples(15.75 + 0.1 * s),
                circle,
                towards,
                (s, 0.05)
            ),
            None
        );
        // Wider than half a spacing, as a sparse rim's roll-off is: not such a strip.
        let wide = scattered(40, 15.75, 0.8 * s);
        assert_eq!(
            near_side_veil(
                &wide,
                &samples(15.75 + 0.85 * s),
                circle,
                towards,
                (s, 0.05)
            ),
            None
        );
    }
}
