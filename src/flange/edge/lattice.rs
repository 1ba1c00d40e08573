//! The lattice edge method (the default where the scan allows it).
//!
//! Every point is projected along its viewing ray (from the scanner's
//! viewpoint) onto the face plane. A point on the face is a sample *outside* the hole; a point
//! behind the face plane whose ray meets the plane near the hole (the hole bottom, the visible
//! wall, anything seen through the opening) is a sample *inside* it. The projection puts every
//! sample exactly where its ray crosses the plane, whatever its depth error, so noise, flying
//! pixels and outliers along the ray do not move it. For each pair of neighbouring inside and
//! outside samples the edge crosses the segment between them; for a random phase of the sample
//! lattice against the edge the crossing is uniformly distributed along the segment, so the
//! pair's midpoint is an unbiased estimate of an edge point, wherever the hole wall is visible
//! or not. The circle is fitted to the midpoints geometrically (orthogonal distances,
//! Levenberg–Marquardt, Huber weights); samples inconsistent with it (an outlier behind the face
//! but under it, a point on the face plane inside the hole) are dropped, pairs are formed again,
//! and the fit repeated until the centre moves less than 0.01 µm. Only samples within a few
//! spacings of the hole edge take part, which keeps bolt and pin holes out.
//!
//! A pixel that straddles a depth jump is mixed: its depth lies anywhere between the face and
//! what is behind it. Such a point is a sample of neither side; a pair may span up to two of
//! them (its midpoint then lies among them, where the edge is), and a point behind the face is
//! a sample inside only where it lies on a surface (within the face band of the plane through
//! its neighbours), which a mixed pixel just above the hole bottom does not. One that lands on
//! a surface all the same cannot be told from it and makes its sector's extreme wrong: the
//! sector refinement leaves out sectors that disagree with the pairs' circle, and a sector
//! whose pairs nearly all span mixed pixels (no extreme there brackets the edge tightly) takes
//! their mean midpoint.
//!
//! Where the wall is seen, its top less than 2σ below the face is labelled neither side (it
//! cannot be told from face points with negative noise), so an inside node next to the edge
//! there is one at least the wall's run to that depth in from it: such a pair's inside end is
//! moved out by that run, where the edge may be (taking the node put that side's edge half the
//! run in, and the centre towards the scanner: docs/TUNING.md). Only a wall's: a rim's roll-off
//! is the rim profile's ([`super::profile`]).
//!
//! A wall seen going down at grazing incidence scatters far more along its rays than the face
//! does (the noise grows with the incidence angle), and its top's points reach the face band:
//! face nodes over the opening, where the wall's plane through the points behind the face round
//! them meets their rays below the face. Those nodes cannot be told from the edge's own one by
//! one (where the plane is noisy a true edge node's ray meets it below the face too): where any
//! are seen, the edge is located again with them taken as the wall's, and how far that moves
//! the centre is added to its standard errors where it is a material part of them (half or
//! more; our simulator at 40 µm noise with walls returned to 85° incidence: centres 11–14 µm
//! off towards the scanner at 2–5 standard errors, docs/TUNING.md).
//!
//! On a rolled-off rim (a chamfer or a round about a pixel wide) the two kinds of pairs find two
//! edges: pairs of neighbours where the face ends, pairs across mixed pixels the depth jump at
//! the roll-off's foot, half a pixel and more in. The mixed pixels are where the scanner looks
//! over the edge, not where it sees the wall, so one circle through both is pulled away from the
//! scanner (by up to 130 µm at 0.25 mm spacing). Where the two kinds' midpoints lie further
//! apart than a sharp edge puts them, the offset is fitted with the circle
//! ([`crate::geometry::offset_circle`]), and what the centre owes to it (against the circle of
//! the neighbours' pairs alone; where it is too small to keep, against the circle without it) is
//! added to the standard errors.
//!
//! The two halves of the hole, split across the in-plane direction to the scanner, are sampled
//! differently where the pixels straddling the edge are mixed: at high noise relative to the
//! spacing (0.3–0.4 mm with 40–80 µm) mixed pixels on the near half pass for surfaces and the
//! centre moves towards the scanner by up to a fifth of a millimetre. As in the boundary method,
//! how far a radius of its own for the near half would move the centre of the final midpoints
//! ([`super::two_kinds::fit_halves`]) is added to the standard errors; the centre is
//! unchanged. Where most of the near half's pairs span mixed pixels, the veil of mixed pixels
//! below that side's edge may say how far out its midpoints lie, and that goes into the
//! standard errors too ([`super::veil::near_side_veil_of_midpoints`], applied by the pipeline).
//!
//! A mixed pixel mixes two returns, so next to a ray that returned nothing (the bore wall of a
//! ring seen straight on, past the incidence limit) only the face's side of the jump is mixed,
//! and a pair across such pixels has its midpoint half a pixel out; but there the pixels spanned
//! may also be wall points seen at grazing incidence. What taking the edge between the last of
//! them and the empty node would do to the centre and radius is added to their standard errors
//! (`empty_side_shift`).
//!
//! Mixed pixels along a deep jump can lie close enough to pass as a surface: a veil, the plane
//! through the viewpoint and the edge that holds their rays. A surface the scanner sees goes on
//! to the next node in; a veil does not, so an inside node whose surface the next node's points
//! all miss is taken for a mixed pixel.

