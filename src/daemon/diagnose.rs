//! The most common first failure with a real module: bytes arrive but none
//! decode (wrong baud rate or protocol). Said in `STATUS.error` when the
//! device goes stale, with the likely cause and the fix.

use headingd_core::protocol::counters::DecodeCounters;

/// The text for a device that sent `bytes` since it was opened without one
/// frame decoding (`since_open` are the decoder's counts over that time);
/// `None` when a frame did decode or nothing was read.
pub fn no_frame(bytes: u64, since_open: &DecodeCounters) -> Option<String> {
    if bytes == 0 || since_open.frames > 0 {
        return None;
    }
    Some(format!(
        "{bytes} bytes read, no frame decoded (dropped: {} bad header, {} unknown type, {} bad checksum, {} bad length, {} malformed): \
         likely the wrong baud rate or protocol; set device.baud = \"auto\" and device.protocol = \"auto\"",
        since_open.bad_header,
        since_open.unknown_type,
        since_open.bad_checksum,
        since_open.bad_length,
        since_open.malformed
    ))
}

/// `now - then`, field by field.
pub fn since(now: &DecodeCounters, then: &DecodeCounters) -> DecodeCounters {
    DecodeCounters {
        frames: now.frames.saturating_sub(then.frames),
        bad_header: now.bad_header.saturating_sub(then.bad_header),
        unknown_type: now.unknown_type.saturating_sub(then.unknown_type),
        bad_checksum: now.bad_checksum.saturating_sub(then.bad_checksum),
        bad_length: now.bad_length.saturating_sub(then.bad_length),
        malformed: now.malformed.saturating_sub(then.malformed),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bytes_without_a_frame_name_the_cause_and_the_fix() {
        let c = DecodeCounters {
            bad_header: 90,
            bad_checksum: 10,
            ..DecodeCounters::default()
        };
        let t = no_frame(100, &c).unwrap();
        assert!(t.starts_with("100 bytes read, no frame decoded"), "{t}");
        assert!(
            t.contains("90 bad header") && t.contains("device.baud = \"auto\""),
            "{t}"
        );
        assert!(no_frame(0, &c).is_none());
        let ok = DecodeCounters { frames: 1, ..c };
        assert!(no_frame(100, &ok).is_none());
    }
}
