//! Reading and writing scanner exports. [`read_cloud`] detects the format (content first,
//! extension second), dispatches to the format's reader, converts coordinates to millimetres and
//! reports what it found; [`write_cloud`] writes a cloud in the format its extension names.

pub mod atomic;
mod builder;
mod detect;
mod e57;
mod error;
mod las;
mod pairs;
mod pcd;
mod ply;
mod poses_csv;
pub mod robot_pose;
pub mod session;
mod table;
mod units;
mod xyz;

pub use atomic::{write_file, WriteError};
pub use detect::{detect_format, format_from_extension};
pub use error::{CloudError, Location};
pub use las::in_guarded_decoder;
pub use pairs::{looks_like_pairs, parse_pairs, read_pairs, PairRow, PairsError, PAIRS_HEADER};
pub use poses_csv::{parse_poses, read_poses, PosesError, POSES_HEADER, QUATERNION_TOLERANCE};
pub use session::{Position, Session, SessionError};
pub use table::TableError;
pub use units::Units;

use crate::cloud::PointCloud;
use std::fmt;
use std::fs::File;
use std::io::{BufRead, BufReader, Cursor, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// The file formats flangecal reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Stanford PLY (ascii, binary little and big endian).
    Ply,
    /// Text: XYZ, ASC, TXT, CSV, PTS.
    Xyz,
    /// ASPRS LAS 1.0–1.4.
    Las,
    /// LASzip-compressed LAS.
    Laz,
    /// PCL's PCD (ascii, binary, binary_compressed).
    Pcd,
    /// ASTM E57.
    E57,
}

impl Format {
    /// Lower-case name as used in JSON and messages.
    pub fn name(self) -> &'static str {
        match self {
            Format::Ply => "ply",
            Format::Xyz => "xyz",
            Format::Las => "las",
            Format::Laz => "laz",
            Format::Pcd => "pcd",
            Format::E57 => "e57",
        }
    }

    /// Unit of the coordinates when the user gives none: metres for E57 (its standard says so),
    /// millimetres for every format that does not define a unit.
    pub fn default_units(self) -> Units {
        match self {
            Format::E57 => Units::M,
            _ => Units::Mm,
        }
    }
}

impl std::str::FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "ply" => Ok(Format::Ply),
            "xyz" | "asc" | "txt" | "csv" | "pts" => Ok(Format::Xyz),
            "las" => Ok(Format::Las),
            "laz" => Ok(Format::Laz),
            "pcd" => Ok(Format::Pcd),
            "e57" => Ok(Format::E57),
            other => Err(format!(
                "unknown format '{other}', expected ply, xyz, las, laz, pcd or e57"
            )),
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// How to read a cloud.
#[derive(Debug, Clone)]
pub struct ReadOptions {
    /// Unit of the file's coordinates; `None` uses [`Format::default_units`].
    pub units: Option<Units>,
    /// E57 only: read just this scan (0-based) instead of every scan.
    pub scan: Option<usize>,
    /// Keep per-point attributes (intensity, colour, normals …); off saves memory and time.
    pub keep_attributes: bool,
    /// Read as this format instead of detecting it (for files with an unusual name).
    pub format: Option<Format>,
}

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            units: None,
            scan: None,
            keep_attributes: true,
            format: None,
        }
    }
}

/// What a reader found besides the points.
#[derive(Debug, Clone)]
pub struct ReadReport {
    /// The file read.
    pub path: PathBuf,
    /// Its format.
    pub format: Format,
    /// Format details: PLY/PCD encoding, LAS version and point format, E57 scan count.
    pub flavour: String,
    /// Unit the coordinates were read in (converted to mm).
    pub units: Units,
    /// True when `units` was not given by the user but assumed from the format.
    pub units_assumed: bool,
    /// Records the header declares, where the format has such a count.
    pub declared: Option<u64>,
    /// Attribute names the file offers for each point (also when not kept).
    pub attribute_names: Vec<String>,
    /// Records dropped for a NaN or infinite coordinate.
    pub dropped_non_finite: u64,
    /// Records dropped because the file marks them invalid (E57 invalid states).
    pub dropped_invalid: u64,
    /// Things a person should know (assumed units, missing z, …).
    pub warnings: Vec<String>,
}

impl ReadReport {
    /// All records dropped, for any reason.
    pub fn dropped(&self) -> u64 {
        self.dropped_non_finite + self.dropped_invalid
    }
}

/// A cloud read from a file, with the report of how it was read.
#[derive(Debug, Clone)]
pub struct LoadedCloud {
    /// Points in mm.
    pub cloud: PointCloud,
    /// What the reader found.
    pub report: ReadReport,
}

/// Settings handed to a format reader.
pub(crate) struct ReaderSettings {
    pub scale_to_mm: f64,
    pub keep_attributes: bool,
    pub scan: Option<usize>,
}

/// What a format reader returns.
pub(crate) struct FormatRead {
    pub cloud: PointCloud,
    pub flavour: String,
    pub declared: Option<u64>,
    pub attribute_names: Vec<String>,
    pub dropped_non_finite: u64,
    pub dropped_invalid: u64,
    pub warnings: Vec<String>,
}

/// A diagonal under this (in mm, with mm assumed) suggests the file is in metres.
const METRES_SUSPECT_DIAGONAL_MM: f64 = 1.0;

