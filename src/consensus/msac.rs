//! MSAC (Torr & Zisserman, 2000, "MLESAC: a new robust estimator with application to estimating
//! image geometry"): RANSAC with the truncated quadratic loss ρ(e) = min(e², T²) (mm²) in place of
//! the inlier count, so among hypotheses with equal support the tighter one wins.
//!
//! Stopping rule: after each better hypothesis the number of iterations is lowered to
//! log(1 − confidence) / log(1 − wˢ) with w the inlier ratio and s the sample size (bounded by
//! `min_iterations` and `max_iterations`). Degenerate samples (the model's `from_sample`
//! returns `None`) are drawn again and count towards a separate limit. With `score_sample`, each
//! hypothesis is scored on a fixed random subset of the data, and only the best one on all of it.
//! The winner is refined by least squares on its consensus set (twice: refit, re-select).

use super::Model;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::borrow::Cow;
use std::marker::PhantomData;

/// Points scored between checks of a hypothesis's cost against the best one's.
const BOUND_CHECK_CHUNK: usize = 256;

/// The MSAC estimator for model `M`.
#[derive(Debug, Clone)]
pub struct Msac<M: Model> {
    /// Inlier threshold T (mm).
    pub threshold_mm: f64,
    /// Probability that at least one all-inlier sample is drawn (0..1).
    pub confidence: f64,
    /// Fewest hypotheses tried.
    pub min_iterations: usize,
    /// Most hypotheses tried.
    pub max_iterations: usize,
    /// Score hypotheses on a random subset of this many points (None: all).
    pub score_sample: Option<usize>,
    /// Seed of the sampling.
    pub seed: u64,
    _model: PhantomData<M>,
}

/// The result of a consensus fit.
#[derive(Debug, Clone)]
pub struct Consensus<M> {
    /// The refined model.
    pub model: M,
    /// Indices of the points within the threshold of it.
    pub inliers: Vec<usize>,
    /// Hypotheses tried.
    pub iterations: usize,
    /// Degenerate samples rejected.
    pub degenerate: usize,
}

impl<M: Model> Msac<M> {
    /// An estimator with threshold `threshold_mm`, confidence 0.999, 50 to 2000 iterations,
    /// scoring on all points, seed 0.
    pub fn new(threshold_mm: f64) -> Self {
        Msac {
            threshold_mm,
            confidence: 0.999,
            min_iterations: 50,
            max_iterations: 2000,
            score_sample: None,
            seed: 0,
            _model: PhantomData,
        }
    }

    /// Sets the seed.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Scores hypotheses on a subset of `n` points.
    pub fn score_sample(mut self, n: usize) -> Self {
        self.score_sample = Some(n);
        self
    }

    /// Sets the iteration bounds.
    pub fn iterations(mut self, min: usize, max: usize) -> Self {
        self.min_iterations = min;
        self.max_iterations = max.max(min);
        self
    }

    /// Fits `M` to `points`; `accept` can veto hypotheses (e.g. a radius outside a range).
    /// `None` when fewer points than a sample, or no acceptable hypothesis was found.
    pub fn fit(&self, points: &[M::Point], accept: impl Fn(&M) -> bool) -> Option<Consensus<M>> {
        let s = M::SAMPLE_SIZE;
        if points.len() < s {
            return None;
        }
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        let t2 = self.threshold_mm * self.threshold_mm;
        // The points hypotheses are scored on: all of them, or a random subset copied together
        // so that each hypothesis reads it in order (gathering it anew each time cost most).
        let scoring: Cow<'_, [M::Point]> = match self.score_sample {
            Some(n) if n < points.len() => Cow::Owned(
                (0..n)
                    .map(|_| points[rng.random_range(0..points.len())].clone())
                    .collect(),
            ),
            _ => Cow::Borrowed(points),
        };
        // The truncated cost and support of `m`; `None` once the cost reaches `bound` (checked
        // after each chunk: the terms are never negative, so it can no longer beat the best).
        let cost_of = |m: &M, bound: f64| -> Option<(f64, usize)> {
            let (mut c, mut k) = (0.0, 0);
            for chunk in scoring.chunks(BOUND_CHECK_CHUNK) {
                for p in chunk {
                    let e = m.distance(p);
                    let e2 = e * e;
                    if e2 < t2 {
                        c += e2;
                        k += 1;
                    } else {
                        c += t2;
                    }
                }
                if c >= bound {
                    return None;
                }
            }
            Some((c, k))
        };
        let mut best: Option<(M, f64, usize)> = None;
        let mut needed = self.max_iterations;
        let (mut iterations, mut degenerate) = (0, 0);
        let mut sample = Vec::with_capacity(s);
        let mut refs: Vec<&M::Point> = Vec::with_capacity(s);
        while iterations < needed.max(self.min_iterations).min(self.max_iterations) {
            if degenerate > 10 * self.max_iterations {
                break;
            }
            sample.clear();
            while sample.len() < s {
                let i = rng.random_range(0..points.len());
                if !sample.contains(&i) {
                    sample.push(i);
                }
            }
            refs.clear();
            refs.extend(sample.iter().map(|&i| &points[i]));
            let Some(m) = M::from_sample(&refs).filter(|m| accept(m)) else {
                degenerate += 1;
                continue;
            };
            iterations += 1;
            let bound = best.as_ref().map_or(f64::INFINITY, |b| b.1);
            if let Some((cost, support)) = cost_of(&m, bound) {
                let w = support as f64 / scoring.len() as f64;
                let p_good = w.powi(s as i32);
                needed = if p_good >= 1.0 - 1e-12 {
                    self.min_iterations
                } else if p_good <= 0.0 {
                    self.max_iterations
                } else {
                    ((1.0 - self.confidence).ln() / (1.0 - p_good).ln())
                        .ceil()
                        .min(self.max_iterations as f64) as usize
                };
                best = Some((m, cost, support));
            }
        }
        let (mut model, _, _) = best?;
        // The consensus sets are gathered into buffers sized once for all the points, and the
        // refinement's references into one more: growing them by doubling copied and touched
        // twice the memory a set needs (a quarter of what a 300 k-point scan allocated).
        let select = |m: &M, into: &mut Vec<usize>| {
            into.clear();
            into.extend((0..points.len()).filter(|&i| m.distance(&points[i]) < self.threshold_mm));
        };
        let mut inliers = Vec::with_capacity(points.len());
        let mut again = Vec::with_capacity(points.len());
        select(&model, &mut inliers);
        for _ in 0..2 {
            refs.clear();
            refs.extend(inliers.iter().map(|&i| &points[i]));
            match M::refine(&refs).filter(|m| accept(m)) {
                Some(refined) => {
                    select(&refined, &mut again);
                    if again.len() < M::SAMPLE_SIZE {
                        break;
                    }
                    model = refined;
                    std::mem::swap(&mut inliers, &mut again);
                }
                None => break,
            }
        }
        inliers.shrink_to_fit();
        Some(Consensus {
            model,
            inliers,
            iterations,
            degenerate,
        })
    }
}
