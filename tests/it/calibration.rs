//! Issue #3 over real parts: the default estimator's targets, honest status,
//! disturbances, and the calibration kept across a restart — each through a
//! pty, the daemon and its socket.

use crate::common;

use headingd::harness::{run_over_pty, RunResult, TempDir};
use headingd_lab::eval::stats_after;
use headingd_lab::sim::Scenario;
use std::path::Path;

fn run_with_state(sc: &Scenario, seed: u64, state: &Path) -> RunResult {
    let path = state.to_path_buf();
    common::runtime()
        .block_on(run_over_pty(
            sc,
            seed,
            0.0,
            move |c| c.state_file = Some(path),
            |_, _| {},
        ))
        .expect("scenario run")
}

#[test]
fn paper_scenario_beats_the_paper() {
    let sc = Scenario::paper();
    let r = common::run(&sc, 1, 0.0);
    common::assert_complete(&r);
    let track = r.track();
    let last = stats_after(&track, sc.duration_s - 40.0, 180.0);
    assert!(last.rms <= 0.35, "last 40 s RMS {:.3}", last.rms);
    // under 1.5° in every 10 s window after t = 40 s
    let after40 = stats_after(&track, 40.0, 180.0);
    assert!(after40.max <= 1.5, "max after 40 s {:.3}", after40.max);
    common::assert_no_bad_n(&r, "paper");
    let cal = r.cal.last().unwrap();
    assert_eq!(cal["estimator"], "als");
    assert_eq!(
        cal["stage"], "sphere",
        "the paper's sensor is isotropic: {cal}"
    );
}

#[test]
fn anisotropic_iron_on_the_papers_motion() {
    let sc = Scenario::aniso();
    let r = common::run(&sc, 1, 0.0);
    common::assert_complete(&r);
    let track = r.track();
    let last = stats_after(&track, sc.duration_s - 40.0, 180.0);
    assert!(last.rms <= 0.6, "last 40 s RMS {:.3}", last.rms);
    assert!(last.max <= 2.0, "last 40 s max {:.3}", last.max);
    let after80 = stats_after(&track, 80.0, 180.0);
    assert!(after80.max <= 2.5, "max after 80 s {:.3}", after80.max);
    common::assert_no_bad_n(&r, "aniso");
    assert_eq!(r.cal.last().unwrap()["stage"], "full");
}

#[test]
fn no_sample_flagged_n_is_off_by_more_than_2_degrees_anywhere() {
    for (sc, seed) in [
        (Scenario::tumble(), 3),
        (Scenario::disturb(), 4),
        (Scenario::yaw(), 5),
        (Scenario::paper(), 6),
    ] {
        let r = common::run(&sc, seed, 0.0);
        common::assert_complete(&r);
        common::assert_no_bad_n(&r, sc.name);
    }
}

#[test]
fn a_disturbance_is_flagged_and_teaches_nothing() {
    let sc = Scenario::disturb();
    let d = sc.disturbance.unwrap();
    let r = common::run(&sc, 1, 0.0);
    common::assert_complete(&r);
    let during: Vec<_> = r
        .att
        .iter()
        .filter(|p| p.t_s >= d.start_s && p.t_s < d.end_s)
        .collect();
    assert_eq!(during.len(), 30);
    assert!(
        during.iter().all(|p| p.mag_st == "P"),
        "not all flagged P: {:?}",
        during.iter().map(|p| &p.mag_st).collect::<Vec<_>>()
    );
    // CAL records inside the disturbance: same calibration, nothing learned
    let t0 = sc.start.add_secs(d.start_s).to_string();
    let t1 = sc.start.add_secs(d.end_s).to_string();
    let inside: Vec<_> = r
        .cal
        .iter()
        .filter(|c| {
            let t = c["time"].as_str().unwrap();
            t >= t0.as_str() && t < t1.as_str()
        })
        .collect();
    assert!(inside.len() >= 3, "{} CAL records inside", inside.len());
    for c in &inside {
        assert_eq!(c["state"], "disturbed");
        assert_eq!(c["disturbance"], "high");
        assert_eq!(c["M"], inside[0]["M"], "M moved during the disturbance");
        assert_eq!(c["H0"], inside[0]["H0"], "H0 moved during the disturbance");
        assert_eq!(
            c["learned"], inside[0]["learned"],
            "learned during the disturbance"
        );
    }
    assert!(inside[0]["rejected_disturbance"].as_u64().unwrap() > 0);
    // and it ends: calibrated again within a second
    let after = r.att.iter().find(|p| p.t_s >= d.end_s + 1.0).unwrap();
    assert_eq!(after.mag_st, "N");
}

#[test]
fn calibration_survives_a_restart_and_holds_through_yaw_only_driving() {
    let dir = TempDir::new("persist").unwrap();
    let state = dir.0.join("state").join("calibration.json");
    // first drive: the paper's motion with anisotropic iron, then stop
    let first = run_with_state(&Scenario::aniso(), 11, &state);
    common::assert_complete(&first);
    let saved: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&state).expect("saved at exit")).unwrap();
    assert_eq!(saved["format"], 1);
    assert_eq!(saved["estimator"], "als");
    // second start: two minutes of yaw-only driving, ±3° tilts
    let sc = Scenario::yaw();
    let second = run_with_state(&sc, 12, &state);
    common::assert_complete(&second);
    // a heading from the very first sample: the calibration was restored
    assert!(
        second.att[0].error.is_some(),
        "no heading at the first sample"
    );
    let whole = stats_after(&second.track(), 0.0, 180.0);
    assert!(whole.rms <= 0.6, "yaw drive RMS {:.3}", whole.rms);
    assert!(whole.max <= 2.0, "yaw drive max {:.3}", whole.max);
    common::assert_no_bad_n(&second, "yaw after restore");
    let first_learned = first.cal.last().unwrap()["learned"].as_u64().unwrap();
    let second_learned = second.cal.last().unwrap()["learned"].as_u64().unwrap();
    assert!(
        second_learned > first_learned,
        "counters continue across the restart"
    );
}

