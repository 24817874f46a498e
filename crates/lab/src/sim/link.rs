//! The simulator's only I/O: a pseudo-terminal pair standing in for the
//! module's UART, and a writer that paces cycles to sample time.
//!
//! The slave end is what the daemon opens, exactly as it would open
//! `/dev/ttyUSB0`; we keep our own handle on it open so that writes to the
//! master never fail before (or between) the daemon's opens.

use serialport::{SerialPort, TTYPort};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

pub struct PtyLink {
    master: TTYPort,
    _slave: TTYPort,
    /// `/dev/pts/N` of the slave.
    pub slave_path: PathBuf,
    /// The symlink made at the caller's path, removed on drop.
    link: Option<PathBuf>,
}

impl PtyLink {
    /// Opens a raw-mode pty pair; with `link`, also symlinks the slave there
    /// (replacing an older symlink, never a regular file).
    pub fn open(link: Option<&Path>) -> io::Result<PtyLink> {
        let (master, slave) = TTYPort::pair().map_err(io::Error::other)?;
        let slave_path = PathBuf::from(
            slave
                .name()
                .ok_or_else(|| io::Error::other("pty slave has no name"))?,
        );
        if let Some(l) = link {
            match std::fs::symlink_metadata(l) {
                Ok(m) if m.file_type().is_symlink() => std::fs::remove_file(l)?,
                Ok(_) => {
                    return Err(io::Error::new(
                        io::ErrorKind::AlreadyExists,
                        format!("{} exists and is not a symlink", l.display()),
                    ))
                }
                Err(_) => {}
            }
            std::os::unix::fs::symlink(&slave_path, l)?;
        }
        Ok(PtyLink {
            master,
            _slave: slave,
            slave_path,
            link: link.map(Path::to_path_buf),
        })
    }

    /// The path a reader should open: the symlink if one was made.
    pub fn path(&self) -> &Path {
        self.link.as_deref().unwrap_or(&self.slave_path)
    }

    pub fn master(&mut self) -> &mut TTYPort {
        &mut self.master
    }

    /// Another handle on the slave end. A pty keeps the line speed its
    /// reader sets (it does not use it), so a simulated module can read it
    /// through this handle and behave like a UART at the wrong rate.
    pub fn slave_handle(&self) -> io::Result<TTYPort> {
        self._slave.try_clone_native().map_err(io::Error::other)
    }
}

impl Drop for PtyLink {
    fn drop(&mut self) {
        if let Some(l) = &self.link {
            if std::fs::read_link(l).ok().as_deref() == Some(self.slave_path.as_path()) {
                let _ = std::fs::remove_file(l);
            }
        }
    }
}

/// Writes all of `bytes`, waiting while the reader is slow; a port timeout
/// only means "not writable yet". Returns early with `Interrupted` if `stop`.
pub fn write_all_patiently(w: &mut dyn Write, bytes: &[u8], stop: &AtomicBool) -> io::Result<()> {
    let mut off = 0;
    while off < bytes.len() {
        if stop.load(Ordering::Relaxed) {
            return Err(io::ErrorKind::Interrupted.into());
        }
        match w.write(&bytes[off..]) {
            Ok(0) => return Err(io::ErrorKind::WriteZero.into()),
            Ok(n) => off += n,
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::TimedOut
                        | io::ErrorKind::WouldBlock
                        | io::ErrorKind::Interrupted
                ) => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

/// Sends cycles `(t_s, bytes)` at `speed` × real time (0 = as fast as the
/// reader takes them). Pacing is by the wall clock against sample time.
pub fn write_paced<'a>(
    w: &mut dyn Write,
    cycles: impl IntoIterator<Item = (f64, &'a [u8])>,
    speed: f64,
    stop: &AtomicBool,
) -> io::Result<()> {
    let start = Instant::now();
    let mut t0 = None;
    for (t_s, bytes) in cycles {
        if speed > 0.0 {
            let t0 = *t0.get_or_insert(t_s);
            let due = start + Duration::from_secs_f64(((t_s - t0) / speed).max(0.0));
            let now = Instant::now();
            if due > now {
                std::thread::sleep(due - now);
            }
        }
        write_all_patiently(w, bytes, stop)?;
    }
    // Writes go straight to the fd; nothing to flush (tcdrain on a pty
    // master could wait on a reader that is gone).
    Ok(())
}
