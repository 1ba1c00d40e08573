//! Circles in 3D and their fits.
//!
//! - [`fit_circle_algebraic`]: the paper's phase 3 (Đalić et al. 2024, §1 of paper-notes): the
//!   points' best-fit plane, then the linear (Kåsa) fit p1 x + p2 y + p3 = x² + y² in it. Fast and
//!   closed-form, but biased under noise and on arcs.
//! - [`fit_circle_geometric`]: minimises the sum of squared orthogonal 3D distances
//!   e² = h² + (ρ − r)² (h: height above the circle's plane, ρ: distance from its axis) by
//!   Levenberg–Marquardt from the algebraic fit, with Huber weights (IRLS) so a few wrong points
//!   cannot pull it. For (±2, 0, 0), (0, ±1, 0) it gives r = 1.5 where the algebraic fit gives √2.5.

use super::huber_weight;
use super::lm;
use super::plane::fit_plane;
use nalgebra::{Matrix3, Point3, SMatrix, SVector, Vector3};

/// A circle in 3D: centre, unit normal of its plane, radius (mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle3 {
    /// Centre (mm).
    pub center: Point3<f64>,
    /// Unit normal of the circle's plane (sign arbitrary unless stated).
    pub normal: Vector3<f64>,
    /// Radius (mm).
    pub radius_mm: f64,
}

impl Circle3 {
    /// Orthogonal distance of `p` from the circle (mm).
    pub fn distance(&self, p: &Point3<f64>) -> f64 {
        let d = p - self.center;
        let h = self.normal.dot(&d);
        let rho = (d - self.normal * h).norm();
        h.hypot(rho - self.radius_mm)
    }
}

/// A fitted circle with its quality figures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CircleFit {
    /// The circle.
    pub circle: Circle3,
    /// RMS orthogonal distance of the points from it (mm, unweighted).
    pub rms_mm: f64,
    /// Standard errors of the centre's x, y, z (mm), from the weighted normal equations.
    pub center_std_mm: Vector3<f64>,
    /// Standard error of the radius (mm).
    pub radius_std_mm: f64,
    /// LM iterations used.
    pub iterations: usize,
}

/// The paper's algebraic circle: best-fit plane, then p1 x + p2 y + p3 = x² + y² by linear least
/// squares in plane coordinates about the centroid. `None` for fewer than 3 points or points on
/// a line.
pub fn fit_circle_algebraic(points: &[Point3<f64>]) -> Option<Circle3> {
    let pf = fit_plane(points)?;
    let (e1, e2) = pf.plane.basis();
    let mut ata = Matrix3::zeros();
    let mut atb = Vector3::zeros();
    for p in points {
        let d = p - pf.centroid;
        let (x, y) = (d.dot(&e1), d.dot(&e2));
        let row = Vector3::new(x, y, 1.0);
        ata += row * row.transpose();
        atb += row * (x * x + y * y);
    }
    let sol = ata.lu().solve(&atb)?;
    let (xc, yc) = (sol.x / 2.0, sol.y / 2.0);
    let r2 = sol.x * sol.x + sol.y * sol.y + 4.0 * sol.z;
    if r2.is_nan() || r2 <= 0.0 {
        return None;
    }
    Some(Circle3 {
        center: pf.centroid + e1 * xc + e2 * yc,
        normal: pf.plane.normal,
        radius_mm: r2.sqrt() / 2.0,
    })
}

/// Jacobian rows of the residuals (h, ρ − r) of one point (`d` = point − centre), for the
/// parameters (cx, cy, cz, a, b, r) with the normal perturbed as normalize(n + a e1 + b e2).
fn residual_rows(
    d: &Vector3<f64>,
    n: &Vector3<f64>,
    r: f64,
    e1: &Vector3<f64>,
    e2: &Vector3<f64>,
) -> ([f64; 2], [SVector<f64, 6>; 2]) {
    let h = n.dot(d);
    let radial = d - n * h;
    let rho = radial.norm().max(1e-12);
    let u = radial / rho;
    let jh = SVector::<f64, 6>::from_column_slice(&[-n.x, -n.y, -n.z, e1.dot(d), e2.dot(d), 0.0]);
    let jr = SVector::<f64, 6>::from_column_slice(&[
        -u.x,
        -u.y,
        -u.z,
        -h * e1.dot(d) / rho,
        -h * e2.dot(d) / rho,
        -1.0,
    ]);
    ([h, rho - r], [jh, jr])
}

