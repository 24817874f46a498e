//! One scenario, one seed, one estimator through [`Pipeline`], with the
//! figures the benchmark reports.

use crate::eval::errors_with;
use crate::eval::{angle_diff_deg, converged_at, stats_after, ErrorStats};
use crate::sim::emit::encode_cycles;
use crate::sim::{generate, Scenario, SimSample};
use headingd_core::attitude::Mode;
use headingd_core::calib::batch::BatchLs;
use headingd_core::calib::state::CalState;
use headingd_core::calib::{Calibration, EstimatorKind};
use headingd_core::pipeline::{CoreConfig, Pipeline};
use headingd_core::report::Record;
use nalgebra::Vector3;
use std::sync::Arc;

/// `(t_s, heading error)`; `None` = no heading.
pub type Point = (f64, Option<f64>);

/// What one run produced.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// Heading error per sample.
    pub track: Vec<Point>,
    /// `mag_st` per sample.
    pub status: Vec<String>,
    /// Pitch and roll errors per sample, degrees (`None` without attitude).
    pub pitch_err: Vec<Option<f64>>,
    pub roll_err: Vec<Option<f64>>,
    /// The calibration in use at each sample.
    pub calibrations: Vec<Option<Calibration>>,
    /// Samples learned so far, per sample.
    pub learned: Vec<u64>,
    pub sim: Vec<SimSample>,
    /// The state at the end, to continue from.
    pub state: Option<CalState>,
}

impl Outcome {
    pub fn final_calibration(&self) -> Option<Calibration> {
        self.calibrations.last().copied().flatten()
    }

    pub fn converged_at(&self) -> Option<f64> {
        converged_at(&self.track, 2.0)
    }

    pub fn stats_after(&self, t: f64) -> ErrorStats {
        stats_after(&self.track, t, 180.0)
    }

    /// Samples flagged "N", and those of them off by more than 2° (or with
    /// no heading at all).
    pub fn flagged_n(&self) -> (usize, usize) {
        let n = self.status.iter().filter(|s| *s == "N").count();
        let bad = self
            .status
            .iter()
            .zip(&self.track)
            .filter(|(s, (_, e))| *s == "N" && e.is_none_or(|e| e.abs() > 2.0))
            .count();
        (n, bad)
    }
}

/// The core configuration the benchmark uses for a scenario.
pub fn core_config(sc: &Scenario, estimator: EstimatorKind, mode: Mode) -> CoreConfig {
    let mut core = CoreConfig {
        device: Arc::from("bench"),
        ..CoreConfig::default()
    };
    core.calibrator.field_strength = sc.field_strength();
    core.calibrator.estimator = estimator;
    core.declination_deg = sc.declination_deg();
    core.rate_hz = sc.rate_hz;
    core.attitude.mode = mode;
    core
}

/// Runs `sc` with noise `seed`, optionally continuing from `restore`.
pub fn run_scenario(
    sc: &Scenario,
    seed: u64,
    estimator: EstimatorKind,
    mode: Mode,
    restore: Option<&CalState>,
) -> Outcome {
    run_scenario_with(sc, seed, core_config(sc, estimator, mode), restore)
}

/// [`run_scenario`] with a core configuration of the caller's.
pub fn run_scenario_with(
    sc: &Scenario,
    seed: u64,
    core: CoreConfig,
    restore: Option<&CalState>,
) -> Outcome {
    let mut p = Pipeline::new(core.clone());
    if let Some(st) = restore {
        // a failed restore would show as a fresh start in the figures
        let _ = p.restore_calibration(st);
    }
    let sim = generate(sc, seed);
    let cycles = encode_cycles(sc, &sim, &core.scales);
    let mut out = Outcome {
        track: Vec::with_capacity(sim.len()),
        status: Vec::with_capacity(sim.len()),
        pitch_err: Vec::with_capacity(sim.len()),
        roll_err: Vec::with_capacity(sim.len()),
        calibrations: Vec::with_capacity(sim.len()),
        learned: Vec::with_capacity(sim.len()),
        sim: Vec::new(),
        state: None,
    };
    let mut records = Vec::new();
    for ((_, bytes), s) in cycles.iter().zip(&sim) {
        p.push(bytes, s.time, &mut records);
        for r in records.drain(..) {
            match r {
                Record::Att(a) => {
                    out.track
                        .push((s.t_s, a.mheading.map(|h| angle_diff_deg(h, s.mheading_deg))));
                    out.status.push(a.mag_st.to_string());
                    out.pitch_err.push(a.pitch.map(|p| p - s.pitch_deg));
                    out.roll_err
                        .push(a.roll.map(|r| angle_diff_deg(r, s.roll_deg)));
                    out.calibrations.push(p.calibrator().current().copied());
                    out.learned.push(p.calibrator().counters().learned);
                }
                Record::Cal(_) => {}
            }
        }
    }
    out.state = p.calibration_state();
    out.sim = sim;
    out
}

/// The batch least-squares solution of the paper's equations over the whole
/// run, applied to every sample: the optimum the recursion approaches.
pub fn run_batch(sc: &Scenario, seed: u64) -> Option<(Calibration, Vec<Point>)> {
    let sim = generate(sc, seed);
    let raw = |s: &SimSample| {
        Vector3::new(
            f64::from(s.mag_counts[0]),
            f64::from(s.mag_counts[1]),
            f64::from(s.mag_counts[2]),
        )
    };
    let scale = raw(sim.first()?).norm();
    let mut b = BatchLs::default();
    for s in &sim {
        b.add(&(raw(s) / scale));
    }
    let cal = b
        .quadric()?
        .to_calibration(scale, sc.field_strength())
        .ok()?;
    Some((cal, errors_with(&sim, &cal)))
}
