//! Report sections for a calibration, a leave-k-out study and a setting-ring check: tables of
//! the figures and the charts a person checks them with.

use super::document::{Section, Table};
use super::svg::{Chart, Mark, Series};
use crate::calib::Study;
use crate::flange::edge::median_by_angle;
use crate::ring_check::{RingCheck, Wall};
use crate::schema::CalibrationDoc;
use nalgebra::Vector3;

fn mm(v: f64) -> String {
    format!("{v:.4}")
}

/// A magnification that draws `largest` (mm) at about `room` (mm): 1, 2 or 5 × 10ⁿ, at
/// least 1.
fn round_gain(room: f64, largest: f64) -> f64 {
    if largest <= 0.0 {
        return 1.0;
    }
    let raw = (room / largest).max(1.0);
    let mag = 10f64.powf(raw.log10().floor());
    [5.0, 2.0, 1.0]
        .iter()
        .map(|m| m * mag)
        .find(|g| *g <= raw)
        .unwrap_or(mag)
}

/// One position's edge points as the report draws them: each point's angle around the fitted
/// circle and its radial residual (deg, mm), and the circle's radius (mm).
#[derive(Debug, Clone, PartialEq)]
pub struct EdgeProfile {
    /// The position's name.
    pub name: String,
    /// (angle in deg, radial residual in mm) per edge point.
    pub residuals: Vec<(f64, f64)>,
    /// The fitted edge radius (mm).
    pub radius_mm: f64,
}

