//! What BROAD's recordings say of their magnetometer, and how much the
//! heading's RMS moves with the hard iron:
//!
//! ```text
//! cargo run --release -p headingd-lab --example broad_reference -- ../shared/data/broad
//! ```
//!
//! Per trial: how many rows the magnetometer reads behind the gyro, the
//! share of readings held from the row before, the body's mean turn about
//! the vertical (what a lag costs the heading: rate × lag), the hard iron
//! left in the dataset's calibrated field as the gyro sees it
//! ([`gyro_seen`]), and the heading (RMS, bias, spread) with the dataset's
//! calibration as given and with that hard iron taken out too. Then the
//! heading's RMS with the given calibration's offset moved by ±0.25 µT
//! along each axis; the mean heading RMS over the trials with the
//! magnetometer's readings moved 0, 2, 3 or 4 rows earlier (its lag taken
//! out), for headingd from a cold start and with no correction, and for
//! VQF. Last, for the trials with a magnet attached, the hard iron the gyro
//! sees over each 10 s against the one the cold start's calibration holds
//! at the window's end: when the magnet came and went, and how long the
//! calibration took to follow.

use headingd_core::calib::Calibration;
use headingd_core::pipeline::CoreConfig;
use headingd_lab::broad::kinematics::{gyro_seen, held_share};
use headingd_lab::broad::run::{rest_field_ut, run_headingd_calibrations, run_vqf};
use headingd_lab::broad::{evaluate, load_dir, run_headingd, short_name, Start, Trial};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use std::path::PathBuf;
use std::process::ExitCode;

/// Derivatives and means over ±35 ms (±10 rows at 285.7 Hz).
const HALF_SPAN_S: f64 = 0.035;
/// Windows for the hard iron's scatter, s.
const WINDOW_S: f64 = 20.0;
/// How far the offset is moved along each axis, µT.
const NUDGE_UT: f64 = 0.25;
/// Windows for following a magnet that comes and goes, s.
const FOLLOW_WINDOW_S: f64 = 10.0;
/// Rows each magnetometer reading is moved earlier by.
const SHIFTS: [usize; 4] = [0, 2, 3, 4];

/// `trial` with each magnetometer reading `rows` earlier (the last ones
/// repeated).
fn mag_earlier(trial: &Trial, rows: usize) -> Trial {
    let mut t = trial.clone();
    let n = t.len();
    for k in 0..n {
        t.mag_ut[k] = trial.mag_ut[(k + rows).min(n - 1)];
    }
    t
}

/// The body's mean rate about the vertical over the movement, °/s
/// (anticlockwise positive, as ENU's up has it), from the reference.
fn mean_vertical_rate_dps(trial: &Trial) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for k in 0..trial.len() {
        let (Some(q), true) = (trial.ref_q[k], trial.movement[k]) else {
            continue;
        };
        let q = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
        sum += (q * Vector3::from(trial.gyr_rad_s[k])).z;
        n += 1;
    }
    if n == 0 {
        0.0
    } else {
        (sum / n as f64).to_degrees()
    }
}

fn heading(trial: &Trial, cfg: &CoreConfig, cal: Calibration) -> (f64, f64, f64) {
    let m = evaluate(
        &run_headingd(trial, cfg, &Start::Fixed(cal)).quat,
        &trial.ref_q,
        &trial.movement,
    );
    (m.heading_rmse_deg, m.heading_bias_deg, m.heading_spread_deg)
}

/// The gyro-seen hard iron of `trial` over each [`FOLLOW_WINDOW_S`]
/// against the cold start's calibration at the window's end, one row each.
fn follow(trial: &Trial, cfg: &CoreConfig) {
    let name = short_name(&trial.name);
    let Some(seen) = gyro_seen(trial, HALF_SPAN_S, FOLLOW_WINDOW_S) else {
        return;
    };
    let ends: Vec<usize> = seen.windows.iter().map(|w| w.last_row).collect();
    let (run, held) = run_headingd_calibrations(trial, cfg, &Start::Cold, &ends);
    let fmt = |h: &Vector3<f64>| format!("[{:+.2} {:+.2} {:+.2}]", h.x, h.y, h.z);
    for (w, cal) in seen.windows.iter().zip(&held) {
        let (a, b) = (w.first_row, w.last_row);
        let m = evaluate(
            &run.quat[a..=b],
            &trial.ref_q[a..=b],
            &trial.movement[a..=b],
        );
        if m.n_evaluated == 0 {
            continue;
        }
        let cal = cal.map(|c| c.h0);
        let apart = match (w.h0_ut, cal) {
            (Some(g), Some(c)) => format!("{:.2}", (g - c).norm()),
            _ => "—".to_owned(),
        };
        println!(
            "| {name} | {:.0}-{:.0} | {} | {} | {apart} | {:.2} |",
            trial.t_s[a],
            trial.t_s[b],
            w.h0_ut.as_ref().map_or("—".to_owned(), fmt),
            cal.as_ref().map_or("none".to_owned(), fmt),
            m.heading_rmse_deg
        );
    }
}

