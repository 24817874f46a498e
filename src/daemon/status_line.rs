//! The newest STATUS as the hub keeps it: the record's line without its
//! counters, and the counters of the last read. Refreshing the counters is
//! a copy of a few integers; the line is put together only when a client
//! joins or it is sent, byte for byte what [`Status::write_json`] gives.

use headingd_core::protocol::DecodeCounters;
use headingd_core::report::Status;
use std::io::Write;

/// Bytes read from the device and the decoder's counts, as STATUS carries
/// them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    pub bytes_read: u64,
    pub decode: DecodeCounters,
}

/// A STATUS line whose counters can be replaced without encoding it again.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct StatusLine {
    /// The line without counters, `}` and newline included.
    line: Vec<u8>,
    counters: Option<Counters>,
}

impl StatusLine {
    /// The line of `s` (its counters, if set, are left out: they are
    /// [`StatusLine::set_counters`]'s).
    pub fn new(s: &Status) -> StatusLine {
        let mut bare = s.clone();
        bare.bytes_read = None;
        bare.frames = None;
        bare.dropped_bytes = None;
        bare.dropped = None;
        let mut line = Vec::with_capacity(320);
        bare.write_json(&mut line);
        StatusLine {
            line,
            counters: None,
        }
    }

    /// A line given as bytes, written as it is while no counters are set.
    pub fn from_line(line: &[u8]) -> StatusLine {
        StatusLine {
            line: line.to_vec(),
            counters: None,
        }
    }

    pub fn set_counters(&mut self, c: Counters) {
        self.counters = Some(c);
    }

    /// Appends the line, newline included, to `out`. The counters are the
    /// record's last fields, so they go in before its closing brace.
    pub fn write(&self, out: &mut Vec<u8>) {
        let Some(c) = self.counters else {
            out.extend_from_slice(&self.line);
            return;
        };
        let Some(head) = self.line.strip_suffix(b"}\n") else {
            out.extend_from_slice(&self.line);
            return;
        };
        out.extend_from_slice(head);
        let d = &c.decode;
        // writing into a Vec does not fail
        let _ = writeln!(
            out,
            ",\"bytes_read\":{},\"frames\":{},\"dropped_bytes\":{},\"dropped\":{{\"bad_header\":{},\"unknown_type\":{},\"bad_checksum\":{},\"bad_length\":{},\"malformed\":{}}}}}",
            c.bytes_read,
            d.frames,
            d.dropped_bytes(),
            d.bad_header,
            d.unknown_type,
            d.bad_checksum,
            d.bad_length,
            d.malformed,
        );
    }

    /// The line, newline included.
    pub fn to_vec(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(self.line.len() + 160);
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
