//! `headingd status` and `headingd watch` as a person runs them, against a
//! live daemon fed by the simulator through a pty.

use crate::support;

use headingd_core::protocol::Protocol;
use headingd_lab::sim::{generate, Scenario};
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

fn headingd() -> Command {
    crate::support::command(env!("CARGO_BIN_EXE_headingd"))
}

#[test]
fn status_and_watch_describe_a_live_daemon() {
    let sc = Scenario::tumble();
    let sim = generate(&sc, 1);
    support::runtime().block_on(async {
        let mut live = support::start(&sc, "tools", |_| {});
        let mut c = support::client(&live.cfg).await;
        // 10 Hz at 5x: 50 samples and 5 CAL records per second
        let w = support::feed(&mut live.link, Protocol::Witmotion, &sc, &sim, 5.0);
        // the stream is flowing before the tools connect
        support::collect(&mut c, 10).await;
        let sock = live.cfg.socket.clone();
        let status = tokio::task::spawn_blocking(move || {
            headingd()
                .args(["status", "--wait", "10", "--socket"])
                .arg(&sock)
                .output()
                .unwrap()
        })
        .await
        .unwrap();
        let text = String::from_utf8_lossy(&status.stdout);
        assert!(
            status.status.success(),
            "{text}{}",
            String::from_utf8_lossy(&status.stderr)
        );
        let device = live.cfg.device_path.display().to_string();
        for want in [
            "daemon       headingd",
            &format!("device       {device}: "),
            "samples      ",
            "heading      ",
            "calibration  calibrat",
            "): coverage ",
            "calib counts learned ",
        ] {
            assert!(text.contains(want), "status lacks {want:?}:\n{text}");
        }
        // watch into a pipe: one compact line per second of sample time
        let sock = live.cfg.socket.clone();
        let lines = tokio::task::spawn_blocking(move || {
            let mut child = crate::support::KillOnDrop(
                headingd()
                    .args(["watch", "--socket"])
                    .arg(&sock)
                    .stdout(Stdio::piped())
                    .spawn()
                    .unwrap(),
            );
            let mut r = BufReader::new(child.stdout.take().unwrap());
            let mut lines = Vec::new();
            let mut l = String::new();
            while lines.len() < 4 {
                l.clear();
                assert!(
                    r.read_line(&mut l).unwrap() > 0,
                    "watch ended early: {lines:?}"
                );
                // the daemon's STATUS records ("device streaming") come
                // between the others as the device state changes
                if l.starts_with("device ") {
                    continue;
                }
                lines.push(l.trim_end().to_string());
            }
            let _ = child.kill();
            let _ = child.wait();
            lines
        })
        .await
        .unwrap();
        assert!(lines[0].starts_with("connected to headingd"), "{lines:?}");
        let times: Vec<f64> = lines[1..]
            .iter()
            .map(|l| {
                assert!(
                    l.contains("heading") && l.contains("pitch") && l.contains("roll"),
                    "{l}"
                );
                assert!(l.contains("[C]") || l.contains("[N]"), "{l}");
                // HH:MM:SS.mmm at the start
                let t = &l[..12];
                let p: Vec<f64> = t.split(':').map(|x| x.parse().unwrap()).collect();
                p[0] * 3600.0 + p[1] * 60.0 + p[2]
            })
            .collect();
        // a CAL arrives once a second of sample time: its progress is shown
        assert!(lines[3].contains("coverage"), "{lines:?}");
        for w in times.windows(2) {
            assert!(
                w[1] - w[0] >= 0.999,
                "lines closer than 1 s of sample time: {lines:?}"
            );
        }
        w.finish().unwrap();
        live.daemon.shutdown().await;
    });
}

#[test]
fn status_says_plainly_when_no_daemon_runs() {
    let d = headingd::harness::TempDir::new("tools-none").unwrap();
    let out = headingd()
        .args(["status", "--socket"])
        .arg(d.0.join("nothing.sock"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("cannot connect") && err.contains("is headingd running?"),
        "{err}"
    );
}

#[test]
fn run_flags_for_location_and_nmea_are_checked_by_name() {
    for (args, key) in [
        (&["--lat", "-95", "--lon", "151.2"][..], "location.lat"),
        (&["--lat", "-33.87"][..], "location.lat, location.lon"),
        (&["--nmea-tcp", "localhost"][..], "output.nmea_tcp"),
    ] {
        let out = headingd()
            .args([
                "run",
                "--device",
                "/nonexistent/imu0",
                "--socket",
                "/nonexistent/s.sock",
            ])
            .args(args)
            .output()
            .unwrap();
        assert!(!out.status.success(), "accepted {args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(key), "{args:?}: {err}");
    }
}

#[test]
fn bench_throughput_prints_every_stage_for_both_estimators() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_headingd"))
        .args(["bench", "throughput", "--rounds", "1", "--scenario", "yaw"])
        .args(["--mode", "ahrs", "--mode", "vqf"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("| scenario | estimator | attitude mode | samples | decode | calibrate | attitude | encode | whole core | samples/s |"),
        "{text}"
    );
    for est in ["als", "rls"] {
        for mode in ["ahrs", "vqf"] {
            let row = text
                .lines()
                .find(|l| l.starts_with(&format!("| yaw | {est} | {mode} |")))
                .unwrap_or_else(|| panic!("no {est} {mode} row: {text}"));
            let cells: Vec<f64> = row
                .split('|')
                .map(str::trim)
                .filter_map(|c| c.parse().ok())
                .collect();
            // samples, four stages, the whole core, samples/s: all positive
            assert_eq!(cells.len(), 7, "{row}");
            assert!(cells.iter().all(|&v| v > 0.0), "{row}");
            assert_eq!(cells[0], 1200.0, "{row}");
        }
    }
    assert_eq!(text.lines().filter(|l| l.starts_with("| yaw |")).count(), 4);
}
