//! The per-sample `ATT` line written by hand: the same bytes serde_json
//! writes for [`Att`], at a fraction of the cost (field names are constants,
//! numbers rounded to at most six decimals are printed from integers).
//!
//! `ATT` is the one record sent per sample, so it is the hot path of the
//! whole daemon (`replay` spent ~40 % of its time in serde_json's generic
//! float and map code). Every other record still goes through serde. The
//! tests compare this writer with serde_json's output for many random
//! records, and a field added to [`Att`] does not compile until it is
//! written here.

use super::att::Att;
use std::io::Write;

/// Appends `v` as serde_json would print it (shortest round-trip form).
///
/// Fast path: a finite value in [1e-5, 1e9) in magnitude (or zero) that is exactly a
/// decimal with at most six fractional digits (every rounded quantity here)
/// is printed from integers, trailing zeros trimmed, keeping one (`1.0`).
/// Doubles that close are spaced far below 1e-6, so no shorter decimal maps
/// to the same double and this is the shortest form. Anything else goes to
/// serde_json's own formatter.
pub fn write_f64(out: &mut Vec<u8>, v: f64) {
    // serde_json switches to exponent notation below 1e-5
    if v.is_finite() && v.abs() < 1e9 && (v == 0.0 || v.abs() >= 1e-5) {
        let scaled = v * 1e6;
        // nearest integer, half away from zero, without libm's round (a
        // software routine on baseline x86_64); a wrong pick fails the
        // exactness check below and takes the general path
        let n = (scaled + 0.5f64.copysign(scaled)) as i64;
        if n as f64 / 1e6 == v {
            if v.is_sign_negative() {
                out.push(b'-');
            }
            let n = n.unsigned_abs();
            let (int, frac) = (n / 1_000_000, (n % 1_000_000) as u32);
            write_u64(out, int);
            out.push(b'.');
            if frac == 0 {
                out.push(b'0');
                return;
            }
            // six digits as three pairs, then trailing zeros trimmed
            let mut buf = [0u8; 6];
            buf[0..2].copy_from_slice(&PAIRS[(frac / 10_000) as usize]);
            buf[2..4].copy_from_slice(&PAIRS[(frac / 100 % 100) as usize]);
            buf[4..6].copy_from_slice(&PAIRS[(frac % 100) as usize]);
            let mut len = 6;
            while buf[len - 1] == b'0' {
                len -= 1;
            }
            out.extend_from_slice(&buf[..len]);
            return;
        }
    }
    // not a short decimal (or not finite: serde_json's own choice, null)
    let _ = serde_json::to_writer(&mut *out, &v);
}

/// "00" to "99".
const PAIRS: [[u8; 2]; 100] = {
    let mut t = [[0u8; 2]; 100];
    let mut i = 0;
    while i < 100 {
        t[i] = [b'0' + (i / 10) as u8, b'0' + (i % 10) as u8];
        i += 1;
    }
    t
};

fn write_u64(out: &mut Vec<u8>, mut n: u64) {
    let mut buf = [0u8; 20];
    let mut i = buf.len();
    loop {
        i -= 1;
        buf[i] = b'0' + (n % 10) as u8;
        n /= 10;
        if n == 0 {
            break;
        }
    }
    out.extend_from_slice(&buf[i..]);
}

/// `Timestamp`'s Display (ISO 8601, milliseconds) without the formatter
/// machinery; years outside 0..=9999 take the general path.
fn write_time(out: &mut Vec<u8>, t: crate::time::Timestamp) {
    let ms = crate::time::Timestamp((t.0 as f64 / 1000.0).round() as i64 * 1000);
    let (y, mo, d, h, mi, s, us) = ms.to_civil();
    if !(0..=9999).contains(&y) {
        let _ = write!(out, "{t}");
        return;
    }
    let two = |out: &mut Vec<u8>, v: u32| {
        out.extend_from_slice(&[b'0' + (v / 10) as u8, b'0' + (v % 10) as u8])
    };
    let y = y as u32;
    two(out, y / 100);
    two(out, y % 100);
    out.push(b'-');
    two(out, mo);
    out.push(b'-');
    two(out, d);
    out.push(b'T');
    two(out, h);
    out.push(b':');
    two(out, mi);
    out.push(b':');
    two(out, s);
    out.push(b'.');
    let ms = us / 1000;
    out.extend_from_slice(&[
        b'0' + (ms / 100) as u8,
        b'0' + (ms / 10 % 10) as u8,
        b'0' + (ms % 10) as u8,
    ]);
    out.push(b'Z');
}

fn write_str(out: &mut Vec<u8>, s: &str) {
    if s.bytes()
        .all(|b| b >= 0x20 && b != b'"' && b != b'\\' && b < 0x7F)
    {
        out.push(b'"');
        out.extend_from_slice(s.as_bytes());
        out.push(b'"');
    } else {
        let _ = serde_json::to_writer(&mut *out, s);
    }
}

/// `,"key":value` for a present number; nothing for `None`.
fn field(out: &mut Vec<u8>, key: &[u8], v: Option<f64>) {
    if let Some(v) = v {
        out.extend_from_slice(key);
        write_f64(out, v);
    }
}

