//! Every supported module family through the real path: the simulated
//! module writes its own protocol into a pty, the daemon reads the slave
//! end, a client on the socket checks the records against the truth. And
//! `protocol = "auto"` gets each of them right from the bytes alone.

mod support;

use headingd::eval::{angle_diff_deg, stats_after};
use headingd::protocol::{Protocol, ProtocolSetting};
use headingd::sim::{generate, Scenario};

fn run(p: Protocol, setting: ProtocolSetting) {
    let sc = Scenario::tumble();
    let sim = generate(&sc, 1);
    support::runtime().block_on(async {
        let mut live = support::start(&sc, "proto", |c| c.core.protocol = setting);
        let mut c = support::client(&live.cfg).await;
        let w = support::feed(&mut live.link, p, &sc, &sim, 0.0);
        let (att, _) = support::collect(&mut c, sim.len()).await;
        w.finish().unwrap();
        live.daemon.shutdown().await;
        assert_eq!(att.len(), sim.len());
        // one ATT per sample, in order; heading, pitch and roll true
        let track: Vec<(f64, Option<f64>)> = att
            .iter()
            .zip(&sim)
            .map(|(a, s)| {
                (
                    s.t_s,
                    support::f(a, "mheading").map(|h| angle_diff_deg(h, s.mheading_deg)),
                )
            })
            .collect();
        let last = stats_after(&track, sc.duration_s - 40.0, 180.0);
        assert!(last.rms <= 0.4, "{p:?}: last 40 s RMS {:.3}", last.rms);
        assert!(last.max <= 1.5, "{p:?}: last 40 s max {:.3}", last.max);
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
            let gz = support::f(a, "gyro_z").expect("gyro_z");
            assert!((gz - s.gyro_dps.z).abs() < 0.1, "{p:?} gyro_z at {}", s.t_s);
        }
    });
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
