//! The `flangecal` binary end to end: `info` and `convert` on good files, and every kind of bad
//! input from the foundation issue: one line on stderr naming the file and the place, exit code
//! 2, never a panic.

use flangecal::schema::{self, InfoDoc};
use std::path::{Path, PathBuf};
use std::process::Output;

#[path = "support/cli.rs"]
mod cli;
use cli::flangecal;

/// The `info --json` document on stdout.
fn info_doc(out: &Output) -> InfoDoc {
    schema::parse(Path::new("stdout"), &String::from_utf8_lossy(&out.stdout)).unwrap()
}

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs `info` on `path` and checks the failure contract; returns the error line.
fn fails_cleanly(path: &Path, must_contain: &[&str]) -> String {
    let out = flangecal(&["info", path.to_str().unwrap()]);
    let err = stderr(&out);
    assert_eq!(
        out.status.code(),
        Some(2),
        "exit code for {}: {err}",
        path.display()
    );
    assert!(!err.contains("panicked"), "{err}");
    let lines: Vec<_> = err.lines().filter(|l| !l.starts_with("warning:")).collect();
    assert_eq!(lines.len(), 1, "one error line expected: {err}");
    assert!(
        lines[0].contains(path.file_name().unwrap().to_str().unwrap()),
        "names the file: {err}"
    );
    for m in must_contain {
        assert!(lines[0].contains(m), "'{m}' missing in: {err}");
    }
    lines[0].to_string()
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

#[test]
fn info_reports_format_points_bounds_and_attributes_as_json() {
    let out = flangecal(&[
        "info",
        "--json",
        fixture("ply/mesh_faces_first_le.ply").to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let j = info_doc(&out);
    assert_eq!(j.format, "ply");
    assert_eq!(j.points, 64);
    assert_eq!(j.dropped, 0);
    assert_eq!(j.bounds_min, [-40.0, -5.75, 700.0]);
    assert_eq!(j.bounds_max, [38.75, 5.25, 703.9375]);
    let attrs = j.attributes;
    assert_eq!(
        attrs,
        [
            "nx",
            "ny",
            "nz",
            "red",
            "green",
            "blue",
            "intensity",
            "confidence"
        ]
    );
}

#[test]
fn info_counts_dropped_non_finite_records_and_scales_units() {
    let out = flangecal(&[
        "info",
        "--json",
        fixture("ply/with_nan_rows.ply").to_str().unwrap(),
    ]);
    let j = info_doc(&out);
    assert_eq!((j.points, j.dropped, j.declared), (64, 2, Some(66)));
    let out = flangecal(&[
        "info",
        "--json",
        "--units",
        "m",
        fixture("text/metres.xyz").to_str().unwrap(),
    ]);
    let j = info_doc(&out);
    assert_eq!(j.bounds_min[0], -40.0);
    assert_eq!(j.units, "m");
    // The human form says the same.
    let out = flangecal(&["info", fixture("ply/with_nan_rows.ply").to_str().unwrap()]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("points      64, header declares 66")
            && text.contains("dropped     2 (2 non-finite"),
        "{text}"
    );
}

#[test]
fn metre_sized_cloud_with_mm_assumed_warns_naming_units() {
    let out = flangecal(&["info", fixture("text/metres.xyz").to_str().unwrap()]);
    assert!(out.status.success());
    assert!(
        stderr(&out).contains("warning:") && stderr(&out).contains("--units m"),
        "{}",
        stderr(&out)
    );
    let out = flangecal(&[
        "info",
        "--units",
        "m",
        fixture("text/metres.xyz").to_str().unwrap(),
    ]);
    assert!(!stderr(&out).contains("warning"), "{}", stderr(&out));
}

#[test]
fn convert_writes_the_format_of_the_extension_and_refuses_to_overwrite() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("out.las");
    let src = fixture("pcd/binary.pcd");
    let run = |extra: &[&str]| {
        let mut args = vec!["convert", src.to_str().unwrap(), out_path.to_str().unwrap()];
        args.extend_from_slice(extra);
        flangecal(&args)
    };
    assert!(run(&[]).status.success());
    let again = run(&[]);
    assert_eq!(again.status.code(), Some(2));
    assert!(stderr(&again).contains("--force"));
    assert!(run(&["--force"]).status.success());
    let info = flangecal(&["info", "--json", out_path.to_str().unwrap()]);
    let j = info_doc(&info);
    assert_eq!((j.format.as_str(), j.points), ("las", 64));
    let bad = flangecal(&[
        "convert",
        src.to_str().unwrap(),
        dir.path().join("out.obj").to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(stderr(&bad).contains("output format"), "{}", stderr(&bad));
}

#[test]
fn usage_errors_exit_2_and_help_has_examples() {
    assert_eq!(flangecal(&["info"]).status.code(), Some(2));
    assert_eq!(
        flangecal(&["info", "x.ply", "--units", "furlong"])
            .status
            .code(),
        Some(2)
    );
    let help = flangecal(&["info", "--help"]);
    assert!(String::from_utf8_lossy(&help.stdout).contains("Examples:"));
    // A negative number reaches the option's own check, which names it (it was once taken for
    // a flag: "unexpected argument '-0' found").
    for (args, option) in [
        (
            &["simulate", "--out", "x", "--spacing", "-0.1"][..],
            "--spacing",
        ),
        (
            &["simulate", "--out", "x", "--second-camera", "-150"][..],
            "--second-camera",
        ),
        (&["ring", "x.ply", "--nominal", "-40"][..], "--nominal"),
    ] {
        let out = flangecal(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = stderr(&out);
        assert!(
            err.contains(option) && err.contains("expected a positive number"),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn simulated_slots_must_be_well_formed_and_on_the_face() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s");
    let out = out.to_str().unwrap();
    for (slots, kind, said) in [
        ("4:3:19:21", "flange", "R2 − R1 at least W"),
        ("4:0:18:21", "flange", "expected N:W:R1:R2"),
        ("0:3:18:22", "flange", "expected N:W:R1:R2"),
        (
            "4:3:15:21",
            "flange",
            "between the centring hole's edge (15.75 mm",
        ),
        ("4:3:25:32", "flange", "the flange's rim (31.5 mm)"),
        ("4:3:18:22", "ring", "--slots describes a flange"),
    ] {
        let run = flangecal(&["simulate", "--out", out, "--kind", kind, "--slots", slots]);
        assert_eq!(run.status.code(), Some(2), "{slots} {kind}");
        assert!(
            stderr(&run).contains(said),
            "{slots} {kind}: {}",
            stderr(&run)
        );
        assert!(!std::path::Path::new(out).join("truth.json").exists());
    }
}

#[test]
fn empty_missing_directory_and_unknown_inputs() {
    let dir = tempfile::tempdir().unwrap();
    fails_cleanly(&write(dir.path(), "empty.ply", b""), &["empty (0 bytes)"]);
    fails_cleanly(
        &dir.path().join("missing.ply"),
        &["cannot read", "No such file"],
    );
    let sub = dir.path().join("scans.ply");
    std::fs::create_dir(&sub).unwrap();
    fails_cleanly(&sub, &["is a directory"]);
    fails_cleanly(
        &write(dir.path(), "cloud.bin", &[0, 1, 2, 3, 200, 17]),
        &["unknown format"],
    );
}

#[test]
fn random_bytes_with_a_ply_name() {
    let dir = tempfile::tempdir().unwrap();
    // Deterministic pseudo-random bytes (xorshift), not starting with "ply".
    let mut s: u64 = 0x9e37_79b9_7f4a_7c15;
    let bytes: Vec<u8> = (0..4096)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 24) as u8
        })
        .collect();
    fails_cleanly(
        &write(dir.path(), "noise.ply", &bytes),
        &["byte offset 0", "PLY signature"],
    );
    fails_cleanly(
        &write(dir.path(), "noise.las", &bytes),
        &["byte offset 0", "LASF"],
    );
    fails_cleanly(
        &write(dir.path(), "noise.e57", &bytes),
        &["byte offset 0", "ASTM-E57"],
    );
}

fn binary_ply(count: &str, rows: usize) -> Vec<u8> {
    let mut b = format!("ply\nformat binary_little_endian 1.0\nelement vertex {count}\nproperty float x\nproperty float y\nproperty float z\nend_header\n").into_bytes();
    for k in 0..rows {
        for v in [k as f32, 1.0, 2.0] {
            b.extend_from_slice(&v.to_le_bytes());
        }
    }
    b
}

#[test]
fn header_counts_larger_than_the_file_are_refused_without_allocating() {
    let dir = tempfile::tempdir().unwrap();
    let header_len = binary_ply("10", 0).len();
    // 10 declared, 3 whole rows present: the error points at the end of the third row.
    let line = fails_cleanly(
        &write(dir.path(), "short.ply", &binary_ply("10", 3)),
        &["file ends after record 3"],
    );
    assert!(
        line.contains(&format!("byte offset {}", header_len + 36)),
        "{line}"
    );
    // Absurd counts: refused at once (a 10^11 × 12-byte allocation would abort the process).
    fails_cleanly(
        &write(dir.path(), "absurd.ply", &binary_ply("100000000000", 3)),
        &["100000000000 'vertex' records"],
    );
    fails_cleanly(
        &write(
            dir.path(),
            "huge.ply",
            &binary_ply("18446744073709551615", 1),
        ),
        &["'vertex' records"],
    );
    let ascii = b"ply\nformat ascii 1.0\nelement vertex 100000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n4 5 6\n";
    fails_cleanly(
        &write(dir.path(), "absurd_ascii.ply", ascii),
        &["line 10", "after 2 rows"],
    );
    let pcd = b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 100000000000\nHEIGHT 1\nPOINTS 100000000000\nDATA binary\n\0\0\0\0";
    fails_cleanly(
        &write(dir.path(), "absurd.pcd", pcd),
        &["100000000000 points"],
    );
}

#[test]
fn truncated_binary_bodies() {
    let dir = tempfile::tempdir().unwrap();
    let mut b = binary_ply("4", 4);
    b.truncate(b.len() - 5);
    fails_cleanly(
        &write(dir.path(), "cut.ply", &b),
        &["byte offset", "after record 3"],
    );
    // LAS cut in the middle of its records (written by laspy, then truncated).
    let las = std::fs::read(fixture("las/v1_2_format0.las")).unwrap();
    fails_cleanly(
        &write(dir.path(), "cut.las", &las[..las.len() - 30]),
        &["byte offset", "whole records"],
    );
    // PCD binary_compressed cut short.
    let pcd = std::fs::read(fixture("pcd/binary_compressed.pcd")).unwrap();
    fails_cleanly(
        &write(dir.path(), "cut.pcd", &pcd[..pcd.len() - 40]),
        &["byte offset", "compressed bytes"],
    );
    // LAZ cut short: the decompressor fails at a record.
    let laz = std::fs::read(fixture("las/v1_2_format1.laz")).unwrap();
    let out = flangecal(&[
        "info",
        write(dir.path(), "cut.laz", &laz[..laz.len() / 2])
            .to_str()
            .unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(!stderr(&out).contains("panicked"));
}

#[test]
fn short_rows_and_non_numeric_tokens_name_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    fails_cleanly(
        &write(dir.path(), "short_row.xyz", b"1 2 3\n4 5 6\n7 8\n"),
        &["line 3", "3 values", "found 2 values"],
    );
    fails_cleanly(
        &write(dir.path(), "word.csv", b"x,y,z\n1,2,3\n4,five,6\n"),
        &["line 3", "column 2", "'five'"],
    );
    let ply = b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n4 5\n";
    fails_cleanly(
        &write(dir.path(), "short_row.ply", ply),
        &["line 9", "property 'z' is missing"],
    );
    let ply = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 abc\n";
    fails_cleanly(
        &write(dir.path(), "word.ply", ply),
        &["line 8", "column 3", "'abc'"],
    );
    let pcd = b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 x\n";
    fails_cleanly(
        &write(dir.path(), "word.pcd", pcd),
        &["line 11", "column 3", "'x'"],
    );
}

#[test]
fn non_utf8_bytes_in_text_files() {
    let dir = tempfile::tempdir().unwrap();
    fails_cleanly(
        &write(dir.path(), "latin1.xyz", b"1 2 3\n4 5 6 \xe9t\xe9\n"),
        &["line 2", "UTF-8", "\\xe9"],
    );
    let ply = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 \xff\n";
    fails_cleanly(&write(dir.path(), "bad.ply", ply), &["line 8", "\\xff"]);
    let ply = b"ply\nformat ascii 1.0\ncomment caf\xe9\nend_header\n";
    fails_cleanly(&write(dir.path(), "bad_header.ply", ply), &["line 3"]);
}

#[test]
fn clouds_with_no_finite_point_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    fails_cleanly(
        &write(dir.path(), "nan.xyz", b"nan 1 2\n1 inf 2\n-inf 0 0\n"),
        &["no finite point", "3 records dropped"],
    );
    fails_cleanly(
        &write(dir.path(), "comments_only.xyz", b"# nothing\n// here\n"),
        &["at least 3 numbers"],
    );
}
