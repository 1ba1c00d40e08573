//! Writing what a command produced: JSON documents with a report into a folder, and a TCP
//! measurement's debug clouds.

use super::PipelineError;
use crate::flange::tcp::TcpDebug;
use crate::io::{write_cloud, write_file, WriteError, WriteOptions};
use crate::report::Report;
use crate::PointCloud;
use nalgebra::Point3;
use std::path::Path;

/// Writes the JSON `documents` (file name, text) and the files of `report` (report.md,
/// report.html, the charts' SVGs for the Markdown) into `dir`, creating it. Unless `overwrite`,
/// refuses before writing anything when one of the files exists.
pub fn write_outputs(
    dir: &Path,
    mut documents: Vec<(String, String)>,
    report: &Report,
    overwrite: bool,
) -> Result<(), PipelineError> {
    documents.extend(report.files());
    if !overwrite {
        if let Some((name, _)) = documents.iter().find(|(n, _)| dir.join(n).exists()) {
            return Err(WriteError::Exists {
                path: dir.join(name),
            }
            .into());
        }
    }
    std::fs::create_dir_all(dir).map_err(|cause| WriteError::Io {
        path: dir.to_path_buf(),
        cause,
    })?;
    for (name, text) in &documents {
        write_file(&dir.join(name), text.as_bytes(), true)?;
    }
    Ok(())
}

/// Points drawn along a debug circle.
const CIRCLE_POINTS: usize = 720;

/// Writes the face inliers, the edge points and the fitted circle (720 points on it and its
/// centre) of a TCP measurement as `face_inliers.ply`, `ring_points.ply` and `circle.ply` into
/// `dir` (scanner frame, mm), creating it; existing files are replaced only when `overwrite`.
pub fn save_debug(dir: &Path, debug: &TcpDebug, overwrite: bool) -> Result<(), PipelineError> {
    std::fs::create_dir_all(dir).map_err(|cause| WriteError::Io {
        path: dir.to_path_buf(),
        cause,
    })?;
    let opts = WriteOptions { overwrite };
    let write = |name: &str, points: Vec<Point3<f64>>| {
        write_cloud(&dir.join(name), &PointCloud::from_points(points), &opts)
    };
    write("face_inliers.ply", debug.face.clone())?;
    write("ring_points.ply", debug.ring.clone())?;
    if let Some(c) = debug.circle {
        let (e1, e2) = crate::geometry::Plane::through(&c.center, &c.normal).basis();
        let mut circle: Vec<Point3<f64>> = (0..CIRCLE_POINTS)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / CIRCLE_POINTS as f64;
                c.center + (e1 * a.cos() + e2 * a.sin()) * c.radius_mm
            })
            .collect();
        circle.push(c.center);
        write("circle.ply", circle)?;
    }
    Ok(())
}
