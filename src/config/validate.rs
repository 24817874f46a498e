//! Range checks. Every problem is collected, each naming its key, so a user
//! fixes the file in one pass.

use super::raw::{ProtocolName, RawConfig};
use super::{Config, ConfigError};
use crate::attitude::ahrs::AhrsConfig;
use crate::attitude::AttitudeConfig;
use crate::calib::als::AlsSettings;
use crate::calib::disturbance::DisturbanceConfig;
use crate::calib::rls::RlsSettings;
use crate::calib::CalibratorConfig;
use crate::pipeline::CoreConfig;
use crate::protocol::witmotion::Scales;
use std::sync::Arc;

struct Problems(Vec<String>);

impl Problems {
    fn check(&mut self, ok: bool, key: &str, want: &str, got: impl std::fmt::Display) {
        if !ok {
            self.0.push(format!("{key}: must be {want} (got {got})"));
        }
    }

    fn positive(&mut self, key: &str, v: f64) {
        self.check(v.is_finite() && v > 0.0, key, "a finite number > 0", v);
    }
}

pub fn validate(raw: &RawConfig) -> Result<Config, ConfigError> {
    let mut p = Problems(Vec::new());
    let d = &raw.device;
    p.check(
        !d.path.as_os_str().is_empty(),
        "device.path",
        "a device path",
        "\"\"",
    );
    p.check(
        (50..=4_000_000).contains(&d.baud),
        "device.baud",
        "between 50 and 4000000",
        d.baud,
    );
    p.check(
        d.rate_hz.is_finite() && d.rate_hz > 0.0 && d.rate_hz <= 1000.0,
        "device.rate_hz",
        "in (0, 1000]",
        d.rate_hz,
    );
    p.positive("device.accel_range_g", d.accel_range_g);
    p.positive("device.gyro_range_dps", d.gyro_range_dps);
    let o = &raw.output;
    p.check(
        !o.socket.as_os_str().is_empty(),
        "output.socket",
        "a path",
        "\"\"",
    );
    p.check(
        (16..=1 << 20).contains(&o.client_queue),
        "output.client_queue",
        "between 16 and 1048576",
        o.client_queue,
    );
    p.check(
        o.client_timeout_s.is_finite() && (0.1..=3600.0).contains(&o.client_timeout_s),
        "output.client_timeout_s",
        "between 0.1 and 3600",
        o.client_timeout_s,
    );
    let h = &raw.heading;
    p.check(
        h.declination_deg.is_finite() && h.declination_deg.abs() <= 180.0,
        "heading.declination_deg",
        "within ±180",
        h.declination_deg,
    );
    let m = &raw.magnetometer;
    p.positive("magnetometer.field_strength", m.field_strength);
    if let Some(s) = m.scale_counts {
        p.positive("magnetometer.scale_counts", s);
    }
    p.check(
        (0.0..=1.0).contains(&m.min_coverage),
        "magnetometer.min_coverage",
        "in [0, 1]",
        m.min_coverage,
    );
    p.positive("magnetometer.max_residual_pct", m.max_residual_pct);
    p.positive("magnetometer.max_change_deg", m.max_change_deg);
    p.positive("magnetometer.stability_window_s", m.stability_window_s);
    p.positive(
        "magnetometer.rls.initial_covariance",
        m.rls.initial_covariance,
    );
    p.positive("magnetometer.rls.noise", m.rls.noise);
    p.check(
        m.rls.forgetting > 0.0 && m.rls.forgetting <= 1.0,
        "magnetometer.rls.forgetting",
        "in (0, 1]",
        m.rls.forgetting,
    );
    if !p.0.is_empty() {
        return Err(ConfigError(p.0.join("\n")));
    }
    let ProtocolName::Witmotion = d.protocol;
    Ok(Config {
        device_path: d.path.clone(),
        baud: d.baud,
        rate_hz: d.rate_hz,
        socket: o.socket.clone(),
        client_queue: o.client_queue,
        client_timeout: std::time::Duration::from_secs_f64(o.client_timeout_s),
        state_file: raw.calibration.state_file.clone(),
        save_interval: std::time::Duration::from_secs_f64(raw.calibration.save_interval_s),
        core: CoreConfig {
            device: Arc::from(d.path.display().to_string()),
            scales: Scales {
                accel_range_g: d.accel_range_g,
                gyro_range_dps: d.gyro_range_dps,
            },
            calibrator: CalibratorConfig {
                field_strength: m.field_strength,
                scale_counts: m.scale_counts,
                estimator: m.estimator,
                als: AlsSettings {
                    forgetting: m.als.forgetting,
                    duplicate_cap: m.als.duplicate_cap,
                    ..AlsSettings::default()
                },
                noise_counts: m.noise_counts,
                max_heading_unc_deg: m.max_heading_unc_deg,
                gate_pct: m.gate_pct,
                disturbance: DisturbanceConfig {
                    magnitude_pct: m.disturbance.magnitude_pct,
                    dip_deg: m.disturbance.dip_deg,
                    hold_samples: m.disturbance.hold_samples,
                },
                rls: RlsSettings {
                    initial_covariance: m.rls.initial_covariance,
                    noise: m.rls.noise,
                    forgetting: m.rls.forgetting,
                },
                min_coverage: m.min_coverage,
                max_residual_pct: m.max_residual_pct,
                max_change_deg: m.max_change_deg,
                stability_window_s: m.stability_window_s,
            },
            declination_deg: h.declination_deg,
            rate_hz: d.rate_hz,
            attitude: AttitudeConfig {
                mode: raw.attitude.mode,
                ahrs: AhrsConfig {
                    vehicle: raw.attitude.vehicle,
                    gyro_noise_dps: raw.attitude.gyro_noise_dps,
                    gyro_bias_walk_dps: raw.attitude.gyro_bias_walk_dps,
                    accel_noise_g: raw.attitude.accel_noise_g,
                    heading_noise_deg: raw.attitude.heading_noise_deg,
                    ..AhrsConfig::default()
                },
            },
        },
    })
}

