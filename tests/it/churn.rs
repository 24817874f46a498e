//! 10,000 clients connect, read their greeting and go, while the sensor
//! streams: descriptors and memory come back to baseline. Run alone in a
//! process of its own so that no other test's descriptors are counted.

use crate::common;

use crate::common::{fd_count, rss_bytes, thread_count};
use headingd::client::Client;
use headingd::daemon::stats::Stats;
use headingd::daemon::DaemonHandle;
use headingd::harness::{encode_cycles, scenario_config, TempDir, Writer};
use headingd_lab::sim::link::PtyLink;
use headingd_lab::sim::{generate, Scenario};
use std::time::Duration;

const T: Duration = Duration::from_secs(10);
const CLIENTS: usize = 10_000;

#[test]
fn ten_thousand_connects_leave_no_descriptor_and_no_memory_behind() {
    if !crate::support::alone_in_a_process(
        "churn::ten_thousand_connects_leave_no_descriptor_and_no_memory_behind",
    ) {
        return;
    }
    common::runtime().block_on(async {
        let sc = Scenario::tumble();
        let dir = TempDir::new("churn").unwrap();
        let mut link = PtyLink::open(Some(&dir.0.join("imu0"))).unwrap();
        let cfg = scenario_config(&sc, link.path(), &dir.0);
        let daemon = DaemonHandle::start(cfg.clone()).unwrap();
        let sim = generate(&sc, 1);
        // the sensor streams throughout, so clients come and go mid-record
        let writer =
            Writer::start(&mut link, encode_cycles(&sc, &sim, &cfg.core.scales), 50.0).unwrap();
        let mut clients = daemon.stats.clients.subscribe();
        let connect_one = || async {
            let mut c = Client::connect(&cfg.socket).await.unwrap();
            assert_eq!(c.next(T).await.unwrap().unwrap()["class"], "VERSION");
        };
        // warm up (allocator pools, runtime), then take the baseline
        for _ in 0..200 {
            connect_one().await;
        }
        tokio::time::timeout(T, clients.wait_for(|n| *n == 0))
            .await
            .unwrap()
            .unwrap();
        let (fds0, threads0, rss0) = (fd_count(), thread_count(), rss_bytes());
        for _ in 0..CLIENTS {
            connect_one().await;
        }
        tokio::time::timeout(T, clients.wait_for(|n| *n == 0))
            .await
            .unwrap()
            .unwrap();
        let (fds1, threads1, rss1) = (fd_count(), thread_count(), rss_bytes());
        writer.finish().unwrap();
        // none left behind (one open at the baseline, such as a state file
        // being saved, may have closed since)
        assert!(
            fds1 <= fds0,
            "descriptors {fds0} -> {fds1} after {CLIENTS} clients"
        );
        assert!(threads1 <= threads0, "threads {threads0} -> {threads1}");
        // a leak of even 100 bytes per client would show as 1 MB
        let grew = rss1.saturating_sub(rss0);
        assert!(
            grew < 1 << 20,
            "RSS grew by {grew} bytes over {CLIENTS} clients"
        );
        assert_eq!(
            Stats::get(&daemon.stats.clients_total),
            (CLIENTS + 200) as u64
        );
        daemon.shutdown().await;
    });
}
