//! `headingd align`: "level now". With the vehicle standing still and level,
//! reads a few seconds of the running daemon's stream (its socket, as any
//! client), measures the tilt the module still shows, and stores the
//! levelling (`device.level_roll_deg`, `device.level_pitch_deg`) in the
//! configuration file the daemon reads, keeping its comments; with
//! `--heading-deg`, also the `device.heading_offset_deg` that makes the
//! heading read the vehicle's known true heading. The daemon applies them
//! on reload (SIGHUP) or restart; the saved calibration stays valid (it
//! lives in the mounted frame, before levelling).
//!
//! The daemon reports attitude through the levelling it already has, so the
//! new one is composed with the old one read from the same file: running
//! `align` twice changes nothing the second time.

use headingd::client::Client;
use headingd_core::geometry::{angle_diff_deg, heading_deg, G_MS2};
use headingd_core::level::Level;
use nalgebra::Vector3;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub config: super::ConfigArg,
    /// The daemon's socket.
    #[arg(long, value_name = "PATH", default_value = headingd::config::DEFAULT_SOCKET)]
    pub socket: PathBuf,
    /// Seconds of still samples to average.
    #[arg(long, value_name = "S", default_value_t = 5.0)]
    pub seconds: f64,
    /// Longest time to wait for a still stretch, seconds.
    #[arg(long, value_name = "S", default_value_t = 60.0)]
    pub wait: f64,
    /// Fastest turn still counted as standing still, degrees/s.
    #[arg(long, value_name = "DPS", default_value_t = 1.0)]
    pub max_rate_dps: f64,
    /// The vehicle's true heading now (from a chart, a GNSS compass, a
    /// landmark): store the heading offset that makes headingd read it.
    #[arg(long, value_name = "DEG")]
    pub heading_deg: Option<f64>,
    /// Print what would be stored; write nothing.
    #[arg(long)]
    pub dry_run: bool,
}

/// What a still stretch of ATT records showed.
#[derive(Clone, Debug, PartialEq)]
pub struct Still {
    pub samples: usize,
    /// Mean specific force, g, in the daemon's (levelled) vehicle frame.
    pub accel_g: Vector3<f64>,
    /// Mean calibrated field, in the same frame, when every record had one.
    pub mag: Option<Vector3<f64>>,
    /// Mean reported true heading, when every record had one with `mag_st` "N".
    pub heading_deg: Option<f64>,
}

/// Why a record does not count as standing still, if it does not.
fn not_still(v: &Value, max_rate_dps: f64) -> Option<String> {
    let f = |k: &str| v.get(k).and_then(Value::as_f64);
    let (Some(x), Some(y), Some(z)) = (f("acc_x"), f("acc_y"), f("acc_z")) else {
        return Some("no accelerometer in the record".into());
    };
    let g = Vector3::new(x, y, z).norm() / G_MS2;
    if (g - 1.0).abs() > 0.03 {
        return Some(format!("accelerating: {g:.3} g"));
    }
    if let (Some(x), Some(y), Some(z)) = (f("gyro_x"), f("gyro_y"), f("gyro_z")) {
        let w = Vector3::new(x, y, z).norm();
        if w > max_rate_dps {
            return Some(format!("turning at {w:.2}°/s"));
        }
    }
    None
}

