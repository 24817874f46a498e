//! VectorNav ASCII protocol (VN-100/200/300), the `$VNYMR` output.
//!
//! ```text
//!  $VNYMR,yaw,pitch,roll,magX,magY,magZ,accX,accY,accZ,gyrX,gyrY,gyrZ*XX\r\n
//!   └────────────── checked bytes: between '$' and '*' ──────────────┘
//!  *XX   = XOR of the checked bytes (two hex digits)
//!  *XXXX = CRC-16/XMODEM of the checked bytes (four hex digits)
//!  *XX   written literally (the letters) = "no check" (a module setting)
//! ```
//! Units: degrees (3-2-1 Euler, yaw = heading), Gauss, m/s², rad/s. The
//! module's body frame is NED (x forward, y right, z down); [`ymr`] converts
//! to ours (x forward, y left, z up) by negating y and z. [`decoder`] frames
//! the byte stream, [`ymr`] gives a line its meaning, [`encoder`] writes
//! lines (simulator, tests), [`source`] turns lines into samples.

pub mod decoder;
pub mod encoder;
pub mod source;
pub mod ymr;

pub use decoder::{Decoder, Line};
pub use source::Source;

/// Every line starts with this byte.
pub const START: u8 = b'$';
/// Longest line accepted, `$` to the line end inclusive. A `$VNYMR` line is
/// about 130 bytes; anything this long without a checksum is not a line.
pub const MAX_LINE: usize = 256;

/// XOR of the checked bytes.
pub fn xor_checksum(body: &[u8]) -> u8 {
    body.iter().fold(0, |x, b| x ^ b)
}

/// CRC-16/XMODEM of the checked bytes.
pub fn crc_checksum(body: &[u8]) -> u16 {
    super::crc16::crc16(body)
}
