//! Range checks. Every problem is collected, each naming its key, so a user
//! fixes the file in one pass.

use super::raw::{ProtocolName, RawBaud, RawConfig, RawMounting};
use super::{Config, ConfigError};
use headingd_core::attitude::ahrs::AhrsConfig;
use headingd_core::attitude::vqf::VqfConfig;
use headingd_core::attitude::AttitudeConfig;
use headingd_core::calib::als::AlsSettings;
use headingd_core::calib::disturbance::DisturbanceConfig;
use headingd_core::calib::rls::RlsSettings;
use headingd_core::calib::{Calibration, CalibratorConfig, EstimatorKind};
use headingd_core::pipeline::CoreConfig;
use headingd_core::protocol::witmotion::Scales;
use headingd_core::protocol::{Protocol, ProtocolSetting};
use std::sync::Arc;

struct Problems(Vec<String>);

impl Problems {
    fn check(&mut self, ok: bool, key: &str, want: &str, got: impl std::fmt::Display) {
        if !ok {
            self.0.push(format!("{key}: must be {want} (got {got})"));
        }
    }
}

pub fn validate(raw: &RawConfig) -> Result<Config, ConfigError> {
    let mut p = Problems(super::ranges::problems(raw));
    let d = &raw.device;
    p.check(
        !d.path.as_os_str().is_empty(),
        "device.path",
        "a device path",
        "\"\"",
    );
    let baud = match d.baud {
        RawBaud::Rate(b) => b,
        RawBaud::Auto => crate::config::BAUD_CANDIDATES[0],
    };
    let mounting = match &d.mounting {
        RawMounting::Named(n) => headingd_core::mounting::Mounting::from_named(n),
        RawMounting::Matrix(rows) if rows.len() == 3 && rows.iter().all(|r| r.len() == 3) => {
            headingd_core::mounting::Mounting::from_rows(
                [0, 1, 2].map(|r| [rows[r][0], rows[r][1], rows[r][2]]),
            )
        }
        RawMounting::Matrix(_) => Err("must be 3 rows of 3 numbers".to_string()),
    };
    if let Err(e) = &mounting {
        p.0.push(format!("device.mounting: {e}"));
    }
    let protocol = match d.protocol {
        ProtocolName::Witmotion => ProtocolSetting::Fixed(Protocol::Witmotion),
        ProtocolName::Vectornav => ProtocolSetting::Fixed(Protocol::Vectornav),
        ProtocolName::Hipnuc => ProtocolSetting::Fixed(Protocol::Hipnuc),
        ProtocolName::Auto => ProtocolSetting::Auto,
    };
    let o = &raw.output;
    p.check(
        !o.socket.as_os_str().is_empty(),
        "output.socket",
        "a path",
        "\"\"",
    );
    let socket_gid = match &o.socket_group {
        None => None,
        Some(g) => {
            let gid = crate::sys::group_id(g);
            p.check(gid.is_some(), "output.socket_group", "an existing group", g);
            gid
        }
    };
    let mut nmea_address = |key: &str, text: Option<&str>, example: &str| {
        text.and_then(|a| match a.parse::<std::net::SocketAddr>() {
            Ok(addr) => Some(addr),
            Err(_) => {
                p.0.push(format!(
                    "{key}: must be an address and port such as \"{example}\" (got \"{a}\")"
                ));
                None
            }
        })
    };
    let nmea_tcp = nmea_address("output.nmea_tcp", o.nmea_tcp.as_deref(), "127.0.0.1:10110");
    let nmea_udp = nmea_address(
        "output.nmea_udp",
        o.nmea_udp.as_deref(),
        "192.168.1.255:10110",
    );
    let talker = o.nmea_talker.as_deref().map(|t| {
        let parsed = headingd_core::nmea::Talker::parse(t);
        p.check(
            parsed.is_some(),
            "output.nmea_talker",
            "two upper-case letters or digits such as \"HC\"",
            format!("\"{t}\""),
        );
        parsed
    });
    let h = &raw.heading;
    let l = &raw.location;
    // the ranges of lat, lon and alt_m are in the key table
    let location = match (l.lat, l.lon) {
        (Some(lat), Some(lon)) => {
            let loc = headingd_core::geomag::Location {
                lat_deg: lat,
                lon_deg: lon,
                alt_m: l.alt_m,
            };
            headingd_core::geomag::check_location(&loc)
                .ok()
                .map(|()| loc)
        }
        (None, None) => None,
        _ => {
            p.0.push("location.lat, location.lon: must be given together".into());
            None
        }
    };
    // The model's field where the vehicle is, today: the calibrated field's
    // unit (µT) when none is configured, and the dip the disturbance test
    // expects from the first sample on.
    let model = location.and_then(|l| headingd_core::geomag::field_at(&l, crate::clock::now()));
    let wm = &raw.witmotion;
    let setup = headingd_core::protocol::witmotion::command::Setup {
        rate_hz: wm.set_rate_hz,
        baud: wm.set_baud,
        content: wm.set_content.clone(),
    };
    if let Err(e) = setup.check() {
        p.0.push(e);
    }
    if !setup.is_empty() && protocol != ProtocolSetting::Fixed(Protocol::Witmotion) {
        p.0.push("witmotion.set_*: needs device.protocol = \"witmotion\" (commands are sent only to a known WitMotion module)".into());
    }
    if let Some(b) = setup.baud {
        p.check(
            d.baud == RawBaud::Auto || d.baud == RawBaud::Rate(b),
            "witmotion.set_baud",
            "used with device.baud = \"auto\" (so the module is found again at its new rate)",
            b,
        );
    }
    let c = &raw.capture;
    if let Some(dir) = &c.dir {
        p.check(
            !dir.as_os_str().is_empty(),
            "capture.dir",
            "a directory",
            "\"\"",
        );
    }
    let m = &raw.magnetometer;
    let outputs = super::outputs::validate(o, &mut p.0);
    if let Some(f) = &m.fixed {
        let mm = nalgebra::Matrix3::from_fn(|r, c| f.m[r][c]);
        p.check(
            mm.iter().all(|v| v.is_finite()) && mm.determinant().abs() > 0.0,
            "magnetometer.fixed.M",
            "a finite, invertible 3x3 matrix (rows)",
            format!("{:?}", f.m),
        );
        p.check(
            f.h0.iter().all(|v| v.is_finite()),
            "magnetometer.fixed.H0",
            "three finite numbers (counts)",
            format!("{:?}", f.h0),
        );
    }
    p.check(
        m.estimator != EstimatorKind::Fixed || m.fixed.is_some(),
        "magnetometer.estimator",
        "\"fixed\" together with a [magnetometer.fixed] table (M, H0)",
        "\"fixed\"",
    );
    if !p.0.is_empty() {
        return Err(ConfigError(p.0.join("\n")));
    }
    Ok(Config {
        device_path: d.path.clone(),
        baud,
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
                field_strength: m
                    .field_strength
                    .or(model.map(|f| f.total_nt / 1000.0))
                    .unwrap_or(1.0),
                expected_dip_deg: model.map(|f| f.inclination_deg),
                scale_counts: m.scale_counts,
                estimator: m.estimator,
                als: AlsSettings {
                    forgetting: m.als.forgetting,
                    duplicate_cap: m.als.duplicate_cap,
                    ..AlsSettings::default()
                },
                noise_counts: m.noise_counts,
                n_bound_deg: m.n_bound_deg,
                prior: m.fixed.as_ref().map(|f| Calibration {
                    m: nalgebra::Matrix3::from_fn(|r, c| f.m[r][c]),
                    h0: nalgebra::Vector3::from(f.h0),
                }),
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
                relearn_keep_s: m.relearn_keep_s,
                stale_factor: m.stale_factor,
                serve_fits: true,
            },
            declination_deg: h.declination_deg.unwrap_or(0.0),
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
                vqf: VqfConfig {
                    vehicle: raw.attitude.vehicle,
                    accel_noise_g: raw.attitude.accel_noise_g,
                    tau_acc_s: raw.attitude.tau_acc_s,
                    tau_mag_s: raw.attitude.tau_mag_s,
                    mag_dist_rejection: raw.attitude.mag_dist_rejection,
                    rest_bias_est: raw.attitude.rest_bias_est,
                    motion_bias_est: raw.attitude.motion_bias_est,
                    gyro_timing: raw.attitude.gyro_timing,
                    gyro_timing_learn: raw.attitude.gyro_timing_learn,
                    accel_timing_learn: raw.attitude.accel_timing_learn,
                    ..VqfConfig::default()
                },
            },
            protocol,
            mounting: mounting.unwrap_or_default(),
            level: headingd_core::level::Level::new(d.level_roll_deg, d.level_pitch_deg),
            heading_offset_deg: d.heading_offset_deg,
            location,
            declination_set: h.declination_deg.is_some(),
        },
        service: crate::config::ServiceConfig {
            stale_after: crate::config::stale_after(d.rate_hz, d.stale_margin_s),
            max_clients: o.max_clients,
            client_buffer_bytes: o.client_buffer_bytes,
            socket_gid,
            batch: std::time::Duration::from_secs_f64(o.batch_ms / 1000.0),
        },
        baud_auto: d.baud == RawBaud::Auto,
        nmea: (nmea_tcp.is_some() || nmea_udp.is_some()).then(|| crate::config::NmeaOutput {
            tcp: nmea_tcp,
            udp: nmea_udp,
            encoder: headingd_core::nmea::EncoderConfig {
                rate_hz: o.nmea_rate_hz,
                declination_known: location.is_some() || h.declination_deg.is_some(),
                talker: talker.flatten(),
            },
        }),
        witmotion_setup: setup,
        capture: c.dir.as_ref().map(|dir| crate::capture::CaptureConfig {
            dir: dir.clone(),
            max_file_bytes: c.max_file_bytes,
            max_files: c.max_files,
        }),
        outputs,
    })
}

