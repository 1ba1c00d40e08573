//! Every file of `../shared/fixtures/` (real files written by PCL, PDAL, libE57Format, LAStools,
//! Open3D, MeshLab …) read through `flangecal::io::read_cloud`, against the counts, first points
//! and bounds that other readers report in its MANIFEST.md, or refused with a clear error where
//! the file is corrupt or holds no point. Skips with a note where the folder is absent.

mod table {
    pub enum Expect {
        Points {
            count: usize,
            first: Option<[f64; 3]>,
            min: Option<[f64; 3]>,
            max: Option<[f64; 3]>,
            rel_tol: f64,
        },
        Error(&'static str),
    }
    include!("support/shared_fixture_table.rs");
}

use flangecal::io::{read_cloud, CloudError, ReadOptions, Units};
use nalgebra::Point3;
use std::path::{Path, PathBuf};
use table::{Expect, EXPECTED};

#[path = "support/shared.rs"]
mod shared;

fn fixtures_dir() -> Option<PathBuf> {
    shared::shared_dir("fixtures")
}

fn as_file_units() -> ReadOptions {
    ReadOptions {
        units: Some(Units::Mm),
        ..Default::default()
    }
}

fn close(got: f64, want: f64, rel_tol: f64) -> bool {
    (got - want).abs() <= rel_tol * want.abs().max(1e-3)
}

fn check_point(
    file: &str,
    what: &str,
    got: Point3<f64>,
    want: [f64; 3],
    rel_tol: f64,
) -> Result<(), String> {
    for (k, (g, w)) in [got.x, got.y, got.z].iter().zip(want).enumerate() {
        if !close(*g, w, rel_tol) {
            return Err(format!(
                "{file}: {what} axis {k}: got {g}, manifest says {w}"
            ));
        }
    }
    Ok(())
}

#[test]
fn every_shared_fixture_reads_with_the_stated_values_or_fails_clearly() {
    let Some(dir) = fixtures_dir() else { return };
    let mut failures = Vec::new();
    for (name, expect) in EXPECTED {
        let path = dir.join(name);
        let result = read_cloud(&path, &as_file_units());
        match (expect, result) {
            (
                Expect::Points {
                    count,
                    first,
                    min,
                    max,
                    rel_tol,
                },
                Ok(loaded),
            ) => {
                let c = &loaded.cloud;
                if c.len() != *count {
                    failures.push(format!("{name}: {} points, manifest says {count}", c.len()));
                    continue;
                }
                let b = c.bounds().unwrap();
                let checks = [
                    first.map(|w| check_point(name, "first point", c.points[0], w, *rel_tol)),
                    min.map(|w| check_point(name, "min", b.min, w, *rel_tol)),
                    max.map(|w| check_point(name, "max", b.max, w, *rel_tol)),
                ];
                failures.extend(checks.into_iter().flatten().filter_map(Result::err));
            }
            (Expect::Points { .. }, Err(e)) => {
                failures.push(format!("{name}: expected points, got error {e}"))
            }
            (Expect::Error(text), Ok(l)) => failures.push(format!(
                "{name}: expected an error ({text}), read {} points",
                l.cloud.len()
            )),
            (Expect::Error(text), Err(e)) => {
                let msg = e.to_string();
                if !msg.contains(text) || !msg.contains(path.to_str().unwrap()) {
                    failures.push(format!(
                        "{name}: error '{msg}' should name the file and say '{text}'"
                    ));
                }
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} fixtures wrong:\n{}",
        failures.len(),
        EXPECTED.len(),
        failures.join("\n")
    );
}

#[test]
fn table_covers_every_data_file_in_the_folder() {
    let Some(dir) = fixtures_dir() else { return };
    let mut files = Vec::new();
    let mut stack = vec![dir.clone()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let p = entry.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let name = p.file_name().unwrap().to_str().unwrap();
                if !(name.ends_with(".md") || name.starts_with("LICENSE") || name == "COPYING") {
                    files.push(p.strip_prefix(&dir).unwrap().to_str().unwrap().to_string());
                }
            }
        }
    }
    let listed: Vec<&str> = EXPECTED.iter().map(|(n, _)| *n).collect();
    let missing: Vec<_> = files
        .iter()
        .filter(|f| !listed.contains(&f.as_str()))
        .collect();
    assert!(
        missing.is_empty(),
        "fixtures without an expectation: {missing:?}"
    );
}

fn read(dir: &Path, name: &str) -> flangecal::io::LoadedCloud {
    read_cloud(&dir.join(name), &as_file_units()).unwrap_or_else(|e| panic!("{e}"))
}

