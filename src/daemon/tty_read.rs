//! Reading the port in one system call per wake-up.
//!
//! `serialport`'s read waits in `ppoll` and then reads: two system calls
//! per serial wake-up. With termios `VMIN = 0`, `VTIME = 1` a plain
//! `read` does both: it returns as soon as any byte has arrived, or with
//! nothing after a tenth of a second. Reads that must wait less than that
//! (or not at all) still go through `serialport`, which polls first.
//!
//! A `read` that gives 0 bytes is either that timeout or a device that is
//! gone; a poll with no wait tells them apart: a hang-up or error is
//! reported as serialport reports it (`BrokenPipe`), a 0 that came well
//! before the wait was over and with nothing pending is an end of file, as
//! a 0 from serialport's read was.

use std::io;
use std::os::unix::io::RawFd;
use std::time::{Duration, Instant};

/// termios `VTIME`: tenths of a second one [`read`] waits for a first byte.
const VTIME: libc::cc_t = 1;
/// How long one [`read`] waits for a first byte.
pub const WAIT: Duration = Duration::from_millis(100 * VTIME as u64);

/// Sets `fd` to return from `read` with whatever has arrived, or with
/// nothing after [`WAIT`]. Reads after a poll are unaffected.
pub fn set_timed_reads(fd: RawFd) -> io::Result<()> {
    // SAFETY: tcgetattr fills the termios struct it is given; an all-zero
    // termios is a valid value to start from.
    let mut t: libc::termios = unsafe { std::mem::zeroed() };
    if unsafe { libc::tcgetattr(fd, &mut t) } != 0 {
        return Err(io::Error::last_os_error());
    }
    t.c_cc[libc::VMIN] = 0;
    t.c_cc[libc::VTIME] = VTIME;
    // SAFETY: a termios read from this descriptor, two fields changed.
    if unsafe { libc::tcsetattr(fd, libc::TCSANOW, &t) } != 0 {
        return Err(io::Error::last_os_error());
    }
    Ok(())
}

/// Reads what has arrived on `fd` (set up by [`set_timed_reads`]), waiting
/// up to [`WAIT`] for a first byte. `since` is when the read was started,
/// or a little before. Nothing arrived is `Err(TimedOut)`; a device gone is
/// `Err(BrokenPipe)` or an end of file (`UnexpectedEof`) or the read's
/// error.
pub fn read(fd: RawFd, buf: &mut [u8], since: Instant) -> io::Result<usize> {
    // SAFETY: the pointer and length describe `buf`; `fd` is the open port.
    let n = unsafe { libc::read(fd, buf.as_mut_ptr().cast(), buf.len()) };
    if n > 0 {
        return Ok(n as usize);
    }
    if n < 0 {
        return Err(os_error(io::Error::last_os_error()));
    }
    let mut p = libc::pollfd {
        fd,
        events: libc::POLLIN,
        revents: 0,
    };
    // SAFETY: one pollfd, no wait.
    let r = unsafe { libc::poll(&mut p, 1, 0) };
    if r < 0 {
        return Err(os_error(io::Error::last_os_error()));
    }
    if r > 0 && p.revents & (libc::POLLHUP | libc::POLLERR | libc::POLLNVAL) != 0 {
        return Err(io::Error::new(io::ErrorKind::BrokenPipe, "Broken pipe"));
    }
    if r > 0 && p.revents & libc::POLLIN != 0 {
        // bytes arrived just as the wait ended: the next read takes them
        return Err(io::Error::new(io::ErrorKind::WouldBlock, "data pending"));
    }
    if since.elapsed() < WAIT / 2 {
        return Err(io::Error::new(io::ErrorKind::UnexpectedEof, "end of file"));
    }
    Err(io::Error::new(
        io::ErrorKind::TimedOut,
        "Operation timed out",
    ))
}

/// A system error worded as serialport words it, the system's text without
/// " (os error N)": clients see the same STATUS error as before.
fn os_error(e: io::Error) -> io::Error {
    let text = e.to_string();
    let text = match text.rfind(" (os error ") {
        Some(i) => text[..i].to_string(),
        None => text,
    };
    io::Error::new(e.kind(), text)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::io::AsRawFd;

    /// A raw pty pair (serialport's): (master, slave), the slave with
    /// timed reads.
    fn pty() -> (serialport::TTYPort, serialport::TTYPort) {
        let (m, s) = serialport::TTYPort::pair().unwrap();
        set_timed_reads(s.as_raw_fd()).unwrap();
        (m, s)
    }

    #[test]
    fn an_error_reads_as_serialport_put_it() {
        let e = os_error(io::Error::from_raw_os_error(libc::EIO));
        assert_eq!(e.to_string(), "Input/output error");
        let e = os_error(io::Error::from_raw_os_error(libc::EINTR));
        assert_eq!(e.kind(), io::ErrorKind::Interrupted);
    }

    #[test]
    fn bytes_come_at_once_silence_times_out_and_a_closed_master_is_an_error() {
        use std::io::Write;
        let (mut m, s) = pty();
        let mut buf = [0u8; 64];
        m.write_all(b"abc").unwrap();
        let t = Instant::now();
        assert_eq!(read(s.as_raw_fd(), &mut buf, t).unwrap(), 3);
        assert_eq!(&buf[..3], b"abc");
        assert!(t.elapsed() < WAIT, "{:?}", t.elapsed());
        let t = Instant::now();
        let e = read(s.as_raw_fd(), &mut buf, t).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::TimedOut, "{e}");
        assert!(t.elapsed() >= WAIT * 9 / 10, "{:?}", t.elapsed());
        m.write_all(b"de").unwrap();
        drop(m);
        // the hang-up may discard what had not been read yet
        let mut got = Vec::new();
        let end = loop {
            match read(s.as_raw_fd(), &mut buf, Instant::now()) {
                Ok(n) => got.extend_from_slice(&buf[..n]),
                Err(e) if e.kind() == io::ErrorKind::TimedOut => {
                    panic!("a hang-up seen as silence")
                }
                Err(e) => break e,
            }
        };
        assert!(b"de".starts_with(&got), "{got:?}");
        assert_ne!(end.kind(), io::ErrorKind::WouldBlock, "{end}");
        println!("a closed master: {end} ({:?})", end.kind());
    }
}
