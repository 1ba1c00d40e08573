//! The leave-k-out study (Đalić et al. 2024, §1 of paper-notes): for every subset of k positions,
//! calibrate on the subset and validate on the others. A subset's error is the mean over the
//! held-out positions of P_r − (R P_s + t) (per axis, as the paper reports it) and that mean's
//! norm; per k the study reports their distribution and the fraction of subsets below each
//! threshold, answering "how many positions, and which, do I need for 0.1 mm?".
//!
//! Speed: positions are centred once on the global centroids and their outer products q pᵀ
//! precomputed, so a subset's cross-covariance costs O(k) 3 × 3 additions, then one 3 × 3 SVD;
//! the loop allocates nothing. Subsets are enumerated by rank (the combinatorial number system)
//! in fixed chunks processed in parallel and collected in order, so the result does not depend
//! on the thread count. When C(n, k) exceeds `max_subsets`, that many subsets are drawn
//! uniformly at random with seeds derived from the chunk, not the thread.

use super::checks::{check_geometry, check_values};
use super::correspondence::Correspondence;
use super::error::CalibError;
use super::models::{fit_model, ModelKind};
use crate::seed::{derive_path, Stream};
use nalgebra::{Matrix3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// What to study.
#[derive(Debug, Clone)]
pub struct StudySettings {
    /// Subset sizes (each at least 4 and at most n − 1).
    pub ks: Vec<usize>,
    /// Error norms (mm) whose reach is counted (finite, positive).
    pub thresholds_mm: Vec<f64>,
    /// Above this many subsets of one size, sample that many at random (at least 1).
    pub max_subsets: u64,
    /// σ per axis of the robot TCPs (mm), for the check that the pairs span space.
    pub robot_repeatability_mm: f64,
    /// Seed of the sampling.
    pub seed: u64,
    /// The model each subset is calibrated with. Default rigid.
    pub model: ModelKind,
}

impl Default for StudySettings {
    fn default() -> Self {
        StudySettings {
            ks: Vec::new(),
            thresholds_mm: vec![0.05, 0.1, 0.2, 0.5, 1.0],
            max_subsets: 2_000_000,
            robot_repeatability_mm: 0.02,
            seed: 0,
            model: ModelKind::Rigid,
        }
    }
}

/// Subset sizes, from their text form: "4..10", "4..=10" (both inclusive), "4,6,8" or "5".
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SubsetSizes(pub Vec<usize>);

impl std::str::FromStr for SubsetSizes {
    type Err = String;

    /// Parses the text form; an empty range is an error.
    fn from_str(text: &str) -> Result<SubsetSizes, String> {
        let bad = || format!("expected \"4..10\", \"4,6,8\" or \"5\", found '{text}'");
        let ks: Vec<usize> = if let Some((a, b)) = text.split_once("..") {
            let a: usize = a.trim().parse().map_err(|_| bad())?;
            let b: usize = b
                .trim()
                .trim_start_matches('=')
                .parse()
                .map_err(|_| bad())?;
            if b < a {
                return Err(format!(
                    "the range {text} is empty (it runs from {a} down to {b})"
                ));
            }
            (a..=b).collect()
        } else {
            text.split(',')
                .map(|v| v.trim().parse().map_err(|_| bad()))
                .collect::<Result<_, _>>()?
        };
        Ok(SubsetSizes(ks))
    }
}

/// The default subset sizes for `n` pairs: 4 to n − 3 (at least 4, at most n − 1), empty when
/// n < 5.
pub fn default_ks(n: usize) -> Vec<usize> {
    (4..=n.saturating_sub(3).max(4))
        .filter(|&k| k < n)
        .collect()
}

/// Statistics of one subset size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KStats {
    /// Subset size.
    pub k: usize,
    /// Subsets evaluated.
    pub subsets: u64,
    /// Whether they were sampled rather than all enumerated.
    pub sampled: bool,
    /// Mean over subsets of the signed mean error per axis (mm).
    pub mean_error_mm: [f64; 3],
    /// Mean over subsets of the absolute mean error per axis (mm).
    pub mean_abs_error_mm: [f64; 3],
    /// Mean of the error norms (mm).
    pub mean_norm_mm: f64,
    /// Smallest error norm (mm).
    pub min_norm_mm: f64,
    /// First quartile of the error norms (mm).
    pub p25_norm_mm: f64,
    /// Median error norm (mm).
    pub p50_norm_mm: f64,
    /// Third quartile of the error norms (mm).
    pub p75_norm_mm: f64,
    /// 95th percentile of the error norms (mm).
    pub p95_norm_mm: f64,
    /// Largest error norm (mm).
    pub max_norm_mm: f64,
    /// RMS of the error norms (mm).
    pub rms_norm_mm: f64,
    /// Fraction of subsets whose error norm is below each threshold.
    pub p_below: BTreeMap<String, f64>,
    /// The subset with the smallest error norm, and that norm.
    pub best_subset: (Vec<String>, f64),
    /// The subset with the largest error norm, and that norm.
    pub worst_subset: (Vec<String>, f64),
}