use super::super::error::{CircleSamples, Degeneracy, EdgeMethod, EdgeSamples, TcpError};
use super::super::hole::PlaneFrame;
use super::profile::ROLL_OFF_MAX_MM;
use super::two_kinds::{fit_halves, fit_two_kinds, OffsetPolicy, TwoKindFit, TwoKinds};
use crate::geometry::{
    fit_circle_geometric, fit_plane_refs, with_shift, Circle3, CircleFit, Plane,
};
use crate::spatial::Tree;
use nalgebra::{Point2, Point3, Vector2, Vector3};
use rayon::prelude::*;

/// The least angle (deg) between the face and a surface behind it that rises to the edge for a
/// pair's inside end to be moved out over the wall's unlabelled top: halfway between a 45°
/// chamfer and a wall perpendicular to the face. A plane through a roll-off's points near the
/// edge (a chamfer or a round, which meets the face tangentially) mixes it with the wall below
/// and misjudges the run: on 0.3 mm rounded rims where the rim profile could not be used the
/// centres went 12.8 → 26.5 µm mean (docs/TUNING.md).
const WALL_MIN_ANGLE_DEG: f64 = 67.5;

/// Mixed pixels a pair may span between its face node and its inside node. A depth jump
/// mixes the pixel that straddles it (a time-of-flight or interpolated depth map may mix one
/// pixel on each side): the edge lies among them, and the pair across them has its midpoint
/// among them, as unbiased as a pair of neighbours. Without them, where most edge pixels are
/// mixed, the few pairs left on that side were those whose mixed pixel happened to crowd with
/// others into a "surface": midpoints half a pixel out (docs/TUNING.md).
const MAX_MIXED_ACROSS: usize = 2;

/// How far (in the pair circle's standard errors: its centre's and its radius's) a sector's
/// interval may miss the pair circle and still be used.
const SECTOR_AGREEMENT: f64 = 2.0;

/// The share of a sector's pairs spanning mixed pixels from which its point is their mean
/// midpoint instead of the interval between its extremes (nearly all: one pair in five or
/// fewer a pair of neighbours). Where every edge pixel is mixed (an interpolated depth map),
/// the intervals span three pixels, and the split by node counts made for neighbours put the
/// edge anywhere in them: 32.8 µm mean against the midpoints' 5.7 (docs/TUNING.md).
const MIXED_SECTOR_SHARE: f64 = 0.8;

/// The least share of the centre's standard error (norm) that the difference made by taking
/// the face nodes over a wall as the wall's must reach to be added to it: below it, adding it
/// in quadrature would widen them by less than 12 %, and on clean scans, where a few true edge
/// nodes pass the test by the wall plane's own noise, it only makes them pessimistic.
const WALL_TOP_SHARE: f64 = 0.5;

/// Neighbours of a point behind the face through which its surface is fitted.
const SURFACE_NEIGHBOURS: usize = 8;

/// What the improved edge location needs.
#[derive(Debug, Clone, Copy)]
pub struct EdgeSetup {
    /// The face plane (normal towards the viewpoint) and its plane coordinates.
    pub frame: PlaneFrame,
    /// The scanner's viewpoint (scanner frame, mm).
    pub viewpoint: Point3<f64>,
    /// Points within this distance of the face plane are face samples (mm).
    pub face_band_mm: f64,
    /// Near the edge, points up to this height above the face plane are face samples too (mm;
    /// the band's unless the edge's pixels are lifted, [`super::lip`]).
    pub face_ceiling_mm: f64,
    /// Point spacing along the coarser lattice direction on the face (mm).
    pub spacing_mm: f64,
    /// Nearest-neighbour spacing of the scan (mm).
    pub face_spacing_mm: f64,
    /// Coarse hole centre (plane coordinates) and radius (mm).
    pub coarse: (Point2<f64>, f64),
}

/// The located edge.
#[derive(Debug, Clone)]
pub struct Edge {
    /// The fitted edge circle (normal = the face plane's).
    pub fit: CircleFit,
    /// The pair midpoints the circle was fitted to (scanner frame).
    pub midpoints: Vec<Point3<f64>>,
    /// Face samples near the edge.
    pub outside_samples: usize,
    /// Samples seen through the hole near the edge.
    pub inside_samples: usize,
    /// Pair-and-fit rounds.
    pub iterations: usize,
    /// The circle of the pair midpoints alone, before the sector refinement: the distance of its
    /// centre from the final one measures how much the lattice's moiré moves the estimate.
    pub pairs_circle: Circle3,
    /// How much farther out the midpoints of pairs across mixed pixels lie than those of
    /// neighbours (mm; fitted with the pairs' circle; 0 where either kind is too few or it is no
    /// more than a sharp edge gives): negative where the rim rolls off (the jump lies inside
    /// where the face ends).
    pub span_offset_mm: f64,
    /// Of the pairs on the side of the hole away from the scanner ([`FAR_SIDE_COS`]), the share
    /// that span points not resolved as a surface on to a surface beyond; `None` without such
    /// pairs or where the scanner looks along the hole's axis. On that side the scanner sees the
    /// wall go down from the face, so there is no depth jump to mix pixels: pairs there span
    /// points behind the face on to a surface only where the wall's own points failed the
    /// surface test, which needs three others within three spacings. Seen at incidence i, a
    /// wall is sampled a spacing / cos i apart down it: past about 70° (a face within 20° of
    /// facing the scanner, a scanner that still returns such points) its rows lie further apart
    /// than that, the pairs span the wall's first rows as if they were mixed pixels, and their
    /// midpoints fall a pixel and more inside the edge (centres up to 100 µm off towards the
    /// scanner, docs/TUNING.md). Where the wall is past the scanner's incidence limit (a setting
    /// ring's bore seen straight on), the rays beyond the mixed pixels return nothing: those
    /// spans are `empty_side_shift`'s and not counted.
    pub far_span_share: Option<f64>,
    /// Of the pairs on the side of the hole nearer the scanner, where it looks over the edge
    /// into the hole, the share that span mixed pixels: nearly all where every pixel at the
    /// depth jump is mixed (an interpolated depth map), which the boundary method's face band
    /// loses there.
    pub near_span_share: Option<f64>,
    /// Face nodes near the edge whose rays meet the wall's plane round them below the face
    /// (where a noisy wall's top reaches the face band), and how far taking them as the wall's
    /// moves the centre (mm; in the standard errors); `None` where there are none or that is
    /// less than `WALL_TOP_SHARE` of the standard errors.
    pub wall_tops: Option<(usize, f64)>,
}

