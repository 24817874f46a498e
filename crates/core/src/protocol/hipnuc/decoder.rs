//! Frame decoder: push bytes, pull checked [`Frame`]s.
//!
//! Invariants: a frame is returned only if it starts `5A A5`, its length is
//! at most [`MAX_PAYLOAD`] and its CRC matches. On any doubt exactly one byte
//! is dropped and the scan restarts, so a frame that starts inside a broken
//! one is never lost. Every dropped byte is counted under one reason. After
//! the caller drains [`Decoder::next_frame`] to `None`, fewer than
//! `HEADER_LEN + MAX_PAYLOAD` bytes stay buffered.

use super::{crc, HEADER_LEN, MAX_PAYLOAD, SYNC};
use crate::protocol::scan::ScanBuffer;
use crate::protocol::DecodeCounters;

/// One checked frame's payload, and how many stream bytes the frame took.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Frame {
    /// The payload, CRC checked.
    pub payload: Vec<u8>,
    /// Length of the whole frame, bytes.
    pub len: usize,
}

/// HiPNUC frame decoder: push bytes, pull checked frames.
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

    /// Counts bytes a caller dropped after framing (unknown payloads).
    pub fn counters_mut(&mut self) -> &mut DecodeCounters {
        &mut self.counters
    }

    /// The next checked frame, skipping (and counting) bytes that are not one.
    pub fn next_frame(&mut self) -> Option<Frame> {
        loop {
            let (skipped, found) = self.buf.skip_to(SYNC[0]);
            self.counters.bad_header += skipped as u64;
            if !found {
                return None;
            }
            let rest = self.buf.rest();
            if rest.len() < 2 {
                return None;
            }
            if rest[1] != SYNC[1] {
                self.counters.bad_header += 1;
                self.buf.advance(1);
                continue;
            }
            if rest.len() < 4 {
                return None;
            }
            let len = usize::from(u16::from_le_bytes([rest[2], rest[3]]));
            if len > MAX_PAYLOAD {
                self.counters.bad_length += 1;
                self.buf.advance(1);
                continue;
            }
            if rest.len() < HEADER_LEN + len {
                return None;
            }
            let want = u16::from_le_bytes([rest[4], rest[5]]);
            let payload = &rest[HEADER_LEN..HEADER_LEN + len];
            if crc(&rest[..4], payload) != want {
                self.counters.bad_checksum += 1;
                self.buf.advance(1);
                continue;
            }
            let f = Frame {
                payload: payload.to_vec(),
                len: HEADER_LEN + len,
            };
            self.buf.advance(f.len);
            self.counters.frames += 1;
            return Some(f);
        }
    }

    /// What was decoded and dropped so far.
    pub fn counters(&self) -> DecodeCounters {
        self.counters
    }

    /// Bytes held, waiting for the rest of a frame.
    pub fn buffered(&self) -> usize {
        self.buf.buffered()
    }
}

#[cfg(test)]
mod tests {
    use super::super::{frame, hi91};
    use super::*;

    fn drain(d: &mut Decoder) -> Vec<Frame> {
        std::iter::from_fn(|| d.next_frame()).collect()
    }

    fn decode_in_chunks(bytes: &[u8], chunk: usize) -> (Vec<Frame>, DecodeCounters) {
        let mut d = Decoder::new();
        let mut out = Vec::new();
        for c in bytes.chunks(chunk) {
            d.push(c);
            out.extend(drain(&mut d));
            assert!(d.buffered() < HEADER_LEN + MAX_PAYLOAD, "unbounded buffer");
        }
        (out, d.counters())
    }

    fn stream() -> Vec<u8> {
        let mut s = frame(&hi91::VECTOR_PAYLOAD);
        // a payload full of sync bytes, and an empty one
        s.extend_from_slice(&frame(&[0x5A, 0xA5, 0x5A, 0xA5, 0x00]));
        s.extend_from_slice(&frame(&[]));
        s.extend_from_slice(&frame(&hi91::VECTOR_PAYLOAD));
        s
    }

