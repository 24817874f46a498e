//! `[witmotion]`: the module's registers are written only when configured,
//! as exact bytes, after the port is opened. The pty's master end reads
//! exactly what the daemon wrote to the "module".

use crate::support;

use headingd_core::protocol::witmotion::command::Setup;
use headingd_core::protocol::Protocol;
use headingd_lab::sim::{generate, Scenario};
use std::io::Read;
use std::time::{Duration, Instant};

/// Everything the daemon writes to the module within `window`.
fn read_written(master: &mut serialport::TTYPort, want: usize, window: Duration) -> Vec<u8> {
    let mut got = Vec::new();
    let until = Instant::now() + window;
    let mut buf = [0u8; 64];
    while got.len() < want && Instant::now() < until {
        match master.read(&mut buf) {
            Ok(n) => got.extend_from_slice(&buf[..n]),
            Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {}
            Err(e) => panic!("{e}"),
        }
    }
    got
}

#[test]
fn the_configured_setup_is_written_as_exact_bytes() {
    let sc = Scenario::paper();
    support::runtime().block_on(async {
        let setup = Setup {
            rate_hz: Some(20.0),
            baud: None,
            content: Some(["time", "accel", "gyro", "mag"].map(String::from).to_vec()),
        };
        let mut live = support::start(&sc, "wm-setup", |c| c.witmotion_setup = setup);
        let mut master = live.link.master().try_clone_native().unwrap();
        let got = tokio::task::spawn_blocking(move || {
            read_written(&mut master, 20, Duration::from_secs(10))
        })
        .await
        .unwrap();
        assert_eq!(
            got,
            [
                0xFF, 0xAA, 0x69, 0x88, 0xB5, // unlock
                0xFF, 0xAA, 0x02, 0x17, 0x00, // content: time, accel, gyro, mag
                0xFF, 0xAA, 0x03, 0x07, 0x00, // rate: 20 Hz
                0xFF, 0xAA, 0x00, 0x00, 0x00, // save
            ]
        );
        live.daemon.shutdown().await;
    });
}

#[test]
fn nothing_is_written_unless_configured() {
    let sc = Scenario::paper();
    let sim = generate(&sc, 1);
    support::runtime().block_on(async {
        let mut live = support::start(&sc, "wm-none", |_| {});
        let mut c = support::client(&live.cfg).await;
        let w = support::feed(&mut live.link, Protocol::Witmotion, &sc, &sim[..20], 0.0);
        // the daemon has the port open and is reading it
        support::collect(&mut c, 19).await;
        w.finish().unwrap();
        let mut master = live.link.master().try_clone_native().unwrap();
        let got = tokio::task::spawn_blocking(move || {
            read_written(&mut master, 1, Duration::from_millis(500))
        })
        .await
        .unwrap();
        assert!(
            got.is_empty(),
            "the daemon wrote {got:02X?} to an unconfigured module"
        );
        live.daemon.shutdown().await;
    });
}
