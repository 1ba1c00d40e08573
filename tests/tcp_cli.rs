//! `flangecal tcp` end to end: the JSON read back as a `flangecal.tcp/1` document (which writes
//! the same text again), the shipped session measured against its truth, debug output, and exit code 1 when no TCP can be measured.

#[path = "support/disc.rs"]
mod disc;

use flangecal::schema::{self, TcpDoc};
use flangecal::sim::Truth;
use nalgebra::Point3;
use std::path::Path;

#[path = "support/cli.rs"]
mod cli;
use cli::flangecal;

fn session() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("clouds/flange_session")
}

#[test]
fn json_reads_back_as_a_tcp_document_and_the_shipped_session_matches_its_truth() {
    let truth: Truth = schema::read(&session().join("truth.json")).unwrap();
    let mut errors = Vec::new();
    for p in &truth.positions {
        let cloud = session().join(&p.cloud);
        let out = flangecal(&[
            "tcp",
            "--json",
            "--flange",
            "ISO 9409-1-50-4-M6",
            cloud.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8(out.stdout).unwrap();
        let doc: TcpDoc = schema::parse(Path::new("stdout"), &text).unwrap();
        // What is read back writes the same text (every key kept, none added).
        assert_eq!(schema::to_json(&doc), text);
        assert_eq!(doc.file, cloud);
        let t = &doc.tcp;
        assert!(
            t.quality.ok && t.quality.failed.is_empty(),
            "{:?}",
            t.quality
        );
        assert!(t.timings.is_none(), "timings only with --timings");
        // Its rims are sharp: nothing below the face is seen all round.
        let rim = t
            .rim_profile
            .as_ref()
            .expect("the improved method looks for a rim");
        assert!(!rim.used && rim.depth_mm.is_none(), "{rim:?}");
        let d = (t.center - Point3::from(p.tcp_scanner)).norm();
        errors.push(d * 1000.0);
    }
    let mean = errors.iter().sum::<f64>() / errors.len() as f64;
    let worst = errors.iter().copied().fold(0.0, f64::max);
    println!(
        "shipped session (0.15 mm spacing): centre error mean {mean:.2} µm, worst {worst:.2} µm"
    );
    // The README's figures for this session (0.15 mm spacing, coarser than the targets'
    // 0.12 mm): mean 2.8 µm, worst 7.5 µm (4.4 and 9.5 before the lattice method handled mixed
    // pixels); the targets hold even unscaled to the spacing.
    assert!(
        mean <= 5.0 && worst <= 10.0,
        "mean {mean:.2} µm, worst {worst:.2} µm"
    );
}

#[test]
fn negative_coordinates_are_values_not_options() {
    let cloud = session().join("p01.laz");
    let cloud = cloud.to_str().unwrap();
    // "-0,0,0" is the default viewpoint; the sphere holds the whole cloud.
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().to_str().unwrap();
    for args in [
        vec![
            "tcp",
            cloud,
            "--viewpoint",
            "-0,0,0",
            "--crop-sphere",
            "-1,-1,-1,100000",
        ],
        vec![
            "simulate",
            "--out",
            out_dir,
            "--positions",
            "1",
            "--distortion",
            "-0.2",
        ],
    ] {
        let out = flangecal(&args);
        assert!(
            out.status.success(),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn debug_output_and_failures() {
    let dir = tempfile::tempdir().unwrap();
    let cloud = session().join("p01.laz");
    let debug = dir.path().join("dbg");
    let out = flangecal(&[
        "tcp",
        cloud.to_str().unwrap(),
        "--save-debug",
        debug.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    for f in ["face_inliers.ply", "ring_points.ply", "circle.ply"] {
        assert!(debug.join(f).is_file(), "{f}");
    }
    let again = flangecal(&[
        "tcp",
        cloud.to_str().unwrap(),
        "--save-debug",
        debug.to_str().unwrap(),
    ]);
    assert_eq!(again.status.code(), Some(2), "refuses to overwrite");
    // The picture: written, and never over an existing file without --force.
    let svg = dir.path().join("face.svg");
    let plot = |extra: &[&str]| {
        let mut args = vec!["tcp", cloud.to_str().unwrap(), "--flange", "50", "--plot"];
        args.push(svg.to_str().unwrap());
        args.extend_from_slice(extra);
        flangecal(&args)
    };
    assert!(plot(&[]).status.success());
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.starts_with("<svg")
            && text.contains("quality ok")
            && text.contains(r#"class="fitted""#)
    );
    assert_eq!(
        plot(&[]).status.code(),
        Some(2),
        "refuses to overwrite the picture"
    );
    assert!(plot(&["--force"]).status.success());
    // The same picture as a PNG, twice the SVG's 600 × 750 size.
    let png = dir.path().join("face.png");
    let out = flangecal(&[
        "tcp",
        cloud.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&png).unwrap();
    let be = |k: usize| u32::from_be_bytes(bytes[k..k + 4].try_into().unwrap());
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n") && (be(16), be(20)) == (1200, 1500));
    // A flat disc with no hole: no TCP, exit 1, the reason on stderr.
    let disc = dir.path().join("disc.xyz");
    std::fs::write(&disc, disc::flat_disc_xyz(0.0)).unwrap();
    let out = flangecal(&["tcp", disc.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("no plane with a hole"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The quality gate failing also exits 1, after printing the result.
    // (The outer circle is 31.5 mm; told it is 32.5, the radius check fails on the low side.)
    let out = flangecal(&[
        "tcp",
        cloud.to_str().unwrap(),
        "--method",
        "outer",
        "--radius",
        "32.5",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stdout).contains("FAILED: radius"));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("quality gate failed:") && err.contains("radius"),
        "{err}"
    );
    // A coverage above the whole circle is no setting at all.
    let out = flangecal(&["tcp", cloud.to_str().unwrap(), "--min-coverage", "361"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn a_rounded_rim_gives_its_axis_and_the_option_keeps_the_edge_centre() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("s");
    let sim = flangecal(&[
        "simulate",
        "--out",
        out_dir.to_str().unwrap(),
        "--positions",
        "2",
        "--spacing",
        "0.12",
        "--round",
        "0.5",
        "--seed",
        "3",
    ]);
    assert!(
        sim.status.success(),
        "{}",
        String::from_utf8_lossy(&sim.stderr)
    );
    let truth: Truth = schema::read(&out_dir.join("truth.json")).unwrap();
    for p in &truth.positions {
        let cloud = out_dir.join(&p.cloud);
        let measure = |extra: &[&str]| -> flangecal::flange::TcpEstimate {
            let mut args = vec!["tcp", "--json", "--flange", "50", cloud.to_str().unwrap()];
            args.extend_from_slice(extra);
            let out = flangecal(&args);
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            let text = String::from_utf8(out.stdout).unwrap();
            schema::parse::<TcpDoc>(Path::new("stdout"), &text)
                .unwrap()
                .tcp
        };
        let with = measure(&[]);
        let rim = with.rim_profile.as_ref().expect("looked for");
        assert!(rim.used, "{}: {rim:?}", p.name);
        let [top, bottom] = rim.depth_mm.unwrap();
        assert!(
            top > 0.0 && bottom > top && bottom <= 0.5 + top,
            "{top} {bottom}"
        );
        let err_um = (with.center - Point3::from(p.tcp_scanner)).norm() * 1000.0;
        assert!(err_um < 5.0, "{}: {err_um:.1} µm", p.name);
        let without = measure(&["--no-rim-profile"]);
        assert!(without.rim_profile.is_none());
        let shift_um = (without.center - with.center).norm() * 1000.0;
        assert!(
            (shift_um - rim.shift_mm.unwrap() * 1000.0).abs() < 0.1,
            "the option keeps the edge circle's centre, the reported shift away: {shift_um} µm"
        );
    }
}
