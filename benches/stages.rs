//! Each stage of the core on its own, over the paper scenario's 2,000
//! samples: decode (bytes to samples), calibrate (each estimator), attitude
//! (`ahrs` and `vqf`), encode (records to JSON lines), and the whole core for comparison.
//! `cargo bench --bench stages`; `headingd bench throughput` prints the same
//! stages for every scenario as a table.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use headingd_core::attitude::Mode;
use headingd_core::calib::EstimatorKind;
use headingd_lab::sim::Scenario;
use headingd_lab::throughput::{self, Prepared};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let sc = Scenario::paper();
    let als = Prepared::new(&sc, EstimatorKind::Als);
    let rls = Prepared::new(&sc, EstimatorKind::Rls);
    let ahrs = Prepared::with_mode(&sc, EstimatorKind::Als, Mode::Ahrs);
    let vqf = Prepared::with_mode(&sc, EstimatorKind::Als, Mode::Vqf);
    let mut g = c.benchmark_group("stages");
    g.sample_size(20);
    g.throughput(Throughput::Elements(als.samples.len() as u64));
    g.bench_function("decode", |b| {
        b.iter(|| black_box(throughput::decode(&als.core, &als.bytes)))
    });
    g.bench_function("calibrate_als", |b| {
        b.iter(|| black_box(throughput::calibrate(&als.core, &als.samples)))
    });
    g.bench_function("calibrate_rls", |b| {
        b.iter(|| black_box(throughput::calibrate(&rls.core, &rls.samples)))
    });
    g.bench_function("attitude_ahrs", |b| {
        b.iter(|| black_box(throughput::attitude(&ahrs)))
    });
    g.bench_function("attitude_vqf", |b| {
        b.iter(|| black_box(throughput::attitude(&vqf)))
    });
    g.bench_function("encode", |b| {
        let mut line = Vec::with_capacity(1024);
        b.iter(|| black_box(throughput::encode(&als.records, &mut line)))
    });
    g.bench_function("whole_core_als", |b| {
        b.iter(|| black_box(throughput::pipeline(&als)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
