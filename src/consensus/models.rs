//! Models for [`super::Msac`]: planes, circles and cylinders in 3D, and circles in a plane (2D
//! coordinates).

use super::Model;
use crate::geometry::{
    cylinder_from_normals, fit_circle_geometric, fit_cylinder, fit_plane_refs, Circle3, Cylinder,
    Plane,
};
use nalgebra::{Point2, Point3, Vector3};

/// A plane model (distances in mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneModel(pub Plane);

impl Model for PlaneModel {
    type Point = Point3<f64>;
    const SAMPLE_SIZE: usize = 3;

    fn from_sample(s: &[&Point3<f64>]) -> Option<Self> {
        let (a, b) = (s[1] - s[0], s[2] - s[0]);
        let n = a.cross(&b);
        // Degenerate: (nearly) collinear, sin of the angle below 1e-6.
        if n.norm() <= 1e-6 * a.norm() * b.norm() {
            return None;
        }
        Some(PlaneModel(Plane::through(s[0], &n)))
    }

    fn distance(&self, p: &Point3<f64>) -> f64 {
        self.0.signed_distance(p).abs()
    }

    fn refine(inliers: &[&Point3<f64>]) -> Option<Self> {
        fit_plane_refs(inliers).map(|f| PlaneModel(f.plane))
    }
}

/// A circle in plane coordinates (mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle2Model {
    /// Centre (mm).
    pub center: Point2<f64>,
    /// Radius (mm).
    pub radius_mm: f64,
}

impl Model for Circle2Model {
    type Point = Point2<f64>;
    const SAMPLE_SIZE: usize = 3;

    fn from_sample(s: &[&Point2<f64>]) -> Option<Self> {
        // Circumcircle of three points; degenerate when they are (nearly) collinear.
        let (a, b, c) = (s[0], s[1], s[2]);
        let d = 2.0 * (a.x * (b.y - c.y) + b.x * (c.y - a.y) + c.x * (a.y - b.y));
        let scale = (b - a).norm() * (c - a).norm();
        if d.abs() <= 1e-9 * scale.max(1e-300) {
            return None;
        }
        let (a2, b2, c2) = (
            a.coords.norm_squared(),
            b.coords.norm_squared(),
            c.coords.norm_squared(),
        );
        let ux = (a2 * (b.y - c.y) + b2 * (c.y - a.y) + c2 * (a.y - b.y)) / d;
        let uy = (a2 * (c.x - b.x) + b2 * (a.x - c.x) + c2 * (b.x - a.x)) / d;
        let center = Point2::new(ux, uy);
        Some(Circle2Model {
            center,
            radius_mm: (a - center).norm(),
        })
    }

    fn distance(&self, p: &Point2<f64>) -> f64 {
        ((p - self.center).norm() - self.radius_mm).abs()
    }

    fn refine(inliers: &[&Point2<f64>]) -> Option<Self> {
        let pts: Vec<Point3<f64>> = inliers.iter().map(|p| Point3::new(p.x, p.y, 0.0)).collect();
        let fit = fit_circle_geometric(&pts, None, None)?;
        Some(Circle2Model {
            center: Point2::new(fit.circle.center.x, fit.circle.center.y),
            radius_mm: fit.circle.radius_mm,
        })
    }
}

/// A circle in 3D (mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle3Model(pub Circle3);

impl Model for Circle3Model {
    type Point = Point3<f64>;
    const SAMPLE_SIZE: usize = 3;

    fn from_sample(s: &[&Point3<f64>]) -> Option<Self> {
        // Circumcircle: a + (|ac|² (n × ab) + |ab|² (ac × n)) / (2 |n|²), n = ab × ac.
        let (ab, ac) = (s[1] - s[0], s[2] - s[0]);
        let n = ab.cross(&ac);
        let n2 = n.norm_squared();
        if n2 <= 1e-18 * ab.norm_squared() * ac.norm_squared() {
            return None;
        }
        let offset =
            (n.cross(&ab) * ac.norm_squared() + ac.cross(&n) * ab.norm_squared()) / (2.0 * n2);
        Some(Circle3Model(Circle3 {
            center: s[0] + offset,
            normal: n.normalize(),
            radius_mm: offset.norm(),
        }))
    }

    fn distance(&self, p: &Point3<f64>) -> f64 {
        self.0.distance(p)
    }

    fn refine(inliers: &[&Point3<f64>]) -> Option<Self> {
        let pts: Vec<Point3<f64>> = inliers.iter().map(|p| **p).collect();
        fit_circle_geometric(&pts, None, None).map(|f| Circle3Model(f.circle))
    }
}

/// A point with its unit surface normal: the data of [`CylinderModel`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrientedPoint {
    /// Position (mm).
    pub position: Point3<f64>,
    /// Unit surface normal.
    pub normal: Vector3<f64>,
}