/// What a point says about the lattice node its ray crosses the face plane at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum NodeLabel {
    /// On the face plane: outside the hole.
    Face,
    /// On a surface behind the face (hole bottom, wall, background): inside the hole.
    Behind,
    /// Behind the face but isolated, not on a surface: a mixed (flying) pixel, whose depth lies
    /// between the face and what is behind it, or an outlier along its ray. At the edge such a
    /// pixel straddles it: its node could be either side.
    Mixed,
    /// Just below the face (a face point with negative noise or the top of a visible wall), or
    /// in front of it: its node could be either side.
    Unknown,
}

/// Which lattice node the inside end of a pair is: a point seen behind the face, or an empty
/// node (no point maps there) named by its cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum NodeId {
    Point(usize),
    Cell(i64, i64),
}

/// A face node `p` (index `p_id` of the near points) and the node `q` across the edge from it.
#[derive(Debug, Clone, Copy)]
struct EdgePair {
    p: Point2<f64>,
    q: Point2<f64>,
    p_id: usize,
    q_id: NodeId,
    /// Whether the pair spans mixed pixels (its nodes are not neighbours).
    spans_mixed: bool,
    /// Where the node across returned nothing and the pair spans mixed pixels: the last of them
    /// (see [`empty_side_shift`]).
    face_side: Option<Point2<f64>>,
}

impl EdgePair {
    /// Whether the pair straddles the circle of radius `r` (mm) about `c` within `tolerance`
    /// (mm): its face node not inside it, its node across not outside it.
    fn straddles(&self, c: &Point2<f64>, r: f64, tolerance: f64) -> bool {
        (self.p - c).norm() >= r - tolerance && (self.q - c).norm() <= r + tolerance
    }
}

/// How far (in spacings) a pair's nodes may lie on the wrong side of the circle and still be
/// taken as straddling it: sporadic gaps in the face away from the edge are dropped.
const CONSISTENT_SPACINGS: f64 = 0.75;

/// The improved edge location (see the module docs).
pub fn locate_edge(points: &[Point3<f64>], setup: &EdgeSetup) -> Result<Edge, TcpError> {
    let mut nodes = label_nodes(points, setup);
    let mut edge = located(&nodes, setup)?;
    if !nodes.over_walls.is_empty() {
        // Located again with the face nodes over a wall taken as the wall's: neither labelling
        // can be trusted over the other, so where their centres' difference is a material part
        // of the standard errors, it is added to them.
        let over_walls = nodes.over_walls.len();
        for (i, wall) in std::mem::take(&mut nodes.over_walls) {
            nodes.labels[i] = NodeLabel::Behind;
            nodes.surface_of[i] = Some(wall);
        }
        if let Ok(other) = located(&nodes, setup) {
            let apart = other.fit.circle.center - edge.fit.circle.center;
            if apart.norm() >= WALL_TOP_SHARE * edge.fit.center_std_mm.norm() {
                edge.fit.center_std_mm = with_shift(edge.fit.center_std_mm, &apart);
                edge.wall_tops = Some((over_walls, apart.norm()));
            }
        }
    }
    Ok(edge)
}

/// The points whose rays cross the plane near the coarse edge, labelled.
struct LabelledNodes {
    /// Each point's node (plane coordinates, mm), the point, and its signed distance from the
    /// face plane (mm, positive towards the viewpoint).
    near: Vec<(Point2<f64>, Point3<f64>, f64)>,
    /// Each point's label.
    labels: Vec<NodeLabel>,
    /// The surface each point behind the face lies on.
    surface_of: Vec<Option<Plane>>,
    /// The face nodes next to the edge whose rays meet the plane of a wall round them below the
    /// face (see the module docs), with that wall's plane.
    over_walls: Vec<(usize, Plane)>,
    /// The nodes' tree (plane coordinates).
    nodes_tree: Tree<2>,
}

