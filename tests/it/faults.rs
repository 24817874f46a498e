//! Device faults over a real pty: a device missing at start, a silent one,
//! a busy one. The daemon keeps serving, says what is going on in STATUS
//! records, and picks the device up when it works again.

use crate::common;

use crate::common::{is_status, next_where, write_cycles};
use headingd::client::Client;
use headingd::daemon::DaemonHandle;
use headingd::harness::{encode_cycles, scenario_config, TempDir};
use headingd_lab::sim::link::PtyLink;
use headingd_lab::sim::{generate, Scenario};
use serde_json::Value;
use std::time::Duration;

const T: Duration = Duration::from_secs(10);

/// Connects; checks VERSION then STATUS come first; returns that STATUS.
async fn greeted(path: &std::path::Path) -> (Client, Value) {
    let mut c = Client::connect(path).await.unwrap();
    let v = c.next(T).await.unwrap().unwrap();
    assert_eq!(v["class"], "VERSION");
    let v = c.next(T).await.unwrap().unwrap();
    assert_eq!(v["class"], "STATUS", "STATUS right after VERSION: {v}");
    (c, v)
}

/// The greeting's STATUS if it matches, else the next record that does.
async fn status_where(
    c: &mut Client,
    greeting: Value,
    what: &str,
    pred: impl Fn(&Value) -> bool,
) -> Value {
    if pred(&greeting) {
        return greeting;
    }
    next_where(c, what, T, |_| {}, pred).await
}

#[test]
fn a_device_missing_at_start_is_reported_absent_and_picked_up_when_it_appears() {
    common::runtime().block_on(async {
        let sc = Scenario::tumble();
        let dir = TempDir::new("faults-missing").unwrap();
        let path = dir.0.join("imu0");
        let cfg = scenario_config(&sc, &path, &dir.0);
        let daemon = DaemonHandle::start(cfg.clone()).unwrap();
        let (mut c, g) = greeted(&cfg.socket).await;
        let v = status_where(&mut c, g, "STATUS absent", |v| is_status(v, "absent")).await;
        assert!(v["error"].as_str().unwrap().contains("No such file"), "{v}");
        assert_eq!(v["opens"], 0);
        // a client connecting now is told at once
        let mut late = Client::connect(&cfg.socket).await.unwrap();
        late.next(T).await.unwrap().unwrap();
        assert!(is_status(&late.next(T).await.unwrap().unwrap(), "absent"));

        let mut link = PtyLink::open(Some(&path)).unwrap();
        let sim = generate(&sc, 1);
        let cycles = encode_cycles(&sc, &sim[..20], &cfg.core.scales);
        write_cycles(&mut link, &cycles);
        let mut states = Vec::new();
        let v = next_where(
            &mut c,
            "first ATT",
            T,
            |v| states.push(v["state"].as_str().unwrap_or("").to_string()),
            |v| v["class"] == "ATT",
        )
        .await;
        assert_eq!(
            v["time"],
            sim[0].time.to_string(),
            "the first sample is not lost"
        );
        assert_eq!(states, ["syncing", "streaming"], "states on the way");
        daemon.shutdown().await;
    });
}

#[test]
fn a_silent_device_goes_stale_and_no_cut_cycle_is_sent_as_new() {
    common::runtime().block_on(async {
        let sc = Scenario::tumble();
        let dir = TempDir::new("faults-stale").unwrap();
        let mut link = PtyLink::open(Some(&dir.0.join("imu0"))).unwrap();
        let cfg = scenario_config(&sc, link.path(), &dir.0);
        let daemon = DaemonHandle::start(cfg.clone()).unwrap();
        let (mut c, _) = greeted(&cfg.socket).await;
        let sim = generate(&sc, 1);
        let cycles = encode_cycles(&sc, &sim[..40], &cfg.core.scales);
        write_cycles(&mut link, &cycles[..10]);
        let v = next_where(
            &mut c,
            "ATT 9",
            T,
            |_| {},
            |v| v["class"] == "ATT" && v["time"] == sim[9].time.to_string(),
        )
        .await;
        assert_eq!(v["class"], "ATT");
        // half a cycle, then silence: the module browned out mid-burst
        let cut = &cycles[10].1;
        write_cycles(&mut link, &[(0.0, cut[..cut.len() / 2].to_vec())]);
        let mut att_before_stale = 0;
        let v = next_where(
            &mut c,
            "STATUS stale",
            T,
            |v| att_before_stale += usize::from(v["class"] == "ATT"),
            |v| is_status(v, "stale"),
        )
        .await;
        assert!(v["error"].as_str().unwrap().contains("no sample"), "{v}");
        assert_eq!(att_before_stale, 0, "an ATT from a cut cycle");
        // the module comes back
        write_cycles(&mut link, &cycles[11..40]);
        let mut seen = Vec::new();
        next_where(
            &mut c,
            "STATUS streaming",
            T,
            |v| seen.push(v.clone()),
            |v| is_status(v, "streaming"),
        )
        .await;
        assert!(seen.is_empty(), "records while stale: {seen:?}");
        let mut times = Vec::new();
        while times.len() < 29 {
            let v = c.next(T).await.unwrap().unwrap();
            if v["class"] == "ATT" {
                times.push(v["time"].as_str().unwrap().to_string());
            }
        }
        let want: Vec<String> = sim[11..40].iter().map(|s| s.time.to_string()).collect();
        assert_eq!(times, want, "exactly the samples after the gap");
        daemon.shutdown().await;
    });
}

