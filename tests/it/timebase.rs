//! The time step when the module sends no time: WitMotion without its
//! time packet, over a real pty at real speed. Cycles lost on the line, and
//! a module sending at another rate than `rate_hz`, must not turn into
//! heading error: the host clock at each read shows both.

use crate::support::{client, start};
use headingd::harness::Writer;
use headingd_core::geometry::angle_diff_deg;
use headingd_lab::sim::{emit, generate, Scenario, SimSample};
use serde_json::Value;
use std::time::Duration;

/// What a run gave: heading error RMS and max over the last 40 s, the `N`
/// samples more than 3° off, the last STATUS seen.
struct Figures {
    rms: f64,
    max: f64,
    bad_n: Vec<(f64, Option<f64>)>,
    lost_in_status: Option<u64>,
    samples: usize,
}

/// Writes `sc` without time packets at real speed, dropping the cycles
/// `lose` picks; the daemon is configured with `rate_hz`. One ATT comes
/// per cycle written, in order, so the k-th ATT is the k-th kept cycle.
fn run(sc: &Scenario, rate_hz: f64, lose: impl Fn(usize) -> bool, tag: &str) -> Figures {
    let sim = generate(sc, 3);
    let kept: Vec<&SimSample> = sim
        .iter()
        .enumerate()
        .filter(|(i, _)| !lose(*i))
        .map(|(_, s)| s)
        .collect();
    let cycles: Vec<(f64, Vec<u8>)> = emit::encode_cycles_as(
        headingd_core::protocol::Protocol::Witmotion,
        sc,
        &sim,
        &Default::default(),
    )
    .into_iter()
    .enumerate()
    .filter(|(i, _)| !lose(*i))
    .map(|(_, c)| c)
    .collect();
    crate::support::runtime().block_on(async {
        let mut live = start(sc, tag, |c| {
            c.rate_hz = rate_hz;
            c.core.rate_hz = rate_hz;
            c.service.stale_after = headingd::config::stale_after(rate_hz, 0.25);
        });
        let mut c = client(&live.cfg).await;
        let writer = Writer::start(&mut live.link, cycles, 1.0).unwrap();
        let mut att: Vec<Value> = Vec::with_capacity(kept.len());
        let mut lost_in_status = None;
        while att.len() < kept.len() {
            let v = c
                .next(Duration::from_secs(20))
                .await
                .expect("a record in time")
                .expect("the connection open");
            match v["class"].as_str() {
                Some("ATT") => att.push(v),
                Some("STATUS") => {
                    if let Some(n) = v["lost_cycles"].as_u64() {
                        lost_in_status = Some(n);
                    }
                }
                _ => {}
            }
        }
        writer.finish().unwrap();
        live.daemon.shutdown().await;
        let mut sq = 0.0;
        let mut n = 0usize;
        let mut max: f64 = 0.0;
        let mut bad_n = Vec::new();
        let from = sc.duration_s - 40.0;
        for (a, s) in att.iter().zip(&kept) {
            let e = a["mheading"]
                .as_f64()
                .map(|h| angle_diff_deg(h, s.mheading_deg));
            if a["mag_st"] == "N" && e.is_none_or(|e| e.abs() > 3.0) {
                bad_n.push((s.t_s, e));
            }
            if s.t_s >= from {
                let e = e.unwrap_or(180.0);
                sq += e * e;
                n += 1;
                max = max.max(e.abs());
            }
        }
        Figures {
            rms: (sq / n.max(1) as f64).sqrt(),
            max,
            bad_n,
            lost_in_status,
            samples: att.len(),
        }
    })
}

fn report(what: &str, f: &Figures) {
    println!(
        "{what}: {} ATT, last 40 s RMS {:.2}° max {:.2}°, {} N samples > 3° off, STATUS lost_cycles {:?}",
        f.samples,
        f.rms,
        f.max,
        f.bad_n.len(),
        f.lost_in_status
    );
}

fn assert_figures(what: &str, f: &Figures) {
    report(what, f);
    assert!(
        f.rms <= 0.6 && f.max <= 2.0,
        "{what}: RMS {:.2}° max {:.2}° over the last 40 s",
        f.rms,
        f.max
    );
    assert!(
        f.bad_n.is_empty(),
        "{what}: {} N samples > 3° off, the first {:?}",
        f.bad_n.len(),
        &f.bad_n[..f.bad_n.len().min(5)]
    );
}

/// A fixed pseudo-random 5 % of the cycles (never the first ten).
fn five_percent(i: usize) -> bool {
    let mut x = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0x5555;
    x ^= x >> 29;
    x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x ^= x >> 32;
    i >= 10 && x % 100 < 5
}

#[test]
#[ignore = "real time: 200 s of tumble over a pty; run with --ignored"]
fn lost_cycles_without_time_packets_cost_no_heading_and_are_counted() {
    let mut sc = Scenario::tumble();
    sc.send_time = false;
    let lost = (0..sc.samples()).filter(|&i| five_percent(i)).count();
    let f = run(&sc, sc.rate_hz, five_percent, "tb-lost");
    assert_figures("5 % of cycles lost", &f);
    let counted = f.lost_in_status.expect("lost_cycles in STATUS");
    assert!(
        counted.abs_diff(lost as u64) <= (lost as u64) / 10,
        "STATUS counts {counted} lost cycles, {lost} were"
    );
}

#[test]
#[ignore = "real time: 200 s of tumble over a pty; run with --ignored"]
fn a_module_at_50_hz_with_rate_hz_10_is_measured_and_integrated_at_50() {
    let mut sc = Scenario::tumble();
    sc.send_time = false;
    sc.rate_hz = 50.0;
    let f = run(&sc, 10.0, |_| false, "tb-rate");
    assert_figures("50 Hz sent, rate_hz = 10", &f);
}
