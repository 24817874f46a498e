//! The fan-out writes each serial read's lines (or each `output.batch_ms`
//! window's) to a client in one buffer: every client still gets every
//! record, whole and in order, and a client that never reads holds up
//! nobody.

use headingd::client::Client;
use headingd::daemon::stats::Stats;
use headingd::daemon::DaemonHandle;
use headingd::harness::{encode_cycles, scenario_config, TempDir, Writer};
use headingd_lab::sim::link::PtyLink;
use headingd_lab::sim::{generate, Scenario};
use std::time::Duration;

/// Every line up to `n` ATT records: (ATT times, CAL count).
async fn read_all(c: &mut Client, n: usize) -> (Vec<String>, usize) {
    let (mut att, mut cal) = (Vec::new(), 0);
    while att.len() < n {
        let v = c
            .next(Duration::from_secs(20))
            .await
            .expect("a whole JSON line")
            .expect("connection open");
        match v["class"].as_str() {
            Some("ATT") => att.push(v["time"].as_str().unwrap().to_string()),
            Some("CAL") => cal += 1,
            _ => {}
        }
    }
    (att, cal)
}

/// `clients` readers and one client that never reads, on a stream fed at
/// `speed` with `batch_ms`; every reader must get every ATT in order, and
/// they must all finish while the stalled one is still connected.
fn every_reader_gets_everything(batch_ms: f64, speed: f64, clients: usize) {
    crate::common::runtime().block_on(async {
        let mut sc = Scenario::tumble();
        // Fed as fast as the daemon takes it, a reader descheduled on a
        // busy machine falls behind by as many records as the daemon makes
        // meanwhile: it gets room for a few thousand (and the stream is
        // long enough that the client that never reads still overflows).
        let (queue, buffer) = if speed == 0.0 {
            sc.duration_s = 1000.0;
            (8192, 1 << 20)
        } else {
            (64, 65536)
        };
        let dir = TempDir::new("fanout").unwrap();
        let mut link = PtyLink::open(Some(&dir.0.join("imu0"))).unwrap();
        let mut cfg = scenario_config(&sc, link.path(), &dir.0);
        cfg.service.batch = Duration::from_secs_f64(batch_ms / 1000.0);
        // the stalled client falls behind soon, and is not dropped before
        // the readers are through
        cfg.client_queue = queue;
        cfg.service.client_buffer_bytes = buffer;
        cfg.client_timeout = Duration::from_secs(3600);
        let daemon = DaemonHandle::start(cfg.clone()).unwrap();
        let stalled = tokio::net::UnixStream::connect(&cfg.socket).await.unwrap();
        let mut readers = Vec::new();
        for _ in 0..clients {
            let mut c = Client::connect(&cfg.socket).await.unwrap();
            let v = c.next(Duration::from_secs(5)).await.unwrap().unwrap();
            assert_eq!(v["class"], "VERSION");
            readers.push(c);
        }
        let sim = generate(&sc, 1);
        let writer =
            Writer::start(&mut link, encode_cycles(&sc, &sim, &cfg.core.scales), speed).unwrap();
        let tasks: Vec<_> = readers
            .into_iter()
            .map(|mut c| {
                let n = sim.len();
                tokio::spawn(async move {
                    let got = read_all(&mut c, n).await;
                    // kept open: still connected when counted below
                    (got, c)
                })
            })
            .collect();
        let want: Vec<String> = sim.iter().map(|s| s.time.to_string()).collect();
        let (mut cals, mut open) = (Vec::new(), Vec::new());
        for t in tasks {
            let ((att, cal), c) = t.await.unwrap();
            open.push(c);
            assert_eq!(att, want, "a reader lost or reordered records");
            cals.push(cal);
        }
        assert!(cals[0] > 0, "no CAL records");
        assert!(
            cals.iter().all(|&c| c == cals[0]),
            "readers got different CAL counts: {cals:?}"
        );
        writer.finish().unwrap();
        // the readers were through while the one that never reads was still
        // connected and had skipped records: it held up nobody
        assert_eq!(*daemon.stats.clients.borrow(), clients as u64 + 1);
        assert_eq!(Stats::get(&daemon.stats.clients_dropped), 0);
        assert!(Stats::get(&daemon.stats.records_skipped) > 0);
        drop(stalled);
        drop(open);
        daemon.shutdown().await;
    });
}

#[test]
fn every_read_in_one_write_keeps_every_record_in_order_for_every_client() {
    every_reader_gets_everything(0.0, 20.0, 6);
}

#[test]
fn batched_lines_keep_every_record_in_order_for_every_client() {
    every_reader_gets_everything(25.0, 20.0, 6);
}

#[test]
fn batches_of_a_stream_fed_as_fast_as_it_goes_stay_whole_and_ordered() {
    // speed 0: the pty is written as fast as the daemon takes it, so reads
    // and batches carry many cycles each
    every_reader_gets_everything(5.0, 0.0, 3);
}

#[test]
fn batch_ms_is_read_from_the_file_and_out_of_range_is_refused() {
    let dir = TempDir::new("fanout-cfg").unwrap();
    let path = dir.0.join("h.toml");
    std::fs::write(&path, "[output]\nbatch_ms = 20\n").unwrap();
    let cfg = headingd::config::load(Some(&path), &Default::default()).unwrap();
    assert_eq!(cfg.service.batch, Duration::from_millis(20));
    std::fs::write(&path, "[output]\nbatch_ms = 5000\n").unwrap();
    let e = headingd::config::load(Some(&path), &Default::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("output.batch_ms"), "{e}");
}
