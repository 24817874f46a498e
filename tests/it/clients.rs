//! Many clients at once; one that never reads must not delay the sensor path
//! or cost the other clients a single record.

use crate::common;

use headingd::client::Client;
use headingd::daemon::stats::Stats;
use headingd::daemon::DaemonHandle;
use headingd::harness::{encode_cycles, scenario_config, TempDir, Writer};
use headingd_lab::sim::link::PtyLink;
use headingd_lab::sim::{generate, Scenario};
use serde_json::Value;
use std::time::Duration;

async fn collect_att(c: &mut Client, n: usize) -> Vec<String> {
    let mut times = Vec::new();
    while times.len() < n {
        let v = c
            .next(Duration::from_secs(10))
            .await
            .expect("a record")
            .expect("connection open");
        if v["class"] == "ATT" {
            times.push(v["time"].as_str().unwrap().to_string());
        }
    }
    times
}

#[test]
fn a_client_that_never_reads_costs_the_others_nothing() {
    common::runtime().block_on(async {
        let sc = Scenario::tumble();
        let dir = TempDir::new("clients").unwrap();
        let mut link = PtyLink::open(Some(&dir.0.join("imu0"))).unwrap();
        let mut cfg = scenario_config(&sc, link.path(), &dir.0);
        cfg.client_queue = 64; // small, so the stalled client falls behind soon
        cfg.service.client_buffer_bytes = 65536; // the default bound
        cfg.client_timeout = Duration::from_secs(1); // and is dropped soon after
        let daemon = DaemonHandle::start(cfg.clone()).unwrap();

        // The stalled client: connects, never reads a byte.
        let stalled = tokio::net::UnixStream::connect(&cfg.socket).await.unwrap();
        let mut readers = Vec::new();
        for _ in 0..3 {
            let mut c = Client::connect(&cfg.socket).await.unwrap();
            let v: Value = c.next(Duration::from_secs(5)).await.unwrap().unwrap();
            assert_eq!(v["class"], "VERSION");
            readers.push(c);
        }
        let sim = generate(&sc, 1);
        let writer =
            Writer::start(&mut link, encode_cycles(&sc, &sim, &cfg.core.scales), 20.0).unwrap();
        let mut tasks = Vec::new();
        for mut c in readers {
            let n = sim.len();
            tasks.push(tokio::spawn(async move { collect_att(&mut c, n).await }));
        }
        let want: Vec<String> = sim.iter().map(|s| s.time.to_string()).collect();
        for t in tasks {
            assert_eq!(
                t.await.unwrap(),
                want,
                "a reading client lost or reordered records"
            );
        }
        writer.finish().unwrap();
        // The stalled client was dropped once its socket stayed full: reading
        // it now gives what the kernel had buffered, then end of file, with
        // records missing.
        let mut got = String::new();
        let read = tokio::time::timeout(Duration::from_secs(30), async {
            use tokio::io::AsyncReadExt;
            let mut s = stalled;
            s.read_to_string(&mut got).await
        })
        .await;
        assert!(
            matches!(read, Ok(Ok(_))),
            "stalled client was never dropped: {read:?}"
        );
        // what the kernel held for it is bounded by output.client_buffer_bytes
        // (Linux doubles SO_SNDBUF and counts its own overhead)
        assert!(
            got.len() <= 2 * cfg.service.client_buffer_bytes,
            "a stalled client held {} bytes",
            got.len()
        );
        let att = got.lines().filter(|l| l.contains("\"ATT\"")).count();
        assert!(att < sim.len(), "the stalled client got everything ({att})");
        assert_eq!(Stats::get(&daemon.stats.clients_dropped), 1);
        assert_eq!(Stats::get(&daemon.stats.clients_total), 4);
        daemon.shutdown().await;
        assert!(!cfg.socket.exists(), "socket file left behind");
    });
}
