//! Attitude and heading from calibrated vectors.
//!
//! Conventions (fixed for the whole crate): body x forward, y left, z up;
//! heading is the clockwise angle of the body x axis from north, [0, 360);
//! pitch is positive nose up; roll is positive right side down.

pub mod ahrs;
pub mod align;
pub mod backlog;
pub mod car;
pub mod tilt;
mod timing;
pub mod vqf;

pub use tilt::{heading_deg, roll_pitch_deg, Attitude};

use crate::calib::MagStatus;
use crate::sample::Sample;
use ahrs::{Ahrs, AhrsConfig, Input};
use nalgebra::Vector3;
use vqf::{VqfAhrs, VqfConfig};

/// How attitude is found.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// The paper's: accelerometer-only tilt, every sample on its own.
    Tilt,
    /// Gyro-aided EKF ([`ahrs`]); tilt for samples without a gyro.
    Ahrs,
    /// VQF with the self-checking car model ([`vqf`]; the default); tilt
    /// for samples without a gyro.
    Vqf,
}

/// Which attitude engine runs, and the settings of each.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AttitudeConfig {
    /// The engine: `ahrs`, `vqf` or `tilt` (the paper's levelling).
    pub mode: Mode,
    /// Settings of the EKF (`ahrs`).
    pub ahrs: AhrsConfig,
    /// Settings of the VQF filter (`vqf`).
    pub vqf: VqfConfig,
}

impl Default for AttitudeConfig {
    fn default() -> AttitudeConfig {
        AttitudeConfig {
            mode: Mode::Vqf,
            ahrs: AhrsConfig::default(),
            vqf: VqfConfig::default(),
        }
    }
}

/// Attitude of one sample, with the rate of turn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solved {
    /// Roll, pitch and heading of the sample.
    pub attitude: Attitude,
    /// Rate of turn, °/min, clockwise positive (negative = to port).
    pub rot_dpm: Option<f64>,
}

/// How far the filter's heading strays from the field's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Disagreement {
    /// The mode has no such measure (`ahrs`, `tilt`).
    NoMeasure,
    /// No field has reached the filter yet.
    NoFieldYet,
    /// RMS of the field's heading less the filter's, degrees.
    RmsDeg(f64),
    /// The heading is being moved onto a newly trusted calibration's.
    Aligning {
        /// RMS as above; `None` before it has been measured.
        rms_deg: Option<f64>,
        /// Still to be turned, degrees (from the difference seen so far).
        left_deg: f64,
    },
}

/// The attitude stage of the pipeline: after calibration, before the report.
#[derive(Clone, Debug)]
pub struct AttitudeEngine {
    cfg: AttitudeConfig,
    ahrs: Ahrs,
    vqf: VqfAhrs,
}

impl AttitudeEngine {
    /// An engine with nothing seen yet.
    pub fn new(cfg: &AttitudeConfig) -> AttitudeEngine {
        AttitudeEngine {
            cfg: *cfg,
            ahrs: Ahrs::new(cfg.ahrs),
            vqf: VqfAhrs::new(cfg.vqf),
        }
    }

    /// Before the first calibrated field: lets the filter (`vqf`) take its
    /// first heading from the raw fields it kept, calibrated by `calibrate`.
    pub fn anchor_heading(&mut self, calibrate: &dyn Fn(&Vector3<f64>) -> Option<Vector3<f64>>) {
        if self.cfg.mode == Mode::Vqf {
            self.vqf.anchor_heading(calibrate);
        }
    }

    /// How long the fields given have been calibrated by the same
    /// calibration, s (`vqf` moves its heading onto a newly trusted
    /// calibration only if it has not been following it that long).
    pub fn calibration_unchanged_s(&mut self, s: f64) {
        self.vqf.calibration_unchanged_s(s);
    }

