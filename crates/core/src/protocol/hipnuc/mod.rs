//! HiPNUC binary protocol (HI226, HI229, CH100, CH110, ...), the HI91 packet.
//!
//! ```text
//!  byte 0    1    2..=3         4..=5         6 .. 6+LEN
//!      0x5A 0xA5 LEN (u16 LE)  CRC (u16 LE)  PAYLOAD (LEN ≤ 506 bytes)
//!  CRC = CRC-16/XMODEM over bytes 0..=3, then over the payload
//! ```
//! The payload's first byte tags its content; 0x91 ("HI91") is the one
//! nine-axis packet this daemon reads ([`hi91`]). Axes are the module's as
//! printed; `[device] mounting` turns them into the body frame.
//! [`decoder`] frames the stream, [`hi91`] gives the payload its meaning and
//! writes it (simulator, tests), [`source`] turns frames into samples.

pub mod decoder;
pub mod hi91;
pub mod source;

pub use decoder::{Decoder, Frame};
pub use source::Source;

/// The two sync bytes every frame starts with.
pub const SYNC: [u8; 2] = [0x5A, 0xA5];
/// Sync, length and CRC.
pub const HEADER_LEN: usize = 6;
/// Largest payload the protocol allows.
pub const MAX_PAYLOAD: usize = 506;

/// The frame's CRC: over the sync and length bytes, then the payload.
pub fn crc(header4: &[u8], payload: &[u8]) -> u16 {
    use crate::protocol::crc16::update;
    update(update(0, header4), payload)
}

/// A whole frame around `payload` (truncated to [`MAX_PAYLOAD`]).
pub fn frame(payload: &[u8]) -> Vec<u8> {
    let payload = &payload[..payload.len().min(MAX_PAYLOAD)];
    let len = (payload.len() as u16).to_le_bytes();
    let head = [SYNC[0], SYNC[1], len[0], len[1]];
    let c = crc(&head, payload).to_le_bytes();
    let mut f = Vec::with_capacity(HEADER_LEN + payload.len());
    f.extend_from_slice(&head);
    f.extend_from_slice(&c);
    f.extend_from_slice(payload);
    f
}
