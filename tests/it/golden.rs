//! Golden captures: small real captures (made by a live daemon with
//! `[capture] dir`, see `make_golden_captures`) in `tests/data/*.hdc`,
//! replayed with `headingd replay` and compared record for record with
//! `tests/data/*.expected.ndjson`. The `device` field is filtered (it names
//! the capturing machine's pty); everything else, times included, is
//! deterministic.
//!
//! When a change of the core is meant to change the records (a new
//! estimator, a new field), rebuild the expected files and review the diff:
//!
//! ```sh
//! HEADINGD_BLESS=1 cargo test --release golden
//! git diff --stat tests/data
//! ```
//! To record the captures themselves again (rarely: they are inputs):
//! `cargo test --release --test golden -- --ignored make_golden_captures`.

use crate::support;

use headingd::capture::{recorder, CaptureConfig};
use headingd_core::protocol::{Protocol, ProtocolSetting};
use headingd_lab::sim::{emit, generate, Scenario};
use serde_json::Value;
use std::path::{Path, PathBuf};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data");

/// Name, protocol as configured when capturing, the module's protocol,
/// seconds of the tumble scenario, garbage between cycles.
const CAPTURES: &[(&str, ProtocolSetting, Protocol, f64, bool)] = &[
    (
        "witmotion-tumble",
        ProtocolSetting::Fixed(Protocol::Witmotion),
        Protocol::Witmotion,
        40.0,
        false,
    ),
    (
        "witmotion-noisy",
        ProtocolSetting::Fixed(Protocol::Witmotion),
        Protocol::Witmotion,
        15.0,
        true,
    ),
    (
        "vectornav-tumble",
        ProtocolSetting::Fixed(Protocol::Vectornav),
        Protocol::Vectornav,
        20.0,
        false,
    ),
    (
        "hipnuc-auto",
        ProtocolSetting::Auto,
        Protocol::Hipnuc,
        20.0,
        false,
    ),
];

fn path(name: &str, ext: &str) -> PathBuf {
    Path::new(DATA).join(format!("{name}.{ext}"))
}

/// The replay's records, `device` removed, one JSON value per line.
fn replay(name: &str) -> Vec<Value> {
    let out = crate::support::command(env!("CARGO_BIN_EXE_headingd"))
        .args(["replay", "--config"])
        .arg(path("golden", "toml"))
        .arg(path(name, "hdc"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| {
            let mut v: Value = serde_json::from_str(l).unwrap();
            v.as_object_mut().unwrap().remove("device");
            v
        })
        .collect()
}

#[test]
fn golden_captures_replay_to_their_expected_records() {
    let bless = std::env::var_os("HEADINGD_BLESS").is_some_and(|v| v == "1");
    for (name, ..) in CAPTURES {
        let got = replay(name);
        assert!(got.iter().any(|v| v["class"] == "ATT"), "{name}: no ATT");
        let expected = path(name, "expected.ndjson");
        if bless {
            let text: String = got.iter().map(|v| format!("{v}\n")).collect();
            std::fs::write(&expected, text).unwrap();
            println!("blessed {}", expected.display());
            continue;
        }
        let want: Vec<Value> = std::fs::read_to_string(&expected)
            .unwrap_or_else(|e| panic!("{}: {e} (HEADINGD_BLESS=1 creates it)", expected.display()))
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        if let Some(i) = (0..got.len().max(want.len())).find(|&i| got.get(i) != want.get(i)) {
            panic!(
                "{name}: record {i} differs from {}\n  expected {}\n  got      {}\nIf the change is intended: HEADINGD_BLESS=1 cargo test --release golden, then review git diff tests/data",
                expected.display(),
                want.get(i).map_or("(none)".into(), Value::to_string),
                got.get(i).map_or("(none)".into(), Value::to_string),
            );
        }
    }
}

#[test]
fn golden_captures_are_what_they_say() {
    // the inputs themselves: headers, protocols, and the noisy one is noisy
    for (name, setting, module, ..) in CAPTURES {
        let bytes = std::fs::read(path(name, "hdc")).unwrap();
        let (h, data) = headingd::capture::Header::split(&bytes);
        let h = h.unwrap_or_else(|| panic!("{name}: no capture header"));
        assert_eq!(h.protocol, setting.name(), "{name}");
        let mut d = headingd_core::protocol::ModuleDecoder::new(*setting, Default::default());
        let mut out = Vec::new();
        d.push(data, headingd_core::time::Timestamp(0), &mut out);
        assert_eq!(d.protocol(), Some(*module), "{name}");
        let dropped = d.counters().dropped_bytes();
        if name.contains("noisy") {
            assert!(dropped > 300, "{name}: only {dropped} bad bytes");
        } else {
            assert_eq!(dropped, 0, "{name}");
        }
    }
}

#[test]
#[ignore = "records tests/data/*.hdc again; run by hand"]
fn make_golden_captures() {
    for (name, setting, module, secs, noisy) in CAPTURES {
        let mut sc = Scenario::tumble();
        sc.duration_s = *secs;
        let sim = generate(&sc, 7);
        let dir = headingd::harness::TempDir::new("golden").unwrap();
        let mut cycles = emit::encode_cycles_as(*module, &sc, &sim, &Default::default());
        if *noisy {
            // line noise: a burst of random bytes after every fifth cycle
            let mut x = 0x2545_F491_4F6C_DD1Du64;
            for (i, c) in cycles.iter_mut().enumerate().filter(|(i, _)| i % 5 == 4) {
                for _ in 0..(7 + i % 23) {
                    x ^= x << 13;
                    x ^= x >> 7;
                    x ^= x << 17;
                    c.1.push((x >> 32) as u8);
                }
            }
        }
        support::runtime().block_on(async {
            let mut live = support::start(&sc, "golden", |c| {
                c.core.protocol = *setting;
                c.capture = Some(CaptureConfig {
                    dir: dir.0.clone(),
                    max_file_bytes: 1 << 20,
                    max_files: 1,
                });
            });
            let mut c = support::client(&live.cfg).await;
            let w = headingd::harness::Writer::start(&mut live.link, cycles, 0.0).unwrap();
            support::collect(&mut c, sim.len() - 1).await;
            w.finish().unwrap();
            live.daemon.shutdown().await;
        });
        let files = recorder::list(&dir.0).unwrap();
        assert_eq!(files.len(), 1);
        std::fs::copy(&files[0], path(name, "hdc")).unwrap();
        println!("recorded {}", path(name, "hdc").display());
    }
}
