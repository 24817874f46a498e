//! The calibrator on the BROAD recordings, through the whole core.
//!
//! `cargo run --release -p headingd-lab --example broad_cal -- [DIR] [--warm TRIAL] [--config FILE]`
//!
//! Each trial is fed as the module's samples (magnetometer in counts of
//! 0.01 µT, time from the recording) to a [`Pipeline`] with the default
//! configuration; the served attitude is scored with BROAD's metrics, and
//! the status letters against the reference heading and the raw field.

#[allow(dead_code)]
mod broad;
#[allow(dead_code)]
mod metrics;

use headingd_core::calib::state::CalState;
use headingd_core::pipeline::{CoreConfig, Pipeline};
use headingd_core::report::Record;
use headingd_core::sample::Sample;
use headingd_core::time::Timestamp;
use metrics::Quat;
use nalgebra::Vector3;
use std::path::PathBuf;

/// Counts per µT fed to the core.
const COUNTS_PER_UT: f64 = 100.0;
const G: f64 = 9.806_65;
/// Raw field this far off the learned magnitude counts as disturbed.
const OFF_FRACTION: f64 = 0.15;

struct Run {
    letters: Vec<u8>,
    sigma: Vec<Option<f64>>,
    /// Heading error of the calibrated field alone, levelled with the reference.
    cal_err: Vec<Option<f64>>,
    est: Vec<Option<Quat>>,
    state: Option<CalState>,
    last_cal: Option<String>,
}

fn quat_axis(axis: usize, deg: f64) -> Quat {
    let h = deg.to_radians() / 2.0;
    let mut q = [h.cos(), 0.0, 0.0, 0.0];
    q[1 + axis] = h.sin();
    q
}

/// Body (x forward, y left, z up) → ENU from heading (clockwise from
/// north), pitch (nose up) and roll (right side down).
fn quat_of(heading: f64, pitch: f64, roll: f64) -> Quat {
    let yaw = quat_axis(2, 90.0 - heading);
    let p = quat_axis(1, -pitch);
    let r = quat_axis(0, roll);
    metrics::quat_mul(&metrics::quat_mul(&yaw, &p), &r)
}

fn run(t: &broad::Trial, cfg: &CoreConfig, restore: Option<&CalState>) -> Run {
    let mut cfg = cfg.clone();
    cfg.rate_hz = t.rate_hz;
    let mut p = Pipeline::new(cfg);
    if let Some(st) = restore {
        if let Err(e) = p.restore_calibration(st) {
            eprintln!("restore refused: {e}");
        }
    }
    let start = 1.7e9;
    let mut out = Vec::new();
    let mut r = Run {
        letters: Vec::with_capacity(t.len()),
        sigma: Vec::with_capacity(t.len()),
        cal_err: Vec::with_capacity(t.len()),
        est: Vec::with_capacity(t.len()),
        state: None,
        last_cal: None,
    };
    for i in 0..t.len() {
        let a = t.acc_m_s2[i];
        let w = t.gyr_rad_s[i];
        let m = t.mag_ut[i];
        let s = Sample {
            seq: i as u64,
            time: Timestamp::from_secs_f64(start + t.t_s[i]),
            module_time: true,
            accel_g: Some(Vector3::new(a[0], a[1], a[2]) / G),
            gyro_dps: Some(Vector3::new(w[0], w[1], w[2]).map(f64::to_degrees)),
            mag_raw: Some(Vector3::new(m[0], m[1], m[2]) * COUNTS_PER_UT),
            temp_c: None,
            module_euler_deg: None,
            quaternion: None,
        };
        out.clear();
        p.process(&s, &mut out);
        r.sigma.push(p.calibrator().quality().heading_sigma_deg);
        r.cal_err
            .push(match (p.calibrator().current(), t.ref_q[i]) {
                (Some(c), Some(q)) => {
                    let b = c.apply(&(Vector3::new(m[0], m[1], m[2]) * COUNTS_PER_UT));
                    let rot = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                        q[0], q[1], q[2], q[3],
                    ));
                    let e = rot * b;
                    Some(e.x.atan2(e.y).to_degrees())
                }
                _ => None,
            });
        let mut got = false;
        for rec in &out {
            match rec {
                Record::Att(att) => {
                    r.letters.push(att.mag_st.as_bytes()[0]);
                    r.est.push(match (att.mheading, att.pitch, att.roll) {
                        (Some(h), Some(pi), Some(ro)) => Some(quat_of(h, pi, ro)),
                        _ => None,
                    });
                    got = true;
                }
                Record::Cal(_) => r.last_cal = Some(rec.to_json_line()),
            }
        }
        if !got {
            r.letters.push(b'-');
            r.est.push(None);
        }
    }
    r.state = p.calibration_state();
    r
}

