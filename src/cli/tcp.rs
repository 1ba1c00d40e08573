//! `flangecal tcp CLOUD`: the TCP (centre of the flange's centring-hole edge) of one scan.

use super::{print_warnings, CloudPath, MeasurementFailed, ReadArgs};
use flangecal::filter::Crop;
use flangecal::flange::tcp::Clean;
use flangecal::flange::{measure_tcp, EdgeChoice, FlangeSpec, Method, TcpSettings};
use flangecal::io::{read_cloud, write_cloud, WriteOptions};
use flangecal::PointCloud;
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
    /// Radius of the flange's outer circle for --method outer (mm; default: the nominal flange's).
    #[arg(long, value_parser = super::positive_mm)]
    pub radius: Option<f64>,
    /// Outlier removal before fitting (default: none for improved, sor for paper).
    #[arg(long, value_enum)]
    pub clean: Option<CleanArg>,
    /// The scanner's viewpoint in the cloud's frame, "x,y,z" mm (default: the origin).
    #[arg(long, value_parser = parse_point)]
    pub viewpoint: Option<Point3<f64>>,
    /// Keep only points within this distance (mm) of "x,y,z" (a sphere crop): "x,y,z,r".
    #[arg(long, value_parser = parse_sphere)]
    pub crop_sphere: Option<Crop>,
    /// Thin to one point per voxel of this size (mm).
    #[arg(long, value_parser = super::positive_mm)]
    pub voxel: Option<f64>,
    /// MSAC inlier threshold for the planes (mm; default: 3.5 × the scan's noise σ).
    #[arg(long, value_parser = super::positive_mm)]
    pub plane_threshold: Option<f64>,
    /// Largest allowed radius error against the nominal flange (mm).
    #[arg(long, default_value_t = 0.1, value_parser = super::positive_mm)]
    pub radius_tolerance: f64,
    /// Smallest angular coverage of the edge the quality gate accepts (deg).
    #[arg(long, default_value_t = 300.0, value_parser = super::degrees)]
    pub min_coverage: f64,
    /// Write face inliers, edge points and the fitted circle as PLY files into DIR.
    #[arg(long)]
    pub save_debug: Option<PathBuf>,
    /// Draw the measurement into this SVG file: the face points coloured by their distance to
    /// the plane, the edge samples, the fitted and nominal circles, the coverage gaps, the
    /// centre's standard-error ellipse and the gate's verdict.
    #[arg(long, value_name = "FILE.svg")]
    pub plot: Option<PathBuf>,
    /// Overwrite files in the --save-debug folder and the --plot file.
    #[arg(long)]
    pub force: bool,
    /// Include the stage timings in --json (they differ from run to run).
    #[arg(long)]
    pub timings: bool,
}

fn parse_numbers(s: &str, n: usize) -> Result<Vec<f64>, String> {
    let v: Result<Vec<f64>, _> = s.split(',').map(|t| t.trim().parse::<f64>()).collect();
    match v {
        Ok(v) if v.len() == n && v.iter().all(|x| x.is_finite()) => Ok(v),
        _ => Err(format!("expected {n} comma-separated numbers, found '{s}'")),
    }
}

fn parse_point(s: &str) -> Result<Point3<f64>, String> {
    let v = parse_numbers(s, 3)?;
    Ok(Point3::new(v[0], v[1], v[2]))
}

fn parse_sphere(s: &str) -> Result<Crop, String> {
    let v = parse_numbers(s, 4)?;
    if v[3] <= 0.0 {
        return Err(format!("the radius must be positive, found {}", v[3]));
    }
    Ok(Crop::Sphere {
        center: Point3::new(v[0], v[1], v[2]),
        radius_mm: v[3],
    })
}

fn fmt3(v: &nalgebra::Vector3<f64>, digits: usize) -> String {
    format!("{:.d$}, {:.d$}, {:.d$}", v[0], v[1], v[2], d = digits)
}

