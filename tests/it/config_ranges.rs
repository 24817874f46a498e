//! Every numeric key has a range: out-of-range values (NaN, infinities,
//! negatives, absurd magnitudes) are refused by `check-config` with the key
//! and its line, never with a panic; a SIGHUP with such a file keeps the
//! running daemon and its configuration.

use crate::service::{config, Daemon};
use headingd::config::Overrides;
use headingd::harness::TempDir;
use std::process::Command;

/// The values the daemon used to panic on or accept although meaningless:
/// (file text, key named in the message, its line).
const BAD: &[(&str, &str, usize)] = &[
    (
        "[calibration]\nsave_interval_s = -1\n",
        "calibration.save_interval_s",
        2,
    ),
    (
        "[calibration]\nsave_interval_s = nan\n",
        "calibration.save_interval_s",
        2,
    ),
    (
        "[calibration]\nsave_interval_s = 1e300\n",
        "calibration.save_interval_s",
        2,
    ),
    ("[device]\nrate_hz = 1e-20\n", "device.rate_hz", 2),
    (
        "# c\n[magnetometer]\ngate_pct = nan\n",
        "magnetometer.gate_pct",
        3,
    ),
    (
        "[magnetometer.als]\nforgetting = nan\n",
        "magnetometer.als.forgetting",
        2,
    ),
    (
        "[magnetometer.als]\nforgetting = 0\n",
        "magnetometer.als.forgetting",
        2,
    ),
    (
        "[magnetometer.als]\nforgetting = -1\n",
        "magnetometer.als.forgetting",
        2,
    ),
    (
        "[magnetometer.als]\nduplicate_cap = 0\n",
        "magnetometer.als.duplicate_cap",
        2,
    ),
    (
        "[magnetometer]\nnoise_counts = nan\n",
        "magnetometer.noise_counts",
        2,
    ),
    (
        "[magnetometer]\nscale_counts = 1e-300\n",
        "magnetometer.scale_counts",
        2,
    ),
    (
        "[attitude]\naccel_noise_g = -1\n",
        "attitude.accel_noise_g",
        2,
    ),
    (
        "[magnetometer.disturbance]\nmagnitude_pct = -5\n",
        "magnetometer.disturbance.magnitude_pct",
        2,
    ),
    (
        "[magnetometer.disturbance]\ndip_deg = -1\n",
        "magnetometer.disturbance.dip_deg",
        2,
    ),
    ("[output]\nnmea_rate_hz = inf\n", "output.nmea_rate_hz", 2),
    (
        "[output]\nclient_timeout_s = nan\n",
        "output.client_timeout_s",
        2,
    ),
    (
        "[device]\nstale_margin_s = inf\n",
        "device.stale_margin_s",
        2,
    ),
];

#[test]
fn check_config_refuses_every_meaningless_number_naming_key_and_line_without_panicking() {
    let d = TempDir::new("cfg-ranges").unwrap();
    let f = d.0.join("bad.toml");
    for (text, key, line) in BAD {
        std::fs::write(&f, text).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_headingd"))
            .arg("check-config")
            .arg(&f)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(
            out.status.code(),
            Some(1),
            "{text:?}: exit {:?}: {err}",
            out.status
        );
        assert!(
            err.contains(&format!("line {line}: {key}: must be")),
            "{text:?}: message does not name {key} at line {line}: {err}"
        );
    }
}

/// Every numeric key in the shipped file (which lists them all with their
/// defaults) is in the range table: NaN in its place is refused, named.
#[test]
fn every_numeric_key_of_the_shipped_file_has_a_range() {
    let shipped =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/config/headingd.toml"))
            .unwrap();
    let table: toml::Table = shipped.parse().unwrap();
    let mut numeric = Vec::new();
    fn walk(prefix: &str, t: &toml::Table, out: &mut Vec<(String, bool)>) {
        for (k, v) in t {
            let name = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                toml::Value::Table(t) => walk(&name, t, out),
                toml::Value::Float(_) => out.push((name, true)),
                toml::Value::Integer(_) => out.push((name, false)),
                _ => {}
            }
        }
    }
    walk("", &table, &mut numeric);
    assert!(numeric.len() > 30, "{numeric:?}");
    let d = TempDir::new("cfg-ranges-all").unwrap();
    let f = d.0.join("c.toml");
    for (key, float) in numeric {
        let (section, leaf) = key.rsplit_once('.').unwrap();
        // floats: NaN; integers: a value far out of any sensible range
        let bad = if float { "nan" } else { "0" };
        let text = format!("[{section}]\n{leaf} = {bad}\n");
        std::fs::write(&f, &text).unwrap();
        let e = headingd::config::load(Some(&f), &Overrides::default())
            .err()
            .unwrap_or_else(|| panic!("accepted {text:?}"));
        assert!(e.0.contains(&format!("line 2: {key}")), "{text:?}: {e}");
    }
}

#[test]
fn sighup_with_meaningless_numbers_keeps_the_daemon_and_its_configuration() {
    let d = TempDir::new("cfg-ranges-hup").unwrap();
    let dev = d.0.join("nothing-here");
    let cfg = config(&d.0, &dev, "");
    let mut daemon = Daemon::start(&[], &cfg, &[]);
    daemon.wait_log("cannot open device");
    for (text, key, _) in BAD {
        // the good file's [device] and [output] with the bad section after
        let good = std::fs::read_to_string(&cfg).unwrap();
        let header = &text[text.find('[').unwrap()..=text.find(']').unwrap()];
        let merged = if good.contains(header) {
            good.replacen(&format!("{header}\n"), &text[text.find('[').unwrap()..], 1)
        } else {
            format!("{good}{text}")
        };
        std::fs::write(&cfg, merged).unwrap();
        daemon.signal(libc::SIGHUP);
        let l = daemon.wait_new_log("configuration refused");
        assert!(l.contains(key), "{text:?}: {l}");
        assert!(daemon.alive(), "{text:?}: the reload killed the daemon");
        config(&d.0, &dev, "");
    }
    // still serving on the old configuration: a client is greeted
    let sock = d.0.join("s.sock");
    crate::support::runtime().block_on(async {
        let mut c = headingd::client::Client::connect(&sock).await.unwrap();
        let v = c
            .next(std::time::Duration::from_secs(10))
            .await
            .unwrap()
            .unwrap();
        assert_eq!(v["class"], "VERSION");
    });
    daemon.signal(libc::SIGTERM);
    let st = daemon.exit_within(std::time::Duration::from_secs(5));
    assert!(st.success(), "{st:?}");
    assert!(!sock.exists(), "socket left behind");
}