/// The study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Study {
    /// Positions.
    pub n: usize,
    /// The model each subset was calibrated with.
    #[serde(default = "rigid")]
    pub model: ModelKind,
    /// Per subset size.
    pub by_k: Vec<KStats>,
    /// For each threshold, the smallest k whose subsets reach it in at least 95 % of cases.
    pub recommended_k: BTreeMap<String, Option<usize>>,
    /// The best subset over all sizes.
    pub best_subset: (Vec<String>, f64),
    /// The worst subset over all sizes.
    pub worst_subset: (Vec<String>, f64),
}

fn rigid() -> ModelKind {
    ModelKind::Rigid
}

/// Why a study cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    /// A subset size is out of range.
    #[error("subset size {k} is outside 4..={max} for {n} positions (at least 4 to calibrate, at least 1 left to validate)")]
    BadK {
        /// The size.
        k: usize,
        /// Largest allowed.
        max: usize,
        /// Positions.
        n: usize,
    },
    /// No subset size to study.
    #[error("no subset size to study{}", if *.n < 5 { format!(": {} positions, at least 5 are needed (4 to calibrate, 1 to validate)", .n) } else { String::new() })]
    NoK {
        /// Positions.
        n: usize,
    },
    /// A subset size is too small for the model.
    #[error("subset size {k} is too small for the {model} model, which needs at least {needed} positions")]
    KTooSmallForModel {
        /// The size.
        k: usize,
        /// The model.
        model: &'static str,
        /// Its fewest positions.
        needed: usize,
    },
    /// A threshold is not a positive number.
    #[error("threshold {value} mm: expected a positive, finite number of mm")]
    BadThreshold {
        /// The value.
        value: f64,
    },
    /// No subsets may be evaluated.
    #[error("max_subsets is 0: at least one subset per size must be evaluated")]
    NoSubsets,
    /// The pairs cannot determine a transform.
    #[error(transparent)]
    Pairs(#[from] CalibError),
}

/// Binomial coefficient, saturating at u64::MAX.
pub fn binomial(n: usize, k: usize) -> u64 {
    if k > n {
        return 0;
    }
    let k = k.min(n - k);
    let mut c: u128 = 1;
    for i in 0..k {
        c = c * (n - i) as u128 / (i + 1) as u128;
        if c > u64::MAX as u128 {
            return u64::MAX;
        }
    }
    c as u64
}

/// Subsets the study of sizes `ks` out of `n` evaluates when nothing is sampled.
pub fn binomial_total(n: usize, ks: &[usize]) -> u64 {
    ks.iter()
        .map(|&k| binomial(n, k))
        .fold(0u64, u64::saturating_add)
}

/// The combination of rank `rank` (lexicographic) of k out of n, into `out`.
fn unrank(mut rank: u64, n: usize, k: usize, out: &mut [usize]) {
    let mut start = 0;
    for (slot, o) in out.iter_mut().enumerate().take(k) {
        let mut x = start;
        loop {
            let c = binomial(n - x - 1, k - slot - 1);
            if rank < c {
                break;
            }
            rank -= c;
            x += 1;
        }
        *o = x;
        start = x + 1;
    }
}

/// The next combination in lexicographic order; false after the last.
fn next_combination(c: &mut [usize], n: usize) -> bool {
    let k = c.len();
    let mut i = k;
    while i > 0 {
        i -= 1;
        if c[i] < n - k + i {
            c[i] += 1;
            for j in i + 1..k {
                c[j] = c[j - 1] + 1;
            }
            return true;
        }
    }
    false
}

