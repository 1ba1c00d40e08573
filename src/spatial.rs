//! Nearest-neighbour queries over points (a kiddo k-d tree built once and shared by the stages
//! that need it). Distances are returned in mm; kiddo's squared distances stay inside.

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use std::num::NonZero;

/// A k-d tree over `K`-dimensional points (mm); items are indices into the slice it was built
/// from.
pub struct Tree<const K: usize> {
    tree: ImmutableKdTree<f64, K>,
    len: usize,
}

impl<const K: usize> Tree<K> {
    /// Builds the tree (empty input gives an empty tree).
    pub fn new(points: &[[f64; K]]) -> Self {
        // The immutable tree fails only when item indices overflow u64, which no slice can reach.
        let tree = ImmutableKdTree::new_from_slice(points).expect("item indices fit u64");
        Tree {
            tree,
            len: points.len(),
        }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when the tree holds no point.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The `k` nearest points to `p` as (index, distance in mm), nearest first.
    pub fn nearest(&self, p: &[f64; K], k: usize) -> Vec<(usize, f64)> {
        if self.len == 0 || k == 0 {
            return Vec::new();
        }
        self.tree
            .query(p)
            .nearest_n::<SquaredEuclidean<f64>>(NonZero::new(k.min(self.len)).expect("k > 0"))
            .execute()
            .into_iter()
            .map(|r| (r.item as usize, r.distance.sqrt()))
            .collect()
    }

    /// Every point within `radius_mm` of `p` as (index, distance in mm), nearest first.
    pub fn within(&self, p: &[f64; K], radius_mm: f64) -> Vec<(usize, f64)> {
        if self.len == 0 {
            return Vec::new();
        }
        self.tree
            .query(p)
            .within::<SquaredEuclidean<f64>>(radius_mm * radius_mm)
            .execute()
            .into_iter()
            .map(|r| (r.item as usize, r.distance.sqrt()))
            .collect()
    }
}

/// Plane points (mm, finite) binned on a uniform square grid, for exact k-nearest-neighbour
/// distances and disc queries where the points cover the plane about evenly (a scanned
/// surface): building it is a counting sort, and a query visits the rings of cells about its
/// own until no nearer point can lie beyond them. The distances are those of [`Tree::nearest`]
/// bit for bit (the same squared sums, rooted once).
pub struct PlaneGrid {
    x0: f64,
    y0: f64,
    cell: f64,
    nx: usize,
    ny: usize,
    /// Offsets of each cell's points in `points` (one more than there are cells).
    start: Vec<u32>,
    points: Vec<[f64; 2]>,
    /// Each of `points`' index in the points the grid was built from.
    index: Vec<u32>,
}

impl PlaneGrid {
    /// Bins `points` into cells holding about four points each on average.
    pub fn new(points: &[[f64; 2]]) -> Self {
        let extent = bounds(points);
        let (x0, y0, x1, y1) = extent;
        let n = points.len().max(1) as f64;
        let area = ((x1 - x0) * (y1 - y0)).max(f64::MIN_POSITIVE);
        Self::binned(points, extent, (4.0 * area / n).sqrt())
    }

    /// Bins `points` into square cells of `cell_mm` (enlarged where the grid would exceed 1024
    /// cells a side).
    pub fn with_cell(points: &[[f64; 2]], cell_mm: f64) -> Self {
        Self::binned(points, bounds(points), cell_mm)
    }

