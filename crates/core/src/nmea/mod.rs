//! NMEA 0183 heading output for chartplotters, autopilots and gpsd.
//!
//! ```text
//!  ATT record ─► encoder (gate, rate limit) ─► sentences (the daemon sends them)
//! ```
//! [`sentence`] frames any sentence (`$`, checksum, CRLF, 82-character
//! limit); one file per sentence kind ([`hdt`], [`hdm`], [`hdg`], [`rot`],
//! [`xdr`]) formats its fields; [`encoder`] decides from each ATT record
//! what may be said.
//!
//! Invariants: no heading sentence (HDT, HDM, HDG) unless the record says
//! `mag_st` "N"; HDT only when the declination is known (`[location]` or
//! `heading.declination_deg`), since a magnetic heading sent as true is
//! wrong by the declination; nothing is ever repeated, so when the sensor
//! goes quiet or stale the sentences stop.

pub mod encoder;
pub mod hdg;
pub mod hdm;
pub mod hdt;
pub mod rot;
pub mod sentence;
pub mod xdr;

pub use encoder::{Encoder, EncoderConfig};

/// Talker of the heading sentences: magnetic compass.
pub const TALKER: &str = "HC";
/// Talker of the transducer sentence: integrated instrumentation.
pub const XDR_TALKER: &str = "II";
