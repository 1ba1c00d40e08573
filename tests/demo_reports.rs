//! `flangecal demo` end to end: every report file is written, reports of the same seed are
//! byte-identical with the timestamp fixed (SOURCE_DATE_EPOCH), an existing demo is not
//! overwritten without --force, and report.html renders in headless Chromium (when the
//! machine has /usr/bin/chromium; .ci/run installs it): every chart is a non-empty SVG with
//! its series, and a screenshot is produced.

use std::path::Path;
use std::process::Command;

fn demo(out: &Path, extra: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_flangecal"))
        .args([
            "demo",
            "--out",
            out.to_str().unwrap(),
            "--spacing",
            "0.2",
            "--repeat",
            "3",
        ])
        .args(extra)
        .env("SOURCE_DATE_EPOCH", "1796932800")
        .output()
        .unwrap()
}

const CHARTS: [&str; 11] = [
    "calibration-residuals",
    "calibration-edges",
    "calibration-edge-worst",
    "calibration-layout-xy",
    "calibration-layout-xz",
    "calibration-models",
    "study-error",
    "study-distribution",
    "study-axes",
    "study-probability",
    "ring-diameters",
];

#[test]
fn demo_writes_reproducible_reports_that_render_in_a_browser() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    let out = demo(&a, &[]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    for line in [
        "TCP accuracy",
        "calibration",
        "study",
        "setting ring",
        "reports",
    ] {
        assert!(text.contains(line), "{text}");
    }
    for f in [
        "calibration.json",
        "study.json",
        "ring.json",
        "report.md",
        "report.html",
        "session/session.toml",
        "session/truth.json",
        "ring/truth.json",
    ] {
        assert!(a.join(f).is_file(), "{f}");
    }
    for c in CHARTS {
        assert!(a.join(format!("{c}.svg")).is_file(), "{c}.svg");
    }
    // The same seed again: identical reports and documents; this time with --json, whose
    // headline is checked against the simulated truth: the TCP against the accuracy targets
    // (mean 5 µm, worst 10 µm at 0.12 mm spacing) scaled to this run's 0.2 mm (the residual is
    // the lattice's moiré, which scales with the spacing: tests/tcp_accuracy.rs), the
    // calibration within 3 of its own standard errors, the ring within the check's 10 µm.
    let again_json = demo(&b, &["--json"]);
    assert_eq!(again_json.status.code(), Some(0));
    let doc: flangecal::schema::DemoDoc = flangecal::schema::parse(
        std::path::Path::new("stdout"),
        &String::from_utf8_lossy(&again_json.stdout),
    )
    .unwrap();
    let h = doc.headline;
    println!("headline {h:?}");
    let scale = 0.2 / 0.12;
    assert!(
        h.tcp_error_um[0] <= 5.0 * scale && h.tcp_error_um[1] <= 10.0 * scale,
        "{:?}",
        h.tcp_error_um
    );
    // The calibration's errors against the simulated truth are within 3 of its own standard
    // errors (the bootstrap's): the rotation's, and at the volume's corners (182.6 mm from its
    // centre) the point's and the rotation's lever arm together.
    let cal: flangecal::schema::CalibrationDoc =
        flangecal::schema::read(&b.join("calibration.json")).unwrap();
    let norm = |v: Option<[f64; 3]>| nalgebra::Vector3::from(v.expect("estimated")).norm();
    let rotation_std_deg = norm(cal.uncertainty.rotation_deg);
    let corner_std_mm = norm(cal.uncertainty.point_mm) + rotation_std_deg.to_radians() * 182.6;
    println!(
        "calibration: worst {:.4} mm (σ at the corners {corner_std_mm:.4}), rotation {:.5}° (σ {rotation_std_deg:.5})",
        h.calibration_worst_mm, h.calibration_rotation_deg
    );
    assert!(
        h.calibration_worst_mm <= 3.0 * corner_std_mm,
        "{} mm against σ {corner_std_mm}",
        h.calibration_worst_mm
    );
    assert!(
        h.calibration_rotation_deg <= 3.0 * rotation_std_deg,
        "{}° against σ {rotation_std_deg}",
        h.calibration_rotation_deg
    );
    assert_eq!(h.recommended_k_0_1mm, Some(4));
    assert!(
        h.ring_error_um.is_some_and(|e| e <= 10.0),
        "{:?}",
        h.ring_error_um
    );
    for f in [
        "report.md",
        "report.html",
        "calibration.json",
        "study.json",
        "ring.json",
    ] {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        // Paths differ by the folder name only.
        let y = String::from_utf8(y)
            .unwrap()
            .replace(b.to_str().unwrap(), a.to_str().unwrap());
        assert!(
            String::from_utf8(x).unwrap() == y,
            "{f} differs between runs"
        );
    }
    // No silent overwrite.
    let again = demo(&a, &[]);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    let html = std::fs::read_to_string(a.join("report.html")).unwrap();
    assert!(html.contains("Generated 2026-12-10 20:00:00 UTC"));
    assert!(
        !html.contains("src=\"http") && !html.contains("href=\"http"),
        "no external assets"
    );

    let chromium = Path::new("/usr/bin/chromium");
    if !chromium.exists() {
        println!("note: /usr/bin/chromium not found; the browser rendering check is skipped");
        return;
    }
    let browser = |args: &[&str]| {
        Command::new(chromium)
            .args([
                "--headless",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-quic",
                "--no-first-run",
                "--disable-background-networking",
                "--disable-component-update",
                "--disable-sync",
            ])
            .arg(format!(
                "--user-data-dir={}",
                dir.path().join("profile").display()
            ))
            .args(args)
            .arg(format!("file://{}", a.join("report.html").display()))
            .output()
            .unwrap()
    };
    let dom = browser(&["--dump-dom"]);
    assert!(
        dom.status.success(),
        "{}",
        String::from_utf8_lossy(&dom.stderr)
    );
    let dom = String::from_utf8_lossy(&dom.stdout);
    for c in CHARTS {
        let start = dom
            .find(&format!("<figure id=\"{c}\">"))
            .unwrap_or_else(|| panic!("figure {c} in the rendered page"));
        let end = start + dom[start..].find("</figure>").unwrap();
        let fig = &dom[start..end];
        assert!(
            fig.contains("<svg") && fig.contains("</svg>"),
            "{c}: an SVG"
        );
        let marks = fig.matches("<circle").count() + fig.matches("class=\"box\"").count();
        assert!(marks > 0, "{c}: no data drawn");
        assert!(
            fig.contains("class=\"series\"") || fig.contains("class=\"boxes\""),
            "{c}: series"
        );
    }
    // The residual chart has the three axes' series, the probability chart one per threshold.
    assert!(dom.contains("data-name=\"x\"") && dom.contains("data-name=\"z\""));
    assert!(dom.contains("data-name=\"&lt; 0.1 mm\""));
    // The layouts carry one residual arrow per measured position.
    assert!(dom.matches("class=\"arrow\"").count() >= 2 * 12);
    // One picture per position: the 13 flange positions and the 5 ring scans, each a thumbnail
    // holding its drawn face (cells), edge samples and fitted circle, the face's cells drawn.
    let thumbs: Vec<&str> = dom.split("<figure class=\"thumb").skip(1).collect();
    assert_eq!(thumbs.len(), 13 + 5);
    for (k, name) in (1..=13).map(|k| (k, format!("p{k:02}"))) {
        let id = format!("id=\"face-{k:02}-{name}\"");
        let fig = thumbs
            .iter()
            .find(|t| t.contains(&id))
            .unwrap_or_else(|| panic!("{name}: its picture in the rendered page"));
        let fig = &fig[..fig.find("</figure>").unwrap()];
        for part in [
            "<svg",
            "class=\"face\"",
            "class=\"edge\"",
            "class=\"fitted\"",
        ] {
            assert!(fig.contains(part), "{name}: {part}");
        }
        assert!(fig.matches("h0").count() > 500, "{name}: the face drawn");
        assert!(fig.contains(&format!("{name}: ")), "{name}: its verdict");
    }
    assert_eq!(
        thumbs
            .iter()
            .filter(|t| t.contains("-p0") && t.contains(".laz: "))
            .count(),
        5,
        "the ring scans' pictures"
    );
    let png = dir.path().join("report.png");
    let shot = browser(&[
        "--window-size=900,1400",
        &format!("--screenshot={}", png.display()),
    ]);
    assert!(
        shot.status.success(),
        "{}",
        String::from_utf8_lossy(&shot.stderr)
    );
    let bytes = std::fs::read(&png).unwrap();
    assert!(
        bytes.len() > 10_000 && bytes.starts_with(b"\x89PNG"),
        "a screenshot"
    );
}