/// Appends `a` as one JSON object (no newline), byte for byte what
/// `serde_json::to_writer(out, a)` writes.
pub fn write_att(a: &Att, out: &mut Vec<u8>) {
    // exhaustive on purpose: a field added to Att does not compile here
    // until it is written
    let Att {
        class,
        device,
        time,
        heading,
        mag_st,
        mheading,
        heading_unc_deg,
        pitch,
        roll,
        rot,
        dip,
        mag_len,
        mag_x,
        mag_y,
        mag_z,
        acc_len,
        acc_x,
        acc_y,
        acc_z,
        gyro_x,
        gyro_y,
        gyro_z,
        temp,
    } = a;
    out.extend_from_slice(b"{\"class\":");
    write_str(out, class);
    out.extend_from_slice(b",\"device\":");
    write_str(out, device);
    out.extend_from_slice(b",\"time\":\"");
    write_time(out, *time);
    out.push(b'"');
    field(out, b",\"heading\":", *heading);
    out.extend_from_slice(b",\"mag_st\":");
    write_str(out, mag_st);
    field(out, b",\"mheading\":", *mheading);
    field(out, b",\"heading_unc_deg\":", *heading_unc_deg);
    field(out, b",\"pitch\":", *pitch);
    field(out, b",\"roll\":", *roll);
    field(out, b",\"rot\":", *rot);
    field(out, b",\"dip\":", *dip);
    field(out, b",\"mag_len\":", *mag_len);
    field(out, b",\"mag_x\":", *mag_x);
    field(out, b",\"mag_y\":", *mag_y);
    field(out, b",\"mag_z\":", *mag_z);
    field(out, b",\"acc_len\":", *acc_len);
    field(out, b",\"acc_x\":", *acc_x);
    field(out, b",\"acc_y\":", *acc_y);
    field(out, b",\"acc_z\":", *acc_z);
    field(out, b",\"gyro_x\":", *gyro_x);
    field(out, b",\"gyro_y\":", *gyro_y);
    field(out, b",\"gyro_z\":", *gyro_z);
    field(out, b",\"temp\":", *temp);
    out.push(b'}');
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::time::Timestamp;

    fn serde_f64(v: f64) -> String {
        serde_json::to_string(&v).unwrap()
    }

    fn fast_f64(v: f64) -> String {
        let mut out = Vec::new();
        write_f64(&mut out, v);
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn numbers_are_printed_exactly_as_serde_json_prints_them() {
        for v in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            0.5,
            9.8041,
            140.064,
            359.999,
            1e-7,
            123456.789,
            -0.0001,
            999_999_999.0,
            1e9,
            1e16,
            0.125393,
            1.0 / 3.0,
            f64::MIN_POSITIVE,
        ] {
            assert_eq!(fast_f64(v), serde_f64(v), "{v:e}");
        }
        let mut rng = Rng::new(9);
        for i in 0..200_000 {
            let x = (rng.uniform() - 0.5) * 10f64.powi((i % 12) - 3);
            let d = i % 7;
            let r = crate::report::round(x, d);
            assert_eq!(fast_f64(r), serde_f64(r), "{r:e} ({x:e} to {d} places)");
            assert_eq!(fast_f64(x), serde_f64(x), "{x:e}");
        }
    }

    fn random_att(rng: &mut Rng, device: &str) -> Att {
        let mut a = Att::new(device.into(), Timestamp(rng.next_u64() as i64 >> 20), "N");
        let mut f = |d: i32| {
            (rng.next_u64() % 4 != 0)
                .then(|| crate::report::round((rng.uniform() - 0.5) * 700.0, d))
        };
        a.heading = f(3);
        a.mheading = f(3);
        a.heading_unc_deg = f(2);
        a.pitch = f(3);
        a.roll = f(3);
        a.rot = f(1);
        a.dip = f(3);
        a.mag_len = f(6);
        a.mag_x = f(5);
        a.mag_y = f(4);
        a.mag_z = f(9);
        a.acc_len = f(4);
        a.acc_x = f(4);
        a.acc_y = f(4);
        a.acc_z = f(4);
        a.gyro_x = f(3);
        a.gyro_y = f(3);
        a.gyro_z = f(3);
        a.temp = f(2);
        a
    }

    #[test]
    fn times_are_printed_as_display_prints_them() {
        let mut rng = Rng::new(11);
        for i in 0..100_000 {
            // 1970 .. ~2120, and a few far ones
            let us = (rng.next_u64() % (150 * 365 * 86_400 * 1_000_000)) as i64;
            let t = Timestamp(if i % 1000 == 0 { -us * 100 } else { us });
            let mut out = Vec::new();
            write_time(&mut out, t);
            assert_eq!(String::from_utf8(out).unwrap(), t.to_string(), "{}", t.0);
        }
    }

    #[test]
    fn att_lines_are_byte_for_byte_serde_jsons() {
        let mut rng = Rng::new(5);
        for (i, dev) in ["/dev/imu0", "/tmp/a \"quoted\" \\ path", "ünï"]
            .iter()
            .cycle()
            .take(30_000)
            .enumerate()
        {
            let a = random_att(&mut rng, dev);
            let mut fast = Vec::new();
            write_att(&a, &mut fast);
            let slow = serde_json::to_vec(&a).unwrap();
            assert_eq!(
                String::from_utf8(fast).unwrap(),
                String::from_utf8(slow).unwrap(),
                "record {i}"
            );
        }
    }
}
