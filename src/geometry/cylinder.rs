//! Circular cylinders (mm): the closed-form start from oriented points and the geometric
//! least-squares fit (orthogonal distances, Levenberg–Marquardt).

use super::huber_weight;
use super::lm::{self, Problem};
use super::{fit_circle_algebraic, plane::Plane};
use nalgebra::{Matrix3, Point3, SMatrix, SVector, SymmetricEigen, Vector3};

/// A circular cylinder of infinite length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder {
    /// A point on the axis (mm).
    pub axis_point: Point3<f64>,
    /// Unit direction of the axis.
    pub axis: Vector3<f64>,
    /// Radius (mm).
    pub radius_mm: f64,
}

impl Cylinder {
    /// Distance of `p` from the axis (mm).
    pub fn axial_distance(&self, p: &Point3<f64>) -> f64 {
        let d = p - self.axis_point;
        (d - self.axis * d.dot(&self.axis)).norm()
    }

    /// Signed distance of `p` from the surface (mm; positive outside).
    pub fn signed_distance(&self, p: &Point3<f64>) -> f64 {
        self.axial_distance(p) - self.radius_mm
    }

    /// Unit vector from the axis towards `p`, perpendicular to the axis (None on the axis).
    pub fn radial_direction(&self, p: &Point3<f64>) -> Option<Vector3<f64>> {
        let d = p - self.axis_point;
        (d - self.axis * d.dot(&self.axis)).try_normalize(1e-12)
    }
}

/// A fitted cylinder with its statistics.
#[derive(Debug, Clone, Copy)]
pub struct CylinderFit {
    /// The cylinder.
    pub cylinder: Cylinder,
    /// RMS of the orthogonal distances (mm).
    pub rms_mm: f64,
    /// Standard error of the radius (mm), from the residuals and the Jacobian.
    pub radius_std_mm: f64,
    /// Levenberg–Marquardt iterations taken.
    pub iterations: usize,
}

/// A closed-form cylinder through points with surface normals: the axis is the direction most
/// nearly perpendicular to every normal (smallest eigenvector of Σ n nᵀ), the section the
/// algebraic circle of the points projected along it. `None` for fewer than 5 points or
/// degenerate data (normals all parallel, a straight section).
pub fn cylinder_from_normals(points: &[Point3<f64>], normals: &[Vector3<f64>]) -> Option<Cylinder> {
    if points.len() < 5 || points.len() != normals.len() {
        return None;
    }
    let m: Matrix3<f64> = normals.iter().map(|n| n * n.transpose()).sum();
    let eig = SymmetricEigen::new(m);
    let k = eig.eigenvalues.imin();
    let axis = eig.eigenvectors.column(k).normalize();
    // Degenerate when a second direction is as perpendicular to the normals (a plane).
    let mut sorted: Vec<f64> = eig.eigenvalues.iter().copied().collect();
    sorted.sort_by(f64::total_cmp);
    if sorted[1] <= 1e-6 * sorted[2] {
        return None;
    }
    let origin = points[0];
    let plane = Plane::through(&origin, &axis);
    let flat: Vec<Point3<f64>> = points.iter().map(|p| plane.project(p)).collect();
    let circle = fit_circle_algebraic(&flat)?;
    Some(Cylinder {
        axis_point: circle.center,
        axis,
        radius_mm: circle.radius_mm,
    })
}

/// Moves the axis point to the axis's point nearest the origin (the points' centroid), so the
/// shifts are well scaled.
fn recentre(c: &mut Cylinder) {
    let d = -c.axis_point.coords;
    c.axis_point += c.axis * d.dot(&c.axis);
}

/// The orthogonal distances of points (about their centroid) from a cylinder, in five local
/// parameters about the current estimate: two axis tilts, two axis shifts, the radius.
struct CylinderProblem<'a> {
    local: &'a [Point3<f64>],
    huber_k_mm: Option<f64>,
}

impl CylinderProblem<'_> {
    /// `c` moved by the local parameters `x` (not recentred).
    fn moved(c: &Cylinder, x: &SVector<f64, 5>) -> Cylinder {
        let (e1, e2) = Plane::through(&Point3::origin(), &c.axis).basis();
        Cylinder {
            axis_point: c.axis_point + e1 * x[2] + e2 * x[3],
            axis: (c.axis + e1 * x[0] + e2 * x[1]).normalize(),
            radius_mm: c.radius_mm + x[4],
        }
    }
}

impl lm::Problem<5> for CylinderProblem<'_> {
    type State = Cylinder;

    fn weights(&self, c: &Cylinder) -> Vec<f64> {
        self.local
            .iter()
            .map(|p| {
                let e = c.signed_distance(p);
                self.huber_k_mm.map_or(1.0, |k| huber_weight(e, k))
            })
            .collect()
    }

    /// The Jacobian of each distance by central differences in the local parameters.
    fn normal_equations(&self, c: &Cylinder, w: &[f64]) -> (SMatrix<f64, 5, 5>, SVector<f64, 5>) {
        let h = 1e-6;
        let shifted: Vec<(Cylinder, Cylinder)> = (0..5)
            .map(|k| {
                let mut x = SVector::<f64, 5>::zeros();
                x[k] = h;
                (Self::moved(c, &x), Self::moved(c, &(-x)))
            })
            .collect();
        let mut jtj = SMatrix::<f64, 5, 5>::zeros();
        let mut jtr = SVector::<f64, 5>::zeros();
        for (p, wi) in self.local.iter().zip(w) {
            let r = c.signed_distance(p);
            let j = SVector::<f64, 5>::from_fn(|k, _| {
                (shifted[k].0.signed_distance(p) - shifted[k].1.signed_distance(p)) / (2.0 * h)
            });
            jtj += j * j.transpose() * *wi;
            jtr += j * (r * wi);
        }
        (jtj, jtr)
    }

    fn cost(&self, c: &Cylinder, w: &[f64]) -> f64 {
        self.local
            .iter()
            .zip(w)
            .map(|(p, wi)| wi * c.signed_distance(p).powi(2))
            .sum()
    }

    fn step(&self, c: &Cylinder, x: &SVector<f64, 5>) -> Cylinder {
        let mut next = Self::moved(c, x);
        recentre(&mut next);
        next
    }
}

