//! systemd's notification protocol (`Type=notify`), through the sd-notify
//! crate: `READY=1` once the socket serves, `STATUS=` for people
//! (`systemctl status`), `WATCHDOG=1` from the serial loop only.
//!
//! The watchdog is fed by the loop that does the work, each time it made
//! progress or is legitimately waiting for the device, never by a timer of
//! its own: if that loop hangs, the pings stop and systemd restarts the
//! service (`WatchdogSec=`). Without `NOTIFY_SOCKET` everything here is a
//! no-op.

use sd_notify::NotifyState;
use std::time::{Duration, Instant};

/// `STATUS=` is refreshed at most this often (client counts change often).
const STATUS_REFRESH: Duration = Duration::from_secs(1);

#[derive(Debug)]
pub struct Notifier {
    enabled: bool,
    /// Half of `WATCHDOG_USEC`, when the watchdog is on.
    ping_every: Option<Duration>,
    last_ping: Option<Instant>,
    last_status: String,
    last_status_at: Option<Instant>,
}

impl Notifier {
    /// Reads `NOTIFY_SOCKET`, `WATCHDOG_USEC` and `WATCHDOG_PID` once.
    pub fn from_env() -> Notifier {
        Notifier {
            enabled: std::env::var_os("NOTIFY_SOCKET").is_some(),
            ping_every: sd_notify::watchdog_enabled().map(|d| d / 2),
            last_ping: None,
            last_status: String::new(),
            last_status_at: None,
        }
    }

    fn send(&self, state: &[NotifyState]) {
        if self.enabled {
            if let Err(e) = sd_notify::notify(state) {
                tracing::debug!(error = %e, "sd_notify failed");
            }
        }
    }

    /// The socket serves: `READY=1`.
    pub fn ready(&self, status: &str) {
        self.send(&[NotifyState::Ready, NotifyState::Status(status)]);
    }

    pub fn stopping(&self) {
        self.send(&[NotifyState::Stopping]);
    }

    /// Whether [`Notifier::progress`] has anything to send now.
    pub fn due(&self, now: Instant) -> bool {
        if !self.enabled {
            return false;
        }
        let ping = self
            .ping_every
            .is_some_and(|p| self.last_ping.is_none_or(|t| now.duration_since(t) >= p));
        ping || self
            .last_status_at
            .is_none_or(|t| now.duration_since(t) >= STATUS_REFRESH)
    }

    /// The loop made progress: feeds the watchdog when due and refreshes
    /// `STATUS=` when its text changed.
    pub fn progress(&mut self, now: Instant, status: &str) {
        if !self.enabled {
            return;
        }
        if let Some(p) = self.ping_every {
            if self.last_ping.is_none_or(|t| now.duration_since(t) >= p) {
                self.last_ping = Some(now);
                self.send(&[NotifyState::Watchdog]);
            }
        }
        if self
            .last_status_at
            .is_none_or(|t| now.duration_since(t) >= STATUS_REFRESH)
        {
            self.last_status_at = Some(now);
            if status != self.last_status {
                self.status_now(status);
            }
        }
    }

    /// Sends `STATUS=` at once (a device state change).
    pub fn status_now(&mut self, status: &str) {
        if self.enabled && status != self.last_status {
            self.last_status = status.to_string();
            self.send(&[NotifyState::Status(status)]);
        }
    }
}
