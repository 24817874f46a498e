//! Counters shared by the serial thread and the client tasks.

use std::sync::atomic::{AtomicU64, Ordering};
use tokio::sync::watch;

#[derive(Debug)]
pub struct Stats {
    /// Bytes read from the device.
    pub bytes_read: AtomicU64,
    /// Records produced by the core.
    pub records: AtomicU64,
    /// Times the device was (re)opened.
    pub opens: AtomicU64,
    /// STATUS records sent (device state changes).
    pub status_changes: AtomicU64,
    /// Clients connected now; a watch, so tests and the status text can
    /// wait for a count instead of polling.
    pub clients: watch::Sender<u64>,
    /// Clients accepted ever.
    pub clients_total: AtomicU64,
    /// Clients refused because `max_clients` were connected.
    pub clients_refused: AtomicU64,
    /// Records a slow client skipped, summed over clients.
    pub records_skipped: AtomicU64,
    /// Clients dropped because their socket stayed full.
    pub clients_dropped: AtomicU64,
    /// Clients closed because what they sent was not a protocol line.
    pub clients_bad_input: AtomicU64,
}

impl Default for Stats {
    fn default() -> Stats {
        Stats {
            bytes_read: AtomicU64::new(0),
            records: AtomicU64::new(0),
            opens: AtomicU64::new(0),
            status_changes: AtomicU64::new(0),
            clients: watch::Sender::new(0),
            clients_total: AtomicU64::new(0),
            clients_refused: AtomicU64::new(0),
            records_skipped: AtomicU64::new(0),
            clients_dropped: AtomicU64::new(0),
            clients_bad_input: AtomicU64::new(0),
        }
    }
}

impl Stats {
    pub fn get(c: &AtomicU64) -> u64 {
        c.load(Ordering::Relaxed)
    }

    pub fn add(c: &AtomicU64, n: u64) {
        c.fetch_add(n, Ordering::Relaxed);
    }
}