/// The nodes near the coarse edge of `setup` and their labels: face, behind (on a surface
/// behind the face), mixed or unknown.
fn label_nodes(points: &[Point3<f64>], setup: &EdgeSetup) -> LabelledNodes {
    let EdgeSetup {
        frame,
        viewpoint,
        face_band_mm: band,
        face_ceiling_mm: ceiling,
        spacing_mm: s,
        face_spacing_mm,
        coarse: (c0, r0),
    } = *setup;
    let plane = frame.plane;
    let window = edge_window(s);
    // Every point whose ray crosses the plane near the coarse edge: (node, 3D point, distance).
    let near: Vec<(Point2<f64>, Point3<f64>, f64)> = points
        .par_iter()
        .filter_map(|p| {
            let q = frame.to_2d(&plane.intersect_ray(&viewpoint, p)?);
            (((q - c0).norm() - r0).abs() <= window + 2.0 * s)
                .then(|| (q, *p, plane.signed_distance(p)))
        })
        .collect();
    // Points more than 2σ of the face plane (band = 3.5σ) behind it are on a real surface when
    // other such points crowd them; flying pixels and outliers along a ray, and the few face
    // points with that much negative noise, are isolated. The threshold is 2σ, not the band:
    // where the hole wall is in view, its top lies just below the face, seen at grazing
    // incidence with large depth noise; left unknown, those points hid the inside nodes next to
    // the edge and pulled the edge inwards (docs/TUNING.md).
    let behind_depth = behind_depth(band);
    let behind: Vec<usize> = (0..near.len())
        .filter(|&i| near[i].2 < -behind_depth)
        .collect();
    let behind_tree = Tree::new(
        &behind
            .iter()
            .map(|&i| [near[i].1.x, near[i].1.y, near[i].1.z])
            .collect::<Vec<_>>(),
    );
    let surface_radius = 3.0 * face_spacing_mm;
    // Face nodes come from points on or above the face plane only. Points just below it are
    // either face points with negative noise or the top of a visible hole wall, whose rays cross
    // the plane inside the opening; they are left unknown, which thins the face lattice at
    // random (no bias) instead of pulling the edge inwards on the wall's side.
    let below_slack = 0.05 * band;
    let mut labels: Vec<NodeLabel> = near
        .iter()
        .map(|n| {
            if n.2 <= ceiling.max(band) && n.2 >= -below_slack {
                NodeLabel::Face
            } else {
                NodeLabel::Unknown
            }
        })
        .collect();
    // On a surface: at least three other such points within the radius, and the point within
    // the face band's width (3.5σ) of the plane through them. A mixed pixel near the surface
    // behind (its depth anywhere between the face and that surface) has the surface's points
    // round it but lies off it.
    let surfaces: Vec<Option<Plane>> = behind
        .par_iter()
        .enumerate()
        .map(|(k, &i)| {
            let p = near[i].1;
            let others: Vec<&Point3<f64>> = behind_tree
                .nearest(&[p.x, p.y, p.z], SURFACE_NEIGHBOURS + 1)
                .into_iter()
                .filter(|&(j, d)| j != k && d <= surface_radius)
                .map(|(j, _)| &near[behind[j]].1)
                .collect();
            if others.len() < 3 {
                return None;
            }
            fit_plane_refs(&others)
                .map(|f| f.plane)
                .filter(|plane| plane.signed_distance(&p).abs() <= band)
        })
        .collect();
    // The surface each point behind the face lies on, by index into `near`.
    let mut surface_of: Vec<Option<Plane>> = vec![None; near.len()];
    for (&i, surface) in behind.iter().zip(surfaces) {
        labels[i] = if surface.is_some() {
            NodeLabel::Behind
        } else {
            NodeLabel::Mixed
        };
        surface_of[i] = surface;
    }
    // Face nodes over a wall (see the module docs): the nearest point within a millimetre that
    // lies on a wall, and the wall's plane there, meet the node's ray below the face.
    let over_walls: Vec<(usize, Plane)> = (0..near.len())
        .into_par_iter()
        .filter(|&i| labels[i] == NodeLabel::Face && ((near[i].0 - c0).norm() - r0).abs() <= window)
        .filter_map(|i| {
            let p = near[i].1;
            let wall = behind_tree
                .nearest(&[p.x, p.y, p.z], SURFACE_NEIGHBOURS)
                .into_iter()
                .filter(|&(_, d)| d <= ROLL_OFF_MAX_MM)
                .find_map(|(k, _)| surface_of[behind[k]].filter(|w| is_wall(w, &plane)))?;
            (wall.signed_distance(&p).abs() <= band
                && depth_on(&frame, &viewpoint, &wall, &near[i].0)? > 0.0)
                .then_some((i, wall))
        })
        .collect();
    let nodes_tree = Tree::new(&near.iter().map(|n| [n.0.x, n.0.y]).collect::<Vec<_>>());
    LabelledNodes {
        near,
        labels,
        surface_of,
        over_walls,
        nodes_tree,
    }
}

/// Whether `surface` is a wall: at least [`WALL_MIN_ANGLE_DEG`] from the face plane `face`.
fn is_wall(surface: &Plane, face: &Plane) -> bool {
    surface.normal.dot(&face.normal).abs() <= WALL_MIN_ANGLE_DEG.to_radians().cos()
}

/// How far below the face plane of `frame` (mm) `surface` meets the ray from `viewpoint`
/// through the plane point `m` (plane coordinates); `None` where the ray runs along it.
fn depth_on(
    frame: &PlaneFrame,
    viewpoint: &Point3<f64>,
    surface: &Plane,
    m: &Point2<f64>,
) -> Option<f64> {
    surface
        .intersect_ray(viewpoint, &frame.to_3d(m))
        .map(|x| -frame.plane.signed_distance(&x))
}

/// Half the width (mm) of the strip about the coarse edge whose face nodes pair, at spacing
/// `s` (mm); nodes are gathered two spacings further out.
fn edge_window(s: f64) -> f64 {
    4.0 * s + 0.6
}

/// How far behind the face plane (mm) a point lies on a surface behind it, for a face band of
/// `band` (3.5σ): 2σ (see [`label_nodes`]).
fn behind_depth(band: f64) -> f64 {
    band * (2.0 / 3.5)
}

