//! The calibrator on real recordings (BROAD, `../shared/data/broad` beside
//! the repository; skipped with a message when it is not there).

use headingd_core::attitude::ahrs::Vehicle;
use headingd_core::pipeline::{CoreConfig, Pipeline};
use headingd_core::report::Record;
use headingd_lab::broad::metrics::evaluate;
use headingd_lab::broad::run::{rest_field_ut, run_headingd, sample, Start};
use headingd_lab::broad::{load_trial, Trial};
use std::path::PathBuf;

fn trial(prefix: &str) -> Option<Trial> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/broad");
    let Ok(rd) = std::fs::read_dir(&dir) else {
        eprintln!("skipped: no BROAD data at {}", dir.display());
        return None;
    };
    let path = rd.filter_map(|e| e.ok().map(|e| e.path())).find(|p| {
        p.file_name()
            .is_some_and(|n| n.to_string_lossy().starts_with(prefix))
    });
    match path {
        Some(p) => Some(load_trial(&p).expect("a readable trial")),
        None => {
            eprintln!("skipped: no trial {prefix} in {}", dir.display());
            None
        }
    }
}

/// Share of samples whose raw field is more than 15 % off the magnitude at
/// rest that are flagged L/P, and share of all samples flagged.
fn flagged(t: &Trial, mag_st: &[u8]) -> (f64, f64) {
    let rest = rest_field_ut(t).unwrap();
    let norm = |v: &[f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let (mut off, mut off_flag, mut all_flag) = (0usize, 0usize, 0usize);
    for (i, v) in t.mag_ut.iter().enumerate() {
        let f = matches!(mag_st[i], b'L' | b'P');
        all_flag += usize::from(f);
        if (norm(v) / rest - 1.0).abs() > 0.15 {
            off += 1;
            off_flag += usize::from(f);
        }
    }
    (
        off_flag as f64 / off.max(1) as f64,
        all_flag as f64 / t.len() as f64,
    )
}

#[test]
fn a_small_cap_of_directions_serves_no_offset_the_data_do_not_determine() {
    let Some(t) = trial("12_") else { return };
    let mut cfg = CoreConfig {
        rate_hz: t.rate_hz,
        ..CoreConfig::default()
    };
    let field = cfg.calibrator.field_strength;
    let mut p = Pipeline::new(cfg.clone());
    let mut out = Vec::new();
    let mut worst: f64 = 0.0;
    for i in 0..t.len() {
        p.process(&sample(&t, i), &mut out);
        out.retain(|r| matches!(r, Record::Cal(_)));
        if let Some(c) = p.calibrator().current() {
            worst = worst.max((c.m * c.h0).norm() / field);
        }
    }
    // the run served an offset of more than twice the field
    assert!(worst <= 0.2, "offset served: {worst:.3} of the field");
    // with the attitude filter's generic body (the car model is not made
    // for a hand-held module), the heading stays as good as no correction
    cfg.attitude.ahrs.vehicle = Vehicle::Generic;
    let run = run_headingd(&t, &cfg, &Start::Cold);
    let m = evaluate(&run.quat, &t.ref_q, &t.movement);
    assert!(
        m.heading_rmse_deg <= 3.0,
        "heading RMSE {:.2}°",
        m.heading_rmse_deg
    );
}

#[test]
fn a_given_calibration_flags_the_attached_magnet() {
    let (Some(magnet), Some(calm)) = (trial("32_"), trial("01_")) else {
        return;
    };
    let cfg = CoreConfig::default();
    // the dataset's own calibration, at the field the module saw at rest
    let field_ut = rest_field_ut(&calm).unwrap();
    let run = run_headingd(&magnet, &cfg, &Start::Given { field_ut });
    let (off_flagged, _) = flagged(&magnet, &run.mag_st);
    assert!(
        off_flagged >= 0.95,
        "{:.1} % of the samples >15 % off flagged",
        100.0 * off_flagged
    );
    // how much of an undisturbed trial it flags, for the record (the
    // field in that room varies by about ±10 % undisturbed)
    let run = run_headingd(&calm, &cfg, &Start::Given { field_ut });
    let (_, all) = flagged(&calm, &run.mag_st);
    eprintln!(
        "undisturbed trial, given calibration: {:.2} % flagged L/P",
        100.0 * all
    );
}

#[test]
fn a_magnet_riding_on_the_module_is_flagged_while_it_is_there_from_a_cold_start() {
    let (Some(one), Some(three), Some(calm)) = (trial("32_"), trial("34_"), trial("04_")) else {
        return;
    };
    let cfg = CoreConfig::default();
    // the magnet is re-learnt as the module's iron while it rides along,
    // and the field is still reported off the calibration it replaced
    for t in [&one, &three] {
        let run = run_headingd(t, &cfg, &Start::Cold);
        let (off_flagged, _) = flagged(t, &run.mag_st);
        assert!(
            off_flagged >= 0.95,
            "{}: {:.1} % of the samples >15 % off flagged",
            t.name,
            100.0 * off_flagged
        );
        let m = evaluate(&run.quat, &t.ref_q, &t.movement);
        assert!(m.heading_rmse_deg <= 4.0, "{}: {m:?}", t.name);
    }
    let run = run_headingd(&calm, &cfg, &Start::Cold);
    let (_, all) = flagged(&calm, &run.mag_st);
    assert!(all <= 0.01, "undisturbed: {:.2} % flagged", 100.0 * all);
}

#[test]
fn a_cold_start_on_slow_rotation_reaches_n_and_n_holds_within_5_degrees() {
    let Some(t) = trial("04_") else { return };
    let mut cfg = CoreConfig::default();
    cfg.attitude.mode = headingd_core::attitude::Mode::Vqf;
    let row = headingd_lab::broad::status::trial_status(&t, &cfg);
    let first = row.first_n_s.expect("N reached");
    assert!(
        first <= 60.0,
        "first N {first:.1} s after the movement began"
    );
    let n = row.n_err_deg.len();
    let within = row.n_err_deg.iter().filter(|&&e| e <= 5.0).count();
    assert!(n > 1000, "{n} N samples");
    assert!(
        within as f64 >= 0.99 * n as f64,
        "{within} of {n} N samples within 5°"
    );
}
