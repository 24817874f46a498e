//! The floor of one serial wake-up on this machine (a measurement, not a
//! test): what the daemon's serial loop costs when it does nothing else.
//! A thread reads a pty with the daemon's own timed read (termios
//! `VMIN = 0`, `VTIME = 1`, [`headingd::daemon::tty_read`]) and, for each
//! read with bytes, sends a 600-byte line to a unix
//! socket whose reader waits; a writer puts 66 bytes (a cycle) into the pty
//! every 1/rate s. Prints the reading thread's CPU per wake-up, from
//! `/proc/self/task/TID/schedstat`.
//!
//! ```text
//! cargo run --release --example wakeup_floor -- --rate 200 --seconds 15
//! cargo run --release --example wakeup_floor -- --rate 1000 --seconds 15 [--poll]
//! ```
//! `--poll` waits in `ppoll` before each read (the `serialport` crate's way).

use headingd::daemon::tty_read;
use std::io::{Read, Write};
use std::os::unix::io::AsRawFd;
use std::os::unix::net::UnixStream;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

fn args() -> (u32, u64, bool) {
    let v: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str, default: u64| {
        v.iter()
            .position(|a| a == flag)
            .and_then(|i| v.get(i + 1))
            .map_or(default, |s| s.parse().expect("a number"))
    };
    (
        value("--rate", 200) as u32,
        value("--seconds", 15),
        v.iter().any(|a| a == "--poll"),
    )
}

/// A thread's CPU time so far, ns.
fn cpu_ns(tid: i32) -> u64 {
    let s = std::fs::read_to_string(format!("/proc/self/task/{tid}/schedstat")).unwrap();
    s.split_whitespace().next().unwrap().parse().unwrap()
}

fn main() {
    let (rate, seconds, poll) = args();
    // a raw pty pair, the slave read as the daemon reads its port
    let (mut master, slave) = serialport::TTYPort::pair().expect("a pty pair");
    tty_read::set_timed_reads(slave.as_raw_fd()).expect("timed reads");
    let (ours, mut theirs) = UnixStream::pair().unwrap();
    ours.set_nonblocking(true).unwrap();
    let done = Arc::new(AtomicBool::new(false));
    let tid = Arc::new(AtomicI32::new(0));
    let client = {
        let done = done.clone();
        std::thread::spawn(move || {
            theirs
                .set_read_timeout(Some(Duration::from_millis(200)))
                .unwrap();
            let mut b = vec![0u8; 65536];
            while !done.load(Ordering::Relaxed) {
                let _ = theirs.read(&mut b);
            }
        })
    };
    let reader = {
        let (done, tid) = (done.clone(), tid.clone());
        std::thread::spawn(move || {
            // SAFETY: gettid has no arguments and cannot fail.
            tid.store(unsafe { libc::gettid() }, Ordering::SeqCst);
            let fd = slave.as_raw_fd();
            let mut line = vec![b'x'; 600];
            line[599] = b'\n';
            let mut buf = vec![0u8; 16384];
            let mut wakeups = 0u64;
            let mut out = &ours;
            while !done.load(Ordering::Relaxed) {
                if poll {
                    let mut p = libc::pollfd {
                        fd,
                        events: libc::POLLIN,
                        revents: 0,
                    };
                    let to = libc::timespec {
                        tv_sec: 0,
                        tv_nsec: 65_000_000,
                    };
                    // SAFETY: one pollfd, a timeout, no signal mask.
                    if unsafe { libc::ppoll(&mut p, 1, &to, std::ptr::null()) } != 1 {
                        continue;
                    }
                }
                if matches!(tty_read::read(fd, &mut buf, Instant::now()), Ok(n) if n > 0) {
                    let _ = out.write(&line);
                    wakeups += 1;
                }
            }
            wakeups
        })
    };
    while tid.load(Ordering::SeqCst) == 0 {
        std::thread::yield_now();
    }
    let tid = tid.load(Ordering::SeqCst);
    let cycle = [0x55u8; 66];
    let period = Duration::from_secs_f64(1.0 / f64::from(rate));
    let start = Instant::now();
    let before = cpu_ns(tid);
    for i in 1..=u64::from(rate) * seconds {
        let due = start + period * i as u32;
        if let Some(wait) = due.checked_duration_since(Instant::now()) {
            std::thread::sleep(wait);
        }
        master.write_all(&cycle).unwrap();
    }
    // the last cycle read, then stop
    std::thread::sleep(Duration::from_millis(50));
    let used = cpu_ns(tid) - before;
    done.store(true, Ordering::Relaxed);
    let wakeups = reader.join().unwrap();
    client.join().unwrap();
    let secs = start.elapsed().as_secs_f64();
    println!(
        "rate {rate} Hz, {}: {wakeups} wake-ups, {:.1} µs of CPU each, {:.3} % of a core",
        if poll { "ppoll + read" } else { "read alone" },
        used as f64 / 1e3 / wakeups.max(1) as f64,
        used as f64 / 1e7 / secs,
    );
}
