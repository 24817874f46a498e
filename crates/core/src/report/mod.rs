//! Records for clients, and their encoding as newline-delimited JSON with
//! gpsd's field names. Unknown values are omitted (`Option::None`), never sent
//! as NaN or 0. Encoding is pure and allocation-light: records are written
//! into a caller's buffer.

pub mod att;
pub mod cal;
pub mod cal_json;
pub mod fast_json;
pub mod status;
pub mod version;

pub use att::Att;
pub use cal::Cal;
pub use status::{DeviceState, Status};
pub use version::Version;

/// Anything the core reports. `Att` is the per-sample variant and stays
/// unboxed; the rare `Cal` is boxed.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq)]
pub enum Record {
    /// One sample's attitude report.
    Att(Att),
    /// The calibration report.
    Cal(Box<Cal>),
}

/// Writes a stream of records as JSON lines, keeping what repeats from one
/// record to the next (the last `CAL`'s calibration bytes): whoever writes
/// a stream keeps one.
#[derive(Clone, Debug, Default)]
pub struct RecordWriter {
    cal: cal_json::CalJsonMemo,
    /// What one `ATT` line leaves for the next.
    att: fast_json::AttWriter,
}

impl RecordWriter {
    /// Appends `r` and a newline to `out`.
    pub fn write(&mut self, r: &Record, out: &mut Vec<u8>) {
        // serde_json's bytes, written by hand (the tests compare them)
        match r {
            Record::Att(a) => fast_json::write_att_with(a, out, &mut self.att),
            Record::Cal(c) => cal_json::write_cal(c, out, &mut self.cal),
        }
        out.push(b'\n');
    }
}

impl Record {
    /// Appends the record and a newline to `out` (one record alone; a
    /// stream is written by a [`RecordWriter`]).
    pub fn write_json(&self, out: &mut Vec<u8>) {
        RecordWriter::default().write(self, out);
    }

    /// The record as one JSON line, newline included.
    pub fn to_json_line(&self) -> String {
        let mut v = Vec::with_capacity(512);
        self.write_json(&mut v);
        String::from_utf8(v).unwrap_or_default()
    }
}

/// `x` rounded to `decimals` places; keeps JSON short and readable.
#[inline]
pub fn round(x: f64, decimals: i32) -> f64 {
    let p = match usize::try_from(decimals).ok().and_then(|d| POW10.get(d)) {
        Some(p) => *p,
        None => 10f64.powi(decimals),
    };
    round_half_away(x * p) / p
}

/// 10⁰ to 10²²: every one exact in f64, and the same value `powi` gives
/// (its products of exact powers of ten below 2⁵³·5²² are exact).
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// `y.round()` (half away from zero), bit for bit, without libm's `round`
/// (a software routine on baseline x86_64) and without an integer
/// conversion: below 2⁵² in magnitude, `|y| + 2⁵²` lands where doubles are
/// the integers, so the sum is `|y|` rounded to nearest (ties to even) and
/// taking 2⁵² off again is exact; a tie rounded down (`|y| − r` exactly ½)
/// goes up instead. The sign is `y`'s (so −0.3 gives −0.0); larger values,
/// infinities and NaN take `round` itself.
#[inline]
pub(crate) fn round_half_away(y: f64) -> f64 {
    const TWO_52: f64 = 4_503_599_627_370_496.0;
    let a = y.abs();
    if a < TWO_52 {
        let r = (a + TWO_52) - TWO_52;
        let r = if a - r == 0.5 { r + 1.0 } else { r };
        r.copysign(y)
    } else {
        y.round()
    }
}

pub(crate) fn round_opt(x: Option<f64>, decimals: i32) -> Option<f64> {
    x.filter(|v| v.is_finite()).map(|v| round(v, decimals))
}

/// Serialises a timestamp as ISO 8601 text.
pub(crate) fn ser_time<S: serde::Serializer>(
    t: &crate::time::Timestamp,
    s: S,
) -> Result<S::Ok, S::Error> {
    s.collect_str(t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn powers_of_ten_are_powis() {
        for (d, p) in POW10.iter().enumerate() {
            assert_eq!(p.to_bits(), 10f64.powi(d as i32).to_bits(), "10^{d}");
        }
    }

    #[test]
    fn rounding_is_bit_for_bit_libms() {
        let mut special = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            -1.5,
            2.5,
            0.49999999999999994,
            -0.49999999999999994,
            4_503_599_627_370_495.5,
            -4_503_599_627_370_495.5,
            4_503_599_627_370_496.0,
            9.007_199_254_740_993e15,
            1e300,
            f64::MIN_POSITIVE,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for k in -60..60 {
            let x = 2f64.powi(k);
            special.extend([x, -x, x + 0.5, -x - 0.5, f64::from_bits(x.to_bits() - 1)]);
        }
        for y in special {
            assert_eq!(round_half_away(y).to_bits(), y.round().to_bits(), "{y:e}");
        }
        let mut rng = Rng::new(3);
        for i in 0..1_000_000 {
            let y = (rng.uniform() - 0.5) * 10f64.powi(i % 20 - 3);
            assert_eq!(round_half_away(y).to_bits(), y.round().to_bits(), "{y:e}");
            let b = f64::from_bits(rng.next_u64());
            assert!(
                round_half_away(b).to_bits() == b.round().to_bits() || b.is_nan(),
                "{b:e}"
            );
        }
        for d in -3..12 {
            let x = (rng.uniform() - 0.5) * 1000.0;
            let p = 10f64.powi(d);
            assert_eq!(round(x, d).to_bits(), ((x * p).round() / p).to_bits());
        }
    }
}