/// The calibration: transform, residual per position and axis, the positions' layout seen from
/// the scanner, each position's edge, and the standard errors.
pub fn calibration_section(cal: &CalibrationDoc, edges: &[EdgeProfile]) -> Section {
    let used = cal.positions.iter().filter(|p| p.used).count();
    let u = &cal.uncertainty;
    let mut paragraphs = vec![format!(
        "scanner_to_base from {used} of {} positions: RMS residual {:.4} mm. Standard errors by bootstrap over the positions used ({} resamples), per axis of the base frame:",
        cal.positions.len(),
        cal.rmse_mm,
        u.resamples,
    )];
    if let Some(note) = &u.note {
        paragraphs.push(format!("Standard errors {note}."));
    }
    let row = |name: &str, v: &Option<[f64; 3]>, digits: usize| {
        std::iter::once(name.to_string())
            .chain(
                (0..3).map(|k| v.map_or("not estimated".into(), |v| format!("{:.digits$}", v[k]))),
            )
            .collect::<Vec<String>>()
    };
    let uncertainty = Table {
        header: ["standard error", "x", "y", "z"].map(String::from).to_vec(),
        rows: vec![
            row("translation (mm)", &u.translation_mm, 4),
            row("rotation (deg)", &u.rotation_deg, 5),
            row("a point at the positions' centre (mm)", &u.point_mm, 4),
        ],
    };
    paragraphs.extend(cal.warnings.iter().map(|w| format!("Warning: {w}")));
    let matrix = Table {
        header: vec![
            "scanner_to_base".into(),
            "x".into(),
            "y".into(),
            "z".into(),
            "t (mm)".into(),
        ],
        rows: cal
            .scanner_to_base
            .iter()
            .zip(["row 1", "row 2", "row 3", "row 4"])
            .map(|(r, name)| {
                std::iter::once(name.to_string())
                    .chain(r.iter().map(|v| format!("{v:.6}")))
                    .collect()
            })
            .collect(),
    };
    let positions = Table {
        header: [
            "position",
            "TCP scanner (mm)",
            "TCP robot (mm)",
            "residual x",
            "y",
            "z (mm)",
            "used",
        ]
        .map(String::from)
        .to_vec(),
        rows: cal
            .positions
            .iter()
            .map(|p| {
                let tcp = p.tcp_scanner.map_or("-".into(), |t| {
                    format!("{:.3}, {:.3}, {:.3}", t[0], t[1], t[2])
                });
                let r = p.residual_mm;
                let cell = |i: usize| r.map_or("-".into(), |r| format!("{:+.4}", r[i]));
                vec![
                    p.name.clone(),
                    tcp,
                    format!(
                        "{:.3}, {:.3}, {:.3}",
                        p.tcp_robot[0], p.tcp_robot[1], p.tcp_robot[2]
                    ),
                    cell(0),
                    cell(1),
                    cell(2),
                    match (&p.reason, p.used) {
                        (_, true) => "yes".into(),
                        (Some(why), false) => format!("no: {why}"),
                        (None, false) => "no".into(),
                    },
                ]
            })
            .collect(),
    };
    let axis = |i: usize, name: &str| Series {
        name: name.into(),
        points: cal
            .positions
            .iter()
            .enumerate()
            .filter_map(|(k, p)| p.residual_mm.map(|r| ((k + 1) as f64, r[i])))
            .collect(),
        error: Vec::new(),
        mark: Mark::Points,
    };
    let residuals = Chart {
        title: "Residual per position (robot − transformed scanner TCP)".into(),
        x_label: "position (1 … n, manifest order)".into(),
        y_label: "residual (mm)".into(),
        series: vec![axis(0, "x"), axis(1, "y"), axis(2, "z")],
        references: vec![(0.0, String::new())],
        ..Chart::default()
    };
    // Residual vectors drawn at each position, scaled so the largest is 15 % of the spread;
    // with a model that is not rigid, the rigid part's residuals too ("before"), at one gain.
    let m = &cal.scanner_to_base;
    let rigid_residual = |p: &crate::schema::PositionDoc| {
        let s = p.tcp_scanner?;
        Some(std::array::from_fn::<f64, 3, _>(|i| {
            p.tcp_robot[i] - (0..3).map(|j| m[i][j] * s[j]).sum::<f64>() - m[i][3]
        }))
    };
    let before = cal.model != crate::calib::ModelKind::Rigid;
    let largest = cal
        .positions
        .iter()
        .filter_map(|p| p.residual_mm)
        .chain(
            cal.positions
                .iter()
                .filter_map(|p| rigid_residual(p).filter(|_| before)),
        )
        .map(|r| Vector3::from(r).norm())
        .fold(0.0, f64::max);
    let span = cal.spread_mm.iter().copied().fold(0.0, f64::max).max(1.0);
    let gain = round_gain(0.15 * span, largest);
    let layout = |a: usize, b: usize, rigid: bool, title: &str, xl: &str, yl: &str| Chart {
        arrows: cal
            .positions
            .iter()
            .filter_map(|p| {
                let r = if rigid {
                    rigid_residual(p)?
                } else {
                    p.residual_mm?
                };
                let t = p.tcp_scanner?;
                // The residual is in the base frame; drawn in the scanner's axes it is rotated
                // back by Rᵀ so it points the way it does in the picture.
                let rs = Vector3::from_fn(|i, _| (0..3).map(|j| m[j][i] * r[j]).sum::<f64>());
                Some(((t[a], t[b]), (t[a] + gain * rs[a], t[b] + gain * rs[b])))
            })
            .collect(),
        equal_aspect: false,
        title: title.into(),
        x_label: xl.into(),
        y_label: yl.into(),
        series: vec![
            Series {
                name: "used".into(),
                points: cal
                    .positions
                    .iter()
                    .filter(|p| p.used)
                    .filter_map(|p| p.tcp_scanner.map(|t| (t[a], t[b])))
                    .collect(),
                error: Vec::new(),
                mark: Mark::Points,
            },
            Series {
                name: "excluded".into(),
                points: cal
                    .positions
                    .iter()
                    .filter(|p| !p.used)
                    .filter_map(|p| p.tcp_scanner.map(|t| (t[a], t[b])))
                    .collect(),
                error: Vec::new(),
                mark: Mark::Points,
            },
        ],
        references: Vec::new(),
        boxes: Vec::new(),
    };
    let edge_chart = Chart {
        title: "Edge points per position: radial residual against angle (10° bins)".into(),
        x_label: "angle around the edge (deg)".into(),
        y_label: "median radial residual (mm)".into(),
        series: edges
            .iter()
            .filter(|p| !p.residuals.is_empty())
            .map(|p| Series {
                name: p.name.clone(),
                points: median_by_angle(&p.residuals, 10.0),
                error: Vec::new(),
                mark: Mark::Line,
            })
            .collect(),
        references: vec![(0.0, String::new())],
        ..Chart::default()
    };
    // The position whose edge points scatter most, drawn as points around its fitted circle
    // with the radial residuals magnified.
    let rms = |r: &[(f64, f64)]| {
        (r.iter().map(|x| x.1 * x.1).sum::<f64>() / r.len().max(1) as f64).sqrt()
    };
    let worst_edge = edges
        .iter()
        .filter(|p| !p.residuals.is_empty())
        .max_by(|a, b| rms(&a.residuals).total_cmp(&rms(&b.residuals)));
    let mut charts_extra = Vec::new();
    if let Some(p) = worst_edge {
        let radius = p.radius_mm;
        let largest = p.residuals.iter().map(|r| r.1.abs()).fold(0.0, f64::max);
        let gain = round_gain(0.15 * radius, largest);
        let at = |angle_deg: f64, rr: f64| {
            let a = angle_deg.to_radians();
            (rr * a.cos(), rr * a.sin())
        };
        charts_extra.push((
            "calibration-edge-worst".to_string(),
            Chart {
                title: format!(
                    "Edge of {} (the most scattered, RMS {:.4} mm): points and fitted circle, residuals × {gain}",
                    p.name,
                    rms(&p.residuals)
                ),
                x_label: "in the face plane (mm)".into(),
                y_label: "in the face plane (mm)".into(),
                series: vec![
                    Series {
                        name: "edge points".into(),
                        points: p.residuals.iter().map(|&(a, r)| at(a, radius + gain * r)).collect(),
                        error: Vec::new(),
                        mark: Mark::Dots,
                    },
                    Series {
                        name: format!("fitted circle, r = {radius:.4} mm"),
                        points: (0..=180).map(|i| at(2.0 * i as f64, radius)).collect(),
                        error: Vec::new(),
                        mark: Mark::Curve,
                    },
                ],
                references: Vec::new(),
                boxes: Vec::new(),
                arrows: Vec::new(),
                equal_aspect: true,
            },
        ));
    }
    let models = Table {
        header: [
            "model",
            "parameters",
            "CV mean (mm)",
            "CV RMS (mm)",
            "CV max (mm)",
            "used",
        ]
        .map(String::from)
        .to_vec(),
        rows: cal
            .models
            .iter()
            .map(|m| {
                vec![
                    m.name.name().to_string(),
                    m.parameters.to_string(),
                    format!("{:.4} ± {:.4}", m.cv_mean_mm, m.cv_se_mm),
                    format!("{:.4}", m.cv_rms_mm),
                    format!("{:.4}", m.cv_max_mm),
                    if m.name == cal.model { "yes" } else { "" }.into(),
                ]
            })
            .collect(),
    };
    paragraphs.push(format!(
        "Model: {}. Each model's error is cross-validated over the positions used (leave-one-out: each position's robot TCP against where the model fitted without it puts it); the residuals below are under the model used, the standard errors above of its rigid part.",
        cal.model.name()
    ));
    let after = if before {
        format!("after: the {} model's ", cal.model.name())
    } else {
        String::new()
    };
    let mut section = Section {
        heading: "Calibration".into(),
        paragraphs,
        tables: std::iter::once(uncertainty)
            .chain([matrix, models, positions])
            .chain(pose_based_table(cal))
            .collect(),
        charts: vec![
            ("calibration-residuals".into(), residuals),
            ("calibration-edges".into(), edge_chart),
            (
                "calibration-layout-xy".into(),
                layout(
                    0,
                    1,
                    false,
                    &format!(
                        "Positions seen from the scanner (x–y); arrows: {after}residuals × {gain}"
                    ),
                    "x scanner (mm)",
                    "y scanner (mm)",
                ),
            ),
            (
                "calibration-layout-xz".into(),
                layout(
                    0,
                    2,
                    false,
                    &format!("Positions in depth (x–z); arrows: {after}residuals × {gain}"),
                    "x scanner (mm)",
                    "z scanner (mm)",
                ),
            ),
        ],
        figures: Vec::new(),
    };
    section.charts.extend(charts_extra);
    if before {
        for (stem, b, view, yl) in [
            (
                "calibration-layout-xy-rigid",
                1,
                "seen from the scanner (x–y)",
                "y scanner (mm)",
            ),
            (
                "calibration-layout-xz-rigid",
                2,
                "in depth (x–z)",
                "z scanner (mm)",
            ),
        ] {
            let title =
                format!("Before: positions {view}; arrows: the rigid part's residuals × {gain}");
            let chart = layout(0, b, true, &title, "x scanner (mm)", yl);
            section.charts.push((stem.into(), chart));
        }
    }
    section
        .charts
        .push(("calibration-models".into(), models_chart(cal)));
    section
}

