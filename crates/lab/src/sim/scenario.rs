//! Simulated worlds: a field, a sensor with its errors, a motion.
//!
//! The magnetometer model is the paper's, inverted:
//! `raw = M⁻¹ H_body + H0 + noise`, in the scenario's field unit (mGs), then
//! multiplied by `counts_per_unit` and rounded to the module's `i16` counts.
//! The accelerometer reads gravity only (the paper's "exact tilt"), plus
//! optional noise; the gyro reads the body rate plus bias and noise.

use super::motion::{paper_table1, Motion};
use headingd_core::calib::Calibration;
use headingd_core::time::Timestamp;
use nalgebra::{Matrix3, Vector3};

#[derive(Clone, Debug, PartialEq)]
pub struct Scenario {
    pub name: &'static str,
    pub rate_hz: f64,
    pub duration_s: f64,
    /// Local field, east-north-up, mGs.
    pub field_enu: Vector3<f64>,
    /// Sensor error model: `raw = m_inv · H_body + h0` (mGs).
    pub m_inv: Matrix3<f64>,
    pub h0: Vector3<f64>,
    /// Magnetometer noise, σ per axis, mGs.
    pub mag_noise: f64,
    /// Module counts per mGs.
    pub counts_per_unit: f64,
    pub accel_noise_g: f64,
    pub gyro_noise_dps: f64,
    pub gyro_bias_dps: Vector3<f64>,
    /// Engine and road vibration: amplitude of a 13.7 Hz shake, g.
    pub vibration_g: f64,
    /// Road bumps: vertical jolts of this size (g), about one every 5 s,
    /// each a tenth of a second long.
    pub bumps_g: f64,
    pub motion: Motion,
    /// Time of the first sample.
    pub start: Timestamp,
    /// Whether the module sends its time (0x50) with every sample.
    pub send_time: bool,
    /// A magnetic disturbance: from `start_s` to `end_s` the field is
    /// multiplied by `factor` (a truck alongside, a steel bridge).
    pub disturbance: Option<FieldDisturbance>,
    /// A lasting change of hard iron (a magnet fixed near the module from
    /// then on).
    pub iron_change: Option<IronChange>,
    /// The gyro reports the rate this long ago, s (a module's filter delay;
    /// half a sample is about the mean rate over the preceding period).
    /// Negative: early.
    pub gyro_delay_s: f64,
    /// Time stamp jitter, σ of a Gaussian added to each sample's time, s.
    pub time_jitter_s: f64,
    /// Each reading is its mean over the output period just ended (a
    /// module that filters its readings down to its output rate), not the
    /// value at the sample's instant.
    pub averaged: bool,
}

/// From `start_s` on, `h0_add` (raw units) is added to the hard iron.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IronChange {
    pub start_s: f64,
    pub h0_add: Vector3<f64>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldDisturbance {
    pub start_s: f64,
    pub end_s: f64,
    pub factor: f64,
}

pub const NAMES: &[&str] = &[
    "paper",
    "aniso",
    "tumble",
    "yaw",
    "disturb",
    "relearn",
    "drive",
    "drive-rough",
];

impl Scenario {
    /// Section 3.1 of the paper: IGRF field at Harbin, 10 Hz for 200 s,
    /// `M⁻¹ = 0.8 I`, `H0 = [100, 100, 100]` mGs, 1 mGs noise, Table 1 motion.
    pub fn paper() -> Scenario {
        Scenario {
            name: "paper",
            rate_hz: 10.0,
            duration_s: 200.0,
            field_enu: Vector3::new(-47.388, 242.070, -499.743),
            m_inv: Matrix3::identity() * 0.8,
            h0: Vector3::new(100.0, 100.0, 100.0),
            mag_noise: 1.0,
            counts_per_unit: 10.0,
            accel_noise_g: 0.0,
            gyro_noise_dps: 0.0,
            gyro_bias_dps: Vector3::zeros(),
            vibration_g: 0.0,
            bumps_g: 0.0,
            motion: Motion::EulerRates(paper_table1()),
            start: Timestamp::from_civil(2026, 1, 1, 0, 0, 0, 0).unwrap_or_default(),
            send_time: true,
            disturbance: None,
            iron_change: None,
            gyro_delay_s: 0.0,
            time_jitter_s: 0.0,
            averaged: false,
        }
    }

    /// The paper's motion with a realistic, anisotropic soft iron (a few
    /// percent off the diagonal) and a mid-European field (inclination
    /// about 65°): where the plain method's slow convergence shows most.
    pub fn aniso() -> Scenario {
        Scenario {
            name: "aniso",
            field_enu: Vector3::new(12.0, 200.0, -440.0),
            m_inv: Matrix3::new(1.05, 0.04, -0.03, 0.04, 0.93, 0.05, -0.03, 0.05, 1.10),
            h0: Vector3::new(80.0, -120.0, 60.0),
            ..Scenario::paper()
        }
    }

    /// Two minutes of driving (turns up to 25°/s, tilts within ±3°) with
    /// the `aniso` sensor and field, meant to follow it: what a car does
    /// after the calibration was restored from disk.
    pub fn yaw() -> Scenario {
        Scenario {
            name: "yaw",
            duration_s: 120.0,
            motion: Motion::Drive { tilt_deg: 3.0 },
            start: Timestamp::from_civil(2026, 1, 2, 8, 0, 0, 0).unwrap_or_default(),
            ..Scenario::aniso()
        }
    }

