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
pub(crate) fn std_dev(v: &[Vector3<f64>]) -> Vector3<f64> {
    let n = v.len() as f64;
    let m = v.iter().fold(Vector3::zeros(), |a, x| a + x) / n;
    let var = v
        .iter()
        .fold(Vector3::zeros(), |a, x| a + (x - m).component_mul(&(x - m)))
        / (n - 1.0);
    var.map(f64::sqrt)
}

/// How each resample is refitted, as the calibration was.
#[derive(Debug, Clone, Copy)]
pub enum Refit<'a> {
    /// The points, with `weights` (or none) and optionally a scale.
    Points {
        /// Per-position weights.
        weights: Option<&'a [f64]>,
        /// Estimate a scale.
        with_scale: bool,
    },
    /// The points and the directions together ([`crate::geometry::fit_rigid_with_directions`]).
    WithDirections {
        /// Per-position point weights (mm⁻²).
        point_weights: &'a [f64],
        /// Per position: face normal in `S`, robot z axis in `B`.
        normals: &'a [[Vector3<f64>; 2]],
        /// The directions' weight (rad⁻²).
        dir_weight: f64,
    },
}

/// Bootstrap standard errors of `base`, fitted to `scanner` → `robot` (the positions used) as
/// `refit` says; `resamples` draws of whole positions, seeded by `seed`.
pub fn bootstrap(
    scanner: &[Point3<f64>],
    robot: &[Point3<f64>],
    refit: &Refit,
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
    let mut picks = Vec::with_capacity(n);
    for _ in 0..resamples {
        picks.clear();
        picks.extend((0..n).map(|_| rng.random_range(0..n)));
        let s_pick: Vec<Point3<f64>> = picks.iter().map(|&i| scanner[i]).collect();
        let r_pick: Vec<Point3<f64>> = picks.iter().map(|&i| robot[i]).collect();
        let fitted = match refit {
            Refit::Points {
                weights,
                with_scale,
            } => {
                let w: Option<Vec<f64>> = weights.map(|w| picks.iter().map(|&i| w[i]).collect());
                fit_similarity(&s_pick, &r_pick, w.as_deref(), *with_scale)
            }
            Refit::WithDirections {
                point_weights,
                normals,
                dir_weight,
            } => {
                let w: Vec<f64> = picks.iter().map(|&i| point_weights[i]).collect();
                let a: Vec<Vector3<f64>> = picks.iter().map(|&i| normals[i][0]).collect();
                let b: Vec<Vector3<f64>> = picks.iter().map(|&i| normals[i][1]).collect();
                let v = vec![*dir_weight; n];
                crate::geometry::fit_rigid_with_directions(&s_pick, &r_pick, &w, &a, &b, &v)
            }
        };
        // A resample that repeats too few distinct positions is degenerate: skip it.
        let Ok(fit) = fitted else {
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
        let points = Refit::Points {
            weights: None,
            with_scale: false,
        };
        let u = bootstrap(
            &s,
            &s,
            &points,
            &fit_similarity(&s, &s, None, false).unwrap(),
            100,
            1,
        );
        assert!(u.rotation_deg.is_none() && u.note.unwrap().contains("at least 6"));
    }
}
