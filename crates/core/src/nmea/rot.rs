//! `ROT`: rate of turn.
//!
//! ```text
//!  $HCROT,-120.0,A*03
//!         │      └ A = data valid
//!         └ degrees per minute; negative = bow turning to port
//! ```
//! The rate is about the vertical: the gyro's rate projected on "up" (the
//! accelerometer's direction at rest), so a heeled boat still reads its turn.
//! Body z is up and rates are right-handed, so turning to port is positive
//! about up, hence the sign change.

use super::sentence::{num, sentence};
use nalgebra::Vector3;

/// Rate of turn, °/min, negative to port, from body rates (°/s) and the
/// accelerometer (any unit; only its direction is used).
pub fn rate_of_turn_dpm(gyro_dps: &Vector3<f64>, accel: Option<&Vector3<f64>>) -> f64 {
    let up = accel
        .and_then(|a| a.try_normalize(1e-9))
        .unwrap_or_else(Vector3::z);
    -gyro_dps.dot(&up) * 60.0
}

/// `ROT` at `rate_dpm` (°/min, negative to port); `None` if it is not finite.
pub fn rot(talker: &str, rate_dpm: f64) -> Option<String> {
    sentence(talker, "ROT", &[&num(rate_dpm, 1), "A"])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_strings() {
        assert_eq!(rot("HE", 0.0).unwrap(), "$HEROT,0.0,A*2B\r\n");
        assert_eq!(rot("HC", -120.0).unwrap(), "$HCROT,-120.0,A*03\r\n");
    }

    #[test]
    fn turning_left_is_negative_and_heel_does_not_hide_it() {
        // level, 2 °/s counter-clockwise seen from above: to port
        let w = Vector3::new(0.0, 0.0, 2.0);
        assert_eq!(
            rate_of_turn_dpm(&w, Some(&Vector3::new(0.0, 0.0, 9.8))),
            -120.0
        );
        // heeled 30° to starboard, same turn about the vertical
        let (s, c) = 30f64.to_radians().sin_cos();
        let up = Vector3::new(0.0, s, c);
        let r = rate_of_turn_dpm(&(up * 2.0), Some(&(up * 9.8)));
        assert!((r + 120.0).abs() < 1e-9, "{r}");
    }
}
