//! The device's life as the daemon sees it: which [`DeviceState`] it is in,
//! when it goes stale, how long to wait before the next open, and how often
//! a repeated failure may be logged.
//!
//! Pure bookkeeping on `Instant`s passed in by the serial thread (the one
//! place the clock is read), so every rule is unit-tested without waiting.
//!
//! ```text
//!  absent ◄──── open fails (no such device) ◄──┐
//!  opening ───► open ok ──► syncing ──► first sample ──► streaming
//!     ▲  (busy: opening + error)            │ no sample for stale_after
//!     └──── read error / EOF ◄──────────  stale ◄┘ (a sample: streaming)
//! ```

use headingd_core::report::DeviceState;
use std::time::{Duration, Instant};

/// First pause after a failure; doubles up to [`BACKOFF_CAP`].
pub const BACKOFF_START: Duration = Duration::from_millis(50);
/// Longest pause between two open attempts: a device that reappears is
/// streaming again within this plus the time to open it.
pub const BACKOFF_CAP: Duration = Duration::from_millis(500);
/// A failure that repeats is logged at most this often.
pub const COMPLAINT_INTERVAL: Duration = Duration::from_secs(60);

/// Which device node a path or an open port is: a path that names another
/// (a symlink pointed elsewhere, a node made anew) gives another identity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Identity {
    dev: u64,
    ino: u64,
    rdev: u64,
}

impl Identity {
    /// What `path` names now (symlinks followed); `None` if nothing.
    pub fn of_path(path: &std::path::Path) -> Option<Identity> {
        use std::os::unix::fs::MetadataExt;
        let m = std::fs::metadata(path).ok()?;
        Some(Identity {
            dev: m.dev(),
            ino: m.ino(),
            rdev: m.rdev(),
        })
    }

    /// The device node an open port reads.
    pub fn of_port(port: &impl std::os::unix::io::AsRawFd) -> Option<Identity> {
        let mut st: libc::stat = unsafe { std::mem::zeroed() };
        // SAFETY: fstat on a descriptor the port owns, into a local buffer.
        if unsafe { libc::fstat(port.as_raw_fd(), &mut st) } != 0 {
            return None;
        }
        Some(Identity {
            dev: st.st_dev,
            ino: st.st_ino,
            rdev: st.st_rdev,
        })
    }
}

/// The state machine of one configured device.
#[derive(Debug)]
pub struct Tracker {
    state: DeviceState,
    stale_after: Duration,
    /// When the port was opened, or the newest sample arrived.
    fresh_since: Option<Instant>,
}

impl Tracker {
    pub fn new(stale_after: Duration) -> Tracker {
        Tracker {
            state: DeviceState::Opening,
            stale_after,
            fresh_since: None,
        }
    }

    pub fn state(&self) -> DeviceState {
        self.state
    }

    pub fn stale_after(&self) -> Duration {
        self.stale_after
    }

    /// A longer silence allowed (the module was measured sending slower
    /// than configured); the state is kept.
    pub fn allow_silence(&mut self, stale_after: Duration) {
        self.stale_after = self.stale_after.max(stale_after);
    }

    fn set(&mut self, s: DeviceState) -> bool {
        let changed = self.state != s;
        self.state = s;
        changed
    }

    /// An open attempt is about to be made (or failed with the port busy).
    pub fn opening(&mut self) -> bool {
        self.fresh_since = None;
        self.set(DeviceState::Opening)
    }

    /// The path names no device.
    pub fn absent(&mut self) -> bool {
        self.fresh_since = None;
        self.set(DeviceState::Absent)
    }

    /// The port is open; no sample yet.
    pub fn opened(&mut self, now: Instant) -> bool {
        self.fresh_since = Some(now);
        self.set(DeviceState::Syncing)
    }

    /// A complete sample arrived.
    pub fn sample(&mut self, now: Instant) -> bool {
        self.fresh_since = Some(now);
        self.set(DeviceState::Streaming)
    }

    /// How long until [`Tracker::tick`] would find the device stale, when
    /// it can go stale (open, not stale yet).
    pub fn until_stale(&self, now: Instant) -> Option<Duration> {
        match (self.state, self.fresh_since) {
            (DeviceState::Syncing | DeviceState::Streaming, Some(t)) => {
                Some((t + self.stale_after).saturating_duration_since(now))
            }
            _ => None,
        }
    }

    /// Time passed with no sample: goes stale once `stale_after` is over.
    pub fn tick(&mut self, now: Instant) -> bool {
        match (self.state, self.fresh_since) {
            (DeviceState::Syncing | DeviceState::Streaming, Some(t))
                if now.saturating_duration_since(t) > self.stale_after =>
            {
                self.set(DeviceState::Stale)
            }
            _ => false,
        }
    }
}

