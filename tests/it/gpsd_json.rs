//! gpsd's own clients read headingd's `[output] gpsd_tcp`: `gpspipe -w`
//! (gpsd-clients) and python-gps (`gps.gps(port=...)`, python3-gps), both
//! started by the test against the real daemon on a pty. What they report
//! must be what the Unix socket served, record for record. Skipped, saying
//! so, when the program is not installed (`.ci/run` installs both).

use crate::support;
use crate::support::Kid;
use headingd_core::protocol::Protocol;
use headingd_lab::sim::{generate, Scenario};
use serde_json::Value;
use std::collections::HashMap;
use std::process::{Command, Stdio};
use std::sync::atomic::Ordering;
use std::time::Duration;
use tokio::io::{AsyncBufReadExt, AsyncWriteExt, BufReader};

fn runs(cmd: &str, args: &[&str]) -> bool {
    Command::new(cmd)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// A python with the `gps` module (Debian's python3-gps is for /usr/bin/python3).
fn python_gps() -> Option<&'static str> {
    ["/usr/bin/python3", "python3"]
        .into_iter()
        .find(|p| runs(p, &["-c", "import gps"]))
}

/// Every ATT the Unix socket serves, by time, until the daemon closes it.
async fn socket_atts(
    cfg: &headingd::config::Config,
) -> tokio::task::JoinHandle<HashMap<String, Value>> {
    let mut c = support::client(cfg).await;
    tokio::spawn(async move {
        let mut by_time = HashMap::new();
        while let Ok(Some(v)) = c.next(Duration::from_secs(60)).await {
            if v["class"] == "ATT" {
                by_time.insert(v["time"].as_str().unwrap().to_string(), v);
            }
        }
        by_time
    })
}

fn tweak(c: &mut headingd::config::Config) {
    c.outputs.gpsd_tcp = Some("127.0.0.1:0".parse().unwrap());
}

/// `got` (from a gpsd client) carries the socket's ATT of the same time.
fn assert_same_att(got: &Value, ours: &HashMap<String, Value>) {
    let t = got["time"].as_str().expect("ATT.time");
    let o = ours
        .get(t)
        .unwrap_or_else(|| panic!("ATT at {t} was never served on the socket"));
    for k in ["heading", "mheading", "pitch", "roll"] {
        let (a, b) = (support::f(got, k), support::f(o, k));
        assert!(b.is_none() || a.is_some(), "{k} missing from {got}");
        assert!(
            a.zip(b).is_none_or(|(a, b)| (a - b).abs() < 1e-9),
            "{k}: {a:?} against the socket's {b:?}"
        );
    }
}

#[test]
fn gpspipe_reads_version_devices_watch_then_att() {
    let _quiet = crate::support::counted_process();
    if !runs("gpspipe", &["-V"]) {
        println!("SKIPPED gpspipe_reads_version_devices_watch_then_att: gpspipe is not installed (apt-get install gpsd-clients)");
        return;
    }
    let sc = Scenario::tumble();
    let sim = generate(&sc, 1);
    support::runtime().block_on(async {
        let mut live = support::start(&sc, "gpspipe", tweak);
        let gpsd = live.daemon.gpsd.as_ref().unwrap();
        let (addr, stats) = (gpsd.addr, gpsd.stats.clone());
        let ours = socket_atts(&live.cfg).await;
        let mut pipe = Kid::spawn(Command::new("gpspipe").args([
            "-w",
            "-n",
            "150",
            &format!("127.0.0.1:{}", addr.port()),
        ]));
        support::until(Duration::from_secs(10), "gpspipe to connect", || {
            stats.clients.load(Ordering::Relaxed) == 1
        })
        .await;
        let w = support::feed(&mut live.link, Protocol::Witmotion, &sc, &sim, 20.0);
        let mut got = Vec::new();
        while let Some(l) = pipe.line(Duration::from_secs(30)).await {
            got.push(serde_json::from_str::<Value>(&l).unwrap_or_else(|e| panic!("{e}: {l}")));
        }
        w.finish().unwrap();
        live.daemon.shutdown().await;
        let ours = ours.await.unwrap();
        assert_eq!(got.len(), 150, "gpspipe -n 150 printed {} lines", got.len());
        let classes: Vec<&str> = got.iter().map(|v| v["class"].as_str().unwrap()).collect();
        assert_eq!(
            &classes[..3],
            ["VERSION", "DEVICES", "WATCH"],
            "{classes:?}"
        );
        assert_eq!(
            got[1]["devices"][0]["path"].as_str(),
            Some(&*live.cfg.core.device)
        );
        assert_eq!(got[2]["enable"], true);
        let atts: Vec<&Value> = got.iter().filter(|v| v["class"] == "ATT").collect();
        assert!(atts.len() >= 100, "{classes:?}");
        for a in &atts {
            assert_same_att(a, &ours);
        }
        let headed = atts.iter().filter(|a| a["heading"].is_number()).count();
        assert!(
            headed >= 50,
            "only {headed} of {} ATT with a heading",
            atts.len()
        );
        println!(
            "gpspipe -w: {} lines, {} ATT equal to the socket's, {headed} with a heading",
            got.len(),
            atts.len(),
        );
    });
}

const PY_CLIENT: &str = r#"
import gps, json, sys
s = gps.gps(host="127.0.0.1", port=int(sys.argv[1]), mode=gps.WATCH_ENABLE | gps.WATCH_JSON)
n = 0
for r in s:
    if r["class"] == "VERSION":
        print(json.dumps({"class": "VERSION", "release": r["release"]}), flush=True)
    if r["class"] == "ATT":
        print(json.dumps({"class": "ATT", "time": r["time"], "heading": r.get("heading"),
                          "mheading": r.get("mheading"), "pitch": r["pitch"], "roll": r["roll"]}), flush=True)
        n += r.get("heading") is not None
        if n == 30:
            break