/// Reads the point cloud at `path`.
///
/// Errors name the file and the line, byte offset or record of the problem. Records with a
/// non-finite coordinate are dropped and counted in the report; a file with no finite point left
/// is an error.
pub fn read_cloud(path: &Path, options: &ReadOptions) -> Result<LoadedCloud, CloudError> {
    let meta = std::fs::metadata(path).map_err(|e| CloudError::io(path, e))?;
    if meta.is_dir() {
        return Err(CloudError::IsDirectory {
            path: path.to_path_buf(),
        });
    }
    let mut file = File::open(path).map_err(|e| CloudError::io(path, e))?;
    if !meta.is_file() {
        // A pipe, /dev/stdin or another stream: its length is not known up front, so it is read
        // whole into memory first.
        let mut bytes = Vec::new();
        file.read_to_end(&mut bytes)
            .map_err(|e| CloudError::io(path, e))?;
        return read_cloud_from_bytes(path, &bytes, options);
    }
    read_source(
        path,
        BufReader::with_capacity(1 << 20, file),
        meta.len(),
        options,
    )
}

/// Reads a cloud held in memory; `name` stands for the file in messages and its extension takes
/// part in format detection as a file's would.
pub fn read_cloud_from_bytes(
    name: &Path,
    bytes: &[u8],
    options: &ReadOptions,
) -> Result<LoadedCloud, CloudError> {
    read_source(
        name,
        Cursor::new(bytes.to_vec()),
        bytes.len() as u64,
        options,
    )
}

fn read_source<R: BufRead + Seek + Send + Sync + 'static>(
    path: &Path,
    mut source: R,
    len: u64,
    options: &ReadOptions,
) -> Result<LoadedCloud, CloudError> {
    if len == 0 {
        return Err(CloudError::Empty {
            path: path.to_path_buf(),
        });
    }
    let format = match options.format {
        Some(f) => f,
        None => {
            let mut head = Vec::with_capacity(4096);
            (&mut source)
                .take(4096)
                .read_to_end(&mut head)
                .map_err(|e| CloudError::io(path, e))?;
            source
                .seek(SeekFrom::Start(0))
                .map_err(|e| CloudError::io(path, e))?;
            detect_format(path, &head)?
        }
    };
    let units = options.units.unwrap_or(format.default_units());
    let settings = ReaderSettings {
        scale_to_mm: units.to_mm(),
        keep_attributes: options.keep_attributes,
        scan: options.scan,
    };
    if settings.scan.is_some() && format != Format::E57 {
        return Err(CloudError::Option {
            path: path.to_path_buf(),
            message: format!("--scan applies to E57 files only; this file is {format}"),
        });
    }
    let read = match format {
        Format::Ply => ply::read(path, source, len, &settings)?,
        Format::Xyz => xyz::read(path, source, len, &settings)?,
        Format::Las | Format::Laz => las::read(path, source, len, &settings)?,
        Format::Pcd => pcd::read(path, source, len, &settings)?,
        Format::E57 => e57::read(path, source, len, &settings)?,
    };
    let FormatRead {
        cloud,
        flavour,
        declared,
        attribute_names,
        dropped_non_finite,
        dropped_invalid,
        mut warnings,
    } = read;
    if cloud.is_empty() {
        return Err(CloudError::NoPoints {
            path: path.to_path_buf(),
            dropped: dropped_non_finite + dropped_invalid,
        });
    }
    let units_assumed = options.units.is_none();
    if units_assumed && units == Units::Mm {
        if let Some(b) = cloud.bounds() {
            if b.diagonal_mm() < METRES_SUSPECT_DIAGONAL_MM {
                warnings.push(format!(
                    "the cloud spans only {:.3} mm (bounding-box diagonal) with millimetres \
                     assumed; if the file is in metres, pass --units m",
                    b.diagonal_mm()
                ));
            }
        }
    }
    Ok(LoadedCloud {
        cloud,
        report: ReadReport {
            path: path.to_path_buf(),
            format,
            flavour,
            units,
            units_assumed,
            declared,
            attribute_names,
            dropped_non_finite,
            dropped_invalid,
            warnings,
        },
    })
}

/// How to write a cloud.
#[derive(Debug, Clone, Default)]
pub struct WriteOptions {
    /// Replace an existing file.
    pub overwrite: bool,
}

/// Writes `cloud` (coordinates in mm) to `path` in the format its extension names: PLY (binary
/// little endian, doubles), XYZ/TXT/ASC/CSV text, PCD (binary, doubles), LAS (1.2, 0.1 µm
/// resolution), LAZ, or E57 (coordinates in metres, as that standard requires). Attributes are
/// written where the format can hold them.
pub fn write_cloud(
    path: &Path,
    cloud: &PointCloud,
    options: &WriteOptions,
) -> Result<(), CloudError> {
    if !options.overwrite && path.exists() {
        return Err(WriteError::Exists {
            path: path.to_path_buf(),
        }
        .into());
    }
    let format = format_from_extension(path).ok_or_else(|| CloudError::UnknownFormat {
        path: path.to_path_buf(),
        reason: "cannot tell the output format: use one of the extensions ply, xyz, txt, asc, \
                 csv, pts, pcd, las, laz, e57"
            .into(),
    })?;
    // Encoded in memory, then written atomically: a failed write (a full disk) leaves an
    // existing file as it was.
    let bytes = match format {
        Format::Ply => ply::encode(cloud),
        Format::Xyz => xyz::encode(path, cloud),
        Format::Pcd => pcd::encode(cloud),
        Format::Las => las::encode(path, cloud, false)?,
        Format::Laz => las::encode(path, cloud, true)?,
        Format::E57 => e57::encode(path, cloud)?,
    };
    Ok(write_file(path, &bytes, options.overwrite)?)
}
