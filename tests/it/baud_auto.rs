//! `baud = "auto"` against a module that, like a real UART, gives the
//! reader garbage unless the port is set to its rate (115200): the pty keeps
//! the speed the daemon sets, and the simulated module reads it before each
//! cycle. The daemon must find the rate by listening and then serve every
//! sample after that.

use crate::support;

use headingd::harness::encode_cycles;
use headingd_core::protocol::witmotion::Scales;
use headingd_core::protocol::ProtocolSetting;
use headingd_lab::sim::{generate, Scenario};
use serialport::SerialPort;
use std::io::Write;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

const MODULE_BAUD: u32 = 115_200;

#[test]
fn the_rate_is_found_by_listening() {
    let sc = Scenario::tumble();
    let sim: Vec<_> = generate(&sc, 1).into_iter().take(300).collect();
    let cycles = encode_cycles(&sc, &sim, &Scales::default());
    support::runtime().block_on(async {
        let mut live = support::start(&sc, "baud", |c| {
            c.baud_auto = true;
            c.baud = headingd::baud::CANDIDATES[0];
            c.core.protocol = ProtocolSetting::Auto;
        });
        let slave = live.link.slave_handle().unwrap();
        let mut master = live.link.master().try_clone_native().unwrap();
        let stop = Arc::new(AtomicBool::new(false));
        let stop_w = stop.clone();
        let garbled = Arc::new(std::sync::atomic::AtomicU64::new(0));
        let garbled_w = garbled.clone();
        // the module: 100 cycles a second, garbage at any other rate
        let writer = std::thread::spawn(move || {
            let start = Instant::now();
            let mut x = 0x9E37_79B9_7F4A_7C15u64;
            for (i, (_, bytes)) in cycles.iter().enumerate() {
                if stop_w.load(Ordering::Relaxed) {
                    break;
                }
                let due = start + Duration::from_millis(10 * i as u64);
                std::thread::sleep(due.saturating_duration_since(Instant::now()));
                let out: Vec<u8> = if slave.baud_rate().ok() == Some(MODULE_BAUD) {
                    bytes.clone()
                } else {
                    garbled_w.fetch_add(1, Ordering::Relaxed);
                    bytes
                        .iter()
                        .map(|_| {
                            x ^= x << 13;
                            x ^= x >> 7;
                            x ^= x << 17;
                            (x >> 40) as u8
                        })
                        .collect()
                };
                let _ = master.write_all(&out);
            }
        });
        let mut c = support::client(&live.cfg).await;
        let last = sim[sim.len() - 1].time.to_string();
        let times: Vec<String> = sim.iter().map(|s| s.time.to_string()).collect();
        let mut got = Vec::new();
        loop {
            let v = c
                .next(Duration::from_secs(20))
                .await
                .expect("records once the rate is found")
                .expect("connection open");
            if v["class"] == "ATT" {
                let t = v["time"].as_str().unwrap().to_string();
                got.push(t.clone());
                if t == last {
                    break;
                }
            }
        }
        stop.store(true, Ordering::Relaxed);
        writer.join().unwrap();
        // the reader set the module's rate and kept it
        assert_eq!(
            live.link.slave_handle().unwrap().baud_rate().unwrap(),
            MODULE_BAUD
        );
        assert!(
            garbled.load(Ordering::Relaxed) > 0,
            "the first rate tried was right?"
        );
        // every ATT is a real sample, in order, and from the first good
        // cycle after detection on, none is missing
        let first = times
            .iter()
            .position(|t| *t == got[0])
            .expect("a real sample time");
        assert_eq!(got, times[first..].to_vec());
        assert!(first < 150, "detection took {first} cycles");
        live.daemon.shutdown().await;
    });
}
