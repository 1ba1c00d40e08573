//! `flangecal study INPUT`: leave-k-out over subsets of positions.

use flangecal::calib::{calibrate, run_study, CalibOptions, Pair, StudyOptions};
use flangecal::flange::{FlangeSpec, TcpSettings};
use flangecal::io::Session;
use flangecal::report::{file_entry, study_section};
use nalgebra::Point3;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct StudyArgs {
    /// A session manifest (runs the TCP pipeline), a calibration.json (reuses its TCPs), or a
    /// pairs CSV `name,sx,sy,sz,rx,ry,rz` (scanner and robot TCP, mm).
    pub input: PathBuf,
    /// Subset sizes: "4..10", "4,6,8" or "5" (default 4..n−3).
    #[arg(long)]
    pub k: Option<String>,
    /// Error norms (mm) whose reach is counted.
    #[arg(long, value_delimiter = ',', default_value = "0.05,0.1,0.2,0.5,1.0")]
    pub thresholds: Vec<f64>,
    /// Sample this many subsets when a size has more.
    #[arg(long, default_value_t = 2_000_000)]
    pub max_subsets: u64,
    /// Nominal flange when running a session (default: the manifest's).
    #[arg(long)]
    pub flange: Option<String>,
    /// Write study.json, report.md, report.html and the charts (SVG) into this folder.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Overwrite the files in --out.
    #[arg(long)]
    pub force: bool,
}

fn parse_k(text: &str) -> anyhow::Result<Vec<usize>> {
    let bad = || anyhow::anyhow!("--k: expected \"4..10\", \"4,6,8\" or \"5\", found '{text}'");
    if let Some((a, b)) = text.split_once("..") {
        let (a, b): (usize, usize) = (
            a.trim().parse().map_err(|_| bad())?,
            b.trim()
                .trim_start_matches('=')
                .parse()
                .map_err(|_| bad())?,
        );
        return Ok((a..=b).collect());
    }
    text.split(',')
        .map(|v| v.trim().parse().map_err(|_| bad()))
        .collect()
}

fn num(v: &serde_json::Value) -> Option<f64> {
    v.as_f64()
}

fn point(v: &serde_json::Value) -> Option<Point3<f64>> {
    Some(Point3::new(num(&v[0])?, num(&v[1])?, num(&v[2])?))
}

/// The pairs of the input, whatever its kind.
fn load_pairs(path: &Path, flange: Option<&str>, seed: u64) -> anyhow::Result<Vec<Pair>> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let text =
        std::fs::read_to_string(path).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    if ext == "json" {
        let j: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| anyhow::anyhow!("{}: not JSON: {e}", path.display()))?;
        let positions = j["positions"].as_array().ok_or_else(|| {
            anyhow::anyhow!(
                "{}: expected a calibration.json with \"positions\"",
                path.display()
            )
        })?;
        return positions
            .iter()
            .filter(|p| p["used"].as_bool().unwrap_or(false))
            .map(|p| {
                Ok(Pair {
                    name: p["name"].as_str().unwrap_or("?").to_string(),
                    scanner: point(&p["tcp_scanner"]).ok_or_else(|| {
                        anyhow::anyhow!("{}: position without tcp_scanner", path.display())
                    })?,
                    robot: point(&p["tcp_robot"]).ok_or_else(|| {
                        anyhow::anyhow!("{}: position without tcp_robot", path.display())
                    })?,
                })
            })
            .collect();
    }
    let first = text
        .lines()
        .find(|l| !l.trim().is_empty())
        .unwrap_or("")
        .to_ascii_lowercase()
        .replace(' ', "");
    if ext == "csv" && first == "name,sx,sy,sz,rx,ry,rz" {
        return text
            .lines()
            .enumerate()
            .skip(1)
            .filter(|(_, l)| !l.trim().is_empty())
            .map(|(i, l)| {
                let f: Vec<&str> = l.split(',').map(str::trim).collect();
                let v: Result<Vec<f64>, _> = f.iter().skip(1).map(|x| x.parse::<f64>()).collect();
                match (f.len(), v) {
                    (7, Ok(v)) if v.iter().all(|x| x.is_finite()) => Ok(Pair {
                        name: f[0].to_string(),
                        scanner: Point3::new(v[0], v[1], v[2]),
                        robot: Point3::new(v[3], v[4], v[5]),
                    }),
                    _ => anyhow::bail!(
                        "{}: line {}: expected name and six finite numbers, found '{l}'",
                        path.display(),
                        i + 1
                    ),
                }
            })
            .collect();
    }
    let designation = match flange {
        Some(f) => Some(f.to_string()),
        None => Session::read(path)?.flange,
    };
    let tcp = TcpSettings {
        flange: designation
            .as_deref()
            .map(FlangeSpec::from_designation)
            .transpose()?,
        seed,
        ..TcpSettings::default()
    };
    let cal = calibrate(
        path,
        &CalibOptions {
            tcp,
            seed,
            ..CalibOptions::default()
        },
        &|_, _| {},
    )?;
    Ok(cal
        .positions
        .iter()
        .filter(|p| p.used)
        .map(|p| Pair {
            name: p.name.clone(),
            scanner: Point3::from(p.tcp_scanner.expect("used positions are measured")),
            robot: Point3::from(p.tcp_robot),
        })
        .collect())
}

