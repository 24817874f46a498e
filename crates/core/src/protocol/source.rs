//! [`SampleSource`]: what every module family gives the core. Bytes in (with
//! the host time they were read at), [`Sample`]s out, every dropped byte
//! counted. Implementations are sans-IO and read no clock.

use super::DecodeCounters;
use crate::sample::Sample;
use crate::time::Timestamp;

/// One module family's bytes → samples.
pub trait SampleSource: Send {
    /// Takes bytes read at `host_time`; completed samples go to `out`.
    /// Their `seq` is the source's own; the caller may renumber.
    fn push(&mut self, bytes: &[u8], host_time: Timestamp, out: &mut Vec<Sample>);
    /// Ends the stream: a sample still waiting for its last part is emitted.
    fn finish(&mut self, out: &mut Vec<Sample>);
    /// What was decoded and dropped so far.
    fn counters(&self) -> DecodeCounters;
    /// Output cycles that held no sensor data at all.
    fn empty_cycles(&self) -> u64 {
        0
    }
}
