//! Line decoder: push bytes, pull checked [`Line`]s.
//!
//! Invariants: a line is returned only if it starts with `$`, holds printable
//! ASCII up to a `*`, and its check (XOR, CRC-16 or the literal "no check")
//! matches, followed by CR and/or LF. On any doubt exactly one byte (the `$`)
//! is dropped and the scan restarts, so a line that starts inside a broken
//! one is never lost. Every dropped byte is counted under one reason. After
//! the caller drains [`Decoder::next_line`] to `None`, fewer than
//! [`MAX_LINE`] bytes stay buffered.

use super::{crc_checksum, xor_checksum, MAX_LINE, START};
use crate::protocol::scan::ScanBuffer;
use crate::protocol::DecodeCounters;

/// One checked line: the bytes between `$` and `*`, and how many bytes of
/// the stream it took (start to line end).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Line {
    /// The sentence between `$` and `*`, checksum checked.
    pub body: Vec<u8>,
    /// Length of the whole line, bytes.
    pub len: usize,
}

/// VectorNav ASCII decoder: push bytes, pull checked sentences.
#[derive(Debug, Default)]
pub struct Decoder {
    buf: ScanBuffer,
    counters: DecodeCounters,
}

/// Longest check field: four hex digits.
const MAX_CHECK: usize = 4;

fn hex(digits: &[u8]) -> Option<u16> {
    let s = std::str::from_utf8(digits).ok()?;
    u16::from_str_radix(s, 16).ok()
}

