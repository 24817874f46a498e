//! The configuration file as written: every key, its unit and its default.
//! Unknown keys and wrong types are refused by serde with the key's name and
//! line; ranges are checked in [`super::validate`].

pub use headingd_core::calib::EstimatorKind;
use serde::Deserialize;
use std::path::PathBuf;

pub use super::forms::{RawBaud, RawCapture, RawLocation, RawMounting, RawWitmotion};

#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RawConfig {
    pub device: RawDevice,
    pub output: RawOutput,
    pub heading: RawHeading,
    pub magnetometer: RawMagnetometer,
    pub attitude: RawAttitude,
    pub location: RawLocation,
    pub capture: RawCapture,
    pub witmotion: RawWitmotion,
    pub calibration: RawCalibration,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RawAttitude {
    /// "vqf" (VQF with the car model; the default), "ahrs" (the
    /// gyro-aided EKF) or "tilt" (accelerometer only).
    pub mode: headingd_core::attitude::Mode,
    /// "car" (lateral force = speed × yaw rate) or "generic".
    pub vehicle: headingd_core::attitude::ahrs::Vehicle,
    /// Gyro white noise per sample, °/s.
    pub gyro_noise_dps: f64,
    /// Gyro bias random walk, °/s per √s.
    pub gyro_bias_walk_dps: f64,
    /// Accelerometer noise plus what the vehicle model leaves out, g.
    pub accel_noise_g: f64,
    /// Heading noise of one magnetometer reading, degrees.
    pub heading_noise_deg: f64,
    /// `vqf` mode: how slowly inclination follows the accelerometer, s (VQF's τ_acc).
    pub tau_acc_s: f64,
    /// How slowly heading follows the magnetometer, s (VQF's τ_mag).
    pub tau_mag_s: f64,
    /// Reject a field whose magnitude or dip departs from the filter's reference.
    pub mag_dist_rejection: bool,
    /// Learn the gyro bias at rest, and in motion.
    pub rest_bias_est: bool,
    pub motion_bias_est: bool,
    /// When the gyro reading applies, samples: 0 = mean over the step just
    /// ended, -0.5 = the rate at its end, positive = later.
    pub gyro_timing: f64,
    /// Learn `gyro_timing` from the accelerometer while turning.
    pub gyro_timing_learn: bool,
    /// A timing learned below `gyro_timing` is the accelerometer's lag: it
    /// is brought forward, the gyro kept at `gyro_timing`.
    pub accel_timing_learn: bool,
}

