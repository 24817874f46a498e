//! `baud = "auto"`: find the line speed by listening.
//!
//! At a wrong rate a UART delivers garbage (or nothing); at the right one the
//! configured protocol's checks start passing. So each usual rate is tried
//! in turn: open, read for up to [`LISTEN`], feed a fresh decoder, and keep
//! the first rate at which it proves itself ([`CONFIRM_FRAMES`] checked
//! frames; with `protocol = "auto"`, a detected family). Nothing is written
//! to the module while probing; afterwards the `[witmotion]` setup, if one is
//! configured, is sent as exact bytes. The bytes read while listening are
//! not passed on (a fraction of a second at start). This is I/O (it reads the port and a monotonic clock);
//! the decision is the pure decoder's.

use crate::config::Config;
use headingd_core::protocol::detect::CONFIRM_FRAMES;
use headingd_core::protocol::ModuleDecoder;
use headingd_core::time::Timestamp;
use std::io::Read;
use std::time::{Duration, Instant};

pub use crate::config::BAUD_CANDIDATES as CANDIDATES;

/// How long each rate is listened to. At 9600 baud a 10 Hz WitMotion cycle
/// is 55 bytes (57 ms on the wire), so three frames take well under this.
pub const LISTEN: Duration = Duration::from_millis(400);

/// Whether the bytes read so far prove the rate right.
pub fn proven(d: &ModuleDecoder) -> bool {
    d.protocol().is_some() && d.counters().frames >= CONFIRM_FRAMES
}

/// Opens the device: at the configured rate, or with `baud = "auto"` at the
/// first rate the bytes prove. `open` is the daemon's port opener.
/// Then sends the configured WitMotion setup, if any.
pub fn open_probing<P: serialport::SerialPort>(
    cfg: &Config,
    open: impl Fn(&Config) -> serialport::Result<P>,
) -> serialport::Result<P> {
    let mut port = find_rate(cfg, open)?;
    configure(&mut port, cfg);
    Ok(port)
}

/// Pause between configuration commands (the module has no flow control
/// and acknowledges nothing).
const COMMAND_GAP: Duration = Duration::from_millis(50);

/// Writes `[witmotion]`'s commands, then follows a baud change. A failure is
/// logged and the port kept: the data still flow at the old settings.
fn configure<P: serialport::SerialPort>(port: &mut P, cfg: &Config) {
    let cmds = cfg.witmotion_setup.commands();
    if cmds.is_empty() {
        return;
    }
    for (i, c) in cmds.iter().enumerate() {
        if i > 0 {
            std::thread::sleep(COMMAND_GAP);
        }
        if let Err(e) = port.write_all(c) {
            tracing::warn!(error = %e, "module configuration not sent");
            return;
        }
    }
    let _ = port.flush();
    if let Some(b) = cfg.witmotion_setup.baud {
        if let Err(e) = port.set_baud_rate(b) {
            tracing::warn!(error = %e, baud = b, "cannot follow the module to its new rate");
        }
    }
    tracing::info!(commands = cmds.len(), "module configuration sent");
}

fn find_rate<P: serialport::SerialPort>(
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
