//! The boundary edge method: the edge of the face points themselves, for clouds in which the
//! lattice method has nothing to stand on — resampled or merged exports without a pixel
//! lattice, clouds not in the scanner's frame, and face-only exports in which nothing is seen
//! through the hole.
//!
//! The face points (within the face band of the plane, which leaves out the roll-off of rounded
//! or chamfered rims) are projected orthogonally onto the face plane, so no viewpoint is
//! needed. Where the viewpoint is known (from the second fit round on, when the circle is
//! good), each is instead moved along its ray onto the rim's surface pooled round the hole
//! ([`super::rim_surface`]), which takes its own depth noise out of its position in the plane:
//! the band admits a rolled-off rim's points only where that noise lifted them, and the same
//! noise moved them towards the scanner on both sides of the hole (60 µm noise at 12°, a 0.5 mm
//! round: 16 µm towards the scanner orthogonally, 2 µm along the rays).
//!
//! Around the coarse hole the circle is cut into angular bins (their width below); the
//! innermost face point of each bin is a boundary sample. A geometric circle fit
//! (Levenberg–Marquardt, Huber weights of 0.3 spacing) of the samples gives the edge. Where the
//! bins fall against the sampling lattice makes the samples' gaps vary around the circle (a
//! moiré), so the partition is repeated at eight phases an eighth of a bin apart and the circles
//! averaged; then the bins are re-cut about the new centre and the fit repeated until it
//! settles.
//!
//! The bins' width: the innermost of the points of a bin lies a gap of about a²/w beyond the
//! edge (below), so the wider the bin, the closer its extreme lies to the edge, and the less it
//! moves when a single point near the edge is lost or displaced — the mixed pixels an occluding
//! rim loses in a face-only export, a point of the wall just below the face. But each bin's
//! extreme is also the extreme of its points' lateral noise (depth noise × tan θ under the
//! orthogonal projection), which grows with the points a bin holds, and then more bins average
//! better. So the bins are made only so wide that the gap stays 2.5 × the lateral noise:
//! w = a²/(2.5 σ tan θ), from 3 spacings to 10° of arc (36 bins). A 0.12 mm-spacing scan with
//! 15 µm noise at 15° gets bins of about 13 spacings; a 0.4 mm-spacing scan with 80 µm noise at
//! 30° about 3.5 (docs/TUNING.md has the measurements).
//!
//! Where no pixel lattice is seen, the cloud may have been resampled onto cells, and the bins
//! are also at most 10 spacings wide. A resampled point is the mean of the pixels in its cell;
//! at the edge, a cell that holds a face pixel and a pixel beyond the edge (a mixed pixel, the
//! wall's top) gives a point inside the edge, within the band where the other pixel lies
//! shallow, and such a point is the innermost of whatever bin it falls into: the wider the bin,
//! the more of the edge one such point decides. (A cloud merged from two views shows no lattice
//! either; there the narrower bins measured alike.) Where the pixels are kept as they are, a
//! pixel beyond the edge lies below the band and is no face point, and the widest bins'
//! robustness to lost edge pixels is what counts (faces nearly facing the scanner with every
//! jump pixel mixed: 25 → 35 µm with the narrower bins; docs/TUNING.md).
//!
//! The innermost of the sampled points of a bin lies beyond the true edge, into the material:
//! for points of areal density ρ in a bin of arc width w, by about a²/(w + a) with a² = 1/ρ
//! (the least of w/a independent uniform gaps of a lattice of cell a² against the edge), with ρ
//! counted on the face just outside the edge; on a rim that rolls off within the band, the
//! sampling in the plane is denser where the rim faces the scanner and thinner where it faces
//! away, and the gap scales with it ([`super::rim_surface::OnSurface::gap_factor`], from the
//! pooled surface's slope and the ray). That holds where the edge occludes what lies
//! beyond it — on the side of the hole nearer the scanner, and all round in an export without
//! a wall. On the far side the scanner sees the wall going down from the edge, and the band's
//! innermost point there is often the wall's top, at the edge itself: a sample with a point
//! below the face band within one spacing of it, at its distance from the centre to within 3
//! lateral noise σ (a wall's points lie at the edge's) or farther out by up to half a spacing,
//! is taken as it is; every other sample is moved in by the gap before the fit. (The wall's
//! rows lie a / tan θ apart in depth, so at 0.5 mm spacing the band holds a column's wall top
//! about one time in nine, and the band's innermost point is mostly a face point a gap out, with
//! the wall a gap further in: taking every sample with the wall within a spacing as it is put
//! that side a gap out. Correcting every sample alike, as this method once did, put the two
//! sides a gap apart and moved the centre half a gap towards the scanner: docs/TUNING.md.)
//! Where the viewpoint is known, that holds only where the wall faces the scanner: on the near
//! side it faces away, and what lies below the band there is a mixed pixel or a rolled-off rim,
//! which leaves the band's innermost point a gap out as anywhere else (taken as it is, mixed
//! pixels moved the centre towards the scanner).
//!
//! The two halves of the hole, split across the in-plane direction to the scanner, are sampled
//! differently, and not only by the gap. Where the scanner mixes the pixels that straddle a
//! depth jump (a time-of-flight camera, an interpolated depth map), the half nearer the scanner,
//! where it looks over the edge into the hole, loses its edge pixels and lies up to a pixel
//! further out; the far half, where the wall is seen, has no jump and keeps them: the centre
//! moved towards the scanner by up to half a pixel (face-only exports at 0.12 mm with every
//! such pixel mixed: 61 µm, with standard errors of 9 µm). The real face-only exports show the
//! opposite: near the edge on the side nearer the scanner the points rise 1–2 σ above the face,
//! and that half lies 0.1–0.5 mm further in. Which half is right cannot be told from the scan,
//! so where the viewpoint is known the samples of every partition together are also fitted
//! with a radius offset between the halves ([`fit_halves`]; one partition of the widest bins,
//! 36, holds fewer than the 20 samples per half such a fit needs), and from 0.2 spacings on how
//! far that would move the centre is added to its standard errors; the centre stays the one
//! circle through all. On the real scans that took the in-plane standard errors from two thirds
//! of the centres' scatter about the robot's positions to about all of it (mean |e|²/σ² 2.16 →
//! 1.03, leave-one-out, affine); moving the centre to the offset circle's instead made the rigid
//! RMS residual 0.302 → 0.321 mm and took a third of the simulated error away (docs/TUNING.md).
//!
//! Where the mixed pixels themselves are seen, they tell more: followed up their rays, those
//! just below the near side's edge meet the face plane about the edge ([`super::veil`]). Where
//! that veil is plain and the near half's samples lie more than half a spacing beyond it, or it
//! is a narrow strip wholly inside them (the face pixels the band lost, where a scanner averages
//! depth over each pixel's footprint), how far that excess would move the centre (2/π of it,
//! along the view) is added to the standard errors. The centre is not moved: on our simulator's
//! scans at 0.12 mm that halved the error, but at 0.3 mm the far side's pixels were mixed too
//! (its wall's rows a millimetre apart in depth) and the centre overshot (docs/TUNING.md).

