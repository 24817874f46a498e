//! Capture: the raw serial bytes, recorded so that a field problem can be
//! replayed bit for bit with `headingd replay`.
//!
//! ```text
//!  # headingd capture 1\n          magic line
//!  device: /dev/ttyUSB0\n          header: `key: value` lines
//!  protocol: witmotion\n
//!  baud: 115200\n
//!  rate_hz: 10\n
//!  start: 2026-12-14T16:05:09.250Z\n
//!  \n                              blank line ends the header
//!  <raw bytes exactly as read>
//! ```
//! [`header`] writes and reads the header (a file without the magic line is
//! taken as raw bytes, e.g. `headingd sim --output`); [`recorder`] is the
//! I/O: its own thread writes rotating files with a size limit, fed through
//! a bounded queue, so a slow disk costs captured bytes (counted), never the
//! sensor.

pub mod header;
pub mod recorder;

pub use header::Header;
pub use recorder::Recorder;

/// What `[capture]` configures.
#[derive(Clone, Debug, PartialEq)]
pub struct CaptureConfig {
    pub dir: std::path::PathBuf,
    /// A file is closed and a new one started before it would pass this.
    pub max_file_bytes: u64,
    /// Files kept in `dir`; older capture files are deleted.
    pub max_files: u32,
}
