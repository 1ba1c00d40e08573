//! Simulated sessions: a scanner pose in the robot base, N part positions spread over the
//! measuring volume, one scan each, and the files a real session has (clouds, `session.toml`)
//! plus `truth.json` with everything the tests compare against. Same settings and seed, same
//! files byte for byte.

use super::parts::{background_plane, facing_pose, FlangeModel, RingModel, Scene, Slots};
use super::scanner::{scan, ScanStats, ScannerModel};
use crate::io::{
    write_cloud, CloudError, Format, Position, Session, SessionError, Units, WriteOptions,
};
use crate::seed::{derive_path, Stream};
use nalgebra::{Isometry3, Point3, Rotation3, Translation3, Unit, UnitQuaternion, Vector3};
use rand::seq::SliceRandom;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// What is being scanned. (One per session: the flange's larger size costs nothing, and boxing
/// it would only complicate every caller.)
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub enum Part {
    /// A robot flange at each position, reported by the robot.
    Flange(FlangeModel),
    /// A setting ring on a table at each position.
    Ring(RingModel),
}

/// A smooth systematic error of the robot's reported TCP, for compensation studies.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
#[serde(tag = "model", rename_all = "lowercase", deny_unknown_fields)]
pub enum RobotError {
    /// None.
    None,
    /// Deflection growing with the square of the horizontal reach: the reported z is too high
    /// by `mm_at_1m` × (reach / 1 m)² (the arm sags, the controller does not know it).
    Sag {
        /// Error at 1 m reach (mm).
        mm_at_1m: f64,
    },
    /// An affine error field: error = `matrix` · p + `offset_mm` (matrix unitless, e.g. 1e-4 for
    /// 0.1 mm per metre; p the true TCP in the base frame, mm).
    Affine {
        /// Row-major 3 × 3 gain.
        matrix: [[f64; 3]; 3],
        /// Constant part (mm).
        offset_mm: [f64; 3],
    },
}

impl RobotError {
    /// Parses `none`, `sag` (0.1 mm at 1 m), `sag:0.25`, or the path of a TOML file holding
    /// `model = "sag"` with `mm_at_1m`, or `model = "affine"` with `matrix` and `offset_mm`.
    pub fn parse(s: &str) -> Result<RobotError, String> {
        let path = Path::new(s);
        if path.is_file() {
            let text = std::fs::read_to_string(path).map_err(|e| format!("{s}: {e}"))?;
            let model: RobotError = toml::from_str(&text)
                .map_err(|e| format!("{s}: {}", e.to_string().trim_end().replace('\n', " ")))?;
            let finite = match model {
                RobotError::None => true,
                RobotError::Sag { mm_at_1m } => mm_at_1m.is_finite(),
                RobotError::Affine { matrix, offset_mm } => matrix
                    .iter()
                    .flatten()
                    .chain(&offset_mm)
                    .all(|v| v.is_finite()),
            };
            return if finite {
                Ok(model)
            } else {
                Err(format!(
                    "{s}: every number of the robot error model must be finite"
                ))
            };
        }
        match s.split_once(':') {
            None if s == "none" => Ok(RobotError::None),
            None if s == "sag" => Ok(RobotError::Sag { mm_at_1m: 0.1 }),
            Some(("sag", v)) => v
                .parse()
                .map(|mm_at_1m| RobotError::Sag { mm_at_1m })
                .map_err(|_| format!("expected sag:<mm at 1 m reach>, found '{s}'")),
            _ => Err(format!(
                "unknown robot error model '{s}': expected none, sag, sag:<mm at 1 m> or a TOML file"
            )),
        }
    }

    /// The error (mm, base frame) at true TCP `p` (base frame, mm).
    pub fn at(&self, p: &Point3<f64>) -> Vector3<f64> {
        match *self {
            RobotError::None => Vector3::zeros(),
            RobotError::Sag { mm_at_1m } => {
                Vector3::new(0.0, 0.0, mm_at_1m * (p.x * p.x + p.y * p.y) / 1.0e6)
            }
            RobotError::Affine { matrix, offset_mm } => {
                nalgebra::Matrix3::from_fn(|r, c| matrix[r][c]) * p.coords
                    + Vector3::from(offset_mm)
            }
        }
    }
}