    /// `mag` is the calibrated field; the filter uses it for heading only
    /// while the calibrator reports no disturbance. `dt_s` is the sample
    /// period from sample times (or the configured rate).
    pub fn update(
        &mut self,
        s: &Sample,
        mag: Option<&Vector3<f64>>,
        status: MagStatus,
        dt_s: f64,
    ) -> Option<Solved> {
        let accel = s.accel_g.as_ref()?;
        match (self.cfg.mode, s.gyro_dps.as_ref()) {
            (Mode::Ahrs | Mode::Vqf, Some(gyro)) => {
                let usable = mag.filter(|_| !matches!(status, MagStatus::Low | MagStatus::High));
                let input = Input {
                    dt_s,
                    gyro_dps: gyro,
                    accel_g: accel,
                    mag: usable,
                    mag_trusted: status == MagStatus::Normal,
                };
                let a = match self.cfg.mode {
                    Mode::Vqf => {
                        let a = self.vqf.update(&input);
                        if let Some(raw) = &s.mag_raw {
                            self.vqf.keep_raw_field(raw);
                        }
                        a?
                    }
                    _ => self.ahrs.update(&input)?,
                };
                // a disturbed field still gives the gyro-held heading
                let attitude = Attitude {
                    mheading_deg: mag.and(self.heading_deg(&a)),
                    ..a
                };
                let rate = match self.cfg.mode {
                    Mode::Vqf => self.vqf.heading_rate_dps(),
                    _ => self.ahrs.heading_rate_dps(),
                };
                Some(Solved {
                    attitude,
                    rot_dpm: Some(rate * 60.0),
                })
            }
            (_, gyro) => {
                let attitude = tilt::attitude(accel, mag)?;
                let rot_dpm = gyro.and_then(|w| {
                    let up = accel.try_normalize(1e-9)?;
                    Some(-w.dot(&up) * 60.0)
                });
                Some(Solved { attitude, rot_dpm })
            }
        }
    }

    /// The filter's heading disagreement with the field.
    pub fn heading_disagreement(&self) -> Disagreement {
        match self.cfg.mode {
            Mode::Vqf => match (
                self.vqf.align_left_deg(),
                self.vqf.heading_disagreement_deg(),
            ) {
                (Some(left_deg), rms_deg) => Disagreement::Aligning { rms_deg, left_deg },
                (None, Some(d)) => Disagreement::RmsDeg(d),
                (None, None) => Disagreement::NoFieldYet,
            },
            _ => Disagreement::NoMeasure,
        }
    }

    fn heading_deg(&self, a: &Attitude) -> Option<f64> {
        a.mheading_deg.or_else(|| match self.cfg.mode {
            Mode::Vqf => self.vqf.mheading_deg(),
            _ => self.ahrs.mheading_deg(),
        })
    }

    /// The gyro bias the engine has learned, °/s (`None` for `tilt`).
    pub fn gyro_bias_dps(&self) -> Option<Vector3<f64>> {
        match self.cfg.mode {
            Mode::Ahrs => Some(self.ahrs.gyro_bias_dps()),
            Mode::Vqf => Some(self.vqf.gyro_bias_dps()),
            Mode::Tilt => None,
        }
    }

    /// Starts the filters again from the next sample, keeping the gyro
    /// bias: across a gap in the stream (a reopened device, a silence) the
    /// gyro has not followed the motion, so the attitude is found afresh.
    pub fn restart(&mut self) {
        let bias = self.gyro_bias_dps();
        self.ahrs = Ahrs::new(self.cfg.ahrs);
        self.vqf = VqfAhrs::new(self.cfg.vqf);
        if let Some(b) = bias {
            self.set_gyro_bias_dps(&b);
        }
    }

    /// The calibration in use was replaced by one that tells a different
    /// heading: the filter takes its heading afresh from the field (only
    /// `vqf` smooths the heading over seconds).
    pub fn reanchor_heading(&mut self) {
        if self.cfg.mode == Mode::Vqf {
            self.vqf.reanchor_heading();
        }
    }

    /// Starts the engine from a gyro bias learned before (a restored state).
    pub fn set_gyro_bias_dps(&mut self, b: &Vector3<f64>) {
        self.ahrs.set_gyro_bias_dps(b);
        self.vqf.set_gyro_bias_dps(b);
    }
}
