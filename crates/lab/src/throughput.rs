//! What each stage of the core costs a sample: decode (bytes to samples),
//! calibrate (the magnetometer estimator), attitude (the filter) and encode
//! (records to JSON lines), each timed on its own over a whole scenario, and
//! the whole pipeline for comparison. Time is the thread's CPU time (not the
//! wall clock), best of a few rounds: figures stay comparable on a loaded
//! machine.

use crate::accuracy::run::core_config;
use crate::sim::emit::encode_cycles;
use crate::sim::{generate, Scenario};
use headingd_core::attitude::{AttitudeConfig, AttitudeEngine, Mode};
use headingd_core::calib::{Calibrator, EstimatorKind, MagStatus};
use headingd_core::pipeline::{CoreConfig, Pipeline};
use headingd_core::protocol::ModuleDecoder;
use headingd_core::report::{Record, RecordWriter};
use headingd_core::sample::Sample;
use headingd_core::time::Timestamp;
use nalgebra::Vector3;
use std::hint::black_box;

/// Bytes handed to the decoder at a time (as `replay` reads them).
const CHUNK: usize = 4096;

/// One scenario's stream and what each stage made of it, so each stage can
/// be run again on its own input.
pub struct Prepared {
    pub core: CoreConfig,
    pub bytes: Vec<u8>,
    pub samples: Vec<Sample>,
    /// The calibrator's output and state per sample.
    pub mags: Vec<Option<Vector3<f64>>>,
    pub statuses: Vec<MagStatus>,
    /// The records the whole pipeline made.
    pub records: Vec<Record>,
}

impl Prepared {
    /// Scenario `sc` (noise seed 1) with `estimator` and the default attitude.
    pub fn new(sc: &Scenario, estimator: EstimatorKind) -> Prepared {
        Prepared::with_mode(sc, estimator, AttitudeConfig::default().mode)
    }

    /// Scenario `sc` (noise seed 1) with `estimator` and attitude `mode`.
    pub fn with_mode(sc: &Scenario, estimator: EstimatorKind, mode: Mode) -> Prepared {
        let core = core_config(sc, estimator, mode);
        let sim = generate(sc, 1);
        let bytes: Vec<u8> = encode_cycles(sc, &sim, &core.scales)
            .into_iter()
            .flat_map(|(_, b)| b)
            .collect();
        let samples = decode(&core, &bytes);
        let (mags, statuses) = calibrate(&core, &samples);
        let mut records = Vec::new();
        let mut p = Pipeline::new(core.clone());
        for c in bytes.chunks(CHUNK) {
            p.push(c, Timestamp(0), &mut records);
        }
        p.finish(&mut records);
        Prepared {
            core,
            bytes,
            samples,
            mags,
            statuses,
            records,
        }
    }
}

/// The stream's bytes to samples.
pub fn decode(core: &CoreConfig, bytes: &[u8]) -> Vec<Sample> {
    let mut d = ModuleDecoder::new(core.protocol, core.scales);
    let mut out = Vec::with_capacity(bytes.len() / 40);
    for c in bytes.chunks(CHUNK) {
        d.push(c, Timestamp(0), &mut out);
    }
    d.finish(&mut out);
    out
}

/// Whether the accelerometer shows gravity alone (as the pipeline decides
/// it before the calibrator's dip test).
fn level(s: &Sample) -> Option<Vector3<f64>> {
    let a = s.accel_g?;
    let turning = s.gyro_dps.is_some_and(|w| w.norm() > 3.0);
    ((a.norm() - 1.0).abs() < 0.01 && !turning).then_some(a)
}

/// Every sample's magnetometer through a fresh calibrator.
pub fn calibrate(
    core: &CoreConfig,
    samples: &[Sample],
) -> (Vec<Option<Vector3<f64>>>, Vec<MagStatus>) {
    let mut c = Calibrator::new(core.calibrator.clone());
    let mut mags = Vec::with_capacity(samples.len());
    let mut statuses = Vec::with_capacity(samples.len());
    for s in samples {
        let l = level(s);
        mags.push(s.mag_raw.and_then(|raw| c.update(&raw, l.as_ref(), s.time)));
        statuses.push(c.status());
    }
    (mags, statuses)
}

/// Every sample through a fresh attitude filter; a checksum of the result.
pub fn attitude(p: &Prepared) -> f64 {
    let mut a = AttitudeEngine::new(&p.core.attitude);
    let dt = 1.0 / p.core.rate_hz;
    let mut sum = 0.0;
    for ((s, m), st) in p.samples.iter().zip(&p.mags).zip(&p.statuses) {
        if let Some(t) = a.update(s, m.as_ref(), *st, dt) {
            sum += t.attitude.pitch_deg;
        }
    }
    sum
}

/// Every record as a JSON line; the bytes written.
pub fn encode(records: &[Record], line: &mut Vec<u8>) -> usize {
    encode_with(records, line, &mut RecordWriter::default())
}

