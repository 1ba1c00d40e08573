//! A circle in a plane fitted to points of two kinds whose radii differ by a fitted offset.
//!
//! Two ways of sampling one edge can each place it consistently, but at different radii: the
//! lattice edge's pairs of neighbouring nodes find where the face ends, its pairs across mixed
//! pixels the depth jump, which on a rolled-off rim lies further in. Where the share of each kind
//! varies round the circle (mixed pixels are where the scanner looks over the edge, not where it
//! sees the wall), one circle through both is pulled towards the side where the inner kind
//! prevails. Fitting the offset with the circle removes that pull, and the covariance carries
//! what the offset leaves undetermined (it is confounded with the centre where the kinds keep to
//! opposite sides).
//!
//! Residuals eᵢ = |pᵢ − c| − r − δ·kᵢ (kᵢ = 1 for the second kind), minimised by Gauss–Newton
//! with Huber weights (IRLS). Plane coordinates, mm.

use super::huber_weight;
use nalgebra::{Matrix2, Matrix4, Point2, Vector4};

/// The fitted circle and offset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OffsetCircle {
    /// Centre (plane coordinates, mm).
    pub center: Point2<f64>,
    /// Radius of the first kind's points (mm).
    pub radius_mm: f64,
    /// How much farther from the centre the second kind's points lie (mm).
    pub offset_mm: f64,
    /// Covariance of the centre (mm²), σ² (JᵀWJ)⁻¹ with the robust scale σ of the residuals.
    pub center_cov: Matrix2<f64>,
    /// Standard error of the radius (mm).
    pub radius_std_mm: f64,
    /// Standard error of the offset (mm).
    pub offset_std_mm: f64,
    /// RMS residual (mm, unweighted, the offset applied).
    pub rms_mm: f64,
    /// Gauss–Newton iterations used.
    pub iterations: usize,
}

/// Fits the circle to `points`, those with `second[i]` set lying `offset` farther out, from
/// `start` (centre, radius, offset), with Huber weights of threshold `huber_k_mm`. Stops when a
/// step moves the parameters by less than 1e-10 mm, after at most 100 iterations. `None` for
/// fewer than 4 points, a singular system (no point of one kind) or a non-finite result.
pub fn fit_offset_circle(
    points: &[Point2<f64>],
    second: &[bool],
    start: (Point2<f64>, f64, f64),
    huber_k_mm: f64,
) -> Option<OffsetCircle> {
    if points.len() < 4 || points.len() != second.len() {
        return None;
    }
    let (mut c, mut r, mut offset) = start;
    let residual = |p: &Point2<f64>, k: bool, c: &Point2<f64>, r: f64, offset: f64| {
        (p - c).norm() - r - if k { offset } else { 0.0 }
    };
    let normal_equations = |c: &Point2<f64>, r: f64, offset: f64| {
        let mut ata = Matrix4::<f64>::zeros();
        let mut atb = Vector4::<f64>::zeros();
        for (p, &k) in points.iter().zip(second) {
            let v = p - c;
            let rho = v.norm();
            if rho <= 0.0 {
                continue;
            }
            let e = rho - r - if k { offset } else { 0.0 };
            let w = huber_weight(e, huber_k_mm);
            let a = Vector4::new(-v.x / rho, -v.y / rho, -1.0, if k { -1.0 } else { 0.0 });
            ata += a * a.transpose() * w;
            atb -= a * (w * e);
        }
        (ata, atb)
    };
    let mut iterations = 0;
    let mut ata = Matrix4::zeros();
    for it in 1..=100 {
        iterations = it;
        let (a, b) = normal_equations(&c, r, offset);
        ata = a;
        let step = a.cholesky()?.solve(&b);
        c += step.fixed_rows::<2>(0).into_owned();
        r += step[2];
        offset += step[3];
        if step.norm() < 1e-10 {
            break;
        }
    }
    let mut dist: Vec<f64> = points
        .iter()
        .zip(second)
        .map(|(p, &k)| residual(p, k, &c, r, offset).abs())
        .collect();
    let rms = (dist.iter().map(|e| e * e).sum::<f64>() / dist.len() as f64).sqrt();
    let mid = dist.len() / 2;
    let sigma = 1.4826 * *dist.select_nth_unstable_by(mid, f64::total_cmp).1;
    let cov = ata.try_inverse()? * (sigma * sigma);
    let finite = c.iter().chain([r, offset].iter()).all(|v| v.is_finite());
    (finite && r > 0.0).then(|| OffsetCircle {
        center: c,
        radius_mm: r,
        offset_mm: offset,
        center_cov: cov.fixed_view::<2, 2>(0, 0).into_owned(),
        radius_std_mm: cov[(2, 2)].max(0.0).sqrt(),
        offset_std_mm: cov[(3, 3)].max(0.0).sqrt(),
        rms_mm: rms,
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::super::circle::fit_circle_geometric;
    use super::*;
    use nalgebra::Point3;

    /// Points on a circle of radius 5 about (1, 2), every third one 0.2 farther out, those on
    /// the +x side (cos > 0) of the second kind 4 times as often as the others.
    fn two_kinds() -> (Vec<Point2<f64>>, Vec<bool>) {
        let (mut pts, mut kinds) = (Vec::new(), Vec::new());
        for i in 0..360 {
            let a = (i as f64).to_radians();
            let second = if a.cos() > 0.0 {
                i % 5 != 0
            } else {
                i % 5 == 0
            };
            let r = 5.0 + if second { 0.2 } else { 0.0 } + 0.001 * ((i * 7 % 11) as f64 - 5.0);
            pts.push(Point2::new(1.0 + r * a.cos(), 2.0 + r * a.sin()));
            kinds.push(second);
        }
        (pts, kinds)
    }

    #[test]
    fn the_offset_fitted_leaves_the_centre_where_the_first_kind_puts_it() {
        let (pts, kinds) = two_kinds();
        let start = (Point2::new(0.9, 2.1), 4.8, 0.0);
        let fit = fit_offset_circle(&pts, &kinds, start, 0.05).unwrap();
        assert!(
            (fit.center - Point2::new(1.0, 2.0)).norm() < 1e-3,
            "{fit:?}"
        );
        assert!((fit.radius_mm - 5.0).abs() < 1e-3 && (fit.offset_mm - 0.2).abs() < 1e-3);
        assert!(fit.center_cov.trace().sqrt() < 1e-3);
        // One circle through both kinds is pulled towards +x, where the outer kind prevails:
        // by about 0.2 × (0.8 − 0.2) / 2 = 0.06 mm.
        let flat: Vec<Point3<f64>> = pts.iter().map(|p| Point3::new(p.x, p.y, 0.0)).collect();
        let one = fit_circle_geometric(&flat, None, None).unwrap();
        assert!(one.circle.center.x - 1.0 > 0.04, "{one:?}");
    }

    #[test]
    fn too_few_points_or_mismatched_kinds_give_none() {
        let (pts, kinds) = two_kinds();
        let start = (Point2::new(1.0, 2.0), 5.0, 0.0);
        assert!(fit_offset_circle(&pts[..3], &kinds[..3], start, 0.1).is_none());
        assert!(fit_offset_circle(&pts, &kinds[1..], start, 0.1).is_none());
        // One kind only: the offset is undetermined.
        assert!(fit_offset_circle(&pts, &vec![false; pts.len()], start, 0.1).is_none());
    }
}