#[test]
fn a_corrupt_state_file_is_set_aside_and_the_daemon_starts_fresh() {
    let dir = TempDir::new("corrupt").unwrap();
    let state = dir.0.join("calibration.json");
    std::fs::write(&state, b"{\"format\":1,\"estimator\":\"als\",\"devi").unwrap();
    let r = run_with_state(&Scenario::tumble(), 2, &state);
    common::assert_complete(&r);
    let aside: Vec<_> = std::fs::read_dir(&dir.0)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| {
            e.file_name()
                .to_string_lossy()
                .starts_with("calibration.json.bad-")
        })
        .collect();
    assert_eq!(aside.len(), 1, "the bad file was not kept aside");
    assert_eq!(
        std::fs::read(aside[0].path()).unwrap(),
        b"{\"format\":1,\"estimator\":\"als\",\"devi"
    );
    // a fresh start: the first sample has no heading
    assert!(r.att[0].error.is_none());
    // and the new calibration was saved at exit
    assert!(matches!(headingd::statefile::peek(&state), Ok(Some(_))));
}

#[test]
fn a_calibration_learned_under_another_mounting_is_not_used() {
    let dir = TempDir::new("remount").unwrap();
    let state = dir.0.join("calibration.json");
    let first = run_with_state(&Scenario::tumble(), 8, &state);
    common::assert_complete(&first);
    let path = state.clone();
    let m = headingd_core::mounting::Mounting::from_named("y-forward,z-up").unwrap();
    let second = common::runtime()
        .block_on(run_over_pty(
            &Scenario::tumble(),
            9,
            0.0,
            move |c| {
                c.state_file = Some(path);
                c.core.mounting = m;
            },
            |_, _| {},
        ))
        .expect("scenario run");
    // a fresh start: no heading at the first sample, the old file kept aside
    assert!(
        second.att[0].error.is_none(),
        "restored across a mounting change"
    );
    let aside = std::fs::read_dir(&dir.0)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| {
            e.file_name()
                .to_string_lossy()
                .starts_with("calibration.json.bad-")
        })
        .count();
    assert_eq!(aside, 1);
}

/// The tumble at `rate_hz` with `h0_add` (counts) added to its hard iron
/// from 120 s on, for good.
fn changed_at_120_s(rate_hz: f64, h0_add: nalgebra::Vector3<f64>) -> Scenario {
    use headingd_lab::sim::scenario::IronChange;
    Scenario {
        rate_hz,
        iron_change: Some(IronChange {
            start_s: 120.0,
            h0_add,
        }),
        ..Scenario::relearn()
    }
}

#[test]
fn no_sample_is_n_and_wrong_after_any_of_several_lasting_hard_iron_changes() {
    use headingd_lab::accuracy::relearn::run_seed;
    use nalgebra::Vector3;
    // new hard irons of a fifth to two thirds of the field, along
    // different axes, at the module's slowest and a faster rate
    let adds = [
        Vector3::new(180.0, -150.0, 100.0),
        Vector3::new(90.0, -75.0, 50.0),
        Vector3::new(270.0, -225.0, 150.0),
        Vector3::new(-100.0, 200.0, -150.0),
        Vector3::new(0.0, 0.0, 250.0),
    ];
    let mut bad = Vec::new();
    for rate_hz in [10.0, 50.0] {
        for h0_add in adds {
            let sc = changed_at_120_s(rate_hz, h0_add);
            for seed in 1..=3 {
                let r = run_seed(&sc, seed);
                if r.bad_n > 0 || r.after_s.is_none() {
                    bad.push((rate_hz, h0_add, seed, r.bad_n, r.after_s));
                }
            }
        }
    }
    // (rate, added hard iron, seed, "N" samples > 2° off, re-learned after)
    assert!(bad.is_empty(), "{bad:?}");
}

#[test]
fn a_lasting_hard_iron_change_too_small_to_flag_is_learnt_again_within_two_minutes() {
    use headingd_lab::accuracy::relearn::run_seed;
    use nalgebra::Vector3;
    // 3 to 10 % of the field (480): under the disturbance test's margin,
    // yet up to 17° of heading; without the staleness test the fit took
    // 8-10 minutes to outweigh the old field, "N" all along (the change
    // must last a minute before it is learnt afresh: what passes, a
    // bridge or a tunnel, is not)
    let dirs = [
        Vector3::new(180.0, -150.0, 100.0),
        Vector3::new(-100.0, 200.0, -150.0),
        Vector3::new(0.0, 0.0, 250.0),
    ];
    let mut bad = Vec::new();
    let mut seen = Vec::new();
    for rate_hz in [10.0, 50.0] {
        for dir in dirs {
            for frac in [0.03, 0.05, 0.1] {
                let h0_add = dir.normalize() * (480.0 * frac);
                let r = run_seed(&changed_at_120_s(rate_hz, h0_add), 1);
                seen.push((rate_hz, frac, r.after_s, r.bad_n));
                // "N" while the old calibration was in use only until the
                // spread has risen (under a second)
                if r.after_s.is_none_or(|s| s > 120.0) || r.bad_n as f64 > rate_hz {
                    bad.push((rate_hz, h0_add, r.bad_n, r.after_s));
                }
            }
        }
    }
    eprintln!("(rate, share of the field, re-learned after, N > 2°): {seen:?}");
    // (rate, added hard iron, "N" samples > 2° off, re-learned after)
    assert!(bad.is_empty(), "{bad:?}");
}