#[cfg(test)]
mod tests {
    use super::super::parse;
    use super::*;

    #[test]
    fn defaults_are_valid() {
        let c = validate(&RawConfig::default()).unwrap();
        assert_eq!(c.baud, 9600);
        assert_eq!(c.socket.to_str(), Some("/run/headingd/headingd.sock"));
    }

    #[test]
    fn unknown_key_is_named_with_its_line() {
        let e = parse("[device]\npath = \"/dev/x\"\nbaudrate = 9600\n", "t.toml").unwrap_err();
        assert!(e.0.contains("baudrate") && e.0.contains("line 3"), "{e}");
        let e = parse("[magnetometer.rls]\nnoyse = 1.0\n", "t.toml").unwrap_err();
        assert!(e.0.contains("noyse"), "{e}");
    }

    #[test]
    fn wrong_type_is_named() {
        let e = parse("[device]\nbaud = \"fast\"\n", "t.toml").unwrap_err();
        assert!(e.0.contains("baud") && e.0.contains("line 2"), "{e}");
        let e = parse("[device]\nprotocol = \"nmea\"\n", "t.toml").unwrap_err();
        assert!(e.0.contains("nmea") && e.0.contains("witmotion"), "{e}");
    }

    #[test]
    fn every_out_of_range_value_is_listed() {
        let raw = parse(
            "[device]\nrate_hz = 0\n[magnetometer]\nfield_strength = -1\n[magnetometer.rls]\nforgetting = 1.5\n",
            "t.toml",
        )
        .unwrap();
        let e = validate(&raw).unwrap_err();
        for key in [
            "device.rate_hz",
            "magnetometer.field_strength",
            "magnetometer.rls.forgetting",
        ] {
            assert!(e.0.contains(key), "{key} missing from: {e}");
        }
    }
}
