//! One regression test per row of the reliability issue (a hostile user's 150 cases against the
//! release binary), named after the row: each asserts the exit code and the key words of the
//! message. The sessions are copies of the shipped `clouds/flange_session` with `robot_tcp`
//! edited, as in the issue.

#[path = "support/disc.rs"]
mod disc;

use flangecal::schema;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

#[path = "support/cli.rs"]
mod cli;
use cli::flangecal;

/// Runs with a time limit (the binary is killed beyond it): for the rows that used to hang.
fn flangecal_within(args: &[&str], limit: Duration) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_flangecal"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if t0.elapsed() > limit {
            child.kill().unwrap();
            panic!("flangecal {args:?} still running after {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    child.wait_with_output().unwrap()
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn code(o: &Output) -> Option<i32> {
    o.status.code()
}

/// Asserts the exit code and that stderr holds every word; no panic.
fn expect(o: &Output, want: i32, words: &[&str]) {
    let e = err(o);
    assert!(!e.contains("panicked"), "{e}");
    assert_eq!(code(o), Some(want), "{e}");
    for w in words {
        assert!(e.contains(w), "'{w}' missing in: {e}");
    }
}

fn shipped() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("clouds/flange_session")
}

/// A copy of the shipped session whose robot TCPs are `edit`ed (k, [x, y, z] in mm).
fn session_with(edit: impl Fn(usize, [f64; 3]) -> [f64; 3]) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    for e in std::fs::read_dir(shipped()).unwrap() {
        let p = e.unwrap().path();
        std::fs::copy(&p, dir.path().join(p.file_name().unwrap())).unwrap();
    }
    let manifest = dir.path().join("session.toml");
    let mut s = flangecal::io::Session::read(&manifest).unwrap();
    for (k, p) in s.positions.iter_mut().enumerate() {
        p.robot_tcp = edit(k, p.robot_tcp);
    }
    s.write_toml(&manifest).unwrap();
    (dir, manifest)
}

