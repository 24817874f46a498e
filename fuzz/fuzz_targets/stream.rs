//! Fuzz target: arbitrary bytes, in arbitrary chunks, through the decoder
//! and the whole pure core. Invariants checked on every input:
//! - no panic;
//! - every byte is accounted for exactly once: as part of a frame, as a
//!   dropped byte under one reason, or still buffered (fewer than 11);
//! - every record is valid JSON with no null (NaN/Inf never reach the wire).
//!
//! The first byte picks the chunk size (1..=64), as the serial port would
//! cut the stream. Run: see README, "Fuzzing".
#![no_main]

use headingd_core::pipeline::{CoreConfig, Pipeline};
use headingd_core::protocol::witmotion::{Decoder, FRAME_LEN};
use headingd_core::time::Timestamp;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&first, bytes)) = data.split_first() else {
        return;
    };
    let chunk = usize::from(first % 64) + 1;
    let mut d = Decoder::new();
    let mut p = Pipeline::new(CoreConfig::default());
    let mut records = Vec::new();
    let mut line = Vec::new();
    for (i, c) in bytes.chunks(chunk).enumerate() {
        d.push(c);
        while d.next_frame().is_some() {}
        assert!(d.buffered() < FRAME_LEN, "decoder holds {} bytes", d.buffered());
        p.push(c, Timestamp(i as i64 * 1000), &mut records);
    }
    p.finish(&mut records);
    let k = d.counters();
    assert_eq!(
        k.frames * FRAME_LEN as u64 + k.dropped_bytes() + d.buffered() as u64,
        bytes.len() as u64,
        "bytes not accounted for: {k:?}"
    );
    assert_eq!(p.counters().decode, k, "the core decodes as the decoder does");
    for r in records {
        line.clear();
        r.write_json(&mut line);
        let v: serde_json::Value = serde_json::from_slice(&line).expect("valid JSON");
        let text = v.to_string();
        assert!(!text.contains("null"), "a null on the wire: {text}");
    }
});