    /// Five minutes in a car at 50 Hz (turns at 8-12°/s with 0.13-0.26 g
    /// of lateral force, acceleration and braking up to 0.3 g, two stops,
    /// road tilt ±2°, 0.15 g bumps, the module 1.5 m ahead of the rear
    /// axle), with a real IMU's errors: accelerometer noise 5 mg, gyro noise
    /// 0.05°/s and bias about 0.2°/s. The `aniso` sensor and
    /// field, so it can follow a restored `aniso` calibration.
    pub fn drive() -> Scenario {
        Scenario {
            name: "drive",
            rate_hz: 50.0,
            duration_s: 300.0,
            accel_noise_g: 0.005,
            gyro_noise_dps: 0.05,
            gyro_bias_dps: Vector3::new(0.2, -0.15, 0.2),
            bumps_g: 0.15,
            motion: Motion::Car { tilt_deg: 2.0 },
            start: Timestamp::from_civil(2026, 1, 3, 9, 0, 0, 0).unwrap_or_default(),
            ..Scenario::aniso()
        }
    }

    /// The drive with engine and road vibration (0.05 g at 13.7 Hz).
    pub fn drive_rough() -> Scenario {
        Scenario {
            name: "drive-rough",
            vibration_g: 0.05,
            ..Scenario::drive()
        }
    }

    /// The tumble with the field 30 % stronger for 3 s at t = 150 s.
    pub fn disturb() -> Scenario {
        Scenario {
            name: "disturb",
            disturbance: Some(FieldDisturbance {
                start_s: 150.0,
                end_s: 153.0,
                factor: 1.3,
            }),
            ..Scenario::tumble()
        }
    }

    /// The tumble, 300 s, with a magnet fixed near the module at 120 s: a
    /// new hard iron of about half the field, for good.
    pub fn relearn() -> Scenario {
        Scenario {
            name: "relearn",
            duration_s: 300.0,
            iron_change: Some(IronChange {
                start_s: 120.0,
                h0_add: Vector3::new(180.0, -150.0, 100.0),
            }),
            ..Scenario::tumble()
        }
    }

    /// The general case: anisotropic soft iron with off-diagonal terms, a
    /// southern-hemisphere field (inclination about -61°), a tumbling motion.
    pub fn tumble() -> Scenario {
        Scenario {
            name: "tumble",
            field_enu: Vector3::new(25.0, 230.0, 420.0),
            m_inv: Matrix3::new(0.95, 0.04, -0.03, 0.04, 1.08, 0.05, -0.03, 0.05, 0.90),
            h0: Vector3::new(-150.0, 80.0, 210.0),
            motion: Motion::Tumble,
            ..Scenario::paper()
        }
    }

    /// The same scenario with the gyro `samples` late (negative: early),
    /// time stamps jittered by `jitter_s` (σ), and each reading `averaged`
    /// over its output period or not.
    pub fn with_timing(self, samples: f64, jitter_s: f64, averaged: bool) -> Scenario {
        Scenario {
            gyro_delay_s: samples / self.rate_hz,
            time_jitter_s: jitter_s,
            averaged,
            ..self
        }
    }

    /// The tumble with a small new hard iron at `start_s`: 5 % of the
    /// field (under the disturbance test's margin, up to 7° of heading),
    /// for good; 180 s after it.
    pub fn relearn_small(start_s: f64) -> Scenario {
        let tumble = Scenario::tumble();
        let h0_add =
            Vector3::new(180.0, -150.0, 100.0).normalize() * (0.05 * tumble.field_strength());
        Scenario {
            name: "relearn-small",
            duration_s: start_s + 180.0,
            iron_change: Some(IronChange { start_s, h0_add }),
            ..tumble
        }
    }

    pub fn by_name(name: &str) -> Option<Scenario> {
        match name {
            "paper" => Some(Scenario::paper()),
            "aniso" => Some(Scenario::aniso()),
            "tumble" => Some(Scenario::tumble()),
            "yaw" => Some(Scenario::yaw()),
            "disturb" => Some(Scenario::disturb()),
            "relearn" => Some(Scenario::relearn()),
            "drive" => Some(Scenario::drive()),
            "drive-rough" => Some(Scenario::drive_rough()),
            _ => None,
        }
    }

    pub fn samples(&self) -> usize {
        (self.duration_s * self.rate_hz).round() as usize
    }

    /// Declination of the field, degrees east of true north.
    pub fn declination_deg(&self) -> f64 {
        self.field_enu.x.atan2(self.field_enu.y).to_degrees()
    }

    pub fn field_strength(&self) -> f64 {
        self.field_enu.norm()
    }

    /// The calibration that undoes this sensor exactly, in daemon units
    /// (counts in, units of `field_strength` out).
    pub fn true_calibration(&self, field_strength: f64) -> Option<Calibration> {
        let m = self.m_inv.try_inverse()?;
        Some(Calibration {
            m: m * (field_strength / (self.field_strength() * self.counts_per_unit)),
            h0: self.h0 * self.counts_per_unit,
        })
    }
}
