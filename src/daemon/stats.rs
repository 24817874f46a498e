//! Counters shared by the serial thread and the client tasks.

use std::sync::atomic::{AtomicU64, Ordering};

#[derive(Debug, Default)]
pub struct Stats {
    /// Bytes read from the device.
    pub bytes_read: AtomicU64,
    /// Records produced by the core.
    pub records: AtomicU64,
    /// Times the device was (re)opened.
    pub opens: AtomicU64,
    /// Clients connected now, and ever.
    pub clients: AtomicU64,
    pub clients_total: AtomicU64,
    /// Records a slow client skipped, summed over clients.
    pub records_skipped: AtomicU64,
    /// Clients dropped because their socket stayed full.
    pub clients_dropped: AtomicU64,
}

impl Stats {
    pub fn get(c: &AtomicU64) -> u64 {
        c.load(Ordering::Relaxed)
    }

    pub fn add(c: &AtomicU64, n: u64) {
        c.fetch_add(n, Ordering::Relaxed);
    }
}
