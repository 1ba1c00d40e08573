//! Finding the centring hole in a candidate face, to within a fraction of a millimetre.
//!
//! The face's points are mapped into plane coordinates and binned on an occupancy grid (cells
//! of twice the point spacing, so every cell of solid face holds points). Occupied cells next to
//! an empty one are boundary cells: the outer rim, the centring hole, bolt and pin holes, the
//! edges of occlusions. An MSAC circle through boundary cells is accepted only when its interior
//! is empty and face material surrounds at least half of it, which the centring hole satisfies
//! and the outer rim (full interior) does not; with the nominal radius known the radius must
//! also be within ±20 % of it, which leaves out bolt and pin holes. Because it starts from the
//! hole's own edge, a partly occluded face still works (unlike the face centroid of the paper).

use crate::consensus::{Circle2Model, Msac};
use crate::geometry::Plane;
use crate::spatial::PlaneGrid;
use nalgebra::{Point2, Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Coordinates in a plane: origin, two in-plane unit axes and the unit normal (mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneFrame {
    /// Origin (a point of the plane).
    pub origin: Point3<f64>,
    /// First in-plane axis.
    pub e1: Vector3<f64>,
    /// Second in-plane axis (e1 × e2 = normal).
    pub e2: Vector3<f64>,
    /// The plane.
    pub plane: Plane,
}

impl PlaneFrame {
    /// A frame of `plane` with its origin at the projection of `near` onto it and its first
    /// axis towards the projection of `viewpoint`, so the frame moves with the data under any
    /// rigid motion (which keeps grid cells and sectors, and so the result, invariant).
    pub fn new(plane: Plane, near: &Point3<f64>, viewpoint: &Point3<f64>) -> Self {
        let origin = near - plane.normal * plane.signed_distance(near);
        let toward = viewpoint - origin;
        let in_plane = toward - plane.normal * plane.normal.dot(&toward);
        let (e1, e2) = if in_plane.norm() > 1e-9 * toward.norm().max(1.0) {
            let e1 = in_plane.normalize();
            (e1, plane.normal.cross(&e1))
        } else {
            plane.basis()
        };
        PlaneFrame {
            origin,
            e1,
            e2,
            plane,
        }
    }

    /// Plane coordinates of `p` (its orthogonal projection).
    pub fn to_2d(&self, p: &Point3<f64>) -> Point2<f64> {
        let d = p - self.origin;
        Point2::new(d.dot(&self.e1), d.dot(&self.e2))
    }

    /// The 3D point of plane coordinates `q`.
    pub fn to_3d(&self, q: &Point2<f64>) -> Point3<f64> {
        self.origin + self.e1 * q.x + self.e2 * q.y
    }

    /// Standard errors `std` (per scanner-frame axis, mm) with a term of `term_mm` along the
    /// first axis (the in-plane direction to the viewpoint) added in quadrature.
    pub fn with_view_term(&self, std: Vector3<f64>, term_mm: f64) -> Vector3<f64> {
        Vector3::from_fn(|i, _| std[i].hypot(term_mm * self.e1[i]))
    }

    /// The standard error along the first axis (the in-plane direction to the viewpoint) of
    /// standard errors `std` per scanner-frame axis (mm), taken as independent.
    pub fn view_std(&self, std: &Vector3<f64>) -> f64 {
        std.component_mul(&self.e1).norm()
    }
}

/// The spacings of a scanned surface's points `points` (plane coordinates, mm), from (up to)
/// 2000 seeded sample points: the median nearest-neighbour distance (the step of a pixel
/// lattice), and the sampling spacing √(area per point), the median of r₁₆ √(π / 16) with r₁₆
/// the distance to the 16th neighbour. For one lattice of steps a ≤ b the first is a and the
/// second about √(a·b); unlike the first, the second stays the sampling's scale where clouds
/// from two cameras are merged (two interleaved lattices have near neighbours much closer than
/// their steps). NaN when there are too few distinct points.
///
/// Large clouds are measured on a disc holding about 8000 of their points (the neighbours of a
/// sample need the full density, not the whole surface), which keeps the cost independent of
/// the cloud's size. Discs and the points' own scatter (not a bounding box) choose it, so a
/// rigid motion of the cloud chooses the same points.
pub fn spacings_mm(points: &[Point2<f64>], seed: u64) -> (f64, f64) {
    const K: usize = 16;
    const WINDOW_POINTS: f64 = 8000.0;
    if points.len() <= K {
        return (f64::NAN, f64::NAN);
    }
    // The area the points cover, from their scatter: 4π √det Σ (exact for a uniform disc).
    let n = points.len() as f64;
    let mean = points
        .iter()
        .fold(nalgebra::Vector2::zeros(), |a, p| a + p.coords)
        / n;
    let cov = points.iter().fold(nalgebra::Matrix2::zeros(), |a, p| {
        let d = p.coords - mean;
        a + d * d.transpose()
    }) / n;
    let area =
        (4.0 * std::f64::consts::PI * cov.determinant().max(0.0).sqrt()).max(f64::MIN_POSITIVE);
    // Radius of a disc expected to hold WINDOW_POINTS points at the mean density.
    let half = (WINDOW_POINTS * area / (std::f64::consts::PI * n)).sqrt();
    let in_square = |c: &Point2<f64>, h: f64, p: &Point2<f64>| (p - c).norm() <= h;
    let (window, queries): (Vec<Point2<f64>>, Vec<Point2<f64>>) =
        if (points.len() as f64) < 2.0 * WINDOW_POINTS {
            (points.to_vec(), points.to_vec())
        } else {
            // Of three data points spread through the cloud, the one whose window holds most points
            // (a window centred in a hole would hold none).
            let centre = [points.len() / 4, points.len() / 2, 3 * points.len() / 4]
                .iter()
                .map(|&i| points[i])
                .max_by_key(|c| points.iter().filter(|p| in_square(c, half, p)).count())
                .expect("three candidates");
            let window: Vec<Point2<f64>> = points
                .iter()
                .filter(|p| in_square(&centre, half, p))
                .copied()
                .collect();
            // Queried only well inside the window, so their neighbours are all in it.
            let queries: Vec<Point2<f64>> = window
                .iter()
                .filter(|p| in_square(&centre, 0.5 * half, p))
                .copied()
                .collect();
            (window, queries)
        };
    if window.len() <= K || queries.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let grid = PlaneGrid::new(&window.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut nn = Vec::with_capacity(2000);
    let mut kth = Vec::with_capacity(2000);
    let mut near = Vec::with_capacity(K + 1);
    for _ in 0..queries.len().min(2000) {
        let p = queries[rng.random_range(0..queries.len())];
        grid.nearest_distances(&[p.x, p.y], K + 1, &mut near);
        if let Some(&d) = near.get(1) {
            if d > 0.0 && d.is_finite() {
                nn.push(d);
            }
        }
        if let Some(&d) = near.get(K) {
            if d > 0.0 && d.is_finite() {
                kth.push(d * (std::f64::consts::PI / K as f64).sqrt());
            }
        }
    }
    let median = |mut v: Vec<f64>| {
        if v.is_empty() {
            return f64::NAN;
        }
        let mid = v.len() / 2;
        *v.select_nth_unstable_by(mid, f64::total_cmp).1
    };
    (median(nn), median(kth))
}

/// Occupancy of plane cells by face points.
pub struct Occupancy {
    x0: f64,
    y0: f64,
    cell: f64,
    nx: usize,
    ny: usize,
    occupied: Vec<bool>,
}

impl Occupancy {
    /// Bins `points` into square cells of `cell_mm` (enlarged when the grid would exceed
    /// 4096 cells a side).
    pub fn new(points: &[Point2<f64>], cell_mm: f64) -> Self {
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for p in points {
            x0 = x0.min(p.x);
            y0 = y0.min(p.y);
            x1 = x1.max(p.x);
            y1 = y1.max(p.y);
        }
        let cell = cell_mm.max((x1 - x0).max(y1 - y0) / 4096.0);
        // One empty cell of border all round, so edges of the data are boundaries.
        let (x0, y0) = (x0 - cell, y0 - cell);
        let nx = ((x1 - x0) / cell).ceil() as usize + 2;
        let ny = ((y1 - y0) / cell).ceil() as usize + 2;
        let mut occupied = vec![false; nx * ny];
        for p in points {
            let (i, j) = (((p.x - x0) / cell) as usize, ((p.y - y0) / cell) as usize);
            occupied[j * nx + i] = true;
        }
        Occupancy {
            x0,
            y0,
            cell,
            nx,
            ny,
            occupied,
        }
    }

    /// Cell size (mm).
    pub fn cell_mm(&self) -> f64 {
        self.cell
    }

    /// Whether the cell holding `p` has a point (false outside the grid).
    pub fn occupied_at(&self, p: &Point2<f64>) -> bool {
        let (fx, fy) = ((p.x - self.x0) / self.cell, (p.y - self.y0) / self.cell);
        if fx < 0.0 || fy < 0.0 {
            return false;
        }
        let (i, j) = (fx as usize, fy as usize);
        i < self.nx && j < self.ny && self.occupied[j * self.nx + i]
    }

    /// Centres of occupied cells with an empty 4-neighbour.
    pub fn boundary(&self) -> Vec<Point2<f64>> {
        let mut out = Vec::new();
        for j in 1..self.ny - 1 {
            for i in 1..self.nx - 1 {
                let k = j * self.nx + i;
                if self.occupied[k]
                    && !(self.occupied[k - 1]
                        && self.occupied[k + 1]
                        && self.occupied[k - self.nx]
                        && self.occupied[k + self.nx])
                {
                    out.push(Point2::new(
                        self.x0 + (i as f64 + 0.5) * self.cell,
                        self.y0 + (j as f64 + 0.5) * self.cell,
                    ));
                }
            }
        }
        out
    }

    /// Whether each position `center + r d` (each radius `r` of `radii` in mm, each unit
    /// direction `d` of `directions`, radius by radius) falls in an occupied cell.
    fn hits<'a>(
        &'a self,
        center: &'a Point2<f64>,
        radii: &'a [f64],
        directions: &'a [nalgebra::Vector2<f64>],
    ) -> impl Iterator<Item = bool> + 'a {
        radii.iter().flat_map(move |&r| {
            directions
                .iter()
                .map(move |d| self.occupied_at(&(center + d * r)))
        })
    }

    /// Fraction of the positions of `Occupancy::hits` that fall in occupied cells.
    pub fn fill(
        &self,
        center: &Point2<f64>,
        radii: &[f64],
        directions: &[nalgebra::Vector2<f64>],
    ) -> f64 {
        let hit = self.hits(center, radii, directions).filter(|h| *h).count();
        hit as f64 / (radii.len() * directions.len()) as f64
    }

    /// Whether [`Occupancy::fill`] is at most `max`, stopping at the first position that
    /// decides it (the same answer, fewer lookups for a circle over the face).
    pub fn fill_at_most(
        &self,
        center: &Point2<f64>,
        radii: &[f64],
        directions: &[nalgebra::Vector2<f64>],
        max: f64,
    ) -> bool {
        let total = (radii.len() * directions.len()) as f64;
        let mut hit = 0;
        self.hits(center, radii, directions).all(|h| {
            hit += usize::from(h);
            hit as f64 / total <= max
        })
    }

    /// Whether [`Occupancy::fill`] is at least `min`, stopping as soon as that is certain
    /// either way.
    pub fn fill_at_least(
        &self,
        center: &Point2<f64>,
        radii: &[f64],
        directions: &[nalgebra::Vector2<f64>],
        min: f64,
    ) -> bool {
        let n = radii.len() * directions.len();
        let total = n as f64;
        let (mut hit, mut seen) = (0, 0);
        for h in self.hits(center, radii, directions) {
            hit += usize::from(h);
            seen += 1;
            if hit as f64 / total >= min {
                return true;
            }
            if ((hit + n - seen) as f64 / total) < min {
                return false;
            }
        }
        hit as f64 / total >= min
    }
}

/// A hole found in a face, in its plane coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoleGuess {
    /// Centre (plane coordinates, mm).
    pub center: Point2<f64>,
    /// Radius (mm), good to about a grid cell.
    pub radius_mm: f64,
    /// Boundary cells on the circle.
    pub support: usize,
    /// Fraction of the ring just outside the circle that is face (occlusions lower it).
    pub surround: f64,
}

