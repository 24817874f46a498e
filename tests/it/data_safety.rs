//! Files the daemon must not destroy and saves it must not lose: an
//! ordinary file named as the socket, a socket whose listener's backlog is
//! full, a state file that is a FIFO or cannot be read, a disk that fills.

use crate::common::write_cycles;
use crate::service::{config, Daemon};
use headingd::daemon::DaemonHandle;
use headingd::harness::{encode_cycles, scenario_config, TempDir};
use headingd_lab::sim::link::PtyLink;
use headingd_lab::sim::{generate, Scenario};
use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::process::Command;
use std::sync::mpsc;
use std::time::Duration;

const T: Duration = Duration::from_secs(10);

/// Starts the daemon on another thread; `None` if it did not return in `T`.
fn start_bounded(cfg: headingd::config::Config) -> Option<Result<(), String>> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let rt = crate::support::runtime();
        let r = rt.block_on(async {
            match DaemonHandle::start(cfg) {
                Ok(d) => {
                    d.shutdown().await;
                    Ok(())
                }
                Err(e) => Err(e.to_string()),
            }
        });
        let _ = tx.send(r);
    });
    rx.recv_timeout(T).ok()
}

#[test]
fn a_socket_path_naming_an_ordinary_file_is_refused_and_the_file_kept() {
    let d = TempDir::new("data-sockfile").unwrap();
    let f = d.0.join("notes.txt");
    std::fs::write(&f, "precious\n").unwrap();
    let mut cfg = scenario_config(&Scenario::tumble(), &d.0.join("imu0"), &d.0);
    cfg.socket = f.clone();
    let r = start_bounded(cfg).expect("start returns");
    let e = r.expect_err("started on an ordinary file");
    assert!(e.contains("not a socket"), "{e}");
    assert_eq!(std::fs::read_to_string(&f).unwrap(), "precious\n");
    // the binary says so and exits non-zero
    let out = Command::new(env!("CARGO_BIN_EXE_headingd"))
        .args(["run", "--device"])
        .arg(d.0.join("imu0"))
        .arg("--socket")
        .arg(&f)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("not a socket"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(std::fs::read_to_string(&f).unwrap(), "precious\n");
}

/// A listener with backlog 0 and its queue filled by connections it never
/// accepts: a blocking connect to it would wait for ever.
struct FullListener(i32, Vec<i32>);

impl FullListener {
    fn at(path: &Path) -> FullListener {
        use std::os::unix::ffi::OsStrExt;
        unsafe {
            let fd = libc::socket(libc::AF_UNIX, libc::SOCK_STREAM, 0);
            assert!(fd >= 0);
            let mut a: libc::sockaddr_un = std::mem::zeroed();
            a.sun_family = libc::AF_UNIX as libc::sa_family_t;
            for (d, s) in a.sun_path.iter_mut().zip(path.as_os_str().as_bytes()) {
                *d = *s as libc::c_char;
            }
            let len = std::mem::size_of::<libc::sockaddr_un>() as libc::socklen_t;
            assert_eq!(libc::bind(fd, std::ptr::addr_of!(a).cast(), len), 0);
            assert_eq!(libc::listen(fd, 0), 0);
            let mut clients = Vec::new();
            loop {
                let c = libc::socket(libc::AF_UNIX, libc::SOCK_STREAM | libc::SOCK_NONBLOCK, 0);
                if libc::connect(c, std::ptr::addr_of!(a).cast(), len) != 0 {
                    let e = std::io::Error::last_os_error();
                    libc::close(c);
                    assert_eq!(e.raw_os_error(), Some(libc::EAGAIN), "{e}");
                    break;
                }
                clients.push(c);
                assert!(clients.len() < 1000);
            }
            FullListener(fd, clients)
        }
    }
}

impl Drop for FullListener {
    fn drop(&mut self) {
        for c in self.1.iter().chain([&self.0]) {
            unsafe { libc::close(*c) };
        }
    }
}

#[test]
fn a_socket_served_by_a_listener_with_a_full_backlog_is_refused_without_waiting() {
    let d = TempDir::new("data-backlog").unwrap();
    let sock = d.0.join("s.sock");
    let _l = FullListener::at(&sock);
    let mut cfg = scenario_config(&Scenario::tumble(), &d.0.join("imu0"), &d.0);
    cfg.socket = sock.clone();
    let r = start_bounded(cfg).expect("start returned (it hung on the full listener)");
    let e = r.expect_err("took over a served socket");
    assert!(e.contains("served by another process"), "{e}");
    assert!(sock.exists(), "the other process's socket was removed");
}

#[test]
fn a_state_file_that_is_a_fifo_is_set_aside_without_waiting() {
    let d = TempDir::new("data-fifo").unwrap();
    let state = d.0.join("cal.json");
    let c = std::ffi::CString::new(state.to_str().unwrap()).unwrap();
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let mut cfg = scenario_config(&Scenario::tumble(), &d.0.join("imu0"), &d.0);
    cfg.state_file = Some(state.clone());
    let r = start_bounded(cfg).expect("start returned (it hung reading the FIFO)");
    r.unwrap();
    let moved: Vec<_> = std::fs::read_dir(&d.0)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with("cal.json.bad-"))
        .collect();
    assert_eq!(moved.len(), 1, "the FIFO set aside");
}

