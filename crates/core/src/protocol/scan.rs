//! The byte window every decoder scans: bytes pushed in at the back,
//! consumed from the front, compacted now and then. One place for the
//! bookkeeping all three families share; each decoder keeps only its own
//! framing rules.
//!
//! Invariant: after a decoder has drained its frames, fewer bytes than one
//! frame stay here, so memory is bounded by the largest push.

/// A window of received bytes that decoders scan for frames: appended at the end, consumed from the front, compacted now and then.
#[derive(Debug, Default)]
pub struct ScanBuffer {
    buf: Vec<u8>,
    pos: usize,
}

impl ScanBuffer {
    /// Appends bytes read from the port.
    pub fn push(&mut self, bytes: &[u8]) {
        if self.pos > 0 && self.pos >= self.buf.len() / 2 {
            self.buf.drain(..self.pos);
            self.pos = 0;
        }
        self.buf.extend_from_slice(bytes);
    }

    /// The bytes not yet consumed.
    pub fn rest(&self) -> &[u8] {
        &self.buf[self.pos..]
    }

    /// Consumes `n` bytes (at most what is there).
    pub fn advance(&mut self, n: usize) {
        self.pos = (self.pos + n).min(self.buf.len());
    }

    /// Drops everything before the next `sync` byte and returns how many
    /// bytes that was; `None` (everything dropped) if there is none yet.
    pub fn skip_to(&mut self, sync: u8) -> (usize, bool) {
        let rest = self.rest();
        match rest.iter().position(|&b| b == sync) {
            Some(n) => {
                self.pos += n;
                (n, true)
            }
            None => {
                let n = rest.len();
                self.pos = self.buf.len();
                (n, false)
            }
        }
    }

    /// Bytes held waiting for the rest of a frame.
    pub fn buffered(&self) -> usize {
        self.buf.len() - self.pos
    }
}

/// The test every decoder owes: the same stream, pushed whole and in
/// pieces of every size from one byte up, gives the same items and drops
/// nothing. `decode(bytes, chunk)` runs a fresh decoder over `bytes`.
#[cfg(test)]
pub(crate) fn assert_same_at_every_chunk_size<T: PartialEq + std::fmt::Debug>(
    stream: &[u8],
    decode: impl Fn(&[u8], usize) -> (Vec<T>, super::DecodeCounters),
) {
    let (whole, _) = decode(stream, stream.len());
    for chunk in 1..=stream.len() {
        let (items, c) = decode(stream, chunk);
        assert_eq!(items, whole, "chunk size {chunk}");
        assert_eq!(c.dropped_bytes(), 0, "chunk size {chunk}");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skips_to_sync_and_compacts() {
        let mut b = ScanBuffer::default();
        b.push(b"xxAyy");
        assert_eq!(b.skip_to(b'A'), (2, true));
        assert_eq!(b.rest(), b"Ayy");
        b.advance(10);
        assert_eq!(b.buffered(), 0);
        b.push(b"zz");
        assert_eq!(b.skip_to(b'A'), (2, false));
        assert_eq!(b.buffered(), 0);
    }
}