fn arg(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn calibrate_with_the_robot_y_negated_fails_and_names_the_mirror_image() {
    let (_d, m) = session_with(|_, v| [v[0], -v[1], v[2]]);
    expect(&flangecal(&["calibrate", arg(&m)]), 1, &["mirror image"]);
}

#[test]
fn calibrate_with_every_robot_tcp_identical_is_refused() {
    let (_d, m) = session_with(|_, _| [400.0, 0.0, 300.0]);
    expect(
        &flangecal(&["calibrate", arg(&m)]),
        2,
        &["robot TCPs are all at one point"],
    );
}

#[test]
fn calibrate_with_collinear_or_coplanar_robot_tcps_is_refused() {
    let (_d, m) = session_with(|_, v| [v[0], 2.0 * v[0], 3.0 * v[0]]);
    expect(
        &flangecal(&["calibrate", arg(&m)]),
        2,
        &["robot TCPs are collinear"],
    );
    let (_d, m) = session_with(|_, v| [v[0], v[1], 100.0]);
    expect(
        &flangecal(&["calibrate", arg(&m)]),
        1,
        &["robot TCPs are coplanar"],
    );
}

#[test]
fn calibrate_with_robot_tcps_in_metres_under_units_mm_names_the_units() {
    let (_d, m) = session_with(|_, v| [v[0] / 1000.0, v[1] / 1000.0, v[2] / 1000.0]);
    expect(&flangecal(&["calibrate", arg(&m)]), 2, &["metres"]);
    expect(
        &flangecal(&["calibrate", arg(&m), "--scale"]),
        2,
        &["metres"],
    );
}

#[test]
fn calibrate_with_one_robot_tcp_of_1e200_or_1e308_is_refused_at_once() {
    for big in [1e200, 1e308] {
        let (_d, m) = session_with(|k, v| if k == 2 { [big, v[1], v[2]] } else { v });
        for extra in [&[][..], &["--no-robust"][..]] {
            let mut a = vec!["calibrate", arg(&m)];
            a.extend_from_slice(extra);
            let o = flangecal_within(&a, Duration::from_secs(60));
            expect(&o, 2, &["p03", "robot_tcp"]);
        }
    }
}

/// A pairs CSV from the shipped session's truth (exact correspondences), edited by `edit`.
fn pairs_csv(dir: &Path, n: usize, edit: impl Fn(usize, [f64; 6]) -> [f64; 6]) -> PathBuf {
    let mut text = String::from("name,sx,sy,sz,rx,ry,rz\n");
    for k in 0..n {
        let f = k as f64;
        let s = [
            (f * 37.0) % 200.0 - 100.0,
            (f * 53.0) % 160.0 - 80.0,
            720.0 + (f * 29.0) % 80.0,
        ];
        let row = edit(
            k,
            [s[0], s[1], s[2], s[1] + 500.0, -s[0] - 200.0, s[2] - 400.0],
        );
        text.push_str(&format!(
            "p{k:02},{},{},{},{},{},{}\n",
            row[0], row[1], row[2], row[3], row[4], row[5]
        ));
    }
    let p = dir.join("pairs.csv");
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn study_on_collinear_pairs_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let p = pairs_csv(d.path(), 13, |k, _| {
        let t = k as f64 * 10.0;
        [t, 2.0 * t, 700.0 + t, t, t, t]
    });
    expect(&flangecal(&["study", arg(&p)]), 2, &["collinear"]);
}

#[test]
fn study_on_0_or_3_pairs_or_an_empty_k_range_is_refused() {
    let d = tempfile::tempdir().unwrap();
    for n in [0, 3] {
        let p = pairs_csv(d.path(), n, |_, r| r);
        expect(
            &flangecal(&["study", arg(&p)]),
            2,
            &["at least 5 are needed"],
        );
    }
    let p = pairs_csv(d.path(), 13, |_, r| r);
    expect(
        &flangecal(&["study", arg(&p), "--k", "10..4"]),
        2,
        &["empty"],
    );
    expect(
        &flangecal(&["study", arg(&p), "--k", "4..20"]),
        2,
        &["outside 4..=12"],
    );
}

#[test]
fn study_with_a_1e308_pair_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let p = pairs_csv(d.path(), 13, |k, r| {
        if k == 5 {
            [1e308, r[1], r[2], r[3], r[4], r[5]]
        } else {
            r
        }
    });
    expect(&flangecal(&["study", arg(&p)]), 2, &["p05", "more than"]);
}

/// The shipped p01 scan as text, moved by a rigid motion: (path, true TCP in the new frame).
fn moved_scan(dir: &Path) -> (PathBuf, nalgebra::Point3<f64>) {
    use nalgebra::{Isometry3, Point3, Vector3};
    let loaded =
        flangecal::io::read_cloud(&shipped().join("p01.laz"), &Default::default()).unwrap();
    let g = Isometry3::new(
        Vector3::new(600.0, -500.0, 300.0),
        Vector3::new(0.4, 0.0, 0.7),
    );
    let mut text = String::new();
    for p in &loaded.cloud.points {
        let q = g * p;
        text.push_str(&format!("{} {} {}\n", q.x, q.y, q.z));
    }
    let path = dir.join("moved.xyz");
    std::fs::write(&path, text).unwrap();
    let truth: flangecal::sim::Truth = schema::read(&shipped().join("truth.json")).unwrap();
    (path, g * Point3::from(truth.positions[0].tcp_scanner))
}

/// The `flangecal.tcp/1` document on stdout.
fn tcp_doc(o: &std::process::Output) -> flangecal::flange::TcpEstimate {
    let doc: schema::TcpDoc =
        schema::parse(Path::new("stdout"), &String::from_utf8_lossy(&o.stdout)).unwrap();
    doc.tcp
}

