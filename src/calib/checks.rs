//! Checks on a set of correspondences before and after a fit: every number finite and within
//! range, both point sets spanning space, their sizes agreeing (a rigid transform keeps
//! distances, so a 1000 × or 25.4 × ratio is a unit mix-up), and, when a fit is poor, what the
//! data suggest went wrong (a mirrored axis, coplanar robot positions, sets of different size).

use super::correspondence::{spread_mm, Correspondence, PointSet, MAX_COORDINATE_MM};
use super::error::{CalibError, Degeneracy};
use crate::geometry::fit_similarity;
use nalgebra::Point3;

/// A point set determines a rotation only if it extends at least this many noise σ across its
/// line: below it the rotation about the line is uncertain by more than 1/20 rad (3°).
const MIN_SPREAD_SIGMAS: f64 = 20.0;

/// Unit factors a ratio of spreads is compared with, and what each suggests.
const UNIT_RATIOS: [(f64, &str); 6] = [
    (1000.0, "the robot TCPs are 1000 × the scanner's: are the clouds in metres while the session says mm, or the robot TCPs in µm?"),
    (1.0 / 1000.0, "the robot TCPs are 1/1000 of the scanner's: are the robot TCPs in metres while the session says mm (units = \"m\" applies to both)?"),
    (25.4, "the robot TCPs are 25.4 × the scanner's: are the clouds in inches?"),
    (1.0 / 25.4, "the robot TCPs are 1/25.4 of the scanner's: are the robot TCPs in inches?"),
    (10.0, "the robot TCPs are 10 × the scanner's: are the clouds in cm?"),
    (1.0 / 10.0, "the robot TCPs are 1/10 of the scanner's: are the robot TCPs in cm?"),
];

/// Checks names, finiteness and range of every pair.
pub fn check_values(pairs: &[Correspondence]) -> Result<(), CalibError> {
    let mut seen = std::collections::HashSet::new();
    for p in pairs {
        if !seen.insert(p.name.as_str()) {
            return Err(CalibError::DuplicateName {
                name: p.name.clone(),
            });
        }
        for (set, v) in [(PointSet::Scanner, p.scanner), (PointSet::Robot, p.robot)] {
            let value = [v.x, v.y, v.z];
            if value.iter().any(|x| !x.is_finite()) {
                return Err(CalibError::NotFinite {
                    name: p.name.clone(),
                    set,
                    value,
                });
            }
            if value.iter().any(|x| x.abs() > MAX_COORDINATE_MM) {
                return Err(CalibError::OutOfRange {
                    name: p.name.clone(),
                    set,
                    value,
                    limit_mm: MAX_COORDINATE_MM,
                });
            }
        }
    }
    Ok(())
}

/// The degeneracy of `points` for noise `sigma_mm` per axis, if any: coincident when the whole
/// set spans less than `MIN_SPREAD_SIGMAS` σ, collinear when its second direction does.
pub fn degeneracy(points: &[Point3<f64>], sigma_mm: f64) -> Option<(Degeneracy, [f64; 3])> {
    let sv = spread_mm(points);
    let floor = MIN_SPREAD_SIGMAS * sigma_mm;
    if sv[0] <= floor.max(1e-9) {
        Some((Degeneracy::Coincident, sv))
    } else if sv[1] <= floor.max(1e-9 * sv[0]) {
        Some((Degeneracy::Collinear, sv))
    } else {
        None
    }
}

/// Checks that both point sets span space and agree in size, for noise `sigma_mm` per axis.
pub fn check_geometry(pairs: &[Correspondence], sigma_mm: f64) -> Result<(), CalibError> {
    let (s, r) = split(pairs);
    // Units first: robot TCPs in metres read as mm look like a set at one point.
    let (rms_s, rms_r) = (rms_spread(&s), rms_spread(&r));
    let ratio = rms_r / rms_s;
    if let Some((_, hint)) = UNIT_RATIOS
        .iter()
        .find(|(f, _)| (ratio / f - 1.0).abs() < 0.03)
    {
        return Err(CalibError::Units {
            ratio,
            robot_mm: rms_r,
            scanner_mm: rms_s,
            hint: (*hint).into(),
        });
    }
    for (set, pts) in [(PointSet::Scanner, &s), (PointSet::Robot, &r)] {
        if let Some((shape, spread_mm)) = degeneracy(pts, sigma_mm) {
            return Err(CalibError::Degenerate {
                set,
                shape,
                spread_mm,
            });
        }
    }
    Ok(())
}

/// The scanner and robot points of `pairs`.
pub fn split(pairs: &[Correspondence]) -> (Vec<Point3<f64>>, Vec<Point3<f64>>) {
    (
        pairs.iter().map(|p| p.scanner).collect(),
        pairs.iter().map(|p| p.robot).collect(),
    )
}

/// RMS distance of the points from their centroid (mm).
fn rms_spread(points: &[Point3<f64>]) -> f64 {
    let sv = spread_mm(points);
    ((sv[0] * sv[0] + sv[1] * sv[1] + sv[2] * sv[2]) / points.len() as f64).sqrt()
}

