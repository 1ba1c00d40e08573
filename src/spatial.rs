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
}
