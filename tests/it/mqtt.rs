//! `[output.mqtt]` against a real broker: Debian's mosquitto, started by the
//! test on a free loopback port, read back with mosquitto_sub. The broker
//! is stopped and started again mid-run; every ATT the rate admits must
//! still arrive (the outbox holds them), equal to the socket's record, and
//! CAL and STATUS are retained for a subscriber that comes later. Skipped,
//! saying so, when mosquitto is not installed (`.ci/run` installs it).

use crate::common::write_cycles;
use crate::support::{self, Kid};
use headingd::config::outputs::MqttOutput;
use headingd::harness::{encode_cycles, TempDir};
use headingd_lab::sim::{generate, Scenario};
use serde_json::Value;
use std::collections::{BTreeSet, HashMap};
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::atomic::Ordering;
use std::time::Duration;

const PREFIX: &str = "fleet/test-vehicle";

fn mosquitto() -> Option<&'static str> {
    ["mosquitto", "/usr/sbin/mosquitto"].into_iter().find(|m| {
        Command::new(m)
            .arg("-h")
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .is_ok()
    })
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// The broker, with persistence in `dir` so that the subscriber's session
/// (and what is queued for it) survives the restart.
fn broker(bin: &str, dir: &Path, port: u16) -> Kid {
    let conf = dir.join("mosquitto.conf");
    std::fs::write(
        &conf,
        format!(
            "listener {port} 127.0.0.1\nallow_anonymous true\npersistence true\npersistence_location {}/\n",
            dir.display()
        ),
    )
    .unwrap();
    Kid::spawn(Command::new(bin).arg("-c").arg(&conf))
}

