//! How each solver's error falls as samples are added (the question of the marker-based thesis
//! in `paper-notes.md`, section 2): over seeded random orderings of the samples, a held-out
//! quarter validates, and each method is solved on the first n of the others for every n from 3;
//! the error is where the validation samples put the target against the solution (mm, deg).

use super::solve::{residual_of, solve_once, Method, Sample, Setup, MIN_SAMPLES};
use rand::seq::SliceRandom;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// How to run the study.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvergenceSettings {
    /// Random orderings of the samples. Default 50.
    pub orderings: usize,
    /// Fraction of the samples held out to validate (at least 2). Default 0.25.
    pub validation_fraction: f64,
    /// Seed of the orderings.
    pub seed: u64,
}

impl Default for ConvergenceSettings {
    fn default() -> Self {
        ConvergenceSettings {
            orderings: 50,
            validation_fraction: 0.25,
            seed: 0,
        }
    }
}

/// One method's errors at one number of samples, over the orderings.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvergencePoint {
    /// Samples the method was solved on.
    pub n: usize,
    /// Mean over the orderings of the validation samples' mean translation error (mm).
    pub mean_mm: f64,
    /// Its 95th percentile over the orderings (mm).
    pub p95_mm: f64,
    /// Mean over the orderings of their mean rotation error (deg).
    pub mean_deg: f64,
    /// Orderings whose solve succeeded.
    pub solved: usize,
}

/// One method's curve.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodConvergence {
    /// The method.
    pub method: Method,
    /// Samples held out to validate in each ordering.
    pub validation: usize,
    /// One point per n, from 3 up.
    pub points: Vec<ConvergencePoint>,
}

/// The samples held out to validate: `fraction` of `n`, at least 2, leaving 3 to solve on.
pub fn validation_count(n: usize, fraction: f64) -> Option<usize> {
    let v = ((fraction * n as f64).round() as usize).max(2);
    (n >= v + MIN_SAMPLES).then_some(v)
}

/// The curves of `methods` on `samples` for `setup`; `None` with fewer than 5 samples (3 to
/// solve on and 2 to validate).
pub fn convergence(
    samples: &[Sample],
    setup: Setup,
    methods: &[Method],
    settings: &ConvergenceSettings,
) -> Option<Vec<MethodConvergence>> {
    let v = validation_count(samples.len(), settings.validation_fraction)?;
    let train = samples.len() - v;
    let mut rng = ChaCha8Rng::seed_from_u64(settings.seed);
    let orders: Vec<Vec<usize>> = (0..settings.orderings.max(1))
        .map(|_| {
            let mut o: Vec<usize> = (0..samples.len()).collect();
            o.shuffle(&mut rng);
            o
        })
        .collect();
    let curves = methods
        .iter()
        .map(|&method| {
            let points = (MIN_SAMPLES..=train)
                .map(|n| {
                    let (mut mm, mut deg) = (Vec::new(), Vec::new());
                    for order in &orders {
                        let fit: Vec<&Sample> = order[..n].iter().map(|&i| &samples[i]).collect();
                        let Some((sensor, target)) = solve_once(&fit, setup, method) else {
                            continue;
                        };
                        let (t, r): (Vec<f64>, Vec<f64>) = order[train..]
                            .iter()
                            .map(|&i| residual_of(&samples[i], &sensor, &target, setup))
                            .unzip();
                        mm.push(t.iter().sum::<f64>() / t.len() as f64);
                        deg.push(r.iter().sum::<f64>() / r.len() as f64);
                    }
                    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
                    let mut sorted = mm.clone();
                    sorted.sort_by(f64::total_cmp);
                    let p95 = sorted
                        .get(((0.95 * sorted.len() as f64).ceil() as usize).saturating_sub(1))
                        .copied()
                        .unwrap_or(f64::NAN);
                    ConvergencePoint {
                        n,
                        mean_mm: mean(&mm),
                        p95_mm: p95,
                        mean_deg: mean(&deg),
                        solved: mm.len(),
                    }
                })
                .collect();
            MethodConvergence {
                method,
                validation: v,
                points,
            }
        })
        .collect();
    Some(curves)
}
