//! `CAL`: the calibration and the figures behind its state, at 1 Hz of sample
//! time and whenever the state changes.

use super::{round, round_opt, ser_time};
use crate::calib::{CalCounters, Calibrator};
use crate::time::Timestamp;
use serde::Serialize;
use std::sync::Arc;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Cal {
    pub class: &'static str,
    pub device: Arc<str>,
    #[serde(serialize_with = "ser_time")]
    pub time: Timestamp,
    /// Which estimator produced it ("rls" is the paper's).
    pub estimator: &'static str,
    /// "calibrating" or "calibrated".
    pub state: &'static str,
    pub mag_st: &'static str,
    /// Samples learned from, and refused.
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
    /// RMS misfit of recent samples to the fitted sphere, % of the field.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub residual_pct: Option<f64>,
    /// Largest turn of a direction over the stability window, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub change_deg: Option<f64>,
}

/// Significant digits kept for M and H0.
fn sig(x: f64, digits: i32) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return 0.0;
    }
    round(x, digits - 1 - x.abs().log10().floor() as i32)
}

impl Cal {
    pub fn from_calibrator(device: Arc<str>, time: Timestamp, c: &Calibrator, field: f64) -> Cal {
        let status = c.status();
        let q = c.quality();
        let cur = c.current();
        Cal {
            class: "CAL",
            device,
            time,
            estimator: c.estimator_name(),
            state: match status {
                crate::calib::MagStatus::Normal => "calibrated",
                crate::calib::MagStatus::Calibrating => "calibrating",
            },
            mag_st: status.letter(),
            counters: c.counters(),
            scale_counts: c.scale_counts().map(|s| sig(s, 6)),
            field_strength: field,
            m: cur.map(|c| {
                let m = c.m;
                [0, 1, 2].map(|r| [0, 1, 2].map(|k| sig(m[(r, k)], 7)))
            }),
            h0: cur.map(|c| [0, 1, 2].map(|k| sig(c.h0[k], 7))),
            coverage: round(q.coverage, 3),
            residual_pct: round_opt(q.residual_pct, 4),
            change_deg: round_opt(q.change_deg, 4),
        }
    }
}