fn main() -> ExitCode {
    let dir = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("../shared/data/broad"));
    let trials = match load_dir(&dir) {
        Ok(t) if !t.is_empty() => t,
        Ok(_) => {
            eprintln!("no trials in {}", dir.display());
            return ExitCode::FAILURE;
        }
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::FAILURE;
        }
    };
    let cfg = CoreConfig::default();
    // the dataset's field strength, as `bench broad` takes it for "given"
    let Some(field_ut) = rest_field_ut(&trials[0]) else {
        eprintln!("{}: no rest before the movement", trials[0].name);
        return ExitCode::FAILURE;
    };
    let scale = Matrix3::identity() * (cfg.calibrator.field_strength / field_ut);
    let given = Calibration {
        m: scale,
        h0: Vector3::zeros(),
    };
    println!("| trial | mag behind gyro, rows (ms) | held | mean turn about the vertical, °/s | gyro-seen hard iron, µT | % of field | 20 s windows' scatter, µT | given head° (bias / spread) | less the hard iron head° (bias / spread) |");
    println!("|---|---:|---:|---:|---|---:|---:|---|---|");
    let mut nudged = Vec::new();
    for t in &trials {
        let name = short_name(&t.name);
        let (g_rms, g_bias, g_spread) = heading(t, &cfg, given);
        let mut rms = Vec::new();
        for axis in 0..3 {
            for sign in [1.0, -1.0] {
                let mut h0 = Vector3::zeros();
                h0[axis] = sign * NUDGE_UT;
                rms.push(heading(t, &cfg, Calibration { m: scale, h0 }).0);
            }
        }
        nudged.push((name.to_owned(), g_rms, rms));
        let Some(seen) = gyro_seen(t, HALF_SPAN_S, WINDOW_S) else {
            println!(
                "| {name} | — | — | — | — | — | {g_rms:.2} ({g_bias:+.2} / {g_spread:.2}) | — |"
            );
            continue;
        };
        let (s_rms, s_bias, s_spread) = heading(
            t,
            &cfg,
            Calibration {
                m: scale,
                h0: seen.h0_ut,
            },
        );
        let h = seen.h0_ut;
        println!(
            "| {name} | {:.1} ({:.1}) | {:.0} % | {:+.1} | [{:+.2} {:+.2} {:+.2}] | {:.1} | {} | {g_rms:.2} ({g_bias:+.2} / {g_spread:.2}) | {s_rms:.2} ({s_bias:+.2} / {s_spread:.2}) |",
            seen.lag_rows,
            seen.lag_rows * t.ts() * 1e3,
            100.0 * held_share(t),
            mean_vertical_rate_dps(t),
            h.x,
            h.y,
            h.z,
            100.0 * h.norm() / field_ut,
            seen.window_scatter_ut
                .map_or("—".to_owned(), |s| format!("{s:.2}")),
        );
    }
    println!();
    println!(
        "| trial | given head° | offset x +{NUDGE_UT} / −{NUDGE_UT} µT | y | z | least – most |"
    );
    println!("|---|---:|---:|---:|---:|---:|");
    for (name, g, r) in &nudged {
        let lo = r.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = r.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        println!(
            "| {name} | {g:.2} | {:.2} / {:.2} | {:.2} / {:.2} | {:.2} / {:.2} | {lo:.2} – {hi:.2} |",
            r[0], r[1], r[2], r[3], r[4], r[5]
        );
    }
    println!();
    println!("| magnetometer earlier by, rows | cold head° | none head° | VQF head° |");
    println!("|---:|---:|---:|---:|");
    for rows in SHIFTS {
        let mut sum = [0.0; 3];
        for t in &trials {
            let t = mag_earlier(t, rows);
            let score =
                |q: &[Option<[f64; 4]>]| evaluate(q, &t.ref_q, &t.movement).heading_rmse_deg;
            sum[0] += score(&run_headingd(&t, &cfg, &Start::Cold).quat);
            sum[1] += score(&run_headingd(&t, &cfg, &Start::Uncorrected).quat);
            sum[2] += score(&run_vqf(&t));
        }
        let n = trials.len() as f64;
        println!(
            "| {rows} | {:.2} | {:.2} | {:.2} |",
            sum[0] / n,
            sum[1] / n,
            sum[2] / n
        );
    }
    println!();
    println!("| trial | window, s | gyro-seen hard iron, µT | cold start's, at its end | apart, µT | cold head° |");
    println!("|---|---|---|---|---:|---:|");
    for t in trials.iter().filter(|t| t.name.contains("attached")) {
        follow(t, &cfg);
    }
    println!();
    println!(
        "Field {field_ut:.1} µT (the first trial's rest); the hard iron from the field's turning against the gyro's over ±{:.0} ms, the gyro less its mean at rest.",
        HALF_SPAN_S * 1e3
    );
    ExitCode::SUCCESS
}
