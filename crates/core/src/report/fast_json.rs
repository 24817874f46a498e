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

/// A record's numbers and field names, gathered in a fixed buffer on the
/// stack and copied into the output once: one copy per run of fields
/// instead of one short copy per key, sign, digit group and point.
pub(crate) struct Tail {
    b: [u8; TAIL],
    n: usize,
}

/// Room for every field written between two flushes: a key is at most 24
/// bytes, a number at most 25 (serde_json's longest f64, or 17 on the fast
/// path), and no run holds more than 20 fields. `put` refuses rather than
/// overflows.
const TAIL: usize = 1024;

impl Tail {
    pub(crate) fn new() -> Tail {
        Tail {
            b: [0u8; TAIL],
            n: 0,
        }
    }

    #[inline(always)]
    pub(crate) fn put(&mut self, s: &[u8]) {
        if let Some(dst) = self.b.get_mut(self.n..self.n + s.len()) {
            dst.copy_from_slice(s);
            self.n += s.len();
        }
    }

    #[inline(always)]
    fn byte(&mut self, c: u8) {
        if let Some(dst) = self.b.get_mut(self.n) {
            *dst = c;
            self.n += 1;
        }
    }

    /// Moves what was gathered to `out`.
    pub(crate) fn flush(&mut self, out: &mut Vec<u8>) {
        out.extend_from_slice(&self.b[..self.n]);
        self.n = 0;
    }

    /// `v` as serde_json prints it; see [`write_f64`].
    pub(crate) fn num(&mut self, v: f64) {
        // serde_json switches to exponent notation below 1e-5
        if v.is_finite() && v.abs() < 1e9 && (v == 0.0 || v.abs() >= 1e-5) {
            let scaled = v * 1e6;
            // nearest integer, half away from zero, without libm's round (a
            // software routine on baseline x86_64); a wrong pick fails the
            // exactness check below and takes the general path
            let n = (scaled + 0.5f64.copysign(scaled)) as i64;
            if n as f64 / 1e6 == v {
                // sign, at most 9 integer digits, point, 6 fractional digits
                let mut d = [0u8; 17];
                let mut i = 10;
                let n = n.unsigned_abs();
                let (mut int, frac) = (n / 1_000_000, (n % 1_000_000) as u32);
                loop {
                    i -= 1;
                    d[i] = b'0' + (int % 10) as u8;
                    int /= 10;
                    if int == 0 {
                        break;
                    }
                }
                if v.is_sign_negative() {
                    i -= 1;
                    d[i] = b'-';
                }
                d[10] = b'.';
                let end = if frac == 0 {
                    d[11] = b'0';
                    12
                } else {
                    // six digits as three pairs, then trailing zeros trimmed
                    d[11..13].copy_from_slice(&PAIRS[(frac / 10_000) as usize]);
                    d[13..15].copy_from_slice(&PAIRS[(frac / 100 % 100) as usize]);
                    d[15..17].copy_from_slice(&PAIRS[(frac % 100) as usize]);
                    let mut end = 17;
                    while d[end - 1] == b'0' {
                        end -= 1;
                    }
                    end
                };
                self.put(&d[i..end]);
                return;
            }
        }
        // not a short decimal (or not finite: serde_json's own choice, null)
        let mut d = [0u8; 32];
        let mut w = &mut d[..];
        if serde_json::to_writer(&mut w, &v).is_ok() {
            let len = 32 - w.len();
            self.put(&d[..len]);
        }
    }

    /// `key` then `v`, for a present number; nothing for `None`.
    #[inline(always)]
    pub(crate) fn field(&mut self, key: &[u8], v: Option<f64>) {
        if let Some(v) = v {
            self.put(key);
            self.num(v);
        }
    }

    /// `[a,b,c]`.
    pub(crate) fn array3(&mut self, v: &[f64; 3]) {
        self.byte(b'[');
        self.num(v[0]);
        self.byte(b',');
        self.num(v[1]);
        self.byte(b',');
        self.num(v[2]);
        self.byte(b']');
    }

    /// A decimal integer.
    pub(crate) fn uint(&mut self, mut n: u64) {
        let mut d = [0u8; 20];
        let mut i = d.len();
        loop {
            i -= 1;
            d[i] = b'0' + (n % 10) as u8;
            n /= 10;
            if n == 0 {
                break;
            }
        }
        self.put(&d[i..]);
    }

