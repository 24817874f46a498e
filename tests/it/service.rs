//! The binary as systemd runs it: signals, SIGHUP reload without dropping
//! clients, the notify protocol (READY=1, STATUS=, WATCHDOG=1), the unit
//! file verified by systemd-analyze, check-config as ExecStartPre.

use crate::common::{is_status, next_where, write_cycles};
use headingd::client::Client;
use headingd::harness::{encode_cycles, TempDir};
use headingd_lab::sim::link::PtyLink;
use headingd_lab::sim::{generate, Scenario};
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

const T: Duration = Duration::from_secs(10);

fn headingd() -> Command {
    crate::support::command(env!("CARGO_BIN_EXE_headingd"))
}

/// The daemon binary with its log lines collected by a thread.
pub(crate) struct Daemon {
    child: Child,
    log: mpsc::Receiver<String>,
    /// Every line received so far (a line may come before the one waited
    /// for: the serial thread logs concurrently with "serving").
    seen: std::cell::RefCell<Vec<String>>,
}

impl Daemon {
    pub(crate) fn start(args: &[&str], config: &Path, env: &[(&str, &str)]) -> Daemon {
        Daemon::start_with(args, config, env, |_| {})
    }

    /// The same with the command adjusted first (user, group).
    pub(crate) fn start_with(
        args: &[&str],
        config: &Path,
        env: &[(&str, &str)],
        adjust: impl FnOnce(&mut Command),
    ) -> Daemon {
        let d = Daemon::spawn(args, config, env, adjust);
        d.wait_log("headingd serving");
        d
    }

    /// The same without waiting until it serves.
    pub(crate) fn spawn(
        args: &[&str],
        config: &Path,
        env: &[(&str, &str)],
        adjust: impl FnOnce(&mut Command),
    ) -> Daemon {
        let mut cmd = headingd();
        cmd.arg("run").arg("--config").arg(config).args(args);
        cmd.env("RUST_LOG", "info").stderr(Stdio::piped());
        for (k, v) in env {
            cmd.env(k, v);
        }
        adjust(&mut cmd);
        let mut child = cmd.spawn().unwrap();
        let err = BufReader::new(child.stderr.take().unwrap());
        let (tx, log) = mpsc::channel();
        std::thread::spawn(move || {
            for l in err.lines().map_while(Result::ok) {
                if tx.send(l).is_err() {
                    break;
                }
            }
        });
        Daemon {
            child,
            log,
            seen: Default::default(),
        }
    }

    /// The first line so far, or to come, that contains `what`.
    pub(crate) fn wait_log(&self, what: &str) -> String {
        if let Some(l) = self.seen.borrow().iter().find(|l| l.contains(what)) {
            return l.clone();
        }
        let deadline = Instant::now() + T;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.log.recv_timeout(left) {
                Ok(l) => {
                    self.seen.borrow_mut().push(l.clone());
                    if l.contains(what) {
                        return l;
                    }
                }
                Err(e) => panic!("no log line with {what:?}: {e}\n{:#?}", self.seen.borrow()),
            }
        }
    }

    /// The next line from now on that contains `what` (lines already
    /// seen do not count).
    pub(crate) fn wait_new_log(&self, what: &str) -> String {
        let deadline = Instant::now() + T;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.log.recv_timeout(left) {
                Ok(l) => {
                    self.seen.borrow_mut().push(l.clone());
                    if l.contains(what) {
                        return l;
                    }
                }
                Err(e) => panic!(
                    "no new log line with {what:?}: {e}\n{:#?}",
                    self.seen.borrow()
                ),
            }
        }
    }

    /// Whether the process is still running.
    pub(crate) fn alive(&mut self) -> bool {
        self.child.try_wait().unwrap().is_none()
    }

    pub(crate) fn signal(&self, sig: i32) {
        unsafe { libc::kill(self.child.id() as i32, sig) };
    }

    /// Waits for the exit; panics if it takes longer than `limit`.
    pub(crate) fn exit_within(&mut self, limit: Duration) -> std::process::ExitStatus {
        let deadline = Instant::now() + limit;
        loop {
            if let Some(st) = self.child.try_wait().unwrap() {
                return st;
            }
            assert!(Instant::now() < deadline, "still running after {limit:?}");
            // a child's exit has no message to wait on short of SIGCHLD
            std::thread::sleep(Duration::from_millis(10));
        }
    }
}

impl Drop for Daemon {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

pub(crate) fn config(dir: &Path, device: &Path, extra: &str) -> std::path::PathBuf {
    let f = dir.join("headingd.toml");
    let text = format!(
        "[device]\npath = \"{}\"\nbaud = 115200\n[output]\nsocket = \"{}\"\n{extra}",
        device.display(),
        dir.join("s.sock").display()
    );
    std::fs::write(&f, text).unwrap();
    f
}

fn rt() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap()
}

