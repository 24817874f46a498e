//! `ATT`: one per sample, gpsd's attitude report.

use super::{round_opt, ser_time};
use crate::time::Timestamp;
use serde::Serialize;
use std::sync::Arc;

/// Standard gravity, m/s² per g (gpsd reports acceleration in m/s²).
pub const G_MS2: f64 = 9.806_65;

/// `ATT`: gpsd's attitude report, one per sample. Missing values are omitted, never NaN.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Att {
    /// Always `"ATT"`.
    pub class: &'static str,
    /// The device path the sample came from.
    pub device: Arc<str>,
    /// Sample time, UTC.
    #[serde(serialize_with = "ser_time")]
    pub time: Timestamp,
    /// True heading, degrees [0, 360).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub heading: Option<f64>,
    /// Calibration status letter.
    pub mag_st: &'static str,
    /// Magnetic heading, degrees [0, 360).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mheading: Option<f64>,
    /// The heading's error from the calibration, 95 % bound (2σ), degrees;
    /// absent while it is not known (no calibration the data determine).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub heading_unc_deg: Option<f64>,
    /// Pitch, degrees, positive nose up.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pitch: Option<f64>,
    /// Roll, degrees, positive right side down.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roll: Option<f64>,
    /// Rate of turn, °/min; negative = turning to port.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rot: Option<f64>,
    /// Field angle below the horizontal, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dip: Option<f64>,
    /// Calibrated field, units of the configured field strength.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mag_len: Option<f64>,
    /// Calibrated field, body x.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mag_x: Option<f64>,
    /// Calibrated field, body y.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mag_y: Option<f64>,
    /// Calibrated field, body z.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mag_z: Option<f64>,
    /// Specific force, m/s².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub acc_len: Option<f64>,
    /// Specific force, body x, m/s².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub acc_x: Option<f64>,
    /// Specific force, body y, m/s².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub acc_y: Option<f64>,
    /// Specific force, body z, m/s².
    #[serde(skip_serializing_if = "Option::is_none")]
    pub acc_z: Option<f64>,
    /// Angular rate, °/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gyro_x: Option<f64>,
    /// Angular rate about body y, °/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gyro_y: Option<f64>,
    /// Angular rate about body z, °/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gyro_z: Option<f64>,
    /// Module temperature, °C.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub temp: Option<f64>,
}

/// Decimal places per quantity.
const DEG: i32 = 3;
const MS2: i32 = 4;

/// Decimal places that give six significant digits of `field`.
pub fn mag_places(field: f64) -> i32 {
    6 - field.abs().log10().floor() as i32
}

impl Att {
    /// A record with only its time and calibration status.
    pub fn new(device: Arc<str>, time: Timestamp, mag_st: &'static str) -> Att {
        Att {
            class: "ATT",
            device,
            time,
            heading: None,
            mag_st,
            mheading: None,
            heading_unc_deg: None,
            pitch: None,
            roll: None,
            rot: None,
            dip: None,
            mag_len: None,
            mag_x: None,
            mag_y: None,
            mag_z: None,
            acc_len: None,
            acc_x: None,
            acc_y: None,
            acc_z: None,
            gyro_x: None,
            gyro_y: None,
            gyro_z: None,
            temp: None,
        }
    }

    /// Sets the angles, rounded for the wire; headings kept in [0, 360).
    pub fn set_angles(
        &mut self,
        heading: Option<f64>,
        mheading: Option<f64>,
        pitch: f64,
        roll: f64,
        dip: Option<f64>,
    ) {
        // 360.0 can appear after rounding 359.9996; keep [0, 360).
        let wrap = |h: f64| if h >= 360.0 { h - 360.0 } else { h };
        self.heading = round_opt(heading, DEG).map(wrap);
        self.mheading = round_opt(mheading, DEG).map(wrap);
        self.pitch = round_opt(Some(pitch), DEG);
        self.roll = round_opt(Some(roll), DEG);
        self.dip = round_opt(dip, DEG);
    }

    /// Calibrated field, rounded to six significant digits of `field`.
    pub fn set_mag(&mut self, m: &nalgebra::Vector3<f64>, field: f64) {
        self.set_mag_places(m, mag_places(field));
    }

    /// Calibrated field, rounded to `d` places (see [`mag_places`]).
    pub fn set_mag_places(&mut self, m: &nalgebra::Vector3<f64>, d: i32) {
        self.mag_x = round_opt(Some(m.x), d);
        self.mag_y = round_opt(Some(m.y), d);
        self.mag_z = round_opt(Some(m.z), d);
        self.mag_len = round_opt(Some(m.norm()), d);
    }

    /// Sets the specific force from g, in m/s², rounded.
    pub fn set_accel_g(&mut self, a: &nalgebra::Vector3<f64>) {
        self.acc_x = round_opt(Some(a.x * G_MS2), MS2);
        self.acc_y = round_opt(Some(a.y * G_MS2), MS2);
        self.acc_z = round_opt(Some(a.z * G_MS2), MS2);
        self.acc_len = round_opt(Some(a.norm() * G_MS2), MS2);
    }

    /// Sets the angular rates, °/s, rounded.
    pub fn set_gyro_dps(&mut self, w: &nalgebra::Vector3<f64>) {
        self.gyro_x = round_opt(Some(w.x), DEG);
        self.gyro_y = round_opt(Some(w.y), DEG);
        self.gyro_z = round_opt(Some(w.z), DEG);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::Record;

    #[test]
    fn unknown_fields_are_omitted_and_time_is_iso() {
        let t = Timestamp::from_civil(2026, 1, 1, 0, 0, 0, 100).unwrap();
        let a = Att::new("/dev/imu0".into(), t, "C");
        assert_eq!(
            Record::Att(a).to_json_line(),
            "{\"class\":\"ATT\",\"device\":\"/dev/imu0\",\"time\":\"2026-01-01T00:00:00.100Z\",\"mag_st\":\"C\"}\n"
        );
    }

    #[test]
    fn nan_never_reaches_the_wire() {
        let mut a = Att::new("d".into(), Timestamp(0), "N");
        a.set_angles(Some(f64::NAN), Some(359.9999), f64::INFINITY, 1.23456, None);
        let line = Record::Att(a).to_json_line();
        assert!(
            !line.contains("NaN") && !line.contains("null") && !line.contains("inf"),
            "{line}"
        );
        assert!(line.contains("\"mheading\":0.0"), "{line}");
        assert!(line.contains("\"roll\":1.235"), "{line}");
        assert!(!line.contains("pitch"), "{line}");
    }
}
