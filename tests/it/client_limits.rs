//! Client limits and the socket file: max_clients refuses the next client
//! cleanly, a client sending garbage is closed alone, the socket has mode
//! 0660 and its group, a stale socket file is replaced and a live one
//! refused.

use crate::common;

use crate::common::write_cycles;
use headingd::client::Client;
use headingd::daemon::stats::Stats;
use headingd::daemon::DaemonHandle;
use headingd::harness::{encode_cycles, scenario_config, TempDir};
use headingd_lab::sim::link::PtyLink;
use headingd_lab::sim::{generate, Scenario};
use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::time::Duration;
use tokio::io::{AsyncReadExt, AsyncWriteExt};

const T: Duration = Duration::from_secs(10);

async fn read_to_eof(s: &mut tokio::net::UnixStream) -> String {
    let mut got = String::new();
    tokio::time::timeout(T, s.read_to_string(&mut got))
        .await
        .expect("closed within the timeout")
        .expect("read");
    got
}

#[test]
fn the_client_over_max_clients_gets_an_error_line_and_the_next_one_is_served() {
    common::runtime().block_on(async {
        let sc = Scenario::tumble();
        let dir = TempDir::new("limits-max").unwrap();
        let mut cfg = scenario_config(&sc, &dir.0.join("imu0"), &dir.0);
        cfg.service.max_clients = 2;
        let daemon = DaemonHandle::start(cfg.clone()).unwrap();
        let mut a = Client::connect(&cfg.socket).await.unwrap();
        let b = Client::connect(&cfg.socket).await.unwrap();
        assert_eq!(a.next(T).await.unwrap().unwrap()["class"], "VERSION");
        let mut third = tokio::net::UnixStream::connect(&cfg.socket).await.unwrap();
        let got = read_to_eof(&mut third).await;
        let v: serde_json::Value = serde_json::from_str(got.trim()).unwrap();
        assert_eq!(v["class"], "ERROR");
        assert!(
            v["message"]
                .as_str()
                .unwrap()
                .contains("too many clients (2)"),
            "{v}"
        );
        assert_eq!(Stats::get(&daemon.stats.clients_refused), 1);
        drop(b);
        let mut rx = daemon.stats.clients.subscribe();
        tokio::time::timeout(T, rx.wait_for(|n| *n == 1))
            .await
            .unwrap()
            .unwrap();
        let mut d = Client::connect(&cfg.socket).await.unwrap();
        assert_eq!(d.next(T).await.unwrap().unwrap()["class"], "VERSION");
        daemon.shutdown().await;
    });
}

#[test]
fn a_client_sending_garbage_is_closed_and_the_others_lose_nothing() {
    common::runtime().block_on(async {
        let sc = Scenario::tumble();
        let dir = TempDir::new("limits-garbage").unwrap();
        let mut link = PtyLink::open(Some(&dir.0.join("imu0"))).unwrap();
        let cfg = scenario_config(&sc, link.path(), &dir.0);
        let daemon = DaemonHandle::start(cfg.clone()).unwrap();
        let mut good = Client::connect(&cfg.socket).await.unwrap();
        assert_eq!(good.next(T).await.unwrap().unwrap()["class"], "VERSION");
        // a polite gpsd client's command is fine
        let mut polite = tokio::net::UnixStream::connect(&cfg.socket).await.unwrap();
        polite
            .write_all(b"?WATCH={\"enable\":true,\"json\":true};\n")
            .await
            .unwrap();
        let mut bad = tokio::net::UnixStream::connect(&cfg.socket).await.unwrap();
        let mut rng = headingd_core::rng::Rng::new(7);
        let junk: Vec<u8> = (0..65536).map(|_| (rng.next_u64() & 0xFF) as u8).collect();
        let _ = bad.write_all(&junk).await; // it may be closed before all is written
                                            // closed: EOF after an ERROR line, or a reset, since the daemon
                                            // closes with the rest of the garbage unread
        let mut got = Vec::new();
        let r = tokio::time::timeout(T, bad.read_to_end(&mut got))
            .await
            .expect("closed");
        match r {
            Ok(_) => assert!(String::from_utf8_lossy(&got).contains("ERROR"), "{got:?}"),
            Err(e) => assert_eq!(e.kind(), std::io::ErrorKind::ConnectionReset, "{e}"),
        }
        assert_eq!(Stats::get(&daemon.stats.clients_bad_input), 1);

        let sim = generate(&sc, 1);
        write_cycles(&mut link, &encode_cycles(&sc, &sim[..50], &cfg.core.scales));
        let mut n = 0;
        while n < 50 {
            let v = good.next(T).await.unwrap().unwrap();
            if v["class"] == "ATT" {
                assert_eq!(v["time"], sim[n].time.to_string());
                n += 1;
            }
        }
        assert_eq!(
            *daemon.stats.clients.borrow(),
            2,
            "the polite client is still served"
        );
        drop(polite);
        daemon.shutdown().await;
    });
}

#[test]
fn the_socket_is_0660_with_its_group_a_stale_file_is_replaced_a_live_one_refused() {
    common::runtime().block_on(async {
        let sc = Scenario::tumble();
        let dir = TempDir::new("limits-socket").unwrap();
        let mut cfg = scenario_config(&sc, &dir.0.join("imu0"), &dir.0);
        // a group we may give files to: our own primary group
        let gid = unsafe { libc::getgid() };
        cfg.service.socket_gid = Some(gid);
        // a stale socket file, as a crash leaves it
        drop(std::os::unix::net::UnixListener::bind(&cfg.socket).unwrap());
        assert!(cfg.socket.exists());
        let daemon = DaemonHandle::start(cfg.clone()).unwrap();
        let m = std::fs::metadata(&cfg.socket).unwrap();
        assert_eq!(m.permissions().mode() & 0o7777, 0o660);
        assert_eq!(m.gid(), gid);
        let leftovers: Vec<_> = std::fs::read_dir(&dir.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".tmp"))
            .collect();
        assert!(leftovers.is_empty(), "{leftovers:?}");
        let mut c = Client::connect(&cfg.socket).await.unwrap();
        assert_eq!(c.next(T).await.unwrap().unwrap()["class"], "VERSION");
        // a second daemon on the same socket is refused, the first unharmed
        let e = DaemonHandle::start(cfg.clone())
            .err()
            .expect("second daemon refused");
        assert_eq!(e.kind(), std::io::ErrorKind::AddrInUse, "{e}");
        assert_eq!(c.next(T).await.unwrap().unwrap()["class"], "STATUS");
        daemon.shutdown().await;
        assert!(!cfg.socket.exists());
    });
}
