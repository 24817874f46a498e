//! The accelerometer's lag learned as its own (`attitude.accel_timing_learn`)
//! on real recordings averaged down to a slow module's rate, and `bench
//! broad --config` running a configuration other than the defaults.

use headingd::harness::TempDir;
use headingd_core::pipeline::CoreConfig;
use headingd_lab::broad::metrics::evaluate;
use headingd_lab::broad::run::{run_headingd, run_vqf, Start};
use headingd_lab::broad::{load_trial, Trial};
use std::path::PathBuf;

fn bundled_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/broad")
}

/// The bundled trials, every ten rows averaged into one (28.6 Hz).
fn slow_trials() -> Vec<Trial> {
    [
        "01_undisturbed_slow_rotation_A_first90s",
        "12_undisturbed_slow_translation_C_first90s",
        "32_disturbed_attached_magnet_1cm_first115s",
    ]
    .iter()
    .map(|n| {
        load_trial(&bundled_dir().join(format!("{n}.csv.gz")))
            .unwrap_or_else(|e| panic!("{e}"))
            .decimated(10)
    })
    .collect()
}

fn config(text: &str) -> CoreConfig {
    headingd::config::validate::validate(&headingd::config::parse(text, "t").unwrap())
        .unwrap()
        .core
}

/// Mean inclination RMSE (degrees) over `trials`, cold start.
fn mean_inclination(trials: &[Trial], cfg: &CoreConfig) -> f64 {
    let sum: f64 = trials
        .iter()
        .map(|t| {
            evaluate(
                &run_headingd(t, cfg, &Start::Cold).quat,
                &t.ref_q,
                &t.movement,
            )
            .inclination_rmse_deg
        })
        .sum();
    sum / trials.len() as f64
}

#[test]
fn a_slow_module_averaging_its_readings_is_followed_closer_with_accel_timing_learn() {
    let trials = slow_trials();
    let plain = mean_inclination(&trials, &config(""));
    let late = mean_inclination(&trials, &config("[attitude]\naccel_timing_learn = true\n"));
    let vqf: f64 = trials
        .iter()
        .map(|t| evaluate(&run_vqf(t), &t.ref_q, &t.movement).inclination_rmse_deg)
        .sum::<f64>()
        / trials.len() as f64;
    // measured 0.95° by default, 0.61° with it, VQF 0.73°
    assert!(
        late <= plain - 0.2,
        "{late:.3}° against {plain:.3}° by default"
    );
    assert!(late <= vqf, "{late:.3}° against VQF's {vqf:.3}°");
}

#[test]
fn bench_broad_runs_a_configuration_file_and_refuses_a_bad_value() {
    let dir = TempDir::new("bench-config").unwrap();
    let bench = |config: Option<&str>| {
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_headingd"));
        c.args(["bench", "broad", "--decimate", "10", "--data"])
            .arg(bundled_dir());
        if let Some(text) = config {
            let path = dir.0.join("headingd.toml");
            std::fs::write(&path, text).unwrap();
            c.arg("--config").arg(path);
        }
        c.output().unwrap()
    };
    let defaults = bench(None);
    assert!(defaults.status.success());
    let other = bench(Some("[attitude]\naccel_timing_learn = true\n"));
    assert!(
        other.status.success(),
        "{}",
        String::from_utf8_lossy(&other.stderr)
    );
    // the setting reached the pipeline: the figures differ
    assert_ne!(defaults.stdout, other.stdout);
    let bad = bench(Some("[attitude]\naccel_timing_learn = 3\n"));
    assert!(!bad.status.success());
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("line 2") && err.contains("attitude.accel_timing_learn"),
        "{err}"
    );
}

/// Roll error RMS (degrees) of the tumble after 40 s, its module averaging
/// its readings over each period, in `vqf` mode with `accel_timing_learn`.
fn averaged_tumble_roll_rms(accel_timing_learn: bool) -> f64 {
    use headingd_core::attitude::Mode;
    use headingd_core::calib::EstimatorKind;
    use headingd_lab::accuracy::run::{core_config, run_scenario_with};
    let sc = headingd_lab::sim::Scenario::tumble().with_timing(0.0, 0.0, true);
    let mut core = core_config(&sc, EstimatorKind::Als, Mode::Vqf);
    core.attitude.vqf.accel_timing_learn = accel_timing_learn;
    let o = run_scenario_with(&sc, 1, core, None);
    let late: Vec<f64> = o
        .track
        .iter()
        .zip(&o.roll_err)
        .filter(|(p, _)| p.0 >= 40.0)
        .map(|(_, e)| e.expect("an attitude after 40 s"))
        .collect();
    (late.iter().map(|e| e * e).sum::<f64>() / late.len() as f64).sqrt()
}

#[test]
fn the_simulated_module_averaging_its_readings_is_followed_closer_with_accel_timing_learn() {
    let (plain, late) = (
        averaged_tumble_roll_rms(false),
        averaged_tumble_roll_rms(true),
    );
    // `bench attitude --seeds 5 --averaged [--accel-timing-learn]`: roll
    // RMS 1.24° by default, 0.31° with it (medians over five seeds)
    assert!(
        late < 0.5 * plain,
        "{late:.3}° against {plain:.3}° by default"
    );
}