/// The edge located from the labelled `nodes`: pairs across it, the circle through their
/// midpoints, its refinement by sectors and its standard errors.
fn located(nodes: &LabelledNodes, setup: &EdgeSetup) -> Result<Edge, TcpError> {
    let EdgeSetup {
        frame,
        viewpoint,
        face_band_mm: band,
        spacing_mm: s,
        face_spacing_mm,
        coarse: (c0, r0),
        ..
    } = *setup;
    let LabelledNodes {
        near,
        labels,
        surface_of,
        nodes_tree,
        ..
    } = nodes;
    let plane = frame.plane;
    let window = edge_window(s);
    let behind_depth = behind_depth(band);
    // Where the surface behind rises to the face at the edge (a hole wall seen from above), its
    // points less than `behind_depth` below the face are not inside nodes: the node across from
    // a face node is inside only when the edge lies at least the wall's run to that depth out
    // from it, and the edge is somewhere between the face node and that point, not the node.
    let dead_zone = |p: &Point2<f64>, q: &Point2<f64>, surface: &Plane| -> Option<f64> {
        // A wall only: a rim's roll-off (a chamfer, a round) is left to the rim profile.
        if !is_wall(surface, &plane) {
            return None;
        }
        let (dq, dp) = (
            depth_on(&frame, &viewpoint, surface, q)?,
            depth_on(&frame, &viewpoint, surface, p)?,
        );
        // Not a surface that reaches the threshold before the face node (a hole bottom).
        if dp >= behind_depth || dq <= dp {
            return None;
        }
        let run = (p - q).norm() * behind_depth / (dq - dp);
        Some(run.min((p - q).norm()))
    };
    let face: Vec<usize> = (0..near.len())
        .filter(|&i| labels[i] == NodeLabel::Face && ((near[i].0 - c0).norm() - r0).abs() <= window)
        .collect();
    let inside_count = labels.iter().filter(|l| **l == NodeLabel::Behind).count();
    if face.len() < 20 {
        return Err(TcpError::TooFewEdgeSamples {
            method: EdgeMethod::Lattice,
            what: EdgeSamples::FacePointsNearEdge,
            found: face.len(),
            needed: 20,
        });
    }
    let neighbour_radius = 1.6 * s;
    let match_radius = 0.3 * face_spacing_mm;
    // Candidate pairs (face node, node across from it), fixed once: for each face point p and
    // each face neighbour at p + w, the lattice node across from that neighbour is p − w. It is
    // inside the hole when no point maps to it (the ray went through the opening and returned
    // nothing, e.g. a wall seen past the incidence limit) or when a point on a surface behind
    // the face does; an unknown or face point there gives no pair.
    let cell = 0.5 * face_spacing_mm;
    let pairs: Vec<EdgePair> = face
        .par_iter()
        .flat_map_iter(|&i| {
            let p = near[i].0;
            let mut out = Vec::new();
            for (j, _) in nodes_tree.within(&[p.x, p.y], neighbour_radius) {
                if j == i || labels[j] != NodeLabel::Face {
                    continue;
                }
                let w = near[j].0 - p;
                for steps in 1..=MAX_MIXED_ACROSS + 1 {
                    let q = p - w * steps as f64;
                    let found = nodes_tree.within(&[q.x, q.y], match_radius);
                    let nearest = found.iter().map(|&(k, _)| k).min();
                    let behind_here = found.iter().all(|&(k, _)| labels[k] == NodeLabel::Behind);
                    // A surface the scanner sees goes on to the next node in: the points there
                    // lie on it. A veil of mixed pixels along a depth jump, dense enough to pass
                    // as a surface, is a plane that holds the rays, which the next node's ray
                    // does not meet near its points: such a node is a mixed pixel. Within the
                    // roll-off's depth of the face a rounded rim curves away from any plane
                    // within a pixel, so the test is made below it only.
                    let surface = nearest.and_then(|k| surface_of[k].as_ref());
                    let veil = behind_here
                        && nearest.is_some_and(|k| -near[k].2 > ROLL_OFF_MAX_MM)
                        && surface.is_some_and(|surface| {
                            let next = q - w;
                            let beyond = nodes_tree.within(&[next.x, next.y], match_radius);
                            !beyond.is_empty()
                                && beyond
                                    .iter()
                                    .all(|&(j, _)| surface.signed_distance(&near[j].1).abs() > band)
                        });
                    if behind_here && !veil {
                        // The node across: the point found there, or (an empty node) its cell.
                        let q_id = match nearest {
                            Some(k) => NodeId::Point(k),
                            None => NodeId::Cell(
                                (q.x / cell).round() as i64,
                                (q.y / cell).round() as i64,
                            ),
                        };
                        // The inside end: the node, or out from it by the dead zone.
                        let run = surface.and_then(|surface| dead_zone(&p, &q, surface));
                        let q = match run {
                            Some(run) => q + (p - q).normalize() * run,
                            None => q,
                        };
                        out.push(EdgePair {
                            p,
                            q,
                            p_id: i,
                            q_id,
                            spans_mixed: steps > 1,
                            face_side: (nearest.is_none() && steps > 1)
                                .then(|| p - w * (steps - 1) as f64),
                        });
                        break;
                    }
                    // Past mixed pixels (and veils) only: the edge lies among them.
                    if !veil && !found.iter().all(|&(k, _)| labels[k] == NodeLabel::Mixed) {
                        break;
                    }
                }
            }
            out
        })
        .collect();
    let consistent = CONSISTENT_SPACINGS * s;
    let mut circle = Circle3 {
        center: frame.to_3d(&c0),
        normal: plane.normal,
        radius_mm: r0,
    };
    let mut offset = 0.0;
    let mut model_shift = Vector3::zeros();
    let mut last: Option<Edge> = None;
    for it in 0..15 {
        let c2 = frame.to_2d(&circle.center);
        let r = circle.radius_mm;
        // Pairs consistent with the current circle: the face node not inside it, the node
        // across not outside it (drops sporadic gaps in the face away from the edge).
        let chosen: Vec<&EdgePair> = pairs
            .iter()
            .filter(|e| {
                e.straddles(
                    &c2,
                    r + if e.spans_mixed { offset } else { 0.0 },
                    consistent,
                )
            })
            .collect();
        if chosen.len() < 20 {
            return Err(TcpError::TooFewEdgeSamples {
                method: EdgeMethod::Lattice,
                what: EdgeSamples::StraddlingPairs,
                found: chosen.len(),
                needed: 20,
            });
        }
        let mids: Vec<Point2<f64>> = chosen
            .iter()
            .map(|e| nalgebra::center(&e.p, &e.q))
            .collect();
        let kinds: Vec<bool> = chosen.iter().map(|e| e.spans_mixed).collect();
        let TwoKindFit {
            fit,
            offset: new_offset,
            model_shift: shift,
        } = fit_two_kinds(
            &TwoKinds {
                points: &mids,
                second: &kinds,
            },
            (&circle, offset),
            &frame,
            s,
            CircleSamples::Pairs,
            OffsetPolicy::KeepWhereClear,
        )?;
        model_shift = shift;
        let moved = (fit.circle.center - circle.center).norm()
            + (fit.circle.radius_mm - circle.radius_mm).abs()
            + (new_offset - offset).abs();
        offset = new_offset;
        // Keep the normal of the face plane: midpoints lie in it by construction.
        circle = Circle3 {
            center: fit.circle.center,
            normal: plane.normal,
            radius_mm: fit.circle.radius_mm,
        };
        // The midpoints as samples of the neighbours' edge: those across mixed pixels moved
        // radially by the offset.
        let c2 = frame.to_2d(&circle.center);
        let midpoints = mids
            .iter()
            .zip(&kinds)
            .map(|(m, &k)| {
                let v = m - c2;
                if k && offset != 0.0 {
                    frame.to_3d(&(c2 + v * ((v.norm() - offset) / v.norm())))
                } else {
                    frame.to_3d(m)
                }
            })
            .collect();
        let done = moved < 1e-5 && it > 0;
        last = Some(Edge {
            fit,
            midpoints,
            outside_samples: face.len(),
            inside_samples: inside_count,
            iterations: it + 1,
            pairs_circle: circle,
            span_offset_mm: offset,
            far_span_share: None,
            near_span_share: None,
            wall_tops: None,
        });
        if done {
            break;
        }
    }
    let mut edge = last.expect("the loop runs at least once");
    let share = |side: f64, counted: &dyn Fn(&EdgePair) -> bool| {
        side_share(
            &pairs,
            &edge.pairs_circle,
            &frame,
            &viewpoint,
            consistent,
            side,
            counted,
        )
    };
    edge.far_span_share = share(1.0, &|e| {
        e.spans_mixed && matches!(e.q_id, NodeId::Point(_))
    });
    edge.near_span_share = share(-1.0, &|e| e.spans_mixed);
    // The partition into sectors is arbitrary: average the refinement over eight partitions an
    // eighth of a sector apart, which averages out part of the moiré.
    let phases: Vec<f64> = (0..8).map(|i| i as f64 / 8.0).collect();
    let mut refined = Vec::with_capacity(phases.len());
    for &phase in &phases {
        let mut e = edge.clone();
        refine_by_sectors(&pairs, &frame, &mut e, s, phase)?;
        refined.push(e.fit);
    }
    let n = refined.len() as f64;
    let center = Point3::from(
        refined
            .iter()
            .fold(Vector3::zeros(), |a, f| a + f.circle.center.coords)
            / n,
    );
    let radius_mm = refined.iter().map(|f| f.circle.radius_mm).sum::<f64>() / n;
    // Standard errors: the sector fit's own (the scatter of its 24 points) understates the
    // error, which is mostly the lattice's moiré; the pair-midpoint fit's, from the scatter of
    // hundreds of edge samples that carries the lattice phase, bound it (tests/tcp_accuracy.rs
    // checks them; the comparison is in docs/TUNING.md). To them is added, in quadrature, what
    // the centre owes to the offset between the two kinds of pairs where it is more than moiré:
    // kept, that the two kinds' circles are concentric is not known (against the neighbours'
    // pairs alone); left out, it may be a roll-off narrower than a pixel (docs/TUNING.md).
    // And what a radius of its own for the half of the hole nearer the scanner would do to the
    // centre (see the module docs).
    let mids: Vec<Point2<f64>> = edge.midpoints.iter().map(|m| frame.to_2d(m)).collect();
    let halves_shift = fit_halves(
        &mids,
        &edge.fit.circle,
        &frame,
        Some(&setup.viewpoint),
        s,
        CircleSamples::Pairs,
    )
    .map_or(Vector3::zeros(), |h| h.model_shift);
    let center_std_mm = with_shift(
        with_shift(edge.fit.center_std_mm, &model_shift),
        &halves_shift,
    );
    // And what the centre and radius owe to where the edge lies in spans of mixed pixels next
    // to nodes that returned nothing (see [`empty_side_shift`]).
    let (empty_shift, empty_dr) = empty_side_shift(&pairs, &edge.pairs_circle, &frame, s);
    let center_std_mm = with_shift(center_std_mm, &empty_shift);
    let radius_std_mm = edge.fit.radius_std_mm.hypot(empty_dr);
    edge.fit = CircleFit {
        circle: Circle3 {
            center,
            normal: plane.normal,
            radius_mm,
        },
        center_std_mm,
        radius_std_mm,
        ..refined[0]
    };
    Ok(edge)
}

