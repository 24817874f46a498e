//! The meaning of each frame type, in physical units.
//!
//! Full-scale ranges are module settings (registers 0x20/0x21), so they come
//! from configuration ([`Scales`]); the datasheet defaults are 16 g and
//! 2000 °/s. Magnetometer words are raw counts with no fixed unit.

use super::decoder::Frame;
use crate::time::Timestamp;

/// Full-scale ranges used to turn words into units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scales {
    /// Accelerometer full scale, g.
    pub accel_range_g: f64,
    /// Gyroscope full scale, °/s.
    pub gyro_range_dps: f64,
}

impl Default for Scales {
    fn default() -> Scales {
        Scales {
            accel_range_g: 16.0,
            gyro_range_dps: 2000.0,
        }
    }
}

/// A decoded frame. Axes are the module's own (x, y, z as printed on it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Packet {
    /// 0x50: the module's clock; `None` if the fields are not a valid date.
    Time(Option<Timestamp>),
    /// 0x51: specific force (+1 g on an axis pointing up at rest).
    Accel {
        /// Specific force, g, sensor axes.
        accel_g: [f64; 3],
        /// Temperature, °C.
        temp_c: f64,
    },
    /// 0x52: angular rate.
    Gyro {
        /// Angular rate, °/s, sensor axes.
        gyro_dps: [f64; 3],
    },
    /// 0x53: the module's own Euler angles; yaw counter-clockwise positive.
    Angle {
        /// Roll, degrees (the module's own estimate).
        roll_deg: f64,
        /// Pitch, degrees (the module's own estimate).
        pitch_deg: f64,
        /// Yaw, degrees (the module's own estimate).
        yaw_deg: f64,
    },
    /// 0x54: magnetometer counts and the chip temperature.
    Mag {
        /// Raw counts, sensor axes.
        mag_raw: [i16; 3],
        /// Temperature, °C.
        temp_c: f64,
    },
    /// 0x59: orientation quaternion as sent (component order is disputed
    /// between datasheets, so it is passed on, not used).
    Quaternion {
        /// The module's own orientation estimate, in the order sent.
        q: [f64; 4],
    },
    /// A known type this daemon does not use (port status, pressure, GPS, ...).
    Other {
        /// The packet type byte.
        kind: u8,
    },
}

impl Packet {
    /// The meaning of one checked frame.
    #[inline(always)]
    pub fn parse(frame: &Frame, scales: &Scales) -> Packet {
        let w = |i| f64::from(frame.word(i));
        let scaled = |fs: f64| {
            [
                w(0) / 32768.0 * fs,
                w(1) / 32768.0 * fs,
                w(2) / 32768.0 * fs,
            ]
        };
        match frame.kind {
            0x50 => {
                let p = &frame.payload;
                let ms = u32::from(u16::from_le_bytes([p[6], p[7]]));
                Packet::Time(Timestamp::from_civil(
                    2000 + i32::from(p[0]),
                    u32::from(p[1]),
                    u32::from(p[2]),
                    u32::from(p[3]),
                    u32::from(p[4]),
                    u32::from(p[5]),
                    ms,
                ))
            }
            0x51 => Packet::Accel {
                accel_g: scaled(scales.accel_range_g),
                temp_c: w(3) / 100.0,
            },
            0x52 => Packet::Gyro {
                gyro_dps: scaled(scales.gyro_range_dps),
            },
            0x53 => {
                let [roll_deg, pitch_deg, yaw_deg] = scaled(180.0);
                Packet::Angle {
                    roll_deg,
                    pitch_deg,
                    yaw_deg,
                }
            }
            0x54 => Packet::Mag {
                mag_raw: [frame.word(0), frame.word(1), frame.word(2)],
                temp_c: w(3) / 100.0,
            },
            0x59 => Packet::Quaternion {
                q: [
                    w(0) / 32768.0,
                    w(1) / 32768.0,
                    w(2) / 32768.0,
                    w(3) / 32768.0,
                ],
            },
            kind => Packet::Other { kind },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::witmotion::{encoder, Decoder};

    fn parse(bytes: &[u8]) -> Packet {
        let mut d = Decoder::new();
        d.push(bytes);
        Packet::parse(&d.next_frame().expect("a frame"), &Scales::default())
    }

    #[test]
    fn vectors_in_units() {
        assert_eq!(
            parse(&[0x55, 0x51, 0, 0, 0, 0, 0x00, 0x08, 0xC4, 0x09, 0x7B]),
            Packet::Accel {
                accel_g: [0.0, 0.0, 1.0],
                temp_c: 25.0
            }
        );
        assert_eq!(
            parse(&[0x55, 0x53, 0, 0, 0, 0, 0x00, 0x40, 0, 0, 0xE8]),
            Packet::Angle {
                roll_deg: 0.0,
                pitch_deg: 0.0,
                yaw_deg: 90.0
            }
        );
    }

    #[test]
    fn time_packet_round_trip_and_invalid_date() {
        let t = Timestamp::from_civil(2026, 12, 14, 16, 5, 9, 250).unwrap();
        assert_eq!(parse(&encoder::time(t)), Packet::Time(Some(t)));
        let bad = encoder::encode(0x50, [26, 13, 1, 0, 0, 0, 0, 0]);
        assert_eq!(parse(&bad), Packet::Time(None));
    }

    #[test]
    fn configured_ranges_scale_words() {
        let s = Scales {
            accel_range_g: 4.0,
            gyro_range_dps: 250.0,
        };
        let f = encoder::gyro([125.0, -62.5, 0.0], &s);
        let mut d = Decoder::new();
        d.push(&f);
        assert_eq!(
            Packet::parse(&d.next_frame().unwrap(), &s),
            Packet::Gyro {
                gyro_dps: [125.0, -62.5, 0.0]
            }
        );
    }
}
