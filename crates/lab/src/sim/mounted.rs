//! A module mounted at an angle: the simulator's samples seen in the
//! sensor's own axes. `sensor_from_body` takes body vectors (x forward,
//! y left, z up) to sensor vectors; the daemon's `[device] mounting` is its
//! inverse. The magnetometer's counts are rotated after the error model,
//! which is the same as a sensor whose soft and hard iron were rotated with
//! it: still an ellipsoid, so calibration is unaffected. Rotations that
//! permute axes keep the counts exact.

use super::generate::SimSample;
use nalgebra::{Matrix3, Vector3};

pub fn rotate(s: &SimSample, sensor_from_body: &Matrix3<f64>) -> SimSample {
    let r = sensor_from_body;
    let c = Vector3::new(
        f64::from(s.mag_counts[0]),
        f64::from(s.mag_counts[1]),
        f64::from(s.mag_counts[2]),
    );
    let m = (r * c).map(|v| v.round().clamp(-32768.0, 32767.0) as i16);
    SimSample {
        accel_g: r * s.accel_g,
        gyro_dps: r * s.gyro_dps,
        mag_counts: [m.x, m.y, m.z],
        ..s.clone()
    }
}
