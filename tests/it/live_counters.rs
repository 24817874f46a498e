//! The decoder's counters of dropped bytes, live: bad bytes written into a
//! real pty between good frames show up, by reason, in the `STATUS` a
//! client gets on connect and in `headingd status` (the binary, over the
//! socket), equal to what the pure core counts over the same bytes (what
//! `replay`'s summary says), while the daemon keeps streaming.

use crate::common::write_cycles;
use crate::support;
use headingd::harness::encode_cycles;
use headingd_core::pipeline::Pipeline;
use headingd_core::time::Timestamp;
use headingd_lab::sim::{generate, Scenario};
use std::time::Duration;

#[test]
fn dropped_bytes_by_reason_are_in_status_and_headingd_status() {
    let _quiet = support::counted_process();
    let sc = Scenario::tumble();
    let sim = generate(&sc, 1);
    let n = 300;
    let mut cycles = encode_cycles(&sc, &sim[..n], &Default::default());
    // the middle hundred cycles: a frame with a broken checksum each, and
    // a run of bytes no frame starts with
    let (mut corrupted, mut junk) = (0, 0);
    for (i, (_, b)) in cycles.iter_mut().enumerate().take(200).skip(100) {
        if i % 2 == 0 {
            b[10] ^= 0x5a;
            corrupted += 1;
        } else {
            b.splice(0..0, [0x01, 0x02, 0x03, 0x04, 0x05]);
            junk += 5;
        }
    }
    let bytes: Vec<u8> = cycles.iter().flat_map(|(_, b)| b.clone()).collect();
    // what the core counts over the bytes up to the end of the bad stretch
    let upto: usize = cycles[..200].iter().map(|(_, b)| b.len()).sum();
    let core_of = |b: &[u8]| {
        let mut core = Pipeline::new(
            headingd::harness::scenario_config(&sc, "d".as_ref(), "/tmp".as_ref()).core,
        );
        let mut out = Vec::new();
        core.push(b, Timestamp(0), &mut out);
        let atts = out
            .iter()
            .filter(|r| matches!(r, headingd_core::report::Record::Att(_)))
            .count();
        (core.counters().decode, atts)
    };
    let (want, _) = core_of(&bytes[..upto]);
    // ATT records the whole stream gives (the last cycle may wait for the next)
    let (_, atts) = core_of(&bytes);
    assert!(want.bad_checksum > 0 && want.bad_header >= junk, "{want:?}");
    support::runtime().block_on(async {
        let mut live = support::start(&sc, "live-counters", |_| {});
        let mut c = support::client(&live.cfg).await;
        write_cycles(&mut live.link, &cycles);
        // every ATT but the last: every bad byte was read
        let mut seen = 0;
        while seen + 1 < atts {
            let v = c
                .next(Duration::from_secs(20))
                .await
                .expect("records in time")
                .expect("the connection open");
            if v["class"] == "ATT" {
                seen += 1;
            }
        }
        // a client connecting now gets the counters of the last read
        let mut fresh = headingd::client::Client::connect(&live.cfg.socket)
            .await
            .unwrap();
        let status = loop {
            let v = fresh.next(Duration::from_secs(5)).await.unwrap().unwrap();
            if v["class"] == "STATUS" {
                break v;
            }
        };
        assert_eq!(status["state"], "streaming", "{status}");
        let d = &status["dropped"];
        for (k, v) in [
            ("bad_header", want.bad_header),
            ("unknown_type", want.unknown_type),
            ("bad_checksum", want.bad_checksum),
            ("bad_length", want.bad_length),
            ("malformed", want.malformed),
        ] {
            assert_eq!(d[k].as_u64(), Some(v), "{k} in {status}");
        }
        assert_eq!(status["dropped_bytes"].as_u64(), Some(want.dropped_bytes()));
        assert!(status["frames"].as_u64().unwrap() > want.frames, "{status}");
        assert!(
            status["bytes_read"].as_u64().unwrap() > upto as u64,
            "{status}"
        );
        // and `headingd status`, as a person runs it
        let out = tokio::task::spawn_blocking({
            let sock = live.cfg.socket.clone();
            move || {
                support::command(env!("CARGO_BIN_EXE_headingd"))
                    .arg("status")
                    .arg("--socket")
                    .arg(sock)
                    .args(["--wait", "2"])
                    .output()
                    .unwrap()
            }
        })
        .await
        .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{text}");
        let line = text
            .lines()
            .find(|l| l.starts_with("dropped"))
            .unwrap_or_else(|| panic!("no dropped line in\n{text}"));
        assert!(
            line.contains(&format!("{} of ", want.dropped_bytes()))
                && line.contains(&format!("{} bad checksum", want.bad_checksum))
                && line.contains(&format!("{} bad header", want.bad_header)),
            "{line}"
        );
        println!("headingd status: {line} ({corrupted} frames corrupted, {junk} junk bytes)");
        live.daemon.shutdown().await;
    });
}