/// The side of the hole away from the scanner: the pairs whose midpoints lie within this cosine
/// (72.5°) of the in-plane direction of view from the hole's centre (and the side nearer it:
/// within it of the opposite direction).
pub const FAR_SIDE_COS: f64 = 0.3;

/// Of the pairs straddling `circle` on the side of the hole `side` (1: away from `viewpoint`,
/// −1: towards it; within [`FAR_SIDE_COS`] of that in-plane direction from the centre), the share
/// for which `counted` holds; `None` where no pair lies there or the scanner looks along the
/// hole's axis.
fn side_share(
    pairs: &[EdgePair],
    circle: &Circle3,
    frame: &PlaneFrame,
    viewpoint: &Point3<f64>,
    tolerance: f64,
    side: f64,
    counted: impl Fn(&EdgePair) -> bool,
) -> Option<f64> {
    let (c, r) = (frame.to_2d(&circle.center), circle.radius_mm);
    let view = c - frame.to_2d(&frame.plane.project(viewpoint));
    if view.norm() <= 1e-9 * r {
        return None;
    }
    let view = view.normalize() * side;
    let (all, those) = pairs
        .iter()
        .filter(|e| e.straddles(&c, r, tolerance))
        .filter(|e| {
            let m = nalgebra::center(&e.p, &e.q) - c;
            m.dot(&view) > FAR_SIDE_COS * m.norm()
        })
        .fold((0usize, 0usize), |(n, k), e| {
            (n + 1, k + usize::from(counted(e)))
        });
    (all > 0).then(|| those as f64 / all as f64)
}

