//! WitMotion binary protocol (WT901, JY901, HWT905, WT901C TTL/232).
//!
//! ```text
//!  byte 0   1     2 ..= 9            10
//!      0x55 TYPE  8 payload bytes    SUM = (byte0 + ... + byte9) & 0xFF
//! ```
//! Payload words are little-endian `i16`. [`decoder`] frames the byte stream,
//! [`packet`] gives each frame its meaning, [`encoder`] writes frames (for the
//! simulator and for tests), [`source`] turns frames into samples,
//! [`command`] writes the module's configuration (only when configured).

pub mod assembler;
pub mod command;
pub mod decoder;
pub mod encoder;
pub mod packet;
pub mod source;

pub use decoder::{DecodeCounters, Decoder, Frame};
pub use packet::{Packet, Scales};
pub use source::Source;

/// Every frame starts with this byte.
pub const HEADER: u8 = 0x55;
/// Length of every frame, header and sum included.
pub const FRAME_LEN: usize = 11;

/// Frame types this family defines (0x50..=0x5A, 0x5F register read reply).
/// Anything else after a 0x55 is not a frame start.
pub fn is_known_type(kind: u8) -> bool {
    (0x50..=0x5A).contains(&kind) || kind == 0x5F
}

/// The checksum of the first ten bytes of a frame.
pub fn checksum(bytes: &[u8]) -> u8 {
    bytes.iter().fold(0u8, |s, b| s.wrapping_add(*b))
}
