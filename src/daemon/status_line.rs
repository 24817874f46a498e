//! The newest STATUS as the hub keeps it: the record, whose counters the
//! serial thread replaces after every read (a copy of a few integers). Its
//! line is encoded only when a client joins or it is sent.

use headingd_core::protocol::DecodeCounters;
use headingd_core::report::Status;

/// Bytes read from the device and the decoder's counts, as STATUS carries
/// them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    pub bytes_read: u64,
    pub decode: DecodeCounters,
}

/// A STATUS whose counters can be replaced without encoding it.
#[derive(Clone, Debug, PartialEq)]
pub enum StatusLine {
    /// A STATUS record.
    Record(Box<Status>),
    /// A line given as bytes, written as it is.
    Bytes(Vec<u8>),
}

impl Default for StatusLine {
    fn default() -> StatusLine {
        StatusLine::Bytes(Vec::new())
    }
}

impl StatusLine {
    /// The STATUS `s`.
    pub fn new(s: &Status) -> StatusLine {
        StatusLine::Record(Box::new(s.clone()))
    }

    /// A line given as bytes (its counters cannot be replaced).
    pub fn from_line(line: &[u8]) -> StatusLine {
        StatusLine::Bytes(line.to_vec())
    }

    pub fn set_counters(&mut self, c: Counters) {
        if let StatusLine::Record(s) = self {
            s.set_counters(c.bytes_read, &c.decode);
        }
    }

    /// Appends the line, newline included, to `out`.
    pub fn write(&self, out: &mut Vec<u8>) {
        match self {
            StatusLine::Record(s) => s.write_json(out),
            StatusLine::Bytes(b) => out.extend_from_slice(b),
        }
    }

    /// The line, newline included.
    pub fn to_vec(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(320);
        self.write(&mut out);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use headingd_core::report::DeviceState;
    use headingd_core::time::Timestamp;
    use std::sync::Arc;

    fn statuses() -> Vec<Status> {
        let mut plain = Status::new(
            Arc::from("/dev/imu0"),
            Timestamp(1_767_225_600_123_000),
            DeviceState::Streaming,
        );
        plain.opens = 3;
        let mut full = plain.clone();
        full.state = DeviceState::Stale;
        full.error = Some("no sample for 0.26 s: \"quoted\"\\ and \u{1} ünïcode".into());
        full.heading_note = Some("no declination known");
        full.measured_rate_hz = Some(199.987);
        full.lost_cycles = Some(12);
        let mut odd_path = plain.clone();
        odd_path.device = Arc::from("/dev/serial/by-id/usb-\"x\"\t");
        vec![plain, full, odd_path]
    }

    #[test]
    fn with_counters_it_is_byte_for_byte_what_serde_writes() {
        let counts = [
            DecodeCounters::default(),
            DecodeCounters {
                frames: 123_456_789,
                bad_header: 1,
                unknown_type: 22,
                bad_checksum: 333,
                bad_length: 4444,
                malformed: 55_555,
            },
            DecodeCounters {
                frames: u64::MAX / 2,
                ..Default::default()
            },
        ];
        for s in statuses() {
            for (i, d) in counts.iter().enumerate() {
                let bytes_read = [0, 7, u64::MAX / 4][i];
                let mut want_s = s.clone();
                want_s.set_counters(bytes_read, d);
                let mut want = Vec::new();
                want_s.write_json(&mut want);
                // built from a status that already carries other counters
                let mut line = StatusLine::new(&want_s);
                line.set_counters(Counters {
                    bytes_read,
                    decode: *d,
                });
                assert_eq!(
                    String::from_utf8(line.to_vec()).unwrap(),
                    String::from_utf8(want).unwrap()
                );
            }
        }
    }

    #[test]
    fn without_counters_it_is_the_line_as_given() {
        for s in statuses() {
            let mut want = Vec::new();
            s.write_json(&mut want);
            assert_eq!(StatusLine::new(&s).to_vec(), want);
        }
        assert_eq!(StatusLine::from_line(b"S0\n").to_vec(), b"S0\n");
    }
}