/// Averages a still stretch of ATT records.
pub fn average(records: &[Value]) -> Option<Still> {
    let vec = |v: &Value, p: &str| {
        let f = |k: &str| v.get(format!("{p}_{k}")).and_then(Value::as_f64);
        Some(Vector3::new(f("x")?, f("y")?, f("z")?))
    };
    let n = records.len();
    if n == 0 {
        return None;
    }
    let accel: Option<Vec<_>> = records.iter().map(|v| vec(v, "acc")).collect();
    let accel_g = accel?.iter().sum::<Vector3<f64>>() / (n as f64 * G_MS2);
    let mag: Option<Vec<_>> = records.iter().map(|v| vec(v, "mag")).collect();
    let headings: Option<Vec<f64>> = records
        .iter()
        .map(|v| {
            v.get("heading")
                .and_then(Value::as_f64)
                .filter(|_| v["mag_st"] == "N")
        })
        .collect();
    let heading_deg = headings.map(|h| {
        let (s, c) = h.iter().fold((0.0, 0.0), |(s, c), d| {
            (s + d.to_radians().sin(), c + d.to_radians().cos())
        });
        s.atan2(c).to_degrees().rem_euclid(360.0)
    });
    Some(Still {
        samples: n,
        accel_g,
        mag: mag.map(|m| m.iter().sum::<Vector3<f64>>() / n as f64),
        heading_deg,
    })
}

/// What `align` stores.
#[derive(Clone, Debug, PartialEq)]
pub struct Alignment {
    pub level_roll_deg: f64,
    pub level_pitch_deg: f64,
    pub heading_offset_deg: Option<f64>,
}

/// The levelling (and heading offset) that makes `still` read level (and
/// `heading_deg`), given what the daemon applied while measuring.
pub fn solve(
    still: &Still,
    old: &Level,
    old_offset_deg: f64,
    heading_deg_now: Option<f64>,
) -> Result<Alignment, String> {
    let new = old
        .relevelled(&still.accel_g)
        .ok_or("the accelerometer reads no gravity")?;
    let (level_roll_deg, level_pitch_deg) = new.roll_pitch_deg();
    let heading_offset_deg = match heading_deg_now {
        None => None,
        Some(want) => {
            let reported = still.heading_deg.ok_or(
                "--heading-deg needs a true heading from the daemon: mag_st \"N\" and a declination (heading.declination_deg or [location])",
            )?;
            // the new levelling turns the tilt-compensated heading a little
            let turn = new.matrix() * old.matrix().transpose();
            let delta = still
                .mag
                .and_then(|m| {
                    let before = heading_deg(&still.accel_g, &m)?.0;
                    let after = heading_deg(&(turn * still.accel_g), &(turn * m))?.0;
                    Some(angle_diff_deg(after, before))
                })
                .unwrap_or(0.0);
            let off = old_offset_deg + angle_diff_deg(want, reported + delta);
            Some(angle_diff_deg(off, 0.0))
        }
    };
    Ok(Alignment {
        level_roll_deg,
        level_pitch_deg,
        heading_offset_deg,
    })
}

