//! Over real parts: the gyro-aided attitude (both filters, `ahrs` and the
//! default `vqf`) through a pty, the
//! daemon and its socket, in a car, after the daemon's own calibration was
//! restored from disk (not the true one).

use crate::common;

use headingd::harness::{run_over_pty, RunResult, TempDir};
use headingd_core::attitude::Mode;
use headingd_lab::eval::{angle_diff_deg, stats_after, ErrorStats};
use headingd_lab::sim::Scenario;
use std::path::Path;

fn run(sc: &Scenario, seed: u64, state: Option<&Path>, mode: Mode) -> RunResult {
    let state = state.map(Path::to_path_buf);
    common::runtime()
        .block_on(run_over_pty(
            sc,
            seed,
            0.0,
            move |c| {
                c.state_file = state;
                c.core.attitude.mode = mode;
            },
            |_, _| {},
        ))
        .expect("scenario run")
}

fn tilt_errors(r: &RunResult) -> (ErrorStats, ErrorStats) {
    let pitch = ErrorStats::of(
        r.att
            .iter()
            .map(|p| p.pitch.unwrap() - r.sim[p.index].pitch_deg),
    );
    let roll = ErrorStats::of(
        r.att
            .iter()
            .map(|p| angle_diff_deg(p.roll.unwrap(), r.sim[p.index].roll_deg)),
    );
    (pitch, roll)
}

/// A calibration learned on the paper's motion, then a drive from it.
fn drive(dir: &Path, mode: Mode) -> RunResult {
    let state = dir.join("calibration.json");
    let first = run(&Scenario::aniso(), 21, Some(&state), Mode::Ahrs);
    common::assert_complete(&first);
    let r = run(&Scenario::drive(), 22, Some(&state), mode);
    common::assert_complete(&r);
    r
}

#[test]
fn a_drive_meets_the_targets_with_the_daemons_own_calibration() {
    for mode in [Mode::Ahrs, Mode::Vqf] {
        drive_meets_the_targets(mode);
    }
}

fn drive_meets_the_targets(mode: Mode) {
    let dir = TempDir::new("drive").unwrap();
    let r = drive(&dir.0, mode);
    let h = stats_after(&r.track(), 0.0, 180.0);
    assert!(h.rms <= 2.0, "{mode:?}: heading RMS {:.3}", h.rms);
    assert!(h.max <= 6.0, "{mode:?}: heading max {:.3}", h.max);
    let (pitch, roll) = tilt_errors(&r);
    assert!(pitch.rms <= 1.0, "pitch RMS {:.3}", pitch.rms);
    assert!(roll.rms <= 1.0, "roll RMS {:.3}", roll.rms);
    // the gyro bias was learned and kept with the calibration
    let saved: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.0.join("calibration.json")).unwrap()).unwrap();
    let b = saved["gyro_bias_dps"].as_array().expect("gyro bias saved");
    let truth = Scenario::drive().gyro_bias_dps;
    for i in 0..3 {
        let e = b[i].as_f64().unwrap() - truth[i];
        assert!(
            e.abs() < 0.05,
            "{mode:?}: gyro bias axis {i} off by {e:.3} deg/s"
        );
    }
    // rate of turn is reported: the first left turn is +8°/s counter-clockwise
    let turning = r
        .att_json
        .iter()
        .find(|v| v["time"] == Scenario::drive().start.add_secs(35.0).to_string())
        .unwrap();
    let rot = turning["rot"].as_f64().expect("rot");
    assert!(
        (rot + 8.0 * 60.0).abs() < 30.0,
        "rot {rot} deg/min, want about -480 (to port)"
    );
}

#[test]
fn accelerometer_only_tilt_is_what_the_filter_beats_in_a_car() {
    let dir = TempDir::new("drive-tilt").unwrap();
    let tilt = drive(&dir.0, Mode::Tilt);
    let h = stats_after(&tilt.track(), 0.0, 180.0);
    // the car's turns and braking tilt an accelerometer-only attitude
    assert!(h.rms > 5.0, "tilt-only heading RMS only {:.3}", h.rms);
}

#[test]
fn still_and_slow_scenarios_get_no_worse_than_tilt() {
    for (sc, mode) in [Scenario::paper(), Scenario::tumble()]
        .into_iter()
        .flat_map(|sc| [(sc.clone(), Mode::Ahrs), (sc, Mode::Vqf)])
    {
        let a = run(&sc, 7, None, mode);
        let t = run(&sc, 7, None, Mode::Tilt);
        let ha = stats_after(&a.track(), 40.0, 180.0);
        let ht = stats_after(&t.track(), 40.0, 180.0);
        assert!(
            ha.rms <= ht.rms,
            "{} {mode:?}: RMS {:.3} vs tilt {:.3}",
            sc.name,
            ha.rms,
            ht.rms
        );
        assert!(
            ha.max <= ht.max + 0.3,
            "{} {mode:?}: max {:.3} vs tilt {:.3}",
            sc.name,
            ha.max,
            ht.max
        );
    }
}