/// Weighted normal equations JᵀWJ and JᵀWr at (c, n, r).
fn normal_equations(
    local: &[Vector3<f64>],
    w: &[f64],
    c: &Vector3<f64>,
    n: &Vector3<f64>,
    r: f64,
) -> (SMatrix<f64, 6, 6>, SVector<f64, 6>) {
    let (e1, e2) = super::plane::Plane::through(&Point3::origin(), n).basis();
    let mut jtj = SMatrix::<f64, 6, 6>::zeros();
    let mut jtr = SVector::<f64, 6>::zeros();
    for (p, wi) in local.iter().zip(w) {
        let (res, rows) = residual_rows(&(p - c), n, r, &e1, &e2);
        for (e, j) in res.iter().zip(&rows) {
            jtj += j * j.transpose() * *wi;
            jtr += j * *e * *wi;
        }
    }
    (jtj, jtr)
}

/// The orthogonal distances of points (about their centroid) from a circle (centre, unit
/// normal, radius), in six local parameters: the centre's shift, two tilts of the normal in its
/// plane's basis, and the radius.
struct CircleProblem<'a> {
    local: &'a [Vector3<f64>],
    huber_k_mm: Option<f64>,
}

/// The circle's distance from `p` (both relative to the points' centroid).
fn distance(p: &Vector3<f64>, c: &Vector3<f64>, n: &Vector3<f64>, r: f64) -> f64 {
    let d = p - c;
    let h = n.dot(&d);
    h.hypot((d - n * h).norm() - r)
}

impl lm::Problem<6> for CircleProblem<'_> {
    type State = (Vector3<f64>, Vector3<f64>, f64);

    fn weights(&self, (c, n, r): &Self::State) -> Vec<f64> {
        match self.huber_k_mm {
            None => vec![1.0; self.local.len()],
            Some(k) => self
                .local
                .iter()
                .map(|p| huber_weight(distance(p, c, n, *r), k))
                .collect(),
        }
    }

    fn normal_equations(
        &self,
        (c, n, r): &Self::State,
        w: &[f64],
    ) -> (SMatrix<f64, 6, 6>, SVector<f64, 6>) {
        normal_equations(self.local, w, c, n, *r)
    }

    fn cost(&self, (c, n, r): &Self::State, w: &[f64]) -> f64 {
        self.local
            .iter()
            .zip(w)
            .map(|(p, wi)| wi * distance(p, c, n, *r).powi(2))
            .sum()
    }

    fn step(&self, (c, n, r): &Self::State, x: &SVector<f64, 6>) -> Self::State {
        let (e1, e2) = super::plane::Plane::through(&Point3::origin(), n).basis();
        (
            c + Vector3::new(x[0], x[1], x[2]),
            (n + e1 * x[3] + e2 * x[4]).normalize(),
            r + x[5],
        )
    }
}

