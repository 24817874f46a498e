//! Helpers shared by the integration tests.

use headingd::harness::{run_over_pty, RunResult};
use headingd_lab::sim::Scenario;

pub use crate::support::runtime;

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

/// Reads records until one satisfies `pred` (returned) or `timeout` passes
/// without a record (panics, naming `what`). Records before it are passed
/// to `seen`.
pub async fn next_where(
    c: &mut headingd::client::Client,
    what: &str,
    timeout: std::time::Duration,
    mut seen: impl FnMut(&serde_json::Value),
    pred: impl Fn(&serde_json::Value) -> bool,
) -> serde_json::Value {
    let deadline = tokio::time::Instant::now() + timeout;
    loop {
        let left = deadline.saturating_duration_since(tokio::time::Instant::now());
        match c.next(left).await {
            Ok(Some(v)) if pred(&v) => return v,
            Ok(Some(v)) => seen(&v),
            Ok(None) => panic!("connection closed while waiting for {what}"),
            Err(e) => panic!("no {what} within {timeout:?}: {e}"),
        }
    }
}

/// A STATUS record in `state`.
pub fn is_status(v: &serde_json::Value, state: &str) -> bool {
    v["class"] == "STATUS" && v["state"] == state
}

/// Open file descriptors of this process.
pub fn fd_count() -> usize {
    std::fs::read_dir("/proc/self/fd").unwrap().count()
}

/// Threads of this process.
pub fn thread_count() -> usize {
    std::fs::read_dir("/proc/self/task").unwrap().count()
}

/// Resident memory of this process, bytes.
pub fn rss_bytes() -> u64 {
    let s = std::fs::read_to_string("/proc/self/statm").unwrap();
    let pages: u64 = s.split_whitespace().nth(1).unwrap().parse().unwrap();
    pages * 4096
}

/// Writes the cycles into the pty master as the module would.
pub fn write_cycles(link: &mut headingd_lab::sim::link::PtyLink, cycles: &[(f64, Vec<u8>)]) {
    let stop = std::sync::atomic::AtomicBool::new(false);
    for (_, b) in cycles {
        headingd_lab::sim::link::write_all_patiently(link.master(), b, &stop).unwrap();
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
