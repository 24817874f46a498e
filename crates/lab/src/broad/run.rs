//! One BROAD trial through headingd's pipeline, or through VQF.
//!
//! headingd: each row becomes a [`Sample`] (gyro in °/s, accelerometer in
//! g, magnetometer µT as raw counts, stamped with the file's time as module
//! time) and goes through [`Pipeline::process`], the step the daemon runs
//! after decoding. The estimate is the published ATT record's magnetic
//! heading, pitch and roll, turned back into a body → ENU quaternion.

use super::data::Trial;
use super::metrics::Quat;
use headingd_core::attitude::ahrs::from_hpr;
use headingd_core::calib::state::CalState;
use headingd_core::calib::Calibration;
use headingd_core::pipeline::{CoreConfig, Pipeline};
use headingd_core::report::Record;
use headingd_core::sample::Sample;
use headingd_core::time::Timestamp;
use nalgebra::{Matrix3, Vector3};

/// Standard gravity, m/s² per g.
const G: f64 = 9.806_65;

/// What the pipeline knows before the trial starts.
#[derive(Clone, Debug)]
pub enum Start {
    /// Nothing: it calibrates from the trial's own samples.
    Cold,
    /// A saved state, restored as the daemon restores its state file.
    Warm(Box<CalState>),
    /// The dataset's calibration (the magnetometer is already calibrated),
    /// scaled to the configured field strength and never re-learned.
    Given { field_ut: f64 },
    /// A calibration given as it is (raw µT in), never re-learned.
    Fixed(Calibration),
    /// No correction at all: a cold start whose calibrator never serves a
    /// fit (its disturbance test and status work as in `Cold`).
    Uncorrected,
}

/// What one run produced.
#[derive(Clone, Debug, Default)]
pub struct Run {
    /// Estimate per sample, body → ENU (w, x, y, z); `None` without heading.
    pub quat: Vec<Option<Quat>>,
    /// The calibration state at the end (to start another trial warm).
    pub state: Option<CalState>,
    /// `mag_st` per sample (b'-' where no ATT was published).
    pub mag_st: Vec<u8>,
}

/// The trial's row `i` as the sample the decoder would have made.
pub fn sample(trial: &Trial, i: usize) -> Sample {
    let v = |a: [f64; 3], k: f64| Vector3::new(a[0] * k, a[1] * k, a[2] * k);
    let mut s = Sample::empty(i as u64, Timestamp::from_secs_f64(trial.t_s[i]));
    s.module_time = true;
    s.gyro_dps = Some(v(trial.gyr_rad_s[i], 180.0 / std::f64::consts::PI));
    s.accel_g = Some(v(trial.acc_m_s2[i], 1.0 / G));
    s.mag_raw = Some(v(trial.mag_ut[i], 1.0));
    s
}

/// Runs `trial` through a [`Pipeline`] made from `cfg` (its `rate_hz` set
/// to the trial's), from `start`.
pub fn run_headingd(trial: &Trial, cfg: &CoreConfig, start: &Start) -> Run {
    run_headingd_watched(trial, cfg, start, &mut |_, _| {})
}

/// [`run_headingd`], with `watch` shown the pipeline after each row (its
/// index and the pipeline as that row left it).
fn run_headingd_watched(
    trial: &Trial,
    cfg: &CoreConfig,
    start: &Start,
    watch: &mut dyn FnMut(usize, &Pipeline),
) -> Run {
    let mut cfg = cfg.clone();
    cfg.rate_hz = trial.rate_hz;
    let field = cfg.calibrator.field_strength;
    if matches!(start, Start::Uncorrected) {
        cfg.calibrator.serve_fits = false;
    }
    let mut p = Pipeline::new(cfg);
    match start {
        Start::Cold | Start::Uncorrected => {}
        Start::Warm(st) => {
            // a refused state would show as a cold start in the figures
            let _ = p.restore_calibration(st);
        }
        Start::Given { field_ut } => p.fix_calibration(Calibration {
            m: Matrix3::identity() * (field / field_ut),
            h0: Vector3::zeros(),
        }),
        Start::Fixed(c) => p.fix_calibration(*c),
    }
    let mut out = Run {
        quat: Vec::with_capacity(trial.len()),
        state: None,
        mag_st: Vec::with_capacity(trial.len()),
    };
    let mut records = Vec::new();
    for i in 0..trial.len() {
        p.process(&sample(trial, i), &mut records);
        let mut q = None;
        let mut st = b'-';
        for r in records.drain(..) {
            if let Record::Att(a) = r {
                st = a.mag_st.as_bytes().first().copied().unwrap_or(b'-');
                q = match (a.mheading, a.pitch, a.roll) {
                    (Some(h), Some(p), Some(r)) => {
                        let u = from_hpr(h, p, r);
                        Some([u.w, u.i, u.j, u.k])
                    }
                    _ => None,
                };
            }
        }
        out.quat.push(q);
        out.mag_st.push(st);
        watch(i, &p);
    }
    out.state = p.calibration_state();
    out
}

/// [`run_headingd`], with the calibration in use after each of `rows`
/// (ascending; `None` where there was none yet).
pub fn run_headingd_calibrations(
    trial: &Trial,
    cfg: &CoreConfig,
    start: &Start,
    rows: &[usize],
) -> (Run, Vec<Option<Calibration>>) {
    let mut next = rows.iter().copied().peekable();
    let mut held = Vec::with_capacity(rows.len());
    let run = run_headingd_watched(trial, cfg, start, &mut |i, p| {
        while next.next_if(|&r| r == i).is_some() {
            held.push(p.calibrator().current().copied());
        }
    });
    (run, held)
}

/// The state a daemon would have saved and read back: through its JSON.
pub fn as_saved(st: &CalState) -> Option<CalState> {
    serde_json::to_string(st)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
}

/// VQF (`vqf-rs`, default parameters) on the trial's samples with the
/// dataset's calibrated magnetometer: its 9D quaternion after each sample.
pub fn run_vqf(trial: &Trial) -> Vec<Option<Quat>> {
    let mut f = vqf_rs::VQF::new(trial.ts(), None, None, None);
    (0..trial.len())
        .map(|i| {
            f.update(trial.gyr_rad_s[i], trial.acc_m_s2[i], Some(trial.mag_ut[i]));
            let q = f.quat_9d();
            Some([q.0, q.1, q.2, q.3])
        })
        .collect()
}

/// Mean magnetometer magnitude over the samples before the movement phase
/// (the dataset's calibrated field, µT).
pub fn rest_field_ut(trial: &Trial) -> Option<f64> {
    let rest: Vec<f64> = trial
        .mag_ut
        .iter()
        .zip(&trial.movement)
        .take_while(|(_, m)| !**m)
        .map(|(v, _)| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
        .collect();
    (!rest.is_empty()).then(|| rest.iter().sum::<f64>() / rest.len() as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quaternion_of_the_published_angles_puts_gravity_where_the_accelerometer_saw_it() {
        // body tilted: the accelerometer reads R^T up
        let q = from_hpr(30.0, 12.0, -7.0);
        let f = q.inverse() * Vector3::z();
        let (roll, pitch) = headingd_core::attitude::roll_pitch_deg(&f).unwrap();
        assert!((pitch - 12.0).abs() < 1e-9 && (roll + 7.0).abs() < 1e-9);
    }
}