fn attr(l: &flangecal::io::LoadedCloud, name: &str) -> Vec<f64> {
    l.cloud
        .attribute(name)
        .unwrap_or_else(|| panic!("no attribute {name}: {:?}", l.cloud.attribute_names()))
        .values
        .clone()
}

#[test]
fn attributes_match_the_values_the_sources_state() {
    let Some(dir) = fixtures_dir() else { return };
    // PDAL AssignFilterTest: intensity 280 for 5 points, 260 for 3, 240 for 2.
    let utm = read(&dir, "PDAL-PDAL/test/data/las/utm17.las");
    let i = attr(&utm, "intensity");
    let n = |v: f64| i.iter().filter(|&&x| x == v).count();
    assert_eq!((n(280.0), n(260.0), n(240.0)), (5, 3, 2));
    // PDAL ReadTextExtraDims.
    let ply = read(&dir, "PDAL-PDAL/test/data/ply/text_extradim.ply");
    for (name, want) in [
        ("nx", -0.0237552),
        ("ny", -0.00902114),
        ("nz", 0.999665),
        ("red", 63.0),
        ("green", 200.0),
        ("blue", 64.0),
        ("alpha", 255.0),
        ("omg", 1234.0),
    ] {
        assert!(close(attr(&ply, name)[0], want, 1e-6), "{name}");
    }
    // pcd-rs legacy test: intensity 100.
    assert_eq!(
        attr(
            &read(
                &dir,
                "jerry73204-pcd-rs/pcd-rs/test_files/test_v06_binary.pcd"
            ),
            "intensity"
        ),
        vec![100.0]
    );
    // e57 crate integer_intensity: raw intensities -66 and 66.
    assert_eq!(
        attr(
            &read(&dir, "cry-inc-e57/testdata/integer_intensity.e57"),
            "intensity"
        ),
        vec![-66.0, 66.0]
    );
    // pye57 raw first record RGB (219, 218, 222).
    let rgb = read(&dir, "cry-inc-e57/testdata/tinyCartesianFloatRgb.e57");
    assert_eq!(
        [
            attr(&rgb, "red")[0],
            attr(&rgb, "green")[0],
            attr(&rgb, "blue")[0]
        ],
        [219.0, 218.0, 222.0]
    );
    // laspy: first point of 1.2-with-color.las: intensity 143, GPS time 245380.78254962614, RGB (68, 77, 88).
    let las = read(&dir, "PDAL-PDAL/test/data/las/1.2-with-color.las");
    assert_eq!(attr(&las, "intensity")[0], 143.0);
    assert_eq!(attr(&las, "gps_time")[0], 245380.78254962614);
    assert_eq!(
        [
            attr(&las, "red")[0],
            attr(&las, "green")[0],
            attr(&las, "blue")[0]
        ],
        [68.0, 77.0, 88.0]
    );
}

#[test]
fn pcl_bunny_centroid_matches_pcl_and_open3d() {
    let Some(dir) = fixtures_dir() else { return };
    // PCL test_centroid: (-0.0290809, 0.102653, 0.027302) ± 1e-4; Open3D agrees to 1e-8.
    let bun = read(&dir, "PointCloudLibrary-pcl/test/bun0.pcd");
    let n = bun.cloud.len() as f64;
    let c = bun
        .cloud
        .points
        .iter()
        .fold(nalgebra::Vector3::zeros(), |a, p| a + p.coords)
        / n;
    for (g, w) in c.iter().zip([-0.02908094, 0.10265265, 0.02730196]) {
        assert!((g - w).abs() < 1e-8, "{g} vs {w}");
    }
}

#[test]
fn pdal_point_values_of_the_las_sample() {
    let Some(dir) = fixtures_dir() else { return };
    // PDAL LasReaderTest test_sequential (Support.cpp).
    let las = read(&dir, "PDAL-PDAL/test/data/las/1.2-with-color.las");
    for (i, want) in [
        (0, [637012.24, 849028.31, 431.66]),
        (1, [636896.33, 849087.70, 446.39]),
        (2, [636784.74, 849106.66, 426.71]),
        (100, [636661.06, 849854.13, 424.90]),
        (101, [636568.18, 850179.49, 441.80]),
        (102, [636554.63, 850040.03, 499.11]),
    ] {
        check_point(
            "1.2-with-color.las",
            "point",
            las.cloud.points[i],
            want,
            1e-12,
        )
        .unwrap();
    }
    // The LAZ twin and the PCD export hold the same points.
    let laz = read(&dir, "PDAL-PDAL/test/data/laz/simple.laz");
    assert_eq!(
        laz.cloud.points,
        read(&dir, "PDAL-PDAL/test/data/las/simple.las")
            .cloud
            .points
    );
    let utm_pcd = read(&dir, "PDAL-PDAL/test/data/pcd/autzen-utm.pcd");
    assert_eq!(
        utm_pcd.cloud.points,
        read(&dir, "PDAL-PDAL/test/data/autzen/autzen-utm.las")
            .cloud
            .points
    );
}