/// Geometric cylinder fit from `start` by Levenberg–Marquardt on the orthogonal distances, with
/// Huber weights of threshold `huber_k_mm` (None: plain least squares). Five parameters: two
/// axis tilts, two axis shifts and the radius, taken about the current estimate at each step.
/// Points are used relative to their centroid, so far-from-origin data keep their precision.
pub fn fit_cylinder(
    points: &[Point3<f64>],
    start: Cylinder,
    huber_k_mm: Option<f64>,
) -> Option<CylinderFit> {
    if points.len() < 6 {
        return None;
    }
    let origin = Point3::from(
        points.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / points.len() as f64,
    );
    let local: Vec<Point3<f64>> = points.iter().map(|p| Point3::from(p - origin)).collect();
    let mut cyl = Cylinder {
        axis_point: Point3::from(start.axis_point - origin),
        axis: start.axis.try_normalize(1e-12)?,
        radius_mm: start.radius_mm,
    };
    recentre(&mut cyl);
    let problem = CylinderProblem {
        local: &local,
        huber_k_mm,
    };
    let solution = lm::minimise(&problem, cyl);
    let (cyl, iterations) = (solution.state, solution.iterations);
    let (jtj, _) = problem.normal_equations(&cyl, &solution.weights);
    let n = local.len() as f64;
    let sq: f64 = local.iter().map(|p| cyl.signed_distance(p).powi(2)).sum();
    let rms = (sq / n).sqrt();
    let sigma2 = sq / (n - 5.0).max(1.0);
    let radius_std = jtj
        .try_inverse()
        .map_or(f64::NAN, |inv| (inv[(4, 4)] * sigma2).max(0.0).sqrt());
    Some(CylinderFit {
        cylinder: Cylinder {
            axis_point: cyl.axis_point + origin.coords,
            ..cyl
        },
        rms_mm: rms,
        radius_std_mm: radius_std,
        iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_distr::{Distribution, Normal};

    /// Points on an arc of a known cylinder, with their normals and Gaussian noise.
    fn arc(
        truth: &Cylinder,
        arc_deg: f64,
        n: usize,
        noise: f64,
    ) -> (Vec<Point3<f64>>, Vec<Vector3<f64>>) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let g = Normal::new(0.0, noise.max(1e-300)).unwrap();
        let (e1, e2) = Plane::through(&Point3::origin(), &truth.axis).basis();
        (0..n)
            .map(|_| {
                let a = rng.random_range(0.0..arc_deg.to_radians());
                let h = rng.random_range(0.0..12.0);
                let radial = e1 * a.cos() + e2 * a.sin();
                let e = if noise > 0.0 { g.sample(&mut rng) } else { 0.0 };
                (
                    truth.axis_point + truth.axis * h + radial * (truth.radius_mm + e),
                    radial,
                )
            })
            .unzip()
    }

    fn truth() -> Cylinder {
        Cylinder {
            axis_point: Point3::new(1e5 + 3.0, -2.0, 760.0),
            axis: Vector3::new(0.1, -0.2, 1.0).normalize(),
            radius_mm: 19.998,
        }
    }

    #[test]
    fn noise_free_arc_is_recovered_exactly() {
        let t = truth();
        let (p, n) = arc(&t, 90.0, 400, 0.0);
        let start = cylinder_from_normals(&p, &n).unwrap();
        assert!((start.radius_mm - t.radius_mm).abs() < 1e-6, "{start:?}");
        // Start a little off and let the geometric fit find it.
        let off = Cylinder {
            radius_mm: start.radius_mm + 0.3,
            axis: (start.axis + Vector3::new(0.02, 0.0, 0.0)).normalize(),
            ..start
        };
        let fit = fit_cylinder(&p, off, None).unwrap();
        assert!(
            (fit.cylinder.radius_mm - t.radius_mm).abs() < 1e-7,
            "{fit:?}"
        );
        assert!(fit.cylinder.axis.cross(&t.axis).norm() < 1e-8);
        assert!(t.axial_distance(&fit.cylinder.axis_point) < 1e-6);
        assert!(fit.rms_mm < 1e-8);
    }

    #[test]
    fn noisy_half_cylinder_radius_within_its_standard_error() {
        let t = truth();
        let (p, n) = arc(&t, 180.0, 3000, 0.01);
        let start = cylinder_from_normals(&p, &n).unwrap();
        let fit = fit_cylinder(&p, start, Some(0.02)).unwrap();
        let err = fit.cylinder.radius_mm - t.radius_mm;
        assert!(fit.radius_std_mm > 0.0 && fit.radius_std_mm < 0.002);
        assert!(
            err.abs() < 4.0 * fit.radius_std_mm,
            "{err} vs {}",
            fit.radius_std_mm
        );
        assert!((fit.rms_mm - 0.01).abs() < 0.001);
    }

    #[test]
    fn a_plane_is_no_cylinder() {
        let p: Vec<Point3<f64>> = (0..50)
            .map(|i| Point3::new(i as f64, (i * 7 % 11) as f64, 0.0))
            .collect();
        let n = vec![Vector3::z(); 50];
        assert!(cylinder_from_normals(&p, &n).is_none());
    }
}