pub fn run(args: &TcpArgs, json: bool, seed: u64) -> anyhow::Result<()> {
    let flange = args
        .flange
        .as_deref()
        .map(FlangeSpec::from_designation)
        .transpose()?;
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
        CleanArg::Sor => Clean::Statistical { k: 16, alpha: 2.0 },
        CleanArg::Radius => Clean::Radius {
            radius_mm: 0.5,
            min_neighbours: 4,
        },
    });
    settings.limits.radius_tolerance_mm = args.radius_tolerance;
    settings.limits.min_coverage_deg = args.min_coverage;
    let mut t = measure_tcp(&loaded.cloud.points, &settings)?;
    if let Some(dir) = &args.save_debug {
        save_debug(dir, &t.debug, args.force)?;
    }
    if let Some(file) = &args.plot {
        let svg = flangecal::report::face_plot::face_plot_svg(
            &t,
            &args.cloud.display().to_string(),
            settings.flange.as_ref().map(|f| f.centring_radius_mm()),
        );
        flangecal::io::write_file(file, svg.as_bytes(), args.force)?;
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
        print_estimate(args, &t, &timings)?;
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

fn print_estimate(
    args: &TcpArgs,
    t: &flangecal::flange::TcpEstimate,
    timings: &flangecal::flange::tcp::Timings,
) -> anyhow::Result<()> {
    outln!("file         {}", args.cloud.display());
    outln!(
        "method       {} (edge: {}, {})",
        t.method.name(),
        t.edge.name,
        t.edge.reason
    );
    outln!(
        "TCP          {} mm (scanner frame)",
        fmt3(&t.center.coords, 4)
    );
    outln!("  std error  {} mm", fmt3(&t.center_std_mm, 4));
    outln!("normal       {} (towards the scanner)", fmt3(&t.normal, 6));
    outln!(
        "diameter     {:.4} mm (radius {:.4} ± {:.4})",
        t.diameter_mm,
        t.radius_mm,
        t.radius_std_mm
    );
    outln!(
        "edge         {} points, coverage {:.0}°, fit RMS {:.4} mm",
        t.ring_points,
        t.coverage_deg,
        t.fit_rms_mm
    );
    outln!(
        "scan         spacing {:.3} mm, noise σ {:.4} mm (from its dominant plane of {} points)",
        t.scan.spacing_mm,
        t.scan.noise_mm,
        t.scan.plane_points
    );
    outln!(
        "face         {} of {} points, plane RMS {:.4} mm, flatness {:.4} mm, spacing {:.3} mm",
        t.face_points,
        t.points_in,
        t.plane_rms_mm,
        t.flatness_mm,
        t.spacing_mm
    );
    let th = &t.thresholds;
    outln!(
        "thresholds   plane {:.4} mm, face band {:.4} mm, edge points ≥ {}, fit RMS ≤ {:.4} mm, coverage ≥ {:.0}° in {:.1}° bins, flatness ≤ {:.4} mm",
        th.plane_mm,
        th.face_band_mm,
        th.gate.min_ring_points,
        th.gate.max_fit_rms_mm,
        th.gate.min_coverage_deg,
        th.gate.coverage_bin_deg,
        th.gate.max_flatness_mm
    );
    if let Some(e) = &t.evidence {
        let m = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.3}"));
        outln!(
            "evidence     lattice misfit {} (rays) / {} (orthogonal) spacing, viewpoint {:?}, {} points seen through the hole",
            m(e.lattice_ray),
            m(e.lattice_orthogonal),
            e.viewpoint,
            e.seen_through
        );
    }
    if let Some(b) = &t.bolt_holes {
        outln!(
            "bolt holes   {} of {} found ({} with face around them, {} fitted), flange x axis {}{} (or turned by a multiple of {:.0}°)",
            b.found,
            b.expected,
            b.judged,
            b.fitted,
            fmt3(&b.x_axis, 4),
            b.roll_std_deg.map_or(String::new(), |s| format!(" ± {s:.3}°")),
            360.0 / b.expected as f64
        );
    }
    for (k, p) in t.planes.iter().enumerate() {
        outln!(
            "plane {}      {} points, {:.1}° from facing the scanner: {}",
            k + 1,
            p.points,
            p.view_angle_deg,
            p.verdict
        );
    }
    outln!(
        "time         {:.3} s clean, {:.3} s face, {:.3} s edge",
        timings.clean_s,
        timings.face_s,
        timings.edge_s
    );
    if t.quality.ok {
        outln!("quality      ok");
    } else {
        for r in &t.quality.reasons {
            outln!("quality      FAILED: {r}");
        }
    }
    Ok(())
}

fn save_debug(
    dir: &std::path::Path,
    d: &flangecal::flange::tcp::TcpDebug,
    force: bool,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)?;
    let opts = WriteOptions { overwrite: force };
    write_cloud(
        &dir.join("face_inliers.ply"),
        &PointCloud::from_points(d.face.clone()),
        &opts,
    )?;
    write_cloud(
        &dir.join("ring_points.ply"),
        &PointCloud::from_points(d.ring.clone()),
        &opts,
    )?;
    if let Some(c) = d.circle {
        let (e1, e2) = flangecal::geometry::Plane::through(&c.center, &c.normal).basis();
        let pts = (0..720).map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 720.0;
            c.center + (e1 * a.cos() + e2 * a.sin()) * c.radius_mm
        });
        let mut circle: Vec<Point3<f64>> = pts.collect();
        circle.push(c.center);
        write_cloud(
            &dir.join("circle.ply"),
            &PointCloud::from_points(circle),
            &opts,
        )?;
    }
    Ok(())
}
