//! `CAL`: the calibration and the figures behind its state, at 1 Hz of sample
//! time and whenever the state changes.

use super::{round, round_opt, ser_time};
use crate::calib::disturbance::Disturbance;
use crate::calib::{CalCounters, Calibration, Calibrator, MagStatus};
use crate::time::Timestamp;
use serde::Serialize;
use std::sync::Arc;

/// `CAL`: the calibration and its judgement; when it changes, and once a second.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Cal {
    /// Always `"CAL"`.
    pub class: &'static str,
    /// The device path.
    pub device: Arc<str>,
    /// Sample time, UTC.
    #[serde(serialize_with = "ser_time")]
    pub time: Timestamp,
    /// Which estimator produced it: "als" (default) or "rls" (the paper's).
    pub estimator: &'static str,
    /// "calibrating", "calibrated" or "disturbed".
    pub state: &'static str,
    /// Calibration status letter, as in `ATT`.
    pub mag_st: &'static str,
    /// Model stage: "sphere" (4 unknowns), "diagonal" (7), "full" (10).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stage: Option<&'static str>,
    /// Samples learned from, and refused by reason.
    #[serde(flatten)]
    pub counters: CalCounters,
    /// Counts divided out before fitting.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scale_counts: Option<f64>,
    /// Output units of the calibrated field.
    pub field_strength: f64,
    /// Soft-iron matrix, output units per count, rows.
    #[serde(rename = "M", skip_serializing_if = "Option::is_none")]
    pub m: Option<[[f64; 3]; 3]>,
    /// Hard-iron offset, counts.
    #[serde(rename = "H0", skip_serializing_if = "Option::is_none")]
    pub h0: Option<[f64; 3]>,
    /// Fraction of field directions seen (24 bins).
    pub coverage: f64,
    /// RMS misfit of recent samples to the fitted sphere, field units and %.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub residual: Option<f64>,
    /// RMS misfit of the recent field to the fitted sphere, % of the field.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub residual_pct: Option<f64>,
    /// Predicted heading error from the calibration, 1σ, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub heading_sigma_deg: Option<f64>,
    /// The "N" bound: `mag_st` "N" promises the heading within this, 95 %
    /// (2σ), degrees.
    pub n_bound_deg: f64,
    /// RMS misfit of the learned samples to the fit in use, % of the field
    /// (what the sensor shows beyond white noise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub model_misfit_pct: Option<f64>,
    /// The calibration served is determined by the data (or was given or
    /// restored); false while the uncorrected stand-in is served.
    pub determined: bool,
    /// Magnetometer noise in use, σ per axis, counts.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise_counts: Option<[f64; 3]>,
    /// Largest turn of a direction over the stability window, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub change_deg: Option<f64>,
    /// "none", "low" or "high".
    pub disturbance: Disturbance,
    /// Seconds a re-learnt calibration has been provisional (the one it
    /// replaced is kept, and the field reported disturbed); absent
    /// otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub provisional_s: Option<f64>,
    /// Why `ATT.heading` is omitted, when no declination is known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub heading_note: Option<&'static str>,
}

/// Significant digits kept for M and H0.
fn sig(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return 0.0;
    }
    round(x, digits - 1 - x.abs().log10().floor() as i32)
}

/// M and H0 of the calibration reported last, to seven significant digits
/// as CAL gives them, with the bit patterns they were made from. A
/// calibration is reported once a second and mostly unchanged: its rounding
/// is made once, by whoever keeps this (the pipeline).
#[derive(Clone, Debug, Default)]
pub struct CalMemo {
    last: Option<Rounded>,
}

type Rounded = ([u64; 12], [[f64; 3]; 3], [f64; 3]);

impl CalMemo {
    /// M (rows) and H0 of `c`, rounded.
    fn get(&mut self, c: &Calibration) -> ([[f64; 3]; 3], [f64; 3]) {
        let key = c.bits();
        match self.last {
            Some((k, m, h0)) if k == key => (m, h0),
            _ => {
                let m = [0, 1, 2].map(|r| [0, 1, 2].map(|k| sig(c.m[(r, k)], 7)));
                let h0 = [0, 1, 2].map(|k| sig(c.h0[k], 7));
                self.last = Some((key, m, h0));
                (m, h0)
            }
        }
    }
}

impl Cal {
    /// The record of what `c` holds now (its numbers made with `memo`).
    pub fn from_calibrator(
        device: Arc<str>,
        time: Timestamp,
        c: &Calibrator,
        memo: &mut CalMemo,
    ) -> Cal {
        let status = c.status();
        let q = c.quality();
        let reported = c.current().map(|cal| memo.get(cal));
        let field = c.field_strength();
        Cal {
            class: "CAL",
            device,
            time,
            estimator: c.estimator_name(),
            state: match status {
                MagStatus::Normal => "calibrated",
                MagStatus::Calibrating => "calibrating",
                MagStatus::Low | MagStatus::High => "disturbed",
            },
            mag_st: status.letter(),
            stage: q.stage.map(|s| s.name()),
            counters: c.counters(),
            scale_counts: c.scale_counts().map(|s| sig(s, 6)),
            field_strength: field,
            m: reported.map(|r| r.0),
            h0: reported.map(|r| r.1),
            coverage: round(q.coverage, 3),
            residual: q.residual_pct.map(|r| sig(r / 100.0 * field, 4)),
            residual_pct: round_opt(q.residual_pct, 4),
            heading_sigma_deg: q
                .heading_sigma_deg
                .filter(|s| s.is_finite())
                .map(|s| sig(s, 3)),
            n_bound_deg: c.n_bound_deg(),
            model_misfit_pct: q
                .model_misfit
                .filter(|m| m.is_finite())
                .map(|m| sig(100.0 * m, 3)),
            determined: c.determined(),
            noise_counts: q.noise_counts.map(|n| n.map(|v| round(v, 2))),
            change_deg: round_opt(q.change_deg, 4),
            disturbance: q.disturbance,
            provisional_s: c.provisional_s(time).map(|s| round(s, 1)),
            heading_note: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn direct(c: &Calibration) -> ([[f64; 3]; 3], [f64; 3]) {
        let m = [0, 1, 2].map(|r| [0, 1, 2].map(|k| sig(c.m[(r, k)], 7)));
        (m, [0, 1, 2].map(|k| sig(c.h0[k], 7)))
    }

    #[test]
    fn the_kept_rounding_is_the_rounding_of_the_calibration_asked_for() {
        let mut memo = CalMemo::default();
        let mut rng = crate::rng::Rng::new(21);
        let mut c = Calibration::identity();
        for i in 0..3000 {
            if i % 3 != 0 {
                // a changed number, or a zero's sign flipped
                let k = (rng.next_u64() % 12) as usize;
                let v = (rng.uniform() - 0.5) * 10f64.powi((i % 9) - 4);
                let v = if i % 7 == 0 { -0.0 * v.signum() } else { v };
                if k < 9 {
                    c.m[k] = v;
                } else {
                    c.h0[k - 9] = v;
                }
            }
            let (m, h0) = memo.get(&c);
            let (dm, dh0) = direct(&c);
            let bits = |a: &[f64]| a.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(m.as_flattened()), bits(dm.as_flattened()), "{i}");
            assert_eq!(bits(&h0), bits(&dh0), "{i}");
        }
    }
}