#[test]
fn tcp_on_a_scan_moved_about_1_m_without_a_viewpoint_warns_and_stays_accurate() {
    let d = tempfile::tempdir().unwrap();
    let (path, truth) = moved_scan(d.path());
    let o = flangecal(&["tcp", arg(&path), "--flange", "50", "--json"]);
    let e = err(&o);
    assert!(
        e.contains("does not look as if seen from the origin"),
        "{e}"
    );
    let t = tcp_doc(&o);
    assert_eq!(t.edge.name, flangecal::flange::EdgeMethod::Boundary);
    let off = (t.center - truth).norm();
    // Was 39 µm off with the radius 88 µm large and the gate passed; now the viewpoint-free
    // method is used: within the boundary method's accuracy (tests/tcp_realism.rs).
    assert!(off < 0.015, "{off:.4} mm off");
    assert!(
        (t.radius_mm - 15.75).abs() < 0.02,
        "radius {:.4}",
        t.radius_mm
    );
}

#[test]
fn tcp_with_the_viewpoint_on_the_face_plane_finds_no_65_mm_hole() {
    let d = tempfile::tempdir().unwrap();
    let (path, truth) = moved_scan(d.path());
    // A viewpoint beside the flange, nowhere near where the scanner was.
    let vp = format!("{},{},{}", truth.x + 200.0, truth.y, truth.z);
    let o = flangecal(&[
        "tcp",
        arg(&path),
        "--flange",
        "50",
        "--json",
        "--viewpoint",
        &vp,
    ]);
    if code(&o) == Some(0) || code(&o) == Some(1) {
        let t = tcp_doc(&o);
        // Either a correct hole or a failed gate; never a 65 mm "hole" that passes.
        assert!(
            (t.radius_mm - 15.75).abs() < 0.1 || !t.quality.ok,
            "radius {:.3} mm, gate ok {}",
            t.radius_mm,
            t.quality.ok
        );
    } else {
        expect(&o, 2, &[]);
    }
}

#[test]
fn ring_on_a_cloud_with_no_measurement_reports_no_error_figure() {
    let d = tempfile::tempdir().unwrap();
    // A flat disc: no bore.
    let text = disc::flat_disc_xyz(0.0);
    let p = d.path().join("disc.xyz");
    std::fs::write(&p, text).unwrap();
    let o = flangecal(&[
        "ring",
        arg(&p),
        "--nominal",
        "39.996",
        "--repeat",
        "2",
        "--json",
    ]);
    expect(&o, 1, &["no measurement"]);
    let doc: schema::RingDoc =
        schema::parse(Path::new("stdout"), &String::from_utf8_lossy(&o.stdout)).unwrap();
    let r = doc.check;
    assert_eq!(
        (r.diameter_error_mm, r.mean_error_mm, r.pass),
        (None, None, false)
    );
}

#[test]
fn export_of_a_truth_json_or_any_other_schema_is_refused() {
    let o = flangecal(&[
        "export",
        arg(&shipped().join("truth.json")),
        "--format",
        "kuka",
    ]);
    expect(
        &o,
        2,
        &[
            "truth.json",
            "flangecal.truth/1",
            "not a flangecal.calibration/1",
        ],
    );
}

/// A small tmpfs at a fresh mount point, when this runs as root on Linux; `None` (with a note)
/// otherwise. Unmounted on drop.
struct SmallDisk(PathBuf);