    #[test]
    fn the_vector_frame_is_checked_byte_for_byte() {
        // Header of a 76-byte HI91 frame; the CRC computed independently
        // (crcmod's xmodem over 5A A5 4C 00 + payload).
        let f = frame(&hi91::VECTOR_PAYLOAD);
        assert_eq!(&f[..4], &[0x5A, 0xA5, 0x4C, 0x00]);
        assert_eq!(u16::from_le_bytes([f[4], f[5]]), hi91::VECTOR_CRC);
        let (frames, c) = decode_in_chunks(&stream(), 4096);
        assert_eq!(frames.len(), 4);
        assert_eq!(frames[0].payload, hi91::VECTOR_PAYLOAD);
        assert_eq!(frames[1].payload, [0x5A, 0xA5, 0x5A, 0xA5, 0x00]);
        assert!(frames[2].payload.is_empty());
        assert_eq!(c.frames, 4);
        assert_eq!(c.dropped_bytes(), 0);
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
            vec![0x5A],
            vec![0x5A, 0x5A],
            vec![0x5A, 0xA5, 0x4C],
            vec![0x5A, 0xA5, 0xFF, 0xFF],
            vec![0x11, 0x5A, 0xA5, 0x01, 0x00, 0x00, 0x00, 0x91],
        ] {
            let mut s = prefix.clone();
            s.extend_from_slice(&stream());
            for chunk in [1, 5, 64, 4096] {
                let (frames, c) = decode_in_chunks(&s, chunk);
                assert_eq!(frames.len(), 4, "prefix {prefix:02X?} chunk {chunk}");
                assert_eq!(c.dropped_bytes(), prefix.len() as u64, "{prefix:02X?}");
            }
        }
    }

    #[test]
    fn bad_frame_then_good_frame() {
        let mut bad = frame(&hi91::VECTOR_PAYLOAD);
        bad[40] ^= 0x10;
        let good = frame(&hi91::VECTOR_PAYLOAD);
        let mut s = bad.clone();
        s.extend_from_slice(&good);
        let (frames, c) = decode_in_chunks(&s, 1);
        assert_eq!(frames.len(), 1);
        assert_eq!(c.bad_checksum, 1);
        assert_eq!(c.dropped_bytes(), bad.len() as u64);
    }

    #[test]
    fn garbage_between_frames_in_random_chunks_loses_no_frame() {
        let mut rng = crate::rng::Rng::new(12);
        let f = frame(&hi91::VECTOR_PAYLOAD);
        let mut s = Vec::new();
        let mut garbage = 0u64;
        for _ in 0..2000 {
            let n = (rng.uniform() * 120.0) as usize;
            for _ in 0..n {
                // sync bytes are common in this garbage, to make it hard
                let b = match rng.next_u64() % 8 {
                    0 => 0x5A,
                    1 => 0xA5,
                    _ => (rng.next_u64() >> 56) as u8,
                };
                s.push(b);
            }
            garbage += n as u64;
            s.extend_from_slice(&f);
        }
        let mut d = Decoder::new();
        let (mut got, mut at) = (0, 0);
        while at < s.len() {
            let end = (at + 1 + (rng.uniform() * 98.0) as usize).min(s.len());
            d.push(&s[at..end]);
            at = end;
            while let Some(fr) = d.next_frame() {
                assert_eq!(fr.payload, hi91::VECTOR_PAYLOAD);
                got += 1;
            }
            assert!(d.buffered() < HEADER_LEN + MAX_PAYLOAD);
        }
        assert_eq!(got, 2000);
        assert_eq!(d.counters().dropped_bytes(), garbage);
    }

    #[test]
    fn impossible_length_drops_one_byte() {
        let mut s = vec![0x5A, 0xA5, 0xFB, 0x01]; // 507
        s.extend_from_slice(&frame(&hi91::VECTOR_PAYLOAD));
        let (frames, c) = decode_in_chunks(&s, 3);
        assert_eq!(frames.len(), 1);
        assert_eq!(c.bad_length, 1);
        assert_eq!(c.bad_header, 3);
    }
}