pub fn run(args: &StudyArgs, json: bool, seed: u64) -> anyhow::Result<()> {
    let pairs = load_pairs(&args.input, args.flange.as_deref(), seed)?;
    let n = pairs.len();
    let ks = match &args.k {
        Some(text) => parse_k(text)?,
        None => (4..=n.saturating_sub(3).max(4))
            .filter(|&k| k < n)
            .collect(),
    };
    let study = run_study(
        &pairs,
        &StudyOptions {
            ks,
            thresholds_mm: args.thresholds.clone(),
            max_subsets: args.max_subsets,
            seed,
        },
    )?;
    let text = super::document("flangecal.study/1", "input", &args.input, &study)?;
    if let Some(dir) = &args.out {
        let mut inputs = vec![file_entry("input", &args.input)];
        inputs.push((
            "settings".into(),
            format!(
                "k {}, thresholds {:?} mm, max subsets {}",
                args.k.as_deref().unwrap_or("4..n-3"),
                args.thresholds,
                args.max_subsets
            ),
        ));
        let report = super::report(
            "flangecal leave-k-out study",
            inputs,
            vec![study_section(&study)],
            seed,
        );
        let documents = vec![("study.json".to_string(), text.clone())];
        super::write_outputs(dir, documents, &report, args.force)?;
    }
    if json {
        outln!("{}", text.trim_end());
        return Ok(());
    }
    outln!("{n} positions; error = norm of the mean held-out residual (mm)");
    let head: Vec<String> = args.thresholds.iter().map(|t| format!("<{t}")).collect();
    outln!(
        "{:>3} {:>9} {:>8} {:>8} {:>8} {:>8}  {}",
        "k",
        "subsets",
        "mean",
        "p50",
        "p95",
        "max",
        head.join("  ")
    );
    for s in &study.by_k {
        let frac: Vec<String> = args
            .thresholds
            .iter()
            .map(|t| format!("{:>5.1}%", 100.0 * s.p_below[&format!("{t}")]))
            .collect();
        let mark = if s.sampled { "*" } else { " " };
        outln!(
            "{:>3} {:>8}{mark} {:>8.4} {:>8.4} {:>8.4} {:>8.4}  {}",
            s.k,
            s.subsets,
            s.mean_norm_mm,
            s.p50_norm_mm,
            s.p95_norm_mm,
            s.max_norm_mm,
            frac.join(" ")
        );
    }
    for (t, k) in &study.recommended_k {
        match k {
            Some(k) => outln!("below {t} mm in 95 % of subsets from k = {k}"),
            None => outln!("below {t} mm in 95 % of subsets: not reached by any k studied"),
        }
    }
    outln!(
        "best subset  {} ({:.4} mm)",
        study.best_subset.0.join(" "),
        study.best_subset.1
    );
    outln!(
        "worst subset {} ({:.4} mm)",
        study.worst_subset.0.join(" "),
        study.worst_subset.1
    );
    Ok(())
}