use super::super::error::{CircleSamples, Degeneracy, EdgeMethod, EdgeSamples, TcpError};
use super::super::hole::PlaneFrame;
use super::rim_surface::{RayPoint, RimSurface};
use super::two_kinds::fit_halves;
use super::veil::{below_band, near_side_density, near_side_veil, NearSideVeil};
use crate::geometry::{fit_circle_geometric, with_shift, Circle3, CircleFit};
use crate::spatial::PlaneGrid;
use nalgebra::{Point2, Point3, Vector3};

/// What the boundary method needs.
#[derive(Debug, Clone, Copy)]
pub struct BoundarySetup {
    /// The face plane (normal towards the scanner side) and its plane coordinates.
    pub frame: PlaneFrame,
    /// Points within this distance of the face plane are face points (mm).
    pub face_band_mm: f64,
    /// Near the edge, points up to this height above the face plane are face points too (mm;
    /// the band's unless the edge's pixels are lifted, [`super::lip`]).
    pub face_ceiling_mm: f64,
    /// Point spacing on the face (mm).
    pub spacing_mm: f64,
    /// Coarse hole centre (plane coordinates) and radius (mm).
    pub coarse: (Point2<f64>, f64),
    /// In-plane scatter of the face points from their depth noise (mm).
    pub lateral_noise_mm: f64,
    /// The face points' depth noise σ along the face normal (mm): how far along its ray a
    /// point may lie from where the ray struck the surface.
    pub noise_mm: f64,
    /// The scanner's position (scanner frame), where the scan does not contradict it: what a
    /// radius of its own for the half of the hole nearer it would do to the centre is added to
    /// the centre's standard errors (see the module docs).
    pub viewpoint: Option<Point3<f64>>,
    /// Whether the cloud keeps the scanner's pixels as they are (a pixel lattice is seen, or
    /// one hidden only by rounded coordinates); where it may not, the bins are at most
    /// [`AVERAGED_BIN_SPACINGS`] spacings wide (see the module docs).
    pub pixels_kept: bool,
}