/// [`encode`] by a writer kept across calls.
fn encode_with(records: &[Record], line: &mut Vec<u8>, enc: &mut RecordWriter) -> usize {
    let mut n = 0;
    for r in records {
        line.clear();
        enc.write(r, line);
        n += line.len();
    }
    n
}

/// The whole core: bytes to JSON lines; the bytes written.
pub fn pipeline(p: &Prepared) -> usize {
    let mut core = Pipeline::new(p.core.clone());
    let (mut records, mut line) = (Vec::new(), Vec::with_capacity(1024));
    let mut enc = RecordWriter::default();
    let mut n = 0;
    for c in p.bytes.chunks(CHUNK) {
        core.push(c, Timestamp(0), &mut records);
        n += encode_with(&records, &mut line, &mut enc);
        records.clear();
    }
    n
}

/// CPU time of this thread, nanoseconds.
fn thread_cpu_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid clock id and a pointer to a timespec we own.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// Least CPU time of `rounds` runs of `f`, nanoseconds.
fn best_of<T>(rounds: usize, mut f: impl FnMut() -> T) -> u64 {
    (0..rounds.max(1))
        .map(|_| {
            let t0 = thread_cpu_ns();
            black_box(f());
            thread_cpu_ns() - t0
        })
        .min()
        .unwrap_or(0)
}

/// One row of the table: nanoseconds per sample of each stage.
#[derive(Clone, Debug)]
pub struct Row {
    pub scenario: &'static str,
    pub estimator: &'static str,
    /// The attitude mode.
    pub mode: &'static str,
    pub samples: usize,
    pub decode_ns: f64,
    pub calibrate_ns: f64,
    pub attitude_ns: f64,
    pub encode_ns: f64,
    /// The whole pipeline, bytes to JSON lines.
    pub total_ns: f64,
}

/// The name of an attitude mode, as in the configuration.
pub fn mode_name(mode: Mode) -> &'static str {
    match mode {
        Mode::Tilt => "tilt",
        Mode::Ahrs => "ahrs",
        Mode::Vqf => "vqf",
    }
}

/// Times each stage of `sc` with `estimator` and attitude `mode`, best of
/// `rounds`.
pub fn measure(
    name: &'static str,
    sc: &Scenario,
    estimator: EstimatorKind,
    mode: Mode,
    rounds: usize,
) -> Row {
    let p = Prepared::with_mode(sc, estimator, mode);
    let n = p.samples.len().max(1) as f64;
    let mut line = Vec::with_capacity(1024);
    Row {
        scenario: name,
        estimator: estimator.name(),
        mode: mode_name(mode),
        samples: p.samples.len(),
        decode_ns: best_of(rounds, || decode(&p.core, &p.bytes)) as f64 / n,
        calibrate_ns: best_of(rounds, || calibrate(&p.core, &p.samples)) as f64 / n,
        attitude_ns: best_of(rounds, || attitude(&p)) as f64 / n,
        encode_ns: best_of(rounds, || encode(&p.records, &mut line)) as f64 / n,
        total_ns: best_of(rounds, || pipeline(&p)) as f64 / n,
    }
}

/// Every scenario with both estimators and each of `modes`.
pub fn run_all(rounds: usize, modes: &[Mode]) -> Vec<Row> {
    let mut rows = Vec::new();
    for &name in crate::sim::scenario::NAMES {
        let Some(sc) = Scenario::by_name(name) else {
            continue;
        };
        rows.extend(run_scenario(name, &sc, rounds, modes));
    }
    rows
}

/// One scenario with both estimators and each of `modes`.
pub fn run_scenario(name: &'static str, sc: &Scenario, rounds: usize, modes: &[Mode]) -> Vec<Row> {
    let mut rows = Vec::new();
    for est in [EstimatorKind::Als, EstimatorKind::Rls] {
        for &mode in modes {
            rows.push(measure(name, sc, est, mode, rounds));
        }
    }
    rows
}

/// The rows as a Markdown table.
pub fn markdown(rows: &[Row], rounds: usize) -> String {
    let mut s = format!(
        "CPU time per sample, ns (thread CPU time, best of {rounds}); samples/s of the whole core\n\n\
         | scenario | estimator | attitude mode | samples | decode | calibrate | attitude | encode | whole core | samples/s |\n\
         |---|---|---|---|---|---|---|---|---|---|\n"
    );
    for r in rows {
        s.push_str(&format!(
            "| {} | {} | {} | {} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} |\n",
            r.scenario,
            r.estimator,
            r.mode,
            r.samples,
            r.decode_ns,
            r.calibrate_ns,
            r.attitude_ns,
            r.encode_ns,
            r.total_ns,
            1e9 / r.total_ns.max(1e-9),
        ));
    }
    s
}
