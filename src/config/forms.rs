//! The configuration forms of #5's keys: `device.baud` (a rate or "auto"),
//! `device.mounting` (named axes or a matrix), `[location]`, `[capture]`,
//! `[witmotion]`. Deserialised here with messages that name what is
//! expected; range checks are in [`super::validate`].

use serde::Deserialize;
use std::path::PathBuf;

/// `baud = 9600` or `baud = "auto"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RawBaud {
    Rate(u32),
    Auto,
}

impl<'de> Deserialize<'de> for RawBaud {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<RawBaud, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = RawBaud;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a line speed in bits/s or \"auto\"")
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<RawBaud, E> {
                u32::try_from(v)
                    .map(RawBaud::Rate)
                    .map_err(|_| E::invalid_value(serde::de::Unexpected::Signed(v), &self))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<RawBaud, E> {
                u32::try_from(v)
                    .map(RawBaud::Rate)
                    .map_err(|_| E::invalid_value(serde::de::Unexpected::Unsigned(v), &self))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<RawBaud, E> {
                match v {
                    "auto" => Ok(RawBaud::Auto),
                    _ => Err(E::invalid_value(serde::de::Unexpected::Str(v), &self)),
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// `mounting = "x-forward,z-up"` or `mounting = [[1,0,0],[0,1,0],[0,0,1]]`
/// (rows; v_body = M · v_sensor).
#[derive(Clone, Debug, PartialEq)]
pub enum RawMounting {
    Named(String),
    Matrix(Vec<Vec<f64>>),
}

impl<'de> Deserialize<'de> for RawMounting {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<RawMounting, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = RawMounting;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("named axes such as \"x-forward,z-up\" or a 3x3 matrix")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<RawMounting, E> {
                Ok(RawMounting::Named(v.to_string()))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<RawMounting, A::Error> {
                let mut rows = Vec::new();
                while let Some(r) = seq.next_element::<Vec<f64>>()? {
                    rows.push(r);
                }
                Ok(RawMounting::Matrix(rows))
            }
        }
        d.deserialize_any(V)
    }
}

/// Where the vehicle is, for true north from the World Magnetic Model.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RawLocation {
    /// Latitude, degrees, north positive.
    pub lat: Option<f64>,
    /// Longitude, degrees, east positive.
    pub lon: Option<f64>,
    /// Height above the WGS 84 ellipsoid, metres.
    pub alt_m: f64,
}

/// Raw serial bytes recorded to rotating files, for `headingd replay`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RawCapture {
    /// Directory for capture files; absent = no capture.
    pub dir: Option<PathBuf>,
    /// A file is closed and a new one started past this size, bytes.
    pub max_file_bytes: u64,
    /// Files kept; the oldest beyond this are deleted.
    pub max_files: u32,
}

impl Default for RawCapture {
    fn default() -> RawCapture {
        RawCapture {
            dir: None,
            max_file_bytes: 16 << 20,
            max_files: 8,
        }
    }
}

/// WitMotion module configuration, written to the module after each open,
/// only for the keys that are set (unlock, writes, save).
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RawWitmotion {
    /// Output rate, Hz (register 0x03).
    pub set_rate_hz: Option<f64>,
    /// Line speed, bits/s (register 0x04); needs `device.baud = "auto"`.
    pub set_baud: Option<u32>,
    /// Packets sent each cycle, by name (register 0x02).
    pub set_content: Option<Vec<String>>,
}