/// The located edge.
#[derive(Debug, Clone)]
pub struct BoundaryEdge {
    /// The fitted edge circle, fitted to the gap-corrected samples (normal = the face
    /// plane's).
    pub fit: CircleFit,
    /// The boundary samples the circle was fitted to, gap-corrected (on the face plane, scanner
    /// frame).
    pub samples: Vec<Point3<f64>>,
    /// The sampling gap the samples without the wall seen below them were moved in by (mm).
    pub gap_mm: f64,
    /// Of those samples, the ones with the wall (or anything) seen just below them, left where
    /// they are.
    pub wall_samples: usize,
    /// Where the mixed pixels below the near side of the edge said its samples lost the edge's
    /// own pixels: that veil (what its excess would do to the centre is in the standard errors;
    /// see the module docs).
    pub near_side_veil: Option<NearSideVeil>,
    /// How many points below the face band lie under the near half of the edge, per edge pixel
    /// ([`near_side_density`]); None where the rays are not known (the viewpoint contradicted).
    pub near_side_density: Option<f64>,
    /// Bins of a partition about the final circle ([`bin_count`]): the samples one partition
    /// takes on a whole edge.
    pub bins: usize,
    /// Fit rounds.
    pub iterations: usize,
}

/// The boundary method (see the module docs).
pub fn locate_boundary(
    points: &[Point3<f64>],
    setup: &BoundarySetup,
) -> Result<BoundaryEdge, TcpError> {
    let BoundarySetup {
        frame,
        face_band_mm: band,
        face_ceiling_mm: ceiling,
        spacing_mm: s,
        coarse: (c0, r0),
        lateral_noise_mm: lateral,
        noise_mm,
        viewpoint,
        pixels_kept,
    } = *setup;
    let widest = (!pixels_kept).then_some(AVERAGED_BIN_SPACINGS);
    let window = WINDOW_SPACINGS * s;
    // In one pass over the cloud, near the coarse edge: the face points (within the band), and
    // the top of what lies below the face (the wall, a rolled-off rim) for the test of each
    // sample; with the viewpoint, the face points' rays and, of both, the depth for the rim's
    // surface.
    let rays_seen = viewpoint.filter(|_| noise_mm > 0.0);
    let mut face_orth: Vec<Point2<f64>> = Vec::new();
    let mut face_rays: Vec<Option<RayPoint>> = Vec::new();
    let mut below: Vec<[f64; 2]> = Vec::new();
    let mut below_rays: Vec<RayPoint> = Vec::new();
    let mut surface_points: Vec<(Point2<f64>, f64)> = Vec::new();
    for p in points {
        let depth = -frame.plane.signed_distance(p);
        let is_face = depth <= band && depth >= -ceiling.max(band);
        let is_below = below_band(depth, band);
        if is_face || is_below {
            let q = frame.to_2d(p);
            if ((q - c0).norm() - r0).abs() <= gather_reach_mm(s) {
                let lifted = depth < -band;
                if is_face {
                    let ray = rays_seen.and_then(|o| RayPoint::new(&frame, p, &o));
                    if lifted {
                        // A face pixel at the edge lifted along its ray ([`super::lip`]), not a
                        // surface: where its ray crosses the plane, kept there.
                        face_orth.push(ray.map_or(q, |r| r.q - r.along * r.depth));
                    } else {
                        face_orth.push(q);
                    }
                    if rays_seen.is_some() {
                        face_rays.push(ray.filter(|_| !lifted));
                    }
                } else {
                    below.push([q.x, q.y]);
                    if let Some(ray) = rays_seen.and_then(|o| RayPoint::new(&frame, p, &o)) {
                        below_rays.push(ray);
                    }
                }
                if rays_seen.is_some() && !lifted {
                    surface_points.push((q, depth));
                }
            }
        }
    }
    let below = PlaneGrid::with_cell(&below, s);
    let mut face = face_orth.clone();
    let mut gap_factor = vec![1.0; face.len()];
    if face.len() < 20 {
        return Err(TcpError::TooFewEdgeSamples {
            method: EdgeMethod::Boundary,
            what: EdgeSamples::FacePointsNearEdge,
            found: face.len(),
            needed: 20,
        });
    }
    let mut circle = Circle3 {
        center: frame.to_3d(&c0),
        normal: frame.plane.normal,
        radius_mm: r0,
    };
    // The last round's circle (with the first partition's figures), every partition's samples
    // together, and how many of them have the wall seen below.
    let mut last: Option<(CircleFit, Vec<Point2<f64>>, usize)> = None;
    let mut gap_mm = 0.0;
    let mut iterations = 0;
    for it in 0..8 {
        iterations = it + 1;
        let c = frame.to_2d(&circle.center);
        let r = circle.radius_mm;
        if rays_seen.is_some() && it == ROUNDS_BEFORE_RAYS {
            // The face points moved along their rays onto the rim's surface about this circle.
            let surface =
                RimSurface::pooled(&surface_points, c, (r - 3.0 * s, r + gather_reach_mm(s)), s);
            for (i, (q, ray)) in face_orth.iter().zip(&face_rays).enumerate() {
                let on = ray.as_ref().and_then(|ray| surface.onto(ray, noise_mm));
                face[i] = on.map_or(*q, |on| on.q);
                gap_factor[i] = on.map_or(1.0, |on| on.gap_factor);
            }
        }
        let bins = bin_count(r, s, lateral, widest);
        gap_mm = sampling_gap(&face, &c, r, s, bins);
        // A sample where the edge hides what lies beyond it, moved in by the gap (as the
        // sampling there has it); one that is the wall's top, as it is: a point below the band
        // within a spacing of it, at its distance from the centre to within the lateral noise,
        // or farther out by up to half a spacing.
        let corrected = |i: usize| -> (Point2<f64>, bool) {
            let q = &face[i];
            let rq = (q - c).norm();
            let wall = wall_faces_viewpoint(&frame, viewpoint.as_ref(), &c, q)
                && below.any_within(&[q.x, q.y], s, |b| {
                    let rb = (Point2::new(b[0], b[1]) - c).norm();
                    rb >= rq - WALL_TOP_LATERAL_SIGMAS * lateral && rb <= rq + 0.5 * s
                });
            let gap = gap_mm * gap_factor[i];
            if wall || rq <= gap {
                (*q, wall)
            } else {
                (c + (q - c) * ((rq - gap) / rq), false)
            }
        };
        let mut fits = Vec::with_capacity(PHASES);
        // Each face point taken by a partition, corrected once (the partitions share most).
        let mut taken: Vec<Option<(Point2<f64>, bool)>> = vec![None; face.len()];
        for phase in 0..PHASES {
            // From 2 spacings inside the circle: face points deep inside it are not the hole's
            // edge (a cable, a point of another surface within the band).
            let inner = innermost(
                &face,
                &c,
                (r - 2.0 * s, r + window),
                bins,
                phase as f64 / PHASES as f64,
            );
            let flat: Vec<Point2<f64>> = inner
                .iter()
                .map(|&i| taken[i].get_or_insert_with(|| corrected(i)).0)
                .collect();
            if flat.len() < 12 {
                return Err(TcpError::TooFewEdgeSamples {
                    method: EdgeMethod::Boundary,
                    what: EdgeSamples::BoundarySamples,
                    found: flat.len(),
                    needed: 12,
                });
            }
            let flat: Vec<Point3<f64>> = flat.iter().map(|q| frame.to_3d(q)).collect();
            fits.push(
                fit_circle_geometric(&flat, Some(circle), Some(0.3 * s)).ok_or(
                    TcpError::Degenerate(Degeneracy::NoCircle(CircleSamples::Boundary)),
                )?,
            );
        }
        let n = fits.len() as f64;
        let center = Point3::from(
            fits.iter()
                .fold(Vector3::zeros(), |a, f| a + f.circle.center.coords)
                / n,
        );
        let radius_mm = fits.iter().map(|f| f.circle.radius_mm).sum::<f64>() / n;
        let moved = (center - circle.center).norm() + (radius_mm - circle.radius_mm).abs();
        circle = Circle3 {
            center,
            normal: frame.plane.normal,
            radius_mm,
        };
        // Figures of the first partition (its samples are independent of one another).
        let wall_samples = taken.iter().flatten().filter(|(_, wall)| *wall).count();
        let pooled: Vec<Point2<f64>> = taken.iter().flatten().map(|(q, _)| *q).collect();
        last = Some((CircleFit { circle, ..fits[0] }, pooled, wall_samples));
        if moved < 1e-4 * s && (it >= ROUNDS_BEFORE_RAYS || rays_seen.is_none()) {
            break;
        }
    }
    let (mut fit, pooled, wall_samples) = last.expect("the loop runs at least once");
    // Where the mixed pixels below the near side say its samples lost the edge's own pixels,
    // how far that side's excess would move the centre, in its standard errors along the view
    // ([`super::veil`]).
    let c = frame.to_2d(&fit.circle.center);
    let near_side_veil = rays_seen.and_then(|o| {
        near_side_veil(
            &below_rays,
            &pooled,
            (c, fit.circle.radius_mm),
            frame.to_2d(&o) - c,
            (s, band),
        )
    });
    // How much lies below that side at all: with the nominal flange known, an edge beyond the
    // bore with nothing there lost its pixels ([`super::beyond_bore`]).
    let near_side_density = rays_seen.map(|o| {
        near_side_density(
            &below_rays,
            (c, fit.circle.radius_mm),
            frame.to_2d(&o) - c,
            (s, band),
        )
    });
    if let Some(veil) = near_side_veil.as_ref().filter(|v| v.plain()) {
        fit.center_std_mm = frame.with_view_term(fit.center_std_mm, veil.centre_shift_mm());
    }
    // How far the centre would move if the half of the hole nearer the scanner, where it looks
    // over the edge into the hole, had a radius of its own (see the module docs), from every
    // partition's samples together: where the bins are widest (36, at low noise) one partition
    // holds fewer than the 20 per half a fit needs.
    let model_shift = fit_halves(
        &pooled,
        &fit.circle,
        &frame,
        viewpoint.as_ref(),
        s,
        CircleSamples::Boundary,
    )?
    .model_shift;
    fit.center_std_mm = with_shift(fit.center_std_mm, &model_shift);
    Ok(BoundaryEdge {
        fit,
        samples: pooled.iter().map(|q| frame.to_3d(q)).collect(),
        gap_mm,
        wall_samples,
        near_side_veil,
        near_side_density,
        bins: bin_count(circle.radius_mm, s, lateral, widest),
        iterations,
    })
}