fn check_matches(body: &[u8], check: &[u8]) -> bool {
    match check.len() {
        2 if check == b"XX" => true,
        2 => hex(check) == Some(u16::from(xor_checksum(body))),
        4 => hex(check) == Some(crc_checksum(body)),
        _ => false,
    }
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

    /// Counts bytes a caller dropped after framing (unknown or malformed lines).
    pub fn counters_mut(&mut self) -> &mut DecodeCounters {
        &mut self.counters
    }

    /// The next checked line, or `None` when more bytes are needed.
    pub fn next_line(&mut self) -> Option<Line> {
        loop {
            let (skipped, found) = self.buf.skip_to(START);
            self.counters.bad_header += skipped as u64;
            if !found {
                return None;
            }
            let rest = self.buf.rest();
            // The checked bytes end at '*'; anything else that is not
            // printable, or a new '$', means this line is broken.
            let stop = rest[1..]
                .iter()
                .position(|&b| b == b'*' || b == START || !(0x20..0x7F).contains(&b));
            let star = match stop {
                None if rest.len() >= MAX_LINE => {
                    self.counters.bad_length += 1;
                    self.buf.advance(1);
                    continue;
                }
                None => return None,
                Some(i) if rest[1 + i] != b'*' => {
                    self.counters.malformed += 1;
                    self.buf.advance(1);
                    continue;
                }
                Some(i) => 1 + i,
            };
            let after = &rest[star + 1..];
            let term = after
                .iter()
                .take(MAX_CHECK + 1)
                .position(|&b| b == b'\r' || b == b'\n');
            let Some(k) = term else {
                if after.len() > MAX_CHECK {
                    self.counters.bad_checksum += 1;
                    self.buf.advance(1);
                    continue;
                }
                return None;
            };
            let body = &rest[1..star];
            if !check_matches(body, &after[..k]) {
                self.counters.bad_checksum += 1;
                self.buf.advance(1);
                continue;
            }
            let mut end = star + 1 + k + 1;
            if after[k] == b'\r' {
                match rest.get(end) {
                    None => return None, // is an LF coming?
                    Some(b'\n') => end += 1,
                    Some(_) => {}
                }
            }
            let line = Line {
                body: body.to_vec(),
                len: end,
            };
            self.buf.advance(end);
            self.counters.frames += 1;
            return Some(line);
        }
    }

    /// What was decoded and dropped so far.
    pub fn counters(&self) -> DecodeCounters {
        self.counters
    }

    /// Bytes held waiting for the rest of a line.
    pub fn buffered(&self) -> usize {
        self.buf.buffered()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The protocol notes' vector, with its XOR and with its CRC.
    const BODY: &str = "VNYMR,+006.380,+000.023,-001.953,+1.0640,-0.2531,+3.0614,+00.005,+00.344,-09.758,-0.001222,-0.000450,-0.001218";

    fn xor_line() -> String {
        format!("${BODY}*67\r\n")
    }
    fn crc_line() -> String {
        format!("${BODY}*4BAE\r\n")
    }

    fn drain(d: &mut Decoder) -> Vec<Line> {
        std::iter::from_fn(|| d.next_line()).collect()
    }

    fn decode_in_chunks(bytes: &[u8], chunk: usize) -> (Vec<Line>, DecodeCounters) {
        let mut d = Decoder::new();
        let mut out = Vec::new();
        for c in bytes.chunks(chunk) {
            d.push(c);
            out.extend(drain(&mut d));
            assert!(d.buffered() < MAX_LINE, "unbounded buffer");
        }
        (out, d.counters())
    }

    fn stream() -> Vec<u8> {
        let mut s = xor_line().into_bytes();
        s.extend_from_slice(crc_line().as_bytes());
        s.extend_from_slice(format!("${BODY}*XX\r\n").as_bytes());
        s.extend_from_slice(b"$VNQMR,1*");
        s.extend_from_slice(format!("{:02X}\n", xor_checksum(b"VNQMR,1")).as_bytes());
        s
    }

    #[test]
    fn protocol_vectors_pass_their_checks() {
        assert_eq!(xor_checksum(BODY.as_bytes()), 0x67);
        assert_eq!(crc_checksum(BODY.as_bytes()), 0x4BAE);
        let (lines, c) = decode_in_chunks(&stream(), 1000);
        assert_eq!(lines.len(), 4);
        for l in &lines[..3] {
            assert_eq!(l.body, BODY.as_bytes());
        }
        assert_eq!(lines[0].len, xor_line().len());
        assert_eq!(lines[1].len, crc_line().len());
        assert_eq!(lines[3].body, b"VNQMR,1");
        assert_eq!(c.frames, 4);
        assert_eq!(c.dropped_bytes(), 0);
    }

    #[test]
    fn every_chunk_size_gives_the_same_lines() {
        crate::protocol::scan::assert_same_at_every_chunk_size(&stream(), decode_in_chunks);
    }

    #[test]
    fn garbage_prefix_is_counted_and_skipped() {
        for prefix in [
            &b""[..],
            b"\x00",
            b"$",
            b"$$",
            b"$VNYMR,+006",
            b"*67\r\n",
            b"\xFF$VN\x01\r\n$VNYMR,1*00\r\n",
        ] {
            let mut s = prefix.to_vec();
            s.extend_from_slice(&stream());
            for chunk in [1, 3, 17, 1000] {
                let (lines, c) = decode_in_chunks(&s, chunk);
                assert_eq!(lines.len(), 4, "prefix {prefix:02X?} chunk {chunk}");
                assert_eq!(c.dropped_bytes(), prefix.len() as u64, "{prefix:02X?}");
            }
        }
    }

    #[test]
    fn bad_line_then_good_line() {
        // one flipped bit in the checked bytes
        let mut s = xor_line().into_bytes();
        s[10] ^= 0x01;
        s.extend_from_slice(crc_line().as_bytes());
        let (lines, c) = decode_in_chunks(&s, 1);
        assert_eq!(lines.len(), 1);
        assert_eq!(lines[0].len, crc_line().len());
        // the '$' fails its check; the rest holds no '$' and is skipped
        assert_eq!(c.bad_checksum, 1);
        assert_eq!(c.bad_header, xor_line().len() as u64 - 1);
    }

    #[test]
    fn a_line_cut_short_does_not_hide_the_next() {
        let mut s = xor_line().as_bytes()[..40].to_vec();
        s.extend_from_slice(crc_line().as_bytes());
        let (lines, c) = decode_in_chunks(&s, 1);
        assert_eq!(lines.len(), 1);
        assert_eq!(c.malformed, 1);
        assert_eq!(c.dropped_bytes(), 40);
    }

    #[test]
    fn garbage_between_lines_in_random_chunks_loses_no_line() {
        let mut rng = crate::rng::Rng::new(11);
        let mut s = Vec::new();
        let (mut garbage, mut lines) = (0u64, 0usize);
        for i in 0..2000 {
            let n = (rng.uniform() * 120.0) as usize;
            for _ in 0..n {
                s.push((rng.next_u64() >> 56) as u8);
            }
            garbage += n as u64;
            let l = if i % 2 == 0 { xor_line() } else { crc_line() };
            s.extend_from_slice(l.as_bytes());
            lines += 1;
        }
        let mut d = Decoder::new();
        let mut got = 0;
        let mut at = 0;
        while at < s.len() {
            let n = 1 + (rng.uniform() * 98.0) as usize;
            let end = (at + n).min(s.len());
            d.push(&s[at..end]);
            at = end;
            while let Some(l) = d.next_line() {
                assert_eq!(l.body, BODY.as_bytes());
                got += 1;
            }
            assert!(d.buffered() < MAX_LINE);
        }
        assert_eq!(got, lines);
        assert_eq!(d.counters().dropped_bytes(), garbage);
    }

    #[test]
    fn an_endless_line_is_bounded() {
        let mut s = vec![b'$'];
        s.extend(std::iter::repeat_n(b'1', 1000));
        s.extend_from_slice(xor_line().as_bytes());
        let (lines, c) = decode_in_chunks(&s, 7);
        assert_eq!(lines.len(), 1);
        assert_eq!(c.bad_length, 1);
        assert_eq!(c.dropped_bytes(), 1001);
    }
}