#[test]
fn sighup_reopens_the_new_device_without_dropping_clients_and_sigterm_exits_0() {
    let d = TempDir::new("svc-hup").unwrap();
    let mut a = PtyLink::open(Some(&d.0.join("imuA"))).unwrap();
    let mut b = PtyLink::open(Some(&d.0.join("imuB"))).unwrap();
    let cfg = config(&d.0, a.path(), "");
    let mut daemon = Daemon::start(&[], &cfg, &[]);
    let sc = Scenario::tumble();
    let sim = generate(&sc, 1);
    let cycles = encode_cycles(&sc, &sim, &Default::default());
    rt().block_on(async {
        let mut c = Client::connect(&d.0.join("s.sock")).await.unwrap();
        // VERSION means the daemon has taken the client in: records from
        // now on reach it
        assert_eq!(c.next(T).await.unwrap().unwrap()["class"], "VERSION");
        write_cycles(&mut a, &cycles[..10]);
        next_where(
            &mut c,
            "ATT from A",
            T,
            |_| {},
            |v| v["class"] == "ATT" && v["time"] == sim[9].time.to_string(),
        )
        .await;
        // a bad file on SIGHUP is refused and the running configuration kept
        std::fs::write(&cfg, "[device]\nbaud = \"fast\"\n").unwrap();
        daemon.signal(libc::SIGHUP);
        let l = daemon.wait_log("configuration refused");
        assert!(l.contains("headingd.toml") && l.contains("line 2"), "{l}");
        // now a good one naming device B
        config(&d.0, b.path(), "");
        daemon.signal(libc::SIGHUP);
        let want_dev = b.path().display().to_string();
        let v = next_where(
            &mut c,
            "STATUS for B",
            T,
            |_| {},
            |v| is_status(v, "syncing") && v["device"] == want_dev.as_str(),
        )
        .await;
        assert_eq!(v["opens"], 2);
        write_cycles(&mut b, &cycles[10..20]);
        let v = next_where(
            &mut c,
            "ATT from B",
            T,
            |_| {},
            |v| v["class"] == "ATT" && v["time"] == sim[19].time.to_string(),
        )
        .await;
        assert_eq!(
            v["device"],
            want_dev.as_str(),
            "the same connection, the new device"
        );
    });
    daemon.signal(libc::SIGTERM);
    let st = daemon.exit_within(Duration::from_secs(2));
    assert!(st.success(), "{st:?}");
    assert!(!d.0.join("s.sock").exists(), "socket left behind");
}

#[test]
fn sigint_with_no_device_exits_0_and_removes_the_socket() {
    let d = TempDir::new("svc-int").unwrap();
    let cfg = config(&d.0, &d.0.join("nothing-here"), "");
    let mut daemon = Daemon::start(&[], &cfg, &[]);
    daemon.wait_log("cannot open device");
    assert!(d.0.join("s.sock").exists());
    daemon.signal(libc::SIGINT);
    let st = daemon.exit_within(Duration::from_secs(2));
    assert!(st.success(), "{st:?}");
    assert!(!d.0.join("s.sock").exists());
}

#[test]
fn systemd_notify_ready_once_serving_status_and_a_watchdog_fed_while_waiting() {
    let d = TempDir::new("svc-notify").unwrap();
    let notify = d.0.join("notify.sock");
    let sock = std::os::unix::net::UnixDatagram::bind(&notify).unwrap();
    sock.set_read_timeout(Some(T)).unwrap();
    let cfg = config(&d.0, &d.0.join("nothing-here"), "");
    let notify_s = notify.display().to_string();
    let mut daemon = Daemon::start(
        &[],
        &cfg,
        &[("NOTIFY_SOCKET", &notify_s), ("WATCHDOG_USEC", "200000")],
    );
    let mut buf = [0u8; 4096];
    let mut recv = || {
        let n = sock.recv(&mut buf).expect("a notification");
        String::from_utf8_lossy(&buf[..n]).into_owned()
    };
    let mut msgs = Vec::new();
    let mut ready_seen_with_socket = false;
    let mut watchdogs = 0;
    while watchdogs < 5 || !msgs.iter().any(|m: &String| m.contains("absent")) {
        let m = recv();
        if m.contains("READY=1") {
            ready_seen_with_socket = d.0.join("s.sock").exists();
        }
        watchdogs += m.lines().filter(|l| *l == "WATCHDOG=1").count();
        msgs.push(m);
        assert!(msgs.len() < 500, "{msgs:?}");
    }
    assert!(
        ready_seen_with_socket,
        "READY=1 before the socket served: {msgs:?}"
    );
    let ready_at = msgs.iter().position(|m| m.contains("READY=1")).unwrap();
    assert!(
        msgs.iter().any(|m| m.starts_with("STATUS=device absent")),
        "{msgs:?}"
    );
    assert!(
        msgs[..ready_at].iter().all(|m| !m.contains("READY")),
        "READY twice"
    );
    daemon.signal(libc::SIGTERM);
    loop {
        if recv().contains("STOPPING=1") {
            break;
        }
    }
    assert!(daemon.exit_within(Duration::from_secs(2)).success());
}

