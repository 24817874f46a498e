//! NMEA 0183 over UDP with the extras marine users ask for: every burst is
//! one datagram to the configured address (a real `UdpSocket` receives it
//! on loopback), with the configured talker ID, `THS` beside `HDT`, and the
//! heading offset applied alike to the JSON `ATT` and to NMEA. Every
//! sentence is checked for framing and checksum here, and by pynmeagps (a
//! third-party NMEA parser, validating checksums and sentence ids) when it
//! is installed (skipped with a message otherwise).

use crate::support;

use headingd::config::NmeaOutput;
use headingd_core::geometry::angle_diff_deg;
use headingd_core::nmea::{EncoderConfig, Talker};
use headingd_core::protocol::Protocol;
use headingd_lab::sim::{generate, Scenario};
use std::time::Duration;

/// A python that can import pynmeagps.
fn pynmeagps() -> Option<&'static str> {
    ["python3", "/usr/bin/python3"].into_iter().find(|p| {
        support::command(p)
            .args(["-c", "import pynmeagps"])
            .stderr(std::process::Stdio::null())
            .status()
            .is_ok_and(|s| s.success())
    })
}

const OFFSET_DEG: f64 = 10.0;

/// Asks for a 4 MiB receive buffer (the kernel caps it at `rmem_max`).
fn widen_receive_buffer(s: &std::net::UdpSocket) {
    use std::os::fd::AsRawFd;
    let bytes: libc::c_int = 4 << 20;
    // SAFETY: a valid socket and a c_int option value of the stated size
    let rc = unsafe {
        libc::setsockopt(
            s.as_raw_fd(),
            libc::SOL_SOCKET,
            libc::SO_RCVBUF,
            (&bytes as *const libc::c_int).cast(),
            std::mem::size_of::<libc::c_int>() as libc::socklen_t,
        )
    };
    assert_eq!(rc, 0, "SO_RCVBUF: {}", std::io::Error::last_os_error());
}

#[test]
fn udp_datagrams_carry_ths_with_the_talker_and_the_offset_the_att_has() {
    let sc = Scenario::tumble();
    let sim = generate(&sc, 1);
    let rx = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    rx.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    // a datagram the receiver has no room for is lost: room for all of
    // them (up to the kernel's limit) while this thread waits for a core
    widen_receive_buffer(&rx);
    let to = rx.local_addr().unwrap();
    let want = sim.len() / 2;
    let receiver = std::thread::spawn(move || {
        let mut buf = [0u8; 2048];
        let mut datagrams = Vec::new();
        while datagrams.len() < want {
            let (n, _) = rx.recv_from(&mut buf).expect("a datagram in time");
            datagrams.push(String::from_utf8(buf[..n].to_vec()).unwrap());
        }
        datagrams
    });
    let (att, datagrams) = support::runtime().block_on(async {
        let mut live = support::start(&sc, "nmea-udp", |c| {
            c.nmea = Some(NmeaOutput {
                tcp: None,
                udp: Some(to),
                encoder: EncoderConfig {
                    rate_hz: 5.0,
                    declination_known: true,
                    talker: Talker::parse("HE"),
                },
            });
            c.core.heading_offset_deg = OFFSET_DEG;
        });
        assert!(live.daemon.nmea.is_none(), "no TCP server was asked for");
        let mut unix = support::client(&live.cfg).await;
        // paced (100 × real time), so that a loaded machine's receiver
        // keeps up with the bursts
        let w = support::feed(&mut live.link, Protocol::Witmotion, &sc, &sim, 100.0);
        let (att, _) = support::collect(&mut unix, sim.len()).await;
        w.finish().unwrap();
        let datagrams = tokio::task::spawn_blocking(move || receiver.join().unwrap())
            .await
            .unwrap();
        let udp = live.daemon.nmea_udp.as_ref().unwrap();
        assert_eq!(
            udp.stats.failed.load(std::sync::atomic::Ordering::Relaxed),
            0
        );
        live.daemon.shutdown().await;
        (att, datagrams)
    });
    // 10 Hz samples, 5 Hz bursts: datagram k belongs to sample 2k
    let (mut ths_a, mut errs) = (0, Vec::new());
    for (k, d) in datagrams.iter().enumerate() {
        let a = &att[2 * k];
        let sentences: Vec<Vec<String>> = d
            .split_inclusive("\r\n")
            .map(support::nmea_fields)
            .collect();
        for s in &sentences {
            assert!(s[0].starts_with("HE"), "talker of {s:?}");
        }
        let by = |kind: &str| sentences.iter().find(|s| s[0] == kind);
        if a["mag_st"] == "N" {
            let h = support::f(a, "heading").unwrap();
            let hdt: f64 = by("HEHDT").expect("HDT")[1].parse().unwrap();
            let ths = by("HETHS").expect("THS");
            assert_eq!(ths[2], "A", "datagram {k}: {d}");
            let ths_h: f64 = ths[1].parse().unwrap();
            assert!(
                angle_diff_deg(hdt, h).abs() <= 0.051 && ths_h == hdt,
                "{d} vs {h}"
            );
            let m: f64 = by("HEHDM").expect("HDM")[1].parse().unwrap();
            assert!(angle_diff_deg(m, support::f(a, "mheading").unwrap()).abs() <= 0.051);
            ths_a += 1;
            // the offset is in the heading everyone gets
            errs.push(angle_diff_deg(h, sim[2 * k].heading_deg + OFFSET_DEG).abs());
        } else if let Some(ths) = by("HETHS") {
            assert_eq!(ths[1..], ["", "V"], "datagram {k} while {}", a["mag_st"]);
            assert!(by("HEHDT").is_none());
        }
    }
    assert!(ths_a > 500, "only {ths_a} calibrated bursts");
    errs.sort_by(f64::total_cmp);
    let median = errs[errs.len() / 2];
    assert!(
        median < 2.0,
        "heading vs truth + {OFFSET_DEG}°: median error {median:.2}°"
    );
    let Some(py) = pynmeagps() else {
        println!("SKIPPED pynmeagps check: pynmeagps is not installed (pip install pynmeagps)");
        return;
    };
    let dir = headingd::harness::TempDir::new("nmea-udp-py").unwrap();
    let file = dir.0.join("nmea.txt");
    std::fs::write(&file, datagrams.concat()).unwrap();
    let script = "import sys\nfrom pynmeagps import NMEAReader, VALCKSUM, VALMSGID\n\
n = {}\nfor line in open(sys.argv[1], 'rb'):\n    m = NMEAReader.parse(line, validate=VALCKSUM | VALMSGID)\n    \
n[m.msgID] = n.get(m.msgID, 0) + 1\n    if m.msgID == 'THS' and m.mi == 'A': last = m.headt\n\
print(' '.join(f'{k}={v}' for k, v in sorted(n.items())), 'last_ths', last)\n";
    let out = support::command(py)
        .args(["-c", script])
        .arg(&file)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "pynmeagps refused a sentence: {}{text}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains(&format!("THS={}", count(&datagrams, "THS"))),
        "{text}"
    );
    assert!(text.contains(&format!("HDT={ths_a}")), "{text}");
    println!("pynmeagps parsed every sentence: {}", text.trim());
}

fn count(datagrams: &[String], kind: &str) -> usize {
    datagrams
        .iter()
        .map(|d| d.matches(&format!("{kind},")).count())
        .sum()
}