async fn until_listening(port: u16) {
    let deadline = tokio::time::Instant::now() + Duration::from_secs(10);
    while tokio::net::TcpStream::connect(("127.0.0.1", port))
        .await
        .is_err()
    {
        assert!(
            tokio::time::Instant::now() < deadline,
            "the broker did not listen"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// Stops the broker as an administrator would (SIGTERM: it saves its
/// sessions) and waits for it to exit.
fn stop(b: &mut Kid) {
    unsafe { libc::kill(b.child.id() as i32, libc::SIGTERM) };
    b.child.wait().unwrap();
}

/// One `mosquitto_sub -F "%r %t %p"` line: (retained, topic, payload).
fn parse(l: &str) -> (bool, String, Value) {
    let mut it = l.splitn(3, ' ');
    let r = it.next().unwrap() == "1";
    let t = it.next().unwrap().to_string();
    let p = serde_json::from_str(it.next().unwrap_or("null")).unwrap_or(Value::Null);
    (r, t, p)
}

/// Reads the subscriber until an ATT of time `t`; returns what it read.
async fn until_att(sub: &mut Kid, t: &str, got: &mut Vec<(bool, String, Value)>) {
    loop {
        let l = sub
            .line(Duration::from_secs(30))
            .await
            .expect("mosquitto_sub running");
        let m = parse(&l);
        let done = m.1.ends_with("/att") && m.2["time"] == t;
        got.push(m);
        if done {
            return;
        }
    }
}

#[test]
fn att_cal_status_reach_mosquitto_and_a_broker_restart_loses_nothing() {
    let _quiet = crate::support::counted_process();
    let Some(bin) = mosquitto() else {
        println!("SKIPPED att_cal_status_reach_mosquitto_and_a_broker_restart_loses_nothing: mosquitto is not installed (apt-get install mosquitto mosquitto-clients)");
        return;
    };
    let d = TempDir::new("mqtt").unwrap();
    // the broker drops to its own user when started as root
    std::fs::set_permissions(&d.0, std::os::unix::fs::PermissionsExt::from_mode(0o777)).unwrap();
    let port = free_port();
    let sc = Scenario::tumble();
    let sim = generate(&sc, 1);
    let cycles = encode_cycles(&sc, &sim, &Default::default());
    let n = 600.min(cycles.len());
    let rate_hz = sc.rate_hz / 2.0;
    // what the rate admits, computed here independently: one per period
    let period = 1.0 / rate_hz;
    let mut kept: Vec<String> = Vec::new();
    let mut last: Option<headingd_core::time::Timestamp> = None;
    for s in &sim[..n] {
        if last.is_none_or(|l| s.time.secs_since(l) >= period - 1e-4) {
            kept.push(s.time.to_string());
            last = Some(s.time);
        }
    }
    let last_of = |upto: usize| {
        let t = sim[upto - 1].time;
        kept.iter()
            .rev()
            .find(|k| headingd_core::time::Timestamp::parse_iso(k).unwrap() <= t)
            .unwrap()
            .clone()
    };
    support::runtime().block_on(async {
        let mut b = broker(bin, &d.0, port);
        until_listening(port).await;
        let mut sub = Kid::spawn(Command::new("mosquitto_sub").args([
            "-h",
            "127.0.0.1",
            "-p",
            &port.to_string(),
            "-q",
            "1",
            "-c",
            "-i",
            &format!("headingd-test-{}", std::process::id()),
            "-F",
            "%r %t %p",
            "-t",
            &format!("{PREFIX}/#"),
        ]));
        // subscribed once a probe comes back
        let mut got = Vec::new();
        'probe: for _ in 0..100 {
            Command::new("mosquitto_pub")
                .args(["-h", "127.0.0.1", "-p", &port.to_string(), "-t"])
                .arg(format!("{PREFIX}/probe"))
                .args(["-m", "{}"])
                .status()
                .unwrap();
            while let Ok(Some(l)) =
                tokio::time::timeout(Duration::from_millis(200), sub.line(Duration::from_secs(30)))
                    .await
            {
                if parse(&l).1.ends_with("/probe") {
                    break 'probe;
                }
            }
        }
        let mut live = support::start(&sc, "mqtt", |c| {
            c.outputs.mqtt = Some(MqttOutput {
                host: "127.0.0.1".into(),
                port,
                topic_prefix: PREFIX.into(),
                qos: 1,
                rate_hz,
                queue: 10_000,
                client_id: "headingd-test".into(),
            })
        });
        let stats = live.daemon.mqtt.as_ref().unwrap().stats.clone();
        let mut c = support::client(&live.cfg).await;
        let ours = tokio::spawn(async move {
            let mut by_time = HashMap::new();
            while let Ok(Some(v)) = c.next(Duration::from_secs(60)).await {
                if v["class"] == "ATT" {
                    by_time.insert(v["time"].as_str().unwrap().to_string(), v);
                }
            }
            by_time
        });
        support::until(Duration::from_secs(10), "headingd to connect", || {
            stats.connected.load(Ordering::Relaxed)
        })
        .await;
        let third = n / 3;
        write_cycles(&mut live.link, &cycles[..third]);
        until_att(&mut sub, &last_of(third), &mut got).await;
        // the broker goes away; records keep coming and wait in the outbox
        stop(&mut b);
        support::until(Duration::from_secs(10), "headingd to notice", || {
            !stats.connected.load(Ordering::Relaxed)
        })
        .await;
        write_cycles(&mut live.link, &cycles[third..2 * third]);
        support::until(Duration::from_secs(20), "the ATT of the outage", || {
            stats.att_seen.load(Ordering::Relaxed) == (2 * third) as u64
        })
        .await;
        let waiting = stats.waiting();
        assert!(waiting > 0, "nothing waited in the outbox during the outage");
        let mut b = broker(bin, &d.0, port);
        until_listening(port).await;
        until_att(&mut sub, &last_of(2 * third), &mut got).await;
        write_cycles(&mut live.link, &cycles[2 * third..n]);
        until_att(&mut sub, &last_of(n), &mut got).await;
        // a subscriber coming later gets the newest CAL and STATUS at once
        let late = Command::new("mosquitto_sub")
            .args(["-h", "127.0.0.1", "-p", &port.to_string(), "-C", "2", "-W", "10"])
            .args(["-F", "%r %t %p", "-t"])
            .arg(format!("{PREFIX}/cal"))
            .arg("-t")
            .arg(format!("{PREFIX}/status"))
            .output()
            .unwrap();
        live.daemon.shutdown().await;
        stop(&mut b);
        let ours = ours.await.unwrap();
        let retained: Vec<_> = String::from_utf8_lossy(&late.stdout)
            .lines()
            .map(parse)
            .collect();
        assert_eq!(retained.len(), 2, "{retained:?}");
        for (r, t, p) in &retained {
            assert!(*r, "{t} not retained");
            assert!(matches!(p["class"].as_str(), Some("CAL" | "STATUS")), "{p}");
        }
        let atts: Vec<&Value> = got
            .iter()
            .filter(|m| m.1 == format!("{PREFIX}/att"))
            .map(|m| &m.2)
            .collect();
        for a in &atts {
            let t = a["time"].as_str().unwrap();
            assert_eq!(Some(*a), ours.get(t), "the broker's ATT at {t} is not the socket's");
        }
        let times: BTreeSet<&str> = atts.iter().map(|a| a["time"].as_str().unwrap()).collect();
        let want: BTreeSet<&str> = kept.iter().map(String::as_str).collect();
        let missing: Vec<_> = want.difference(&times).take(5).collect();
        assert!(missing.is_empty(), "lost across the restart: {missing:?} ...");
        assert_eq!(times, want, "only what the rate admits");
        assert!(got.iter().any(|m| m.1.ends_with("/cal")), "no CAL");
        assert!(got.iter().any(|m| m.1.ends_with("/status")), "no STATUS");
        assert_eq!(stats.dropped.load(Ordering::Relaxed), 0);
        assert!(stats.connects.load(Ordering::Relaxed) >= 2);
        println!(
            "mosquitto: {} ATT of {} samples at {rate_hz} Hz, {waiting} held through the broker restart, none lost ({} duplicates)",
            times.len(),
            n,
            atts.len() - times.len()
        );
    });
}
