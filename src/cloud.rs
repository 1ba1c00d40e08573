//! The in-memory point cloud every stage works on: coordinates in millimetres (f64) in the frame
//! of the file they came from (the scanner frame `S` for scanner exports), plus optional per-point
//! scalar attributes (intensity, colour channels, normals …) carried along for debug output and
//! format conversion.

use nalgebra::{Point3, Vector3};

/// Largest coordinate magnitude accepted where positions are checked (mm): 100 km. Scanner and
/// robot coordinates are within a few metres of their origins; anything far beyond is a typo or
/// a unit mix-up, and numbers near f64's range overflow the sums of a fit.
pub const MAX_COORDINATE_MM: f64 = 1e8;

/// A named per-point scalar, one value per point of the owning [`PointCloud`].
#[derive(Debug, Clone, PartialEq)]
pub struct Attribute {
    /// Name as the source file spelled it (`intensity`, `red`, `nx`, …).
    pub name: String,
    /// One value per point, in the file's own unit (attributes are not rescaled).
    pub values: Vec<f64>,
}

/// Points in millimetres with optional attributes of the same length.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PointCloud {
    /// Coordinates in mm.
    pub points: Vec<Point3<f64>>,
    /// Per-point scalars; every `values` vector has `points.len()` entries.
    pub attributes: Vec<Attribute>,
}

/// Axis-aligned bounds of a cloud, in mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bounds {
    /// Smallest x, y and z (mm).
    pub min: Point3<f64>,
    /// Largest x, y and z (mm).
    pub max: Point3<f64>,
}

impl Bounds {
    /// Length of the box diagonal (mm).
    pub fn diagonal_mm(&self) -> f64 {
        (self.max - self.min).norm()
    }

    /// Centre of the box (mm).
    pub fn center(&self) -> Point3<f64> {
        nalgebra::center(&self.min, &self.max)
    }

    /// Extent along each axis (mm).
    pub fn extent(&self) -> Vector3<f64> {
        self.max - self.min
    }
}

impl PointCloud {
    /// A cloud of bare points without attributes.
    pub fn from_points(points: Vec<Point3<f64>>) -> Self {
        Self {
            points,
            attributes: Vec::new(),
        }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// True when the cloud holds no point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Bounds of the points, or `None` for an empty cloud.
    pub fn bounds(&self) -> Option<Bounds> {
        let first = *self.points.first()?;
        let (min, max) = self
            .points
            .iter()
            .fold((first, first), |(lo, hi), p| (lo.inf(p), hi.sup(p)));
        Some(Bounds { min, max })
    }

    /// The attribute with this name, if the cloud carries it.
    pub fn attribute(&self, name: &str) -> Option<&Attribute> {
        self.attributes.iter().find(|a| a.name == name)
    }

    /// Names of the attributes, in order.
    pub fn attribute_names(&self) -> Vec<String> {
        self.attributes.iter().map(|a| a.name.clone()).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_cover_all_points() {
        let cloud = PointCloud::from_points(vec![
            Point3::new(1.0, -2.0, 3.0),
            Point3::new(-1.0, 5.0, 0.5),
            Point3::new(0.0, 0.0, 9.0),
        ]);
        let b = cloud.bounds().unwrap();
        assert_eq!(b.min, Point3::new(-1.0, -2.0, 0.5));
        assert_eq!(b.max, Point3::new(1.0, 5.0, 9.0));
        assert!((b.diagonal_mm() - (4.0f64 + 49.0 + 72.25).sqrt()).abs() < 1e-12);
        assert!(PointCloud::default().bounds().is_none());
    }
}