/// Whether the hole's wall below the edge at `q` (plane coordinates) of a hole about `c` faces
/// the scanner at `viewpoint` (scanner frame), so that what lies just below the face band there
/// can be the wall's top. The wall faces the hole's axis: on the side of the hole nearer the
/// scanner it faces away, and anything below the band there is a mixed pixel or a rolled-off
/// rim, not the wall (see the module docs). Without a viewpoint every sample may have the wall.
fn wall_faces_viewpoint(
    frame: &PlaneFrame,
    viewpoint: Option<&Point3<f64>>,
    c: &Point2<f64>,
    q: &Point2<f64>,
) -> bool {
    viewpoint.is_none_or(|o| {
        let to_scanner = o - frame.to_3d(q);
        let outward = q - c;
        outward.x * to_scanner.dot(&frame.e1) + outward.y * to_scanner.dot(&frame.e2) < 0.0
    })
}

/// How far (spacings) about the coarse edge the edge is looked for: the coarse hole is good to
/// about a grid cell (two spacings), and this reaches well beyond.
const WINDOW_SPACINGS: f64 = 6.0;

/// How far (mm) about the coarse edge the method gathers the cloud's points, at point spacing
/// `s` (mm): its window and four spacings more, for the samples' neighbours and the rim's
/// surface.
pub fn gather_reach_mm(s: f64) -> f64 {
    WINDOW_SPACINGS * s + 4.0 * s
}

