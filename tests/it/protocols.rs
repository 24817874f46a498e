//! Every supported module family through the real path: the simulated
//! module writes its own protocol into a pty, the daemon reads the slave
//! end, a client on the socket checks the records against the truth. And
//! `protocol = "auto"` gets each of them right from the bytes alone.
//!
//! VectorNav and HiPNUC send no date, so the daemon stamps their samples
//! with the host time of the read; fed faster than real time, the
//! calibration (whose windows are seconds of sample time) cannot settle,
//! and no gyro filter can follow the motion on that clock. So the live path
//! checks everything that comes from the bytes alone (attitude in `tilt`
//! mode: pitch and roll are the accelerometer's, sample by sample), and
//! the heading is checked through the same decoder and core with the
//! module's real 10 Hz clock, as `headingd replay` of a capture runs it.

use crate::support;

use headingd::harness::scenario_config;
use headingd_core::attitude::Mode;
use headingd_core::pipeline::Pipeline;
use headingd_core::protocol::{Protocol, ProtocolSetting};
use headingd_core::report::Record;
use headingd_lab::eval::{angle_diff_deg, stats_after};
use headingd_lab::sim::{emit, generate, Scenario};
use std::path::Path;

fn run(p: Protocol, setting: ProtocolSetting) {
    let sc = Scenario::tumble();
    let sim = generate(&sc, 1);
    support::runtime().block_on(async {
        let mut live = support::start(&sc, "proto", |c| {
            c.core.protocol = setting;
            c.core.attitude.mode = Mode::Tilt;
        });
        let mut c = support::client(&live.cfg).await;
        let w = support::feed(&mut live.link, p, &sc, &sim, 0.0);
        let (att, _) = support::collect(&mut c, sim.len()).await;
        w.finish().unwrap();
        live.daemon.shutdown().await;
        // one ATT per sample, in order, in our body frame
        assert_eq!(att.len(), sim.len());
        for (a, s) in att.iter().zip(&sim) {
            let pitch = support::f(a, "pitch").expect("pitch");
            let roll = support::f(a, "roll").expect("roll");
            assert!(
                (pitch - s.pitch_deg).abs() < 0.1,
                "{p:?} pitch at {}",
                s.t_s
            );
            assert!(
                angle_diff_deg(roll, s.roll_deg).abs() < 0.1,
                "{p:?} roll at {}",
                s.t_s
            );
            let g = headingd_core::geometry::G_MS2;
            let acc = [
                support::f(a, "acc_x"),
                support::f(a, "acc_y"),
                support::f(a, "acc_z"),
            ];
            for (i, v) in acc.iter().enumerate() {
                assert!(
                    (v.expect("acc") / g - s.accel_g[i]).abs() < 0.01,
                    "{p:?} acc {i} at {}",
                    s.t_s
                );
            }
            let gyro = [
                support::f(a, "gyro_x"),
                support::f(a, "gyro_y"),
                support::f(a, "gyro_z"),
            ];
            for (i, v) in gyro.iter().enumerate() {
                assert!(
                    (v.expect("gyro") - s.gyro_dps[i]).abs() < 0.1,
                    "{p:?} gyro {i} at {}",
                    s.t_s
                );
            }
        }
    });
    // the heading, with the module's own clock
    let mut core = scenario_config(&sc, Path::new("sim"), Path::new("/nonexistent")).core;
    core.protocol = setting;
    let mut pipe = Pipeline::new(core).with_synthetic_clock(sc.start, sc.rate_hz);
    let mut out = Vec::new();
    for (_, b) in emit::encode_cycles_as(p, &sc, &sim, &Default::default()) {
        pipe.push(&b, sc.start, &mut out);
    }
    pipe.finish(&mut out);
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
        .zip(&sim)
        .map(|(a, s)| (s.t_s, a.mheading.map(|h| angle_diff_deg(h, s.mheading_deg))))
        .collect();
    let last = stats_after(&track, sc.duration_s - 40.0, 180.0);
    assert!(last.rms <= 0.4, "{p:?}: last 40 s RMS {:.3}", last.rms);
    assert!(last.max <= 1.5, "{p:?}: last 40 s max {:.3}", last.max);
    assert!(
        att.iter().any(|a| a.mag_st == "N"),
        "{p:?} never calibrated"
    );
}

#[test]
fn vectornav_ned_lines_give_our_frame() {
    run(
        Protocol::Vectornav,
        ProtocolSetting::Fixed(Protocol::Vectornav),
    );
}

#[test]
fn hipnuc_hi91_frames() {
    run(Protocol::Hipnuc, ProtocolSetting::Fixed(Protocol::Hipnuc));
}

#[test]
fn auto_detects_each_family() {
    for p in Protocol::ALL {
        run(p, ProtocolSetting::Auto);
    }
}
