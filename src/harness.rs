//! A simulated module on a real pseudo-terminal, the real daemon on its slave
//! end, and a real client on the real socket: what `demo`, the integration
//! tests and the accuracy benchmark run. Nothing here is mocked; the only
//! difference from the field is where the bytes come from.

use crate::client::Client;
use crate::config::Config;
use crate::daemon::DaemonHandle;
use headingd_core::calib::Calibration;
use headingd_core::geometry::angle_diff_deg;
use headingd_core::pipeline::CoreConfig;
use headingd_core::protocol::witmotion::Scales;
pub use headingd_lab::eval::errors_with;
pub use headingd_lab::sim::emit::encode_cycles;
use headingd_lab::sim::link::{write_paced, PtyLink};
use headingd_lab::sim::{generate, Scenario, SimSample};
use nalgebra::{Matrix3, Vector3};
use serde_json::Value;
use std::collections::HashMap;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use std::time::Duration;

/// One ATT record matched to the simulator's truth.
#[derive(Clone, Debug, PartialEq)]
pub struct AttPoint {
    pub t_s: f64,
    /// Index of the simulated sample it belongs to.
    pub index: usize,
    /// The true magnetic heading, degrees.
    pub truth: f64,
    pub mheading: Option<f64>,
    pub heading: Option<f64>,
    pub pitch: Option<f64>,
    pub roll: Option<f64>,
    pub mag_st: String,
    /// `mheading - truth`, degrees, when there is a heading.
    pub error: Option<f64>,
}

pub struct RunResult {
    pub sim: Vec<SimSample>,
    pub att: Vec<AttPoint>,
    /// Raw ATT lines, in arrival order (for comparing runs byte for byte).
    pub att_json: Vec<Value>,
    pub cal: Vec<Value>,
    /// ATT records whose time matched no simulated sample.
    pub unmatched: usize,
}

impl RunResult {
    pub fn track(&self) -> Vec<(f64, Option<f64>)> {
        self.att.iter().map(|a| (a.t_s, a.error)).collect()
    }

    /// The calibration of the last CAL record that carried one.
    pub fn final_calibration(&self) -> Option<Calibration> {
        self.cal.iter().rev().find_map(calibration_of)
    }
}

/// The calibration a CAL record carries.
pub fn calibration_of(cal: &Value) -> Option<Calibration> {
    let m = cal.get("M")?.as_array()?;
    let h0 = cal.get("H0")?.as_array()?;
    let num = |v: &Value| v.as_f64();
    let mut mm = Matrix3::zeros();
    for (r, row) in m.iter().enumerate().take(3) {
        for (c, v) in row.as_array()?.iter().enumerate().take(3) {
            mm[(r, c)] = num(v)?;
        }
    }
    Some(Calibration {
        m: mm,
        h0: Vector3::new(num(h0.first()?)?, num(h0.get(1)?)?, num(h0.get(2)?)?),
    })
}

/// The daemon configuration for a scenario: device and socket in `dir`, the
/// calibrated field reported in the scenario's unit (mGs).
pub fn scenario_config(sc: &Scenario, device: &Path, dir: &Path) -> Config {
    let mut core = CoreConfig {
        device: Arc::from(device.display().to_string()),
        scales: Scales::default(),
        ..CoreConfig::default()
    };
    core.calibrator.field_strength = sc.field_strength();
    core.declination_deg = sc.declination_deg();
    core.rate_hz = sc.rate_hz;
    core.declination_set = true;
    Config {
        device_path: device.to_path_buf(),
        baud: 115_200,
        rate_hz: sc.rate_hz,
        socket: dir.join("headingd.sock"),
        // room for every record of the run: a test client on a busy machine
        // must not lose any (the daemon would rightly skip them)
        client_queue: (2 * sc.samples()).max(4096),
        client_timeout: Duration::from_secs(5),
        state_file: None,
        save_interval: Duration::from_secs(300),
        core,
        baud_auto: false,
        nmea: None,
        capture: None,
        witmotion_setup: Default::default(),
        outputs: Default::default(),
        service: crate::config::ServiceConfig {
            // as client_queue above: room for every record of the run, so a
            // client reading a fast-fed stream (speed 0) skips none
            client_buffer_bytes: 1 << 30,
            ..crate::config::ServiceConfig::for_rate(sc.rate_hz)
        },
    }
}

/// A fresh directory under the system temp dir, removed on drop.
pub struct TempDir(pub PathBuf);

