//! Twenty unplug/replug cycles in a row, as a USB-serial adapter knocked
//! loose: the pty master is closed (the reader gets EIO/EOF exactly as on a
//! USB unplug) and a new pty pair appears behind the same symlink. The same
//! client connection sees every sample of every plug-in, descriptors and
//! threads come back to baseline each time. Alone in its binary so that no
//! other test's descriptors are counted.

use crate::common;

use crate::common::{fd_count, is_status, next_where, thread_count, write_cycles};
use headingd::client::Client;
use headingd::daemon::DaemonHandle;
use headingd::harness::{encode_cycles, scenario_config, TempDir};
use headingd_lab::sim::link::PtyLink;
use headingd_lab::sim::{generate, Scenario};
use std::time::Duration;

const T: Duration = Duration::from_secs(10);
const CYCLES: usize = 20;
const PER_PLUG: usize = 10;

#[test]
fn twenty_unplugs_keep_the_client_and_the_calibration_and_leak_nothing() {
    let _quiet = crate::support::counted_process();
    common::runtime().block_on(async {
        let sc = Scenario::tumble();
        let dir = TempDir::new("unplug").unwrap();
        let path = dir.0.join("imu0");
        let cfg = scenario_config(&sc, &path, &dir.0);
        let sim = generate(&sc, 1);
        let cycles = encode_cycles(&sc, &sim, &cfg.core.scales);
        let daemon = DaemonHandle::start(cfg.clone()).unwrap();
        let mut c = Client::connect(&cfg.socket).await.unwrap();
        // VERSION means the daemon has taken the client in: records from
        // now on reach it
        assert_eq!(c.next(T).await.unwrap().unwrap()["class"], "VERSION");
        let mut baseline = None;
        let mut last_learned = 0;
        let mut slowest = Duration::ZERO;
        for plug in 0..CYCLES {
            let plugged = std::time::Instant::now();
            let mut link = PtyLink::open(Some(&path)).unwrap();
            let part = &cycles[plug * PER_PLUG..(plug + 1) * PER_PLUG];
            write_cycles(&mut link, part);
            let mut times = Vec::new();
            let mut learned = 0;
            while times.len() < PER_PLUG {
                let v = next_where(
                    &mut c,
                    "ATT",
                    T,
                    |_| {},
                    |v| v["class"] == "ATT" || v["class"] == "CAL",
                )
                .await;
                if times.is_empty() && v["class"] == "ATT" {
                    slowest = slowest.max(plugged.elapsed());
                }
                if v["class"] == "CAL" {
                    learned = v["learned"].as_u64().unwrap();
                } else {
                    times.push(v["time"].as_str().unwrap().to_string());
                }
            }
            let want: Vec<String> = sim[plug * PER_PLUG..(plug + 1) * PER_PLUG]
                .iter()
                .map(|s| s.time.to_string())
                .collect();
            assert_eq!(times, want, "plug-in {plug}: samples lost or reordered");
            // the calibration went on learning across the unplug
            if learned > 0 {
                assert!(
                    learned > last_learned,
                    "plug-in {plug}: calibration restarted"
                );
                last_learned = learned;
            }
            let now = (fd_count(), thread_count());
            match baseline {
                None => baseline = Some(now),
                Some(b) => assert_eq!(now, b, "plug-in {plug}: (fds, threads) vs the first"),
            }
            drop(link); // unplug
            let v = next_where(
                &mut c,
                "STATUS after unplug",
                T,
                |_| {},
                |v| is_status(v, "opening") || is_status(v, "absent"),
            )
            .await;
            assert!(v["error"].is_string(), "{v}");
            assert_eq!(v["opens"], plug as u64 + 1);
        }
        assert!(
            last_learned >= (CYCLES * PER_PLUG - 20) as u64,
            "{last_learned}"
        );
        // for the record, not asserted (tests do not time things)
        eprintln!("slowest plug-in to first ATT: {slowest:?}");
        daemon.shutdown().await;
    });
}