/// Pauses between open attempts: 50 ms, doubling, capped at [`BACKOFF_CAP`].
#[derive(Debug)]
pub struct Backoff {
    next: Duration,
}

impl Default for Backoff {
    fn default() -> Backoff {
        Backoff {
            next: BACKOFF_START,
        }
    }
}

impl Backoff {
    /// The pause before the next attempt.
    pub fn next_delay(&mut self) -> Duration {
        let d = self.next;
        self.next = (self.next * 2).min(BACKOFF_CAP);
        d
    }

    pub fn reset(&mut self) {
        self.next = BACKOFF_START;
    }
}

/// Says whether a failure should be logged now: a new kind of failure at
/// once, the same one again at most once per [`COMPLAINT_INTERVAL`].
#[derive(Debug, Default)]
pub struct Complaints {
    last: Option<(String, Instant)>,
}

impl Complaints {
    pub fn should_log(&mut self, what: &str, now: Instant) -> bool {
        let due = match &self.last {
            Some((w, t)) => w != what || now.saturating_duration_since(*t) >= COMPLAINT_INTERVAL,
            None => true,
        };
        if due {
            self.last = Some((what.to_string(), now));
        }
        due
    }

    /// The device works again: the next failure is news.
    pub fn clear(&mut self) {
        self.last = None;
    }
}

/// What a failed open means: `Opening` (present but held by another
/// process: TIOCEXCL or the exclusive lock refused us) or `Absent`.
pub fn open_failure_state(e: &serialport::Error) -> DeviceState {
    match e.kind() {
        serialport::ErrorKind::NoDevice => DeviceState::Opening,
        _ => DeviceState::Absent,
    }
}

/// The text clients see for an open failure.
pub fn open_failure_text(e: &serialport::Error) -> String {
    match e.kind() {
        serialport::ErrorKind::NoDevice => format!("busy: {e} (another process holds the port)"),
        serialport::ErrorKind::Io(std::io::ErrorKind::PermissionDenied) => format!(
            "{e}: the daemon's user may not open the device; add it to the group that owns the device (usually dialout: `sudo usermod -aG dialout USER`, then log in again)"
        ),
        _ => e.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permission_denied_says_to_join_the_device_group() {
        let e = serialport::Error::new(
            serialport::ErrorKind::Io(std::io::ErrorKind::PermissionDenied),
            "Permission denied",
        );
        let text = open_failure_text(&e);
        assert!(
            text.contains("Permission denied") && text.contains("dialout"),
            "{text}"
        );
    }

    #[test]
    fn goes_stale_only_after_the_limit_and_recovers_on_a_sample() {
        let t0 = Instant::now();
        let ms = Duration::from_millis;
        let mut t = Tracker::new(ms(450));
        assert!(t.opened(t0));
        assert_eq!(t.state(), DeviceState::Syncing);
        assert_eq!(t.until_stale(t0 + ms(400)), Some(ms(50)));
        assert!(!t.tick(t0 + ms(450)));
        assert_eq!(t.until_stale(t0 + ms(451)), Some(Duration::ZERO));
        assert!(t.tick(t0 + ms(451)));
        assert_eq!(t.until_stale(t0 + ms(451)), None);
        assert_eq!(t.state(), DeviceState::Stale);
        assert!(!t.tick(t0 + ms(900)), "stale is reported once");
        assert!(t.sample(t0 + ms(1000)));
        assert_eq!(t.state(), DeviceState::Streaming);
        assert!(!t.sample(t0 + ms(1100)));
        assert!(!t.tick(t0 + ms(1500)));
        assert!(t.tick(t0 + ms(1551)));
        // no staleness while not open
        assert!(t.absent());
        assert!(!t.tick(t0 + ms(100_000)));
        assert_eq!(t.state(), DeviceState::Absent);
    }

    #[test]
    fn backoff_doubles_to_its_cap_and_resets() {
        let mut b = Backoff::default();
        let got: Vec<u64> = (0..7).map(|_| b.next_delay().as_millis() as u64).collect();
        assert_eq!(got, vec![50, 100, 200, 400, 500, 500, 500]);
        b.reset();
        assert_eq!(b.next_delay(), BACKOFF_START);
    }

    #[test]
    fn a_repeated_failure_is_logged_once_a_minute_a_new_one_at_once() {
        let t0 = Instant::now();
        let mut c = Complaints::default();
        assert!(c.should_log("ENOENT", t0));
        for s in 1..60 {
            assert!(!c.should_log("ENOENT", t0 + Duration::from_secs(s)));
        }
        assert!(c.should_log("ENOENT", t0 + Duration::from_secs(60)));
        assert!(c.should_log("EBUSY", t0 + Duration::from_secs(61)));
        c.clear();
        assert!(c.should_log("EBUSY", t0 + Duration::from_secs(62)));
    }
}