/// Fit rounds before the face points are moved along their rays, once: the rim's surface is
/// pooled about the circle, which the coarse hole gives to a spacing or so only and the first
/// round to micrometres (the circle moves by no more from there on; pooling it again every
/// round only made the fit wander for all eight rounds: docs/TUNING.md).
const ROUNDS_BEFORE_RAYS: usize = 1;

/// The wall's points lie at the edge's distance from the centre to within this many lateral
/// noise σ (their depth noise moves them across the plane as it does the face's).
const WALL_TOP_LATERAL_SIGMAS: f64 = 3.0;

/// Bin partitions averaged, an eighth of a bin apart.
const PHASES: usize = 8;

/// The bins' sampling gap a²/w is kept at this many times the face points' lateral noise (see
/// the module docs).
const GAP_PER_LATERAL_NOISE: f64 = 2.5;

/// The widest bins (in spacings of arc) where the cloud may not keep the scanner's pixels as
/// they are (see the module docs). On clouds resampled to 0.15 mm cells (0.12 mm spacing) the
/// worst centre error went 14.0 → 8.0 µm; sagitta-based caps did alike (docs/TUNING.md).
pub const AVERAGED_BIN_SPACINGS: f64 = 10.0;

/// Bins on a circle of radius `r` (mm) for points of spacing `s` (mm) and lateral noise
/// `lateral` (mm): of arc width w = s² / (2.5 × lateral), from 3 spacings to 10° of arc (at
/// least 36 bins) or to `widest` spacings where that is less (see the module docs). The samples
/// one partition takes on a whole edge.
pub fn bin_count(r: f64, s: f64, lateral: f64, widest: Option<f64>) -> usize {
    let most = (std::f64::consts::TAU * r / 36.0)
        .min(widest.map_or(f64::INFINITY, |k| k * s))
        .max(3.0 * s);
    let w = if lateral > 0.0 {
        (s * s / (GAP_PER_LATERAL_NOISE * lateral)).clamp(3.0 * s, most)
    } else {
        most
    };
    ((std::f64::consts::TAU * r / w).floor() as usize).max(36)
}