#[test]
fn e57_defaults_to_metres_and_drops_invalid_records() {
    let Some(dir) = fixtures_dir() else { return };
    let path = dir.join("cry-inc-e57/testdata/cartesian_invalid_state_single.e57");
    let l = read_cloud(&path, &ReadOptions::default()).unwrap();
    assert_eq!(l.report.units, Units::M);
    assert_eq!(l.cloud.points, vec![Point3::new(-1000.0, -2000.0, -3000.0)]);
    assert_eq!(l.report.dropped_invalid, 2);
    // tiny_spherical: 360 records, odd ones direction-only; point 0 = range 1 m along azimuth 0.
    let l = read_cloud(
        &dir.join("cry-inc-e57/testdata/tiny_spherical.e57"),
        &ReadOptions::default(),
    )
    .unwrap();
    assert_eq!((l.cloud.len(), l.report.dropped_invalid), (180, 180));
    check_point(
        "tiny_spherical",
        "first",
        l.cloud.points[0],
        [1000.0, 0.0, 0.0],
        1e-12,
    )
    .unwrap();
}

#[test]
fn e57_scan_selection() {
    let Some(dir) = fixtures_dir() else { return };
    let path = dir.join("PDAL-PDAL/test/data/e57/A_B.e57");
    let one = |k| {
        read_cloud(
            &path,
            &ReadOptions {
                units: Some(Units::Mm),
                scan: Some(k),
                ..Default::default()
            },
        )
    };
    assert_eq!(one(0).unwrap().cloud.len(), 2);
    assert_eq!(
        one(1).unwrap().cloud.points,
        read(&dir, "PDAL-PDAL/test/data/e57/A4.e57").cloud.points
    );
    let err = one(2).unwrap_err();
    assert!(
        matches!(err, CloudError::Option { .. }) && err.to_string().contains("holds 2 scans"),
        "{err}"
    );
}

#[test]
fn pts_count_line_that_disagrees_is_reported() {
    let Some(dir) = fixtures_dir() else { return };
    let l = read(&dir, "PDAL-PDAL/test/data/pts/bunny_8.pts");
    assert_eq!(l.cloud.len(), 9);
    assert!(
        l.report
            .warnings
            .iter()
            .any(|w| w.contains("says 8") && w.contains("9")),
        "{:?}",
        l.report.warnings
    );
}

#[test]
fn metre_scale_clouds_warn_about_units() {
    let Some(dir) = fixtures_dir() else { return };
    let l = read_cloud(
        &dir.join("PointCloudLibrary-pcl/test/bun0.pcd"),
        &ReadOptions::default(),
    )
    .unwrap();
    assert!(
        l.report.warnings.iter().any(|w| w.contains("--units m")),
        "{:?}",
        l.report.warnings
    );
}

#[test]
fn real_scans_without_a_measurable_flange_fail_with_a_reason() {
    let Some(dir) = fixtures_dir() else { return };
    use flangecal::flange::{measure_tcp, TcpSettings};
    // pyRANSAC-3D's pipe-flange scans are in a world frame (about 500 m from the origin, so the
    // scanner's viewpoint is unknown) and quantised to 1 mm; its box scans have no hole. The
    // pipeline must not report a TCP for any of them without a failed check saying why.
    let names = [
        "flange_1.txt",
        "flange_2.txt",
        "flange_3.txt",
        "flange_4.txt",
        "flange_5.txt",
        "caixa6.ply",
        "caixa7.ply",
        "caixa8.ply",
    ];
    for name in names {
        let path = dir.join("ian-ramsey-pyRANSAC-3D/tests/dataset").join(name);
        let cloud = read_cloud(
            &path,
            &ReadOptions {
                units: Some(Units::M),
                ..Default::default()
            },
        )
        .unwrap();
        match measure_tcp(&cloud.cloud.points, &TcpSettings::default()) {
            Err(e) => assert!(!e.to_string().is_empty()),
            Ok(t) => {
                assert!(
                    !t.quality.ok,
                    "{name}: a TCP was reported as good: {:?}",
                    t.center
                );
                assert!(!t.quality.reasons.is_empty());
                println!("{name}: {}", t.quality.reasons.join("; "));
            }
        }
    }
}
