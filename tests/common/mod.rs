//! Helpers shared by the integration tests.
#![allow(dead_code)]

use headingd::scenario_run::{run_over_pty, RunResult};
use headingd::sim::Scenario;

pub fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .expect("tokio runtime")
}

/// One scenario through pty → daemon → socket → client, default config.
pub fn run(sc: &Scenario, seed: u64, speed: f64) -> RunResult {
    runtime()
        .block_on(run_over_pty(sc, seed, speed, |_| {}, |_, _| {}))
        .expect("scenario run")
}

/// The same with the daemon's configuration adjusted first.
pub fn run_with(
    sc: &Scenario,
    seed: u64,
    speed: f64,
    tweak: impl FnOnce(&mut headingd::config::Config),
) -> RunResult {
    runtime()
        .block_on(run_over_pty(sc, seed, speed, tweak, |_, _| {}))
        .expect("scenario run")
}

/// Asserts one ATT per simulated sample, in order, none lost or unmatched.
pub fn assert_complete(r: &RunResult) {
    assert_eq!(r.unmatched, 0, "ATT records with unknown times");
    assert_eq!(r.att.len(), r.sim.len(), "one ATT per sample");
    for (i, p) in r.att.iter().enumerate() {
        assert_eq!(p.index, i, "ATT out of order or duplicated at {i}");
    }
}

/// Asserts that no sample flagged "N" is off by more than 2° (or has no
/// heading at all), naming the first few that are.
pub fn assert_no_bad_n(r: &RunResult, what: &str) {
    let bad: Vec<_> = r
        .att
        .iter()
        .filter(|p| p.mag_st == "N" && p.error.is_none_or(|e| e.abs() > 2.0))
        .map(|p| (p.t_s, p.error))
        .collect();
    assert!(
        bad.is_empty(),
        "{what}: {} samples flagged N with error > 2 deg, the first: {:?}",
        bad.len(),
        &bad[..bad.len().min(5)]
    );
}
