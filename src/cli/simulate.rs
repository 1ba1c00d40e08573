//! `flangecal simulate`: a simulated session (clouds, session.toml, truth.json) from the
//! virtual scanner.

use flangecal::flange::FlangeSpec;
use flangecal::io::Format;
use flangecal::sim::{
    generate, Export, FlangeModel, Part, RingModel, RobotError, ScannerModel, SessionSpec, Slots,
};
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Kind {
    /// A robot flange at each position (a calibration session).
    Flange,
    /// A setting ring on a table at each position (an accuracy check).
    Ring,
}

#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// What to scan.
    #[arg(long, value_enum, default_value_t = Kind::Flange)]
    pub kind: Kind,
    /// Output folder (created; refused when not empty unless --force).
    #[arg(long)]
    pub out: PathBuf,
    /// Flange size (ISO 9409-1 designation or pitch circle).
    #[arg(long, default_value = "ISO 9409-1-50-4-M6")]
    pub flange: String,
    /// Number of positions (default: 13 flange, 5 ring).
    #[arg(long, value_parser = super::at_least_one)]
    pub positions: Option<usize>,
    /// Point spacing at the working distance (mm).
    #[arg(long, default_value_t = 0.1, value_parser = super::positive_mm, allow_negative_numbers = true)]
    pub spacing: f64,
    /// Depth noise σ along the ray at normal incidence (mm).
    #[arg(long, default_value_t = 0.015, value_parser = super::non_negative, allow_negative_numbers = true)]
    pub noise: f64,
    /// Fraction of gross outliers.
    #[arg(long, default_value_t = 0.01, value_parser = super::fraction, allow_negative_numbers = true)]
    pub outliers: f64,
    /// Probability that a pixel at a depth jump becomes a flying pixel.
    #[arg(long, default_value_t = 0.3, value_parser = super::fraction, allow_negative_numbers = true)]
    pub flying: f64,
    /// Lift of the pixels on the nearer surface of a depth jump towards the scanner (mm): a
    /// structured-light edge artefact, e.g. 0.03.
    #[arg(long, default_value_t = 0.0, value_parser = super::non_negative, allow_negative_numbers = true)]
    pub edge_lift: f64,
    /// Largest tilt of the face away from the scanner axis (deg).
    #[arg(long, default_value_t = 20.0, value_parser = super::right_angle, allow_negative_numbers = true)]
    pub tilt: f64,
    /// Incidence angle past which the sensor returns no point (deg).
    #[arg(long, default_value_t = 75.0, value_parser = super::right_angle, allow_negative_numbers = true)]
    pub max_incidence: f64,
    /// Round coordinates to this step (mm).
    #[arg(long, value_parser = super::positive_mm, allow_negative_numbers = true)]
    pub quantise: Option<f64>,
    /// Robot repeatability: σ of the reported TCP per axis (mm).
    #[arg(long, default_value_t = 0.02, value_parser = super::non_negative, allow_negative_numbers = true)]
    pub robot_noise: f64,
    /// Robot orientation repeatability: σ per axis of a random rotation of the reported flange
    /// z axis (deg).
    #[arg(long, default_value_t = 0.0, value_parser = super::non_negative, allow_negative_numbers = true)]
    pub robot_axis_noise: f64,
    /// Systematic robot error: none, sag (0.1 mm at 1 m reach) or sag:<mm at 1 m>.
    #[arg(long, default_value = "none", value_parser = RobotError::parse)]
    pub robot_error: RobotError,
    /// Format of the clouds.
    #[arg(long, default_value = "ply", value_parser = str::parse::<Format>)]
    pub format: Format,
    /// 45° chamfer width at the centring-hole edge (mm).
    #[arg(long, default_value_t = 0.0, value_parser = super::non_negative, allow_negative_numbers = true)]
    pub chamfer: f64,
    /// Rounded centring-hole edge of this radius (mm).
    #[arg(long, default_value_t = 0.0, value_parser = super::non_negative, conflicts_with = "chamfer", allow_negative_numbers = true)]
    pub round: f64,
    /// Extra cut-outs in the face, "N:D:R": N holes of diameter D on a circle of radius R (mm),
    /// 3 mm deep (pockets; a narrow land next to the centring hole).
    #[arg(long, value_parser = FlangeModel::parse_holes)]
    pub holes: Option<(usize, f64, f64)>,
    /// Radial slots in the face, "N:W:R1:R2": N slots W mm wide with round ends, reaching from
    /// R1 to R2 mm from the flange axis, 3 mm deep, half a step from the bolt holes (a narrow
    /// land where R1 is just beyond the centring hole).
    #[arg(long, value_parser = Slots::parse)]
    pub slots: Option<Slots>,
    /// Radial lens distortion k₁ (on tan θ; e.g. 0.3): a non-uniform ray grid.
    #[arg(long, default_value_t = 0.0, value_parser = parse_distortion, allow_negative_numbers = true)]
    pub distortion: f64,
    /// A second camera this far along x (mm), merged into the first camera's frame.
    #[arg(long, value_parser = super::positive_mm, allow_negative_numbers = true)]
    pub second_camera: Option<f64>,
    /// Export only the points within this distance (mm) of the face plane (a face-only export:
    /// no hole bottom, wall or wrist).
    #[arg(long, value_parser = super::positive_mm, allow_negative_numbers = true)]
    pub face_only: Option<f64>,
    /// Resample to one point per cube of this size (mm): no pixel lattice.
    #[arg(long, value_parser = super::positive_mm, allow_negative_numbers = true)]
    pub resample: Option<f64>,
    /// Write each cloud's points in a random order.
    #[arg(long)]
    pub shuffle: bool,
    /// Leave out the robot wrist behind the flange.
    #[arg(long)]
    pub no_wrist: bool,
    /// A table/wall plane behind the part, larger than the face.
    #[arg(long)]
    pub background: bool,
    /// A cable of this radius (mm) across the face.
    #[arg(long, value_parser = super::positive_mm, allow_negative_numbers = true)]
    pub cable: Option<f64>,
    /// Hide the face sector FROM:TO (deg, about the flange axis) behind a plate.
    #[arg(long, value_parser = FlangeModel::parse_sector)]
    pub occlude: Option<(f64, f64)>,
    /// Setting-ring bore diameter (mm).
    #[arg(long, default_value_t = 39.996, value_parser = super::positive_mm, allow_negative_numbers = true)]
    pub bore: f64,
    /// Write into a non-empty output folder.
    #[arg(long)]
    pub force: bool,
}