/// The most strongly supported empty, surrounded circle of the boundary, with its radius in
/// `radius_range_mm`; `None` when there is none.
pub fn find_hole(grid: &Occupancy, radius_range_mm: (f64, f64), seed: u64) -> Option<HoleGuess> {
    let boundary = grid.boundary();
    let cell = grid.cell_mm();
    // Unit directions at 24, 48 and 72 equal steps, computed once (the test runs per hypothesis).
    let ring = |n: usize| -> Vec<nalgebra::Vector2<f64>> {
        (0..n)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / n as f64;
                nalgebra::Vector2::new(a.cos(), a.sin())
            })
            .collect()
    };
    let (d24, d48, d72) = (ring(24), ring(48), ring(72));
    let accept = |m: &Circle2Model| {
        let r = m.radius_mm;
        if !(radius_range_mm.0..=radius_range_mm.1).contains(&r) {
            return false;
        }
        // Outermost ring first: a circle through boundary cells that is not a hole usually has
        // face just inside it, so the count (the same whatever the order) is decided sooner.
        let empty = grid.fill_at_most(
            &m.center,
            &[(r - 2.5 * cell).max(0.8 * r), 0.6 * r, 0.3 * r, 0.0001],
            &d24,
            0.1,
        );
        empty && grid.fill_at_least(&m.center, &[r + 2.0 * cell, r + 4.0 * cell], &d48, 0.5)
    };
    let fit = Msac::<Circle2Model>::new(1.5 * cell)
        .seed(seed)
        .iterations(100, 3000)
        .fit(&boundary, accept)?;
    let surround = grid.fill(
        &fit.model.center,
        &[
            fit.model.radius_mm + 2.0 * cell,
            fit.model.radius_mm + 4.0 * cell,
        ],
        &d72,
    );
    Some(HoleGuess {
        center: fit.model.center,
        radius_mm: fit.model.radius_mm,
        support: fit.inliers.len(),
        surround,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn annulus_with_bolt_holes(step: f64) -> Vec<Point2<f64>> {
        let mut pts = Vec::new();
        let n = (70.0 / step) as i64;
        for i in -n..=n {
            for j in -n..=n {
                let p = Point2::new(3.0 + i as f64 * step, -2.0 + j as f64 * step);
                let r = (p - Point2::new(3.0, -2.0)).norm();
                let bolt = (0..4).any(|k| {
                    let a = (k as f64 + 0.5) * std::f64::consts::FRAC_PI_2;
                    (p - Point2::new(3.0 + 25.0 * a.cos(), -2.0 + 25.0 * a.sin())).norm() < 3.0
                });
                if (15.75..=31.5).contains(&r) && !bolt {
                    pts.push(p);
                }
            }
        }
        pts
    }

    #[test]
    fn the_early_exit_fills_decide_as_the_full_count() {
        let pts = annulus_with_bolt_holes(0.2);
        let grid = Occupancy::new(&pts, 0.3);
        let dirs: Vec<nalgebra::Vector2<f64>> = (0..24)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 24.0;
                nalgebra::Vector2::new(a.cos(), a.sin())
            })
            .collect();
        let mut checked = 0;
        for i in -20..=20 {
            for j in -20..=20 {
                let c = Point2::new(1.7 * i as f64, 1.7 * j as f64);
                let radii = [0.0001, 3.0, 9.0, 14.0];
                let f = grid.fill(&c, &radii, &dirs);
                for t in [0.0, 0.1, 0.5, 0.9, 1.0] {
                    assert_eq!(grid.fill_at_most(&c, &radii, &dirs, t), f <= t, "{c} {t}");
                    assert_eq!(grid.fill_at_least(&c, &radii, &dirs, t), f >= t, "{c} {t}");
                    checked += 1;
                }
            }
        }
        assert_eq!(checked, 41 * 41 * 5);
    }

    #[test]
    fn finds_the_centring_hole_not_the_rim_or_a_bolt_hole() {
        let pts = annulus_with_bolt_holes(0.2);
        let grid = Occupancy::new(&pts, 0.4);
        for range in [(12.0, 19.0), (1.6, 30.0)] {
            let h = find_hole(&grid, range, 1).unwrap();
            assert!(
                (h.center - Point2::new(3.0, -2.0)).norm() < 0.3,
                "{range:?}: {h:?}"
            );
            assert!((h.radius_mm - 15.75).abs() < 0.5, "{h:?}");
            assert!(h.surround > 0.95);
        }
        // A full disc has no hole (its rim fails the empty-interior test).
        let disc: Vec<_> = (-150..=150)
            .flat_map(|i| (-150..=150).map(move |j| Point2::new(i as f64 * 0.2, j as f64 * 0.2)))
            .filter(|p| p.coords.norm() <= 30.0)
            .collect();
        assert!(find_hole(&Occupancy::new(&disc, 0.4), (1.6, 40.0), 1).is_none());
    }
}