/// What taking the edge of every pair that spans mixed pixels next to a node that returned
/// nothing between the last of them and that node, instead of among them, does to the circle of
/// the pairs consistent with `circle` (pairs `s` mm apart): the shift of its centre (scanner
/// frame, mm) and of its radius (mm); zero where no pair is of that kind. A mixed pixel mixes two
/// returns, so next to a ray that returned nothing only the face's side of the jump can be mixed,
/// and the span's midpoint lies half a pixel out: on setting rings seen straight on with most
/// jump pixels mixed the diameters were 5–6 µm too large on average, up to 22, with standard
/// errors of 2 µm. But on flanges the spanned points on that side are at times wall points seen
/// at grazing incidence, not mixed pixels, and the edge so taken put one 109 µm off: which is
/// right cannot be told from the scan, so the difference goes into the standard errors
/// (docs/TUNING.md).
fn empty_side_shift(
    pairs: &[EdgePair],
    circle: &Circle3,
    frame: &PlaneFrame,
    s: f64,
) -> (Vector3<f64>, f64) {
    let (c, r) = (frame.to_2d(&circle.center), circle.radius_mm);
    let chosen: Vec<&EdgePair> = pairs
        .iter()
        .filter(|e| e.straddles(&c, r, CONSISTENT_SPACINGS * s))
        .collect();
    if !chosen.iter().any(|e| e.face_side.is_some()) {
        return (Vector3::zeros(), 0.0);
    }
    let fit = |face_side: bool| {
        let mids: Vec<Point3<f64>> = chosen
            .iter()
            .map(|e| {
                let p = if face_side {
                    e.face_side.unwrap_or(e.p)
                } else {
                    e.p
                };
                frame.to_3d(&nalgebra::center(&p, &e.q))
            })
            .collect();
        fit_circle_geometric(&mids, Some(*circle), Some(0.3 * s))
    };
    match (fit(false), fit(true)) {
        (Some(a), Some(b)) => (
            b.circle.center - a.circle.center,
            b.circle.radius_mm - a.circle.radius_mm,
        ),
        _ => (Vector3::zeros(), 0.0),
    }
}