/// Rounded to a thousandth of a degree (what is written).
fn r3(x: f64) -> f64 {
    let r = (x * 1000.0).round() / 1000.0;
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

/// `text` with the alignment keys of `[device]` set, everything else kept.
pub fn edit(text: &str, a: &Alignment) -> Result<String, String> {
    let mut doc: toml_edit::DocumentMut = text.parse().map_err(|e| format!("{e}"))?;
    if !doc.contains_key("device") {
        doc["device"] = toml_edit::table();
    }
    let d = doc["device"]
        .as_table_like_mut()
        .ok_or("[device] is not a table")?;
    let mut set = |k: &str, v: f64| {
        match d.get_mut(k).and_then(|i| i.as_value_mut()) {
            // keep the comment at the end of the line
            Some(old) => {
                let decor = old.decor().clone();
                *old = toml_edit::Value::from(r3(v));
                *old.decor_mut() = decor;
            }
            None => {
                d.insert(k, toml_edit::value(r3(v)));
            }
        }
    };
    set("level_roll_deg", a.level_roll_deg);
    set("level_pitch_deg", a.level_pitch_deg);
    if let Some(o) = a.heading_offset_deg {
        set("heading_offset_deg", o);
    }
    Ok(doc.to_string())
}

/// The configuration file to read and write.
fn config_path(a: &super::ConfigArg) -> PathBuf {
    a.config
        .clone()
        .unwrap_or_else(|| PathBuf::from(headingd::config::DEFAULT_PATH))
}

/// Reads ATT records until `seconds` of them in a row stood still.
async fn still_stretch(a: &Args) -> Result<Vec<Value>, String> {
    let mut c = Client::connect(&a.socket).await.map_err(|e| {
        format!(
            "cannot connect to {}: {e} (is headingd running?)",
            a.socket.display()
        )
    })?;
    let until = Instant::now() + Duration::from_secs_f64(a.wait);
    let mut run: Vec<Value> = Vec::new();
    let mut run_start: Option<String> = None;
    let mut last_why = String::from("no ATT record arrived");
    loop {
        let left = until.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Err(format!(
                "no {} s of standing still within {} s (last: {last_why}); hold the vehicle still and level, then retry",
                a.seconds, a.wait
            ));
        }
        let v = match c.next(left).await {
            Ok(Some(v)) => v,
            Ok(None) => return Err("the daemon closed the connection".into()),
            Err(e) if e.kind() == std::io::ErrorKind::TimedOut => continue,
            Err(e) => return Err(e.to_string()),
        };
        if v["class"] != "ATT" {
            continue;
        }
        if let Some(why) = not_still(&v, a.max_rate_dps) {
            last_why = why;
            run.clear();
            run_start = None;
            continue;
        }
        let t = v["time"].as_str().unwrap_or_default().to_string();
        let start = run_start.get_or_insert(t.clone());
        let span = headingd_core::time::Timestamp::parse_iso(&t)
            .zip(headingd_core::time::Timestamp::parse_iso(start))
            .map(|(t, s)| t.secs_since(s));
        run.push(v);
        if span.is_some_and(|s| s >= a.seconds) {
            return Ok(run);
        }
    }
}

pub fn run(a: Args) -> Result<(), String> {
    for (name, v) in [
        ("--seconds", a.seconds),
        ("--wait", a.wait),
        ("--max-rate-dps", a.max_rate_dps),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(format!("{name} must be a number > 0"));
        }
    }
    if let Some(h) = a.heading_deg {
        if !(0.0..360.0).contains(&h) {
            return Err("--heading-deg must be in [0, 360)".into());
        }
    }
    let path = config_path(&a.config);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        Err(e) => return Err(format!("{}: cannot read: {e}", path.display())),
    };
    let raw = headingd::config::parse(&text, &path.display().to_string()).map_err(|e| e.0)?;
    let old = Level::new(raw.device.level_roll_deg, raw.device.level_pitch_deg);
    let records = super::runtime()?.block_on(still_stretch(&a))?;
    let still = average(&records).ok_or("no usable record")?;
    let (roll, pitch) = headingd_core::geometry::roll_pitch_deg(&still.accel_g)
        .ok_or("the accelerometer reads no gravity")?;
    println!(
        "align: {} still samples: the daemon reads pitch {pitch:.2}°, roll {roll:.2}° (levelling in {}: roll {:.3}°, pitch {:.3}°)",
        still.samples,
        path.display(),
        raw.device.level_roll_deg,
        raw.device.level_pitch_deg
    );
    let al = solve(&still, &old, raw.device.heading_offset_deg, a.heading_deg)?;
    let mut said = format!(
        "[device] level_roll_deg = {}, level_pitch_deg = {}",
        r3(al.level_roll_deg),
        r3(al.level_pitch_deg)
    );
    if let Some(o) = al.heading_offset_deg {
        said.push_str(&format!(", heading_offset_deg = {}", r3(o)));
    }
    if a.dry_run {
        println!("would write to {}: {said}", path.display());
        return Ok(());
    }
    let out = edit(&text, &al)?;
    // what was written must load as `run` would
    headingd::config::parse(&out, &path.display().to_string())
        .and_then(|r| headingd::config::validate::validate(&r))
        .map_err(|e| format!("the aligned configuration does not load: {e}"))?;
    write_atomic(&path, &out)?;
    println!("wrote {}: {said}", path.display());
    println!("apply it: systemctl reload headingd (or send the daemon SIGHUP)");
    Ok(())
}

