//! Standard errors of a calibration by a seeded bootstrap over the positions used: resample the
//! pairs with replacement, refit, and take the spread of the translation, of the rotation (as a
//! small rotation vector about the base axes) and of where a point at the positions' centre
//! lands. With fewer than [`MIN_PAIRS`] positions a resample repeats too few distinct ones for
//! its spread to mean anything, so nothing is estimated and the result says why.

use crate::geometry::rotation::rotation_vector;
use crate::geometry::{fit_similarity, Similarity};
use nalgebra::{Point3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Fewest positions the bootstrap estimates standard errors from.
pub const MIN_PAIRS: usize = 6;

/// Standard errors of a calibration, per axis of the base frame `B`; `None` where they cannot be
/// estimated (`note` says why).
#[derive(Debug, Clone, PartialEq)]
pub struct Uncertainty {
    /// Of the translation (mm).
    pub translation_mm: Option<Vector3<f64>>,
    /// Of the rotation: small-angle rotation vector about the base axes (deg).
    pub rotation_deg: Option<Vector3<f64>>,
    /// Of the image of `point_scanner` (mm).
    pub point_mm: Option<Vector3<f64>>,
    /// The centre of the positions used, in the scanner frame (mm).
    pub point_scanner: Point3<f64>,
    /// Resamples that gave a fit.
    pub resamples: usize,
    /// Why something could not be estimated.
    pub note: Option<String>,
}

/// Sample standard deviation per component (at least two values).
fn std_dev(v: &[Vector3<f64>]) -> Vector3<f64> {
    let n = v.len() as f64;
    let m = v.iter().fold(Vector3::zeros(), |a, x| a + x) / n;
    let var = v
        .iter()
        .fold(Vector3::zeros(), |a, x| a + (x - m).component_mul(&(x - m)))
        / (n - 1.0);
    var.map(f64::sqrt)
}

/// Bootstrap standard errors of `base`, fitted to `scanner` → `robot` (the positions used) with
/// `weights` (or none) and optionally a scale; `resamples` draws seeded by `seed`.
pub fn bootstrap(
    scanner: &[Point3<f64>],
    robot: &[Point3<f64>],
    weights: Option<&[f64]>,
    with_scale: bool,
    base: &Similarity,
    resamples: usize,
    seed: u64,
) -> Uncertainty {
    let n = scanner.len();
    let centre =
        Point3::from(scanner.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n as f64);
    let none = |note: String| Uncertainty {
        translation_mm: None,
        rotation_deg: None,
        point_mm: None,
        point_scanner: centre,
        resamples: 0,
        note: Some(note),
    };
    if n < MIN_PAIRS {
        return none(format!(
            "not estimated: {n} positions used, the bootstrap needs at least {MIN_PAIRS}"
        ));
    }
    if resamples < 2 {
        return none("not estimated: no bootstrap resamples were asked for".into());
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut t, mut r, mut p) = (Vec::new(), Vec::new(), Vec::new());
    let base_point = base.apply(&centre);
    let (mut s_pick, mut r_pick, mut w_pick) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..resamples {
        s_pick.clear();
        r_pick.clear();
        w_pick.clear();
        for _ in 0..n {
            let i = rng.random_range(0..n);
            s_pick.push(scanner[i]);
            r_pick.push(robot[i]);
            w_pick.push(weights.map_or(1.0, |w| w[i]));
        }
        // A resample that repeats too few distinct positions is degenerate: skip it.
        let Ok(fit) = fit_similarity(
            &s_pick,
            &r_pick,
            weights.is_some().then_some(w_pick.as_slice()),
            with_scale,
        ) else {
            continue;
        };
        t.push(fit.translation);
        // Through the unit quaternion: no arccos of a trace that rounding pushes past 1 (the
        // NaN the rotation's standard error once was).
        r.push(Vector3::from(rotation_vector(
            (fit.rotation * base.rotation.inverse()).matrix(),
        )));
        p.push(fit.apply(&centre) - base_point);
    }
    if t.len() < 2 {
        return none(format!(
            "not estimated: only {} of {resamples} resamples could be fitted",
            t.len()
        ));
    }
    Uncertainty {
        translation_mm: Some(std_dev(&t)),
        rotation_deg: Some(std_dev(&r).map(f64::to_degrees)),
        point_mm: Some(std_dev(&p)),
        point_scanner: centre,
        resamples: t.len(),
        note: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn too_few_positions_say_so_instead_of_nan() {
        let s: Vec<Point3<f64>> = (0..4)
            .map(|i| Point3::new(i as f64, (i * i) as f64, (i * i * i) as f64))
            .collect();
        let u = bootstrap(
            &s,
            &s,
            None,
            false,
            &fit_similarity(&s, &s, None, false).unwrap(),
            100,
            1,
        );
        assert!(u.rotation_deg.is_none() && u.note.unwrap().contains("at least 6"));
    }
}