/// Precomputed per-position terms, centred on the global centroids.
struct Prepared {
    p: Vec<Vector3<f64>>,
    q: Vec<Vector3<f64>>,
    qp: Vec<Matrix3<f64>>,
    /// The pairs and the model, for a model other than rigid.
    general: Option<(Vec<Correspondence>, ModelKind)>,
}

impl Prepared {
    fn new(pairs: &[Correspondence], model: ModelKind) -> Self {
        let n = pairs.len() as f64;
        let cs = pairs
            .iter()
            .fold(Vector3::zeros(), |a, x| a + x.scanner.coords)
            / n;
        let cr = pairs
            .iter()
            .fold(Vector3::zeros(), |a, x| a + x.robot.coords)
            / n;
        let p: Vec<Vector3<f64>> = pairs.iter().map(|x| x.scanner.coords - cs).collect();
        let q: Vec<Vector3<f64>> = pairs.iter().map(|x| x.robot.coords - cr).collect();
        let qp = p.iter().zip(&q).map(|(p, q)| q * p.transpose()).collect();
        // Without their names (empty strings clone without allocating): each subset clones
        // its pairs for the fit.
        let general = (model != ModelKind::Rigid).then(|| {
            let unnamed = pairs.iter().map(|p| Correspondence {
                name: String::new(),
                ..p.clone()
            });
            (unnamed.collect(), model)
        });
        Prepared { p, q, qp, general }
    }

    /// [`Prepared::subset_error`] with `model` fitted by [`fit_model`]: NaN when the subset
    /// cannot determine it.
    fn model_error(
        pairs: &[Correspondence],
        model: ModelKind,
        sel: &[usize],
        inside: &mut [bool],
    ) -> Vector3<f64> {
        let subset: Vec<Correspondence> = sel.iter().map(|&i| pairs[i].clone()).collect();
        let Ok(m) = fit_model(model, &subset) else {
            return Vector3::repeat(f64::NAN);
        };
        for &i in sel {
            inside[i] = true;
        }
        let held: Vec<Vector3<f64>> = pairs
            .iter()
            .zip(inside.iter())
            .filter(|(_, inside)| !**inside)
            .map(|(p, _)| p.robot - m.apply(&p.scanner))
            .collect();
        for &i in sel {
            inside[i] = false;
        }
        held.iter().sum::<Vector3<f64>>() / held.len() as f64
    }

    /// Mean held-out error vector of the subset `sel` (sorted indices), with `inside` a scratch
    /// mask of length n.
    fn subset_error(&self, sel: &[usize], inside: &mut [bool]) -> Vector3<f64> {
        if let Some((pairs, model)) = &self.general {
            return Self::model_error(pairs, *model, sel, inside);
        }
        let k = sel.len() as f64;
        let (mut sp, mut sq, mut h) = (Vector3::zeros(), Vector3::zeros(), Matrix3::zeros());
        for &i in sel {
            sp += self.p[i];
            sq += self.q[i];
            h += self.qp[i];
            inside[i] = true;
        }
        let (mp, mq) = (sp / k, sq / k);
        let cov = h - mq * sp.transpose();
        // Bounded iterations: the inputs are range-checked, so this converges long before.
        let Some(svd) = nalgebra::SVD::try_new(cov, true, true, f64::EPSILON, 1000) else {
            return Vector3::repeat(f64::NAN);
        };
        let (u, v_t) = (svd.u.expect("computed"), svd.v_t.expect("computed"));
        let mut r = u * v_t;
        if r.determinant() < 0.0 {
            // Reflection guard: flip the direction of the smallest singular value.
            let (imin, _) = svd.singular_values.argmin();
            let mut s = Matrix3::identity();
            s[(imin, imin)] = -1.0;
            r = u * s * v_t;
        }
        let t = mq - r * mp;
        let mut sum = Vector3::zeros();
        let mut held = 0.0;
        for ((p, q), _) in self
            .p
            .iter()
            .zip(&self.q)
            .zip(inside.iter())
            .filter(|(_, inside)| !**inside)
        {
            sum += q - (r * p + t);
            held += 1.0;
        }
        for &i in sel {
            inside[i] = false;
        }
        sum / held
    }
}