#[cfg(test)]
mod tests {
    use super::super::parse;
    use super::*;

    #[test]
    fn nmea_udp_talker_levelling_and_offset_are_checked_by_name() {
        let raw = parse(
            "[device]\nlevel_roll_deg = -2.5\nlevel_pitch_deg = 1.0\nheading_offset_deg = 3.0\n\
             [output]\nnmea_udp = \"192.168.1.255:10110\"\nnmea_talker = \"HE\"\n",
            "t.toml",
        )
        .unwrap();
        let c = validate(&raw).unwrap();
        let n = c.nmea.unwrap();
        assert_eq!(
            (n.tcp, n.udp),
            (None, Some("192.168.1.255:10110".parse().unwrap()))
        );
        assert_eq!(n.encoder.talker.unwrap().as_str(), "HE");
        assert_eq!(c.core.level.roll_pitch_deg(), (-2.5, 1.0));
        assert_eq!(c.core.heading_offset_deg, 3.0);
        // neither address: no NMEA at all
        assert_eq!(validate(&RawConfig::default()).unwrap().nmea, None);
        let raw = parse(
            "[device]\nlevel_pitch_deg = 95\nheading_offset_deg = 400\n\
             [output]\nnmea_udp = \"broadcast\"\nnmea_talker = \"he\"\n",
            "t.toml",
        )
        .unwrap();
        let e = validate(&raw).unwrap_err().0;
        for key in [
            "device.level_pitch_deg",
            "device.heading_offset_deg",
            "output.nmea_udp",
            "output.nmea_talker",
        ] {
            assert!(e.contains(key), "{key} not named in {e}");
        }
    }