    /// `Timestamp`'s Display (ISO 8601, milliseconds) in quotes, without
    /// the formatter machinery; years outside 0..=9999 take the general path.
    pub(crate) fn time(&mut self, t: crate::time::Timestamp) {
        // `Display`'s rounding, bit for bit
        let ms = super::round_half_away(t.0 as f64 / 1000.0);
        let ms = crate::time::Timestamp(ms as i64 * 1000);
        let (y, mo, d, h, mi, s, us) = ms.to_civil();
        if !(0..=9999).contains(&y) {
            let text = format!("\"{t}\"");
            self.put(text.as_bytes());
            return;
        }
        let two = |v: u32| [b'0' + (v / 10) as u8, b'0' + (v % 10) as u8];
        let y = y as u32;
        let ms = us / 1000;
        let (yh, yl, mo, d, h, mi, s) = (
            two(y / 100),
            two(y % 100),
            two(mo),
            two(d),
            two(h),
            two(mi),
            two(s),
        );
        self.put(&[
            b'"',
            yh[0],
            yh[1],
            yl[0],
            yl[1],
            b'-',
            mo[0],
            mo[1],
            b'-',
            d[0],
            d[1],
            b'T',
            h[0],
            h[1],
            b':',
            mi[0],
            mi[1],
            b':',
            s[0],
            s[1],
            b'.',
            b'0' + (ms / 100) as u8,
            b'0' + (ms / 10 % 10) as u8,
            b'0' + (ms % 10) as u8,
            b'Z',
            b'"',
        ]);
    }
}

/// Appends `v` as serde_json would print it (shortest round-trip form).
///
/// Fast path: a finite value in [1e-5, 1e9) in magnitude (or zero) that is exactly a
/// decimal with at most six fractional digits (every rounded quantity here)
/// is printed from integers, trailing zeros trimmed, keeping one (`1.0`).
/// Doubles that close are spaced far below 1e-6, so no shorter decimal maps
/// to the same double and this is the shortest form. Anything else goes to
/// serde_json's own formatter.
pub fn write_f64(out: &mut Vec<u8>, v: f64) {
    let mut t = Tail::new();
    t.num(v);
    t.flush(out);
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

#[cfg(test)]
fn write_time(out: &mut Vec<u8>, t: crate::time::Timestamp) {
    let mut b = Tail::new();
    b.time(t);
    // without the quotes
    out.extend_from_slice(&b.b[1..b.n - 1]);
}

/// Whether `s` is printable ASCII without `"` and `\\`: JSON that needs no
/// escape. Every byte is tested (no early exit), so the loop is vectorised.
#[inline]
fn plain(s: &str) -> bool {
    s.bytes().fold(true, |ok, b| {
        ok & (b.wrapping_sub(0x20) < 0x5F) & (b != b'"') & (b != b'\\')
    })
}

/// A JSON string: as is when it needs no escape, else through serde_json.
pub(crate) fn write_str(out: &mut Vec<u8>, s: &str) {
    if plain(s) {
        out.push(b'"');
        out.extend_from_slice(s.as_bytes());
        out.push(b'"');
    } else {
        let _ = serde_json::to_writer(&mut *out, s);
    }
}

/// A string known to need no escape (a `&'static str` of the core's own),
/// into the tail; anything else is flushed and goes through [`write_str`].
pub(crate) fn tail_str(t: &mut Tail, out: &mut Vec<u8>, s: &str) {
    if s.len() <= 32 && plain(s) {
        t.byte(b'"');
        t.put(s.as_bytes());
        t.byte(b'"');
    } else {
        t.flush(out);
        write_str(out, s);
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
    out.reserve(512 + device.len());
    let mut t = Tail::new();
    t.put(b"{\"class\":");
    tail_str(&mut t, out, class);
    t.put(b",\"device\":");
    tail_str(&mut t, out, device);
    t.put(b",\"time\":");
    t.time(*time);
    t.field(b",\"heading\":", *heading);
    t.put(b",\"mag_st\":");
    tail_str(&mut t, out, mag_st);
    t.field(b",\"mheading\":", *mheading);
    t.field(b",\"heading_unc_deg\":", *heading_unc_deg);
    t.field(b",\"pitch\":", *pitch);
    t.field(b",\"roll\":", *roll);
    t.field(b",\"rot\":", *rot);
    t.field(b",\"dip\":", *dip);
    t.field(b",\"mag_len\":", *mag_len);
    t.field(b",\"mag_x\":", *mag_x);
    t.field(b",\"mag_y\":", *mag_y);
    t.field(b",\"mag_z\":", *mag_z);
    t.field(b",\"acc_len\":", *acc_len);
    t.field(b",\"acc_x\":", *acc_x);
    t.field(b",\"acc_y\":", *acc_y);
    t.field(b",\"acc_z\":", *acc_z);
    t.field(b",\"gyro_x\":", *gyro_x);
    t.field(b",\"gyro_y\":", *gyro_y);
    t.field(b",\"gyro_z\":", *gyro_z);
    t.field(b",\"temp\":", *temp);
    t.byte(b'}');
    t.flush(out);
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