#[test]
fn a_busy_port_is_reported_and_retried() {
    common::runtime().block_on(async {
        let sc = Scenario::tumble();
        let dir = TempDir::new("faults-busy").unwrap();
        let mut link = PtyLink::open(Some(&dir.0.join("imu0"))).unwrap();
        let cfg = scenario_config(&sc, link.path(), &dir.0);
        // another program holds the port exclusively (TIOCEXCL + lock)
        let thief = serialport::new(link.path().to_string_lossy(), 115_200)
            .open_native()
            .unwrap();
        let daemon = DaemonHandle::start(cfg.clone()).unwrap();
        let (mut c, g) = greeted(&cfg.socket).await;
        let v = status_where(&mut c, g, "busy STATUS", |v| {
            v["class"] == "STATUS" && v["error"].as_str().is_some_and(|e| e.contains("busy"))
        })
        .await;
        assert_eq!(v["state"], "opening", "{v}");
        drop(thief);
        let sim = generate(&sc, 1);
        write_cycles(&mut link, &encode_cycles(&sc, &sim[..5], &cfg.core.scales));
        let v = next_where(&mut c, "ATT", T, |_| {}, |v| v["class"] == "ATT").await;
        assert_eq!(v["time"], sim[0].time.to_string());
        daemon.shutdown().await;
    });
}

/// The first minute with a real module at the wrong baud rate: bytes arrive,
/// none decode. STATUS (and `headingd status`) say how many bytes, that no
/// frame decoded, the likely cause and the fix, not merely "stale".
#[test]
fn bytes_that_never_decode_are_named_with_the_likely_cause_and_the_fix() {
    common::runtime().block_on(async {
        let sc = Scenario::tumble();
        let dir = TempDir::new("faults-nodecode").unwrap();
        let mut link = PtyLink::open(Some(&dir.0.join("imu0"))).unwrap();
        let cfg = scenario_config(&sc, link.path(), &dir.0);
        let daemon = DaemonHandle::start(cfg.clone()).unwrap();
        let (mut c, hello) = greeted(&cfg.socket).await;
        status_where(&mut c, hello, "STATUS syncing", |v| is_status(v, "syncing")).await;
        // what a 9600-baud module looks like read at 115200: no 0x55 sync
        let garbage: Vec<u8> = (0..500u32)
            .map(|i| [0x12, 0x34, 0xA0, 0xFF][i as usize % 4])
            .collect();
        write_cycles(&mut link, &[(0.0, garbage)]);
        let v = next_where(&mut c, "STATUS stale", T, |_| {}, |v| is_status(v, "stale")).await;
        let e = v["error"].as_str().unwrap_or("");
        assert!(e.starts_with("500 bytes read, no frame decoded"), "{v}");
        assert!(e.contains("500 bad header"), "{e}");
        assert!(
            e.contains("device.baud = \"auto\"") && e.contains("device.protocol = \"auto\""),
            "{e}"
        );
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_headingd"))
            .args(["status", "--wait", "1", "--socket"])
            .arg(&cfg.socket)
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(text.contains("500 bytes read, no frame decoded"), "{text}");
        daemon.shutdown().await;
    });
}
