//! HI91: the nine-axis payload, 76 bytes, little-endian.
//!
//! ```text
//!  off  0   tag = 0x91        u8
//!       1   status            u16
//!       3   temperature, °C   i8
//!       4   pressure, Pa      f32
//!       8   time, ms          u32   (since power-on: not a date)
//!      12   acc x y z, g      f32 ×3
//!      24   gyro x y z, °/s   f32 ×3
//!      36   mag x y z, µT     f32 ×3
//!      48   roll pitch yaw, ° f32 ×3
//!      60   quaternion w x y z f32 ×4
//! ```

/// The payload tag.
pub const TAG: u8 = 0x91;
/// The payload length.
pub const LEN: usize = 76;

/// The HI91 payload: one full IMU sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hi91 {
    /// Module status bits.
    pub status: u16,
    /// Temperature, °C.
    pub temp_c: i8,
    /// Air pressure, Pa.
    pub pressure_pa: f32,
    /// Module time, ms since its start.
    pub time_ms: u32,
    /// Specific force, g, sensor axes.
    pub accel_g: [f32; 3],
    /// Angular rate, °/s, sensor axes.
    pub gyro_dps: [f32; 3],
    /// Magnetic field, µT, sensor axes.
    pub mag_ut: [f32; 3],
    /// The module's own Euler angles: roll, pitch, yaw.
    pub euler_deg: [f32; 3],
    /// w, x, y, z.
    pub quaternion: [f32; 4],
}

fn f32_at(p: &[u8], off: usize) -> f32 {
    f32::from_le_bytes([p[off], p[off + 1], p[off + 2], p[off + 3]])
}

fn f32x<const N: usize>(p: &[u8], off: usize) -> [f32; N] {
    std::array::from_fn(|i| f32_at(p, off + 4 * i))
}

impl Hi91 {
    /// `None` unless the payload is a 76-byte HI91 with finite sensor values
    /// (extra items after it are ignored).
    pub fn parse(p: &[u8]) -> Option<Hi91> {
        if p.len() < LEN || p[0] != TAG {
            return None;
        }
        let h = Hi91 {
            status: u16::from_le_bytes([p[1], p[2]]),
            temp_c: p[3] as i8,
            pressure_pa: f32_at(p, 4),
            time_ms: u32::from_le_bytes([p[8], p[9], p[10], p[11]]),
            accel_g: f32x(p, 12),
            gyro_dps: f32x(p, 24),
            mag_ut: f32x(p, 36),
            euler_deg: f32x(p, 48),
            quaternion: f32x(p, 60),
        };
        let finite = h
            .accel_g
            .iter()
            .chain(&h.gyro_dps)
            .chain(&h.mag_ut)
            .all(|v| v.is_finite());
        finite.then_some(h)
    }

    /// The payload bytes (little-endian), as the module sends them.
    pub fn encode(&self) -> [u8; LEN] {
        let mut p = [0u8; LEN];
        p[0] = TAG;
        p[1..3].copy_from_slice(&self.status.to_le_bytes());
        p[3] = self.temp_c as u8;
        p[4..8].copy_from_slice(&self.pressure_pa.to_le_bytes());
        p[8..12].copy_from_slice(&self.time_ms.to_le_bytes());
        let floats = self
            .accel_g
            .iter()
            .chain(&self.gyro_dps)
            .chain(&self.mag_ut)
            .chain(&self.euler_deg)
            .chain(&self.quaternion);
        for (i, v) in floats.enumerate() {
            p[12 + 4 * i..16 + 4 * i].copy_from_slice(&v.to_le_bytes());
        }
        p
    }
}

/// A payload with known values (written independently with Python's
/// `struct.pack('<BHbfI3f3f3f3f4f', ...)`) and its frame's CRC.
#[cfg(test)]
pub const VECTOR_PAYLOAD: [u8; LEN] = [
    0x91, 0x00, 0x00, 0x19, 0x80, 0xE6, 0xC5, 0x47, 0x40, 0xE2, 0x01, 0x00, 0x00, 0x00, 0x00, 0x00,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0xC0, 0x3F, 0x00, 0x00, 0x20, 0xC0,
    0x00, 0x00, 0x80, 0x3E, 0x00, 0x00, 0xA0, 0x41, 0x00, 0x00, 0xA0, 0xC0, 0x00, 0x00, 0x20, 0xC2,
    0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00, 0xC0, 0x00, 0x00, 0xB4, 0x42, 0x00, 0x00, 0x80, 0x3F,
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,
];
/// The CRC of the frame holding [`VECTOR_PAYLOAD`].
#[cfg(test)]
pub const VECTOR_CRC: u16 = 0xCBB2;

#[cfg(test)]
mod tests {
    use super::*;

    fn vector() -> Hi91 {
        Hi91 {
            status: 0,
            temp_c: 25,
            pressure_pa: 101_325.0,
            time_ms: 123_456,
            accel_g: [0.0, 0.0, 1.0],
            gyro_dps: [1.5, -2.5, 0.25],
            mag_ut: [20.0, -5.0, -40.0],
            euler_deg: [1.0, -2.0, 90.0],
            quaternion: [1.0, 0.0, 0.0, 0.0],
        }
    }

    #[test]
    fn the_vector_parses_and_encodes_byte_for_byte() {
        assert_eq!(Hi91::parse(&VECTOR_PAYLOAD), Some(vector()));
        assert_eq!(vector().encode(), VECTOR_PAYLOAD);
    }

    #[test]
    fn short_other_or_non_finite_payloads_are_refused() {
        assert_eq!(Hi91::parse(&VECTOR_PAYLOAD[..75]), None);
        let mut p = VECTOR_PAYLOAD;
        p[0] = 0x92;
        assert_eq!(Hi91::parse(&p), None);
        let mut v = vector();
        v.mag_ut[1] = f32::NAN;
        assert_eq!(Hi91::parse(&v.encode()), None);
    }
}
