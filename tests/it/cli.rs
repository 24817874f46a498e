//! The binary as users and scripts run it.

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

fn headingd() -> Command {
    crate::support::command(env!("CARGO_BIN_EXE_headingd"))
}

fn tmp(tag: &str) -> headingd::harness::TempDir {
    headingd::harness::TempDir::new(tag).unwrap()
}

#[test]
fn a_bad_config_is_refused_naming_the_key() {
    let d = tmp("cli-config");
    for (text, key) in [
        ("[device]\nbaudrate = 9600\n", "baudrate"),
        ("[device]\nbaud = \"fast\"\n", "baud"),
        (
            "[magnetometer.rls]\nforgetting = 2.0\n",
            "magnetometer.rls.forgetting",
        ),
    ] {
        let f = d.0.join("bad.toml");
        std::fs::write(&f, text).unwrap();
        let out = headingd()
            .args(["run", "--config"])
            .arg(&f)
            .output()
            .unwrap();
        assert!(!out.status.success(), "accepted: {text}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(key), "message does not name {key}: {err}");
    }
}

#[test]
fn a_wrong_type_or_unknown_key_names_its_dotted_key_and_line() {
    let d = tmp("cli-config-type");
    for (text, want) in [
        (
            "# c\n[magnetometer]\nfield_strength = \"abc\"\n",
            "line 3: magnetometer.field_strength: invalid type",
        ),
        (
            "[output]\nsocket = \"/tmp/x.sock\"\nbatch_ms = [1]\n",
            "line 3: output.batch_ms: invalid type",
        ),
        (
            "[magnetometer.rls]\nforgeting = 0.99\n",
            "line 2: magnetometer.rls.forgeting: unknown field",
        ),
    ] {
        let f = d.0.join("bad.toml");
        std::fs::write(&f, text).unwrap();
        let out = headingd().arg("check-config").arg(&f).output().unwrap();
        assert!(!out.status.success(), "accepted: {text}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(want), "{text:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
    }
}

#[test]
fn sim_to_file_then_replay_gives_one_att_per_sample() {
    let d = tmp("cli-replay");
    let bin = d.0.join("paper.bin");
    let truth = d.0.join("paper.truth");
    let st = headingd()
        .args(["sim", "--scenario", "tumble", "--speed", "0", "--output"])
        .arg(&bin)
        .arg("--truth")
        .arg(&truth)
        .status()
        .unwrap();
    assert!(st.success());
    assert_eq!(std::fs::metadata(&bin).unwrap().len(), 2000 * 55);
    let out = headingd().arg("replay").arg(&bin).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let truth = std::fs::read_to_string(&truth).unwrap();
    let att: Vec<serde_json::Value> = text
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .filter(|v| v["class"] == "ATT")
        .collect();
    let truth: Vec<serde_json::Value> = truth
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(att.len(), truth.len());
    for (a, t) in att.iter().zip(&truth) {
        assert_eq!(a["time"], t["time"]);
    }
    // the last sample is calibrated and close to the truth
    let (a, t) = (att.last().unwrap(), truth.last().unwrap());
    let e = headingd_core::geometry::angle_diff_deg(
        a["mheading"].as_f64().unwrap(),
        t["mheading"].as_f64().unwrap(),
    );
    assert!(e.abs() < 1.5, "final error {e}");
    assert_eq!(a["mag_st"], "N");
}

#[test]
fn demo_runs_and_prints_the_papers_table() {
    let out = headingd().args(["demo", "--speed", "0"]).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("Table 2"), "{text}");
    assert!(
        text.contains("2000 ATT for 2000 samples (0 unmatched)"),
        "{text}"
    );
}

#[test]
fn daemon_binary_serves_a_pty_and_stops_cleanly_on_sigterm() {
    let d = tmp("cli-run");
    let mut link = headingd_lab::sim::link::PtyLink::open(Some(&d.0.join("imu0"))).unwrap();
    let sock = d.0.join("s.sock");
    let state = d.0.join("calibration.json");
    let child = headingd()
        .args(["run", "--device"])
        .arg(link.path())
        .arg("--socket")
        .arg(&sock)
        .arg("--state-file")
        .arg(&state)
        .args(["--baud", "115200"])
        .env("RUST_LOG", "info")
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut child = crate::support::KillOnDrop(child);
    // Wait for the daemon to say it serves (a message, not a sleep).
    let mut err = BufReader::new(child.stderr.take().unwrap());
    let mut line = String::new();
    loop {
        line.clear();
        assert!(
            err.read_line(&mut line).unwrap() > 0,
            "daemon exited before serving"
        );
        if line.contains("headingd serving") {
            break;
        }
    }
    let sc = headingd_lab::sim::Scenario::tumble();
    let sim = headingd_lab::sim::generate(&sc, 1);
    let n_feed = 400;
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    rt.block_on(async {
        let mut c = headingd::client::Client::connect(&sock).await.unwrap();
        let v = c
            .next(std::time::Duration::from_secs(5))
            .await
            .unwrap()
            .unwrap();
        assert_eq!(v["class"], "VERSION");
        let scales = headingd_core::protocol::witmotion::Scales::default();
        let cycles = headingd::harness::encode_cycles(&sc, &sim[..n_feed], &scales);
        let w = headingd::harness::Writer::start(&mut link, cycles, 0.0).unwrap();
        // every ATT is one of the fed samples, in order, up to the last one;
        // a cycle cut by a scheduling stall on a loaded machine may be
        // dropped (that is the stale rule), so the count has a margin
        let times: Vec<String> = sim[..n_feed].iter().map(|s| s.time.to_string()).collect();
        let (mut next, mut got) = (0, 0);
        while next < n_feed {
            let v = c
                .next(std::time::Duration::from_secs(10))
                .await
                .unwrap()
                .unwrap();
            if v["class"] == "ATT" {
                let at = times[next..]
                    .iter()
                    .position(|t| v["time"] == t.as_str())
                    .unwrap_or_else(|| panic!("ATT out of order or unknown: {v}"));
                next += at + 1;
                got += 1;
            }
        }
        assert!(got >= n_feed * 9 / 10, "{got} of {n_feed} ATT records");
        w.finish().unwrap();
    });
    // SIGTERM: exit 0, socket removed, calibration saved
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    let st = child.wait().unwrap();
    assert!(st.success(), "exit status {st:?}");
    assert!(!sock.exists());
    let out = headingd()
        .args(["calibration", "show", "--state-file"])
        .arg(&state)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("estimator        als") && text.contains("learned"),
        "{text}"
    );
    let out = headingd()
        .args(["calibration", "reset", "--state-file"])
        .arg(&state)
        .output()
        .unwrap();
    assert!(out.status.success());
    assert!(!state.exists());
    let out = headingd()
        .args(["calibration", "show", "--state-file"])
        .arg(&state)
        .output()
        .unwrap();
    assert!(!out.status.success(), "show without a file must fail");
}

#[test]
fn sigkill_during_saves_never_leaves_a_broken_state_file() {
    use std::io::Read;
    let d = tmp("cli-kill");
    let state = d.0.join("calibration.json");
    let mut rng = headingd_core::rng::Rng::new(42);
    let mut seen = std::collections::HashSet::new();
    for round in 0..100 {
        let _ = std::fs::remove_file(&state);
        let child = headingd()
            .args(["calibration", "save-loop", "--state-file"])
            .arg(&state)
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        let mut child = crate::support::KillOnDrop(child);
        // wait until one save is whole (a message), then kill it at a random
        // moment within the next 20 ms: the randomness is the point here
        let mut out = BufReader::new(child.stdout.take().unwrap());
        let mut line = String::new();
        line.clear();
        out.read_line(&mut line).unwrap();
        let versions: Vec<u64> = line
            .strip_prefix("saving ")
            .unwrap_or_else(|| panic!("round {round}: {line:?}"))
            .split_whitespace()
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(versions.len(), 2, "round {round}: {line:?}");
        let mut reported = Vec::new();
        line.clear();
        out.read_line(&mut line).unwrap();
        reported.push(line.clone());
        std::thread::sleep(std::time::Duration::from_micros(
            (rng.uniform() * 20_000.0) as u64,
        ));
        unsafe { libc::kill(child.id() as i32, libc::SIGKILL) };
        child.wait().unwrap();
        let mut rest = String::new();
        out.read_to_string(&mut rest).unwrap();
        reported.extend(rest.lines().map(|l| format!("{l}\n")));
        let learned: Vec<u64> = reported
            .iter()
            .filter_map(|l| l.strip_prefix("saved ")?.trim().parse().ok())
            .collect();
        assert_eq!(learned.len(), reported.len(), "round {round}: {reported:?}");
        // whatever moment it died at, the file is one whole state: the last
        // save it reported, or the next one (renamed, not yet reported)
        let text = std::fs::read(&state).unwrap_or_else(|e| panic!("round {round}: {e}"));
        let st: headingd_core::calib::state::CalState = serde_json::from_slice(&text)
            .unwrap_or_else(|e| panic!("round {round}: corrupt state file: {e}"));
        let last = *learned.last().unwrap();
        let other = if last == versions[0] {
            versions[1]
        } else {
            versions[0]
        };
        assert!(
            st.counters.learned == last || st.counters.learned == other,
            "round {round}: last reported save {last}, the file holds {}",
            st.counters.learned
        );
        seen.insert(st.counters.learned);
    }
    // both versions were caught at some point (the kills did land mid-loop)
    assert_eq!(seen.len(), 2, "only saw {seen:?}");
}

#[test]
fn a_calibration_from_another_tool_is_imported_and_exported_as_toml() {
    let d = tmp("cli-import");
    let file = d.0.join("motioncal.toml");
    std::fs::write(
        &file,
        "M = [[0.02, 0.001, 0.0], [0.001, 0.021, 0.0], [0.0, 0.0, 0.019]]\nH0 = [120.5, -40.0, 7.25]\n",
    )
    .unwrap();
    let state = d.0.join("state.json");
    let out = headingd()
        .args(["calibration", "import"])
        .arg(&file)
        .arg("--state-file")
        .arg(&state)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = headingd()
        .args(["calibration", "export", "--state-file"])
        .arg(&state)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(out.status.success(), "{text}");
    // what is exported reads back as the same table
    let v: toml::Value = toml::from_str(&text).unwrap();
    let fixed = &v["magnetometer"]["fixed"];
    assert_eq!(fixed["H0"][0].as_float(), Some(120.5), "{text}");
    assert_eq!(fixed["M"][1][1].as_float(), Some(0.021), "{text}");
    // a matrix that is not invertible is refused
    std::fs::write(
        &file,
        "M = [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]\nH0 = [0.0, 0.0, 0.0]\n",
    )
    .unwrap();
    let out = headingd()
        .args(["calibration", "import"])
        .arg(&file)
        .arg("--state-file")
        .arg(&state)
        .output()
        .unwrap();
    assert!(!out.status.success());
}
