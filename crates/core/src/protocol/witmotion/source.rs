//! WitMotion frames → packets → samples: the [`Decoder`], the packet meanings
//! under the configured [`Scales`], and the cycle [`Assembler`].

use super::{Decoder, Packet, Scales};
use crate::protocol::witmotion::assembler::Assembler;
use crate::protocol::{DecodeCounters, SampleSource};
use crate::sample::Sample;
use crate::time::Timestamp;

/// WitMotion bytes → samples.
#[derive(Debug)]
pub struct Source {
    decoder: Decoder,
    assembler: Assembler,
    scales: Scales,
}

impl Source {
    /// A source with nothing decoded yet; `scales` are the module's full-scale ranges.
    pub fn new(scales: Scales) -> Source {
        Source {
            decoder: Decoder::new(),
            assembler: Assembler::new(),
            scales,
        }
    }
}

impl SampleSource for Source {
    fn push(&mut self, bytes: &[u8], host_time: Timestamp, out: &mut Vec<Sample>) {
        self.decoder.push(bytes);
        while let Some(frame) = self.decoder.next_frame() {
            let packet = Packet::parse(&frame, &self.scales);
            self.assembler.push(&packet, host_time, out);
        }
    }

    fn finish(&mut self, out: &mut Vec<Sample>) {
        self.assembler.finish(out);
    }

    fn counters(&self) -> DecodeCounters {
        self.decoder.counters()
    }

    fn empty_cycles(&self) -> u64 {
        self.assembler.empty_cycles
    }
}