    #[test]
    fn a_location_gives_the_field_unit_and_the_expected_dip() {
        let raw = parse("[location]\nlat = 45.75\nlon = 126.63\n", "t.toml").unwrap();
        let c = validate(&raw).unwrap();
        // WMM2025 at Harbin: about 55.6 µT, 63.6° down (see README)
        let f = c.core.calibrator.field_strength;
        assert!((f - 55.6).abs() < 0.5, "{f}");
        let dip = c.core.calibrator.expected_dip_deg.unwrap();
        assert!((dip - 63.6).abs() < 0.5, "{dip}");
        // a configured strength wins
        let raw = parse(
            "[location]\nlat = 45.75\nlon = 126.63\n[magnetometer]\nfield_strength = 557.3\n",
            "t.toml",
        )
        .unwrap();
        assert_eq!(
            validate(&raw).unwrap().core.calibrator.field_strength,
            557.3
        );
        // no location: normalised
        assert_eq!(
            validate(&RawConfig::default())
                .unwrap()
                .core
                .calibrator
                .field_strength,
            1.0
        );
    }

    #[test]
    fn a_fixed_calibration_is_read_and_checked() {
        let text = "[magnetometer]\nestimator = \"fixed\"\nn_bound_deg = 3.0\n[magnetometer.fixed]\nM = [[0.02, 0.0, 0.0], [0.0, 0.021, 0.0], [0.0, 0.0, 0.019]]\nH0 = [120.0, -40.0, 7.0]\n";
        let c = validate(&parse(text, "t.toml").unwrap()).unwrap();
        let cal = c.core.calibrator.prior.unwrap();
        assert_eq!(cal.h0.x, 120.0);
        assert_eq!(cal.m[(1, 1)], 0.021);
        assert_eq!(c.core.calibrator.n_bound_deg, 3.0);
        assert_eq!(c.core.calibrator.estimator, EstimatorKind::Fixed);
        // "fixed" without the table, and a singular M, are refused by key
        let e = validate(&parse("[magnetometer]\nestimator = \"fixed\"\n", "t.toml").unwrap())
            .unwrap_err();
        assert!(e.0.contains("magnetometer.estimator"), "{e}");
        let bad = text.replace("0.021", "0.0").replace("0.02,", "0.0,");
        let e = validate(&parse(&bad, "t.toml").unwrap()).unwrap_err();
        assert!(e.0.contains("magnetometer.fixed.M"), "{e}");
        let e = validate(&parse("[magnetometer]\nn_bound_deg = -1.0\n", "t.toml").unwrap())
            .unwrap_err();
        assert!(e.0.contains("magnetometer.n_bound_deg"), "{e}");
        let e = validate(&parse("[magnetometer]\nrelearn_keep_s = -5.0\n", "t.toml").unwrap())
            .unwrap_err();
        assert!(e.0.contains("magnetometer.relearn_keep_s"), "{e}");
        let c =
            validate(&parse("[magnetometer]\nrelearn_keep_s = 0.0\n", "t.toml").unwrap()).unwrap();
        assert_eq!(c.core.calibrator.relearn_keep_s, 0.0);
        // the staleness test: off at 0, refused between 0 and 2
        let e = validate(&parse("[magnetometer]\nstale_factor = 1.5\n", "t.toml").unwrap())
            .unwrap_err();
        assert!(e.0.contains("magnetometer.stale_factor"), "{e}");
        let c =
            validate(&parse("[magnetometer]\nstale_factor = 0.0\n", "t.toml").unwrap()).unwrap();
        assert_eq!(c.core.calibrator.stale_factor, 0.0);
        // the older name still reads
        let c = validate(&parse("[magnetometer]\nmax_heading_unc_deg = 2.5\n", "t.toml").unwrap())
            .unwrap();
        assert_eq!(c.core.calibrator.n_bound_deg, 2.5);
    }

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