impl Default for RawAttitude {
    fn default() -> RawAttitude {
        let a = headingd_core::attitude::AttitudeConfig::default();
        RawAttitude {
            mode: a.mode,
            vehicle: a.ahrs.vehicle,
            gyro_noise_dps: a.ahrs.gyro_noise_dps,
            gyro_bias_walk_dps: a.ahrs.gyro_bias_walk_dps,
            accel_noise_g: a.ahrs.accel_noise_g,
            heading_noise_deg: a.ahrs.heading_noise_deg,
            tau_acc_s: a.vqf.tau_acc_s,
            tau_mag_s: a.vqf.tau_mag_s,
            mag_dist_rejection: a.vqf.mag_dist_rejection,
            rest_bias_est: a.vqf.rest_bias_est,
            motion_bias_est: a.vqf.motion_bias_est,
            gyro_timing: a.vqf.gyro_timing,
            gyro_timing_learn: a.vqf.gyro_timing_learn,
            accel_timing_learn: a.vqf.accel_timing_learn,
        }
    }
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RawCalibration {
    /// Where the calibration is kept across restarts; absent = not kept.
    pub state_file: Option<PathBuf>,
    /// Least time between periodic saves, seconds (saved only if changed).
    pub save_interval_s: f64,
}

impl Default for RawCalibration {
    fn default() -> RawCalibration {
        RawCalibration {
            state_file: None,
            save_interval_s: 300.0,
        }
    }
}

#[derive(Clone, Copy, Debug, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum ProtocolName {
    Witmotion,
    Vectornav,
    Hipnuc,
    /// Detect the family from the bytes.
    Auto,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RawDevice {
    /// Serial device path.
    pub path: PathBuf,
    /// Line speed, bits/s, or "auto" (try the usual rates).
    pub baud: RawBaud,
    pub protocol: ProtocolName,
    /// Sensor-to-body rotation: named axes or a 3×3 matrix.
    pub mounting: RawMounting,
    /// Roll and pitch the mounted module shows while the vehicle stands
    /// level, degrees; taken out after calibration (`headingd align`
    /// measures and writes them).
    pub level_roll_deg: f64,
    pub level_pitch_deg: f64,
    /// Added to the heading (magnetic and true), degrees: a module turned
    /// on its mount.
    pub heading_offset_deg: f64,
    /// The module's output rate, Hz (used for any dt when it sends no time).
    pub rate_hz: f64,
    /// Accelerometer full scale, g (module register 0x21).
    pub accel_range_g: f64,
    /// Gyroscope full scale, °/s (module register 0x20).
    pub gyro_range_dps: f64,
    /// Silence beyond two output periods before the device counts as stale, seconds.
    pub stale_margin_s: f64,
}

impl Default for RawDevice {
    fn default() -> RawDevice {
        RawDevice {
            path: PathBuf::from("/dev/ttyUSB0"),
            baud: RawBaud::Rate(9600),
            protocol: ProtocolName::Witmotion,
            mounting: RawMounting::Named("x-forward,z-up".into()),
            level_roll_deg: 0.0,
            level_pitch_deg: 0.0,
            heading_offset_deg: 0.0,
            rate_hz: 10.0,
            accel_range_g: 16.0,
            gyro_range_dps: 2000.0,
            stale_margin_s: 0.25,
        }
    }
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RawOutput {
    /// Unix socket clients connect to.
    pub socket: PathBuf,
    /// Records buffered for each client before a slow one starts skipping.
    pub client_queue: usize,
    /// A client whose socket stays full this long is dropped, seconds.
    pub client_timeout_s: f64,
    /// Clients served at once; the next is refused with an ERROR line.
    pub max_clients: usize,
    /// Kernel send buffer of each client socket, and the most a slow
    /// client may have pending in the daemon, bytes.
    pub client_buffer_bytes: usize,
    /// Group owning the socket file (mode 0660); absent = the daemon's own.
    pub socket_group: Option<String>,
    /// NMEA 0183 over TCP: address to listen on; absent = off.
    pub nmea_tcp: Option<String>,
    /// NMEA 0183 over UDP to this address (a broadcast address such as
    /// "192.168.1.255:10110" is allowed); absent = off.
    pub nmea_udp: Option<String>,
    /// Talker ID of every NMEA sentence; absent = "HC" (and "II" for XDR).
    pub nmea_talker: Option<String>,
    /// Most NMEA bursts per second of sample time.
    pub nmea_rate_hz: f64,
    /// Lines read within this many milliseconds go to clients together, in
    /// one write per client; 0 = each serial read as it comes.
    pub batch_ms: f64,
    /// gpsd's JSON protocol over TCP: address to listen on; absent = off.
    pub gpsd_tcp: Option<String>,
    /// `[output.mqtt]`: publish to an MQTT broker; absent = off.
    pub mqtt: Option<super::outputs::RawMqtt>,
    /// `[output.signalk]`: Signal K deltas over UDP; absent = off.
    pub signalk: Option<super::outputs::RawSignalk>,
}

impl Default for RawOutput {
    fn default() -> RawOutput {
        RawOutput {
            socket: PathBuf::from(super::DEFAULT_SOCKET),
            client_queue: 1024,
            client_timeout_s: 5.0,
            max_clients: 64,
            client_buffer_bytes: 65536,
            socket_group: None,
            nmea_tcp: None,
            nmea_udp: None,
            nmea_talker: None,
            nmea_rate_hz: 10.0,
            batch_ms: 0.0,
            gpsd_tcp: None,
            mqtt: None,
            signalk: None,
        }
    }
}

#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RawHeading {
    /// Magnetic declination, degrees, east positive: heading = mheading + this.
    /// Absent: from the World Magnetic Model when `[location]` is set, else unknown (no true heading).
    pub declination_deg: Option<f64>,
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RawMagnetometer {
    /// Local field strength in the unit calibrated values are reported in;
    /// absent = the World Magnetic Model's total field in µT when
    /// `[location]` is set, else 1 (normalised).
    pub field_strength: Option<f64>,
    /// Counts divided out before fitting; absent = the first sample's magnitude.
    pub scale_counts: Option<f64>,
    /// "als" (staged, bias-compensated; default) or "rls" (the paper's).
    pub estimator: EstimatorKind,
    /// Magnetometer noise σ per axis, counts; absent = estimated online.
    pub noise_counts: Option<f64>,
    /// als: "N" when the predicted heading error, as a 95 % bound (2σ), is
    /// under this, degrees (`max_heading_unc_deg` is its older name).
    #[serde(alias = "max_heading_unc_deg")]
    pub n_bound_deg: f64,
    /// als: once calibrated, samples whose field is off by more than this
    /// are not learned from, % of the field.
    pub gate_pct: f64,
    /// rls: fraction (0..1) of field directions seen before "N".
    pub min_coverage: f64,
    /// rls: RMS misfit allowed for "N", % of the field.
    pub max_residual_pct: f64,
    /// rls: largest turn of any direction over the stability window, degrees.
    pub max_change_deg: f64,
    /// Stability window, seconds of sample time.
    pub stability_window_s: f64,
    /// als: seconds a re-learnt calibration stays provisional, the one it
    /// replaced kept (0 = accepted at once).
    pub relearn_keep_s: f64,
    /// als: the calibrated field's magnitude spreading this many times more
    /// than when the calibration was trusted makes it stale (0 = off).
    pub stale_factor: f64,
    pub rls: RawRls,
    pub als: RawAls,
    pub disturbance: RawDisturbance,
    /// A calibration from elsewhere: what `estimator = "fixed"` serves, and
    /// the prior of `als`.
    pub fixed: Option<RawFixed>,
}

/// `H_body = M (H_raw - H0)`: M maps counts to the unit of
/// `field_strength` (rows), H0 is in counts.
#[derive(Clone, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub struct RawFixed {
    #[serde(rename = "M")]
    pub m: [[f64; 3]; 3],
    #[serde(rename = "H0")]
    pub h0: [f64; 3],
}

impl Default for RawMagnetometer {
    fn default() -> RawMagnetometer {
        let c = headingd_core::calib::CalibratorConfig::default();
        RawMagnetometer {
            field_strength: None,
            scale_counts: None,
            estimator: c.estimator,
            noise_counts: None,
            n_bound_deg: c.n_bound_deg,
            fixed: None,
            gate_pct: c.gate_pct,
            min_coverage: c.min_coverage,
            max_residual_pct: c.max_residual_pct,
            max_change_deg: c.max_change_deg,
            stability_window_s: c.stability_window_s,
            relearn_keep_s: c.relearn_keep_s,
            stale_factor: c.stale_factor,
            rls: RawRls::default(),
            als: RawAls::default(),
            disturbance: RawDisturbance::default(),
        }
    }
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RawAls {
    /// Weight kept per new sample, (0, 1]; 1 = no forgetting (default).
    pub forgetting: f64,
    /// Samples learned per small cell of raw space; more are duplicates.
    pub duplicate_cap: u32,
}

impl Default for RawAls {
    fn default() -> RawAls {
        let a = headingd_core::calib::als::AlsSettings::default();
        RawAls {
            forgetting: a.forgetting,
            duplicate_cap: a.duplicate_cap,
        }
    }
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RawDisturbance {
    /// Field magnitude off by more than this is a disturbance, % of the field.
    pub magnitude_pct: f64,
    /// Dip off by more than this is a disturbance, degrees; 0 = not checked.
    pub dip_deg: f64,
    /// Calm samples in a row that end a disturbance.
    pub hold_samples: u32,
}

impl Default for RawDisturbance {
    fn default() -> RawDisturbance {
        let d = headingd_core::calib::disturbance::DisturbanceConfig::default();
        RawDisturbance {
            magnitude_pct: d.magnitude_pct,
            dip_deg: d.dip_deg,
            hold_samples: d.hold_samples,
        }
    }
}

#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RawRls {
    /// p₀ in P₀ = p₀·I, normalised units².
    pub initial_covariance: f64,
    /// The noise term R, normalised units².
    pub noise: f64,
    /// Forgetting factor λ in (0, 1]; 1 = none (the paper's).
    pub forgetting: f64,
}

impl Default for RawRls {
    fn default() -> RawRls {
        let s = headingd_core::calib::rls::RlsSettings::default();
        RawRls {
            initial_covariance: s.initial_covariance,
            noise: s.noise,
            forgetting: s.forgetting,
        }
    }
}
