//! Frame decoder: push bytes, pull [`Frame`]s.
//!
//! Invariants: a frame is returned only if its header is 0x55, its type is
//! known and its sum matches. On any doubt exactly one byte is dropped and the
//! scan restarts, so a frame start hidden inside a payload, a sum, or a
//! `55 55` pair is never lost. Every dropped byte is counted under one reason.
//! After the caller drains [`Decoder::next_frame`] to `None`, fewer than
//! [`FRAME_LEN`] bytes stay buffered: memory is bounded by the largest push.

use super::{checksum, is_known_type, FRAME_LEN, HEADER};
use crate::protocol::scan::ScanBuffer;

/// One checked frame: its type byte and its eight payload bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Frame {
    /// The packet type byte (0x50-0x5F).
    pub kind: u8,
    /// The eight data bytes.
    pub payload: [u8; 8],
}

impl Frame {
    /// The little-endian signed word `i` (0..4) of the payload.
    pub fn word(&self, i: usize) -> i16 {
        i16::from_le_bytes([self.payload[2 * i], self.payload[2 * i + 1]])
    }
}

pub use crate::protocol::DecodeCounters;

/// WitMotion frame decoder: push bytes, pull checked 11-byte frames.
#[derive(Debug, Default)]
pub struct Decoder {
    buf: ScanBuffer,
    counters: DecodeCounters,
}

impl Decoder {
    /// A decoder with an empty buffer.
    pub fn new() -> Decoder {
        Decoder::default()
    }

    /// Appends bytes read from the port.
    pub fn push(&mut self, bytes: &[u8]) {
        self.buf.push(bytes);
    }

    /// The next checked frame, or `None` when more bytes are needed.
    /// Inlined into the source's loop, as are the packet's parse and the
    /// assembler's push: a frame then goes from the buffer to the sample
    /// in registers, without three calls and two returns through memory.
    #[inline(always)]
    pub fn next_frame(&mut self) -> Option<Frame> {
        loop {
            // Skip to the next possible header in one step.
            let (skipped, found) = self.buf.skip_to(HEADER);
            self.counters.bad_header += skipped as u64;
            if !found {
                return None;
            }
            let rest = self.buf.rest();
            if rest.len() >= 2 && !is_known_type(rest[1]) {
                self.counters.unknown_type += 1;
                self.buf.advance(1);
                continue;
            }
            if rest.len() < FRAME_LEN {
                return None;
            }
            if checksum(&rest[..FRAME_LEN - 1]) != rest[FRAME_LEN - 1] {
                self.counters.bad_checksum += 1;
                self.buf.advance(1);
                continue;
            }
            let mut payload = [0u8; 8];
            payload.copy_from_slice(&rest[2..10]);
            let frame = Frame {
                kind: rest[1],
                payload,
            };
            self.buf.advance(FRAME_LEN);
            self.counters.frames += 1;
            return Some(frame);
        }
    }

    /// What was decoded and dropped so far.
    pub fn counters(&self) -> DecodeCounters {
        self.counters
    }