#[test]
fn check_config_refuses_naming_key_and_line_and_accepts_the_shipped_file() {
    let d = TempDir::new("svc-check").unwrap();
    let f = d.0.join("bad.toml");
    std::fs::write(&f, "[device]\nrate_hz = 10\n\n[output]\nmax_clients = 0\n").unwrap();
    let out = headingd().arg("check-config").arg(&f).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("line 5: output.max_clients"), "{err}");
    let shipped = concat!(env!("CARGO_MANIFEST_DIR"), "/config/headingd.toml");
    let out = headingd().args(["check-config", shipped]).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains(": ok"));
    // run refuses the same file the same way, before touching any device
    let out = headingd()
        .arg("run")
        .arg("--config")
        .arg(&f)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("line 5: output.max_clients"));
}

#[test]
fn the_unit_file_passes_systemd_analyze_verify() {
    let Ok(probe) = Command::new("systemd-analyze").arg("--version").output() else {
        println!("skipped: systemd-analyze is not installed on this machine");
        return;
    };
    assert!(probe.status.success());
    let d = TempDir::new("svc-unit").unwrap();
    let unit = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/systemd/headingd.service"
    ))
    .unwrap();
    // verify checks that the executables exist: point at the one just built
    let unit = unit.replace("/usr/bin/headingd", env!("CARGO_BIN_EXE_headingd"));
    for want in [
        "Type=notify",
        "WatchdogSec=",
        "Restart=on-failure",
        "DevicePolicy=closed",
        "After=modprobe@usbserial.service",
        "SupplementaryGroups=dialout",
        "ProtectSystem=strict",
        "NoNewPrivileges=yes",
        "ExecStartPre=",
    ] {
        assert!(unit.contains(want), "unit lacks {want}");
    }
    assert!(
        !unit
            .lines()
            .any(|l| l.trim_start().starts_with("PrivateDevices")),
        "PrivateDevices would hide the UART"
    );
    let path = d.0.join("headingd.service");
    std::fs::write(&path, unit).unwrap();
    let out = Command::new("systemd-analyze")
        .arg("verify")
        .arg(&path)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "systemd-analyze verify failed:\n{err}"
    );
    // unknown keys are only warnings: refuse those too
    let ours: Vec<&str> = err
        .lines()
        .filter(|l| l.contains("headingd.service"))
        .collect();
    assert!(ours.is_empty(), "warnings:\n{}", ours.join("\n"));
}

/// The installed service keeps its calibration: the shipped file sets the
/// state file in the unit's StateDirectory, `calibration show` looks there,
/// and the daemon saves as soon as the calibration is first trusted ("N"),
/// not a save interval later, logging the state change, the save and each
/// client at INFO.
#[test]
fn the_calibration_is_saved_as_soon_as_it_is_trusted_and_each_step_is_logged() {
    let shipped = concat!(env!("CARGO_MANIFEST_DIR"), "/config/headingd.toml");
    let cfg = headingd::config::load(Some(Path::new(shipped)), &Default::default()).unwrap();
    assert_eq!(
        cfg.state_file.as_deref(),
        Some(Path::new("/var/lib/headingd/calibration.json"))
    );
    let out = headingd()
        .args(["calibration", "--config", shipped, "show"])
        .output()
        .unwrap();
    let said =
        String::from_utf8_lossy(&out.stderr).to_string() + &String::from_utf8_lossy(&out.stdout);
    assert!(
        said.contains("/var/lib/headingd/calibration.json"),
        "{said}"
    );

    let d = TempDir::new("svc-keep").unwrap();
    let mut link = PtyLink::open(Some(&d.0.join("imu0"))).unwrap();
    let state = d.0.join("calibration.json");
    // the whole stream is written before the client reads: room for all
    // of it, so no record the test waits for is skipped as too far behind
    let cfg = config(
        &d.0,
        link.path(),
        &format!(
            "client_queue = 8192\nclient_buffer_bytes = 4194304\n\
             [calibration]\nstate_file = \"{}\"\nsave_interval_s = 3600\n",
            state.display()
        ),
    );
    let mut daemon = Daemon::start(&[], &cfg, &[]);
    let sc = Scenario::tumble();
    let sim = generate(&sc, 1);
    let cycles = encode_cycles(&sc, &sim, &Default::default());
    rt().block_on(async {
        let mut c = Client::connect(&d.0.join("s.sock")).await.unwrap();
        assert_eq!(c.next(T).await.unwrap().unwrap()["class"], "VERSION");
        daemon.wait_log("client connected");
        write_cycles(&mut link, &cycles);
        next_where(
            &mut c,
            "CAL with mag_st N",
            T,
            |_| {},
            |v| v["class"] == "CAL" && v["mag_st"] == "N",
        )
        .await;
        let l = daemon.wait_log("calibration state");
        assert!(l.contains("INFO"), "{l}");
        let l = daemon.wait_log("mag_st=\"N\"");
        assert!(l.contains("calibration state"), "{l}");
        // an hour's interval: only the first trusted state explains a save now
        let l = daemon.wait_log("calibration saved");
        assert!(l.contains("calibration.json"), "{l}");
        drop(c);
        daemon.wait_log("client disconnected");
    });
    let out = headingd()
        .args(["calibration", "show", "--state-file"])
        .arg(&state)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    daemon.signal(libc::SIGTERM);
    assert!(daemon.exit_within(Duration::from_secs(5)).success());
}