/// Subsets per parallel chunk.
const CHUNK: u64 = 4096;

/// A subset with its rank (or draw number) and error norm.
#[derive(Clone)]
struct Extreme {
    norm: f64,
    index: u64,
    subset: Vec<usize>,
}

impl Extreme {
    /// True when `self` is smaller than `other`, ties going to the earlier subset.
    fn before(&self, other: &Extreme) -> bool {
        self.norm
            .total_cmp(&other.norm)
            .then(self.index.cmp(&other.index))
            .is_lt()
    }

    /// True when `self` is larger than `other`, ties going to the earlier subset.
    fn after(&self, other: &Extreme) -> bool {
        self.norm
            .total_cmp(&other.norm)
            .then(other.index.cmp(&self.index))
            .is_gt()
    }
}

/// One chunk's subsets: their error norms in rank order, the sums of their error vectors and of
/// their absolute values, and its best and worst subsets.
struct Chunk {
    norms: Vec<f64>,
    sum: Vector3<f64>,
    sum_abs: Vector3<f64>,
    best: Extreme,
    worst: Extreme,
}

/// Per subset size: every subset's error norm (in rank order), the mean of the error vectors
/// and of their absolute values, the best and worst subsets, and whether they were sampled.
struct Evaluated {
    norms: Vec<f64>,
    mean: Vector3<f64>,
    mean_abs: Vector3<f64>,
    best: Extreme,
    worst: Extreme,
    sampled: bool,
}

/// Subsets evaluated for size `k` of `n` with at most `max_subsets` (sampled above it).
pub fn subsets_evaluated(n: usize, k: usize, max_subsets: u64) -> u64 {
    binomial(n, k).min(max_subsets)
}

/// Seconds per subset of 20 positions on a 2-core machine (README: about 3 M subsets per
/// second); more positions cost proportionally more.
const SECONDS_PER_SUBSET_AT_20: f64 = 0.35e-6;

/// What a study would cost, estimated before running it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StudyCost {
    /// Subsets it would evaluate.
    pub subsets: u64,
    /// Seconds on a 2-core machine.
    pub seconds: f64,
    /// Bytes of memory at the peak (each subset of one size keeps its 8-byte error norm until
    /// that size's statistics are taken).
    pub bytes: f64,
}

/// What finishes in about a minute on a 2-core machine (s).
pub const BUDGET_S: f64 = 60.0;
/// What fits in the memory of a small machine (bytes).
pub const BUDGET_BYTES: f64 = 4e9;

impl StudyCost {
    /// Why the study is too large to run unasked ([`BUDGET_S`], [`BUDGET_BYTES`]), if it is.
    pub fn over_budget(&self) -> Option<String> {
        (self.seconds > BUDGET_S || self.bytes > BUDGET_BYTES).then(|| {
            format!(
                "the study would evaluate {} subsets (about {:.0} s and {:.1} GB on 2 cores), more than the {BUDGET_S:.0} s / {:.0} GB budget",
                self.subsets,
                self.seconds,
                self.bytes / 1e9,
                BUDGET_BYTES / 1e9
            )
        })
    }
}

/// How much longer a subset takes to fit with `model` than with the rigid fit's closed form
/// (measured on the real session's 27 pairs, k = 6 and 12).
fn model_cost_factor(model: ModelKind) -> f64 {
    match model {
        ModelKind::Rigid => 1.0,
        ModelKind::Similarity => 10.0,
        ModelKind::Affine => 4.0,
        ModelKind::Poly2 => 100.0,
        ModelKind::Bspline => 35_000.0,
    }
}

/// The estimated cost of a study of `n` pairs over the subset sizes `ks`, sampling at most
/// `max_subsets` per size, each subset calibrated with `model`.
pub fn estimate_cost(n: usize, ks: &[usize], max_subsets: u64, model: ModelKind) -> StudyCost {
    let counts: Vec<u64> = ks
        .iter()
        .map(|&k| subsets_evaluated(n, k, max_subsets))
        .collect();
    let subsets = counts.iter().fold(0u64, |a, &c| a.saturating_add(c));
    StudyCost {
        subsets,
        seconds: subsets as f64
            * SECONDS_PER_SUBSET_AT_20
            * (n as f64 / 20.0).max(1.0)
            * model_cost_factor(model),
        bytes: counts.iter().copied().max().unwrap_or(0) as f64 * 8.0,
    }
}

