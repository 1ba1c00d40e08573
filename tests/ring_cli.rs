//! `flangecal ring` end to end on the shipped ring scan: the JSON read back as a
//! `flangecal.ring/1` document, the
//! diameter against the scan's truth, exit code 1 outside tolerance, 2 on bad input, and --out
//! never overwriting without --force.

use flangecal::schema::{self, RingDoc};
use flangecal::sim::Truth;
use std::path::{Path, PathBuf};

#[path = "support/cli.rs"]
mod cli;
use cli::flangecal;

fn ring_cloud() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("clouds/ring/p01.laz")
}

#[test]
fn json_reads_back_as_a_ring_document_and_the_diameter_matches_the_truth() {
    let cloud = ring_cloud();
    let out = flangecal(&[
        "ring",
        cloud.to_str().unwrap(),
        "--nominal",
        "39.996",
        "--repeat",
        "5",
        "--json",
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let doc: RingDoc = schema::parse(Path::new("stdout"), &text).unwrap();
    assert_eq!(schema::to_json(&doc), text, "reads back to the same text");
    let v = &doc.check;
    assert_eq!(v.nominal_diameter_mm, 39.996);
    assert!(v.pass);
    let p = &v.positions[0];
    assert_eq!(p.cloud, cloud.to_str().unwrap());
    let truth: Truth = schema::read(&ring_cloud().with_file_name("truth.json")).unwrap();
    let d = p.diameter_mean_mm;
    assert!((d - 2.0 * truth.inner_radius).abs() < 0.01, "{d}");
    let err = v.diameter_error_mm.unwrap();
    assert!((err - (d - 39.996).abs()).abs() < 1e-12);
    let t = truth.positions[0].tcp_scanner;
    for (c, t) in p.center_mean_mm.iter().zip(t) {
        assert!((c - t).abs() < 0.02, "centre {c} vs {t}");
    }
}

#[test]
fn outside_tolerance_exits_1_with_the_table_and_bad_input_exits_2() {
    let cloud = ring_cloud();
    let out = flangecal(&[
        "ring",
        cloud.to_str().unwrap(),
        "--nominal",
        "40.1",
        "--repeat",
        "2",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("FAIL") && text.contains("result       FAIL"),
        "{text}"
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("outside ±0.0100 mm"));
    let bad = flangecal(&["ring", cloud.to_str().unwrap(), "--nominal", "-4"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--nominal"));
    let missing = flangecal(&["ring", "/nonexistent/ring.ply", "--nominal", "39.996"]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("/nonexistent/ring.ply"));
}

#[test]
fn out_writes_ring_json_and_refuses_to_overwrite() {
    let dir = tempfile::tempdir().unwrap();
    let cloud = ring_cloud();
    let args = [
        "ring",
        cloud.to_str().unwrap(),
        "--nominal",
        "39.996",
        "--repeat",
        "2",
        "--out",
        dir.path().to_str().unwrap(),
    ];
    assert_eq!(flangecal(&args).status.code(), Some(0));
    let first = std::fs::read_to_string(dir.path().join("ring.json")).unwrap();
    // The report shows the scan's picture, inline in the page and beside the Markdown.
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    assert_eq!(
        html.matches("<figure class=\"thumb\"").count(),
        1,
        "one picture, passed"
    );
    let svg = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .find(|e| e.file_name().to_string_lossy().starts_with("face-01-"))
        .expect("face-01-….svg beside report.md");
    let svg = std::fs::read_to_string(svg.path()).unwrap();
    assert!(svg.contains("class=\"face\"") && svg.contains("quality ok"));
    let again = flangecal(&args);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    let mut forced = args.to_vec();
    forced.push("--force");
    assert_eq!(flangecal(&forced).status.code(), Some(0));
    // Same input and seed: the same document.
    assert_eq!(
        first,
        std::fs::read_to_string(dir.path().join("ring.json")).unwrap()
    );
}
