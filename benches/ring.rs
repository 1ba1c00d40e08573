//! Setting-ring check speed: 100 repeats of a ring scan of about 600k points (0.09 mm spacing,
//! tilt 14°, default noise, 1 % outliers, flying pixels, the table in view), simulated once
//! outside the loop; one `check_cloud` call (clean once, 100 measurements, the wall fit).

use criterion::{criterion_group, criterion_main, Criterion};
use flangecal::ring_check::{check_cloud, RingCheckSettings};
use flangecal::sim::{facing_pose, scan, RingModel, ScannerModel, Scene};
use nalgebra::Vector3;

fn bench_ring(c: &mut Criterion) {
    let pose = facing_pose(
        Vector3::new(8.0, -4.0, 760.0),
        14f64.to_radians(),
        Vector3::x(),
        0.0,
    );
    let scene = Scene {
        objects: vec![RingModel::default().object(pose)],
    };
    let scanner = ScannerModel {
        spacing_mm: 0.09,
        outlier_fraction: 0.01,
        ..ScannerModel::default()
    };
    let points = scan(&scene, &scanner, 1).cloud.points;
    let settings = RingCheckSettings::default();
    let mut g = c.benchmark_group("ring");
    g.sample_size(10);
    g.bench_function(format!("repeat100_{}_points", points.len()), |b| {
        b.iter(|| check_cloud("bench", &points, 0, &settings).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench_ring);
criterion_main!(benches);
