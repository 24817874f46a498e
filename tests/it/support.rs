//! Helpers shared by the integration tests: a daemon on a pty with any
//! protocol, and clients that collect what it says.

use headingd::client::Client;
use headingd::config::Config;
use headingd::daemon::DaemonHandle;
use headingd::harness::{scenario_config, TempDir, Writer};
use headingd_core::protocol::witmotion::Scales;
use headingd_core::protocol::Protocol;
use headingd_lab::sim::link::PtyLink;
use headingd_lab::sim::{emit, Scenario, SimSample};
use serde_json::Value;
use std::process::{Child, Command};
use std::time::Duration;

pub fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .expect("tokio runtime")
}

/// The daemon serving a pty, with its configuration.
pub struct Live {
    pub link: PtyLink,
    pub cfg: Config,
    pub daemon: DaemonHandle,
    pub _dir: TempDir,
}

/// Starts the daemon on a fresh pty; `tweak` adjusts the configuration.
pub fn start(sc: &Scenario, tag: &str, tweak: impl FnOnce(&mut Config)) -> Live {
    let dir = TempDir::new(tag).unwrap();
    let link = PtyLink::open(Some(&dir.0.join("imu0"))).unwrap();
    let mut cfg = scenario_config(sc, link.path(), &dir.0);
    tweak(&mut cfg);
    let daemon = DaemonHandle::start(cfg.clone()).unwrap();
    Live {
        link,
        cfg,
        daemon,
        _dir: dir,
    }
}

/// A client past its VERSION line (and whatever else comes first).
pub async fn client(cfg: &Config) -> Client {
    let mut c = Client::connect(&cfg.socket).await.unwrap();
    let v = c.next(Duration::from_secs(5)).await.unwrap().unwrap();
    assert_eq!(v["class"], "VERSION");
    c
}

/// Writes `sim` in `protocol` into the pty at `speed` × real time.
pub fn feed(
    link: &mut PtyLink,
    protocol: Protocol,
    sc: &Scenario,
    sim: &[SimSample],
    speed: f64,
) -> Writer {
    let cycles = emit::encode_cycles_as(protocol, sc, sim, &Scales::default());
    Writer::start(link, cycles, speed).unwrap()
}

/// Reads until `n` ATT records arrived; returns them and the CAL records.
pub async fn collect(c: &mut Client, n: usize) -> (Vec<Value>, Vec<Value>) {
    let (mut att, mut cal) = (Vec::with_capacity(n), Vec::new());
    while att.len() < n {
        let v = c
            .next(Duration::from_secs(20))
            .await
            .expect("a record in time")
            .expect("the connection open");
        match v["class"].as_str() {
            Some("ATT") => att.push(v),
            Some("CAL") => cal.push(v),
            _ => {}
        }
    }
    (att, cal)
}

pub fn f(v: &Value, k: &str) -> Option<f64> {
    v.get(k).and_then(Value::as_f64)
}

/// Waits until `cond` holds, checking every 10 ms, for at most `limit`:
/// for conditions the daemon reports only as counters (a client accepted).
pub async fn until(limit: Duration, what: &str, mut cond: impl FnMut() -> bool) {
    let deadline = tokio::time::Instant::now() + limit;
    while !cond() {
        assert!(
            tokio::time::Instant::now() < deadline,
            "timed out waiting for {what}"
        );
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
}

/// Checks one NMEA sentence's framing; returns its fields (talker+kind first).
pub fn nmea_fields(s: &str) -> Vec<String> {
    assert!(s.len() <= 82, "longer than 82 characters: {s:?}");
    assert!(s.starts_with('$') && s.ends_with("\r\n"), "framing: {s:?}");
    let (body, sum) = s[1..s.len() - 2].split_once('*').expect("a checksum");
    let x = body.bytes().fold(0u8, |x, b| x ^ b);
    assert_eq!(format!("{x:02X}"), sum, "checksum of {s:?}");
    body.split(',').map(str::to_string).collect()
}

/// Runs the test `name` (its full path, `module::test`) alone in a child
/// process of this binary, for figures that belong to the whole process
/// (descriptors, threads, memory) and that other tests running beside it in
/// this binary would disturb. Returns `true` in that child, where the caller
/// does the work, and `false` in the parent once the child passed.
pub fn alone_in_a_process(name: &str) -> bool {
    const MARK: &str = "HEADINGD_TEST_ALONE";
    if std::env::var(MARK).is_ok_and(|v| v == name) {
        return true;
    }
    let out = command(std::env::current_exe().expect("the test binary"))
        .args([name, "--exact", "--test-threads=1", "--nocapture"])
        .env(MARK, name)
        .output()
        .expect("the test binary runs");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && text.contains("1 passed"),
        "{name} alone: {:?}\n{text}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    false
}

/// A command whose process is killed when the test's thread that started
/// it ends (PR_SET_PDEATHSIG), so a failing or killed test leaves no child
/// behind holding a pipe or a port.
pub fn command(program: impl AsRef<std::ffi::OsStr>) -> std::process::Command {
    use std::os::unix::process::CommandExt;
    let mut c = std::process::Command::new(program);
    // SAFETY: prctl is async-signal-safe and touches only this child.
    unsafe {
        c.pre_exec(|| {
            libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL);
            Ok(())
        });
    }
    c
}

/// A child process killed (and reaped) when this value is dropped: on
/// success, on failure and on panic alike.
pub struct KillOnDrop(pub std::process::Child);

impl Drop for KillOnDrop {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

impl std::ops::Deref for KillOnDrop {
    type Target = std::process::Child;
    fn deref(&self) -> &std::process::Child {
        &self.0
    }
}

impl std::ops::DerefMut for KillOnDrop {
    fn deref_mut(&mut self) -> &mut std::process::Child {
        &mut self.0
    }
}

/// A child process killed and reaped however the test ends; its stdout
/// lines arrive on `lines`.
pub struct Kid {
    pub child: Child,
    lines: tokio::sync::mpsc::UnboundedReceiver<String>,
}

impl Kid {
    pub fn spawn(cmd: &mut Command) -> Kid {
        let mut child = cmd
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::inherit())
            .spawn()
            .expect("the program starts");
        let out = child.stdout.take().unwrap();
        let (tx, lines) = tokio::sync::mpsc::unbounded_channel();
        std::thread::spawn(move || {
            for l in std::io::BufRead::lines(std::io::BufReader::new(out)) {
                let Ok(l) = l else { break };
                if tx.send(l).is_err() {
                    break;
                }
            }
        });
        Kid { child, lines }
    }

    /// The next line of its output, `None` at its end; fails after `limit`.
    pub async fn line(&mut self, limit: Duration) -> Option<String> {
        tokio::time::timeout(limit, self.lines.recv())
            .await
            .expect("the program printed in time")
    }
}

impl Drop for Kid {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Held by the tests that run external programs, so that at most one such
/// program set runs at a time (the tests that count this process's
/// descriptors and threads run in a process of their own).
pub fn counted_process() -> std::sync::MutexGuard<'static, ()> {
    static M: std::sync::Mutex<()> = std::sync::Mutex::new(());
    M.lock().unwrap_or_else(|e| e.into_inner())
}
