//! `$VNYMR` writer: the inverse of [`super::ymr`], for the simulator and the
//! tests. Field widths follow the module's own output.

use super::ymr::{ned_to_flu, Ymr};
use super::{crc_checksum, xor_checksum};
use crate::geometry::G_MS2;

/// Which check a line carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Check {
    /// `*XX`: the XOR of the sentence's bytes.
    Xor,
    /// `*XXXX`: CRC-16 of the sentence's bytes.
    Crc,
    /// The literal `XX`: the module is set to send no check.
    None,
}

/// The checked bytes of a `$VNYMR` line.
pub fn body(y: &Ymr) -> String {
    let [mx, my, mz] = y.mag_gauss;
    let [ax, ay, az] = y.accel_ms2;
    let [gx, gy, gz] = y.gyro_rads;
    format!(
        "VNYMR,{:+08.3},{:+08.3},{:+08.3},{mx:+07.4},{my:+07.4},{mz:+07.4},{ax:+07.3},{ay:+07.3},{az:+07.3},{gx:+09.6},{gy:+09.6},{gz:+09.6}",
        y.yaw_deg, y.pitch_deg, y.roll_deg
    )
}

/// A whole line, `$` to CR LF.
pub fn line(body: &str, check: Check) -> String {
    match check {
        Check::Xor => format!("${body}*{:02X}\r\n", xor_checksum(body.as_bytes())),
        Check::Crc => format!("${body}*{:04X}\r\n", crc_checksum(body.as_bytes())),
        Check::None => format!("${body}*XX\r\n"),
    }
}

/// A line from quantities in our body frame (x forward, y left, z up):
/// accelerometer g, gyro °/s, field Gauss, and the module's Euler angles.
pub fn from_body(
    accel_g: [f64; 3],
    gyro_dps: [f64; 3],
    mag_gauss: [f64; 3],
    yaw_pitch_roll_deg: [f64; 3],
    check: Check,
) -> String {
    let y = Ymr {
        yaw_deg: yaw_pitch_roll_deg[0],
        pitch_deg: yaw_pitch_roll_deg[1],
        roll_deg: yaw_pitch_roll_deg[2],
        mag_gauss: ned_to_flu(mag_gauss),
        accel_ms2: ned_to_flu(accel_g.map(|a| a * G_MS2)),
        gyro_rads: ned_to_flu(gyro_dps.map(f64::to_radians)),
    };
    line(&body(&y), check)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_the_protocol_vector() {
        let y = Ymr::parse(b"VNYMR,+006.380,+000.023,-001.953,+1.0640,-0.2531,+3.0614,+00.005,+00.344,-09.758,-0.001222,-0.000450,-0.001218").unwrap();
        let b = body(&y);
        assert_eq!(
            line(&b, Check::Xor),
            "$VNYMR,+006.380,+000.023,-001.953,+1.0640,-0.2531,+3.0614,+00.005,+00.344,-09.758,-0.001222,-0.000450,-0.001218*67\r\n"
        );
        assert!(line(&b, Check::Crc).ends_with("*4BAE\r\n"));
        assert!(line(&b, Check::None).ends_with("*XX\r\n"));
    }

    #[test]
    fn body_frame_round_trip() {
        let l = from_body(
            [0.1, -0.2, 0.97],
            [10.0, -20.0, 30.0],
            [0.2, -0.1, -0.45],
            [270.0, 5.0, -3.0],
            Check::Crc,
        );
        let mut d = super::super::Decoder::new();
        d.push(l.as_bytes());
        let b = Ymr::parse(&d.next_line().unwrap().body).unwrap().to_body();
        for i in 0..3 {
            assert!((b.accel_g[i] - [0.1, -0.2, 0.97][i]).abs() < 1e-3);
            assert!((b.gyro_dps[i] - [10.0, -20.0, 30.0][i]).abs() < 1e-3);
            assert!((b.mag_gauss[i] - [0.2, -0.1, -0.45][i]).abs() < 1e-4);
        }
    }
}
