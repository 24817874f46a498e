//! `headingd watch`: the live stream, for people.
//!
//! One compact line: time, true and magnetic heading, pitch, roll, `mag_st`
//! and the calibration's progress (state, coverage, residual, change). On a
//! terminal the line is redrawn in place at most ten times a second; into a
//! pipe or file one line is written per `--every` seconds of sample time
//! (default 1), so a log stays readable. `--raw` prints every record as JSON.

use super::view::View;
use headingd::client::Client;
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The daemon's socket.
    #[arg(long, value_name = "PATH", default_value = headingd::config::DEFAULT_SOCKET)]
    pub socket: PathBuf,
    /// When not on a terminal: seconds of sample time between lines.
    #[arg(long, value_name = "S", default_value_t = 1.0)]
    pub every: f64,
    /// Print every record as it arrives, as JSON.
    #[arg(long)]
    pub raw: bool,
}

pub fn run(a: Args) -> Result<(), String> {
    if !(a.every >= 0.0 && a.every.is_finite()) {
        return Err("--every must be a number of seconds >= 0".into());
    }
    let tty = std::io::stdout().is_terminal();
    super::runtime()?.block_on(async {
        let mut c = Client::connect(&a.socket)
            .await
            .map_err(|e| format!("{}: {e}", a.socket.display()))?;
        let mut view = View::default();
        let mut last_draw: Option<Instant> = None;
        let mut last_t: Option<headingd_core::time::Timestamp> = None;
        let mut out = std::io::stdout();
        loop {
            let v = match c.next(Duration::from_secs(3600)).await {
                Ok(Some(v)) => v,
                Ok(None) => return Err("the daemon closed the connection".to_string()),
                Err(e) => return Err(e.to_string()),
            };
            if a.raw {
                let _ = writeln!(out, "{v}");
                continue;
            }
            view.update(&v);
            match v.get("class").and_then(|c| c.as_str()) {
                Some("VERSION") => {
                    let _ = writeln!(
                        out,
                        "connected to {} at {}",
                        v["daemon"].as_str().unwrap_or("?"),
                        a.socket.display()
                    );
                }
                Some("STATUS") => {
                    let _ = writeln!(
                        out,
                        "{}device {}",
                        if tty { "\r\x1b[K" } else { "" },
                        v["state"].as_str().unwrap_or("?")
                    );
                }
                Some("ATT") => {
                    let Some(line) = view.live_line() else {
                        continue;
                    };
                    if tty {
                        if last_draw.is_none_or(|t| t.elapsed() >= Duration::from_millis(100)) {
                            let _ = write!(out, "\r\x1b[K{line}");
                            let _ = out.flush();
                            last_draw = Some(Instant::now());
                        }
                    } else {
                        let t = v["time"]
                            .as_str()
                            .and_then(headingd_core::time::Timestamp::parse_iso);
                        let due = match (t, last_t) {
                            (Some(t), Some(l)) => t < l || t.secs_since(l) + 1e-6 >= a.every,
                            _ => true,
                        };
                        if due {
                            let _ = writeln!(out, "{line}");
                            last_t = t;
                        }
                    }
                }
                _ => {}
            }
        }
    })
}
