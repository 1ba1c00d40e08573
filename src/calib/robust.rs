//! Robust exclusion: leave out, one at a time and worst first, a position whose residual is far
//! beyond what the robot's repeatability explains, refitting after each. Bounded so that it
//! cannot turn a set no rigid transform fits into a small set that fits by chance: at most a
//! stated fraction of the positions may go, and what remains must still span space.

use super::checks::{degeneracy, diagnose};
use super::correspondence::Correspondence;
use super::error::CalibError;
use crate::geometry::{fit_similarity, Similarity};

/// Why robust exclusion left a position out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exclusion {
    /// Its residual in the fit it was left out of (mm).
    pub residual_mm: f64,
    /// Its residual in the fit without it (mm).
    pub left_out_residual_mm: f64,
    /// The exclusion threshold (mm).
    pub limit_mm: f64,
}

/// What the exclusion needs to know.
pub(crate) struct Bounds {
    /// Residual norm beyond which a position is an outlier (mm).
    pub limit_mm: f64,
    /// Most positions that may be left out.
    pub max_excluded: usize,
    /// Fewest positions a fit needs.
    pub min_pairs: usize,
    /// Noise σ per axis for the degeneracy check (mm).
    pub sigma_mm: f64,
}

/// A fit of the pairs at the given indices.
pub(crate) type SubsetFit<'a> =
    dyn Fn(&[Correspondence], &[usize]) -> Result<Similarity, CalibError> + 'a;

/// Fits `pairs` (with per-pair `weights`, or none) and leaves out outliers within `bounds`.
/// Returns the final fit and, per pair, its exclusion if it was left out.
pub(crate) fn fit_robustly(
    pairs: &[Correspondence],
    fit: &SubsetFit,
    bounds: &Bounds,
) -> Result<(Similarity, Vec<Option<Exclusion>>), CalibError> {
    let mut used: Vec<usize> = (0..pairs.len()).collect();
    let mut excluded: Vec<Option<Exclusion>> = vec![None; pairs.len()];
    let mut transform = fit(pairs, &used)?;
    let residual = |t: &Similarity, i: usize| (pairs[i].robot - t.apply(&pairs[i].scanner)).norm();
    while let Some((k, worst_mm)) = used
        .iter()
        .enumerate()
        .map(|(k, &i)| (k, residual(&transform, i)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
    {
        if worst_mm <= bounds.limit_mm {
            break;
        }
        let i = used[k];
        let mut trial = used.clone();
        trial.remove(k);
        let count = pairs.len() - used.len();
        let trial_pts: Vec<_> = trial.iter().map(|&j| pairs[j].scanner).collect();
        let blocked = if count >= bounds.max_excluded {
            None
        } else if trial.len() < bounds.min_pairs {
            Some(format!(
                "leaving '{}' out would leave {} positions, fewer than the {} needed",
                pairs[i].name,
                trial.len(),
                bounds.min_pairs
            ))
        } else if degeneracy(&trial_pts, bounds.sigma_mm).is_some() {
            Some(format!(
                "leaving '{}' out would leave collinear positions",
                pairs[i].name
            ))
        } else {
            let t2 = fit(pairs, &trial)?;
            excluded[i] = Some(Exclusion {
                residual_mm: worst_mm,
                left_out_residual_mm: residual(&t2, i),
                limit_mm: bounds.limit_mm,
            });
            used = trial;
            transform = t2;
            continue;
        };
        let kept: Vec<Correspondence> = used.iter().map(|&j| pairs[j].clone()).collect();
        let sum_sq: f64 = used.iter().map(|&j| residual(&transform, j).powi(2)).sum();
        let rmse_mm = (sum_sq / used.len() as f64).sqrt();
        // The residuals' own σ per axis (degrees of freedom of a rigid fit taken out): what the
        // robot's accuracy over these positions appears to be.
        let dof = (3 * used.len()).saturating_sub(6).max(1);
        let suggest_mm = round_up_cents((sum_sq / dof as f64).sqrt());
        return Err(CalibError::TooManyExcluded {
            pairs: pairs.len(),
            limit: bounds.max_excluded,
            worst: pairs[i].name.clone(),
            worst_mm,
            threshold_mm: bounds.limit_mm,
            rmse_mm,
            hint: blocked.or_else(|| diagnose(&kept, bounds.sigma_mm)),
            suggest_mm,
        });
    }
    Ok((transform, excluded))
}

/// `mm` rounded up to the next 0.01 mm (a setting a person would type).
pub(crate) fn round_up_cents(mm: f64) -> f64 {
    (mm * 100.0).ceil() / 100.0
}

/// The fit of the pairs at `idx` (Umeyama), weighted when `weights` is given.
pub(crate) fn fit_subset(
    pairs: &[Correspondence],
    idx: &[usize],
    weights: Option<&[f64]>,
    with_scale: bool,
) -> Result<Similarity, CalibError> {
    let s: Vec<_> = idx.iter().map(|&i| pairs[i].scanner).collect();
    let r: Vec<_> = idx.iter().map(|&i| pairs[i].robot).collect();
    let w: Option<Vec<f64>> = weights.map(|w| idx.iter().map(|&i| w[i]).collect());
    Ok(fit_similarity(&s, &r, w.as_deref(), with_scale)?)
}
