//! `$VNYMR`: yaw, pitch, roll, magnetic, acceleration and angular rates.
//!
//! ```text
//!  VNYMR,yaw,pitch,roll,magX,magY,magZ,accX,accY,accZ,gyrX,gyrY,gyrZ
//!        └ degrees ─┘  └─ Gauss ─┘     └─ m/s² ──┘     └─ rad/s ─┘
//! ```
//! Axes as sent are NED body axes (x forward, y right, z down); the
//! accelerometer reads specific force, so level and at rest `accZ ≈ -9.8`.
//! [`Ymr::to_body`] gives our axes (x forward, y left, z up): y and z negated.

use crate::geometry::G_MS2;

/// One `$VNYMR` line in the module's own units and axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ymr {
    /// Yaw, degrees (the module's own estimate, not used).
    pub yaw_deg: f64,
    /// Pitch, degrees (the module's own estimate, not used).
    pub pitch_deg: f64,
    /// Roll, degrees (the module's own estimate, not used).
    pub roll_deg: f64,
    /// Magnetic field, gauss, module axes (NED convention).
    pub mag_gauss: [f64; 3],
    /// Specific force, m/s², module axes.
    pub accel_ms2: [f64; 3],
    /// Angular rate, rad/s, module axes.
    pub gyro_rads: [f64; 3],
}

/// The same quantities in our body frame and units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyYmr {
    /// Specific force, g, body axes.
    pub accel_g: [f64; 3],
    /// Angular rate, °/s, body axes.
    pub gyro_dps: [f64; 3],
    /// Magnetic field, gauss, body axes.
    pub mag_gauss: [f64; 3],
}

/// The sentence's tag, talker and kind.
pub const TAG: &[u8] = b"VNYMR,";

/// NED body axes to ours: y and z change sign.
pub fn ned_to_flu(v: [f64; 3]) -> [f64; 3] {
    [v[0], -v[1], -v[2]]
}

impl Ymr {
    /// Parses the checked bytes of a line (between `$` and `*`). `None` if it
    /// is not a `$VNYMR` line with twelve finite numbers.
    pub fn parse(body: &[u8]) -> Option<Ymr> {
        let fields = body.strip_prefix(TAG)?;
        let text = std::str::from_utf8(fields).ok()?;
        let mut v = [0.0; 12];
        let mut it = text.split(',');
        for x in v.iter_mut() {
            *x = it
                .next()?
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())?;
        }
        if it.next().is_some() {
            return None;
        }
        Some(Ymr {
            yaw_deg: v[0],
            pitch_deg: v[1],
            roll_deg: v[2],
            mag_gauss: [v[3], v[4], v[5]],
            accel_ms2: [v[6], v[7], v[8]],
            gyro_rads: [v[9], v[10], v[11]],
        })
    }

    /// The values in our body axes (x forward, y left, z up) and units.
    pub fn to_body(&self) -> BodyYmr {
        BodyYmr {
            accel_g: ned_to_flu(self.accel_ms2.map(|a| a / G_MS2)),
            gyro_dps: ned_to_flu(self.gyro_rads.map(f64::to_degrees)),
            mag_gauss: ned_to_flu(self.mag_gauss),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BODY: &[u8] = b"VNYMR,+006.380,+000.023,-001.953,+1.0640,-0.2531,+3.0614,+00.005,+00.344,-09.758,-0.001222,-0.000450,-0.001218";

    #[test]
    fn the_vector_in_units_and_in_our_axes() {
        let y = Ymr::parse(BODY).unwrap();
        assert_eq!(y.yaw_deg, 6.38);
        assert_eq!(y.roll_deg, -1.953);
        assert_eq!(y.mag_gauss, [1.064, -0.2531, 3.0614]);
        assert_eq!(y.accel_ms2, [0.005, 0.344, -9.758]);
        let b = y.to_body();
        // level-ish and at rest: about +1 g on our z (up)
        assert!((b.accel_g[2] - 9.758 / G_MS2).abs() < 1e-12);
        assert!((b.accel_g[1] + 0.344 / G_MS2).abs() < 1e-12);
        assert!((b.gyro_dps[2] - 0.001218f64.to_degrees()).abs() < 1e-12);
        assert_eq!(b.mag_gauss, [1.064, 0.2531, -3.0614]);
    }

    #[test]
    fn other_lines_and_bad_fields_are_refused() {
        assert_eq!(Ymr::parse(b"VNQMR,1,2,3"), None);
        assert_eq!(Ymr::parse(b"VNYMR,1,2,3"), None);
        assert_eq!(Ymr::parse(b"VNYMR,1,2,3,4,5,6,7,8,9,10,11,12,13"), None);
        assert_eq!(Ymr::parse(b"VNYMR,1,2,3,4,5,6,7,8,9,10,11,x"), None);
        assert_eq!(Ymr::parse(b"VNYMR,1,2,3,4,5,6,7,8,9,10,11,NaN"), None);
        assert!(Ymr::parse(b"VNYMR,1,2,3,4,5,6,7,8,9,10,11,12").is_some());
    }
}
