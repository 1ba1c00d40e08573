//! Comparing results with the simulated truth: how far a calibration puts points of the
//! measuring volume from where the true transform puts them, its rotation error, and the TCPs'
//! distances from the true ones. Used by `demo` and the accuracy tests alike.

use crate::geometry::rotation::rotation_vector;
use nalgebra::{Matrix3, Matrix4, Rotation3, Vector3, Vector4};

/// The 4 × 4 matrix of row-major `rows`.
pub fn matrix(rows: &[[f64; 4]; 4]) -> Matrix4<f64> {
    Matrix4::from_fn(|i, j| rows[i][j])
}

/// Largest distance (mm) between where `a` and `b` put the eight corners of a `volume_mm` box
/// (x × y × z) centred on the scanner axis at `working_distance_mm` (the difference of two
/// affine maps is largest at a corner).
pub fn worst_over_volume(
    a: &[[f64; 4]; 4],
    b: &[[f64; 4]; 4],
    volume_mm: [f64; 3],
    working_distance_mm: f64,
) -> f64 {
    let (a, b) = (matrix(a), matrix(b));
    (0..8)
        .map(|i| {
            let s = |bit: usize| if i >> bit & 1 == 1 { 0.5 } else { -0.5 };
            let p = Vector4::new(
                s(0) * volume_mm[0],
                s(1) * volume_mm[1],
                working_distance_mm + s(2) * volume_mm[2],
                1.0,
            );
            (a * p - b * p).xyz().norm()
        })
        .fold(0.0, f64::max)
}

/// The angle (deg) of the rotation between the rotation parts of `a` and `b`.
pub fn rotation_error_deg(a: &[[f64; 4]; 4], b: &[[f64; 4]; 4]) -> f64 {
    let r = |m: &[[f64; 4]; 4]| Rotation3::from_matrix_unchecked(Matrix3::from_fn(|i, j| m[i][j]));
    Vector3::from(rotation_vector((r(a) * r(b).inverse()).matrix()))
        .norm()
        .to_degrees()
}

/// Mean and worst distance (µm) of the `measured` TCPs (scanner frame, mm; one per position of
/// `truth`, `None` where a position gave none) from the true ones, over the positions that gave
/// a TCP; `[0, 0]` when none did.
pub fn tcp_errors_um(measured: &[Option<[f64; 3]>], truth: &super::Truth) -> [f64; 2] {
    let errs: Vec<f64> = measured
        .iter()
        .zip(&truth.positions)
        .filter_map(|(m, t)| {
            let m = nalgebra::Point3::from((*m)?);
            Some((m - nalgebra::Point3::from(t.tcp_scanner)).norm() * 1000.0)
        })
        .collect();
    let mean = errs.iter().sum::<f64>() / errs.len().max(1) as f64;
    [mean, errs.iter().copied().fold(0.0, f64::max)]
}