/// Everything that defines a simulated session.
#[derive(Debug, Clone)]
pub struct SessionSpec {
    /// The part.
    pub part: Part,
    /// Number of positions.
    pub positions: usize,
    /// The sensor.
    pub scanner: ScannerModel,
    /// Largest tilt of the part's face away from the scanner's axis (deg).
    pub tilt_deg: f64,
    /// Robot repeatability: σ of the reported TCP per axis (mm).
    pub robot_noise_mm: f64,
    /// σ per axis of a small random rotation of the reported flange z axis (deg): the robot's
    /// orientation repeatability. 0: the exact axis.
    pub robot_axis_noise_deg: f64,
    /// Systematic robot error.
    pub robot_error: RobotError,
    /// A background plane (table or wall) behind the flange, larger than the face.
    pub background: bool,
    /// Format of the written clouds.
    pub format: Format,
    /// What the export does to each scan before it is written.
    pub export: Export,
    /// Seed of every random choice.
    pub seed: u64,
}

/// What a scanner's export software does to a scan before writing it, as real exports show.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct Export {
    /// Keep only the points within this distance (mm) of the part's face plane and within
    /// 1 mm outside its outer radius: a face-only export as plane segmentation leaves it (no
    /// hole bottom, no wall, no wrist).
    pub face_only_mm: Option<f64>,
    /// Resample to one point (the centroid) per cube of this size (mm): no pixel lattice left.
    pub resample_mm: Option<f64>,
    /// Write the points in a random order.
    pub shuffle: bool,
}

impl Export {
    /// Applies the export to `points` of a part whose face frame is `pose` (face plane z = 0,
    /// outer radius `outer_radius_mm`); `seed` orders a shuffle.
    pub fn apply(
        &self,
        mut points: Vec<Point3<f64>>,
        pose: &Isometry3<f64>,
        outer_radius_mm: f64,
        seed: u64,
    ) -> Vec<Point3<f64>> {
        if let Some(band) = self.face_only_mm {
            let inv = pose.inverse();
            points.retain(|p| {
                let q = inv * p;
                q.z.abs() <= band && q.x.hypot(q.y) <= outer_radius_mm + 1.0
            });
        }
        if let Some(cube) = self.resample_mm {
            let mut cells: std::collections::BTreeMap<(i64, i64, i64), (Vector3<f64>, usize)> =
                std::collections::BTreeMap::new();
            for p in &points {
                let key = (
                    (p.x / cube).floor() as i64,
                    (p.y / cube).floor() as i64,
                    (p.z / cube).floor() as i64,
                );
                let e = cells.entry(key).or_insert((Vector3::zeros(), 0));
                e.0 += p.coords;
                e.1 += 1;
            }
            points = cells
                .values()
                .map(|(sum, n)| Point3::from(sum / *n as f64))
                .collect();
        }
        if self.shuffle {
            points.shuffle(&mut ChaCha8Rng::seed_from_u64(seed));
        }
        points
    }
}

/// One position as simulated.
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct TruthPosition {
    /// Name (`p01` …).
    pub name: String,
    /// Cloud file, relative to the session folder.
    pub cloud: String,
    /// True TCP (flange face centre, or ring top-face centre) in the scanner frame (mm).
    pub tcp_scanner: [f64; 3],
    /// True TCP in the robot base frame (mm); flange sessions only.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tcp_base: Option<[f64; 3]>,
    /// What the robot reports (true + repeatability noise + systematic error), base frame (mm).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tcp_robot_reported: Option<[f64; 3]>,
    /// Face normal (towards the scanner side, out of the face) in the scanner frame.
    pub normal_scanner: [f64; 3],
    /// The part's own x axis in the scanner frame (flange sessions: the direction the bolt-hole
    /// pattern is laid out from).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x_axis_scanner: Option<[f64; 3]>,
    /// Tilt of the face from facing the scanner straight on (deg).
    pub tilt_deg: f64,
    /// Points in the cloud.
    pub points: usize,
    /// What the sensor did.
    pub stats: ScanStats,
}

/// The ground truth of a session (`truth.json`, schema `flangecal.truth/1`).
#[derive(Debug, Clone, Serialize, serde::Deserialize)]
pub struct Truth {
    /// `flangecal.truth/1`.
    pub schema: String,
    /// `flange` or `ring`.
    pub kind: String,
    /// Flange designation, for flange sessions.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub flange: Option<String>,
    /// True scanner_to_base (4×4 row-major), flange sessions.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scanner_to_base: Option<[[f64; 4]; 4]>,
    /// Radius of the true edge circle the pipeline should find (mm): the centring-hole edge of
    /// a flange, the bore edge of a ring.
    pub inner_radius: f64,
    /// The positions.
    pub positions: Vec<TruthPosition>,
    /// Every setting, and the seed.
    pub settings: TruthSettings,
}