/// Runs `cmd` as an unprivileged user when this test runs as root (root
/// reads any file whatever its mode).
fn as_nobody_if_root(cmd: &mut Command, dir: &Path) {
    if unsafe { libc::geteuid() } == 0 {
        use std::os::unix::process::CommandExt;
        std::os::unix::fs::chown(dir, Some(65534), Some(65534)).unwrap();
        cmd.uid(65534).gid(65534);
    }
}

#[test]
fn an_unreadable_state_file_is_set_aside_and_never_written_over() {
    let d = TempDir::new("data-unreadable").unwrap();
    std::fs::set_permissions(&d.0, std::fs::Permissions::from_mode(0o755)).unwrap();
    let state = d.0.join("cal.json");
    std::fs::write(&state, b"{\"format\": 1, \"precious\": true}").unwrap();
    std::fs::set_permissions(&state, std::fs::Permissions::from_mode(0o000)).unwrap();
    let cfg = config(
        &d.0,
        &d.0.join("nothing-here"),
        &format!("[calibration]\nstate_file = \"{}\"\n", state.display()),
    );
    std::fs::set_permissions(&cfg, std::fs::Permissions::from_mode(0o644)).unwrap();
    let mut daemon = Daemon::start_with(&[], &cfg, &[], |c| as_nobody_if_root(c, &d.0));
    let l = daemon.wait_log("saved calibration not usable");
    assert!(l.contains("cannot read"), "{l}");
    daemon.signal(libc::SIGTERM);
    assert!(daemon.exit_within(T).success());
    let moved: Vec<_> = std::fs::read_dir(&d.0)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with("cal.json.bad-"))
        .collect();
    assert_eq!(moved.len(), 1, "set aside: {l}");
    std::fs::set_permissions(moved[0].path(), std::fs::Permissions::from_mode(0o600)).unwrap();
    assert_eq!(
        std::fs::read(moved[0].path()).unwrap(),
        b"{\"format\": 1, \"precious\": true}"
    );
}

/// A small tmpfs, unmounted on drop.
struct Tmpfs(std::path::PathBuf);

impl Tmpfs {
    fn mount(at: &Path, size: &str) -> Option<Tmpfs> {
        std::fs::create_dir_all(at).unwrap();
        let ok = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(at)
            .output()
            .is_ok_and(|o| o.status.success());
        ok.then(|| Tmpfs(at.to_path_buf()))
    }

    /// Writes a file until the file system is full.
    fn fill(&self) -> std::path::PathBuf {
        use std::io::Write;
        let p = self.0.join("filler");
        let mut f = std::fs::File::create(&p).unwrap();
        let chunk = [0u8; 1024];
        while f.write_all(&chunk).is_ok() {}
        let _ = f.sync_all();
        p
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

fn tmp_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect()
}

#[test]
fn a_save_that_fails_on_a_full_disk_is_reported_leaves_no_tmp_and_is_made_later() {
    let d = TempDir::new("data-full").unwrap();
    let Some(fs) = Tmpfs::mount(&d.0.join("state"), "64k") else {
        println!(
            "skipped: cannot mount a tmpfs here (needs root); the disk-full save is not tested"
        );
        return;
    };
    let filler = fs.fill();
    let state = fs.0.join("cal.json");
    let mut link = PtyLink::open(Some(&d.0.join("imu0"))).unwrap();
    let cfg = config(
        &d.0,
        link.path(),
        &format!(
            "[calibration]\nstate_file = \"{}\"\nsave_interval_s = 1\n",
            state.display()
        ),
    );
    let mut daemon = Daemon::start(&[], &cfg, &[]);
    let sc = Scenario::tumble();
    let sim = generate(&sc, 1);
    write_cycles(&mut link, &encode_cycles(&sc, &sim, &Default::default()));
    let l = daemon.wait_log("cannot save the calibration");
    assert!(l.to_lowercase().contains("no space"), "{l}");
    assert_eq!(
        tmp_files(&fs.0),
        Vec::<String>::new(),
        "a stale temporary file"
    );
    assert!(!state.exists());
    // space again: the calibration is saved, by a retry or at the stop
    std::fs::remove_file(filler).unwrap();
    daemon.signal(libc::SIGTERM);
    assert!(daemon.exit_within(T).success());
    let st = headingd::statefile::peek(&state).expect("a readable state");
    assert!(
        st.is_some_and(|s| s.counters.learned > 0),
        "the calibration was lost"
    );
    assert_eq!(tmp_files(&fs.0), Vec::<String>::new());
}
