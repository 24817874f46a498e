//! A real NMEA consumer: gpsd reads headingd's NMEA TCP output as a
//! `tcp://` source, and its UDP output as a `udp://` source, and reports HDT
//! as `ATT.heading` on its JSON socket. The tests assert that what gpsd
//! reports is what headingd sent. Skipped, with
//! the reason printed, when gpsd is not installed (`.ci/run` installs it
//! where apt can).

use crate::support;

use headingd::config::NmeaOutput;
use headingd_core::protocol::Protocol;
use headingd_lab::sim::{generate, Scenario};
use std::process::{Child, Stdio};
use std::sync::atomic::Ordering;
use std::time::Duration;
use tokio::io::{AsyncBufReadExt, AsyncWriteExt, BufReader};

/// gpsd as a child process, killed and reaped however the test ends.
struct Gpsd(Child);

impl Drop for Gpsd {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// gpsd on the PATH, or where Debian puts it (`/usr/sbin` is not on every PATH).
fn gpsd_path() -> Option<String> {
    ["gpsd", "/usr/sbin/gpsd"]
        .into_iter()
        .map(str::to_string)
        .find(|g| {
            crate::support::command(g)
                .arg("-V")
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .status()
                .is_ok_and(|s| s.success())
        })
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

#[test]
fn gpsd_reports_our_hdt_as_att_heading() {
    let Some(gpsd) = gpsd_path() else {
        println!("SKIPPED gpsd_reports_our_hdt_as_att_heading: gpsd is not installed (apt-get install gpsd)");
        return;
    };
    let sc = Scenario::tumble();
    let sim = generate(&sc, 1);
    support::runtime().block_on(async {
        let mut live = support::start(&sc, "gpsd", |c| {
            c.nmea = Some(NmeaOutput {
                tcp: Some("127.0.0.1:0".parse().unwrap()),
                udp: None,
                encoder: headingd_core::nmea::EncoderConfig {
                    rate_hz: 10.0,
                    declination_known: true,
                    talker: None,
                },
            })
        });
        let nmea = live.daemon.nmea.as_ref().unwrap();
        let (addr, stats) = (nmea.addr, nmea.stats.clone());
        // our own record of every HDT sent
        let ours = tokio::net::TcpStream::connect(addr).await.unwrap();
        let hdt = tokio::spawn(async move {
            let mut lines = BufReader::new(ours).lines();
            let mut v = Vec::new();
            while let Ok(Some(l)) = lines.next_line().await {
                if let Some(rest) = l.strip_prefix("$HCHDT,") {
                    v.push(rest.split(',').next().unwrap().parse::<f64>().unwrap());
                }
            }
            v
        });
        let port = free_port();
        let _gpsd = Gpsd(
            crate::support::command(&gpsd)
                .args(["-N", "-n", "-b", "-S", &port.to_string()])
                .arg(format!("tcp://{addr}"))
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .expect("gpsd starts"),
        );
        support::until(Duration::from_secs(10), "gpsd to connect", || {
            stats.clients.load(Ordering::Relaxed) == 2
        })
        .await;
        let deadline = tokio::time::Instant::now() + Duration::from_secs(10);
        let watch = loop {
            match tokio::net::TcpStream::connect(("127.0.0.1", port)).await {
                Ok(s) => break s,
                Err(e) => {
                    assert!(tokio::time::Instant::now() < deadline, "gpsd's socket: {e}");
                    tokio::time::sleep(Duration::from_millis(20)).await;
                }
            }
        };
        let (rd, mut wr) = watch.into_split();
        wr.write_all(b"?WATCH={\"enable\":true,\"json\":true};\n")
            .await
            .unwrap();
        let mut gpsd_lines = BufReader::new(rd).lines();
        let w = support::feed(&mut live.link, Protocol::Witmotion, &sc, &sim, 20.0);
        let mut headings = Vec::new();
        while headings.len() < 30 {
            let l = tokio::time::timeout(Duration::from_secs(30), gpsd_lines.next_line())
                .await
                .expect("gpsd reported in time")
                .unwrap()
                .expect("gpsd open");
            let v: serde_json::Value = serde_json::from_str(&l).unwrap();
            if v["class"] == "ATT" {
                if let Some(h) = v["heading"].as_f64() {
                    headings.push(h);
                }
            }
        }
        w.finish().unwrap();
        drop(_gpsd);
        live.daemon.shutdown().await;
        let sent = hdt.await.unwrap();
        // gpsd's headings are ours, in our order
        let mut i = 0;
        for h in &headings {
            while i < sent.len() && (sent[i] - h).abs() > 1e-6 {
                i += 1;
            }
            assert!(
                i < sent.len(),
                "gpsd reported {h}, which headingd never sent (sent {} HDT)",
                sent.len()
            );
            i += 1;
        }
        println!(
            "gpsd ATT.heading: {} values, all equal to headingd's HDT (first {:.1}, last {:.1})",
            headings.len(),
            headings[0],
            headings[headings.len() - 1]
        );
    });
}

#[test]
fn gpsd_reads_our_nmea_over_udp() {
    let Some(gpsd) = gpsd_path() else {
        println!(
            "SKIPPED gpsd_reads_our_nmea_over_udp: gpsd is not installed (apt-get install gpsd)"
        );
        return;
    };
    let _quiet = crate::support::counted_process();
    let sc = Scenario::tumble();
    let sim = generate(&sc, 1);
    // gpsd listens for datagrams on this port; headingd sends them there
    let udp_port = std::net::UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let port = free_port();
    let _gpsd = Gpsd(
        crate::support::command(&gpsd)
            .args(["-N", "-n", "-b", "-S", &port.to_string()])
            .arg(format!("udp://127.0.0.1:{udp_port}"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("gpsd starts"),
    );
    support::runtime().block_on(async {
        let mut live = support::start(&sc, "gpsd-udp", |c| {
            c.nmea = Some(NmeaOutput {
                tcp: None,
                udp: Some(format!("127.0.0.1:{udp_port}").parse().unwrap()),
                encoder: headingd_core::nmea::EncoderConfig {
                    rate_hz: 10.0,
                    declination_known: true,
                    talker: None,
                },
            })
        });
        let deadline = tokio::time::Instant::now() + Duration::from_secs(10);
        let watch = loop {
            match tokio::net::TcpStream::connect(("127.0.0.1", port)).await {
                Ok(s) => break s,
                Err(e) => {
                    assert!(tokio::time::Instant::now() < deadline, "gpsd's socket: {e}");
                    tokio::time::sleep(Duration::from_millis(20)).await;
                }
            }
        };
        let (rd, mut wr) = watch.into_split();
        wr.write_all(b"?WATCH={\"enable\":true,\"json\":true};\n")
            .await
            .unwrap();
        let mut gpsd_lines = BufReader::new(rd).lines();
        // gpsd's DEVICES reply: it has the udp source open
        loop {
            let l = tokio::time::timeout(Duration::from_secs(10), gpsd_lines.next_line())
                .await
                .expect("gpsd answered ?WATCH")
                .unwrap()
                .expect("gpsd open");
            if l.contains("\"class\":\"WATCH\"") {
                break;
            }
        }
        let mut unix = support::client(&live.cfg).await;
        // the socket's records until the daemon closes it
        let socket = tokio::spawn(async move {
            let mut att = Vec::new();
            while let Ok(Some(v)) = unix.next(Duration::from_secs(30)).await {
                if v["class"] == "ATT" {
                    att.push(v);
                }
            }
            att
        });
        let w = support::feed(&mut live.link, Protocol::Witmotion, &sc, &sim, 20.0);
        let mut headings = Vec::new();
        while headings.len() < 30 {
            let l = tokio::time::timeout(Duration::from_secs(30), gpsd_lines.next_line())
                .await
                .expect("gpsd reported in time")
                .unwrap()
                .expect("gpsd open");
            let v: serde_json::Value = serde_json::from_str(&l).unwrap();
            if v["class"] == "ATT" {
                if let Some(h) = v["heading"].as_f64() {
                    headings.push(h);
                }
            }
        }
        w.finish().unwrap();
        let datagrams = live
            .daemon
            .nmea_udp
            .as_ref()
            .unwrap()
            .stats
            .sent
            .load(Ordering::Relaxed);
        live.daemon.shutdown().await;
        let att = socket.await.unwrap();
        // every heading gpsd reports is one of the socket's, as HDT rounds it, in order
        let ours: Vec<f64> = att
            .iter()
            .filter(|a| a["mag_st"] == "N")
            .filter_map(|a| support::f(a, "heading"))
            .map(|h| {
                let r = (h * 10.0).round() / 10.0;
                if r >= 360.0 {
                    r - 360.0
                } else {
                    r
                }
            })
            .collect();
        let mut i = 0;
        for h in &headings {
            while i < ours.len() && (ours[i] - h).abs() > 1e-6 {
                i += 1;
            }
            assert!(
                i < ours.len(),
                "gpsd reported {h}, which headingd never sent"
            );
            i += 1;
        }
        println!(
            "gpsd over UDP: {} ATT.heading values from {datagrams} datagrams, all headingd's",
            headings.len()
        );
    });
}
