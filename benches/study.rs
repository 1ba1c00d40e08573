//! Study speed: all 7,722 subsets of n = 13 (k = 4..10), and the ~1.05 million subsets of n = 20
//! (k = 4..17), on seeded pairs built outside the loop.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use flangecal::calib::{binomial_total, run_study, Correspondence, StudySettings};
use nalgebra::{Point3, Rotation3, Vector3};

fn pairs(n: usize) -> Vec<Correspondence> {
    let rot = Rotation3::from_euler_angles(0.4, -0.9, 2.2);
    (0..n)
        .map(|i| {
            let f = i as f64;
            let s = Point3::new(
                (f * 37.0) % 200.0 - 100.0,
                (f * 53.0) % 160.0 - 80.0,
                720.0 + (f * 29.0) % 80.0,
            );
            let noise = Vector3::new((f * 0.7).sin(), (f * 1.3).cos(), (f * 2.1).sin()) * 0.02;
            Correspondence::new(
                format!("p{i}"),
                s,
                Point3::from(rot * s.coords + Vector3::new(900.0, -300.0, 850.0) + noise),
            )
        })
        .collect()
}

fn bench_study(c: &mut Criterion) {
    let mut g = c.benchmark_group("study");
    g.sample_size(10);
    for (n, ks) in [(13usize, 4..=10usize), (20, 4..=17)] {
        let ps = pairs(n);
        let opts = StudySettings {
            ks: ks.collect(),
            ..StudySettings::default()
        };
        let total = binomial_total(n, &opts.ks);
        g.throughput(Throughput::Elements(total));
        g.bench_function(format!("n{n}_{total}_subsets"), |b| {
            b.iter(|| run_study(&ps, &opts).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench_study);
criterion_main!(benches);
