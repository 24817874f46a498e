//! The range of every numeric key, in one table, checked in one loop.
//! A value outside its range (NaN and infinities included) is refused with
//! the key's name and the range; [`super::locate`] then adds the line.
//! Keys whose values are a fixed set (`witmotion.set_rate_hz`,
//! `witmotion.set_baud`) are checked against that set by their own code.

use super::raw::{RawBaud, RawConfig};

/// A closed or half-open interval of allowed values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    pub lo: f64,
    pub hi: f64,
    /// `lo` itself is not allowed (the interval is (lo, hi]).
    pub lo_open: bool,
}

impl Range {
    const fn closed(lo: f64, hi: f64) -> Range {
        Range {
            lo,
            hi,
            lo_open: false,
        }
    }

    const fn above(lo: f64, hi: f64) -> Range {
        Range {
            lo,
            hi,
            lo_open: true,
        }
    }

    pub fn contains(&self, v: f64) -> bool {
        v.is_finite()
            && v <= self.hi
            && if self.lo_open {
                v > self.lo
            } else {
                v >= self.lo
            }
    }
}

impl std::fmt::Display for Range {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let open = if self.lo_open { "(" } else { "[" };
        write!(f, "a number in {open}{}, {}]", self.lo, self.hi)
    }
}

/// One numeric key as written (absent optional keys are not listed).
pub struct Key {
    pub name: &'static str,
    pub value: f64,
    pub range: Range,
}

fn key(name: &'static str, value: f64, range: Range) -> Key {
    Key { name, value, range }
}

fn opt(out: &mut Vec<Key>, name: &'static str, value: Option<f64>, range: Range) {
    if let Some(v) = value {
        out.push(key(name, v, range));
    }
}

