//! Physical plausibility: the gate between assembled samples and the
//! estimator. A value that is NaN, infinite or far outside anything a
//! sensor can report is removed from the sample (the field becomes `None`)
//! and counted; it never reaches the calibration or the wire.
//!
//! The limits are wide on purpose (no real module comes near them): they
//! catch corrupt numbers, not unusual motion. The magnetometer limit is in
//! raw units, which differ by protocol (i16 counts, µT, Gauss), so it only
//! keeps squares and sums of squares far from overflow and underflow. Zero,
//! NaN and infinite field readings are left for the calibrator's own check,
//! which counts them in CAL's `rejected_invalid`.

use crate::sample::Sample;
use nalgebra::Vector3;

/// Largest plausible specific force on any axis, g.
pub const MAX_ACCEL_G: f64 = 1000.0;
/// Largest plausible angular rate on any axis, °/s.
pub const MAX_GYRO_DPS: f64 = 100_000.0;
/// Plausible module temperature, °C.
pub const TEMP_RANGE_C: (f64, f64) = (-100.0, 200.0);
/// Largest magnetometer component, raw units (i16 counts are ≤ 32768).
pub const MAX_MAG_RAW: f64 = 1.0e7;
/// Smallest magnitude of a non-zero magnetometer reading, raw units.
pub const MIN_MAG_RAW: f64 = 1.0e-6;

/// Every component finite and at most `max` in magnitude (NaN and the
/// infinities fail the comparison itself).
fn within(v: &Vector3<f64>, max: f64) -> bool {
    v.iter().all(|x| x.abs() <= max)
}

/// Removes implausible values from `s`; returns how many fields it removed.
pub fn sanitize(s: &mut Sample) -> u64 {
    let mut removed = 0;
    let mut drop_if = |bad: bool| {
        removed += u64::from(bad);
        bad
    };
    if s.accel_g.is_some_and(|a| drop_if(!within(&a, MAX_ACCEL_G))) {
        s.accel_g = None;
    }
    if s.gyro_dps
        .is_some_and(|w| drop_if(!within(&w, MAX_GYRO_DPS)))
    {
        s.gyro_dps = None;
    }
    if s.temp_c
        .is_some_and(|t| drop_if(!(t >= TEMP_RANGE_C.0 && t <= TEMP_RANGE_C.1)))
    {
        s.temp_c = None;
    }
    let mag_out_of_range = |m: &Vector3<f64>| {
        let finite = m.iter().all(|x| x.is_finite());
        let huge = m.iter().any(|x| x.abs() > MAX_MAG_RAW);
        let tiny = m.iter().all(|x| x.abs() < MIN_MAG_RAW) && m.iter().any(|x| *x != 0.0);
        finite && (huge || tiny)
    };
    if s.mag_raw.is_some_and(|m| drop_if(mag_out_of_range(&m))) {
        s.mag_raw = None;
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::time::Timestamp;

    fn sample(accel: [f64; 3], mag: [f64; 3], temp: f64) -> Sample {
        let mut s = Sample::empty(0, Timestamp(0));
        s.accel_g = Some(Vector3::from(accel));
        s.gyro_dps = Some(Vector3::new(1.0, 2.0, 3.0));
        s.mag_raw = Some(Vector3::from(mag));
        s.temp_c = Some(temp);
        s
    }

    #[test]
    fn plausible_samples_pass_untouched() {
        let s0 = sample([0.0, 0.0, 1.0], [-32768.0, 32767.0, 0.0], 25.0);
        let mut s = s0.clone();
        assert_eq!(sanitize(&mut s), 0);
        assert_eq!(s, s0);
    }

    #[test]
    fn corrupt_values_are_removed_and_counted() {
        let mut s = sample([f64::NAN, 0.0, 1.0], [1e300, 0.0, 0.0], f64::INFINITY);
        s.gyro_dps = Some(Vector3::new(0.0, f64::NEG_INFINITY, 0.0));
        assert_eq!(sanitize(&mut s), 4);
        assert_eq!(
            (s.accel_g, s.gyro_dps, s.mag_raw, s.temp_c),
            (None, None, None, None)
        );
        let mut s = sample([0.0, 0.0, 1.0], [1e-310, 0.0, 0.0], 20.0);
        assert_eq!(
            sanitize(&mut s),
            1,
            "a subnormal field would blow up the scale"
        );
    }

    #[test]
    fn zero_and_nan_fields_are_left_to_the_calibrator_to_count() {
        for m in [[0.0; 3], [f64::NAN, 1.0, 1.0]] {
            let mut s = sample([0.0, 0.0, 1.0], m, 20.0);
            assert_eq!(sanitize(&mut s), 0);
            assert!(s.mag_raw.is_some());
        }
    }
}
