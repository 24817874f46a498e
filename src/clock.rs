//! The one place the daemon reads the wall clock: where bytes enter.

use headingd_core::time::Timestamp;

/// The system clock now, as the timestamp that travels with a sample.
pub fn now() -> Timestamp {
    let d = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap_or_default();
    Timestamp(d.as_micros() as i64)
}
