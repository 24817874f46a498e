//! One estimator update, per estimator, on a stream of distorted-sphere
//! readings: `Calibrator::update` (gates, coverage, quality, state) and the
//! paper's bare recursion. `cargo bench --bench estimator`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use headingd_core::calib::rls::{PaperRls, RlsSettings};
use headingd_core::calib::{Calibrator, CalibratorConfig, EstimatorKind};
use headingd_core::rng::Rng;
use headingd_core::time::Timestamp;
use nalgebra::Vector3;
use std::hint::black_box;

const N: usize = 4096;

fn readings() -> Vec<Vector3<f64>> {
    let mut rng = Rng::new(3);
    (0..N)
        .map(|_| {
            let u = Vector3::new(rng.normal(), rng.normal(), rng.normal()).normalize();
            Vector3::new(1.1 * u.x, 0.9 * u.y + 0.05 * u.x, u.z) * 8000.0
                + Vector3::new(900.0, -400.0, 300.0)
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let data = readings();
    let up = Vector3::new(0.0, 0.0, 1.0);
    let mut g = c.benchmark_group("estimator");
    g.throughput(Throughput::Elements(N as u64));
    for kind in [EstimatorKind::Als, EstimatorKind::Rls] {
        // a calibrator that has converged, then N more updates
        let mut warm = Calibrator::new(CalibratorConfig {
            estimator: kind,
            ..CalibratorConfig::default()
        });
        for (i, h) in data.iter().enumerate() {
            warm.update(h, Some(&up), Timestamp(i as i64 * 10_000));
        }
        g.bench_function(format!("calibrator_update_{}", kind.name()), |b| {
            b.iter_batched_ref(
                || warm.clone(),
                |c| {
                    for (i, h) in data.iter().enumerate() {
                        black_box(c.update(h, Some(&up), Timestamp((N + i) as i64 * 10_000)));
                    }
                },
                criterion::BatchSize::LargeInput,
            )
        });
    }
    g.bench_function("paper_rls_step", |b| {
        let mut r = PaperRls::new(RlsSettings::default());
        b.iter(|| {
            for h in &data {
                r.update(&(h / 8000.0));
            }
            black_box(&r.xi);
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
