//! BROAD's real recordings (`../shared/data/broad` beside the checkout)
//! through the pipeline in the default configuration (`vqf` mode),
//! warm-started from the state trial 01
//! left, against VQF given the dataset's own calibration. Skipped, saying
//! so, where the data is not there.

use headingd_core::attitude::Mode;
use headingd_core::pipeline::CoreConfig;
use headingd_lab::broad::run::{as_saved, run_headingd, run_vqf, Start};
use headingd_lab::broad::{evaluate, load_trial, Trial, TrialMetrics};
use std::path::PathBuf;

fn data_dir() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/broad");
    if dir.is_dir() {
        Some(dir)
    } else {
        println!("skipped: {} is not there", dir.display());
        None
    }
}

fn trial(dir: &std::path::Path, name: &str) -> Trial {
    load_trial(&dir.join(format!("{name}.csv.gz"))).unwrap_or_else(|e| panic!("{e}"))
}

/// The configuration a daemon runs with no configuration file.
fn defaults() -> CoreConfig {
    let cfg = headingd::config::validate::validate(&headingd::config::parse("", "t").unwrap())
        .unwrap()
        .core;
    assert_eq!(cfg.attitude.mode, Mode::Vqf, "the default attitude mode");
    cfg
}

fn metrics(t: &Trial, q: &[Option<[f64; 4]>]) -> TrialMetrics {
    evaluate(q, &t.ref_q, &t.movement)
}

/// The cold start's figures and no correction's on `t`.
fn cold_and_none(t: &Trial, cfg: &CoreConfig) -> (TrialMetrics, TrialMetrics) {
    let run = |start: &Start| metrics(t, &run_headingd(t, cfg, start).quat);
    (run(&Start::Cold), run(&Start::Uncorrected))
}

/// Runs `names` (every `decimate` rows averaged into one) from the state
/// trial 01 left at the same rate, checks each against VQF's figures with
/// the target's margins, and returns headingd's (heading, inclination) RMSE.
fn warm_within_vqf(dir: &std::path::Path, decimate: usize, names: &[&str]) -> Vec<(f64, f64)> {
    let cfg = defaults();
    let first = trial(dir, "01_undisturbed_slow_rotation_A").decimated(decimate);
    let state = run_headingd(&first, &cfg, &Start::Cold)
        .state
        .and_then(|s| as_saved(&s))
        .expect("trial 01 leaves a calibration state");
    let warm = Start::Warm(Box::new(state));
    names
        .iter()
        .map(|name| {
            let t = trial(dir, name).decimated(decimate);
            let ours = metrics(&t, &run_headingd(&t, &cfg, &warm).quat);
            let vqf = metrics(&t, &run_vqf(&t));
            println!(
                "{name} at {:.1} Hz: headingd {:.2}/{:.2}, VQF {:.2}/{:.2}",
                t.rate_hz,
                ours.heading_rmse_deg,
                ours.inclination_rmse_deg,
                vqf.heading_rmse_deg,
                vqf.inclination_rmse_deg
            );
            // every movement sample has a heading from a restored calibration
            assert!(ours.missing_share() < 0.01, "{name}: {ours:?}");
            // no trial worse than VQF's by more than the target's 2° (with margin)
            assert!(
                ours.heading_rmse_deg < vqf.heading_rmse_deg + 1.5,
                "{name}: {ours:?} vs {vqf:?}"
            );
            assert!(
                ours.inclination_rmse_deg < vqf.inclination_rmse_deg + 0.2,
                "{name}: {ours:?} vs {vqf:?}"
            );
            (ours.heading_rmse_deg, ours.inclination_rmse_deg)
        })
        .collect()
}

const ROTATION_TRANSLATION_VIBRATION: [&str; 3] = [
    "04_undisturbed_slow_rotation_with_breaks_A",
    "15_undisturbed_fast_translation_A",
    "26_disturbed_phone_vibration_A",
];

