//! NMEA 0183 over TCP, through the real path: simulated module on a pty,
//! the daemon, a TCP client on loopback reading what a chartplotter would.
//! Every sentence is checked for framing; bursts are matched to the ATT
//! records a socket client got at the same time.

use crate::support;

use headingd::config::NmeaOutput;
use headingd_core::protocol::Protocol;
use headingd_lab::sim::{generate, Scenario};
use std::sync::atomic::Ordering;
use std::time::Duration;
use tokio::io::{AsyncBufReadExt, BufReader};

#[test]
fn sentences_follow_the_att_stream_gated_and_rate_limited() {
    let sc = Scenario::tumble();
    let sim = generate(&sc, 1);
    support::runtime().block_on(async {
        let mut live = support::start(&sc, "nmea", |c| {
            c.nmea = Some(NmeaOutput {
                tcp: Some("127.0.0.1:0".parse().unwrap()),
                udp: None,
                encoder: headingd_core::nmea::EncoderConfig {
                    rate_hz: 5.0,
                    declination_known: true,
                    talker: None,
                },
            });
            c.client_timeout = Duration::from_secs(1);
        });
        let nmea = live.daemon.nmea.as_ref().expect("NMEA server");
        let (addr, stats) = (nmea.addr, nmea.stats.clone());
        assert!(addr.ip().is_loopback());
        let mut unix = support::client(&live.cfg).await;
        let tcp = tokio::net::TcpStream::connect(addr).await.unwrap();
        // a chartplotter that hangs: tiny receive buffer, never reads
        let stalled = tokio::net::TcpSocket::new_v4().unwrap();
        stalled.set_recv_buffer_size(4096).unwrap();
        let stalled = stalled.connect(addr).await.unwrap();
        support::until(Duration::from_secs(5), "two NMEA clients", || {
            stats.clients.load(Ordering::Relaxed) == 2
        })
        .await;
        let w = support::feed(&mut live.link, Protocol::Witmotion, &sc, &sim, 0.0);
        let want = sim.len() / 2;
        let reader = tokio::spawn(async move {
            let mut lines = BufReader::new(tcp);
            let mut bursts: Vec<Vec<Vec<String>>> = Vec::new();
            let mut cur = Vec::new();
            while bursts.len() < want {
                let mut l = String::new();
                let n = tokio::time::timeout(Duration::from_secs(20), lines.read_line(&mut l))
                    .await
                    .expect("NMEA within the timeout")
                    .unwrap();
                assert!(n > 0, "NMEA connection closed");
                let fields = support::nmea_fields(&l);
                let last = fields[0] == "IIXDR";
                cur.push(fields);
                if last {
                    bursts.push(std::mem::take(&mut cur));
                }
            }
            bursts
        });
        let (att, _) = support::collect(&mut unix, sim.len()).await;
        let bursts = reader.await.unwrap();
        w.finish().unwrap();
        // 10 Hz samples, 5 Hz sentences: burst k belongs to sample 2k
        assert_eq!(bursts.len(), sim.len() / 2);
        let mut calibrated = 0;
        for (k, b) in bursts.iter().enumerate() {
            let a = &att[2 * k];
            let kinds: Vec<&str> = b.iter().map(|f| f[0].as_str()).collect();
            let n = a["mag_st"] == "N";
            if n {
                calibrated += 1;
                assert_eq!(
                    kinds,
                    ["HCHDT", "HCTHS", "HCHDM", "HCHDG", "HCROT", "IIXDR"],
                    "burst {k}"
                );
                let h = support::f(a, "heading").unwrap();
                let sent: f64 = b[0][1].parse().unwrap();
                assert!(
                    headingd_core::geometry::angle_diff_deg(sent, h).abs() <= 0.051,
                    "HDT {sent} vs ATT {h}"
                );
                // THS: the same true heading, measured (autonomous)
                assert_eq!(b[1][1], b[0][1], "burst {k}");
                assert_eq!(b[1][2], "A", "burst {k}");
                let m = support::f(a, "mheading").unwrap();
                let sent: f64 = b[2][1].parse().unwrap();
                assert!(
                    headingd_core::geometry::angle_diff_deg(sent, m).abs() <= 0.051,
                    "HDM {sent} vs {m}"
                );
                // HDG: variation = declination, here west of north
                let var: f64 = b[3][4].parse().unwrap();
                let decl = sc.declination_deg();
                assert!(
                    (var - decl.abs()).abs() <= 0.11,
                    "variation {var} vs {decl}"
                );
                assert_eq!(b[3][5], if decl < 0.0 { "W" } else { "E" });
            } else if a.get("mheading").is_some() {
                // uncalibrated: nothing a client could take for a heading;
                // THS says the heading is not valid, and carries none
                assert_eq!(
                    kinds,
                    ["HCTHS", "HCROT", "IIXDR"],
                    "burst {k} while {}",
                    a["mag_st"]
                );
                assert_eq!(b[0][1..], ["", "V"], "burst {k}");
            } else {
                assert_eq!(kinds, ["HCROT", "IIXDR"], "burst {k} while {}", a["mag_st"]);
            }
            // XDR pitch and roll are the ATT's, rate of turn the gyro's
            let x = b.last().unwrap();
            let pitch: f64 = x[2].parse().unwrap();
            assert!((pitch - support::f(a, "pitch").unwrap()).abs() <= 0.051);
            let rot = &b[b.len() - 2];
            assert_eq!(rot[2], "A");
        }
        assert!(calibrated > 500, "only {calibrated} calibrated bursts");
        // The stalled chartplotter (its bursts queue up in the kernel, then
        // in its bounded queue) cost the reader and the socket client nothing:
        // both got every record above, fed as fast as the pty takes it.
        assert_eq!(stats.bursts.load(Ordering::Relaxed), sim.len() as u64 / 2);
        drop(stalled);
        live.daemon.shutdown().await;
    });
}

#[test]
fn a_busy_nmea_address_fails_the_start_naming_it() {
    let sc = Scenario::paper();
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = taken.local_addr().unwrap();
    let _rt = support::runtime();
    let _g = _rt.enter();
    let dir = headingd::harness::TempDir::new("nmea-busy").unwrap();
    let mut cfg = headingd::harness::scenario_config(&sc, &dir.0.join("imu0"), &dir.0);
    cfg.nmea = Some(NmeaOutput {
        tcp: Some(addr),
        udp: None,
        encoder: headingd_core::nmea::EncoderConfig {
            rate_hz: 10.0,
            declination_known: false,
            talker: None,
        },
    });
    let e = headingd::daemon::DaemonHandle::start(cfg)
        .err()
        .expect("refused");
    assert!(e.to_string().contains(&addr.to_string()), "{e}");
}
