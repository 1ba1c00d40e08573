//! TCP pipeline speed on a ~300,000-point ISO 9409-1-50 flange scan (0.11 mm spacing, default
//! noise, 1 % outliers, flying pixels, the wrist in view), simulated once outside the loop: the
//! whole measurement with each edge method, and its first two stages alone (the scan's spacing
//! and noise; the planes' extraction and the face's choice, coarse hole and bolt holes
//! included), so the edge stage is the rest; and the same flange with a 0.5 mm rounded rim, with
//! and without the rim-profile refinement. Prints the per-stage breakdown of one run after the
//! benchmark.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use flangecal::flange::face::select_face;
use flangecal::flange::scan::scan_stats;
use flangecal::flange::tcp::face_settings;
use flangecal::flange::{measure_tcp, EdgeChoice, FlangeSpec, Method, TcpSettings};
use flangecal::sim::{facing_pose, scan, FlangeModel, ScannerModel, Scene};
use nalgebra::Vector3;

fn bench_tcp(c: &mut Criterion) {
    let model = FlangeModel::new(FlangeSpec::from_designation("ISO 9409-1-50-4-M6").unwrap());
    let pose = facing_pose(Vector3::new(10.0, -5.0, 760.0), 0.25, Vector3::y(), 0.0);
    let scene = Scene {
        objects: vec![model.object(pose)],
    };
    let scanner = ScannerModel {
        spacing_mm: 0.11,
        outlier_fraction: 0.01,
        ..ScannerModel::default()
    };
    let points = scan(&scene, &scanner, 1).cloud.points;
    let improved = TcpSettings {
        flange: Some(model.spec.clone()),
        ..Default::default()
    };
    let boundary = TcpSettings {
        edge: EdgeChoice::Boundary,
        ..improved.clone()
    };
    let paper = TcpSettings {
        method: Method::Paper,
        ..improved.clone()
    };
    let mut g = c.benchmark_group("tcp");
    g.sample_size(10);
    g.throughput(Throughput::Elements(points.len() as u64));
    let n = points.len();
    g.bench_function(format!("scan_stats_{n}_points"), |b| {
        b.iter(|| scan_stats(&points, 0).unwrap())
    });
    // The face stage as the pipeline runs it: the thresholds from the scan's own figures.
    let face_settings = face_settings(n, &scan_stats(&points, 0).unwrap(), &improved);
    g.bench_function(format!("select_face_{n}_points"), |b| {
        b.iter(|| select_face(&points, &face_settings).unwrap())
    });
    g.bench_function(format!("improved_lattice_{n}_points"), |b| {
        b.iter(|| measure_tcp(&points, &improved).unwrap())
    });
    g.bench_function(format!("improved_boundary_{n}_points"), |b| {
        b.iter(|| measure_tcp(&points, &boundary).unwrap())
    });
    g.bench_function(format!("paper_{n}_points"), |b| {
        b.iter(|| measure_tcp(&points, &paper).unwrap())
    });
    let rounded = FlangeModel {
        round_mm: 0.5,
        ..model.clone()
    };
    let rounded_points = scan(
        &Scene {
            objects: vec![rounded.object(pose)],
        },
        &scanner,
        1,
    )
    .cloud
    .points;
    let no_profile = TcpSettings {
        rim_profile: false,
        ..improved.clone()
    };
    let m = rounded_points.len();
    g.bench_function(format!("rounded_rim_with_profile_{m}_points"), |b| {
        b.iter(|| measure_tcp(&rounded_points, &improved).unwrap())
    });
    g.bench_function(format!("rounded_rim_without_profile_{m}_points"), |b| {
        b.iter(|| measure_tcp(&rounded_points, &no_profile).unwrap())
    });
    g.finish();
    let t = measure_tcp(&points, &improved)
        .unwrap()
        .timings
        .unwrap_or_default();
    println!(
        "stages (improved, one run): clean {:.3} s, scan figures + planes + face + coarse hole {:.3} s, evidence + edge {:.3} s",
        t.clean_s, t.face_s, t.edge_s
    );
}

criterion_group!(benches, bench_tcp);
criterion_main!(benches);