/// Every numeric key of `raw` with its range.
pub fn keys(raw: &RawConfig) -> Vec<Key> {
    let d = &raw.device;
    let o = &raw.output;
    let m = &raw.magnetometer;
    let a = &raw.attitude;
    let c = &raw.capture;
    let l = &raw.location;
    let mut k = vec![
        key("device.rate_hz", d.rate_hz, Range::closed(0.1, 1000.0)),
        key("attitude.tau_acc_s", a.tau_acc_s, Range::closed(0.1, 100.0)),
        key(
            "attitude.tau_mag_s",
            a.tau_mag_s,
            Range::closed(0.1, 1000.0),
        ),
        key(
            "attitude.gyro_timing",
            a.gyro_timing,
            Range::closed(-2.0, 1.5),
        ),
        key(
            "device.accel_range_g",
            d.accel_range_g,
            Range::above(0.0, 1000.0),
        ),
        key(
            "device.gyro_range_dps",
            d.gyro_range_dps,
            Range::above(0.0, 100_000.0),
        ),
        key(
            "device.level_roll_deg",
            d.level_roll_deg,
            Range::closed(-90.0, 90.0),
        ),
        key(
            "device.level_pitch_deg",
            d.level_pitch_deg,
            Range::closed(-89.0, 89.0),
        ),
        key(
            "device.heading_offset_deg",
            d.heading_offset_deg,
            Range::closed(-180.0, 180.0),
        ),
        key(
            "device.stale_margin_s",
            d.stale_margin_s,
            Range::closed(0.0, 60.0),
        ),
        key(
            "output.client_queue",
            o.client_queue as f64,
            Range::closed(16.0, f64::from(1u32 << 20)),
        ),
        key(
            "output.client_timeout_s",
            o.client_timeout_s,
            Range::closed(0.1, 3600.0),
        ),
        key(
            "output.max_clients",
            o.max_clients as f64,
            Range::closed(1.0, 4096.0),
        ),
        key(
            "output.client_buffer_bytes",
            o.client_buffer_bytes as f64,
            Range::closed(4096.0, f64::from(16u32 << 20)),
        ),
        key("output.batch_ms", o.batch_ms, Range::closed(0.0, 1000.0)),
        key(
            "output.nmea_rate_hz",
            o.nmea_rate_hz,
            Range::above(0.0, 100.0),
        ),
        key("location.alt_m", l.alt_m, Range::closed(-1000.0, 850_000.0)),
        key(
            "capture.max_file_bytes",
            c.max_file_bytes as f64,
            Range::closed(4096.0, (1u64 << 40) as f64),
        ),
        key(
            "capture.max_files",
            f64::from(c.max_files),
            Range::closed(1.0, 10_000.0),
        ),
        key(
            "magnetometer.n_bound_deg",
            m.n_bound_deg,
            Range::above(0.0, 180.0),
        ),
        key(
            "magnetometer.relearn_keep_s",
            m.relearn_keep_s,
            Range::closed(0.0, 86_400.0),
        ),
        key(
            "magnetometer.stale_factor",
            m.stale_factor,
            Range::closed(0.0, 100.0),
        ),
        key(
            "magnetometer.gate_pct",
            m.gate_pct,
            Range::above(0.0, 100.0),
        ),
        key(
            "magnetometer.min_coverage",
            m.min_coverage,
            Range::closed(0.0, 1.0),
        ),
        key(
            "magnetometer.max_residual_pct",
            m.max_residual_pct,
            Range::above(0.0, 100.0),
        ),
        key(
            "magnetometer.max_change_deg",
            m.max_change_deg,
            Range::above(0.0, 180.0),
        ),
        key(
            "magnetometer.stability_window_s",
            m.stability_window_s,
            Range::above(0.0, 3600.0),
        ),
        key(
            "magnetometer.rls.initial_covariance",
            m.rls.initial_covariance,
            Range::above(0.0, 1e12),
        ),
        key(
            "magnetometer.rls.noise",
            m.rls.noise,
            Range::above(0.0, 1e6),
        ),
        key(
            "magnetometer.rls.forgetting",
            m.rls.forgetting,
            Range::closed(0.9, 1.0),
        ),
        key(
            "magnetometer.als.forgetting",
            m.als.forgetting,
            Range::closed(0.9, 1.0),
        ),
        key(
            "magnetometer.als.duplicate_cap",
            f64::from(m.als.duplicate_cap),
            Range::closed(1.0, 1e6),
        ),
        key(
            "magnetometer.disturbance.magnitude_pct",
            m.disturbance.magnitude_pct,
            Range::above(0.0, 100.0),
        ),
        key(
            "magnetometer.disturbance.dip_deg",
            m.disturbance.dip_deg,
            Range::closed(0.0, 90.0),
        ),
        key(
            "magnetometer.disturbance.hold_samples",
            f64::from(m.disturbance.hold_samples),
            Range::closed(1.0, 1e6),
        ),
        key(
            "attitude.gyro_noise_dps",
            a.gyro_noise_dps,
            Range::above(0.0, 100.0),
        ),
        key(
            "attitude.gyro_bias_walk_dps",
            a.gyro_bias_walk_dps,
            Range::closed(0.0, 10.0),
        ),
        key(
            "attitude.accel_noise_g",
            a.accel_noise_g,
            Range::above(0.0, 10.0),
        ),
        key(
            "attitude.heading_noise_deg",
            a.heading_noise_deg,
            Range::above(0.0, 180.0),
        ),
        key(
            "calibration.save_interval_s",
            raw.calibration.save_interval_s,
            Range::closed(1.0, 7.0 * 86_400.0),
        ),
    ];
    if let RawBaud::Rate(b) = d.baud {
        k.push(key(
            "device.baud",
            f64::from(b),
            Range::closed(50.0, 4_000_000.0),
        ));
    }
    opt(&mut k, "location.lat", l.lat, Range::closed(-90.0, 90.0));
    opt(&mut k, "location.lon", l.lon, Range::closed(-180.0, 180.0));
    opt(
        &mut k,
        "heading.declination_deg",
        raw.heading.declination_deg,
        Range::closed(-180.0, 180.0),
    );
    opt(
        &mut k,
        "magnetometer.field_strength",
        m.field_strength,
        Range::above(0.0, 1e7),
    );
    opt(
        &mut k,
        "magnetometer.scale_counts",
        m.scale_counts,
        Range::closed(1e-3, 1e9),
    );
    opt(
        &mut k,
        "magnetometer.noise_counts",
        m.noise_counts,
        Range::closed(0.0, 1e6),
    );
    k
}

/// "key: must be …" for every key out of its range.
pub fn problems(raw: &RawConfig) -> Vec<String> {
    let mut p: Vec<String> = keys(raw)
        .into_iter()
        .filter(|k| !k.range.contains(k.value))
        .map(|k| format!("{}: must be {} (got {})", k.name, k.range, k.value))
        .collect();
    // under twice, a calibration would be stale that explains the field
    // as well as when it was trusted
    let f = raw.magnetometer.stale_factor;
    if f > 0.0 && f < MIN_STALE_FACTOR {
        p.push(format!(
            "magnetometer.stale_factor: must be 0 (off) or at least {MIN_STALE_FACTOR} (got {f})"
        ));
    }
    p
}

/// The least `magnetometer.stale_factor` other than 0: the spread within
/// which the test takes the calibration as explaining the field.
const MIN_STALE_FACTOR: f64 = headingd_core::calib::stale::REFRESH;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nan_infinities_and_bounds() {
        let r = Range::above(0.0, 1.0);
        assert!(r.contains(1.0) && r.contains(1e-9));
        assert!(!r.contains(0.0) && !r.contains(f64::NAN) && !r.contains(f64::INFINITY));
        assert!(Range::closed(0.0, 1.0).contains(0.0));
    }

    #[test]
    fn the_defaults_are_in_range() {
        assert_eq!(problems(&RawConfig::default()), Vec::<String>::new());
    }
}
