//! Crops (keep a box or a sphere) and voxel thinning (one point per voxel, the first in order).

use nalgebra::Point3;
use std::collections::HashSet;

/// A region to keep (scanner frame, mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Crop {
    /// Axis-aligned box between `min` and `max`.
    Box {
        /// Lower corner.
        min: Point3<f64>,
        /// Upper corner.
        max: Point3<f64>,
    },
    /// Ball of `radius_mm` about `center`.
    Sphere {
        /// Centre.
        center: Point3<f64>,
        /// Radius (mm).
        radius_mm: f64,
    },
}

impl Crop {
    /// True when `p` lies in the region.
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        match self {
            Crop::Box { min, max } => (0..3).all(|k| p[k] >= min[k] && p[k] <= max[k]),
            Crop::Sphere { center, radius_mm } => {
                (p - center).norm_squared() <= radius_mm * radius_mm
            }
        }
    }
}

impl std::str::FromStr for Crop {
    type Err = String;

    /// A sphere "x,y,z,r" (mm, scanner frame; r > 0).
    fn from_str(s: &str) -> Result<Crop, String> {
        let v: Vec<f64> = s
            .split(',')
            .map(|t| t.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .ok()
            .filter(|v: &Vec<f64>| v.len() == 4 && v.iter().all(|x| x.is_finite()))
            .ok_or_else(|| format!("expected 4 comma-separated numbers x,y,z,r, found '{s}'"))?;
        if v[3] <= 0.0 {
            return Err(format!("the radius must be positive, found {}", v[3]));
        }
        Ok(Crop::Sphere {
            center: Point3::new(v[0], v[1], v[2]),
            radius_mm: v[3],
        })
    }
}

/// Indices of one point per `voxel_mm` cube, the first of each in input order.
pub fn voxel_thin(points: &[Point3<f64>], voxel_mm: f64) -> Vec<usize> {
    let mut seen = HashSet::with_capacity(points.len() / 4);
    (0..points.len())
        .filter(|&i| {
            let p = points[i];
            seen.insert((
                (p.x / voxel_mm).floor() as i64,
                (p.y / voxel_mm).floor() as i64,
                (p.z / voxel_mm).floor() as i64,
            ))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crop_and_thin() {
        let pts: Vec<_> = (0..100)
            .map(|k| Point3::new(k as f64 * 0.1, 0.0, 0.0))
            .collect();
        let b = Crop::Box {
            min: Point3::new(1.0, -1.0, -1.0),
            max: Point3::new(2.0, 1.0, 1.0),
        };
        assert_eq!(pts.iter().filter(|p| b.contains(p)).count(), 11);
        let s = Crop::Sphere {
            center: Point3::origin(),
            radius_mm: 0.55,
        };
        assert_eq!(pts.iter().filter(|p| s.contains(p)).count(), 6);
        assert_eq!(voxel_thin(&pts, 1.0).len(), 10);
    }

    #[test]
    fn a_sphere_reads_from_its_text_form_and_bad_text_is_refused() {
        let c: Crop = "1, 2.5,-3,4".parse().unwrap();
        assert_eq!(
            c,
            Crop::Sphere {
                center: Point3::new(1.0, 2.5, -3.0),
                radius_mm: 4.0
            }
        );
        for bad in [
            "1,2,3",
            "1,2,3,4,5",
            "1,2,x,4",
            "1,2,3,0",
            "1,2,3,-1",
            "nan,0,0,1",
        ] {
            assert!(bad.parse::<Crop>().is_err(), "{bad}");
        }
    }
}