"#;

#[test]
fn python_gps_reads_att_heading_pitch_roll() {
    let _quiet = crate::support::counted_process();
    let Some(python) = python_gps() else {
        println!("SKIPPED python_gps_reads_att_heading_pitch_roll: python3-gps is not installed (apt-get install python3-gps)");
        return;
    };
    let sc = Scenario::tumble();
    let sim = generate(&sc, 2);
    support::runtime().block_on(async {
        let mut live = support::start(&sc, "pygps", tweak);
        let gpsd = live.daemon.gpsd.as_ref().unwrap();
        let (addr, stats) = (gpsd.addr, gpsd.stats.clone());
        let ours = socket_atts(&live.cfg).await;
        let mut py = Kid::spawn(Command::new(python).args([
            "-c",
            PY_CLIENT,
            &addr.port().to_string(),
        ]));
        support::until(Duration::from_secs(10), "python-gps to connect", || {
            stats.clients.load(Ordering::Relaxed) == 1
        })
        .await;
        let w = support::feed(&mut live.link, Protocol::Witmotion, &sc, &sim, 20.0);
        let mut got = Vec::new();
        while let Some(l) = py.line(Duration::from_secs(30)).await {
            got.push(serde_json::from_str::<Value>(&l).unwrap_or_else(|e| panic!("{e}: {l}")));
        }
        w.finish().unwrap();
        live.daemon.shutdown().await;
        let ours = ours.await.unwrap();
        assert_eq!(got[0]["release"], env!("CARGO_PKG_VERSION"), "python-gps read VERSION");
        let atts = &got[1..];
        for a in atts {
            assert_same_att(a, &ours);
        }
        let headed: Vec<&Value> = atts.iter().filter(|a| a["heading"].is_number()).collect();
        assert_eq!(headed.len(), 30, "python-gps unpacked {} ATT with a heading", headed.len());
        println!(
            "python-gps: {} ATT equal to the socket's, 30 with heading; first heading, pitch, roll {} {} {}",
            atts.len(), headed[0]["heading"], headed[0]["pitch"], headed[0]["roll"]
        );
    });
}

/// The protocol by hand: CRLF on every line, nothing before `?WATCH` but
/// `VERSION`, `?POLL;` and `?DEVICES;` answered, garbage refused.
#[test]
fn requests_are_answered_and_every_line_ends_in_crlf() {
    let _quiet = crate::support::counted_process();
    let sc = Scenario::tumble();
    let sim = generate(&sc, 3);
    support::runtime().block_on(async {
        let mut live = support::start(&sc, "gpsdproto", tweak);
        let addr = live.daemon.gpsd.as_ref().unwrap().addr;
        let s = tokio::net::TcpStream::connect(addr).await.unwrap();
        let (rd, mut wr) = s.into_split();
        let mut rd = BufReader::new(rd);
        assert_eq!(next(&mut rd).await["class"], "VERSION");
        let w = support::feed(&mut live.link, Protocol::Witmotion, &sc, &sim, 20.0);
        // not watching: the next line is the answer, not a record
        wr.write_all(b"?DEVICES;").await.unwrap();
        let d = next(&mut rd).await;
        assert_eq!(d["class"], "DEVICES", "{d}");
        wr.write_all(b"?WATCH={\"enable\":true,\"json\":true}\n")
            .await
            .unwrap();
        assert_eq!(next(&mut rd).await["class"], "DEVICES");
        assert_eq!(next(&mut rd).await["class"], "WATCH");
        let mut classes = HashMap::new();
        while classes.get("ATT").copied().unwrap_or(0) < 20 {
            let v = next(&mut rd).await;
            *classes
                .entry(v["class"].as_str().unwrap().to_string())
                .or_insert(0) += 1;
        }
        assert!(
            classes.contains_key("STATUS") && classes.contains_key("CAL"),
            "{classes:?}"
        );
        wr.write_all(b"?WATCH={\"enable\":false};?POLL;\r\n")
            .await
            .unwrap();
        // records already in flight may precede the answers
        let poll = loop {
            let v = next(&mut rd).await;
            if v["class"] == "POLL" {
                break v;
            }
            assert!(
                matches!(
                    v["class"].as_str(),
                    Some("ATT" | "CAL" | "STATUS" | "DEVICES" | "WATCH")
                ),
                "{v}"
            );
        };
        assert_eq!(poll["active"], 1);
        let att = &poll["att"][0];
        assert_eq!(att["class"], "ATT", "{poll}");
        assert!(support::f(att, "pitch").is_some(), "{poll}");
        wr.write_all(b"?NONSENSE;").await.unwrap();
        let e = next(&mut rd).await;
        assert_eq!(e["class"], "ERROR", "{e}");
        wr.write_all(&[0x55, 0x51, 0x00, 0xff]).await.unwrap();
        assert_eq!(next(&mut rd).await["class"], "ERROR");
        w.finish().unwrap();
        live.daemon.shutdown().await;
    });
}

async fn next(rd: &mut BufReader<tokio::net::tcp::OwnedReadHalf>) -> Value {
    let mut l = String::new();
    tokio::time::timeout(Duration::from_secs(20), rd.read_line(&mut l))
        .await
        .expect("a line in time")
        .unwrap();
    assert!(l.ends_with("}\r\n"), "not CRLF-terminated JSON: {l:?}");
    serde_json::from_str(&l).unwrap()
}
