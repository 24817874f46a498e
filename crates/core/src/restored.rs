//! Checks on a calibration restored from a file before it is trusted:
//! first that its numbers are physically possible ([`plausible`]), then,
//! over the first magnetometer samples, that it fits the field the module
//! measures now ([`Probation`]). Until it has passed, headings it gives are
//! not flagged `N`; if it fails, the calibration starts afresh.

use crate::calib::state::CalState;
use nalgebra::{Matrix3, Vector3};

/// Samples a restored calibration is judged on.
pub const PROBATION_SAMPLES: usize = 30;

/// Largest hard-iron offset, as a multiple of the field's magnitude in
/// counts: a module this magnetised reads nothing but its own offset.
const MAX_OFFSET_FIELDS: f64 = 20.0;

/// The singular values of M, in field units per normalised count, must lie
/// within this factor of 1 (the field magnitude maps to itself).
const MAX_GAIN_FACTOR: f64 = 20.0;

/// Whether the numbers in `st` can describe a real magnetometer.
pub fn plausible(st: &CalState) -> Result<(), String> {
    let scale = st.scale_counts;
    if !(crate::plausible::MIN_MAG_RAW..=crate::plausible::MAX_MAG_RAW).contains(&scale) {
        return Err(format!("scale_counts {scale} not plausible"));
    }
    if !(st.field_strength.is_finite() && st.field_strength > 0.0) {
        return Err(format!(
            "field_strength {} not plausible",
            st.field_strength
        ));
    }
    if let Some(b) = st.gyro_bias_dps {
        if !b.iter().all(|x| x.is_finite() && x.abs() <= 100.0) {
            return Err(format!("gyro bias {b:?} °/s not plausible"));
        }
    }
    if let Some(c) = &st.calibration {
        let h0 = Vector3::from(c.h0);
        if !(h0.iter().all(|x| x.is_finite()) && h0.norm() <= MAX_OFFSET_FIELDS * scale) {
            return Err(format!(
                "hard-iron offset {:?} not plausible for a field of {scale} counts",
                c.h0
            ));
        }
        let m = Matrix3::from_fn(|r, k| c.m[r][k]) * (scale / st.field_strength);
        if !m.iter().all(|x| x.is_finite()) {
            return Err("soft-iron matrix not finite".into());
        }
        let sv = m.singular_values();
        if sv
            .iter()
            .any(|s| !(*s >= 1.0 / MAX_GAIN_FACTOR && *s <= MAX_GAIN_FACTOR))
        {
            return Err(format!(
                "soft-iron matrix not plausible (gains {:.3?} of the field)",
                sv.as_slice()
            ));
        }
    }
    Ok(())
}

/// The first samples after a restore: the restored calibration must give
/// the field's magnitude, and a steady dip against gravity, on them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Probation {
    /// |calibrated| / field − 1 of each sample.
    ratios: Vec<f64>,
    /// Angle between the calibrated field and gravity, degrees, when the
    /// accelerometer showed gravity alone.
    dips: Vec<f64>,
}

/// What the probation concluded.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    /// Not enough samples yet.
    Pending,
    /// The field matched what the calibration expects.
    Passed,
    /// The field did not match; the reason.
    Failed(String),
}

impl Probation {
    /// One sample: the field as the restored calibration gives it, in the
    /// configured unit, and gravity if the body was quiet.
    pub fn add(&mut self, body: &Vector3<f64>, field: f64, quiet_accel: Option<&Vector3<f64>>) {
        if body.iter().all(|x| x.is_finite()) {
            self.ratios.push(body.norm() / field - 1.0);
            if let Some(a) = quiet_accel {
                let c = a.dot(body) / (a.norm() * body.norm());
                if c.is_finite() {
                    self.dips.push(c.clamp(-1.0, 1.0).acos().to_degrees());
                }
            }
        }
    }

    /// Judged once [`PROBATION_SAMPLES`] have been seen: the median
    /// magnitude error must be within `gate_pct` and the dip's spread
    /// within `max_dip_spread_deg` (when at least a third were quiet).
    pub fn verdict(&self, gate_pct: f64, max_dip_spread_deg: f64) -> Verdict {
        if self.ratios.len() < PROBATION_SAMPLES {
            return Verdict::Pending;
        }
        let mut r: Vec<f64> = self.ratios.iter().map(|x| x.abs()).collect();
        r.sort_by(f64::total_cmp);
        let median = r[r.len() / 2] * 100.0;
        if median > gate_pct {
            return Verdict::Failed(format!(
                "the restored calibration misses the field's magnitude by {median:.1} % (median of {} samples)",
                r.len()
            ));
        }
        if self.dips.len() * 3 >= PROBATION_SAMPLES {
            let n = self.dips.len() as f64;
            let mean = self.dips.iter().sum::<f64>() / n;
            let sd = (self.dips.iter().map(|d| (d - mean).powi(2)).sum::<f64>() / n).sqrt();
            if sd > max_dip_spread_deg {
                return Verdict::Failed(format!(
                    "with the restored calibration the dip wanders by {sd:.1}° (sd of {} quiet samples)",
                    self.dips.len()
                ));
            }
        }
        Verdict::Passed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_right_calibration_passes_a_wrong_one_fails() {
        let mut ok = Probation::default();
        let mut bad = Probation::default();
        let up = Vector3::new(0.0, 0.0, 1.0);
        for i in 0..PROBATION_SAMPLES {
            let a = i as f64 * 0.3;
            let b = Vector3::new(a.cos() * 0.5, a.sin() * 0.5, -0.866);
            ok.add(&b, 1.0, Some(&up));
            bad.add(&(b * 1.6 + Vector3::new(0.3, 0.0, 0.0)), 1.0, Some(&up));
        }
        assert_eq!(ok.verdict(15.0, 5.0), Verdict::Passed);
        assert!(matches!(bad.verdict(15.0, 5.0), Verdict::Failed(_)));
        assert_eq!(Probation::default().verdict(15.0, 5.0), Verdict::Pending);
    }
}
