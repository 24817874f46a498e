//! The NMEA TCP server under the Unix socket's limits, the unit's sandbox
//! letting it work, start-up failures that clean up, and `protocol =
//! "auto"` finding the family again after a reopen.

use crate::common::{is_status, next_where, write_cycles};
use headingd::client::Client;
use headingd::config::NmeaOutput;
use headingd::daemon::DaemonHandle;
use headingd::harness::{scenario_config, TempDir};
use headingd_core::protocol::{Protocol, ProtocolSetting};
use headingd_lab::sim::link::PtyLink;
use headingd_lab::sim::{emit, generate, Scenario};
use std::process::Command;
use std::time::Duration;
use tokio::io::AsyncReadExt;

const T: Duration = Duration::from_secs(10);

#[test]
fn nmea_clients_beyond_max_clients_are_closed_at_once() {
    crate::support::runtime().block_on(async {
        let dir = TempDir::new("net-nmea-max").unwrap();
        let mut cfg = scenario_config(&Scenario::tumble(), &dir.0.join("imu0"), &dir.0);
        cfg.nmea = Some(NmeaOutput {
            tcp: Some("127.0.0.1:0".parse().unwrap()),
            udp: None,
            encoder: headingd_core::nmea::EncoderConfig {
                rate_hz: 5.0,
                declination_known: true,
                talker: None,
            },
        });
        cfg.service.max_clients = 3;
        let daemon = DaemonHandle::start(cfg).unwrap();
        let addr = daemon.nmea.as_ref().unwrap().addr;
        let mut conns = Vec::new();
        for _ in 0..8 {
            conns.push(tokio::net::TcpStream::connect(addr).await.unwrap());
        }
        // the refused ones see the end of the stream; the served ones
        // nothing (no device: no sentence) until the bound runs out
        let mut closed = 0;
        let mut tasks = Vec::new();
        for mut c in conns {
            tasks.push(tokio::spawn(async move {
                let mut b = [0u8; 64];
                matches!(
                    tokio::time::timeout(Duration::from_secs(3), c.read(&mut b)).await,
                    Ok(Ok(0)) | Ok(Err(_))
                )
            }));
        }
        for t in tasks {
            closed += usize::from(t.await.unwrap());
        }
        assert_eq!(closed, 5, "clients beyond max_clients = 3 closed");
        daemon.shutdown().await;
    });
}

#[test]
fn the_unit_allows_inet_sockets_since_nmea_tcp_is_documented() {
    let readme =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let unit = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/systemd/headingd.service"
    ))
    .unwrap();
    assert!(
        readme.contains("nmea_tcp"),
        "the README no longer documents nmea_tcp"
    );
    let families: Vec<&str> = unit
        .lines()
        .filter_map(|l| l.trim().strip_prefix("RestrictAddressFamilies="))
        .flat_map(str::split_whitespace)
        .collect();
    for want in ["AF_UNIX", "AF_INET", "AF_INET6"] {
        assert!(
            families.contains(&want),
            "RestrictAddressFamilies lacks {want}: {families:?}"
        );
    }
}

#[test]
fn an_nmea_port_in_use_fails_the_start_and_leaves_no_socket_file() {
    let d = TempDir::new("net-nmea-busy").unwrap();
    let busy = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = busy.local_addr().unwrap().port();
    let sock = d.0.join("s.sock");
    let out = Command::new(env!("CARGO_BIN_EXE_headingd"))
        .args(["run", "--device"])
        .arg(d.0.join("nothing-here"))
        .arg("--socket")
        .arg(&sock)
        .args(["--nmea-tcp", &format!("127.0.0.1:{port}")])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("NMEA listen"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!sock.exists(), "socket file left behind");
}

#[test]
fn auto_finds_the_family_again_after_a_reopen() {
    crate::support::runtime().block_on(async {
        let sc = Scenario::tumble();
        let sim = generate(&sc, 1);
        let dir = TempDir::new("net-redetect").unwrap();
        let path = dir.0.join("imu0");
        let mut cfg = scenario_config(&sc, &path, &dir.0);
        cfg.core.protocol = ProtocolSetting::Auto;
        let daemon = DaemonHandle::start(cfg.clone()).unwrap();
        let mut c = Client::connect(&cfg.socket).await.unwrap();
        assert_eq!(c.next(T).await.unwrap().unwrap()["class"], "VERSION");
        // a WitMotion first
        let mut link = PtyLink::open(Some(&path)).unwrap();
        let wit = emit::encode_cycles_as(Protocol::Witmotion, &sc, &sim[..20], &Default::default());
        write_cycles(&mut link, &wit);
        next_where(
            &mut c,
            "ATT from the WitMotion",
            T,
            |_| {},
            |v| v["class"] == "ATT" && v["time"] == sim[19].time.to_string(),
        )
        .await;
        drop(link); // unplugged
        next_where(
            &mut c,
            "STATUS after unplug",
            T,
            |_| {},
            |v| is_status(v, "opening") || is_status(v, "absent"),
        )
        .await;
        // a VectorNav behind the same path
        let mut link = PtyLink::open(Some(&path)).unwrap();
        next_where(
            &mut c,
            "STATUS syncing",
            T,
            |_| {},
            |v| is_status(v, "syncing"),
        )
        .await;
        let vn =
            emit::encode_cycles_as(Protocol::Vectornav, &sc, &sim[20..60], &Default::default());
        write_cycles(&mut link, &vn);
        let v = next_where(
            &mut c,
            "ATT from the VectorNav",
            T,
            |_| {},
            |v| v["class"] == "ATT",
        )
        .await;
        let pitch = v["pitch"].as_f64().expect("pitch");
        assert!(
            sim[20..60]
                .iter()
                .any(|s| (s.pitch_deg - pitch).abs() < 0.1),
            "pitch {pitch} is none of the VectorNav's"
        );
        daemon.shutdown().await;
    });
}
