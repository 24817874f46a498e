//! `protocol = "auto"`: which family the bytes are.
//!
//! Every family's decoder reads the same bytes side by side; the first to
//! pass [`CONFIRM_FRAMES`] checked frames wins, and its decoder, which has
//! seen every byte from the start, carries on alone: the samples it made
//! while the others were still guessing are kept. A random byte passes a
//! WitMotion frame check with odds of about 1 in 10⁶ and the CRC-checked
//! families far less, so three frames is proof, not a guess. Pure: the baud
//! probe (`crate::baud`) drives it the same way for every rate it tries.

use super::witmotion::Scales;
use super::{DecodeCounters, Protocol, SampleSource};
use crate::sample::Sample;
use crate::time::Timestamp;

/// Checked frames a family must pass to be taken.
pub const CONFIRM_FRAMES: u64 = 3;

/// Tries every family on the same bytes until one proves itself.
pub struct Detector {
    candidates: Vec<(Protocol, Box<dyn SampleSource>, Vec<Sample>)>,
    bytes_seen: u64,
}

impl Detector {
    /// A detector with no bytes seen.
    pub fn new(scales: Scales) -> Detector {
        Detector {
            candidates: Protocol::ALL
                .into_iter()
                .map(|p| (p, p.source(scales), Vec::new()))
                .collect(),
            bytes_seen: 0,
        }
    }

    /// Feeds every candidate. When one is proven, returns it with its
    /// decoder; the samples it made so far are appended to `out`.
    pub fn push(
        &mut self,
        bytes: &[u8],
        host_time: Timestamp,
        out: &mut Vec<Sample>,
    ) -> Option<(Protocol, Box<dyn SampleSource>)> {
        self.bytes_seen += bytes.len() as u64;
        for (_, src, samples) in &mut self.candidates {
            src.push(bytes, host_time, samples);
        }
        let won = self
            .candidates
            .iter()
            .position(|(_, src, _)| src.counters().frames >= CONFIRM_FRAMES)?;
        let (p, src, mut samples) = self.candidates.swap_remove(won);
        out.append(&mut samples);
        Some((p, src))
    }

    /// Undecided: every byte so far counts as one no family could frame yet.
    pub fn counters(&self) -> DecodeCounters {
        DecodeCounters {
            bad_header: self.bytes_seen,
            ..DecodeCounters::default()
        }
    }

    /// Bytes looked at so far.
    pub fn bytes_seen(&self) -> u64 {
        self.bytes_seen
    }
}
