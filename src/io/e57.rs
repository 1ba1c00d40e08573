//! ASTM E57 through the `e57` crate. Reads every scan (or the one `--scan N` names) with its
//! pose applied, spherical records converted to Cartesian, and records the file marks invalid
//! dropped and counted. E57 coordinates are metres by the standard, so that is the default unit.
//! Writes one scan of double x, y, z in metres.

use super::builder::CloudBuilder;
use super::{CloudError, FormatRead, Location, ReaderSettings};
use crate::cloud::PointCloud;
use e57::{CartesianCoordinate, RecordName};
use std::path::Path;

fn library_error(path: &Path, e: impl std::fmt::Display) -> CloudError {
    CloudError::Library {
        path: path.to_path_buf(),
        format: "E57",
        message: e.to_string(),
    }
}

/// Reads an E57 file (see the module docs).
pub(crate) fn read<R: std::io::Read + std::io::Seek>(
    path: &Path,
    source: R,
    file_len: u64,
    settings: &ReaderSettings,
) -> Result<FormatRead, CloudError> {
    let mut reader = e57::E57Reader::new(source).map_err(|e| library_error(path, e))?;
    let all = reader.pointclouds();
    let scans: Vec<(usize, e57::PointCloud)> = match settings.scan {
        Some(k) if k >= all.len() => {
            return Err(CloudError::Option {
                path: path.to_path_buf(),
                message: format!(
                    "--scan {k} asked for, but the file holds {} scans (0 to {})",
                    all.len(),
                    all.len().saturating_sub(1)
                ),
            })
        }
        Some(k) => vec![(k, all[k].clone())],
        None => all.iter().cloned().enumerate().collect(),
    };
    let has = |name: RecordName| {
        scans
            .iter()
            .any(|(_, pc)| pc.prototype.iter().any(|r| r.name == name))
    };
    let with_intensity = has(RecordName::Intensity);
    let with_color = has(RecordName::ColorRed);
    let mut attribute_names = Vec::new();
    if with_intensity {
        attribute_names.push("intensity".to_string());
    }
    if with_color {
        attribute_names.extend(["red".to_string(), "green".into(), "blue".into()]);
    }
    let declared: u64 = scans.iter().map(|(_, pc)| pc.records).sum();
    // Every record takes at least a few bits in the file, so its size bounds the capacity.
    let capacity = declared.min(file_len.saturating_mul(8)).min(1 << 26) as usize;
    let mut builder = CloudBuilder::new(
        settings.scale_to_mm,
        &attribute_names,
        settings.keep_attributes,
        capacity,
    );
    let mut dropped_invalid = 0u64;
    let mut record = 0u64;
    for (index, pc) in &scans {
        let mut it = reader
            .pointcloud_simple(pc)
            .map_err(|e| library_error(path, e))?;
        it.apply_pose(true);
        it.spherical_to_cartesian(true);
        it.intensity_to_color(false);
        it.normalize_intensity(false);
        it.normalize_color(false);
        for p in it {
            let p = p.map_err(|e| {
                CloudError::parse(
                    path,
                    Location::Record(record),
                    format!("a readable point record of scan {index}"),
                    e.to_string(),
                )
            })?;
            record += 1;
            let CartesianCoordinate::Valid { x, y, z } = p.cartesian else {
                dropped_invalid += 1;
                continue;
            };
            let mut extra = [f64::NAN; 4];
            let mut k = 0;
            if with_intensity {
                extra[0] = p.intensity.map_or(f64::NAN, f64::from);
                k = 1;
            }
            if with_color {
                if let Some(c) = &p.color {
                    extra[k..k + 3].copy_from_slice(&[c.red as f64, c.green as f64, c.blue as f64]);
                }
                k += 3;
            }
            builder.push(x, y, z, extra[..k].iter().copied());
        }
    }
    let (cloud, dropped_non_finite) = builder.finish();
    Ok(FormatRead {
        cloud,
        flavour: format!("E57, {} of {} scans", scans.len(), all.len()),
        declared: Some(declared),
        attribute_names,
        dropped_non_finite,
        dropped_invalid,
        warnings: Vec::new(),
    })
}

/// A GUID derived from the content (FNV-1a of the coordinates), so the same cloud gives the same
/// file byte for byte.
fn content_guid(cloud: &PointCloud) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in &cloud.points {
        for v in [p.x, p.y, p.z] {
            for b in v.to_le_bytes() {
                h ^= b as u64;
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
    }
    format!(
        "{{{:08x}-{:04x}-4{:03x}-8{:03x}-{:012x}}}",
        h >> 32,
        (h >> 16) & 0xffff,
        h & 0xfff,
        (h >> 52) & 0xfff,
        h & 0xffff_ffff_ffff
    )
}

/// Writes `cloud` (mm) as an E57 file with one scan of double coordinates in metres.
/// `cloud` as E57 (cartesian doubles in metres, as the standard requires), encoded in memory.
pub(crate) fn encode(path: &Path, cloud: &PointCloud) -> Result<Vec<u8>, CloudError> {
    let err = |e: e57::Error| library_error(path, e);
    let guid = content_guid(cloud);
    let mut buffer = std::io::Cursor::new(Vec::new());
    let mut writer = e57::E57Writer::new(&mut buffer, &guid).map_err(err)?;
    let prototype = vec![
        e57::Record::CARTESIAN_X_F64,
        e57::Record::CARTESIAN_Y_F64,
        e57::Record::CARTESIAN_Z_F64,
    ];
    let mut pc = writer
        .add_pointcloud(&format!("{guid}-scan0"), prototype)
        .map_err(err)?;
    pc.set_name(Some("flangecal".into()));
    for p in &cloud.points {
        pc.add_point(vec![
            e57::RecordValue::Double(p.x / 1000.0),
            e57::RecordValue::Double(p.y / 1000.0),
            e57::RecordValue::Double(p.z / 1000.0),
        ])
        .map_err(err)?;
    }
    pc.finalize().map_err(err)?;
    writer.finalize().map_err(err)?;
    drop(writer);
    Ok(buffer.into_inner())
}