fn evaluate_k(
    prep: &Prepared,
    n: usize,
    k: usize,
    max_subsets: u64,
    seed: u64,
    on_chunk: &(dyn Fn() + Sync),
) -> Evaluated {
    let total = binomial(n, k);
    let sampled = total > max_subsets;
    let count = total.min(max_subsets);
    let chunks = count.div_ceil(CHUNK);
    let results: Vec<Chunk> = (0..chunks)
        .into_par_iter()
        .map(|c| {
            let (from, to) = (c * CHUNK, ((c + 1) * CHUNK).min(count));
            let mut inside = vec![false; n];
            let mut comb = vec![0usize; k];
            let mut chosen: Vec<usize> = Vec::with_capacity(k);
            let mut out = Chunk {
                norms: Vec::with_capacity((to - from) as usize),
                sum: Vector3::zeros(),
                sum_abs: Vector3::zeros(),
                best: Extreme {
                    norm: f64::INFINITY,
                    index: u64::MAX,
                    subset: Vec::new(),
                },
                worst: Extreme {
                    norm: f64::NEG_INFINITY,
                    index: u64::MAX,
                    subset: Vec::new(),
                },
            };
            let mut rng =
                ChaCha8Rng::seed_from_u64(derive_path(seed, &[Stream::Study as u64, k as u64, c]));
            if !sampled {
                unrank(from, n, k, &mut comb);
            }
            for index in from..to {
                if sampled {
                    // A uniform k-subset (Floyd's algorithm), sorted.
                    chosen.clear();
                    for j in n - k..n {
                        let t = rng.random_range(0..=j);
                        chosen.push(if chosen.contains(&t) { j } else { t });
                    }
                    chosen.sort_unstable();
                    comb.copy_from_slice(&chosen);
                }
                let e = prep.subset_error(&comb, &mut inside);
                let norm = e.norm();
                if norm < out.best.norm {
                    out.best = Extreme {
                        norm,
                        index,
                        subset: comb.clone(),
                    };
                }
                if norm > out.worst.norm {
                    out.worst = Extreme {
                        norm,
                        index,
                        subset: comb.clone(),
                    };
                }
                out.sum += e;
                out.sum_abs += e.abs();
                out.norms.push(norm);
                if !sampled && index + 1 < to {
                    next_combination(&mut comb, n);
                }
            }
            on_chunk();
            out
        })
        .collect();
    let mut norms = Vec::with_capacity(count as usize);
    let (mut sum, mut sum_abs) = (Vector3::zeros(), Vector3::zeros());
    let mut best: Option<Extreme> = None;
    let mut worst: Option<Extreme> = None;
    // Reduced in chunk order, so the sums do not depend on the thread count.
    for r in results {
        norms.extend(r.norms);
        sum += r.sum;
        sum_abs += r.sum_abs;
        if best.as_ref().is_none_or(|x| r.best.before(x)) {
            best = Some(r.best);
        }
        if worst.as_ref().is_none_or(|x| r.worst.after(x)) {
            worst = Some(r.worst);
        }
    }
    let m = count as f64;
    Evaluated {
        norms,
        mean: sum / m,
        mean_abs: sum_abs / m,
        best: best.expect("at least one subset"),
        worst: worst.expect("at least one subset"),
        sampled,
    }
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    let pos = q * (sorted.len() - 1) as f64;
    let (lo, hi) = (pos.floor() as usize, pos.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (pos - lo as f64)
}

/// The key of threshold `t` (mm) in `p_below` and `recommended_k`: its shortest decimal.
pub fn threshold_key(t: f64) -> String {
    format!("{t}")
}

/// Checks the settings and the pairs before a study.
fn check(pairs: &[Correspondence], settings: &StudySettings) -> Result<(), StudyError> {
    let n = pairs.len();
    if settings.ks.is_empty() {
        return Err(StudyError::NoK { n });
    }
    for &k in &settings.ks {
        if k < 4 || k + 1 > n {
            return Err(StudyError::BadK {
                k,
                max: n.saturating_sub(1),
                n,
            });
        }
    }
    let needed = settings.model.min_positions();
    if let Some(&k) = settings.ks.iter().find(|&&k| k < needed) {
        return Err(StudyError::KTooSmallForModel {
            k,
            model: settings.model.name(),
            needed,
        });
    }
    if let Some(&value) = settings
        .thresholds_mm
        .iter()
        .find(|t| !(t.is_finite() && **t > 0.0))
    {
        return Err(StudyError::BadThreshold { value });
    }
    if settings.max_subsets == 0 {
        return Err(StudyError::NoSubsets);
    }
    check_values(pairs)?;
    check_geometry(pairs, settings.robot_repeatability_mm)?;
    Ok(())
}

/// Runs the study over `pairs`.
pub fn run_study(pairs: &[Correspondence], settings: &StudySettings) -> Result<Study, StudyError> {
    run_study_with_progress(pairs, settings, &|_, _| {})
}

/// [`run_study`], calling `progress(done, total)` as chunks of subsets finish.
pub fn run_study_with_progress(
    pairs: &[Correspondence],
    settings: &StudySettings,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Study, StudyError> {
    check(pairs, settings)?;
    let n = pairs.len();
    let prep = Prepared::new(pairs, settings.model);
    let names = |c: &[usize]| -> Vec<String> { c.iter().map(|&i| pairs[i].name.clone()).collect() };
    let total_chunks: usize = settings
        .ks
        .iter()
        .map(|&k| subsets_evaluated(n, k, settings.max_subsets).div_ceil(CHUNK) as usize)
        .sum();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let on_chunk = || {
        progress(
            done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1,
            total_chunks,
        )
    };
    let mut by_k = Vec::new();
    for &k in &settings.ks {
        let ev = evaluate_k(&prep, n, k, settings.max_subsets, settings.seed, &on_chunk);
        let mut norms = ev.norms;
        let m = norms.len() as f64;
        let mean_norm = norms.iter().sum::<f64>() / m;
        let rms = (norms.iter().map(|v| v * v).sum::<f64>() / m).sqrt();
        norms.sort_by(f64::total_cmp);
        let p_below = settings
            .thresholds_mm
            .iter()
            .map(|&t| {
                (
                    threshold_key(t),
                    norms.partition_point(|&v| v < t) as f64 / m,
                )
            })
            .collect();
        by_k.push(KStats {
            k,
            subsets: norms.len() as u64,
            sampled: ev.sampled,
            mean_error_mm: [ev.mean.x, ev.mean.y, ev.mean.z],
            mean_abs_error_mm: [ev.mean_abs.x, ev.mean_abs.y, ev.mean_abs.z],
            mean_norm_mm: mean_norm,
            min_norm_mm: norms[0],
            p25_norm_mm: percentile(&norms, 0.25),
            p50_norm_mm: percentile(&norms, 0.5),
            p75_norm_mm: percentile(&norms, 0.75),
            p95_norm_mm: percentile(&norms, 0.95),
            max_norm_mm: norms[norms.len() - 1],
            rms_norm_mm: rms,
            p_below,
            best_subset: (names(&ev.best.subset), ev.best.norm),
            worst_subset: (names(&ev.worst.subset), ev.worst.norm),
        });
    }
    let recommended_k = settings
        .thresholds_mm
        .iter()
        .map(|&t| {
            (
                threshold_key(t),
                by_k.iter()
                    .find(|s| s.p_below[&threshold_key(t)] >= 0.95)
                    .map(|s| s.k),
            )
        })
        .collect();
    let best = by_k
        .iter()
        .min_by(|a, b| a.best_subset.1.total_cmp(&b.best_subset.1))
        .map(|s| s.best_subset.clone())
        .expect("at least one k");
    let worst = by_k
        .iter()
        .max_by(|a, b| a.worst_subset.1.total_cmp(&b.worst_subset.1))
        .map(|s| s.worst_subset.clone())
        .expect("at least one k");
    Ok(Study {
        model: settings.model,
        n,
        by_k,
        recommended_k,
        best_subset: best,
        worst_subset: worst,
    })
}