/// Geometric (orthogonal-distance) circle fit by Levenberg–Marquardt from `start` (the
/// algebraic fit when `None`), with Huber weights of threshold `huber_k_mm` (None: plain least
/// squares). Stops when a step changes the parameters by less than 1e-10 mm or after 100
/// iterations. Points are taken relative to their centroid, so far-from-origin data keep their
/// precision.
pub fn fit_circle_geometric(
    points: &[Point3<f64>],
    start: Option<Circle3>,
    huber_k_mm: Option<f64>,
) -> Option<CircleFit> {
    if points.len() < 3 {
        return None;
    }
    let start = match start {
        Some(c) => c,
        None => fit_circle_algebraic(points)?,
    };
    let origin = Point3::from(
        points.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / points.len() as f64,
    );
    let local: Vec<Vector3<f64>> = points.iter().map(|p| p - origin).collect();
    let problem = CircleProblem {
        local: &local,
        huber_k_mm,
    };
    let solution = lm::minimise(
        &problem,
        (
            start.center - origin,
            start.normal.normalize(),
            start.radius_mm,
        ),
    );
    let ((c, n, r), w, iterations) = (solution.state, solution.weights, solution.iterations);
    // Final statistics at the solution.
    // Covariance σ² (JᵀWJ)⁻¹ with a robust scale σ = 1.4826 · median |e| (plain RMS when
    // unweighted), so down-weighted outliers do not inflate it.
    let (jtj, _) = normal_equations(&local, &w, &c, &n, r);
    let mut dist: Vec<f64> = local.iter().map(|p| distance(p, &c, &n, r)).collect();
    let rss: f64 = dist.iter().map(|e| e * e).sum();
    let dof = (local.len() as f64 - 6.0).max(1.0);
    let sigma2 = if huber_k_mm.is_some() {
        dist.sort_by(f64::total_cmp);
        (1.4826 * dist[dist.len() / 2]).powi(2)
    } else {
        rss / dof
    };
    let cov = jtj.try_inverse()? * sigma2;
    let center_std_mm = Vector3::new(cov[(0, 0)].sqrt(), cov[(1, 1)].sqrt(), cov[(2, 2)].sqrt());
    if !(r.is_finite() && r > 0.0 && c.iter().all(|v| v.is_finite())) {
        return None;
    }
    Some(CircleFit {
        circle: Circle3 {
            center: origin + c,
            normal: n,
            radius_mm: r,
        },
        rms_mm: (rss / local.len() as f64).sqrt(),
        center_std_mm,
        radius_std_mm: cov[(5, 5)].sqrt(),
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geometric_fit_gives_1_5_where_the_algebraic_gives_sqrt_2_5() {
        let pts = [
            Point3::new(2.0, 0.0, 0.0),
            Point3::new(-2.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(0.0, -1.0, 0.0),
        ];
        let alg = fit_circle_algebraic(&pts).unwrap();
        assert!(
            (alg.radius_mm - 2.5f64.sqrt()).abs() < 1e-12,
            "{}",
            alg.radius_mm
        );
        let geo = fit_circle_geometric(&pts, None, None).unwrap();
        assert!(
            (geo.circle.radius_mm - 1.5).abs() < 1e-9,
            "{}",
            geo.circle.radius_mm
        );
        assert!(geo.circle.center.coords.norm() < 1e-9);
    }

    #[test]
    fn recovers_a_tilted_circle_far_from_the_origin_with_outliers() {
        let center = Point3::new(1.0e6, 2.0e5, -3.0e5);
        let normal = Vector3::new(0.2, -0.4, 0.9).normalize();
        let (e1, e2) = super::super::plane::Plane::through(&center, &normal).basis();
        let mut pts: Vec<_> = (0..720)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 720.0;
                let wobble = ((k * 37) % 11) as f64 / 11.0 - 0.5;
                center
                    + (e1 * a.cos() + e2 * a.sin()) * (15.75 + 0.01 * wobble)
                    + normal * 0.005 * wobble
            })
            .collect();
        for k in 0..10 {
            pts[k * 70] += e1 * 2.0; // gross outliers
        }
        let fit = fit_circle_geometric(&pts, None, Some(0.02)).unwrap();
        // Huber weights leave each outlier a pull of k = 0.02 mm: ten one-sided ones shift the
        // centre by about 10 k / (n / 2) ≈ 0.6 µm, so 1 µm is the bound theory allows.
        assert!(
            (fit.circle.center - center).norm() < 1e-3,
            "{}",
            (fit.circle.center - center).norm()
        );
        assert!(
            (fit.circle.radius_mm - 15.75).abs() < 1e-3,
            "{}",
            fit.circle.radius_mm
        );
        let plain = fit_circle_geometric(&pts, None, None).unwrap();
        assert!(
            (plain.circle.center - center).norm() > 5.0 * (fit.circle.center - center).norm(),
            "the weights matter"
        );
        assert!(fit.circle.normal.dot(&normal).abs() > 1.0 - 1e-8);
        assert!(fit.center_std_mm.max() < 1e-3);
        assert!(fit_circle_geometric(
            &[
                Point3::origin(),
                Point3::new(1.0, 0.0, 0.0),
                Point3::new(2.0, 0.0, 0.0)
            ],
            None,
            None
        )
        .is_none());
    }
}
