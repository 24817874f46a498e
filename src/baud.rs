//! `baud = "auto"`: find the line speed by listening.
//!
//! At a wrong rate a UART delivers garbage (or nothing); at the right one the
//! configured protocol's checks start passing. So each usual rate is tried
//! in turn: open, read for up to [`LISTEN`], feed a fresh decoder, and keep
//! the first rate at which it proves itself ([`CONFIRM_FRAMES`] checked
//! frames; with `protocol = "auto"`, a detected family). Nothing is written
//! to the module. This is I/O (it reads the port and a monotonic clock);
//! the decision is the pure decoder's.

use crate::config::Config;
use crate::protocol::detect::CONFIRM_FRAMES;
use crate::protocol::ModuleDecoder;
use crate::time::Timestamp;
use std::io::Read;
use std::time::{Duration, Instant};

/// The rates tried, most likely first: the datasheet default, then the
/// rate many USB-enclosed units ship at, then the rest.
pub const CANDIDATES: [u32; 8] = [
    9600, 115_200, 19_200, 38_400, 57_600, 230_400, 460_800, 921_600,
];

/// How long each rate is listened to. At 9600 baud a 10 Hz WitMotion cycle
/// is 55 bytes (57 ms on the wire), so three frames take well under this.
pub const LISTEN: Duration = Duration::from_millis(400);

/// Whether the bytes read so far prove the rate right.
pub fn proven(d: &ModuleDecoder) -> bool {
    d.protocol().is_some() && d.counters().frames >= CONFIRM_FRAMES
}

/// Opens the device: at the configured rate, or with `baud = "auto"` at the
/// first rate the bytes prove. `open` is the daemon's port opener.
pub fn open_probing<P: Read>(
    cfg: &Config,
    open: impl Fn(&Config) -> serialport::Result<P>,
) -> serialport::Result<P> {
    if !cfg.baud_auto {
        return open(cfg);
    }
    let mut last_err = None;
    for rate in CANDIDATES {
        let mut c = cfg.clone();
        c.baud = rate;
        let mut port = match open(&c) {
            Ok(p) => p,
            Err(e) => {
                // a missing device is missing at every rate
                if e.kind() == serialport::ErrorKind::NoDevice {
                    return Err(e);
                }
                last_err = Some(e);
                continue;
            }
        };
        if listen(&mut port, &c) {
            tracing::info!(device = %cfg.device_path.display(), baud = rate, "line speed detected");
            return Ok(port);
        }
        tracing::debug!(baud = rate, "no valid frames at this rate");
    }
    Err(last_err.unwrap_or_else(|| {
        serialport::Error::new(
            serialport::ErrorKind::Unknown,
            "baud = \"auto\": no rate gave valid frames",
        )
    }))
}

fn listen(port: &mut impl Read, cfg: &Config) -> bool {
    let mut d = ModuleDecoder::new(cfg.core.protocol, cfg.core.scales);
    let mut buf = [0u8; 1024];
    let mut out = Vec::new();
    let until = Instant::now() + LISTEN;
    while Instant::now() < until {
        match port.read(&mut buf) {
            Ok(0) => return false,
            Ok(n) => {
                d.push(&buf[..n], Timestamp(0), &mut out);
                out.clear();
                if proven(&d) {
                    return true;
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {}
            Err(_) => return false,
        }
    }
    false
}
