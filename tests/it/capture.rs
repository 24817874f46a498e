//! `[capture]`: the raw bytes a live daemon read, recorded to rotating files
//! that `headingd replay` turns back into the very records clients got.

use crate::support;

use headingd::capture::{recorder, CaptureConfig, Header};
use headingd_core::protocol::Protocol;
use headingd_lab::sim::{generate, Scenario};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// `headingd replay` with the scenario's configuration (field unit and
/// declination as the live daemon had them).
fn replay(files: &[PathBuf], sc: &Scenario) -> Vec<Value> {
    replay_with(files, sc, "")
}

/// The same with more configuration appended.
fn replay_with(files: &[PathBuf], sc: &Scenario, extra: &str) -> Vec<Value> {
    let dir = headingd::harness::TempDir::new("cap-cfg").unwrap();
    let cfg = dir.0.join("c.toml");
    std::fs::write(
        &cfg,
        format!(
            "[heading]\ndeclination_deg = {}\n[magnetometer]\nfield_strength = {}\n{extra}",
            sc.declination_deg(),
            sc.field_strength()
        ),
    )
    .unwrap();
    let out = crate::support::command(env!("CARGO_BIN_EXE_headingd"))
        .arg("replay")
        .arg("--config")
        .arg(&cfg)
        .args(files)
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
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

fn without(v: &Value, keys: &[&str]) -> Value {
    let mut v = v.clone();
    if let Some(o) = v.as_object_mut() {
        for k in keys {
            o.remove(*k);
        }
    }
    v
}

/// Runs `sc` in `protocol` through a daemon that captures into `dir`;
/// returns the ATT and CAL records its client got.
fn live_capture(
    sc: &Scenario,
    protocol: Protocol,
    dir: &Path,
    max_file_bytes: u64,
    max_files: u32,
) -> (Vec<Value>, Vec<Value>) {
    live_capture_with(
        sc,
        protocol,
        dir,
        max_file_bytes,
        max_files,
        headingd_core::attitude::AttitudeConfig::default().mode,
    )
}

fn live_capture_with(
    sc: &Scenario,
    protocol: Protocol,
    dir: &Path,
    max_file_bytes: u64,
    max_files: u32,
    mode: headingd_core::attitude::Mode,
) -> (Vec<Value>, Vec<Value>) {
    let sim = generate(sc, 1);
    support::runtime().block_on(async {
        let mut live = support::start(sc, "capture", |c| {
            c.core.protocol = headingd_core::protocol::ProtocolSetting::Fixed(protocol);
            c.core.attitude.mode = mode;
            c.capture = Some(CaptureConfig {
                dir: dir.to_path_buf(),
                max_file_bytes,
                max_files,
            });
        });
        let mut c = support::client(&live.cfg).await;
        let w = support::feed(&mut live.link, protocol, sc, &sim, 0.0);
        let got = support::collect(&mut c, sim.len()).await;
        w.finish().unwrap();
        // stopping the daemon ends the capture thread after its last write
        live.daemon.shutdown().await;
        got
    })
}

#[test]
fn a_live_capture_replays_to_the_same_records() {
    let sc = Scenario::tumble();
    let dir = headingd::harness::TempDir::new("cap-same").unwrap();
    let (att, cal) = live_capture(&sc, Protocol::Witmotion, &dir.0, 1 << 20, 8);
    let files = recorder::list(&dir.0).unwrap();
    assert_eq!(files.len(), 1, "{files:?}");
    let bytes = std::fs::read(&files[0]).unwrap();
    let (h, data) = Header::split(&bytes);
    let h = h.expect("a header");
    assert_eq!(h.protocol, "witmotion");
    assert_eq!(h.baud, Some(115_200));
    assert!(h.start.is_some() && h.device.ends_with("imu0"), "{h:?}");
    assert_eq!(data.len(), 2000 * 55, "every byte read, nothing else");
    // module time in the stream: the replay is the live run, record for record
    let replayed = replay(&files, &sc);
    let r_att: Vec<_> = replayed.iter().filter(|v| v["class"] == "ATT").collect();
    let r_cal: Vec<_> = replayed.iter().filter(|v| v["class"] == "CAL").collect();
    assert_eq!(r_att.len(), att.len());
    assert_eq!(r_cal.len(), cal.len());
    for (a, b) in att.iter().zip(r_att) {
        assert_eq!(without(a, &["device"]), without(b, &["device"]));
    }
    for (a, b) in cal.iter().zip(r_cal) {
        assert_eq!(without(a, &["device"]), without(b, &["device"]));
    }
}

#[test]
fn a_capture_without_module_time_replays_with_the_same_values() {
    // VectorNav sends no date: live records carry host time, the replay the
    // header's start plus n / rate. The calibration follows the clock (its
    // windows are seconds of sample time, and the live feed ran faster than
    // real time), so only what comes from the bytes alone is compared: the
    // measurements, and the attitude from the accelerometer (tilt mode: the
    // gyro-aided filter takes heading from the calibration, which follows
    // the clock).
    let sc = Scenario::tumble();
    let dir = headingd::harness::TempDir::new("cap-vn").unwrap();
    let tilt = headingd_core::attitude::Mode::Tilt;
    let (att, _) = live_capture_with(&sc, Protocol::Vectornav, &dir.0, 1 << 20, 8, tilt);
    let files = recorder::list(&dir.0).unwrap();
    let replayed = replay_with(&files, &sc, "[attitude]\nmode = \"tilt\"\n");
    let r_att: Vec<_> = replayed.iter().filter(|v| v["class"] == "ATT").collect();
    assert_eq!(r_att.len(), att.len());
    for (a, b) in att.iter().zip(&r_att) {
        for k in [
            "acc_x", "acc_y", "acc_z", "acc_len", "gyro_x", "gyro_y", "gyro_z", "pitch", "roll",
        ] {
            assert_eq!(a[k], b[k], "{k}");
            assert!(a[k].is_number(), "{k} missing");
        }
    }
    let (h, _) = Header::split(&std::fs::read(&files[0]).unwrap());
    let start = h.unwrap().start.unwrap();
    assert_eq!(r_att[10]["time"], start.add_secs(1.0).to_string());
}

#[test]
fn rotation_keeps_every_file_under_its_limit_and_the_newest_files() {
    let sc = Scenario::tumble();
    let dir = headingd::harness::TempDir::new("cap-rot").unwrap();
    let (att, _) = live_capture(&sc, Protocol::Witmotion, &dir.0, 8192, 3);
    let files = recorder::list(&dir.0).unwrap();
    assert_eq!(files.len(), 3, "{files:?}");
    let mut data = Vec::new();
    for f in &files {
        let b = std::fs::read(f).unwrap();
        assert!(b.len() <= 8192, "{} is {} bytes", f.display(), b.len());
        let (h, d) = Header::split(&b);
        assert!(h.is_some(), "{} has no header", f.display());
        data.extend_from_slice(d);
    }
    // the files kept are the end of the stream, contiguous
    let mut whole = Vec::new();
    for s in &generate(&sc, 1) {
        headingd_lab::sim::emit::encode(
            Protocol::Witmotion,
            s,
            true,
            &Default::default(),
            &mut whole,
        );
    }
    assert!(
        whole.ends_with(&data),
        "kept files are not the stream's end"
    );
    // and they replay: the samples they hold, ending with the last one
    let r: Vec<_> = replay(&files, &sc)
        .into_iter()
        .filter(|v| v["class"] == "ATT")
        .collect();
    assert!(
        r.len() >= data.len() / 55 - 1,
        "{} samples from {} bytes",
        r.len(),
        data.len()
    );
    assert_eq!(r.last().unwrap()["time"], att.last().unwrap()["time"]);
}

#[test]
fn sim_writes_each_protocol_and_replay_reads_it() {
    let d = headingd::harness::TempDir::new("cap-sim").unwrap();
    for p in Protocol::ALL {
        let f = d.0.join(format!("{}.bin", p.name()));
        let st = crate::support::command(env!("CARGO_BIN_EXE_headingd"))
            .args([
                "sim",
                "--scenario",
                "tumble",
                "--speed",
                "0",
                "--mounting",
                "y-forward,z-up",
            ])
            .args(["--protocol", p.name(), "--output"])
            .arg(&f)
            .status()
            .unwrap();
        assert!(st.success());
        let cfg = d.0.join("m.toml");
        std::fs::write(
            &cfg,
            "[device]\nprotocol = \"auto\"\nmounting = \"y-forward,z-up\"\n[attitude]\nmode = \"tilt\"\n",
        )
        .unwrap();
        let out = crate::support::command(env!("CARGO_BIN_EXE_headingd"))
            .args(["replay", "--config"])
            .arg(&cfg)
            .arg(&f)
            .output()
            .unwrap();
        assert!(out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(&format!("protocol {}", p.name())), "{err}");
        let text = String::from_utf8(out.stdout).unwrap();
        let att: Vec<Value> = text
            .lines()
            .map(|l| serde_json::from_str::<Value>(l).unwrap())
            .filter(|v| v["class"] == "ATT")
            .collect();
        assert_eq!(att.len(), 2000, "{p:?}");
        // mounted module, mounting configured: the body's attitude
        let truth = generate(&Scenario::tumble(), 1);
        for (a, s) in att.iter().zip(&truth).step_by(97) {
            let pitch = a["pitch"].as_f64().unwrap();
            assert!(
                (pitch - s.pitch_deg).abs() < 0.1,
                "{p:?} pitch {pitch} vs {}",
                s.pitch_deg
            );
        }
    }
}

#[test]
fn a_capture_that_cannot_be_written_costs_the_clients_nothing() {
    // the directory would have to be made under a regular file: ENOTDIR,
    // even for root
    let d = headingd::harness::TempDir::new("cap-bad").unwrap();
    let file = d.0.join("not-a-dir");
    std::fs::write(&file, b"x").unwrap();
    let sc = Scenario::tumble();
    let (att, _) = live_capture(&sc, Protocol::Witmotion, &file.join("capture"), 1 << 20, 8);
    assert_eq!(att.len(), generate(&sc, 1).len());
    assert!(!file.join("capture").exists());
}
