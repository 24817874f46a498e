//! NMEA 0183 heading output for chartplotters, autopilots and gpsd.
//!
//! ```text
//!  ATT line (broadcast) ─► encoder (gate, rate limit) ─► sentences ─► TCP clients
//! ```
//! [`sentence`] frames any sentence (`$`, checksum, CRLF, 82-character
//! limit); one file per sentence kind ([`hdt`], [`hdm`], [`hdg`], [`rot`],
//! [`xdr`]) formats its fields; [`encoder`] decides from each ATT record
//! what may be said; [`server`] is the TCP fan-out.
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
pub mod server;
pub mod xdr;

/// What `[output] nmea_tcp` and its companions configure.
#[derive(Clone, Debug, PartialEq)]
pub struct NmeaOutput {
    /// Address to listen on (loopback unless the user binds elsewhere).
    pub addr: std::net::SocketAddr,
    /// Most bursts per second of sample time.
    pub rate_hz: f64,
    /// Whether `heading` is true heading (a location or declination is set).
    pub declination_known: bool,
}

/// Talker of the heading sentences: magnetic compass.
pub const TALKER: &str = "HC";
/// Talker of the transducer sentence: integrated instrumentation.
pub const XDR_TALKER: &str = "II";
