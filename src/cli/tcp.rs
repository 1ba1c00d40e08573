//! `flangecal tcp CLOUD`: the TCP (centre of the flange's centring-hole edge) of one scan.

use super::{print_warnings, CloudPath, MeasurementFailed, ReadArgs};
use flangecal::filter::Crop;
use flangecal::flange::tcp::Clean;
use flangecal::flange::{measure_tcp, EdgeChoice, FlangeSpec, Method, TcpSettings};
use flangecal::io::read_cloud;
use nalgebra::Point3;
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    /// Ray-projected lattice nodes across the edge, geometric fit (default).
    Improved,
    /// The published pipeline (Đalić et al. 2024), for comparison.
    Paper,
    /// The earlier variant: the outer flange circle of known radius (needs --radius).
    Outer,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum EdgeArg {
    /// By the scan's evidence (lattice where it shows a lattice seen from the viewpoint and
    /// something seen through the hole; boundary otherwise).
    Auto,
    /// The ray-projected lattice nodes across the edge.
    Lattice,
    /// The boundary of the face points (no viewpoint or lattice needed).
    Boundary,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CleanArg {
    /// No outlier removal (the default of the improved method, which is robust to outliers).
    None,
    /// Statistical outlier removal, k = 16, α = 2 (the default of the paper method).
    Sor,
    /// Radius outlier removal: fewer than 4 neighbours within 3 point spacings.
    Radius,
}

#[derive(Debug, clap::Args)]
pub struct TcpArgs {
    /// The flange scan.
    pub cloud: CloudPath,
    #[command(flatten)]
    pub read: ReadArgs,
    /// Nominal flange (e.g. "ISO 9409-1-50-4-M6"): constrains the hole radius and checks it.
    #[arg(long)]
    pub flange: Option<String>,
    /// Edge-location method.
    #[arg(long, value_enum, default_value_t = MethodArg::Improved)]
    pub method: MethodArg,
    /// The improved method's edge estimator.
    #[arg(long, value_enum, default_value_t = EdgeArg::Auto)]
    pub edge: EdgeArg,
    /// Keep the edge circle's centre even where a rounded or chamfered rim's roll-off, seen all
    /// round, gives the hole's axis more precisely (the default uses the roll-off's axis there).
    #[arg(long)]
    pub no_rim_profile: bool,
    /// Radius of the flange's outer circle for --method outer (mm; default: the nominal flange's).
    #[arg(long, value_parser = super::positive_mm, allow_negative_numbers = true)]
    pub radius: Option<f64>,
    /// Outlier removal before fitting (default: none for improved, sor for paper).
    #[arg(long, value_enum)]
    pub clean: Option<CleanArg>,
    /// The scanner's viewpoint in the cloud's frame, "x,y,z" mm (default: the origin).
    #[arg(long, value_parser = flangecal::geometry::parse_point, allow_hyphen_values = true)]
    pub viewpoint: Option<Point3<f64>>,
    /// Keep only points within this distance (mm) of "x,y,z" (a sphere crop): "x,y,z,r".
    #[arg(long, value_parser = str::parse::<Crop>, allow_hyphen_values = true)]
    pub crop_sphere: Option<Crop>,
    /// Thin to one point per voxel of this size (mm).
    #[arg(long, value_parser = super::positive_mm, allow_negative_numbers = true)]
    pub voxel: Option<f64>,
    /// MSAC inlier threshold for the planes (mm; default: 3.5 × the scan's noise σ).
    #[arg(long, value_parser = super::positive_mm, allow_negative_numbers = true)]
    pub plane_threshold: Option<f64>,
    /// Largest allowed radius error against the nominal flange (mm).
    #[arg(long, default_value_t = 0.1, value_parser = super::positive_mm, allow_negative_numbers = true)]
    pub radius_tolerance: f64,
    /// Smallest angular coverage of the edge the quality gate accepts (deg).
    #[arg(long, default_value_t = 300.0, value_parser = super::degrees, allow_negative_numbers = true)]
    pub min_coverage: f64,
    /// Write face inliers, edge points and the fitted circle as PLY files into DIR.
    #[arg(long)]
    pub save_debug: Option<PathBuf>,
    /// Draw the measurement into this SVG file (a PNG, 1200 px wide, when it ends in .png): the
    /// face points coloured by their distance to the plane, the other planes in grey, the edge
    /// samples, the fitted and nominal circles, the coverage gaps, the centre's standard-error
    /// ellipse and the gate's verdict.
    #[arg(long, value_name = "FILE.svg|FILE.png")]
    pub plot: Option<PathBuf>,
    /// Overwrite files in the --save-debug folder and the --plot file.
    #[arg(long)]
    pub force: bool,
    /// Include the stage timings in --json (they differ from run to run).
    #[arg(long)]
    pub timings: bool,
}

/// Options that only one method reads, given with another, are an error rather than ignored.
fn refuse_ignored_options(args: &TcpArgs) -> anyhow::Result<()> {
    // The value `--method` was given as (clap's own name for it).
    let method = clap::ValueEnum::to_possible_value(&args.method)
        .map_or(String::new(), |v| v.get_name().to_string());
    if args.method != MethodArg::Improved {
        if let Some((names, one)) = super::given_options(&[
            (args.edge != EdgeArg::Auto, "--edge"),
            (args.no_rim_profile, "--no-rim-profile"),
        ]) {
            anyhow::bail!(
                "{names} steer{} the improved method only; --method {method} would ignore {}",
                if one { "s" } else { "" },
                if one { "it" } else { "them" }
            );
        }
    }
    if args.method != MethodArg::Outer && args.radius.is_some() {
        anyhow::bail!(
            "--radius is the outer circle's radius for --method outer; --method {method} would ignore it"
        );
    }
    Ok(())
}

pub fn run(args: &TcpArgs, json: bool, seed: u64) -> anyhow::Result<()> {
    let flange = args
        .flange
        .as_deref()
        .map(FlangeSpec::from_designation)
        .transpose()?;
    refuse_ignored_options(args)?;
    let loaded = read_cloud(&args.cloud, &args.read.options(false))?;
    print_warnings(&loaded.report.warnings);
    let mut settings = TcpSettings {
        method: match args.method {
            MethodArg::Improved => Method::Improved,
            MethodArg::Paper => Method::Paper,
            MethodArg::Outer => {
                let radius_mm = args
                    .radius
                    .or(flange.as_ref().map(|f| f.outer_diameter_mm / 2.0))
                    .ok_or_else(|| anyhow::anyhow!("--method outer needs --radius MM (the flange's outer radius) or --flange"))?;
                Method::Outer { radius_mm }
            }
        },
        edge: match args.edge {
            EdgeArg::Auto => EdgeChoice::Auto,
            EdgeArg::Lattice => EdgeChoice::Lattice,
            EdgeArg::Boundary => EdgeChoice::Boundary,
        },
        rim_profile: !args.no_rim_profile,
        flange,
        viewpoint: args.viewpoint,
        crop: args.crop_sphere,
        voxel_mm: args.voxel,
        plane_threshold_mm: args.plane_threshold,
        seed,
        ..TcpSettings::default()
    };
    settings.clean = args.clean.map(|c| match c {
        CleanArg::None => Clean::None,
        CleanArg::Sor => Clean::PAPER_SOR,
        CleanArg::Radius => Clean::RADIUS,
    });
    settings.limits.radius_tolerance_mm = args.radius_tolerance;
    settings.limits.min_coverage_deg = args.min_coverage;
    let mut t = measure_tcp(&loaded.cloud.points, &settings)?;
    if let Some(dir) = &args.save_debug {
        flangecal::pipeline::save_debug(dir, &t.debug, args.force)?;
    }
    if let Some(file) = &args.plot {
        let svg = flangecal::report::face_plot::face_plot_svg(
            &t,
            &args.cloud.display().to_string(),
            settings.flange.as_ref().map(|f| f.centring_radius_mm()),
            flangecal::report::face_plot::PLOT_CELLS,
        );
        print_warnings(&flangecal::pipeline::write_picture(file, svg, args.force)?);
    }
    print_warnings(&t.warnings);
    let timings = t.timings.take().unwrap_or_default();
    if json {
        if args.timings {
            t.timings = Some(timings);
        }
        let doc = flangecal::schema::TcpDoc::new(args.cloud.clone(), t);
        outln!("{}", flangecal::schema::to_json(&doc).trim_end());
        t = doc.tcp;
    } else {
        let text = flangecal::report::text::tcp_text(&args.cloud, &t, &timings);
        outln!("{}", text.trim_end());
    }
    if !t.quality.ok {
        return Err(MeasurementFailed(format!(
            "quality gate failed: {}",
            t.quality.failed_names()
        ))
        .into());
    }
    Ok(())
}