fn pct(v: &mut [f64], p: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let k = ((v.len() - 1) as f64 * p).round() as usize;
    v[k]
}

#[derive(Default)]
struct Totals {
    n_err: Vec<f64>,
    flagged_off: (usize, usize),
    flagged_undist: (usize, usize),
    rmse: Vec<(String, f64)>,
}

fn report(t: &broad::Trial, r: &Run, tot: &mut Totals, verbose: bool) {
    let m = metrics::evaluate(&r.est, &t.ref_q, &t.movement);
    let first_move = t.movement.iter().position(|&x| x);
    let first_n = r
        .letters
        .iter()
        .enumerate()
        .skip(first_move.unwrap_or(0))
        .find(|(_, &l)| l == b'N')
        .map(|(i, _)| t.t_s[i] - first_move.map_or(0.0, |k| t.t_s[k]));
    let mut errs = Vec::new();
    let mut n_mov = 0;
    for i in 0..t.len() {
        if !t.movement[i] {
            continue;
        }
        n_mov += 1;
        if r.letters[i] != b'N' {
            continue;
        }
        if let (Some(q), Some(rq)) = (r.est[i], t.ref_q[i]) {
            let d = metrics::error_quat(&q, &rq);
            errs.push(metrics::heading_error_rad(&d).to_degrees());
        }
    }
    // learned magnitude: the median of the trial's first 10 s (at rest,
    // before any magnet comes near)
    let k10 = (10.0 * t.rate_hz) as usize;
    let mut first: Vec<f64> = t.mag_ut[..k10.min(t.len())]
        .iter()
        .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
        .collect();
    let learned = pct(&mut first, 0.5);
    let disturbed = t.name.contains("_disturbed_");
    let (mut off, mut off_flag, mut lp) = (0usize, 0usize, 0usize);
    for i in 0..t.len() {
        let v = t.mag_ut[i];
        let mag = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        let flagged = matches!(r.letters[i], b'L' | b'P');
        lp += usize::from(flagged);
        if (mag / learned - 1.0).abs() > OFF_FRACTION {
            off += 1;
            off_flag += usize::from(flagged);
        }
    }
    if disturbed {
        tot.flagged_off.0 += off_flag;
        tot.flagged_off.1 += off;
    } else {
        tot.flagged_undist.0 += lp;
        tot.flagged_undist.1 += t.len();
    }
    let n_share = errs.len() as f64 / n_mov.max(1) as f64;
    let (p50, p99, max) = (
        pct(&mut errs, 0.5),
        pct(&mut errs, 0.99),
        pct(&mut errs, 1.0),
    );
    tot.n_err.extend(errs);
    let mut ce: Vec<f64> = (0..t.len())
        .filter(|&i| t.movement[i])
        .filter_map(|i| r.cal_err[i].map(f64::abs))
        .collect();
    let ce_rms = (ce.iter().map(|e| e * e).sum::<f64>() / ce.len().max(1) as f64).sqrt();
    let mut sg: Vec<f64> = (0..t.len())
        .filter(|&i| t.movement[i])
        .filter_map(|i| r.sigma[i])
        .collect();
    println!(
        "    calibrated field alone: heading err rms {ce_rms:.2} p95 {:.2}; sigma p50 {:.2}",
        pct(&mut ce, 0.95),
        pct(&mut sg, 0.5)
    );
    tot.rmse.push((t.name.clone(), m.heading_rmse_deg));
    println!(
        "{:<44} head {:6.2} incl {:5.2} miss {:4.1}% | firstN {:>6} N {:5.1}% err p50 {:5.2} p99 {:5.2} max {:6.2} | L/P {:6} off15 {:6} flagged {:5.1}%",
        t.name,
        m.heading_rmse_deg,
        m.inclination_rmse_deg,
        100.0 * m.missing_share(),
        first_n.map_or("-".into(), |s| format!("{s:.1}")),
        100.0 * n_share,
        p50,
        p99,
        max,
        lp,
        off,
        if off > 0 { 100.0 * off_flag as f64 / off as f64 } else { f64::NAN },
    );
    if verbose {
        for i in (0..t.len()).step_by((10.0 * t.rate_hz) as usize) {
            let hd = |q: &Quat| {
                // body x in ENU
                let (w, x, y, z) = (q[0], q[1], q[2], q[3]);
                let ex = 1.0 - 2.0 * (y * y + z * z);
                let ey = 2.0 * (x * y + w * z);
                (90.0 - ey.atan2(ex).to_degrees()).rem_euclid(360.0)
            };
            println!(
                "    t {:5.0} {} sigma {:?} calerr {:?} ref {:?} est {:?}",
                t.t_s[i],
                r.letters[i] as char,
                r.sigma[i].map(|s| (s * 100.0).round() / 100.0),
                r.cal_err[i].map(|s| (s * 10.0).round() / 10.0),
                t.ref_q[i].as_ref().map(|q| hd(q).round()),
                r.est[i].as_ref().map(|q| hd(q).round())
            );
        }
        if let Some(c) = &r.last_cal {
            println!("    {c}");
        }
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let mut dir = PathBuf::from("../shared/data/broad");
    let mut warm: Option<String> = None;
    let mut only: Option<String> = None;
    let mut verbose = false;
    let mut bound: Option<f64> = None;
    let mut dip: Option<f64> = None;
    let mut magpct: Option<f64> = None;
    let mut generic = false;
    let mut config: Option<PathBuf> = None;
    while let Some(a) = args.next() {
        match a.as_str() {
            "--warm" => warm = args.next(),
            "--only" => only = args.next(),
            "--config" => config = args.next().map(PathBuf::from),
            "-v" => verbose = true,
            "--dip" => dip = args.next().and_then(|b| b.parse().ok()),
            "--mag" => magpct = args.next().and_then(|b| b.parse().ok()),
            "--generic" => generic = true,
            "--bound" => bound = args.next().and_then(|b| b.parse().ok()),
            _ => dir = PathBuf::from(a),
        }
    }
    let trials = broad::load_dir(&dir).unwrap_or_else(|e| {
        eprintln!("{e}");
        std::process::exit(1)
    });
    let _ = config;
    let mut cfg = CoreConfig::default();
    if let Some(d) = dip {
        cfg.calibrator.disturbance.dip_deg = d;
    }
    if let Some(d) = magpct {
        cfg.calibrator.disturbance.magnitude_pct = d;
    }
    if generic {
        cfg.attitude.ahrs.vehicle = headingd_core::attitude::ahrs::Vehicle::Generic;
    }
    if let Some(b) = bound {
        cfg.calibrator.n_bound_deg = b;
    }
    let prior = warm.as_ref().map(|w| {
        let t = trials
            .iter()
            .find(|t| t.name.starts_with(w.as_str()))
            .expect("warm trial");
        run(t, &cfg, None).state.expect("a state")
    });
    let mut tot = Totals::default();
    for t in &trials {
        if only
            .as_ref()
            .is_some_and(|o| !t.name.starts_with(o.as_str()))
        {
            continue;
        }
        let r = run(t, &cfg, prior.as_ref());
        report(t, &r, &mut tot, verbose);
    }
    let n = tot.rmse.len() as f64;
    let mean = tot.rmse.iter().map(|x| x.1).sum::<f64>() / n;
    let magnets: Vec<f64> = tot
        .rmse
        .iter()
        .filter(|x| x.0.contains("attached"))
        .map(|x| x.1)
        .collect();
    let within5 = tot.n_err.iter().filter(|&&e| e <= 5.0).count();
    println!(
        "mean heading RMSE {mean:.2}; attached magnets mean {:.2}; N samples {} within 5°: {:.2}% (p99 {:.2}); disturbed off15 flagged {:.1}% ({} of {}); undisturbed L/P {:.2}% ({} of {})",
        magnets.iter().sum::<f64>() / magnets.len().max(1) as f64,
        tot.n_err.len(),
        100.0 * within5 as f64 / tot.n_err.len().max(1) as f64,
        pct(&mut tot.n_err.clone(), 0.99),
        100.0 * tot.flagged_off.0 as f64 / tot.flagged_off.1.max(1) as f64,
        tot.flagged_off.0,
        tot.flagged_off.1,
        100.0 * tot.flagged_undist.0 as f64 / tot.flagged_undist.1.max(1) as f64,
        tot.flagged_undist.0,
        tot.flagged_undist.1,
    );
}