    /// Bytes held waiting for the rest of a frame.
    pub fn buffered(&self) -> usize {
        self.buf.buffered()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::witmotion::encoder::encode;

    const ACCEL_1G: [u8; 11] = [
        0x55, 0x51, 0x00, 0x00, 0x00, 0x00, 0x00, 0x08, 0xC4, 0x09, 0x7B,
    ];
    const YAW_90: [u8; 11] = [
        0x55, 0x53, 0x00, 0x00, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0xE8,
    ];
    const FULL_OF_55: [u8; 11] = [
        0x55, 0x52, 0x55, 0x55, 0x55, 0x00, 0x00, 0x00, 0x00, 0x00, 0xA6,
    ];

    fn drain(d: &mut Decoder) -> Vec<Frame> {
        std::iter::from_fn(|| d.next_frame()).collect()
    }

    fn decode_in_chunks(bytes: &[u8], chunk: usize) -> (Vec<Frame>, DecodeCounters) {
        let mut d = Decoder::new();
        let mut out = Vec::new();
        for c in bytes.chunks(chunk) {
            d.push(c);
            out.extend(drain(&mut d));
            assert!(d.buffered() < FRAME_LEN, "unbounded buffer");
        }
        (out, d.counters())
    }

    fn stream() -> Vec<u8> {
        let mut s = Vec::new();
        s.extend_from_slice(&ACCEL_1G);
        s.extend_from_slice(&FULL_OF_55);
        s.extend_from_slice(&YAW_90);
        s.extend_from_slice(&encode(0x55, [0x55; 8])); // a `55 55` header
        s.extend_from_slice(&encode(0x54, [1, 2, 3, 4, 5, 6, 7, 8]));
        s
    }

    #[test]
    fn protocol_vectors_decode() {
        let (frames, c) = decode_in_chunks(&stream(), 64);
        assert_eq!(frames.len(), 5);
        assert_eq!(frames[0].kind, 0x51);
        assert_eq!(frames[0].word(2), 2048);
        assert_eq!(frames[0].word(3), 2500);
        assert_eq!(frames[1].payload, [0x55, 0x55, 0x55, 0, 0, 0, 0, 0]);
        assert_eq!(frames[2].word(2), 0x4000);
        assert_eq!(frames[3].kind, 0x55);
        assert_eq!(c.dropped_bytes(), 0);
        assert_eq!(c.frames, 5);
    }

    #[test]
    fn every_chunk_size_gives_the_same_frames() {
        crate::protocol::scan::assert_same_at_every_chunk_size(&stream(), decode_in_chunks);
    }

    #[test]
    fn garbage_prefix_is_counted_and_skipped() {
        for prefix in [
            vec![],
            vec![0x00],
            vec![0x55],
            vec![0x55, 0x55],
            vec![0x55, 0x51, 0x00],
            vec![0xAA, 0x55, 0x7F, 0x55, 0x51, 1, 2, 3, 4, 5, 6, 7, 8, 9],
        ] {
            let mut s = prefix.clone();
            s.extend_from_slice(&stream());
            for chunk in [1, 3, 11, 100] {
                let (frames, c) = decode_in_chunks(&s, chunk);
                assert_eq!(frames.len(), 5, "prefix {prefix:02X?} chunk {chunk}");
                assert_eq!(
                    c.dropped_bytes(),
                    prefix.len() as u64,
                    "prefix {prefix:02X?}"
                );
            }
        }
    }

    #[test]
    fn bad_frame_then_good_frame() {
        let mut bad = ACCEL_1G;
        bad[10] ^= 0x01;
        let mut s = bad.to_vec();
        s.extend_from_slice(&YAW_90);
        let (frames, c) = decode_in_chunks(&s, 1);
        assert_eq!(
            frames,
            vec![Frame {
                kind: 0x53,
                payload: YAW_90[2..10].try_into().unwrap()
            }]
        );
        // The bad frame's header fails its sum (1 byte), the other ten bytes
        // hold no 0x55 and are skipped as bad header bytes.
        assert_eq!(c.bad_checksum, 1);
        assert_eq!(c.bad_header, 10);
        assert_eq!(c.unknown_type, 0);
    }

    #[test]
    fn truncated_frame_followed_by_frame_is_recovered() {
        // A frame cut after 6 bytes (a byte lost on the line), then a good one:
        // the good frame's header lies inside the candidate window and must
        // still be found.
        let mut s = ACCEL_1G[..6].to_vec();
        s.extend_from_slice(&YAW_90);
        let (frames, c) = decode_in_chunks(&s, 1);
        assert_eq!(frames.len(), 1);
        assert_eq!(frames[0].kind, 0x53);
        assert_eq!(c.dropped_bytes(), 6);
    }

    #[test]
    fn unknown_type_drops_one_byte() {
        let mut s = vec![0x55, 0x61];
        s.extend_from_slice(&ACCEL_1G);
        let (frames, c) = decode_in_chunks(&s, 2);
        assert_eq!(frames.len(), 1);
        assert_eq!(c.unknown_type, 1);
        assert_eq!(c.bad_header, 1);
    }
}
