//! `[device] mounting`: a module mounted at an angle gives the same heading,
//! pitch and roll as one mounted straight, once the mounting is configured.
//! The simulator rotates its samples into the sensor's axes; the bytes go
//! through the real decoder and core (and, for one mounting, through a pty
//! and the daemon).

use crate::support;

use headingd::harness::scenario_config;
use headingd_core::mounting::{Mounting, NAMED};
use headingd_core::pipeline::Pipeline;
use headingd_core::protocol::witmotion::Scales;
use headingd_core::protocol::Protocol;
use headingd_core::report::Record;
use headingd_core::time::Timestamp;
use headingd_lab::eval::{angle_diff_deg, stats_after, ErrorStats};
use headingd_lab::sim::{emit, generate, mounted, Scenario, SimSample};
use std::path::Path;

fn rotated(sim: &[SimSample], m: &Mounting) -> Vec<SimSample> {
    let sensor_from_body = m.matrix().transpose();
    sim.iter()
        .map(|s| mounted::rotate(s, &sensor_from_body))
        .collect()
}

/// Heading error over the last 40 s and the worst pitch and roll error.
fn errors(sc: &Scenario, sim: &[SimSample], sent: &[SimSample], m: Mounting) -> (ErrorStats, f64) {
    let mut cfg = scenario_config(sc, Path::new("sim"), Path::new("/nonexistent"));
    cfg.core.mounting = m;
    // accelerometer-only levelling: a wrong mounting shows at every sample
    cfg.core.attitude.mode = headingd_core::attitude::Mode::Tilt;
    let mut p = Pipeline::new(cfg.core);
    let mut out = Vec::new();
    for c in emit::encode_cycles_as(Protocol::Witmotion, sc, sent, &Scales::default()) {
        p.push(&c.1, Timestamp(0), &mut out);
    }
    p.finish(&mut out);
    let att: Vec<_> = out
        .iter()
        .filter_map(|r| match r {
            Record::Att(a) => Some(a),
            _ => None,
        })
        .collect();
    assert_eq!(att.len(), sim.len());
    let track: Vec<_> = att
        .iter()
        .zip(sim)
        .map(|(a, s)| (s.t_s, a.mheading.map(|h| angle_diff_deg(h, s.mheading_deg))))
        .collect();
    let tilt = att
        .iter()
        .zip(sim)
        .map(|(a, s)| {
            let dp = (a.pitch.unwrap() - s.pitch_deg).abs();
            let dr = angle_diff_deg(a.roll.unwrap(), s.roll_deg).abs();
            dp.max(dr)
        })
        .fold(0.0, f64::max);
    (stats_after(&track, sc.duration_s - 40.0, 180.0), tilt)
}

#[test]
fn every_named_mounting_gives_the_true_attitude() {
    let sc = Scenario::tumble();
    let sim = generate(&sc, 1);
    for name in NAMED {
        let m = Mounting::from_named(name).unwrap();
        let sent = rotated(&sim, &m);
        let (heading, tilt) = errors(&sc, &sim, &sent, m);
        assert!(
            heading.rms <= 0.4,
            "{name}: last 40 s RMS {:.3}",
            heading.rms
        );
        assert!(
            heading.max <= 1.5,
            "{name}: last 40 s max {:.3}",
            heading.max
        );
        assert!(tilt < 0.1, "{name}: pitch/roll off by {tilt:.3}");
        if !m.is_identity() {
            // the same bytes without the mounting configured are wrong
            let (_, tilt) = errors(&sc, &sim, &sent, Mounting::identity());
            assert!(tilt > 20.0, "{name}: unmounted tilt error only {tilt:.1}");
        }
    }
}

#[test]
fn a_matrix_mounting_through_the_daemon() {
    // 90° left on the vehicle, given as a matrix in the configuration
    let sc = Scenario::paper();
    let sim = generate(&sc, 1);
    let m = Mounting::from_rows([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]).unwrap();
    assert_eq!(m, Mounting::from_named("y-forward,z-up").unwrap());
    let sent = rotated(&sim, &m);
    support::runtime().block_on(async {
        let mut live = support::start(&sc, "mount", |c| {
            c.core.mounting = m;
            c.core.attitude.mode = headingd_core::attitude::Mode::Tilt;
        });
        let mut c = support::client(&live.cfg).await;
        let w = support::feed(&mut live.link, Protocol::Witmotion, &sc, &sent, 0.0);
        let (att, _) = support::collect(&mut c, sim.len()).await;
        w.finish().unwrap();
        live.daemon.shutdown().await;
        for (a, s) in att.iter().zip(&sim) {
            assert_eq!(a["time"], s.time.to_string());
            assert!((support::f(a, "pitch").unwrap() - s.pitch_deg).abs() < 0.05);
            // body x is forward: the accelerometer reads the body frame
            let ax = support::f(a, "acc_x").unwrap() / headingd_core::geometry::G_MS2;
            assert!((ax - s.accel_g.x).abs() < 0.01, "acc_x at {}", s.t_s);
        }
        let last = &att[att.len() - 1];
        let e = angle_diff_deg(
            support::f(last, "mheading").unwrap(),
            sim[sim.len() - 1].mheading_deg,
        );
        assert!(e.abs() < 2.0, "final heading error {e}");
    });
}