/// A circular cylinder (mm) from oriented points. Two points with their normals fix a
/// hypothesis (the axis is perpendicular to both normals; each normal line meets the axis), as
/// PCL's normal-based cylinder model does. A point whose normal is more than
/// [`CylinderModel::MAX_NORMAL_ANGLE_DEG`] from the radial direction is at infinite distance, so
/// a plane crossing the cylinder (a table under a bore) cannot join its consensus.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderModel(pub Cylinder);

impl CylinderModel {
    /// Largest angle between a point's normal and the radial direction for it to count (deg).
    pub const MAX_NORMAL_ANGLE_DEG: f64 = 30.0;
}

impl Model for CylinderModel {
    type Point = OrientedPoint;
    const SAMPLE_SIZE: usize = 2;

    fn from_sample(s: &[&OrientedPoint]) -> Option<Self> {
        let (a, b) = (s[0], s[1]);
        let axis = a.normal.cross(&b.normal);
        // Degenerate: (nearly) parallel normals, under 2° apart.
        if axis.norm() < 2f64.to_radians().sin() {
            return None;
        }
        let axis = axis.normalize();
        // Closest points of the normal lines a + s·na and b + t·nb.
        let d = b.position - a.position;
        let (nn, ea, eb) = (a.normal.dot(&b.normal), a.normal.dot(&d), b.normal.dot(&d));
        let denom = 1.0 - nn * nn;
        let sa = (ea - nn * eb) / denom;
        let tb = (nn * ea - eb) / denom;
        let on_axis =
            nalgebra::center(&(a.position + a.normal * sa), &(b.position + b.normal * tb));
        let cyl = Cylinder {
            axis_point: on_axis,
            axis,
            radius_mm: 0.5 * (sa.abs() + tb.abs()),
        };
        // Both points must be on the surface of the hypothesis they define (radii within 10 %).
        ((sa.abs() - tb.abs()).abs() <= 0.1 * cyl.radius_mm).then_some(CylinderModel(cyl))
    }

    fn distance(&self, p: &OrientedPoint) -> f64 {
        let Some(radial) = self.0.radial_direction(&p.position) else {
            return f64::INFINITY;
        };
        if radial.dot(&p.normal).abs() < Self::MAX_NORMAL_ANGLE_DEG.to_radians().cos() {
            return f64::INFINITY;
        }
        self.0.signed_distance(&p.position).abs()
    }

