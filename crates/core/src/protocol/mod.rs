//! Module wire protocols. Each family has a sans-IO decoder: push bytes in,
//! pull packets out, count every byte dropped and why. No decoder reads a
//! clock or a file.
//!
//! ```text
//!  bytes ─► ModuleDecoder ─► one family's SampleSource ─► Sample
//!             (fixed by configuration, or detected from the bytes: `auto`)
//! ```
//! [`ModuleDecoder`] is what the core drives: it owns the family's
//! [`SampleSource`] (or, with `auto`, runs every family side by side until
//! one of them proves itself), numbers samples in stream order, and stamps
//! samples without module time from a synthetic clock when asked (files).

pub mod counters;
pub mod crc16;
pub mod detect;
pub mod hipnuc;
pub mod scan;
pub mod source;
pub mod vectornav;
pub mod witmotion;

pub use counters::DecodeCounters;
pub use detect::Detector;
pub use source::SampleSource;

use crate::sample::Sample;
use crate::time::Timestamp;
use witmotion::Scales;

/// A module family.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Protocol {
    /// WitMotion binary, 11-byte frames (WT901, JY901, HWT905).
    Witmotion,
    /// VectorNav ASCII `$VNYMR` (VN-100/200/300).
    Vectornav,
    /// HiPNUC binary HI91 (HI226, HI229, CH100, CH110).
    Hipnuc,
}

impl Protocol {
    /// Every family, in the order auto-detection tries them.
    pub const ALL: [Protocol; 3] = [Protocol::Witmotion, Protocol::Vectornav, Protocol::Hipnuc];

    /// The configuration and capture-header name.
    pub fn name(self) -> &'static str {
        match self {
            Protocol::Witmotion => "witmotion",
            Protocol::Vectornav => "vectornav",
            Protocol::Hipnuc => "hipnuc",
        }
    }

    /// The family a configuration names (`witmotion`, `vectornav`, `hipnuc`).
    pub fn from_name(name: &str) -> Option<Protocol> {
        Protocol::ALL.into_iter().find(|p| p.name() == name)
    }

    /// A fresh decoder for this family.
    pub fn source(self, scales: Scales) -> Box<dyn SampleSource> {
        match self {
            Protocol::Witmotion => Box::new(witmotion::Source::new(scales)),
            Protocol::Vectornav => Box::new(vectornav::Source::new()),
            Protocol::Hipnuc => Box::new(hipnuc::Source::new()),
        }
    }
}

/// What the configuration says: one family, or detect it from the bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProtocolSetting {
    /// This family only.
    Fixed(Protocol),
    /// Whichever family the bytes prove.
    Auto,
}

impl Default for ProtocolSetting {
    fn default() -> ProtocolSetting {
        ProtocolSetting::Fixed(Protocol::Witmotion)
    }
}

impl ProtocolSetting {
    /// The name the configuration uses.
    pub fn name(self) -> &'static str {
        match self {
            ProtocolSetting::Fixed(p) => p.name(),
            ProtocolSetting::Auto => "auto",
        }
    }

    /// A setting from its configured name (a family, or `auto`).
    pub fn from_name(name: &str) -> Option<ProtocolSetting> {
        match name {
            "auto" => Some(ProtocolSetting::Auto),
            n => Protocol::from_name(n).map(ProtocolSetting::Fixed),
        }
    }
}

enum Inner {
    Fixed(Protocol, Box<dyn SampleSource>),
    Detecting(Detector),
}

/// The core's decoder: bytes in, numbered samples out, whatever the family.
pub struct ModuleDecoder {
    inner: Inner,
    next_seq: u64,
    /// Samples without module time are stamped `start + seq / rate_hz`.
    synthetic: Option<(Timestamp, f64)>,
}

impl ModuleDecoder {
    /// A decoder for `setting`; `scales` are WitMotion's full-scale ranges.
    pub fn new(setting: ProtocolSetting, scales: Scales) -> ModuleDecoder {
        let inner = match setting {
            ProtocolSetting::Fixed(p) => Inner::Fixed(p, p.source(scales)),
            ProtocolSetting::Auto => Inner::Detecting(Detector::new(scales)),
        };
        ModuleDecoder {
            inner,
            next_seq: 0,
            synthetic: None,
        }
    }

    /// For streams without read times (files).
    pub fn with_synthetic_clock(mut self, start: Timestamp, rate_hz: f64) -> ModuleDecoder {
        self.synthetic = Some((start, rate_hz));
        self
    }

    /// The family in use; `None` while `auto` has not decided yet.
    pub fn protocol(&self) -> Option<Protocol> {
        match &self.inner {
            Inner::Fixed(p, _) => Some(*p),
            Inner::Detecting(_) => None,
        }
    }

    /// Takes bytes read at `host_time`; completed samples go to `out`.
    pub fn push(&mut self, bytes: &[u8], host_time: Timestamp, out: &mut Vec<Sample>) {
        let from = out.len();
        match &mut self.inner {
            Inner::Fixed(_, src) => src.push(bytes, host_time, out),
            Inner::Detecting(d) => {
                if let Some((p, src)) = d.push(bytes, host_time, out) {
                    self.inner = Inner::Fixed(p, src);
                }
            }
        }
        self.stamp(&mut out[from..]);
    }

    /// Ends the stream.
    pub fn finish(&mut self, out: &mut Vec<Sample>) {
        let from = out.len();
        if let Inner::Fixed(_, src) = &mut self.inner {
            src.finish(out);
        }
        self.stamp(&mut out[from..]);
    }

    fn stamp(&mut self, samples: &mut [Sample]) {
        for s in samples {
            s.seq = self.next_seq;
            self.next_seq += 1;
            if let (false, Some((start, rate))) = (s.module_time, self.synthetic) {
                s.time = start.add_secs(s.seq as f64 / rate);
            }
        }
    }

    /// What was decoded and dropped so far (the detector's count while detecting).
    pub fn counters(&self) -> DecodeCounters {
        match &self.inner {
            Inner::Fixed(_, src) => src.counters(),
            Inner::Detecting(d) => d.counters(),
        }
    }

    /// Output cycles that carried no usable field.
    pub fn empty_cycles(&self) -> u64 {
        match &self.inner {
            Inner::Fixed(_, src) => src.empty_cycles(),
            Inner::Detecting(_) => 0,
        }
    }
}
