//! Real recordings that travel with the repository: the first 90-115 s of
//! three BROAD trials (`tests/data/broad`, cut by its `cut.py`, rows
//! unchanged), so the calibrator's behaviour on a real sensor is checked
//! on every machine, not only where the whole dataset lies beside the
//! checkout. The default configuration, a cold start, as a new user runs it.

use headingd_core::pipeline::{CoreConfig, Pipeline};
use headingd_lab::broad::metrics::{evaluate, TrialMetrics};
use headingd_lab::broad::run::{run_headingd, run_vqf, sample, Start};
use headingd_lab::broad::status::{trial_status, StatusRow};
use headingd_lab::broad::{load_trial, Trial};
use std::path::PathBuf;

/// One of the bundled excerpts, by its file name without `.csv.gz`.
pub(crate) fn bundled(name: &str) -> Trial {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/broad")
        .join(format!("{name}.csv.gz"));
    load_trial(&path).unwrap_or_else(|e| panic!("{e}"))
}

const CALM: &str = "01_undisturbed_slow_rotation_A_first90s";
const CAP: &str = "12_undisturbed_slow_translation_C_first90s";
const MAGNET: &str = "32_disturbed_attached_magnet_1cm_first115s";

/// The configuration a daemon runs with no configuration file.
fn defaults() -> CoreConfig {
    headingd::config::validate::validate(&headingd::config::parse("", "t").unwrap())
        .unwrap()
        .core
}

/// BROAD's metrics of `t` run from `start` in the default configuration.
fn scored(t: &Trial, start: &Start) -> TrialMetrics {
    evaluate(
        &run_headingd(t, &defaults(), start).quat,
        &t.ref_q,
        &t.movement,
    )
}

fn cold(t: &Trial) -> TrialMetrics {
    scored(t, &Start::Cold)
}

fn uncorrected(t: &Trial) -> TrialMetrics {
    scored(t, &Start::Uncorrected)
}

/// The "N" samples within `deg` of the reference, and how many there are.
fn n_within(row: &StatusRow, deg: f64) -> (usize, usize) {
    let within = row.n_err_deg.iter().filter(|&&e| e <= deg).count();
    (within, row.n_err_deg.len())
}

#[test]
fn bundled_slow_rotation_reaches_n_within_a_minute_and_n_holds_within_5_degrees() {
    let t = bundled(CALM);
    let row = trial_status(&t, &defaults());
    let first = row.first_n_s.expect("N reached");
    assert!(
        first <= 60.0,
        "first N {first:.1} s after the movement began"
    );
    let (within, n) = n_within(&row, 5.0);
    assert!(n >= 2000, "{n} N samples");
    assert!(
        within as f64 >= 0.99 * n as f64,
        "{within} of {n} N samples within 5°"
    );
    // nothing on an undisturbed trial is a disturbance
    assert!(
        row.flagged as f64 <= 0.01 * row.samples as f64,
        "{} of {} samples L/P",
        row.flagged,
        row.samples
    );
}

#[test]
fn bundled_slow_rotation_is_as_good_as_the_datasets_calibration_and_better_than_vqf() {
    // the data are already calibrated: learning from nothing must not
    // make the heading worse than no correction, nor than the state of the
    // art given that calibration
    let t = bundled(CALM);
    let (ours, none) = (cold(&t), uncorrected(&t));
    let vqf = evaluate(&run_vqf(&t), &t.ref_q, &t.movement);
    assert!(
        ours.heading_rmse_deg <= none.heading_rmse_deg + 0.1,
        "cold {:.2}° against no correction {:.2}°",
        ours.heading_rmse_deg,
        none.heading_rmse_deg
    );
    assert!(
        ours.heading_rmse_deg <= vqf.heading_rmse_deg,
        "cold {:.2}° against VQF {:.2}°",
        ours.heading_rmse_deg,
        vqf.heading_rmse_deg
    );
    assert!(
        ours.inclination_rmse_deg <= vqf.inclination_rmse_deg + 0.05,
        "inclination {:.2}° against VQF {:.2}°",
        ours.inclination_rmse_deg,
        vqf.inclination_rmse_deg
    );
    assert!(ours.missing_share() <= 0.05, "{ours:?}");
}

#[test]
fn bundled_small_cap_of_directions_serves_no_offset_and_no_wrong_n() {
    let t = bundled(CAP);
    let cfg = CoreConfig {
        rate_hz: t.rate_hz,
        ..defaults()
    };
    let field = cfg.calibrator.field_strength;
    let mut p = Pipeline::new(cfg);
    let (mut out, mut worst) = (Vec::new(), 0.0f64);
    for i in 0..t.len() {
        p.process(&sample(&t, i), &mut out);
        out.clear();
        if let Some(c) = p.calibrator().current() {
            worst = worst.max((c.m * c.h0).norm() / field);
        }
    }
    assert!(worst <= 0.2, "offset served: {worst:.3} of the field");
    let m = cold(&t);
    assert!(m.heading_rmse_deg <= 3.0, "heading RMSE {m:?}");
    // what the data do not determine is not "N" off the bound either
    let row = trial_status(&t, &defaults());
    let (within, n) = n_within(&row, 5.0);
    assert_eq!(within, n, "{within} of {n} N samples within 5°");
}

#[test]
fn bundled_magnet_riding_on_the_module_is_flagged_from_a_cold_start() {
    let t = bundled(MAGNET);
    let row = trial_status(&t, &defaults());
    assert!(row.off >= 5000, "{} samples >15 % off", row.off);
    assert!(
        row.off_flagged as f64 >= 0.95 * row.off as f64,
        "{} of {} samples >15 % off flagged L/P",
        row.off_flagged,
        row.off
    );
    let (within, n) = n_within(&row, 5.0);
    assert_eq!(within, n, "{within} of {n} N samples within 5°");
    let m = cold(&t);
    assert!(m.heading_rmse_deg <= 4.0, "heading RMSE {m:?}");
}

#[test]
fn bundled_trials_averaged_to_95_and_29_hz_keep_the_magnet_flagged_and_the_heading() {
    // a module 3 or 10 times slower, with an output filter over its period
    for k in [3, 10] {
        let magnet = bundled(MAGNET).decimated(k);
        let row = trial_status(&magnet, &defaults());
        assert!(
            row.off_flagged as f64 >= 0.95 * row.off as f64,
            "every {k} rows: {} of {} samples >15 % off flagged L/P",
            row.off_flagged,
            row.off
        );
        let m = cold(&magnet);
        assert!(m.heading_rmse_deg <= 4.0, "every {k} rows: magnet {m:?}");
        for name in [CALM, CAP] {
            let t = bundled(name).decimated(k);
            let (ours, none) = (cold(&t), uncorrected(&t));
            assert!(
                ours.heading_rmse_deg <= none.heading_rmse_deg + 0.3,
                "every {k} rows, {name}: cold {:.2}° against no correction {:.2}°",
                ours.heading_rmse_deg,
                none.heading_rmse_deg
            );
            let (within, n) = n_within(&trial_status(&t, &defaults()), 5.0);
            assert_eq!(
                within, n,
                "every {k} rows, {name}: {within} of {n} N within 5°"
            );
        }
    }
}
