//! From files to the library's inputs and back: a session manifest and its clouds become
//! measured positions and [`Correspondence`]s; a calibration becomes its document; a study's
//! input (a session, a calibration.json or a pairs CSV) becomes its pairs. With [`crate::io`]
//! this is the only part of the library that opens files.

use crate::calib::{self, CalibError, CalibSettings, Calibration, Correspondence, MIN_POSITIONS};
use crate::flange::{measure_tcp, FlangeSpec, TcpError, TcpEstimate, TcpSettings, UnknownFlange};
use crate::io::{read_cloud, CloudError, PairsError, ReadOptions, Session, SessionError};
use crate::schema::{CalibrationDoc, Document, PositionDoc, SchemaError, UncertaintyDoc};
use crate::seed::{derive_path, Stream};
use nalgebra::{Point3, Vector3};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

pub mod demo;
pub mod handeye;
mod outputs;

pub use handeye::{
    handeye_document, pose_based, run_handeye, study_samples, HandEyeRunError, PoseBasedError,
};
pub use outputs::{apply_calibration, save_debug, write_outputs, write_picture};

/// Why a session could not be measured or calibrated.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PipelineError {
    /// The manifest is bad.
    #[error(transparent)]
    Session(#[from] SessionError),
    /// A cloud could not be read.
    #[error(transparent)]
    Cloud(#[from] CloudError),
    /// A document could not be read.
    #[error(transparent)]
    Schema(#[from] SchemaError),
    /// A pairs file could not be read.
    #[error(transparent)]
    Pairs(#[from] PairsError),
    /// An output could not be written.
    #[error(transparent)]
    Write(#[from] crate::io::WriteError),
    /// A picture could not be rasterised.
    #[cfg(feature = "png")]
    #[error(transparent)]
    Raster(#[from] crate::report::raster::RasterError),
    /// A PNG was asked of a build without the png feature.
    #[error("{0}: PNG pictures need flangecal built with its png feature; write a .svg instead")]
    NoPng(PathBuf),
    /// The manifest names a flange the ISO 9409-1 table does not have.
    #[error("{path}: {problem}")]
    Flange {
        /// The manifest.
        path: PathBuf,
        /// The designation's problem.
        problem: UnknownFlange,
    },
    /// The calibration failed.
    #[error(transparent)]
    Calib(#[from] CalibError),
    /// A TCP setting is out of its range.
    #[error(transparent)]
    Settings(#[from] crate::flange::settings::BadSetting),
    /// Too few positions passed their scans' quality gates.
    #[error("{usable} of {total} positions usable, at least {needed} are needed:\n{}", .reasons.iter().map(|(n, r)| format!("  {n}: {r}")).collect::<Vec<_>>().join("\n"))]
    TooFewUsable {
        /// Positions in the session.
        total: usize,
        /// Positions whose TCP passed the gate.
        usable: usize,
        /// Positions needed.
        needed: usize,
        /// Each unusable position and why.
        reasons: Vec<(String, String)>,
    },
}

impl PipelineError {
    /// True for a measurement or check that ran and failed (exit code 1); false for bad input
    /// (exit code 2).
    pub fn is_measurement_failure(&self) -> bool {
        match self {
            PipelineError::TooFewUsable { .. } => true,
            PipelineError::Calib(e) => e.is_measurement_failure(),
            _ => false,
        }
    }
}

/// One position of a session, measured.
#[derive(Debug, Clone)]
pub struct MeasuredPosition {
    /// Its name.
    pub name: String,
    /// Its cloud as the manifest names it (relative to the manifest).
    pub cloud: PathBuf,
    /// The robot's TCP in the base frame (mm).
    pub robot_tcp_mm: Point3<f64>,
    /// The flange z axis the robot reported in the base frame (unit), when the manifest has it.
    pub robot_z_axis: Option<Vector3<f64>>,
    /// The flange's orientation the robot reported (flange → base), when the manifest has a
    /// `robot_pose`.
    pub robot_rotation: Option<nalgebra::Matrix3<f64>>,
    /// The TCP measurement, or why there is none.
    pub tcp: Result<TcpEstimate, TcpError>,
}

impl MeasuredPosition {
    /// Why the position cannot be used, if it cannot: no TCP, or its gate failed.
    pub fn unusable_reason(&self) -> Option<String> {
        match &self.tcp {
            Ok(t) if t.quality.ok => None,
            Ok(t) => Some(format!(
                "quality gate failed: {}",
                t.quality.reasons.join("; ")
            )),
            Err(e) => Some(format!("no TCP: {e}")),
        }
    }
}

/// A session with every position measured.
#[derive(Debug, Clone)]
pub struct MeasuredSession {
    /// The manifest.
    pub manifest: PathBuf,
    /// Its content.
    pub session: Session,
    /// Every position, in manifest order.
    pub positions: Vec<MeasuredPosition>,
    /// The nominal flange they were measured with (the settings', else the manifest's).
    pub flange: Option<FlangeSpec>,
}

/// The seed of the TCP measurement of session position `k`.
pub fn position_seed(seed: u64, k: usize) -> u64 {
    derive_path(seed, &[Stream::Tcp as u64, k as u64])
}

/// Reads the manifest at `path` and measures the TCP of every position in parallel (each with
/// the seed of its position, so the result does not depend on the thread count); the nominal
/// flange is `tcp`'s, or else the manifest's `flange`. `progress(done, total)` is called as
/// positions finish.
pub fn measure_session(
    manifest: &Path,
    tcp: &TcpSettings,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<MeasuredSession, PipelineError> {
    tcp.validate()?;
    let session = Session::read(manifest)?;
    let flange = match (&tcp.flange, &session.flange) {
        (Some(f), _) => Some(f.clone()),
        (None, Some(d)) => {
            Some(
                FlangeSpec::from_designation(d).map_err(|problem| PipelineError::Flange {
                    path: manifest.to_path_buf(),
                    problem,
                })?,
            )
        }
        (None, None) => None,
    };
    let tcp = &TcpSettings {
        flange,
        ..tcp.clone()
    };
    let to_mm = session.units.to_mm();
    let total = session.positions.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let positions: Vec<Result<MeasuredPosition, CloudError>> = session
        .positions
        .par_iter()
        .enumerate()
        .map(|(k, p)| {
            let cloud = read_cloud(
                &Session::cloud_path(manifest, p),
                &ReadOptions {
                    units: Some(session.units),
                    keep_attributes: false,
                    ..Default::default()
                },
            )?;
            let settings = TcpSettings {
                seed: position_seed(tcp.seed, k),
                ..tcp.clone()
            };
            let tcp = measure_tcp(&cloud.cloud.points, &settings);
            progress(
                done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1,
                total,
            );
            Ok(MeasuredPosition {
                name: p.name.clone(),
                cloud: p.cloud.clone(),
                robot_tcp_mm: Point3::from(Vector3::from(p.robot_tcp) * to_mm),
                robot_z_axis: p
                    .robot_z_axis
                    .map(Vector3::from)
                    .and_then(|z| z.try_normalize(1e-9)),
                robot_rotation: p.robot_pose.and_then(|r| r.rotation().ok()),
                tcp,
            })
        })
        .collect();
    Ok(MeasuredSession {
        manifest: manifest.to_path_buf(),
        session,
        positions: positions.into_iter().collect::<Result<_, _>>()?,
        flange: tcp.flange.clone(),
    })
}

impl MeasuredSession {
    /// The positions whose TCP passed its gate, as correspondences.
    pub fn correspondences(&self) -> Vec<Correspondence> {
        self.positions
            .iter()
            .filter(|p| p.unusable_reason().is_none())
            .filter_map(|p| {
                let t = p.tcp.as_ref().ok()?;
                Some(Correspondence {
                    name: p.name.clone(),
                    scanner: t.center,
                    robot: p.robot_tcp_mm,
                    scanner_std_mm: Some(t.center_std_mm),
                    normals: p.robot_z_axis.map(|z| [t.normal, z]),
                })
            })
            .collect()
    }

    /// Calibrates from the usable positions. Too few usable positions in a session that has
    /// enough is a failed measurement ([`PipelineError::TooFewUsable`], naming each position's
    /// reason); too few in the session is bad input.
    pub fn calibrate(&self, settings: &CalibSettings) -> Result<Calibration, PipelineError> {
        let pairs = self.correspondences();
        if pairs.len() < MIN_POSITIONS && self.positions.len() >= MIN_POSITIONS {
            return Err(PipelineError::TooFewUsable {
                total: self.positions.len(),
                usable: pairs.len(),
                needed: MIN_POSITIONS,
                reasons: self
                    .positions
                    .iter()
                    .filter_map(|p| Some((p.name.clone(), p.unusable_reason()?)))
                    .collect(),
            });
        }
        Ok(calib::calibrate(&pairs, settings)?)
    }

    /// The calibration document of `cal` (made from this session with `settings`): every
    /// position, with its residual under the calibration's transform and why it was not used.
    pub fn document(&self, cal: &Calibration, settings: &CalibSettings) -> CalibrationDoc {
        let fits: std::collections::HashMap<&str, &calib::PairFit> =
            cal.pairs.iter().map(|f| (f.name.as_str(), f)).collect();
        let positions = self
            .positions
            .iter()
            .map(|p| {
                let center = p.tcp.as_ref().ok().map(|t| t.center);
                let fit = fits.get(p.name.as_str());
                let reason = p.unusable_reason().or_else(|| {
                    fit.and_then(|f| f.excluded).map(|e| {
                        format!(
                            "residual {:.3} mm ({:.3} mm left out) exceeds {:.3} mm ({} × the {:.3} mm repeatability × √3)",
                            e.residual_mm,
                            e.left_out_residual_mm,
                            e.limit_mm,
                            settings.outlier_factor,
                            settings.robot_repeatability_mm
                        )
                    })
                });
                PositionDoc {
                    name: p.name.clone(),
                    cloud: p.cloud.clone(),
                    tcp_scanner: center.map(|c| c.into()),
                    tcp_robot: p.robot_tcp_mm.into(),
                    residual_mm: center.map(|c| (p.robot_tcp_mm - cal.mapping.apply(&c)).into()),
                    normal_residual_deg: fit.and_then(|f| f.normal_residual_deg),
                    used: reason.is_none(),
                    reason,
                }
            })
            .collect();
        calibration_document(&self.manifest, cal, positions)
    }
}

/// The document of `cal` with `positions` (every position of its input).
pub fn calibration_document(
    input: &Path,
    cal: &Calibration,
    positions: Vec<PositionDoc>,
) -> CalibrationDoc {
    let u = &cal.uncertainty;
    CalibrationDoc {
        schema: CalibrationDoc::schema(),
        session: input.to_path_buf(),
        scanner_to_base: cal.transform.to_rows(),
        model: cal.mapping.name,
        mapping: Some(cal.mapping.clone()),
        models: cal.models.clone(),
        orientation: cal.orientation.clone(),
        scale: cal.transform.scale,
        scale_ppm: (cal.transform.scale - 1.0) * 1e6,
        rmse_mm: cal.rmse_mm,
        positions,
        spread_mm: cal.spread_mm,
        uncertainty: UncertaintyDoc {
            translation_mm: u.translation_mm.map(Into::into),
            rotation_deg: u.rotation_deg.map(Into::into),
            point_mm: u.point_mm.map(Into::into),
            point_scanner: u.point_scanner.into(),
            resamples: u.resamples,
            note: u.note.clone(),
        },
        warnings: cal.warnings.clone(),
        pose_based: None,
    }
}

/// What a study's input is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StudyInput {
    /// A session manifest: its TCPs are measured and calibrated first.
    Session,
    /// A calibration.json: its used positions.
    Calibration,
    /// A pairs CSV `name,sx,sy,sz,rx,ry,rz`.
    Pairs,
}

/// The kind of the study input at `path`: `.json` is a calibration document, a `.csv` whose
/// first line is the pairs header is a pairs file, anything else a session manifest.
pub fn study_input_kind(path: &Path) -> Result<StudyInput, PipelineError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    Ok(match ext.as_str() {
        "json" => StudyInput::Calibration,
        "csv" => {
            // Only up to the first line that is not blank or a comment: its header decides.
            use std::io::BufRead;
            let file = std::fs::File::open(path).map_err(|cause| SessionError::Io {
                path: path.to_path_buf(),
                cause,
            })?;
            let first = std::io::BufReader::new(file)
                .lines()
                .map_while(Result::ok)
                .find(|l| !l.trim().is_empty() && !l.trim().starts_with('#'));
            if first.as_deref().is_some_and(crate::io::looks_like_pairs) {
                StudyInput::Pairs
            } else {
                StudyInput::Session
            }
        }
        _ => StudyInput::Session,
    })
}

/// The pairs a study of `path` works on: a calibration document's used positions, a pairs
/// file's rows, or a session's positions used by its calibration (made with `tcp` and `cal`).
pub fn study_pairs(
    path: &Path,
    tcp: &TcpSettings,
    cal: &CalibSettings,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Vec<Correspondence>, PipelineError> {
    match study_input_kind(path)? {
        StudyInput::Calibration => {
            let doc: CalibrationDoc = crate::schema::read(path)?;
            Ok(doc.used_pairs(path)?)
        }
        StudyInput::Pairs => Ok(crate::io::read_pairs(path)?
            .into_iter()
            .map(|r| Correspondence::new(r.name, r.scanner, r.robot))
            .collect()),
        StudyInput::Session => {
            let measured = measure_session(path, tcp, progress)?;
            let calibration = measured.calibrate(cal)?;
            let pairs = measured.correspondences();
            Ok(pairs
                .into_iter()
                .zip(&calibration.pairs)
                .filter(|(_, f)| f.used())
                .map(|(p, _)| p)
                .collect())
        }
    }
}

impl MeasuredSession {
    /// The report's section of one picture per position (failed and excluded ones first) for
    /// the calibration document `doc` made from this session.
    pub fn pictures(&self, doc: &CalibrationDoc) -> crate::report::Section {
        let items: Vec<crate::report::Pictured> = self
            .positions
            .iter()
            .zip(&doc.positions)
            .map(|(p, d)| crate::report::Pictured {
                name: &p.name,
                file: p.cloud.display().to_string(),
                measured: p.tcp.as_ref().map_err(|e| e.to_string()),
                excluded: d
                    .reason
                    .as_deref()
                    .filter(|_| p.unusable_reason().is_none()),
            })
            .collect();
        crate::report::pictures_section(
            "Positions: what each scan showed",
            &items,
            self.flange.as_ref().map(|f| f.centring_radius_mm()),
        )
    }

    /// Each measured position's edge points against its fitted circle, for the report.
    pub fn edge_profiles(&self) -> Vec<crate::report::EdgeProfile> {
        self.positions
            .iter()
            .filter_map(|p| {
                let t = p.tcp.as_ref().ok()?;
                let c = t.debug.circle?;
                Some(crate::report::EdgeProfile {
                    name: p.name.clone(),
                    residuals: crate::flange::edge::radial_residuals(&t.debug.ring, &c),
                    radius_mm: c.radius_mm,
                })
            })
            .collect()
    }
}

/// Reads the clouds at `paths` for a ring check, calling `warnings` with each reader's
/// warnings: (name as given, cloud) per path.
pub fn read_clouds(
    paths: &[PathBuf],
    read: &ReadOptions,
    warnings: &dyn Fn(&[String]),
) -> Result<Vec<(String, crate::PointCloud)>, PipelineError> {
    paths
        .iter()
        .map(|p| {
            let loaded = read_cloud(p, read)?;
            warnings(&loaded.report.warnings);
            Ok((p.display().to_string(), loaded.cloud))
        })
        .collect()
}
