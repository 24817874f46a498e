//! Records for clients, and their encoding as newline-delimited JSON with
//! gpsd's field names. Unknown values are omitted (`Option::None`), never sent
//! as NaN or 0. Encoding is pure and allocation-light: records are written
//! into a caller's buffer.

pub mod att;
pub mod cal;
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

impl Record {
    /// Appends the record and a newline to `out`.
    pub fn write_json(&self, out: &mut Vec<u8>) {
        let r = match self {
            Record::Att(a) => {
                // the per-sample record: serde_json's bytes, written by hand
                fast_json::write_att(a, out);
                Ok(())
            }
            Record::Cal(c) => serde_json::to_writer(&mut *out, c),
        };
        // Serialising plain structs of numbers and strings into a Vec cannot
        // fail; if it ever did, the line is dropped rather than sent broken.
        if r.is_err() {
            out.clear();
            return;
        }
        out.push(b'\n');
    }

    /// The record as one JSON line, newline included.
    pub fn to_json_line(&self) -> String {
        let mut v = Vec::with_capacity(512);
        self.write_json(&mut v);
        String::from_utf8(v).unwrap_or_default()
    }
}

/// `x` rounded to `decimals` places; keeps JSON short and readable.
pub fn round(x: f64, decimals: i32) -> f64 {
    let p = 10f64.powi(decimals);
    (x * p).round() / p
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
