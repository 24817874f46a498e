//! One nine-axis sample: what the module measured in one output cycle.
//!
//! Axes are the body frame after mounting: x forward, y left, z up (REP-103).
//! Every field the module did not send is `None`.

use crate::time::Timestamp;
use nalgebra::Vector3;

/// One output cycle of the module, decoded: what it measured and when.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Position in the stream, from 0.
    pub seq: u64,
    /// The module's time if it sent a valid 0x50 packet in this cycle, else
    /// the host clock where the cycle's first byte was read.
    pub time: Timestamp,
    /// Whether `time` came from the module's clock.
    pub module_time: bool,
    /// Specific force, g (+1 g on an axis pointing up at rest).
    pub accel_g: Option<Vector3<f64>>,
    /// Angular rate, °/s, right-handed about each axis.
    pub gyro_dps: Option<Vector3<f64>>,
    /// Magnetometer, raw counts (no fixed unit).
    pub mag_raw: Option<Vector3<f64>>,
    /// Module temperature, °C (from the accelerometer packet).
    pub temp_c: Option<f64>,
    /// The module's own Euler angles [roll, pitch, yaw] in degrees, its own
    /// convention (yaw counter-clockwise); passed on for comparison only.
    pub module_euler_deg: Option<[f64; 3]>,
    /// The module's own quaternion as sent.
    pub quaternion: Option<[f64; 4]>,
}

impl Sample {
    /// A sample with nothing measured yet.
    pub fn empty(seq: u64, time: Timestamp) -> Sample {
        Sample {
            seq,
            time,
            module_time: false,
            accel_g: None,
            gyro_dps: None,
            mag_raw: None,
            temp_c: None,
            module_euler_deg: None,
            quaternion: None,
        }
    }
}
