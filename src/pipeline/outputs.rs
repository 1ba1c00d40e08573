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
    create_dir(dir)?;
    for (name, text) in &documents {
        write_file(&dir.join(name), text.as_bytes(), true)?;
    }
    Ok(())
}

/// Writes the picture `svg` to `path`: as a PNG at twice the SVG's size when `path` ends in
/// `.png`, else as the SVG; an existing file is replaced only when `overwrite`. Returns what a
/// person should know (a PNG without text for want of a font).
pub fn write_picture(
    path: &Path,
    svg: String,
    overwrite: bool,
) -> Result<Vec<String>, PipelineError> {
    let png = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    let (bytes, warnings) = if png {
        png_of(path, &svg)?
    } else {
        (svg.into_bytes(), Vec::new())
    };
    write_file(path, &bytes, overwrite)?;
    Ok(warnings)
}

/// The PNG of `svg` at twice its size, and a warning when the system has no font for its text.
#[cfg(feature = "png")]
fn png_of(path: &Path, svg: &str) -> Result<(Vec<u8>, Vec<String>), PipelineError> {
    use crate::report::raster;
    let warnings = if raster::has_fonts() {
        Vec::new()
    } else {
        vec![format!(
            "no system font found: {} has no text (an SVG would have it)",
            path.display()
        )]
    };
    Ok((raster::svg_to_png(svg, 2.0)?, warnings))
}

/// Without the png feature: the error that says so.
#[cfg(not(feature = "png"))]
fn png_of(path: &Path, _svg: &str) -> Result<(Vec<u8>, Vec<String>), PipelineError> {
    Err(PipelineError::NoPng(path.to_path_buf()))
}

/// Maps the cloud `input` (scanner frame, read with `read`) into the robot base frame with the
/// calibration document at `calibration` (its model complete) and writes it to `output`
/// (format from its extension; attributes kept); `output` is replaced only when `overwrite`.
pub fn apply_calibration(
    calibration: &Path,
    input: &Path,
    output: &Path,
    read: &crate::io::ReadOptions,
    overwrite: bool,
) -> Result<crate::schema::ApplyDoc, PipelineError> {
    use crate::schema::Document as _;
    let doc: crate::schema::CalibrationDoc = crate::schema::read(calibration)?;
    let mapping = doc.mapping_or_rigid(calibration)?;
    let mut loaded = crate::io::read_cloud(input, read)?;
    let outside = loaded
        .cloud
        .points
        .iter()
        .filter(|p| !mapping.covers(p, 0.0))
        .count();
    for p in &mut loaded.cloud.points {
        *p = mapping.apply(p);
    }
    write_cloud(output, &loaded.cloud, &WriteOptions { overwrite })?;
    let points = loaded.cloud.points.len();
    let mut warnings = loaded.report.warnings;
    if outside > 0 {
        warnings.push(format!(
            "{outside} of {points} points lie outside the box of the positions the {} model was fitted to: it is extrapolated there",
            mapping.name.name()
        ));
    }
    Ok(crate::schema::ApplyDoc {
        schema: crate::schema::ApplyDoc::schema(),
        calibration: calibration.to_path_buf(),
        input: input.to_path_buf(),
        output: output.to_path_buf(),
        model: mapping.name,
        points,
        outside,
        warnings,
    })
}

/// Creates the folder `dir` and its parents; a failure names it.
fn create_dir(dir: &Path) -> Result<(), WriteError> {
    std::fs::create_dir_all(dir).map_err(|cause| WriteError::Io {
        path: dir.to_path_buf(),
        cause,
    })
}

/// Points drawn along a debug circle.
const CIRCLE_POINTS: usize = 720;

/// Writes the face inliers, the edge points and the fitted circle (720 points on it and its
/// centre) of a TCP measurement as `face_inliers.ply`, `ring_points.ply` and `circle.ply` into
/// `dir` (scanner frame, mm), creating it; existing files are replaced only when `overwrite`.
pub fn save_debug(dir: &Path, debug: &TcpDebug, overwrite: bool) -> Result<(), PipelineError> {
    create_dir(dir)?;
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