/// Every setting a session was simulated with (`truth.json`'s `settings`).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct TruthSettings {
    /// The part scanned.
    pub part: PartSettings,
    /// Positions.
    pub positions: usize,
    /// The sensor.
    pub scanner: ScannerModel,
    /// Largest tilt of the face away from the scanner axis (deg).
    pub tilt_deg: f64,
    /// σ of the reported robot TCP per axis (mm).
    pub robot_noise_mm: f64,
    /// σ per axis of the reported flange z axis's rotation (deg); left out when 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub robot_axis_noise_deg: f64,
    /// The robot's systematic error.
    pub robot_error: RobotError,
    /// A background plane behind the part.
    pub background: bool,
    /// Format of the clouds.
    pub format: String,
    /// What the export software did.
    pub export: Export,
    /// The seed of everything.
    pub seed: u64,
    /// flangecal's version.
    pub version: String,
}

/// The part of [`TruthSettings`] (mm, degrees).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum PartSettings {
    /// A robot flange.
    Flange {
        /// Its ISO 9409-1 designation.
        flange: String,
        /// 45° chamfer width at the centring-hole edge (mm).
        chamfer_mm: f64,
        /// Rounded edge radius (mm).
        round_mm: f64,
        /// Extra cut-outs: count, diameter and pitch radius (mm).
        extra_holes: Option<(usize, f64, f64)>,
        /// Radial slots in the face.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        slots: Option<Slots>,
        /// The wrist behind the flange.
        wrist: bool,
        /// Depth of the shoulder behind the face (mm).
        shoulder_depth_mm: f64,
        /// A cable of this radius across the face (mm).
        cable_radius_mm: Option<f64>,
        /// The face sector hidden behind a plate, from and to (deg).
        occluded_sector_deg: Option<[f64; 2]>,
    },
    /// A setting ring.
    Ring {
        /// Bore diameter (mm).
        bore_diameter_mm: f64,
        /// Outer diameter (mm).
        outer_diameter_mm: f64,
        /// Width (mm).
        width_mm: f64,
    },
}

