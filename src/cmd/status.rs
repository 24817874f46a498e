//! `headingd status`: asks the running daemon how it is, for a person.
//!
//! Connects to the socket as any client does and listens briefly: `VERSION`,
//! the daemon's `STATUS` (device state and counters, when it sends one),
//! a `CAL` record (sent once a second of sample time) and the `ATT` stream.
//! It stops as soon as it has a CAL and an ATT, or after `--wait` seconds,
//! and prints what it learned. Exit status 1 if the daemon cannot be reached.

use super::view::View;
use headingd::client::Client;
use std::path::PathBuf;
use std::time::{Duration, Instant};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The daemon's socket.
    #[arg(long, value_name = "PATH", default_value = headingd::config::DEFAULT_SOCKET)]
    pub socket: PathBuf,
    /// Longest time to listen for records, seconds.
    #[arg(long, value_name = "S", default_value_t = 3.0)]
    pub wait: f64,
}

pub fn run(a: Args) -> Result<(), String> {
    if !(a.wait > 0.0 && a.wait.is_finite()) {
        return Err("--wait must be a number of seconds > 0".into());
    }
    let (view, listened) = super::runtime()?.block_on(async {
        let mut c = Client::connect(&a.socket).await.map_err(|e| {
            format!(
                "cannot connect to {}: {e} (is headingd running?)",
                a.socket.display()
            )
        })?;
        let mut view = View::default();
        let start = Instant::now();
        let until = start + Duration::from_secs_f64(a.wait);
        while view.cal.is_none() || view.att.is_none() {
            let left = until.saturating_duration_since(Instant::now());
            if left.is_zero() {
                break;
            }
            match c.next(left).await {
                Ok(Some(v)) => view.update(&v),
                Ok(None) => return Err("the daemon closed the connection".to_string()),
                Err(e) if e.kind() == std::io::ErrorKind::TimedOut => break,
                Err(e) => return Err(e.to_string()),
            }
        }
        Ok::<_, String>((view, start.elapsed().as_secs_f64()))
    })?;
    print!("{}", view.report(&a.socket.display().to_string(), listened));
    Ok(())
}