impl TempDir {
    pub fn new(tag: &str) -> io::Result<TempDir> {
        use std::sync::atomic::{AtomicU64, Ordering};
        static N: AtomicU64 = AtomicU64::new(0);
        let p = std::env::temp_dir().join(format!(
            "headingd-{tag}-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir_all(&p)?;
        Ok(TempDir(p))
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Runs `sc` with noise `seed` at `speed` × real time through a pty and the
/// daemon, collecting every record a client receives until one ATT per
/// simulated sample has arrived. `tweak` adjusts the daemon configuration;
/// `on_record` sees each record as it arrives (the demo's live view).
pub async fn run_over_pty(
    sc: &Scenario,
    seed: u64,
    speed: f64,
    tweak: impl FnOnce(&mut Config),
    mut on_record: impl FnMut(&Value, Option<&AttPoint>),
) -> io::Result<RunResult> {
    let dir = TempDir::new("run")?;
    let mut link = PtyLink::open(Some(&dir.0.join("imu0")))?;
    let mut cfg = scenario_config(sc, link.path(), &dir.0);
    tweak(&mut cfg);
    let daemon = DaemonHandle::start(cfg.clone())?;
    let sim = generate(sc, seed);
    let result = collect(sc, sim, speed, &cfg, &mut link, &mut on_record).await;
    daemon.shutdown().await;
    result
}

/// The same with the simulated samples given (changed by a test: a bad
/// frame, a gap). The truth of each ATT is the sample of the same time.
pub async fn run_samples_over_pty(
    sc: &Scenario,
    sim: Vec<SimSample>,
    speed: f64,
    tweak: impl FnOnce(&mut Config),
) -> io::Result<RunResult> {
    let dir = TempDir::new("run")?;
    let mut link = PtyLink::open(Some(&dir.0.join("imu0")))?;
    let mut cfg = scenario_config(sc, link.path(), &dir.0);
    tweak(&mut cfg);
    let daemon = DaemonHandle::start(cfg.clone())?;
    let result = collect(sc, sim, speed, &cfg, &mut link, &mut |_, _| {}).await;
    daemon.shutdown().await;
    result
}

async fn collect(
    sc: &Scenario,
    sim: Vec<SimSample>,
    speed: f64,
    cfg: &Config,
    link: &mut PtyLink,
    on_record: &mut impl FnMut(&Value, Option<&AttPoint>),
) -> io::Result<RunResult> {
    let mut client = Client::connect(&cfg.socket).await?;
    let first = client.next(Duration::from_secs(5)).await?;
    if first
        .as_ref()
        .and_then(|v| v.get("class"))
        .and_then(Value::as_str)
        != Some("VERSION")
    {
        return Err(io::Error::other(format!(
            "expected VERSION first, got {first:?}"
        )));
    }
    let by_time: HashMap<String, usize> = sim
        .iter()
        .enumerate()
        .map(|(i, s)| (s.time.to_string(), i))
        .collect();
    let writer = Writer::start(link, encode_cycles(sc, &sim, &cfg.core.scales), speed)?;
    let mut out = RunResult {
        sim: Vec::new(),
        att: Vec::with_capacity(sim.len()),
        att_json: Vec::with_capacity(sim.len()),
        cal: Vec::new(),
        unmatched: 0,
    };
    // Generous per-record timeout: a slow CI machine, never a sleep.
    let per_record = Duration::from_secs(10)
        + Duration::from_secs_f64(if speed > 0.0 {
            2.0 / (sc.rate_hz * speed)
        } else {
            0.0
        });
    let received = loop {
        if out.att.len() + out.unmatched >= sim.len() {
            break Ok(());
        }
        let v = match client.next(per_record).await {
            Ok(Some(v)) => v,
            Ok(None) => {
                break Err(io::Error::new(
                    io::ErrorKind::UnexpectedEof,
                    "daemon closed the socket",
                ))
            }
            Err(e) => break Err(e),
        };
        match v.get("class").and_then(Value::as_str) {
            Some("ATT") => {
                let point = v
                    .get("time")
                    .and_then(Value::as_str)
                    .and_then(|t| by_time.get(t))
                    .map(|&i| att_point(&v, i, &sim[i]));
                on_record(&v, point.as_ref());
                match point {
                    Some(p) => out.att.push(p),
                    None => out.unmatched += 1,
                }
                out.att_json.push(v);
            }
            Some("CAL") => {
                on_record(&v, None);
                out.cal.push(v);
            }
            _ => on_record(&v, None),
        }
    };
    let written = writer.finish();
    received?;
    written?;
    out.sim = sim;
    Ok(out)
}

/// The simulated module writing into the pty master from its own thread.
pub struct Writer {
    stop: Arc<AtomicBool>,
    thread: std::thread::JoinHandle<io::Result<()>>,
}

impl Writer {
    pub fn start(
        link: &mut PtyLink,
        cycles: Vec<(f64, Vec<u8>)>,
        speed: f64,
    ) -> io::Result<Writer> {
        let mut master = link.master().try_clone_native().map_err(io::Error::other)?;
        let stop = Arc::new(AtomicBool::new(false));
        let s = stop.clone();
        let thread = std::thread::spawn(move || {
            write_paced(
                &mut master,
                cycles.iter().map(|(t, b)| (*t, b.as_slice())),
                speed,
                &s,
            )
        });
        Ok(Writer { stop, thread })
    }

    /// Stops writing (if not done) and returns how the writing went.
    pub fn finish(self) -> io::Result<()> {
        self.stop.store(true, std::sync::atomic::Ordering::Relaxed);
        match self.thread.join() {
            Ok(Err(e)) if e.kind() == io::ErrorKind::Interrupted => Ok(()),
            Ok(r) => r,
            Err(_) => Err(io::Error::other("writer thread panicked")),
        }
    }
}

fn att_point(v: &Value, index: usize, truth: &SimSample) -> AttPoint {
    let f = |k: &str| v.get(k).and_then(Value::as_f64);
    let mheading = f("mheading");
    AttPoint {
        t_s: truth.t_s,
        index,
        truth: truth.mheading_deg,
        mheading,
        heading: f("heading"),
        pitch: f("pitch"),
        roll: f("roll"),
        mag_st: v
            .get("mag_st")
            .and_then(Value::as_str)
            .unwrap_or("")
            .to_string(),
        error: mheading.map(|h| angle_diff_deg(h, truth.mheading_deg)),
    }
}