impl SmallDisk {
    fn mount(kib: u32) -> Option<SmallDisk> {
        let dir = std::env::temp_dir().join(format!("flangecal-full-{}-{kib}", std::process::id()));
        std::fs::create_dir_all(&dir).ok()?;
        let ok = Command::new("mount")
            .args([
                "-t",
                "tmpfs",
                "-o",
                &format!("size={kib}k"),
                "tmpfs",
                arg(&dir),
            ])
            .stderr(Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        if ok {
            Some(SmallDisk(dir))
        } else {
            eprintln!("note: cannot mount a tmpfs (not root?); the full-disk tests are skipped");
            None
        }
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
        let _ = std::fs::remove_dir(&self.0);
    }
}

#[test]
fn convert_onto_a_full_disk_keeps_the_original_and_las_does_not_panic() {
    let Some(disk) = SmallDisk::mount(512) else {
        return;
    };
    // The original: small enough to fit, its conversion to PLY (doubles) too large.
    let original = disk.0.join("x.ply");
    let src = shipped().join("p01.laz");
    std::fs::write(&original, b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n").unwrap();
    let before = std::fs::read(&original).unwrap();
    let o = flangecal(&["convert", arg(&src), arg(&original), "--force"]);
    expect(&o, 2, &["x.ply", "cannot write"]);
    assert_eq!(
        std::fs::read(&original).unwrap(),
        before,
        "the original survives"
    );
    for ext in ["las", "laz"] {
        let out = disk.0.join(format!("new.{ext}"));
        // Fill the disk first so even a compressed file cannot fit.
        let filler = disk.0.join("filler");
        let _ = std::fs::write(&filler, vec![0u8; 480 * 1024]);
        let o = flangecal(&["convert", arg(&src), arg(&out)]);
        expect(&o, 2, &[&format!("new.{ext}"), "cannot write"]);
        assert!(!out.exists(), "no partial {ext} left");
        let _ = std::fs::remove_file(&filler);
    }
    // Nothing but the original is left: no temporary files.
    let left: Vec<_> = std::fs::read_dir(&disk.0)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(left.iter().all(|n| n == "x.ply"), "{left:?}");
}

#[test]
fn calibrate_out_on_a_full_disk_leaves_no_truncated_report() {
    let Some(disk) = SmallDisk::mount(64) else {
        return;
    };
    let out = disk.0.join("cal");
    let o = flangecal(&[
        "calibrate",
        arg(&shipped().join("session.toml")),
        "--out",
        arg(&out),
    ]);
    expect(&o, 2, &["cannot write"]);
    // Whatever was written is complete; nothing half-written is left.
    for e in std::fs::read_dir(&out).into_iter().flatten() {
        let p = e.unwrap().path();
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        assert!(!name.starts_with('.'), "a temporary file is left: {name}");
        if name == "report.html" {
            assert!(std::fs::read_to_string(&p)
                .unwrap()
                .trim_end()
                .ends_with("</html>"));
        }
    }
}

#[test]
fn study_max_subsets_0_is_refused() {
    let d = tempfile::tempdir().unwrap();
    let p = pairs_csv(d.path(), 13, |_, r| r);
    expect(
        &flangecal(&["study", arg(&p), "--max-subsets", "0"]),
        2,
        &["--max-subsets"],
    );
}

#[test]
fn ring_repeat_1000000_and_study_max_subsets_u64_max_need_force() {
    let ring = Path::new(env!("CARGO_MANIFEST_DIR")).join("clouds/ring/p01.laz");
    let o = flangecal_within(
        &[
            "ring",
            arg(&ring),
            "--nominal",
            "39.996",
            "--repeat",
            "1000000",
        ],
        Duration::from_secs(60),
    );
    expect(&o, 2, &["1000000 repeats", "about", "--force"]);
    let d = tempfile::tempdir().unwrap();
    let p = pairs_csv(d.path(), 30, |_, r| r);
    let o = flangecal_within(
        &[
            "study",
            arg(&p),
            "--max-subsets",
            "18446744073709551615",
            "--k",
            "10..20",
        ],
        Duration::from_secs(60),
    );
    expect(&o, 2, &["subsets", "--force"]);
}

#[test]
fn invalid_options_exit_2() {
    let scan = shipped().join("p01.laz");
    let s = arg(&scan);
    let cases: Vec<Vec<&str>> = vec![
        vec!["tcp", s, "--voxel", "0"],
        vec!["tcp", s, "--voxel=-1"],
        vec!["tcp", s, "--voxel", "nan"],
        vec!["tcp", s, "--plane-threshold=-0.1"],
        vec!["tcp", s, "--radius-tolerance=-1"],
        vec!["tcp", s, "--method", "outer", "--radius=-3"],
        vec!["study", s, "--thresholds", "nan"],
        vec!["study", s, "--thresholds=-1"],
        vec!["demo", "--repeat", "0"],
        vec!["simulate", "--out", "/tmp/never", "--noise=-1"],
        vec!["simulate", "--out", "/tmp/never", "--outliers", "2"],
        vec!["simulate", "--out", "/tmp/never", "--bore", "0"],
    ];
    for a in cases {
        let o = flangecal(&a);
        assert_eq!(code(&o), Some(2), "{a:?}: {}", err(&o));
        assert!(err(&o).contains("invalid value"), "{a:?}: {}", err(&o));
    }
}

#[test]
fn flange_options_for_a_simulated_ring_exit_2_and_are_named() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("ring");
    let o = flangecal(&[
        "simulate",
        "--kind",
        "ring",
        "--out",
        arg(&out),
        "--chamfer",
        "0.5",
        "--no-wrist",
    ]);
    expect(
        &o,
        2,
        &["--chamfer, --no-wrist describe a flange", "--kind ring"],
    );
    assert!(!out.exists(), "nothing written");
}

#[test]
fn tcp_options_another_method_would_ignore_exit_2() {
    let scan = shipped().join("p01.laz");
    let s = arg(&scan);
    for (args, says) in [
        (
            vec!["tcp", s, "--method", "paper", "--edge", "boundary"],
            vec!["--edge steers the improved method only", "--method paper"],
        ),
        (
            vec![
                "tcp",
                s,
                "--method",
                "outer",
                "--radius",
                "31.5",
                "--no-rim-profile",
            ],
            vec!["--no-rim-profile steers the improved method only"],
        ),
        (
            vec!["tcp", s, "--radius", "31.5"],
            vec!["--radius is the outer circle's radius", "--method improved"],
        ),
    ] {
        expect(&flangecal(&args), 2, &says);
    }
}

#[test]
fn zero_usable_positions_exit_1_and_name_each_reason() {
    let dir = tempfile::tempdir().unwrap();
    let text = disc::flat_disc_xyz(0.01);
    let mut manifest = String::from("units = \"mm\"\n");
    for (k, p) in [
        [400.0, 0.0, 300.0],
        [300.0, 50.0, 320.0],
        [350.0, -60.0, 280.0],
        [420.0, 70.0, 340.0],
    ]
    .iter()
    .enumerate()
    {
        std::fs::write(dir.path().join(format!("d{k}.xyz")), &text).unwrap();
        manifest.push_str(&format!(
            "[[position]]\nname = \"q{k}\"\ncloud = \"d{k}.xyz\"\nrobot_tcp = [{}, {}, {}]\n",
            p[0], p[1], p[2]
        ));
    }
    let m = dir.path().join("session.toml");
    std::fs::write(&m, manifest).unwrap();
    expect(
        &flangecal(&["calibrate", arg(&m)]),
        1,
        &["0 of 4 positions usable", "q0: no TCP", "q3: no TCP"],
    );
}

#[test]
fn output_errors_say_cannot_write_and_name_the_path() {
    let d = tempfile::tempdir().unwrap();
    let file = d.path().join("not-a-folder");
    std::fs::write(&file, "x").unwrap();
    let o = flangecal(&[
        "calibrate",
        arg(&shipped().join("session.toml")),
        "--out",
        arg(&file),
    ]);
    expect(&o, 2, &["not-a-folder"]);
    let o = flangecal(&[
        "convert",
        arg(&shipped().join("p01.laz")),
        arg(&d.path().join("no/such/dir/x.ply")),
    ]);
    expect(&o, 2, &["x.ply", "cannot write"]);
}

#[test]
fn a_pipe_or_dev_stdin_is_read_not_empty() {
    let bytes = std::fs::read(shipped().join("p01.laz")).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_flangecal"))
        .args(["info", "/dev/stdin"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    use std::io::Write;
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || {
        let _ = stdin.write_all(&bytes);
    });
    let o = child.wait_with_output().unwrap();
    writer.join().unwrap();
    assert_eq!(code(&o), Some(0), "{}", err(&o));
    // As many points as the scan's truth counts.
    let truth: flangecal::sim::Truth = schema::read(&shipped().join("truth.json")).unwrap();
    let points = truth.positions[0].points.to_string();
    assert!(
        String::from_utf8_lossy(&o.stdout).contains(&points),
        "{} points expected",
        points
    );
}

#[test]
fn a_directory_given_as_a_session_cloud_is_named_as_one() {
    let d = tempfile::tempdir().unwrap();
    std::fs::create_dir(d.path().join("p01.laz")).unwrap();
    let m = d.path().join("session.toml");
    std::fs::write(
        &m,
        "[[position]]\nname = \"p01\"\ncloud = \"p01.laz\"\nrobot_tcp = [1, 2, 3]\n",
    )
    .unwrap();
    expect(
        &flangecal(&["calibrate", arg(&m)]),
        2,
        &["p01.laz", "is a directory"],
    );
}

#[test]
fn garbage_las_names_its_header() {
    let d = tempfile::tempdir().unwrap();
    let mut bytes = b"LASF".to_vec();
    bytes.extend((0..400u32).map(|i| (i.wrapping_mul(2654435761) >> 13) as u8));
    let p = d.path().join("garbage.las");
    std::fs::write(&p, bytes).unwrap();
    expect(
        &flangecal(&["info", arg(&p)]),
        2,
        &["garbage.las", "byte offset 24", "LAS version"],
    );
}

#[test]
fn ply_with_two_x_properties_extra_rows_or_a_huge_face_count_and_pcd_with_width_not_points() {
    let d = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let p = d.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let head = "ply\nformat ascii 1.0\n";
    let p = write("twox.ply", &format!("{head}element vertex 1\nproperty float x\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3 4\n"));
    expect(
        &flangecal(&["info", arg(&p)]),
        2,
        &["twox.ply", "line 5", "'x' a second time"],
    );
    let p = write("extra.ply", &format!("{head}element vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n4 5 6\n7 8 9\n"));
    expect(
        &flangecal(&["info", arg(&p)]),
        0,
        &["warning", "1 lines follow the last row"],
    );
    let p = write("faces.ply", &format!("{head}element vertex 2\nproperty float x\nproperty float y\nproperty float z\nelement face 1000000000\nproperty list uchar int vertex_indices\nend_header\n1 2 3\n4 5 6\n"));
    expect(
        &flangecal(&["info", arg(&p)]),
        0,
        &["warning", "1000000000 'face'", "cut short"],
    );
    let p = write("width.pcd", "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 5\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n1 2 3\n4 5 6\n");
    expect(
        &flangecal(&["info", arg(&p)]),
        2,
        &["width.pcd", "POINTS equal to WIDTH × HEIGHT"],
    );
}

#[test]
fn duplicate_cloud_paths_or_empty_names_in_a_session_are_refused() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("a.xyz"), "1 2 3\n").unwrap();
    let m = d.path().join("session.toml");
    std::fs::write(&m, "[[position]]\nname = \"p1\"\ncloud = \"a.xyz\"\nrobot_tcp = [1, 2, 3]\n[[position]]\nname = \"p2\"\ncloud = \"a.xyz\"\nrobot_tcp = [4, 5, 6]\n").unwrap();
    expect(
        &flangecal(&["calibrate", arg(&m)]),
        2,
        &["'p1' and 'p2' name the same cloud"],
    );
    std::fs::write(
        &m,
        "[[position]]\nname = \" \"\ncloud = \"a.xyz\"\nrobot_tcp = [1, 2, 3]\n",
    )
    .unwrap();
    expect(&flangecal(&["calibrate", arg(&m)]), 2, &["empty name"]);
}
