//! A start-up step that hangs (the state file on a file system that never
//! answers: a FUSE mount whose server reads nothing, as a dead network file
//! system behaves) must still give way to SIGTERM: the daemon exits at
//! once, with status 0, and leaves no socket file behind.

use crate::service::{config, Daemon};
use headingd::harness::TempDir;
use std::ffi::CString;
use std::os::unix::ffi::OsStrExt;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// A FUSE mount nobody serves: every look-up under it waits. Dropping it
/// closes the connection (waiting calls fail) and unmounts.
struct HungMount {
    fd: libc::c_int,
    at: PathBuf,
}

impl HungMount {
    /// `None` (with the reason) where this process may not mount FUSE.
    fn at(at: &Path) -> Result<HungMount, String> {
        if unsafe { libc::geteuid() } != 0 {
            return Err("not root".into());
        }
        std::fs::create_dir_all(at).unwrap();
        let dev = CString::new("/dev/fuse").unwrap();
        let fd = unsafe { libc::open(dev.as_ptr(), libc::O_RDWR | libc::O_CLOEXEC) };
        if fd < 0 {
            return Err(format!("/dev/fuse: {}", std::io::Error::last_os_error()));
        }
        let target = CString::new(at.as_os_str().as_bytes()).unwrap();
        let opts = CString::new(format!("fd={fd},rootmode=40000,user_id=0,group_id=0")).unwrap();
        let (src, fs) = (c"headingd-hung", c"fuse");
        let rc = unsafe {
            libc::mount(
                src.as_ptr(),
                target.as_ptr(),
                fs.as_ptr(),
                libc::MS_NOSUID | libc::MS_NODEV,
                opts.as_ptr().cast(),
            )
        };
        if rc != 0 {
            let e = std::io::Error::last_os_error();
            unsafe { libc::close(fd) };
            return Err(format!("mount: {e}"));
        }
        Ok(HungMount {
            fd,
            at: at.to_path_buf(),
        })
    }
}

impl Drop for HungMount {
    fn drop(&mut self) {
        unsafe { libc::close(self.fd) };
        let target = CString::new(self.at.as_os_str().as_bytes()).unwrap();
        unsafe { libc::umount2(target.as_ptr(), libc::MNT_DETACH) };
    }
}

#[test]
fn sigterm_during_a_start_up_hung_on_the_state_file_exits_at_once_and_cleanly() {
    let d = TempDir::new("start-hung").unwrap();
    let mount = match HungMount::at(&d.0.join("hung")) {
        Ok(m) => m,
        Err(why) => {
            println!("skipped: cannot mount a FUSE file system here ({why})");
            return;
        }
    };
    let state = mount.at.join("cal.json");
    let cfg = config(
        &d.0,
        &d.0.join("nothing-here"),
        &format!("[calibration]\nstate_file = \"{}\"\n", state.display()),
    );
    let mut daemon = Daemon::spawn(&[], &cfg, &[], |_| {});
    // the step that hangs is under way: the socket is bound, the state
    // file's look-up waits for a server that never answers
    daemon.wait_log("reading the saved calibration");
    let sock = d.0.join("s.sock");
    assert!(
        sock.exists(),
        "the socket is bound before the state is read"
    );
    daemon.signal(libc::SIGTERM);
    let st = daemon.exit_within(Duration::from_secs(5));
    assert!(st.success(), "exit status {st:?}");
    assert!(!sock.exists(), "socket file left behind");
    drop(mount);
}
