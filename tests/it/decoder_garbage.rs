//! The decoder under 10 MB of random bytes interleaved with 100,000 valid
//! frames, delivered in random chunks of 1-99 bytes: every valid frame is
//! decoded, memory stays bounded, and the per-reason counters equal those
//! of a reference that applies the resync rule byte by byte to the whole
//! stream at once. The same stream through the whole core does not panic
//! and counts the same.

use headingd_core::pipeline::{CoreConfig, Pipeline};
use headingd_core::protocol::witmotion::{checksum, is_known_type, DecodeCounters, Decoder, Frame};
use headingd_core::protocol::witmotion::{FRAME_LEN, HEADER};
use headingd_core::rng::Rng;
use headingd_core::time::Timestamp;

const FRAMES: usize = 100_000;
const GARBAGE: usize = 10 * 1024 * 1024;

/// The resync rule, spelled out: at each position, a frame if the header,
/// type and sum are right, else drop one byte for its reason.
fn reference(b: &[u8]) -> (Vec<Frame>, DecodeCounters) {
    let mut c = DecodeCounters::default();
    let mut frames = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i] != HEADER {
            c.bad_header += 1;
        } else if i + 1 < b.len() && !is_known_type(b[i + 1]) {
            c.unknown_type += 1;
        } else if i + FRAME_LEN > b.len() {
            break;
        } else if checksum(&b[i..i + FRAME_LEN - 1]) != b[i + FRAME_LEN - 1] {
            c.bad_checksum += 1;
        } else {
            frames.push(Frame {
                kind: b[i + 1],
                payload: b[i + 2..i + 10].try_into().unwrap(),
            });
            c.frames += 1;
            i += FRAME_LEN;
            continue;
        }
        i += 1;
    }
    (frames, c)
}

#[test]
fn ten_megabytes_of_garbage_and_a_hundred_thousand_frames() {
    let mut rng = Rng::new(2026);
    let mut stream = Vec::with_capacity(GARBAGE + FRAMES * FRAME_LEN);
    let mut planted = Vec::with_capacity(FRAMES);
    let kinds: Vec<u8> = (0x50..=0x5A).chain([0x5F]).collect();
    let mut garbage_left = GARBAGE;
    for f in 0..FRAMES {
        // garbage rich in 0x55 and in known types, so false starts abound
        let n = if f + 1 == FRAMES {
            garbage_left
        } else {
            (rng.next_u64() % 200) as usize
        };
        let n = n.min(garbage_left);
        garbage_left -= n;
        for k in 0..n {
            let r = rng.next_u64();
            let mut b = match r % 4 {
                0 => HEADER,
                1 => kinds[(r >> 8) as usize % kinds.len()],
                _ => (r >> 16) as u8,
            };
            // no frame start in the 10 bytes before a planted frame: a false
            // candidate there could (rightly) swallow the frame's header
            if n - k < FRAME_LEN && b == HEADER {
                b = 0x00;
            }
            stream.push(b);
        }
        let kind = kinds[(rng.next_u64() % kinds.len() as u64) as usize];
        let payload: [u8; 8] = rng.next_u64().to_le_bytes();
        let mut frame = vec![HEADER, kind];
        frame.extend_from_slice(&payload);
        frame.push(checksum(&frame));
        stream.extend_from_slice(&frame);
        planted.push(Frame { kind, payload });
    }
    assert!(stream.len() >= GARBAGE + FRAMES * FRAME_LEN);

    let (want_frames, want) = reference(&stream);
    let mut d = Decoder::new();
    let mut core = Pipeline::new(CoreConfig::default());
    let mut records = Vec::new();
    let mut got = Vec::with_capacity(want_frames.len());
    let mut off = 0;
    while off < stream.len() {
        let n = (1 + rng.next_u64() % 99) as usize;
        let chunk = &stream[off..(off + n).min(stream.len())];
        off += chunk.len();
        d.push(chunk);
        got.extend(std::iter::from_fn(|| d.next_frame()));
        assert!(
            d.buffered() < FRAME_LEN,
            "decoder holds {} bytes",
            d.buffered()
        );
        core.push(chunk, Timestamp(off as i64), &mut records);
        records.clear();
    }
    assert_eq!(d.counters(), want, "per-reason counters");
    assert_eq!(got, want_frames);
    // every planted frame came through, in order (plus the few that the
    // random garbage happened to form)
    let mut it = got.iter();
    for (i, p) in planted.iter().enumerate() {
        assert!(it.any(|g| g == p), "planted frame {i} lost");
    }
    assert!(want.bad_header > 0 && want.unknown_type > 0 && want.bad_checksum > 0);
    assert_eq!(
        want.frames * FRAME_LEN as u64 + want.dropped_bytes() + d.buffered() as u64,
        stream.len() as u64,
        "every byte accounted for once"
    );
    assert_eq!(
        core.counters().decode,
        want,
        "the core counts as the decoder does"
    );
}
