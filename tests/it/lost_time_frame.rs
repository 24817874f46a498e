//! A WitMotion stream with the module's time packet whose packet is lost
//! in some cycles (line noise): those cycles keep the module's time base
//! (one period after the last stamped cycle) instead of switching `time` to
//! the host clock, so the timestamps on the wire stay monotonic and evenly
//! spaced.

use crate::support;
use headingd_core::protocol::Protocol;
use headingd_core::time::Timestamp;
use headingd_lab::sim::{emit, generate, Scenario};

#[test]
fn a_lost_time_frame_keeps_time_on_the_modules_base() {
    let mut sc = Scenario::tumble();
    sc.duration_s = 20.0;
    assert!(sc.send_time, "the scenario sends the module's time");
    let sim = generate(&sc, 2);
    // the time packet of every seventh cycle, and of a run of three, lost
    let lost = |k: usize| k % 7 == 3 || (100..103).contains(&k);
    let cycles: Vec<(f64, Vec<u8>)> = sim
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let mut b = Vec::new();
            emit::encode(
                Protocol::Witmotion,
                s,
                !lost(k),
                &Default::default(),
                &mut b,
            );
            (s.t_s, b)
        })
        .collect();
    support::runtime().block_on(async {
        let mut live = support::start(&sc, "lost-time", |_| {});
        let mut c = support::client(&live.cfg).await;
        let w = headingd::harness::Writer::start(&mut live.link, cycles, 0.0).unwrap();
        // the last cycle waits for the next one to end it
        let (att, _) = support::collect(&mut c, sim.len() - 1).await;
        w.finish().unwrap();
        let times: Vec<Timestamp> = att
            .iter()
            .map(|v| {
                let t = v["time"].as_str().expect("time");
                Timestamp::parse_iso(t).unwrap_or_else(|| panic!("time {t:?}"))
            })
            .collect();
        let period = 1.0 / sc.rate_hz;
        for (k, w) in times.windows(2).enumerate() {
            let dt = w[1].secs_since(w[0]);
            assert!(
                (dt - period).abs() <= 0.002,
                "time step {dt:.6} s into sample {} (time packet lost: {}): {} -> {}",
                k + 1,
                lost(k + 1),
                w[0],
                w[1]
            );
        }
        // and the bridged ones are the module's times themselves
        for (k, t) in times.iter().enumerate() {
            assert!(
                t.secs_since(sim[k].time).abs() <= 0.002,
                "sample {k}: {t} vs the module's {}",
                sim[k].time
            );
        }
        live.daemon.shutdown().await;
    });
}