/// What the data suggest when no rigid transform fits them well, for noise `sigma_mm` per axis:
/// sets of different size, a direction one set spans and the other does not, or a mirror
/// image. `None` when nothing stands out.
pub fn diagnose(pairs: &[Correspondence], sigma_mm: f64) -> Option<String> {
    let (s, r) = split(pairs);
    let (ss, sr) = (spread_mm(&s), spread_mm(&r));
    let tol = MIN_SPREAD_SIGMAS * sigma_mm;
    for (a, b, which, other) in [
        (&sr, &ss, "robot", "scanner"),
        (&ss, &sr, "scanner", "robot"),
    ] {
        if a[2] < tol && b[2] >= tol {
            return Some(format!(
                "the {which} TCPs are coplanar (spread {a:.2?} mm), the {other} TCPs are not ({b:.2?} mm)"
            ));
        }
    }
    let (rms_s, rms_r) = (rms_spread(&s), rms_spread(&r));
    let ratio = rms_r / rms_s;
    if (ratio - 1.0).abs() > 0.01 {
        return Some(format!(
            "the robot TCPs spread {ratio:.4} × as far as the scanner TCPs, but a rigid transform keeps distances: check the units, or the robot's TCP setting"
        ));
    }
    for k in 0..3 {
        if (ss[k] - sr[k]).abs() > tol.max(0.01 * ss[0]) {
            return Some(format!(
                "the two sets do not have the same shape: principal spreads {ss:.2?} mm (scanner) vs {sr:.2?} mm (robot)"
            ));
        }
    }
    let (rigid, mirror) = orthogonal_fit_rms(&s, &r);
    if mirror < 0.2 * rigid {
        return Some(format!(
            "the robot positions fit the mirror image of the scanner's ({mirror:.3} mm RMS against {rigid:.3} mm for a rotation): one axis has the wrong sign, or a frame is left-handed"
        ));
    }
    None
}

/// RMS residuals (mm) of the best rotation and of the best orthogonal map with a reflection:
/// the latter is the best rotation of the mirrored source (x negated), both by Umeyama. NaN
/// where a fit is impossible.
fn orthogonal_fit_rms(s: &[Point3<f64>], r: &[Point3<f64>]) -> (f64, f64) {
    let rms = |src: &[Point3<f64>]| {
        fit_similarity(src, r, None, false).map_or(f64::NAN, |t| {
            (src.iter()
                .zip(r)
                .map(|(p, q)| (t.apply(p) - q).norm_squared())
                .sum::<f64>()
                / src.len() as f64)
                .sqrt()
        })
    };
    let mirrored: Vec<Point3<f64>> = s.iter().map(|p| Point3::new(-p.x, p.y, p.z)).collect();
    (rms(s), rms(&mirrored))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Vector3};

    fn pairs(f: impl Fn(Point3<f64>) -> Point3<f64>) -> Vec<Correspondence> {
        let pts = [
            [10.0, 0.0, 760.0],
            [-80.0, 40.0, 700.0],
            [60.0, -70.0, 820.0],
            [5.0, 90.0, 790.0],
            [-30.0, -20.0, 740.0],
            [40.0, 50.0, 710.0],
        ];
        pts.iter()
            .enumerate()
            .map(|(i, p)| {
                let s = Point3::new(p[0], p[1], p[2]);
                Correspondence::new(format!("p{i}"), s, f(s))
            })
            .collect()
    }

    fn rigid(p: Point3<f64>) -> Point3<f64> {
        Point3::from(
            Rotation3::from_euler_angles(0.3, -1.1, 2.0) * p.coords
                + Vector3::new(900.0, -300.0, 50.0),
        )
    }

    #[test]
    fn consistent_sets_pass_and_mix_ups_are_named() {
        assert!(check_geometry(&pairs(rigid), 0.02).is_ok());
        assert_eq!(diagnose(&pairs(rigid), 0.02), None);
        let metres = pairs(|p| Point3::from(rigid(p).coords / 1000.0));
        let e = check_geometry(&metres, 0.02).unwrap_err().to_string();
        assert!(e.contains("metres"), "{e}");
        let same = pairs(|_| Point3::new(400.0, 0.0, 300.0));
        assert!(matches!(
            check_geometry(&same, 0.02),
            Err(CalibError::Degenerate {
                set: PointSet::Robot,
                shape: Degeneracy::Coincident,
                ..
            })
        ));
        let line = pairs(|p| Point3::new(p.x + p.y + p.z, 0.0, 0.0));
        assert!(matches!(
            check_geometry(&line, 0.02),
            Err(CalibError::Degenerate {
                shape: Degeneracy::Collinear,
                ..
            })
        ));
        let mirrored = pairs(|p| {
            let q = rigid(p);
            Point3::new(q.x, -q.y, q.z)
        });
        let hint = diagnose(&mirrored, 0.02).unwrap();
        assert!(hint.contains("mirror"), "{hint}");
        let flat = pairs(|p| {
            let q = rigid(p);
            Point3::new(q.x, q.y, 0.0)
        });
        assert!(diagnose(&flat, 0.02).is_some());
    }

    #[test]
    fn values_out_of_range_and_duplicates_are_refused() {
        let mut p = pairs(rigid);
        p[2].robot.x = 1e200;
        assert!(matches!(
            check_values(&p),
            Err(CalibError::OutOfRange { .. })
        ));
        p[2].robot.x = f64::NAN;
        assert!(matches!(
            check_values(&p),
            Err(CalibError::NotFinite { .. })
        ));
        let mut p = pairs(rigid);
        p[3].name = p[0].name.clone();
        assert!(matches!(
            check_values(&p),
            Err(CalibError::DuplicateName { .. })
        ));
    }
}