/// Tightens the circle with the extremes of each 15° sector: the edge must pass outside the
/// outermost inside node and inside the innermost face node, an interval much narrower than a
/// pair; its middle is less prone to the moiré of the lattice than the pair midpoints. Sectors
/// whose interval disagrees with the pair circle are left out; a sector whose pairs nearly all
/// span mixed pixels gives its mean midpoint instead.
fn refine_by_sectors(
    pairs: &[EdgePair],
    frame: &PlaneFrame,
    edge: &mut Edge,
    s: f64,
    phase: f64,
) -> Result<(), TcpError> {
    // Wider sectors hold more nodes, so their extremes lie closer to the edge; too few sectors
    // lose the circle's shape. 24 was best of 12–72 on the accuracy test's scans
    // (docs/TUNING.md).
    const SECTORS: usize = 24;
    // A sector's interval that misses the pairs' circle by more than twice that circle's
    // standard errors (which bound its error, see `locate_edge`) holds a node whose label is
    // wrong: a mixed pixel that landed on the surface behind (or on the face) looks like a point
    // of it, and one such node is the sector's extreme. Where most edge pixels are mixed, such
    // sectors moved the centre by up to 10 of those standard errors (docs/TUNING.md).
    let pairs_c = frame.to_2d(&edge.pairs_circle.center);
    let pairs_r = edge.pairs_circle.radius_mm;
    let agreement = SECTOR_AGREEMENT * (edge.fit.center_std_mm.norm() + edge.fit.radius_std_mm);
    let offset = edge.span_offset_mm;
    for _ in 0..4 {
        let c = frame.to_2d(&edge.fit.circle.center);
        let r = edge.fit.circle.radius_mm;
        let mut inner: Vec<Option<(f64, Point2<f64>)>> = vec![None; SECTORS]; // innermost face node
        let mut outer: Vec<Option<(f64, Point2<f64>)>> = vec![None; SECTORS]; // outermost inside node
        let sector = |p: &Point2<f64>| {
            (((((p - c).y.atan2((p - c).x)).to_degrees().rem_euclid(360.0)
                / (360.0 / SECTORS as f64))
                + phase) as usize)
                % SECTORS
        };
        // The distinct face and inside nodes of the pairs within 0.75 s of the edge, per sector.
        let mut face_nodes: Vec<Vec<usize>> = vec![Vec::new(); SECTORS];
        let mut inside_nodes: Vec<Vec<NodeId>> = vec![Vec::new(); SECTORS];
        let mut midpoints = vec![SectorMidpoints::default(); SECTORS];
        for e in pairs {
            let m = nalgebra::center(&e.p, &e.q);
            let shift = if e.spans_mixed { offset } else { 0.0 };
            if ((m - c).norm() - shift - r).abs() <= 0.75 * s {
                midpoints[sector(&m)].add(&(m - c), shift, e.spans_mixed);
            }
            let (p, q) = (&e.p, &e.q);
            let (rp, rq) = ((p - c).norm(), (q - c).norm());
            if rp < r - 0.75 * s || rq > r + 0.75 * s {
                continue;
            }
            let kp = sector(p);
            if inner[kp].is_none_or(|(d, _)| rp < d) {
                inner[kp] = Some((rp, *p));
            }
            let kq = sector(q);
            if outer[kq].is_none_or(|(d, _)| rq > d) {
                outer[kq] = Some((rq, *q));
            }
            if rp >= r && rp <= r + 0.75 * s {
                face_nodes[kp].push(e.p_id);
            }
            if rq <= r && rq >= r - 0.75 * s {
                inside_nodes[kq].push(e.q_id);
            }
        }
        let counts: Vec<(usize, usize)> = face_nodes
            .iter_mut()
            .zip(inside_nodes.iter_mut())
            .map(|(f, i)| (distinct(f), distinct(i)))
            .collect();
        // The extreme of m nodes spread over a band lies about band / (m + 1) from the edge, so
        // where one side is sampled more thinly than the other (face points with negative depth
        // noise are left unknown, see above; pairs need two face nodes but one inside node), the
        // edge is put where the two gaps are in that ratio, not halfway (halfway biases the
        // radius of noisy edges outwards).
        let tight: Vec<Point3<f64>> = inner
            .iter()
            .zip(&outer)
            .zip(&counts)
            .zip(&midpoints)
            .filter_map(|(((i, o), &(m_face, m_inside)), mids)| {
                // Where nearly every pair spans mixed pixels, no extreme brackets the edge
                // tightly: the sector's point is its pairs' mean midpoint.
                if mids.spanning as f64 >= MIXED_SECTOR_SHARE * mids.count as f64 {
                    return mids.mean().map(|v| frame.to_3d(&(c + v)));
                }
                let ((ri, pi), (ro, po)) = ((*i)?, (*o)?);
                let share = (m_face + 1) as f64 / (m_face + m_inside + 2) as f64;
                // Along the radius, not the chord: the two extremes lie at different angles in
                // the sector, and a point on their chord falls inside the circle by up to
                // R·(1 − cos(Δφ/2)).
                let dir = (nalgebra::center(&pi, &po) - c).try_normalize(1e-12)?;
                // The pairs' circle along this direction, which the interval must not miss.
                let r_pairs = pairs_r + dir.dot(&(pairs_c - c));
                let agrees = r_pairs >= ro - agreement && r_pairs <= ri + agreement;
                (ro < ri && agrees).then(|| frame.to_3d(&(c + dir * (ro + share * (ri - ro)))))
            })
            .collect();
        if tight.len() < SECTORS / 2 {
            return Ok(());
        }
        let fit = fit_circle_geometric(&tight, Some(edge.fit.circle), Some(0.1 * s)).ok_or(
            TcpError::Degenerate(Degeneracy::NoCircle(CircleSamples::SectorExtremes)),
        )?;
        edge.fit = CircleFit {
            circle: Circle3 {
                normal: edge.fit.circle.normal,
                ..fit.circle
            },
            ..fit
        };
    }
    Ok(())
}

/// The pair midpoints of one sector near the edge, relative to the circle's centre.
#[derive(Debug, Clone, Copy, Default)]
struct SectorMidpoints {
    count: usize,
    /// Those of pairs that span mixed pixels.
    spanning: usize,
    directions: Vector2<f64>,
    radii_mm: f64,
}

impl SectorMidpoints {
    /// Adds the midpoint `v`, its radius taken `shift` (mm) in.
    fn add(&mut self, v: &Vector2<f64>, shift: f64, spans_mixed: bool) {
        self.count += 1;
        self.spanning += usize::from(spans_mixed);
        self.directions += v.normalize();
        self.radii_mm += v.norm() - shift;
    }

    /// The mean midpoint: the mean radius along the mean direction (`None` for none).
    fn mean(&self) -> Option<Vector2<f64>> {
        if self.count == 0 {
            return None;
        }
        Some(self.directions.try_normalize(1e-12)? * (self.radii_mm / self.count as f64))
    }
}

/// The number of distinct values in `v` (sorted in place).
fn distinct<T: Ord>(v: &mut Vec<T>) -> usize {
    v.sort_unstable();
    v.dedup();
    v.len()
}
