//! A calibration restored from the state file is checked before it is
//! trusted: impossible numbers are refused (the file set aside), and one
//! that does not fit the module's field now (another module, another
//! mounting) is dropped on the first samples instead of being served as `N`.

use headingd::harness::{encode_cycles, run_over_pty, scenario_config, RunResult, TempDir};
use headingd_core::pipeline::Pipeline;
use headingd_core::time::Timestamp;
use headingd_lab::sim::{generate, Scenario};
use nalgebra::{Matrix3, Vector3};
use std::path::{Path, PathBuf};

/// The state the daemon would save after running `sc` to its end.
fn learned_state(sc: &Scenario, dir: &Path) -> PathBuf {
    let cfg = scenario_config(sc, &dir.join("imu0"), dir);
    let mut p = Pipeline::new(cfg.core.clone());
    let mut out = Vec::new();
    for (_, b) in encode_cycles(sc, &generate(sc, 7), &cfg.core.scales) {
        p.push(&b, Timestamp(0), &mut out);
        out.clear();
    }
    let st = p.calibration_state().expect("a calibration");
    assert!(st.calibration.is_some());
    let path = dir.join("cal.json");
    headingd::statefile::save(&path, &st).unwrap();
    path
}

fn run_with_state(sc: &Scenario, state: &Path) -> RunResult {
    let state = state.to_path_buf();
    crate::support::runtime()
        .block_on(run_over_pty(
            sc,
            1,
            0.0,
            |c| c.state_file = Some(state),
            |_, _| {},
        ))
        .expect("scenario run")
}

fn bad_n(r: &RunResult, limit: f64) -> Vec<(f64, Option<f64>)> {
    r.att
        .iter()
        .filter(|p| p.mag_st == "N" && p.error.is_none_or(|e| e.abs() > limit))
        .map(|p| (p.t_s, p.error))
        .collect()
}

fn set_aside_files(dir: &Path) -> usize {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with("cal.json.bad-"))
        .count()
}

#[test]
fn an_impossible_hard_iron_offset_is_refused_and_the_file_set_aside() {
    let d = TempDir::new("restored-h0").unwrap();
    let sc = Scenario::tumble();
    let path = learned_state(&sc, &d.0);
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
    v["calibration"]["h0"] = serde_json::json!([1e308, 0.0, 0.0]);
    std::fs::write(&path, serde_json::to_vec(&v).unwrap()).unwrap();
    let r = run_with_state(&sc, &path);
    assert_eq!(
        set_aside_files(&d.0),
        1,
        "the impossible state was not set aside"
    );
    let bad = bad_n(&r, 3.0);
    assert!(
        bad.is_empty(),
        "{} N samples > 3° off: {:?}",
        bad.len(),
        &bad[..bad.len().min(5)]
    );
    for a in &r.att_json {
        if a.get("mag_st").and_then(|m| m.as_str()) == Some("N") {
            assert!(a["mag_x"].is_f64(), "an N sample without a field: {a}");
        }
    }
}

#[test]
fn a_calibration_from_another_module_is_dropped_on_the_first_samples() {
    let d = TempDir::new("restored-other").unwrap();
    let learned_on = Scenario::tumble();
    let path = learned_state(&learned_on, &d.0);
    // the same kind of module, another unit: other soft and hard iron
    let mut now = Scenario::tumble();
    now.h0 = Vector3::new(210.0, -160.0, -90.0);
    now.m_inv = Matrix3::new(1.1, -0.05, 0.02, -0.05, 0.9, 0.03, 0.02, 0.03, 1.05);
    let r = run_with_state(&now, &path);
    let bad = bad_n(&r, 3.0);
    assert!(
        bad.is_empty(),
        "{} N samples > 3° off, the first: {:?}",
        bad.len(),
        &bad[..bad.len().min(5)]
    );
    // and it does calibrate afresh
    assert!(r.att.iter().any(|p| p.mag_st == "N"), "never calibrated");
}

#[test]
fn a_calibration_of_this_module_passes_and_is_used_at_once() {
    let d = TempDir::new("restored-same").unwrap();
    let sc = Scenario::tumble();
    let path = learned_state(&sc, &d.0);
    let r = run_with_state(&sc, &path);
    let bad = bad_n(&r, 3.0);
    assert!(
        bad.is_empty(),
        "{} N samples > 3° off: {:?}",
        bad.len(),
        &bad[..bad.len().min(5)]
    );
    let first_n = r
        .att
        .iter()
        .position(|p| p.mag_st == "N")
        .expect("N at all");
    // a fresh start takes about 30 s of the tumble; the restored one is
    // checked on its first 30 magnetometer samples
    assert!(first_n <= 40, "first N at sample {first_n}");
}
