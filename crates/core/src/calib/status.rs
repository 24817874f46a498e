//! What the calibrator tells: the status clients see (`mag_st`), the
//! counters of what happened to samples, and the figures behind the
//! status (the CAL record).

use super::als::params::Stage;
use super::disturbance::Disturbance;

/// The calibration state as clients see it (`mag_st`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum MagStatus {
    /// "C": calibrating; a heading, if present, is not yet trusted.
    Calibrating,
    /// "N": calibrated by the documented rule.
    Normal,
    /// "L": the field is weaker than learned (a disturbance).
    Low,
    /// "P": the field is stronger than learned (a disturbance).
    High,
}

impl MagStatus {
    /// The status letter on the wire (`mag_st`).
    pub fn letter(self) -> &'static str {
        match self {
            MagStatus::Calibrating => "C",
            MagStatus::Normal => "N",
            MagStatus::Low => "L",
            MagStatus::High => "P",
        }
    }
}

/// Counters of what happened to samples.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct CalCounters {
    /// Samples the estimator learned from.
    pub learned: u64,
    /// Refused: not finite, or all zero.
    pub rejected_invalid: u64,
    /// Refused: field magnitude implausible for a trusted calibration, or
    /// (before the scale is known) a reading the next did not confirm.
    pub rejected_magnitude: u64,
    /// Refused: that part of raw space is already well sampled.
    pub rejected_duplicate: u64,
    /// Refused: during a detected disturbance.
    pub rejected_disturbance: u64,
    /// Estimator results refused as a calibration (kept the last good one).
    pub unusable_fits: u64,
    /// Calibrations replaced by one learnt after a lasting change of the
    /// field ([`relearn`](super::relearn)).
    #[serde(default)]
    pub relearned: u64,
    /// Times learning started again because the calibration in use no
    /// longer explained the field ([`stale`](super::stale)).
    #[serde(default)]
    pub stale_restarts: u64,
}

/// The figures behind the state, for the CAL record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quality {
    /// Share of field directions seen, 0 to 1.
    pub coverage: f64,
    /// RMS misfit of the recent field to the fitted sphere, % of the field.
    pub residual_pct: Option<f64>,
    /// How far the last update turned the calibration's directions, degrees.
    pub change_deg: Option<f64>,
    /// The model stage in use (`als`).
    pub stage: Option<Stage>,
    /// Predicted heading error from the calibration, 1σ, degrees.
    pub heading_sigma_deg: Option<f64>,
    /// Its part that more data would shrink (the fit's own spread), 1σ,
    /// degrees.
    pub heading_sigma_fit_deg: Option<f64>,
    /// RMS relative misfit of the learned samples to the fitted model.
    pub model_misfit: Option<f64>,
    /// The part of it the full model leaves too.
    pub misfit_floor: Option<f64>,
    /// Noise σ per axis in use, counts.
    pub noise_counts: Option<[f64; 3]>,
    /// The disturbance test's judgement.
    pub disturbance: Disturbance,
}