/// Each model's cross-validated mean error with its standard error, one series per model.
fn models_chart(cal: &CalibrationDoc) -> Chart {
    Chart {
        title: format!(
            "Cross-validated error per model (mean ± standard error, leave-one-out); used: {}",
            cal.model.name()
        ),
        x_label: "parameters".into(),
        y_label: "held-out error (mm)".into(),
        series: cal
            .models
            .iter()
            .map(|m| Series {
                name: m.name.name().into(),
                points: vec![(m.parameters as f64, m.cv_mean_mm)],
                error: vec![m.cv_se_mm],
                mark: Mark::Points,
            })
            .collect(),
        ..Chart::default()
    }
}

/// The study: statistics per k, the recommended k per threshold, and charts of the error and
/// of the probability of reaching each threshold against k.
pub fn study_section(study: &Study) -> Section {
    let header: Vec<String> = [
        "k",
        "subsets",
        "mean x",
        "mean y",
        "mean z",
        "mean |e|",
        "p95 |e|",
        "max |e| (mm)",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain(study.by_k.first().map_or(Vec::new(), |k| {
        k.p_below.keys().map(|t| format!("P(<{t} mm)")).collect()
    }))
    .collect();
    let rows = study
        .by_k
        .iter()
        .map(|k| {
            let mut r = vec![
                format!("{}{}", k.k, if k.sampled { " (sampled)" } else { "" }),
                k.subsets.to_string(),
                format!("{:+.4}", k.mean_error_mm[0]),
                format!("{:+.4}", k.mean_error_mm[1]),
                format!("{:+.4}", k.mean_error_mm[2]),
                mm(k.mean_norm_mm),
                mm(k.p95_norm_mm),
                mm(k.max_norm_mm),
            ];
            r.extend(k.p_below.values().map(|p| format!("{:.1} %", 100.0 * p)));
            r
        })
        .collect();
    let recommended: Vec<String> = study
        .recommended_k
        .iter()
        .map(|(t, k)| match k {
            Some(k) => format!("{t} mm: k ≥ {k}"),
            None => format!("{t} mm: not reached"),
        })
        .collect();
    let line = |name: &str, f: &dyn Fn(&crate::calib::KStats) -> f64| Series {
        name: name.into(),
        points: study.by_k.iter().map(|k| (k.k as f64, f(k))).collect(),
        error: Vec::new(),
        mark: Mark::Line,
    };
    let errors = Chart {
        title: "Validation error against the number of positions k".into(),
        x_label: "k (positions used to calibrate)".into(),
        y_label: "error norm (mm)".into(),
        series: vec![
            line("mean", &|k| k.mean_norm_mm),
            line("p50", &|k| k.p50_norm_mm),
            line("p95", &|k| k.p95_norm_mm),
            line("max", &|k| k.max_norm_mm),
        ],
        references: Vec::new(),
        ..Chart::default()
    };
    let distribution = Chart {
        title: "Error-norm distribution per k (box: quartiles, red: median, whiskers: min–max)"
            .into(),
        x_label: "k".into(),
        y_label: "error norm (mm)".into(),
        series: Vec::new(),
        references: study.by_k.first().map_or(Vec::new(), |k| {
            k.p_below
                .keys()
                .filter_map(|t| t.parse::<f64>().ok())
                .filter(|&t| {
                    t <= 1.05 * study.by_k.iter().map(|k| k.max_norm_mm).fold(0.0, f64::max)
                })
                .map(|t| (t, format!("{t} mm")))
                .collect()
        }),
        boxes: study
            .by_k
            .iter()
            .map(|k| {
                (
                    k.k as f64,
                    [
                        k.min_norm_mm,
                        k.p25_norm_mm,
                        k.p50_norm_mm,
                        k.p75_norm_mm,
                        k.max_norm_mm,
                    ],
                )
            })
            .collect(),
        ..Chart::default()
    };
    let axes = Chart {
        title: "Mean signed error per axis against k (bars: mean |error|)".into(),
        x_label: "k".into(),
        y_label: "mean error (mm)".into(),
        series: (0..3)
            .map(|i| Series {
                name: ["x", "y", "z"][i].into(),
                points: study
                    .by_k
                    .iter()
                    .map(|k| (k.k as f64, k.mean_error_mm[i]))
                    .collect(),
                error: study.by_k.iter().map(|k| k.mean_abs_error_mm[i]).collect(),
                mark: Mark::Line,
            })
            .collect(),
        references: vec![(0.0, String::new())],
        ..Chart::default()
    };
    let thresholds: Vec<String> = study
        .by_k
        .first()
        .map_or(Vec::new(), |k| k.p_below.keys().cloned().collect());
    let probability = Chart {
        title: "Probability that a subset of k positions reaches each accuracy".into(),
        x_label: "k".into(),
        y_label: "fraction of subsets below threshold".into(),
        series: thresholds
            .iter()
            .map(|t| Series {
                name: format!("< {t} mm"),
                points: study
                    .by_k
                    .iter()
                    .map(|k| (k.k as f64, k.p_below[t]))
                    .collect(),
                error: Vec::new(),
                mark: Mark::Line,
            })
            .collect(),
        references: vec![(0.95, "95 %".into())],
        ..Chart::default()
    };
    Section {
        heading: "Leave-k-out study".into(),
        paragraphs: vec![
            format!(
                "{} positions; for each k every subset (or a seeded random sample where marked) calibrates, the other positions validate (error = mean of the held-out residual vectors, and its norm).",
                study.n
            ),
            format!("Smallest k reaching each threshold in 95 % of subsets: {}.", recommended.join("; ")),
            format!(
                "Best subset: {} ({:.4} mm); worst: {} ({:.4} mm).",
                study.best_subset.0.join(" "),
                study.best_subset.1,
                study.worst_subset.0.join(" "),
                study.worst_subset.1
            ),
        ],
        tables: vec![Table { header, rows }],
        charts: vec![
            ("study-error".into(), errors),
            ("study-distribution".into(), distribution),
            ("study-axes".into(), axes),
            ("study-probability".into(), probability),
        ],
        figures: Vec::new(),
    }
}

/// The setting-ring check: per-cloud diameter and centre (mean ± std), error, wall diameter,
/// and the diameters against the nominal and its tolerance band.
pub fn ring_section(c: &RingCheck) -> Section {
    let rows = c
        .positions
        .iter()
        .enumerate()
        .map(|(i, p)| {
            vec![
                format!("{} {}", i + 1, p.cloud),
                format!("{:.4} ± {:.4}", p.diameter_mean_mm, p.diameter_std_mm),
                format!("{:+.1}", p.diameter_error_mm * 1000.0),
                format!("{:.4} ± {:.4}", p.center_mean_mm[0], p.center_std_mm[0]),
                format!("{:.4} ± {:.4}", p.center_mean_mm[1], p.center_std_mm[1]),
                format!("{:.4} ± {:.4}", p.center_mean_mm[2], p.center_std_mm[2]),
                match &p.wall {
                    Some(Wall::Fitted(w)) => {
                        format!("{:.4} ± {:.4}", w.diameter_mm, w.diameter_std_mm)
                    }
                    Some(Wall::NotSeen { .. }) => "not in view".into(),
                    None => "-".into(),
                },
                if p.pass { "pass".into() } else { "FAIL".into() },
            ]
        })
        .collect();
    let diameters = Chart {
        title: "Bore diameter per position (bars: ± std over repeats)".into(),
        x_label: "position".into(),
        y_label: "diameter (mm)".into(),
        series: vec![Series {
            name: format!("{} method", c.method),
            points: c
                .positions
                .iter()
                .enumerate()
                .map(|(i, p)| ((i + 1) as f64, p.diameter_mean_mm))
                .collect(),
            error: c.positions.iter().map(|p| p.diameter_std_mm).collect(),
            mark: Mark::Points,
        }],
        references: vec![
            (
                c.nominal_diameter_mm,
                format!("nominal {:.4}", c.nominal_diameter_mm),
            ),
            (
                c.nominal_diameter_mm + c.tolerance_mm,
                format!("+{:.4}", c.tolerance_mm),
            ),
            (
                c.nominal_diameter_mm - c.tolerance_mm,
                format!("−{:.4}", c.tolerance_mm),
            ),
        ],
        ..Chart::default()
    };
    let errors = match (c.diameter_error_mm, c.mean_error_mm) {
        (Some(worst), Some(mean)) => format!(
            "worst |mean − nominal| {:.1} µm, mean error {:+.1} µm",
            worst * 1000.0,
            mean * 1000.0
        ),
        _ => "no cloud gave a measurement".into(),
    };
    let mut paragraphs = vec![format!(
        "Certified bore {:.4} mm, tolerance ±{:.4} mm, {} repeats per cloud ({} method): {errors}. Result: {}.",
        c.nominal_diameter_mm,
        c.tolerance_mm,
        c.repeat,
        c.method,
        if c.pass { "PASS" } else { "FAIL" }
    )];
    paragraphs.extend(
        c.failures
            .iter()
            .map(|f| format!("{}: no measurement: {}", f.cloud, f.reason)),
    );
    if let Some(s) = &c.scan_to_scan {
        paragraphs.push(format!(
            "Scan to scan ({} scans of one position): diameter {:.4} ± {:.4} mm; centre ± {:.4} / {:.4} / {:.4} mm.",
            s.scans, s.diameter.mean, s.diameter.std, s.center[0].std, s.center[1].std, s.center[2].std
        ));
    }
    Section {
        heading: "Setting-ring check".into(),
        paragraphs,
        tables: vec![Table {
            header: [
                "cloud",
                "diameter (mm)",
                "error (µm)",
                "centre x (mm)",
                "centre y (mm)",
                "centre z (mm)",
                "wall Ø (mm)",
                "verdict",
            ]
            .map(String::from)
            .to_vec(),
            rows,
        }],
        charts: vec![("ring-diameters".into(), diameters)],
        figures: Vec::new(),
    }
}

/// The pose-based solvers beside the point fit (`calibrate --solver`), when they ran: the point
/// fit's row, then one per method (held-out TCP error, rotation and centroid against the point
/// fit, rotation σ, agreement).
pub(crate) fn pose_based_table(cal: &CalibrationDoc) -> Option<Table> {
    let p = cal.pose_based.as_ref()?;
    let f = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.4}"));
    let point_cv = cal
        .models
        .iter()
        .find(|m| m.name == crate::calib::ModelKind::Rigid)
        .map(|m| m.cv_mean_mm);
    let norm = |v: Option<[f64; 3]>| v.map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt());
    let mut rows = vec![vec![
        "points (rigid)".to_string(),
        f(point_cv),
        "-".into(),
        "-".into(),
        f(norm(cal.uncertainty.rotation_deg)),
        "-".into(),
    ]];
    rows.extend(p.results.iter().map(|m| {
        vec![
            m.result.method.clone(),
            f(m.loo_mean_mm),
            f(m.rotation_vs_points_deg),
            f(m.offset_vs_points_mm),
            f(norm(
                m.result.uncertainty.as_ref().and_then(|u| u.rotation_deg),
            )),
            m.agrees_with_points
                .map_or("-", |a| if a { "yes" } else { "no" })
                .to_string(),
        ]
    }));
    Some(Table {
        header: [
            "pose-based method",
            "held-out TCP error (mm)",
            "rotation vs points (°)",
            "centroid vs points (mm)",
            "rotation σ (°)",
            "agrees",
        ]
        .map(String::from)
        .to_vec(),
        rows,
    })
}