/// Errors of writing a session.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// The output folder exists and is not empty.
    #[error("{0}: exists and is not empty; pass --force to write into it")]
    NotEmpty(PathBuf),
    /// A setting is out of range.
    #[error("{0}")]
    Setting(String),
    /// Writing a cloud failed.
    #[error(transparent)]
    Cloud(#[from] CloudError),
    /// Writing the manifest failed.
    #[error(transparent)]
    Session(#[from] SessionError),
    /// Writing a file failed.
    #[error(transparent)]
    Write(#[from] crate::io::WriteError),
    /// Creating the output folder failed.
    #[error("{path}: cannot create the folder: {cause}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        cause: std::io::Error,
    },
}

fn arr(p: &Point3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}

/// The scanner's pose in the robot base: mounted up and to the side, looking down at the
/// workspace, with a seeded few degrees of variation so no test relies on round numbers.
fn scanner_to_base(rng: &mut ChaCha8Rng, working_distance_mm: f64) -> Isometry3<f64> {
    let target = Vector3::new(550.0, 0.0, 300.0)
        + Vector3::new(
            rng.random_range(-40.0..40.0),
            rng.random_range(-40.0..40.0),
            rng.random_range(-20.0..20.0),
        );
    let view = Vector3::new(-0.55, 0.35, -0.75).normalize()
        + Vector3::new(
            rng.random_range(-0.05..0.05),
            rng.random_range(-0.05..0.05),
            0.0,
        );
    let z = view.normalize();
    let x = Vector3::z().cross(&z).normalize();
    let y = z.cross(&x);
    let roll =
        UnitQuaternion::from_axis_angle(&Unit::new_normalize(z), rng.random_range(-0.5..0.5));
    let r =
        roll * UnitQuaternion::from_rotation_matrix(&Rotation3::from_basis_unchecked(&[x, y, z]));
    let origin = target - z * working_distance_mm;
    Isometry3::from_parts(Translation3::from(origin), r)
}

/// Stratified positions (a Latin hypercube) over the usable part of the measuring volume, each
/// facing the scanner with a tilt up to `tilt_deg` about a random axis and a random spin.
fn part_poses(
    rng: &mut ChaCha8Rng,
    n: usize,
    scanner: &ScannerModel,
    part_radius_mm: f64,
    tilt_deg: f64,
) -> Vec<(Isometry3<f64>, f64)> {
    let [vx, vy, vz] = scanner.volume_mm;
    let half = [
        (vx / 2.0 - part_radius_mm - 5.0).max(0.0),
        (vy / 2.0 - part_radius_mm - 5.0).max(0.0),
        // In depth the face spans only ±R·sin(tilt): use the rest of the volume, which
        // conditions the calibration's rotation better than a shallow slab.
        (vz / 2.0 - part_radius_mm * tilt_deg.to_radians().sin() - 5.0).max(0.0),
    ];
    let mut strata: Vec<Vec<usize>> = (0..3).map(|_| (0..n).collect()).collect();
    for s in &mut strata {
        s.shuffle(rng);
    }
    (0..n)
        .map(|i| {
            let coord = |axis: usize, rng: &mut ChaCha8Rng| {
                -half[axis]
                    + 2.0 * half[axis] * (strata[axis][i] as f64 + rng.random::<f64>()) / n as f64
            };
            let at = Vector3::new(
                coord(0, rng),
                coord(1, rng),
                scanner.working_distance_mm + coord(2, rng),
            );
            let tilt = tilt_deg.to_radians() * rng.random::<f64>().sqrt();
            let axis_angle = rng.random_range(0.0..std::f64::consts::TAU);
            let spin = rng.random_range(0.0..std::f64::consts::TAU);
            let axis = Vector3::new(axis_angle.cos(), axis_angle.sin(), 0.0);
            (facing_pose(at, tilt, axis, spin), tilt.to_degrees())
        })
        .collect()
}

fn truth_settings(spec: &SessionSpec) -> TruthSettings {
    let part = match &spec.part {
        Part::Flange(f) => PartSettings::Flange {
            flange: f.spec.designation.clone(),
            chamfer_mm: f.chamfer_mm,
            round_mm: f.round_mm,
            extra_holes: f.extra_holes,
            slots: f.slots,
            wrist: f.wrist,
            shoulder_depth_mm: f.shoulder_depth_mm,
            cable_radius_mm: f.cable_radius_mm,
            occluded_sector_deg: f
                .occluded_sector_rad
                .map(|(a, b)| [a.to_degrees(), b.to_degrees()]),
        },
        Part::Ring(r) => PartSettings::Ring {
            bore_diameter_mm: r.bore_diameter_mm,
            outer_diameter_mm: r.outer_diameter_mm,
            width_mm: r.width_mm,
        },
    };
    TruthSettings {
        part,
        positions: spec.positions,
        scanner: spec.scanner.clone(),
        tilt_deg: spec.tilt_deg,
        robot_noise_mm: spec.robot_noise_mm,
        robot_axis_noise_deg: spec.robot_axis_noise_deg,
        robot_error: spec.robot_error,
        background: spec.background,
        format: spec.format.name().into(),
        export: spec.export,
        seed: spec.seed,
        version: env!("CARGO_PKG_VERSION").into(),
    }
}

/// Simulates the session `spec` into `out` (created if needed); refuses a non-empty folder
/// unless `overwrite`. Calls `progress(done, total)` after each position.
pub fn generate(
    spec: &SessionSpec,
    out: &Path,
    overwrite: bool,
    progress: &dyn Fn(usize, usize),
) -> Result<Truth, SimError> {
    if spec.positions == 0 {
        return Err(SimError::Setting("--positions must be at least 1".into()));
    }
    if spec.scanner.spacing_mm.is_nan() || spec.scanner.spacing_mm < 0.01 {
        return Err(SimError::Setting(format!(
            "--spacing must be at least 0.01 mm, got {}",
            spec.scanner.spacing_mm
        )));
    }
    if !(0.0..=60.0).contains(&spec.tilt_deg) {
        return Err(SimError::Setting(format!(
            "--tilt must be between 0 and 60 degrees, got {}",
            spec.tilt_deg
        )));
    }
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |cause| SimError::Io { path, cause }
    };
    if out.exists() && !overwrite && std::fs::read_dir(out).map_err(io(out))?.next().is_some() {
        return Err(SimError::NotEmpty(out.to_path_buf()));
    }
    std::fs::create_dir_all(out).map_err(io(out))?;
    let mut rng = ChaCha8Rng::seed_from_u64(derive_path(spec.seed, &[Stream::SimLayout as u64]));
    let s2b = scanner_to_base(&mut rng, spec.scanner.working_distance_mm);
    let (radius, inner_radius) = match &spec.part {
        Part::Flange(f) => (
            f.spec.outer_diameter_mm / 2.0 + f.wrist_extra_radius_mm,
            f.edge_radius_mm(),
        ),
        Part::Ring(r) => (r.outer_diameter_mm / 2.0, r.bore_diameter_mm / 2.0),
    };
    let poses = part_poses(
        &mut rng,
        spec.positions,
        &spec.scanner,
        radius,
        spec.tilt_deg,
    );
    let ext = match spec.format {
        Format::Xyz => "xyz",
        f => f.name(),
    };
    let mut truth_positions = Vec::with_capacity(poses.len());
    let mut manifest = Vec::new();
    for (k, (pose, tilt)) in poses.iter().enumerate() {
        let name = format!("p{:02}", k + 1);
        let mut scene = Scene::default();
        match &spec.part {
            Part::Flange(f) => scene.objects.push(f.object(*pose)),
            Part::Ring(r) => scene.objects.push(r.object(*pose)),
        }
        if spec.background {
            scene
                .objects
                .push(background_plane(pose.translation.z + 60.0, 400.0));
        }
        let mut s = scan(
            &scene,
            &spec.scanner,
            derive_path(spec.seed, &[Stream::SimScan as u64, k as u64]),
        );
        if spec.export != Export::default() {
            let outer = match &spec.part {
                Part::Flange(f) => f.spec.outer_diameter_mm / 2.0,
                Part::Ring(r) => r.outer_diameter_mm / 2.0,
            };
            s.cloud = crate::cloud::PointCloud::from_points(spec.export.apply(
                s.cloud.points,
                pose,
                outer,
                derive_path(spec.seed, &[Stream::SimExport as u64, k as u64]),
            ));
        }
        let cloud = format!("{name}.{ext}");
        write_cloud(
            &out.join(&cloud),
            &s.cloud,
            &WriteOptions { overwrite: true },
        )?;
        let tcp_s = Point3::from(pose.translation.vector);
        let normal = pose.rotation * Vector3::z();
        let (tcp_base, reported) = match spec.part {
            Part::Flange(_) => {
                let tb = s2b * tcp_s;
                let noise = Vector3::from_fn(|_, _| {
                    rng.sample::<f64, _>(StandardNormal) * spec.robot_noise_mm
                });
                let rep = tb + noise + spec.robot_error.at(&tb);
                // The flange frame in the base: z the face normal, x the part's (the bolt-hole
                // pattern's) x axis; turned by the orientation noise when there is any.
                let mut flange = s2b.rotation * pose.rotation;
                if spec.robot_axis_noise_deg > 0.0 {
                    let turn = Vector3::from_fn(|_, _| {
                        rng.sample::<f64, _>(StandardNormal)
                            * spec.robot_axis_noise_deg.to_radians()
                    });
                    flange = UnitQuaternion::from_scaled_axis(turn) * flange;
                }
                let q = flange.quaternion();
                manifest.push(Position {
                    name: name.clone(),
                    cloud: cloud.clone().into(),
                    robot_tcp: arr(&rep),
                    robot_z_axis: Some((flange * Vector3::z()).into()),
                    robot_pose: Some(crate::io::robot_pose::RobotPose::QuaternionXyzw([
                        q.i, q.j, q.k, q.w,
                    ])),
                });
                (Some(arr(&tb)), Some(arr(&rep)))
            }
            Part::Ring(_) => (None, None),
        };
        truth_positions.push(TruthPosition {
            name,
            cloud,
            tcp_scanner: arr(&tcp_s),
            tcp_base,
            tcp_robot_reported: reported,
            normal_scanner: normal.into(),
            x_axis_scanner: matches!(spec.part, Part::Flange(_))
                .then(|| (pose.rotation * Vector3::x()).into()),
            tilt_deg: *tilt,
            points: s.cloud.len(),
            stats: s.stats,
        });
        progress(k + 1, poses.len());
    }
    let (kind, flange, s2b_rows) = match &spec.part {
        Part::Flange(f) => {
            let session = Session {
                units: Units::Mm,
                flange: Some(f.spec.designation.clone()),
                positions: manifest,
            };
            session.write_toml(&out.join("session.toml"))?;
            (
                "flange",
                Some(f.spec.designation.clone()),
                Some(crate::geometry::isometry_rows(&s2b)),
            )
        }
        Part::Ring(_) => ("ring", None, None),
    };
    let truth = Truth {
        schema: "flangecal.truth/1".into(),
        kind: kind.into(),
        flange,
        scanner_to_base: s2b_rows,
        inner_radius,
        positions: truth_positions,
        settings: truth_settings(spec),
    };
    let path = out.join("truth.json");
    let text = serde_json::to_string_pretty(&truth).expect("truth serialises") + "\n";
    crate::io::write_file(&path, text.as_bytes(), true)?;
    Ok(truth)
}

/// Whether `v` is 0 (a setting left out of `truth.json` when it is).
fn is_zero(v: &f64) -> bool {
    *v == 0.0
}