#[test]
fn the_default_warm_start_is_within_vqfs_figures_on_rotation_translation_and_vibration() {
    let Some(dir) = data_dir() else { return };
    let rows = warm_within_vqf(&dir, 1, &ROTATION_TRANSLATION_VIBRATION);
    let n = rows.len() as f64;
    let sum_h: f64 = rows.iter().map(|r| r.0).sum();
    let sum_i: f64 = rows.iter().map(|r| r.1).sum();
    // measured 1.31° / 0.61°; the target on all 15 trials is 2.5° / 0.75°
    assert!(
        sum_h / n < 2.0 && sum_i / n < 0.75,
        "means {} / {}",
        sum_h / n,
        sum_i / n
    );
}

#[test]
fn a_cold_start_gives_a_heading_to_nearly_every_movement_sample() {
    let Some(dir) = data_dir() else { return };
    let t = trial(&dir, "26_disturbed_phone_vibration_A");
    let m = metrics(&t, &run_headingd(&t, &defaults(), &Start::Cold).quat);
    // measured 3.1 %; the target is at most 5 %
    assert!(m.missing_share() < 0.05, "{m:?}");
    assert!(m.inclination_rmse_deg < 0.9, "{m:?}");
}

#[test]
fn a_module_three_times_slower_is_still_within_vqfs_figures() {
    let Some(dir) = data_dir() else { return };
    // 95.2 Hz: every three rows averaged into one, as `bench broad --decimate 3`;
    // measured 04 1.04/0.91 against 0.74/0.89, 15 1.99/0.49 against
    // 2.13/0.45, 26 1.60/0.50 against 1.86/0.57
    let t = trial(&dir, "04_undisturbed_slow_rotation_with_breaks_A").decimated(3);
    assert!((t.rate_hz - 285.714 / 3.0).abs() < 0.01, "{}", t.rate_hz);
    warm_within_vqf(&dir, 3, &ROTATION_TRANSLATION_VIBRATION);
}

#[test]
fn bench_broad_refuses_a_decimation_that_leaves_no_rows() {
    let Some(dir) = data_dir() else { return };
    let bench = |decimate: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_headingd"))
            .args(["bench", "broad", "--data"])
            .arg(&dir)
            .args(["--decimate", decimate])
            .output()
            .unwrap()
    };
    let out = bench("1000000");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--decimate 1000000 leaves"), "{err}");
    let out = bench("0");
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("--decimate"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn no_correction_is_the_cold_start_where_no_fit_is_served() {
    let Some(dir) = data_dir() else { return };
    let cfg = defaults();
    // trial 12 hardly turns: from a cold start no fit is served, so
    // `bench broad`'s "none" column is the cold start itself
    let t = trial(&dir, "12_undisturbed_slow_translation_C");
    let cold = run_headingd(&t, &cfg, &Start::Cold).quat;
    assert_eq!(cold, run_headingd(&t, &cfg, &Start::Uncorrected).quat);
    // trial 08 turns fast every way: the fits change the heading (measured
    // 1.53° cold, 2.93° with no correction)
    let t = trial(&dir, "08_undisturbed_fast_rotation_with_breaks_A");
    let (cold, none) = cold_and_none(&t, &cfg);
    assert!(none.missing_share() < 0.02, "{none:?}");
    assert!(
        none.heading_rmse_deg > cold.heading_rmse_deg + 0.5,
        "{none:?} vs {cold:?}"
    );
}

#[test]
fn a_cold_start_keeps_no_correction_where_the_fits_agree_with_it() {
    let Some(dir) = data_dir() else { return };
    let cfg = defaults();
    // the data are already calibrated: on the slow rotation and the
    // stationary magnet a single fit's chance disagreement used to replace
    // the uncorrected stand-in for good (measured before: 2.55° against
    // 1.75° with no correction on 01, 3.04° against 2.07° on 30)
    for name in [
        "01_undisturbed_slow_rotation_A",
        "30_disturbed_stationary_magnet_C",
    ] {
        let t = trial(&dir, name);
        let (cold, none) = cold_and_none(&t, &cfg);
        println!(
            "{name}: cold {:.2}°, none {:.2}°",
            cold.heading_rmse_deg, none.heading_rmse_deg
        );
        assert!(cold.missing_share() < 0.02, "{cold:?}");
        assert!(
            cold.heading_rmse_deg <= none.heading_rmse_deg + 0.15,
            "{name}: {cold:?} vs {none:?}"
        );
    }
}