    fn refine(inliers: &[&OrientedPoint]) -> Option<Self> {
        let pts: Vec<Point3<f64>> = inliers.iter().map(|p| p.position).collect();
        let normals: Vec<Vector3<f64>> = inliers.iter().map(|p| p.normal).collect();
        let start = cylinder_from_normals(&pts, &normals)?;
        fit_cylinder(&pts, start, None).map(|f| CylinderModel(f.cylinder))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::consensus::Msac;

    #[test]
    fn msac_finds_the_plane_among_outliers_and_is_seeded() {
        let mut pts = Vec::new();
        for k in 0..2000 {
            let (u, v) = ((k % 50) as f64, (k / 50) as f64);
            pts.push(Point3::new(
                u,
                v,
                0.5 * u - 0.25 * v + 3.0 + 0.001 * ((k * 31 % 7) as f64 - 3.0),
            ));
        }
        for k in 0..1000 {
            pts.push(Point3::new(
                (k * 7 % 50) as f64,
                (k * 13 % 40) as f64,
                (k * 17 % 100) as f64 - 50.0,
            ));
        }
        let msac = Msac::<PlaneModel>::new(0.01).seed(3);
        let a = msac.fit(&pts, |_| true).unwrap();
        let b = msac.fit(&pts, |_| true).unwrap();
        assert_eq!(a.inliers, b.inliers);
        let n = nalgebra::Vector3::new(0.5, -0.25, -1.0).normalize();
        assert!(a.model.0.normal.dot(&n).abs() > 1.0 - 1e-6);
        assert!(
            a.inliers.len() >= 2000 && a.inliers.len() < 2050,
            "{}",
            a.inliers.len()
        );
        assert!(a.iterations < 2000, "adaptive stop: {}", a.iterations);
    }

    #[test]
    fn msac_finds_a_bore_wall_arc_beside_the_table_and_outliers() {
        // A 90° arc of a Ø 39.996 bore wall, 12 mm deep (normals towards the axis), the table
        // crossing it at the bottom (normals along the axis), and scattered outliers.
        let truth = Cylinder {
            axis_point: Point3::new(-7.0, 46.0, 780.0),
            axis: Vector3::new(0.05, 0.3, -1.0).normalize(),
            radius_mm: 19.998,
        };
        let (e1, e2) = Plane::through(&Point3::origin(), &truth.axis).basis();
        let mut pts = Vec::new();
        for i in 0..60 {
            for j in 0..40 {
                let a = (i as f64 / 60.0) * std::f64::consts::FRAC_PI_2;
                let radial = e1 * a.cos() + e2 * a.sin();
                let wobble = 0.002 * (((i * 7 + j * 3) % 5) as f64 - 2.0);
                pts.push(OrientedPoint {
                    position: truth.axis_point
                        + truth.axis * (j as f64 * 0.3)
                        + radial * (truth.radius_mm + wobble),
                    normal: -radial,
                });
            }
        }
        for i in 0..2000 {
            let (u, v) = ((i % 50) as f64 - 25.0, (i / 50) as f64 - 20.0);
            pts.push(OrientedPoint {
                position: truth.axis_point + truth.axis * 12.0 + e1 * u + e2 * v,
                normal: -truth.axis,
            });
        }
        for i in 0..300 {
            let k = i as f64;
            pts.push(OrientedPoint {
                position: truth.axis_point + Vector3::new(k % 17.0, k % 23.0 - 11.0, k % 7.0),
                normal: Vector3::new(1.0, k % 3.0, 0.5).normalize(),
            });
        }
        let fit = Msac::<CylinderModel>::new(0.02)
            .seed(1)
            .fit(&pts, |m| (15.0..25.0).contains(&m.0.radius_mm))
            .unwrap();
        let c = fit.model.0;
        assert!((c.radius_mm - truth.radius_mm).abs() < 5e-4, "{c:?}");
        assert!(c.axis.cross(&truth.axis).norm() < 1e-3);
        assert!(
            fit.inliers.iter().all(|&i| i < 2400),
            "only wall points are inliers"
        );
        assert!(fit.inliers.len() > 2300, "{}", fit.inliers.len());
    }

    #[test]
    fn pcl_circle3d_test_vector() {
        // PCL's test_sample_consensus_quadric_models.cpp (SampleConsensusModelCircle3D, RANSAC):
        // 18 points on a circle, 2 outliers; threshold 0.03 → 18 inliers, centre (1, 5, −3),
        // radius 0.1, normal (0, ±1, 0), all within 1e-3.
        let data = [
            [1.00000000, 5.0000000, -2.9000001],
            [1.03420200, 5.0000000, -2.9060307],
            [1.06427870, 5.0000000, -2.9233956],
            [1.08660260, 5.0000000, -2.9500000],
            [1.09848080, 5.0000000, -2.9826353],
            [1.09848080, 5.0000000, -3.0173647],
            [1.08660260, 5.0000000, -3.0500000],
            [1.06427870, 5.0000000, -3.0766044],
            [1.03420200, 5.0000000, -3.0939693],
            [1.00000000, 5.0000000, -3.0999999],
            [0.96579796, 5.0000000, -3.0939693],
            [0.93572122, 5.0000000, -3.0766044],
            [0.91339743, 5.0000000, -3.0500000],
            [0.90151924, 5.0000000, -3.0173647],
            [0.90151924, 5.0000000, -2.9826353],
            [0.91339743, 5.0000000, -2.9500000],
            [0.93572122, 5.0000000, -2.9233956],
            [0.96579796, 5.0000000, -2.9060307],
            [0.85000002, 4.8499999, -3.1500001],
            [1.15000000, 5.1500001, -2.8499999],
        ];
        let pts: Vec<Point3<f64>> = data.iter().map(|p| Point3::new(p[0], p[1], p[2])).collect();
        let fit = Msac::<Circle3Model>::new(0.03).fit(&pts, |_| true).unwrap();
        assert_eq!(fit.inliers.len(), 18);
        let c = fit.model.0;
        assert!(
            (c.center - Point3::new(1.0, 5.0, -3.0)).norm() < 1e-3,
            "{}",
            c.center
        );
        assert!((c.radius_mm - 0.1).abs() < 1e-3);
        assert!(
            c.normal.x.abs() < 1e-3
                && (c.normal.y.abs() - 1.0).abs() < 1e-3
                && c.normal.z.abs() < 1e-3
        );
        assert!(!fit.inliers.contains(&18) && !fit.inliers.contains(&19));
    }

    #[test]
    fn circle_model_and_degenerate_samples() {
        let c = Circle2Model::from_sample(&[
            &Point2::new(1.0, 0.0),
            &Point2::new(-1.0, 0.0),
            &Point2::new(0.0, 1.0),
        ])
        .unwrap();
        assert!(c.center.coords.norm() < 1e-12 && (c.radius_mm - 1.0).abs() < 1e-12);
        assert!(Circle2Model::from_sample(&[
            &Point2::new(0.0, 0.0),
            &Point2::new(1.0, 1.0),
            &Point2::new(2.0, 2.0)
        ])
        .is_none());
        let pts: Vec<_> = (0..300)
            .map(|k| {
                let a = k as f64 * 0.021;
                Point2::new(5.0 + 15.75 * a.cos(), -2.0 + 15.75 * a.sin())
            })
            .chain(
                (0..100)
                    .map(|k| Point2::new((k * 3 % 40) as f64 - 20.0, (k * 7 % 40) as f64 - 20.0)),
            )
            .collect();
        let fit = Msac::<Circle2Model>::new(0.05)
            .fit(&pts, |m| (10.0..20.0).contains(&m.radius_mm))
            .unwrap();
        assert!(
            (fit.model.center - Point2::new(5.0, -2.0)).norm() < 1e-9
                && (fit.model.radius_mm - 15.75).abs() < 1e-9
        );
    }
}
