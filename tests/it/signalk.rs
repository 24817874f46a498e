//! `[output.signalk]` against a real Signal K server (`signalk-server` from
//! npm) started by the test with a "Signal K over UDP" data connection:
//! the values its REST API reports under `vessels/self/navigation` are the
//! socket's last records, in radians. Skipped, saying so, when
//! signalk-server is not installed (`.ci/run` installs it with npm; or point
//! HEADINGD_SIGNALK_SERVER at one).

use crate::support::{self, Kid};
use headingd::config::outputs::SignalkOutput;
use headingd::harness::TempDir;
use headingd_core::protocol::Protocol;
use headingd_lab::sim::{generate, Scenario};
use serde_json::Value;
use std::path::PathBuf;
use std::process::Command;
use std::time::Duration;
use tokio::io::{AsyncReadExt, AsyncWriteExt};

fn signalk_server() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("HEADINGD_SIGNALK_SERVER") {
        return Some(p.into());
    }
    std::env::split_paths(&std::env::var_os("PATH")?)
        .map(|d| d.join("signalk-server"))
        .find(|p| p.is_file())
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

fn free_udp_port() -> u16 {
    std::net::UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// GET `path` from the server's HTTP port; the JSON body.
async fn get(port: u16, path: &str) -> Value {
    let mut s = tokio::net::TcpStream::connect(("127.0.0.1", port))
        .await
        .unwrap();
    s.write_all(format!("GET {path} HTTP/1.0\r\nHost: localhost\r\n\r\n").as_bytes())
        .await
        .unwrap();
    let mut buf = Vec::new();
    tokio::time::timeout(Duration::from_secs(10), s.read_to_end(&mut buf))
        .await
        .expect("an HTTP answer in time")
        .unwrap();
    let text = String::from_utf8_lossy(&buf);
    let body = text.split_once("\r\n\r\n").map_or("", |b| b.1);
    serde_json::from_str(body).unwrap_or(Value::Null)
}

fn close(a: Option<f64>, b: Option<f64>, what: &str) {
    let (a, b) = (a.unwrap_or_else(|| panic!("{what}: no value")), b.unwrap());
    assert!(
        (a - b).abs() < 1e-9,
        "{what}: server {a} against the socket's {b}"
    );
}

#[test]
fn signalk_server_shows_our_heading_attitude_and_rate_of_turn() {
    let _quiet = crate::support::counted_process();
    let Some(server) = signalk_server() else {
        println!("SKIPPED signalk_server_shows_our_heading_attitude_and_rate_of_turn: signalk-server is not installed (npm install -g signalk-server)");
        return;
    };
    let d = TempDir::new("signalk").unwrap();
    let (http, udp) = (free_port(), free_udp_port());
    std::fs::write(
        d.0.join("settings.json"),
        serde_json::json!({
            "interfaces": {"tcp": false, "nmea-tcp": false, "appstore": false, "plugins": false},
            "mdns": false,
            "ssl": false,
            "pipedProviders": [{
                "id": "headingd", "enabled": true,
                "pipeElements": [{"type": "providers/simple", "options": {
                    "logging": false, "type": "SignalK",
                    "subOptions": {"type": "udp", "port": udp}
                }}]
            }]
        })
        .to_string(),
    )
    .unwrap();
    let mut sk = Kid::spawn(
        Command::new(&server)
            .arg("-c")
            .arg(&d.0)
            .env("PORT", http.to_string())
            .env("HOME", &d.0),
    );
    let mut sc = Scenario::tumble();
    sc.duration_s = 60.0;
    let sim = generate(&sc, 1);
    support::runtime().block_on(async {
        loop {
            let l = sk.line(Duration::from_secs(60)).await.expect("signalk-server running");
            if l.contains("signalk-server running at") {
                break;
            }
        }
        let mut live = support::start(&sc, "signalk", |c| {
            c.outputs.signalk = Some(SignalkOutput {
                udp: format!("127.0.0.1:{udp}").parse().unwrap(),
                source: "headingd".into(),
                rate_hz: sc.rate_hz,
            })
        });
        let mut c = support::client(&live.cfg).await;
        let w = support::feed(&mut live.link, Protocol::Witmotion, &sc, &sim, 20.0);
        let (att, _) = support::collect(&mut c, sim.len()).await;
        w.finish().unwrap();
        let last = att.last().unwrap();
        let last_n = att
            .iter()
            .rev()
            .find(|a| a["mag_st"] == "N" && a["heading"].is_number())
            .expect("a trusted heading within the run");
        // the server has taken in the last delta once its attitude carries
        // the last record's time
        let deadline = tokio::time::Instant::now() + Duration::from_secs(20);
        let nav = loop {
            let nav = get(http, "/signalk/v1/api/vessels/self/navigation").await;
            if nav["attitude"]["timestamp"] == last["time"] {
                break nav;
            }
            assert!(
                tokio::time::Instant::now() < deadline,
                "the server never showed the last record ({}): {nav}",
                last["time"]
            );
            tokio::time::sleep(Duration::from_millis(100)).await;
        };
        live.daemon.shutdown().await;
        let rad = |v: &Value, k: &str| support::f(v, k).map(f64::to_radians);
        let val = |p: &str| nav[p]["value"].as_f64();
        assert_eq!(nav["headingMagnetic"]["timestamp"], last_n["time"], "{nav}");
        close(val("headingMagnetic"), rad(last_n, "mheading"), "headingMagnetic");
        close(val("headingTrue"), rad(last_n, "heading"), "headingTrue");
        let a = &nav["attitude"]["value"];
        close(a["roll"].as_f64(), rad(last, "roll"), "attitude.roll");
        close(a["pitch"].as_f64(), rad(last, "pitch"), "attitude.pitch");
        if last["mag_st"] == "N" {
            close(a["yaw"].as_f64(), rad(last, "heading"), "attitude.yaw");
        }
        let last_rot = att.iter().rev().find(|a| a["rot"].is_number()).unwrap();
        assert_eq!(nav["rateOfTurn"]["timestamp"], last_rot["time"]);
        close(
            val("rateOfTurn"),
            support::f(last_rot, "rot").map(|r| (r / 60.0).to_radians()),
            "rateOfTurn",
        );
        let src = nav["headingMagnetic"]["$source"].as_str().unwrap_or("");
        assert!(src.contains("headingd"), "$source {src:?}");
        println!(
            "signalk-server: headingMagnetic {:.5} rad, headingTrue {:.5} rad, attitude {}, rateOfTurn {:.5} rad/s, $source {src}: the socket's values",
            val("headingMagnetic").unwrap(),
            val("headingTrue").unwrap(),
            a,
            val("rateOfTurn").unwrap()
        );
    });
}
