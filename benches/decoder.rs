//! The frame decoder alone, and decode → assemble → calibrate → heading →
//! JSON for whole cycles: clean streams and streams with garbage.
//! `cargo bench --bench decoder`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use headingd::harness::encode_cycles;
use headingd_core::pipeline::{CoreConfig, Pipeline};
use headingd_core::protocol::witmotion::Decoder;
use headingd_core::time::Timestamp;
use headingd_lab::sim::{generate, Scenario};
use std::hint::black_box;

fn stream(garbage_every: usize) -> (Vec<u8>, usize) {
    let sc = Scenario::tumble();
    let sim = generate(&sc, 1);
    let mut out = Vec::new();
    for (i, (_, b)) in encode_cycles(&sc, &sim, &Default::default())
        .iter()
        .enumerate()
    {
        out.extend_from_slice(b);
        if garbage_every > 0 && i % garbage_every == 0 {
            out.extend_from_slice(&[0x55, 0x51, 0x00, 0x13, 0x55, 0x55, 0xAA]);
        }
    }
    (out, sim.len())
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("decoder");
    for (name, every) in [("clean", 0), ("garbage", 3)] {
        let (bytes, _) = stream(every);
        g.throughput(Throughput::Bytes(bytes.len() as u64));
        g.bench_function(format!("frames_{name}"), |b| {
            b.iter(|| {
                let mut d = Decoder::new();
                let mut n = 0u64;
                for chunk in bytes.chunks(64) {
                    d.push(chunk);
                    while let Some(f) = d.next_frame() {
                        n += u64::from(f.kind);
                    }
                }
                black_box(n)
            })
        });
    }
    let (bytes, samples) = stream(0);
    g.throughput(Throughput::Elements(samples as u64));
    g.bench_function("pipeline_samples_to_json", |b| {
        let mut records = Vec::new();
        let mut line = Vec::with_capacity(1024);
        b.iter(|| {
            let mut p = Pipeline::new(CoreConfig::default());
            let mut n = 0usize;
            for chunk in bytes.chunks(4096) {
                p.push(chunk, Timestamp(0), &mut records);
                for r in records.drain(..) {
                    line.clear();
                    r.write_json(&mut line);
                    n += line.len();
                }
            }
            black_box(n)
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