/// Replaces `path` with `text` through a temporary file in its directory.
fn write_atomic(path: &Path, text: &str) -> Result<(), String> {
    let tmp = path.with_extension("toml.align-tmp");
    let perm = std::fs::metadata(path).ok().map(|m| m.permissions());
    std::fs::write(&tmp, text).map_err(|e| format!("{}: cannot write: {e}", tmp.display()))?;
    if let Some(p) = perm {
        let _ = std::fs::set_permissions(&tmp, p);
    }
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("{}: cannot replace: {e}", path.display())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use headingd_core::level::up_at;

    fn still(accel: Vector3<f64>, mag: Vector3<f64>, heading: f64) -> Still {
        Still {
            samples: 10,
            accel_g: accel,
            mag: Some(mag),
            heading_deg: Some(heading),
        }
    }

    #[test]
    fn solves_the_tilt_and_the_heading_offset() {
        let up = up_at(-2.0, 3.0);
        let s = still(up, Vector3::new(0.2, -0.1, -0.5), 100.0);
        let a = solve(&s, &Level::default(), 1.0, Some(104.0)).unwrap();
        assert!((a.level_roll_deg + 2.0).abs() < 1e-9 && (a.level_pitch_deg - 3.0).abs() < 1e-9);
        // 4° short, plus what the new levelling turns (small), on top of the old 1°
        let o = a.heading_offset_deg.unwrap();
        assert!((o - 5.0).abs() < 0.2, "{o}");
        // already level: nothing changes
        let a = solve(
            &still(Vector3::z(), Vector3::x(), 10.0),
            &Level::default(),
            0.0,
            None,
        )
        .unwrap();
        assert_eq!(
            (a.level_roll_deg, a.level_pitch_deg, a.heading_offset_deg),
            (0.0, 0.0, None)
        );
        let mut no_heading = s.clone();
        no_heading.heading_deg = None;
        assert!(solve(&no_heading, &Level::default(), 0.0, Some(1.0))
            .unwrap_err()
            .contains("declination"));
    }

    #[test]
    fn edits_keep_comments_and_other_keys() {
        let text = "# top\n[device]\n# the port\npath = \"/dev/imu0\"\nlevel_roll_deg = 0.0 # measured\n\n[output]\nnmea_rate_hz = 5.0\n";
        let a = Alignment {
            level_roll_deg: -1.23456,
            level_pitch_deg: 2.0,
            heading_offset_deg: Some(-3.5),
        };
        let out = edit(text, &a).unwrap();
        for want in [
            "# top",
            "# the port",
            "path = \"/dev/imu0\"",
            "level_roll_deg = -1.235 # measured",
            "level_pitch_deg = 2.0",
            "heading_offset_deg = -3.5",
            "nmea_rate_hz = 5.0",
        ] {
            assert!(out.contains(want), "{want:?} missing in\n{out}");
        }
        let out = edit("", &a).unwrap();
        assert!(
            out.contains("[device]") && out.contains("level_pitch_deg = 2.0"),
            "{out}"
        );
    }

    #[test]
    fn motion_is_not_standing_still() {
        let v = serde_json::json!({"acc_x": 0.0, "acc_y": 0.0, "acc_z": G_MS2, "gyro_x": 0.0, "gyro_y": 0.0, "gyro_z": 0.2});
        assert_eq!(not_still(&v, 1.0), None);
        let turning = serde_json::json!({"acc_x": 0.0, "acc_y": 0.0, "acc_z": G_MS2, "gyro_z": 5.0, "gyro_x": 0.0, "gyro_y": 0.0});
        assert!(not_still(&turning, 1.0).unwrap().contains("turning"));
        let braking = serde_json::json!({"acc_x": 3.0, "acc_y": 0.0, "acc_z": G_MS2});
        assert!(not_still(&braking, 1.0).unwrap().contains("accelerating"));
    }
}
