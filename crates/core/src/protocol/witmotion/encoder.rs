//! Frame and payload writers: the inverse of [`super::packet`], used by the
//! simulator and by tests. Values are scaled and saturated to `i16` exactly as
//! a module would.

use super::{checksum, packet::Scales, FRAME_LEN, HEADER};
use crate::time::Timestamp;

/// One 11-byte frame with its sum.
pub fn encode(kind: u8, payload: [u8; 8]) -> [u8; FRAME_LEN] {
    let mut f = [0u8; FRAME_LEN];
    f[0] = HEADER;
    f[1] = kind;
    f[2..10].copy_from_slice(&payload);
    f[10] = checksum(&f[..10]);
    f
}

fn words(w: [i16; 4]) -> [u8; 8] {
    let mut p = [0u8; 8];
    for (i, v) in w.iter().enumerate() {
        p[2 * i..2 * i + 2].copy_from_slice(&v.to_le_bytes());
    }
    p
}

/// `value / full_scale * 32768`, rounded and saturated.
fn to_word(value: f64, full_scale: f64) -> i16 {
    (value / full_scale * 32768.0)
        .round()
        .clamp(-32768.0, 32767.0) as i16
}

fn temp_word(temp_c: f64) -> i16 {
    (temp_c * 100.0).round().clamp(-32768.0, 32767.0) as i16
}

/// The 0x50 time frame for `t` (UTC).
pub fn time(t: Timestamp) -> [u8; FRAME_LEN] {
    let (y, mo, d, h, mi, s, us) = t.to_civil();
    let ms = (us / 1000) as u16;
    let yy = (y - 2000).clamp(0, 255) as u8;
    let p = [
        yy,
        mo as u8,
        d as u8,
        h as u8,
        mi as u8,
        s as u8,
        ms as u8,
        (ms >> 8) as u8,
    ];
    encode(0x50, p)
}

/// The 0x51 accelerometer frame.
pub fn accel(accel_g: [f64; 3], temp_c: f64, scales: &Scales) -> [u8; FRAME_LEN] {
    let r = scales.accel_range_g;
    encode(
        0x51,
        words([
            to_word(accel_g[0], r),
            to_word(accel_g[1], r),
            to_word(accel_g[2], r),
            temp_word(temp_c),
        ]),
    )
}

/// The 0x52 gyroscope frame.
pub fn gyro(gyro_dps: [f64; 3], scales: &Scales) -> [u8; FRAME_LEN] {
    let r = scales.gyro_range_dps;
    encode(
        0x52,
        words([
            to_word(gyro_dps[0], r),
            to_word(gyro_dps[1], r),
            to_word(gyro_dps[2], r),
            0,
        ]),
    )
}

/// The module's own Euler angles, in its convention (yaw counter-clockwise).
pub fn angle(roll_deg: f64, pitch_deg: f64, yaw_deg: f64) -> [u8; FRAME_LEN] {
    let wrap = |a: f64| (a + 180.0).rem_euclid(360.0) - 180.0;
    encode(
        0x53,
        words([
            to_word(wrap(roll_deg), 180.0),
            to_word(wrap(pitch_deg), 180.0),
            to_word(wrap(yaw_deg), 180.0),
            0,
        ]),
    )
}

/// The 0x54 magnetometer frame.
pub fn mag(mag_counts: [i16; 3], temp_c: f64) -> [u8; FRAME_LEN] {
    encode(
        0x54,
        words([
            mag_counts[0],
            mag_counts[1],
            mag_counts[2],
            temp_word(temp_c),
        ]),
    )
}

/// The 0x59 quaternion frame.
pub fn quaternion(q: [f64; 4]) -> [u8; FRAME_LEN] {
    encode(
        0x59,
        words([
            to_word(q[0], 1.0),
            to_word(q[1], 1.0),
            to_word(q[2], 1.0),
            to_word(q[3], 1.0),
        ]),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_the_protocol_vectors() {
        let s = Scales::default();
        assert_eq!(
            accel([0.0, 0.0, 1.0], 25.0, &s),
            [0x55, 0x51, 0x00, 0x00, 0x00, 0x00, 0x00, 0x08, 0xC4, 0x09, 0x7B]
        );
        assert_eq!(
            angle(0.0, 0.0, 90.0),
            [0x55, 0x53, 0x00, 0x00, 0x00, 0x00, 0x00, 0x40, 0x00, 0x00, 0xE8]
        );
        assert_eq!(
            encode(0x52, [0x55, 0x55, 0x55, 0, 0, 0, 0, 0]),
            [0x55, 0x52, 0x55, 0x55, 0x55, 0x00, 0x00, 0x00, 0x00, 0x00, 0xA6]
        );
    }

    #[test]
    fn saturates_instead_of_wrapping() {
        let s = Scales::default();
        let f = accel([100.0, -100.0, 0.0], 0.0, &s);
        assert_eq!(i16::from_le_bytes([f[2], f[3]]), i16::MAX);
        assert_eq!(i16::from_le_bytes([f[4], f[5]]), i16::MIN);
    }
}