/// Indices into `face` of the point nearest `c` in each of `bins` angular bins about it,
/// shifted by `phase` of a bin, among the points at distances `(from, to)` (mm) from `c`: the
/// boundary samples of a hole about `c` in the face points around it.
pub(crate) fn innermost(
    face: &[Point2<f64>],
    c: &Point2<f64>,
    (from, to): (f64, f64),
    bins: usize,
    phase: f64,
) -> Vec<usize> {
    let mut inner: Vec<Option<(f64, usize)>> = vec![None; bins];
    for (i, q) in face.iter().enumerate() {
        let d = q - c;
        let rq = d.norm();
        if rq < from || rq > to {
            continue;
        }
        let a = d.y.atan2(d.x).rem_euclid(std::f64::consts::TAU);
        let k = ((a / std::f64::consts::TAU * bins as f64 + phase) as usize) % bins;
        if inner[k].is_none_or(|(best, _)| rq < best) {
            inner[k] = Some((rq, i));
        }
    }
    inner.iter().flatten().map(|&(_, i)| i).collect()
}

/// The expected gap (mm) between the edge circle of radius `r` about `c` and the innermost
/// sample of a bin of [`bin_count`]: a²/(w + a), with a² the area per point counted on the
/// annulus from r + s to r + 5s (bins of the annulus that hold no point, such as those of an
/// occluded sector or a bolt hole, are left out of the area).
fn sampling_gap(face: &[Point2<f64>], c: &Point2<f64>, r: f64, s: f64, bins: usize) -> f64 {
    let (inner, outer) = (r + s, r + 5.0 * s);
    let mut counts = vec![0usize; bins];
    for q in face {
        let d = q - c;
        let rq = d.norm();
        if rq >= inner && rq <= outer {
            let a = d.y.atan2(d.x).rem_euclid(std::f64::consts::TAU);
            counts[((a / std::f64::consts::TAU * bins as f64) as usize).min(bins - 1)] += 1;
        }
    }
    let occupied = counts.iter().filter(|&&n| n > 0).count();
    let points: usize = counts.iter().sum();
    if points == 0 {
        return 0.0;
    }
    let area =
        std::f64::consts::PI * (outer * outer - inner * inner) * occupied as f64 / bins as f64;
    let cell = area / points as f64;
    let w = std::f64::consts::TAU * r / bins as f64;
    cell / (w + cell.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Plane;
    use nalgebra::Vector3;

    /// A square lattice of step `a` rotated by `turn` rad, with an annulus of inner radius
    /// `r_in` about (cx, cy) kept.
    fn annulus(a: f64, turn: f64, cx: f64, cy: f64, r_in: f64) -> Vec<Point3<f64>> {
        let (st, ct) = turn.sin_cos();
        let n = (40.0 / a) as i64;
        let mut out = Vec::new();
        for i in -n..=n {
            for j in -n..=n {
                let (u, v) = (i as f64 * a + 0.37 * a, j as f64 * a + 0.11 * a);
                let (x, y) = (ct * u - st * v, st * u + ct * v);
                let r = (x - cx).hypot(y - cy);
                if r >= r_in && r <= 30.0 {
                    out.push(Point3::new(x, y, 500.0));
                }
            }
        }
        out
    }

    /// The setup for the face z = 500 seen from the origin, spacing `a`, a coarse hole about
    /// (x, y) of radius `r` (mm), no lateral noise (the widest bins).
    fn flat_setup(a: f64, (x, y): (f64, f64), r: f64) -> BoundarySetup {
        let plane = Plane::through(&Point3::new(0.0, 0.0, 500.0), &Vector3::z());
        let frame = PlaneFrame::new(plane, &Point3::new(0.0, 0.0, 500.0), &Point3::origin());
        BoundarySetup {
            frame,
            face_band_mm: 0.1,
            face_ceiling_mm: 0.1,
            spacing_mm: a,
            coarse: (frame.to_2d(&Point3::new(x, y, 500.0)), r),
            lateral_noise_mm: 0.0,
            noise_mm: 0.0,
            viewpoint: None,
            pixels_kept: true,
        }
    }

    /// The face as above and, on the +x half, the wall going down from the edge: its top within
    /// the face band (at the edge itself), the rest below it, as a scanner looking in from -x
    /// sees it. With `mixed`, on the -x half points below the band just inside the edge, as the
    /// pixels there mixed with the hole beyond leave them, seen from `viewpoint`. Checks that
    /// the centre is not moved and that the samples of the -x side (where the wall cannot be
    /// seen) were moved in by the gap, those over the wall not.
    fn check_the_wall_on_one_side(mixed: bool, viewpoint: Option<Point3<f64>>) {
        let a = 0.3;
        let (cx, cy, r_in) = (0.4, 0.2, 15.75);
        let mut pts = annulus(a, 0.7, cx, cy, r_in);
        let turns = (std::f64::consts::TAU * r_in / a) as usize;
        for k in 0..turns {
            let t = std::f64::consts::TAU * (k as f64 + 0.5) / turns as f64;
            let (u, v) = t.sin_cos();
            if v > 0.0 {
                for depth in [0.05, 0.4, 0.8] {
                    pts.push(Point3::new(cx + r_in * v, cy + r_in * u, 500.0 - depth));
                }
            } else if mixed {
                let r = r_in - 0.2 * a;
                pts.push(Point3::new(cx + r * v, cy + r * u, 500.0 - 0.8));
            }
        }
        let setup = BoundarySetup {
            viewpoint,
            ..flat_setup(a, (cx + 0.2, cy), r_in + 0.3)
        };
        let e = locate_boundary(&pts, &setup).unwrap();
        let c = e.fit.circle.center;
        let err = (c - Point3::new(cx, cy, 500.0)).norm();
        // Half a gap (15 µm here) is what correcting every sample alike moves it by; taking
        // every sample as it is moves it as far the other way.
        assert!(
            err < 0.2 * e.gap_mm,
            "centre off by {err:.5} mm (gap {:.4})",
            e.gap_mm
        );
        let side = |q: &Point3<f64>| {
            let d = q - Point3::new(cx, cy, 500.0);
            (d.x / d.norm() < -0.3, d.norm() - r_in)
        };
        let near: Vec<f64> = e
            .samples
            .iter()
            .map(side)
            .filter(|s| s.0)
            .map(|s| s.1)
            .collect();
        let over: Vec<f64> = e
            .samples
            .iter()
            .map(side)
            .filter(|s| !s.0)
            .map(|s| s.1)
            .collect();
        assert!(!near.is_empty() && e.wall_samples > 0 && e.wall_samples < e.samples.len());
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        assert!(
            (mean(&near) - mean(&over)).abs() < 0.1 * a,
            "the two sides' samples {:.4} and {:.4} mm from the edge",
            mean(&near),
            mean(&over)
        );
        assert!((e.fit.circle.radius_mm - r_in).abs() < 0.15 * a);
    }

    #[test]
    fn the_wall_seen_on_one_side_does_not_move_the_centre() {
        // Correcting the samples over the wall by the gap too moved the centre by half a gap
        // towards -x.
        check_the_wall_on_one_side(false, None);
    }

    #[test]
    fn mixed_pixels_below_the_near_edge_are_not_taken_for_the_wall() {
        // Seen from -x, 700 mm above the face (12° off its normal): the wall on the -x side
        // faces away, so the points below the band there are not its top. Taken for it, they
        // left the -x side's samples where they were and moved the centre towards -x.
        check_the_wall_on_one_side(true, Some(Point3::new(-150.0, 0.0, 1200.0)));
    }

    #[test]
    fn depth_noise_along_the_rays_of_a_rounded_rim_does_not_move_the_centre() {
        // Rays through a 0.3 mm lattice on the face z = 500 from 150 mm aside and 700 mm above
        // (12° off the normal) strike a rim rounded by 0.5 mm into the hole (kept down to 1 mm,
        // a face-only export); 60 µm depth noise along each ray. The band admits the
        // roll-off's points only where the noise lifted them, and that noise moved them
        // towards the scanner: taken where they were projected, the circle followed; moved
        // along their rays onto the rim's surface, it does not.
        use rand::SeedableRng;
        use rand_distr::{Distribution, Normal};
        let (a, (cx, cy), edge) = (0.3, (0.4, 0.2), 16.25);
        let eye = Point3::new(-150.0, 0.0, 1200.0);
        let depth = |p: &Point3<f64>| {
            let u = (edge - (p.x - cx).hypot(p.y - cy)).clamp(0.0, 0.5);
            if u >= 0.5 {
                f64::INFINITY
            } else {
                0.5 - (0.25 - u * u).sqrt()
            }
        };
        // Where the ray through the lattice node `n` first meets the surface (down to 1 mm).
        let strike = |n: &Point3<f64>| -> Option<Point3<f64>> {
            let ray = (n - eye).normalize();
            let at = |dz: f64| eye + ray * ((eye.z - 500.0 + dz) / -ray.z);
            let below = |dz: f64| dz >= depth(&at(dz));
            let mut lo = (0..=100).map(|k| k as f64 * 0.01).find(|&dz| below(dz))?;
            let mut hi = lo;
            lo = (lo - 0.01).max(0.0);
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                if below(mid) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            Some(at(hi))
        };
        let noise = Normal::new(0.0, 0.06).unwrap();
        let view = |setup: &BoundarySetup, seed: u64| {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let pts: Vec<Point3<f64>> = annulus(a, 0.3 + 0.1 * seed as f64, cx, cy, 15.0)
                .iter()
                .filter_map(&strike)
                .map(|p| p + (p - eye).normalize() * noise.sample(&mut rng))
                .collect();
            let e = locate_boundary(&pts, setup).unwrap();
            // Along the in-plane direction to the scanner (-x).
            cx - e.fit.circle.center.x
        };
        let setup = BoundarySetup {
            face_band_mm: 3.5 * 0.06,
            lateral_noise_mm: 0.06 * 0.21,
            noise_mm: 0.06,
            viewpoint: Some(eye),
            ..flat_setup(a, (cx + 0.2, cy), edge)
        };
        let orthogonal = BoundarySetup {
            noise_mm: 0.0,
            ..setup
        };
        let seeds = 0..8;
        let mean = |s: &BoundarySetup| seeds.clone().map(|k| view(s, k)).sum::<f64>() / 8.0;
        let (along, before) = (mean(&setup), mean(&orthogonal));
        assert!(
            before > 0.010,
            "the effect is there: {before:.4} mm towards the scanner"
        );
        assert!(
            along.abs() < 0.3 * before,
            "{along:.4} mm towards the scanner"
        );
    }

    #[test]
    fn points_inside_the_edge_decide_less_of_it_where_no_pixel_lattice_is_seen() {
        // A resampled cloud: at the edge, a cell that averages a face pixel with one beyond it
        // gives a point inside the edge, within the band. Here one such point every 3 mm along
        // the third of the edge towards -x, 0.4 spacing inside it. Each is the innermost of its
        // bin; with the widest bins (10°, 23 spacings here) nearly every bin of that side holds
        // one, with bins of 10 spacings fewer than half.
        let a = 0.12;
        let (cx, cy, r_in) = (0.4, 0.2, 15.75);
        let mut pts = annulus(a, 0.7, cx, cy, r_in);
        let n = (std::f64::consts::TAU * r_in / 3.0) as usize;
        for k in 0..n {
            let (sin, cos) = (std::f64::consts::TAU * (k as f64 + 0.5) / n as f64).sin_cos();
            if cos < -0.5 {
                let r = r_in - 0.4 * a;
                pts.push(Point3::new(cx + r * cos, cy + r * sin, 500.0));
            }
        }
        let error = |pixels_kept| {
            let setup = BoundarySetup {
                pixels_kept,
                ..flat_setup(a, (cx + 0.1, cy), r_in + 0.1)
            };
            let e = locate_boundary(&pts, &setup).unwrap();
            (e.fit.circle.center - Point3::new(cx, cy, 500.0)).norm()
        };
        let (kept, averaged) = (error(true), error(false));
        println!("centre off by {kept:.5} mm (pixels kept), {averaged:.5} mm (no lattice)");
        assert!(kept > 0.1 * a, "the effect is there: {kept:.5} mm");
        assert!(
            averaged < 0.6 * kept,
            "{averaged:.5} mm against {kept:.5} mm"
        );
    }

    #[test]
    fn a_sampled_hole_edge_gives_the_centre_and_the_corrected_radius() {
        for (a, turn) in [(0.5, 0.3), (0.12, 1.1), (0.4, 0.0)] {
            let (cx, cy, r_in) = (0.83, -1.27, 15.75);
            let pts = annulus(a, turn, cx, cy, r_in);
            let setup = flat_setup(a, (cx + 0.3, cy - 0.2), r_in + 0.4);
            let e = locate_boundary(&pts, &setup).unwrap();
            let c = e.fit.circle.center;
            let centre_err = (c - Point3::new(cx, cy, 500.0)).norm();
            let radius_err = e.fit.circle.radius_mm - r_in;
            println!("spacing {a}: centre {centre_err:.5} mm, radius {radius_err:+.5} mm");
            assert!(
                centre_err < 0.06 * a,
                "spacing {a}: centre off by {centre_err:.5} mm"
            );
            assert_eq!(e.wall_samples, 0, "nothing lies below this face");
            assert!(
                radius_err.abs() < 0.15 * a,
                "spacing {a}: radius off by {radius_err:.5} mm (gap {:.4})",
                e.gap_mm
            );
        }
    }
}