fn parse_distortion(s: &str) -> Result<f64, String> {
    let what = "a distortion k1 between -10 and 10";
    super::number(s, |v: &f64| v.abs() <= 10.0, what)
}

pub fn run(args: &SimulateArgs, json: bool, seed: u64) -> anyhow::Result<()> {
    let part = match args.kind {
        Kind::Flange => {
            let mut m = FlangeModel::new(FlangeSpec::from_designation(&args.flange)?);
            m.chamfer_mm = args.chamfer;
            m.round_mm = args.round;
            m.extra_holes = args.holes;
            if let Some(sl) = args.slots {
                let (inner, outer) = (m.edge_radius_mm(), m.spec.outer_diameter_mm / 2.0);
                if sl.from_mm <= inner || sl.to_mm >= outer {
                    anyhow::bail!(
                        "--slots: the slots must lie on the face, between the centring hole's edge ({inner} mm from the axis) and the flange's rim ({outer} mm); they reach from {} to {} mm",
                        sl.from_mm,
                        sl.to_mm
                    );
                }
            }
            m.slots = args.slots;
            m.wrist = !args.no_wrist;
            m.cable_radius_mm = args.cable;
            m.occluded_sector_rad = args.occlude;
            Part::Flange(m)
        }
        Kind::Ring => {
            if let Some((names, one)) = super::given_options(&[
                (args.chamfer > 0.0, "--chamfer"),
                (args.round > 0.0, "--round"),
                (args.holes.is_some(), "--holes"),
                (args.slots.is_some(), "--slots"),
                (args.cable.is_some(), "--cable"),
                (args.occlude.is_some(), "--occlude"),
                (args.no_wrist, "--no-wrist"),
            ]) {
                anyhow::bail!(
                    "{names} describe{} a flange and would be ignored for --kind ring (the simulated setting ring has a sharp bore edge and no cut-outs); leave {} out or use --kind flange",
                    if one { "s" } else { "" },
                    if one { "it" } else { "them" }
                );
            }
            Part::Ring(RingModel {
                bore_diameter_mm: args.bore,
                ..RingModel::default()
            })
        }
    };
    let spec = SessionSpec {
        positions: args
            .positions
            .unwrap_or(if args.kind == Kind::Flange { 13 } else { 5 }),
        part,
        scanner: ScannerModel {
            spacing_mm: args.spacing,
            noise_mm: args.noise,
            outlier_fraction: args.outliers,
            flying_probability: args.flying,
            edge_lift_mm: args.edge_lift,
            max_incidence_deg: args.max_incidence,
            quantisation_mm: args.quantise,
            distortion: args.distortion,
            baseline_mm: args.second_camera,
            ..ScannerModel::default()
        },
        tilt_deg: args.tilt,
        robot_noise_mm: args.robot_noise,
        robot_axis_noise_deg: args.robot_axis_noise,
        robot_error: args.robot_error,
        background: args.background,
        format: args.format,
        export: Export {
            face_only_mm: args.face_only,
            resample_mm: args.resample,
            shuffle: args.shuffle,
        },
        seed,
    };
    let progress = super::progress_bar("simulating position", json);
    let truth = generate(&spec, &args.out, args.force, &progress)?;
    if json {
        outln!("{}", serde_json::to_string_pretty(&truth)?);
        return Ok(());
    }
    let pts: Vec<usize> = truth.positions.iter().map(|p| p.points).collect();
    outln!(
        "wrote {} {} scans ({}, {} to {} points each) to {}",
        pts.len(),
        truth.kind,
        spec.format,
        pts.iter().min().unwrap_or(&0),
        pts.iter().max().unwrap_or(&0),
        args.out.display()
    );
    if truth.kind == "flange" {
        outln!(
            "  session.toml  robot-reported TCPs (σ {} mm per axis) and flange normals",
            spec.robot_noise_mm
        );
    }
    outln!(
        "  truth.json    true poses, edge radius {:.4} mm, seed {seed}",
        truth.inner_radius
    );
    Ok(())
}