    /// [`PlaneGrid::with_cell`] for points of the bounding box `(x0, y0, x1, y1)`.
    fn binned(points: &[[f64; 2]], (x0, y0, x1, y1): (f64, f64, f64, f64), cell_mm: f64) -> Self {
        let cell = cell_mm
            .max(((x1 - x0).max(y1 - y0)) / 1024.0)
            .max(f64::MIN_POSITIVE);
        let nx = if points.is_empty() {
            1
        } else {
            ((x1 - x0) / cell) as usize + 1
        };
        let ny = if points.is_empty() {
            1
        } else {
            ((y1 - y0) / cell) as usize + 1
        };
        let cell_of = |p: &[f64; 2]| -> usize {
            let i = (((p[0] - x0) / cell) as usize).min(nx - 1);
            let j = (((p[1] - y0) / cell) as usize).min(ny - 1);
            j * nx + i
        };
        let mut start = vec![0u32; nx * ny + 1];
        for p in points {
            start[cell_of(p) + 1] += 1;
        }
        for c in 0..nx * ny {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut sorted = vec![[0.0; 2]; points.len()];
        let mut index = vec![0u32; points.len()];
        for (k, p) in points.iter().enumerate() {
            let c = cell_of(p);
            sorted[fill[c] as usize] = *p;
            index[fill[c] as usize] = k as u32;
            fill[c] += 1;
        }
        PlaneGrid {
            x0,
            y0,
            cell,
            nx,
            ny,
            start,
            points: sorted,
            index,
        }
    }

    /// Whether a point within `radius_mm` of `p` satisfies `keep`.
    pub fn any_within(
        &self,
        p: &[f64; 2],
        radius_mm: f64,
        keep: impl Fn(&[f64; 2]) -> bool,
    ) -> bool {
        if self.points.is_empty() || radius_mm.is_nan() || radius_mm < 0.0 {
            return false;
        }
        // The cells the disc's bounding square overlaps, per axis; none when it misses the grid.
        let span = |v: f64, lo: f64, n: usize| -> Option<(usize, usize)> {
            let a = ((v - radius_mm - lo) / self.cell).floor().max(0.0);
            let b = ((v + radius_mm - lo) / self.cell)
                .floor()
                .min((n - 1) as f64);
            (a <= b).then_some((a as usize, b as usize))
        };
        let (Some((i0, i1)), Some((j0, j1))) =
            (span(p[0], self.x0, self.nx), span(p[1], self.y0, self.ny))
        else {
            return false;
        };
        let r2 = radius_mm * radius_mm;
        (j0..=j1).any(|j| {
            (i0..=i1).any(|i| {
                let c = j * self.nx + i;
                self.points[self.start[c] as usize..self.start[c + 1] as usize]
                    .iter()
                    .any(|q| {
                        let (dx, dy) = (p[0] - q[0], p[1] - q[1]);
                        dx * dx + dy * dy <= r2 && keep(q)
                    })
            })
        })
    }

    /// The distances (mm) from `p` to its `k` nearest points, nearest first, into `out`
    /// (fewer when the grid holds fewer points).
    pub fn nearest_distances(&self, p: &[f64; 2], k: usize, out: &mut Vec<f64>) {
        let mut best: Vec<f64> = Vec::with_capacity(k + 1);
        self.k_nearest(p, k, |d2, _| d2, |d2| *d2, &mut best);
        out.clear();
        out.extend(best.iter().map(|d2| d2.sqrt()));
    }

    /// The `k` nearest points to `p`, nearest first, into `out`: each one's distance (mm) and
    /// its index in the points the grid was built from (fewer when the grid holds fewer
    /// points; ties in the order the grid holds them).
    pub fn nearest(&self, p: &[f64; 2], k: usize, out: &mut Vec<(f64, usize)>) {
        let mut best: Vec<(f64, u32)> = Vec::with_capacity(k + 1);
        self.k_nearest(p, k, |d2, at| (d2, at as u32), |b| b.0, &mut best);
        out.clear();
        out.extend(
            best.iter()
                .map(|&(d2, at)| (d2.sqrt(), self.index[at as usize] as usize)),
        );
    }

    /// The `k` points nearest `p` into `best`, ascending, each as `item(squared distance, its
    /// place in the grid)`, `d2` reading an item's squared distance back: the cells' rings about
    /// `p`'s are visited until no nearer point can lie beyond them.
    fn k_nearest<T: Copy>(
        &self,
        p: &[f64; 2],
        k: usize,
        item: impl Fn(f64, usize) -> T,
        d2: impl Fn(&T) -> f64,
        best: &mut Vec<T>,
    ) {
        best.clear();
        if k == 0 || self.points.is_empty() {
            return;
        }
        let k = k.min(self.points.len());
        let (nx, ny) = (self.nx as i64, self.ny as i64);
        // The cell of p, or the grid's cell nearest to it when p lies outside (the rings then
        // grow from there, at most across the grid).
        let cell_index = |v: f64, lo: f64, n: i64| -> i64 {
            let f = ((v - lo) / self.cell).floor();
            if f.is_nan() {
                0
            } else {
                f.clamp(0.0, (n - 1) as f64) as i64
            }
        };
        let (ci, cj) = (cell_index(p[0], self.x0, nx), cell_index(p[1], self.y0, ny));
        let visit = |i: i64, j: i64, best: &mut Vec<T>| {
            if i < 0 || j < 0 || i >= nx || j >= ny {
                return;
            }
            let c = (j * nx + i) as usize;
            let from = self.start[c] as usize;
            for (at, q) in self.points[from..self.start[c + 1] as usize]
                .iter()
                .enumerate()
            {
                let (dx, dy) = (p[0] - q[0], p[1] - q[1]);
                let dd = dx * dx + dy * dy;
                if best.len() < k || dd < d2(&best[k - 1]) {
                    let to = best.partition_point(|b| d2(b) <= dd);
                    best.insert(to, item(dd, from + at));
                    best.truncate(k);
                }
            }
        };
        let mut r = 0i64;
        loop {
            if r == 0 {
                visit(ci, cj, best);
            } else {
                for i in ci - r..=ci + r {
                    visit(i, cj - r, best);
                    visit(i, cj + r, best);
                }
                for j in cj - r + 1..cj + r {
                    visit(ci - r, j, best);
                    visit(ci + r, j, best);
                }
            }
            // Every point within `reach` of p lies in the cells visited so far.
            let reach = (p[0] - (self.x0 + (ci - r) as f64 * self.cell))
                .min(self.x0 + (ci + r + 1) as f64 * self.cell - p[0])
                .min(p[1] - (self.y0 + (cj - r) as f64 * self.cell))
                .min(self.y0 + (cj + r + 1) as f64 * self.cell - p[1]);
            let covers_grid = ci - r <= 0 && cj - r <= 0 && ci + r >= nx - 1 && cj + r >= ny - 1;
            if (best.len() == k && d2(&best[k - 1]) <= reach * reach) || covers_grid {
                break;
            }
            r += 1;
        }
    }
}

/// The bounding box (x0, y0, x1, y1) of `points` (inverted for none).
fn bounds(points: &[[f64; 2]]) -> (f64, f64, f64, f64) {
    points.iter().fold(
        (f64::MAX, f64::MAX, f64::MIN, f64::MIN),
        |(x0, y0, x1, y1), p| (x0.min(p[0]), y0.min(p[1]), x1.max(p[0]), y1.max(p[1])),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// Brute force: every point's distance to `q`, ascending (ties by index).
    fn brute(points: &[[f64; 3]], q: &[f64; 3]) -> Vec<(usize, f64)> {
        let mut d: Vec<(usize, f64)> = points
            .iter()
            .enumerate()
            .map(|(i, p)| {
                (
                    i,
                    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt(),
                )
            })
            .collect();
        d.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        d
    }

    #[test]
    fn nearest_and_within_agree_with_brute_force() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for n in [1usize, 7, 100, 2000] {
            // Points on a coarse grid, so many share coordinates and distances tie.
            let points: Vec<[f64; 3]> = (0..n)
                .map(|_| {
                    [
                        (rng.random_range(0..20) as f64) * 0.5,
                        (rng.random_range(0..20) as f64) * 0.5 + 1.0e6,
                        rng.random_range(-3.0..3.0),
                    ]
                })
                .collect();
            let tree = Tree::new(&points);
            assert_eq!(tree.len(), n);
            for _ in 0..50 {
                let q = [
                    rng.random_range(-1.0..11.0),
                    1.0e6 + rng.random_range(-1.0..11.0),
                    rng.random_range(-4.0..4.0),
                ];
                let all = brute(&points, &q);
                for k in [1, 2, 5, 16] {
                    let got = tree.nearest(&q, k);
                    assert_eq!(got.len(), k.min(n));
                    // The k-th distance and every distance agree; ties may order differently.
                    for (g, b) in got.iter().zip(&all) {
                        assert!((g.1 - b.1).abs() <= 1e-9, "n {n} k {k}: {g:?} vs {b:?}");
                    }
                }
                let r = rng.random_range(0.0..3.0);
                let mut got: Vec<usize> = tree.within(&q, r).into_iter().map(|(i, _)| i).collect();
                got.sort_unstable();
                let mut want: Vec<usize> = all
                    .iter()
                    .filter(|(_, d)| *d <= r)
                    .map(|(i, _)| *i)
                    .collect();
                want.sort_unstable();
                // A point within rounding of the radius may fall either way.
                let borderline = all.iter().filter(|(_, d)| (d - r).abs() < 1e-9).count();
                assert!(
                    got == want || got.len().abs_diff(want.len()) <= borderline,
                    "n {n} r {r}: {} vs {}",
                    got.len(),
                    want.len()
                );
            }
        }
        assert!(Tree::<3>::new(&[]).nearest(&[0.0; 3], 3).is_empty());
    }

    #[test]
    fn plane_grid_distances_are_the_trees_bit_for_bit() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut out = Vec::new();
        let mut found = Vec::new();
        for n in [1usize, 3, 17, 500, 8000] {
            // A scanned patch: a jittered lattice far from the origin, some points repeated
            // and a few strays well away from the rest.
            let mut points: Vec<[f64; 2]> = (0..n)
                .map(|i| {
                    [
                        1.0e4 + (i % 90) as f64 * 0.12 + rng.random_range(-0.02..0.02),
                        -3.0e3 + (i / 90) as f64 * 0.12 + rng.random_range(-0.02..0.02),
                    ]
                })
                .collect();
            if n > 20 {
                points[7] = points[3];
                points[n - 1] = [1.0e4 + 50.0, -3.0e3 - 40.0];
            }
            let grid = PlaneGrid::new(&points);
            let tree = Tree::new(&points);
            for t in 0..200 {
                // Data points, points between them and points outside the patch.
                let q = if t % 3 == 0 {
                    [
                        1.0e4 + rng.random_range(-5.0..15.0),
                        -3.0e3 + rng.random_range(-5.0..15.0),
                    ]
                } else {
                    points[rng.random_range(0..n)]
                };
                for k in [1, 2, 17] {
                    grid.nearest_distances(&q, k, &mut out);
                    let want: Vec<f64> = tree.nearest(&q, k).iter().map(|r| r.1).collect();
                    assert_eq!(out, want, "n {n} k {k} q {q:?}");
                    // Each index names a distinct point at its distance.
                    grid.nearest(&q, k, &mut found);
                    let mut seen = std::collections::BTreeSet::new();
                    for &(d, i) in &found {
                        let (dx, dy) = (q[0] - points[i][0], q[1] - points[i][1]);
                        assert_eq!(d, (dx * dx + dy * dy).sqrt(), "n {n} k {k} q {q:?}");
                        assert!(seen.insert(i), "index {i} twice");
                    }
                }
            }
        }
        PlaneGrid::new(&[]).nearest_distances(&[0.0, 0.0], 3, &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn plane_grid_any_within_agrees_with_brute_force() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let points: Vec<[f64; 2]> = (0..3000)
            .map(|_| [rng.random_range(-20.0..20.0), rng.random_range(-20.0..20.0)])
            .collect();
        for cell in [0.05, 0.12, 3.0] {
            let grid = PlaneGrid::with_cell(&points, cell);
            for _ in 0..300 {
                let p = [rng.random_range(-25.0..25.0), rng.random_range(-25.0..25.0)];
                let r = rng.random_range(0.0..1.0);
                let keep = |q: &[f64; 2]| q[0] > p[0];
                let want = points
                    .iter()
                    .any(|q| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) <= r * r && keep(q));
                assert_eq!(
                    grid.any_within(&p, r, keep),
                    want,
                    "cell {cell} p {p:?} r {r}"
                );
            }
        }
        assert!(!PlaneGrid::with_cell(&[], 1.0).any_within(&[0.0, 0.0], 5.0, |_| true));
    }
}
