//! NMEA 0183 heading output for chartplotters, autopilots and gpsd.
//!
//! ```text
//!  ATT record ─► encoder (gate, rate limit) ─► sentences (the daemon sends them)
//! ```
//! [`sentence`] frames any sentence (`$`, checksum, CRLF, 82-character
//! limit); one file per sentence kind ([`hdt`], [`ths`], [`hdm`], [`hdg`],
//! [`rot`], [`xdr`]) formats its fields; [`encoder`] decides from each ATT record
//! what may be said.
//!
//! Invariants: no heading value (HDT, THS, HDM, HDG) unless the record says
//! `mag_st` "N"; HDT only when the declination is known (`[location]` or
//! `heading.declination_deg`), since a magnetic heading sent as true is
//! wrong by the declination (THS then says `V` with no heading); nothing is ever repeated, so when the sensor
//! goes quiet or stale the sentences stop.

pub mod encoder;
pub mod hdg;
pub mod hdm;
pub mod hdt;
pub mod rot;
pub mod sentence;
pub mod ths;
pub mod xdr;

pub use encoder::{Encoder, EncoderConfig};

/// Talker of the heading sentences: magnetic compass.
pub const TALKER: &str = "HC";
/// Talker of the transducer sentence: integrated instrumentation.
pub const XDR_TALKER: &str = "II";

/// A configured talker ID: two upper-case letters or digits, used for
/// every sentence instead of [`TALKER`] and [`XDR_TALKER`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Talker([u8; 2]);

impl Talker {
    /// `"HE"` → a talker; `None` unless two upper-case ASCII letters or digits.
    pub fn parse(text: &str) -> Option<Talker> {
        let b = text.as_bytes();
        let ok = |c: u8| c.is_ascii_uppercase() || c.is_ascii_digit();
        (b.len() == 2 && ok(b[0]) && ok(b[1])).then(|| Talker([b[0], b[1]]))
    }

    /// The two letters.
    pub fn as_str(&self) -> &str {
        // two ASCII bytes, checked in `parse`
        std::str::from_utf8(&self.0).unwrap_or(TALKER)
    }
}
