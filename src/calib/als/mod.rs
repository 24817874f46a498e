//! The default estimator: staged, noise-bias-compensated least squares.
//!
//! Samples go into [`moments::Moments`] (35 running sums, O(1) memory). Once
//! a second every stage is fitted from the noise-corrected moments, and each
//! gets a predicted heading error: the spread its covariance implies
//! ([`crate::calib::uncertainty`]) combined with what the stage cannot
//! explain (its model misfit, which the correction measures without the
//! noise). The stage with the smallest predicted error is used; a stage is
//! promoted only when the data determine it and demoted when they stop to.
//! Weakly observed parameters (the vertical ones under yaw-only driving)
//! stay where the moments already put them, restored ones included.

pub mod moments;
pub mod stage;

use super::ellipsoid::Quadric;
use super::uncertainty::heading_sigma_deg;
use super::Calibration;
use moments::Moments;
use nalgebra::Vector3;
use stage::{fit, quadric, Stage, U};

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AlsSettings {
    /// Weight kept per new sample, (0, 1]; 1 = no forgetting.
    pub forgetting: f64,
    /// Ridge toward the last calibration, relative to the data's weight.
    pub ridge: f64,
    /// Samples learned per cell of raw space before more are duplicates.
    pub duplicate_cap: u32,
    /// Heading error (radians) per unit of relative model misfit.
    pub model_gain: f64,
}

impl Default for AlsSettings {
    fn default() -> AlsSettings {
        AlsSettings {
            forgetting: 1.0,
            ridge: 1e-9,
            duplicate_cap: 32,
            model_gain: 2.0,
        }
    }
}

/// The result of one solve.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    pub stage: Stage,
    pub calibration: Calibration,
    /// Predicted heading error from the calibration alone, degrees (1σ).
    pub sigma_deg: f64,
    pub sigma_cov_deg: f64,
    pub sigma_model_deg: f64,
    /// Relative radial misfit the stage cannot explain.
    pub model_misfit: f64,
}

#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StagedAls {
    pub settings: AlsSettings,
    pub moments: Moments,
    pub stage: Option<Stage>,
}

/// A new stage must beat the current one by this factor to replace it.
const HYSTERESIS: f64 = 0.8;

impl StagedAls {
    pub fn new(settings: AlsSettings) -> StagedAls {
        StagedAls {
            settings,
            moments: Moments::default(),
            stage: None,
        }
    }

    pub fn learn(&mut self, h: &Vector3<f64>) {
        self.moments.add(h, self.settings.forgetting);
    }

    /// Fits every stage and picks one. `var` is the noise variance per axis
    /// in normalised units; `prior` the parameters weak directions lean to;
    /// `up` and `raw_now` (counts) place the probes of the heading error.
    pub fn solve(
        &mut self,
        var: &[f64; 3],
        scale: f64,
        field: f64,
        prior: &U,
        up: &Vector3<f64>,
        raw_now: &Vector3<f64>,
    ) -> Option<Solution> {
        if !self.moments.is_finite() {
            return None;
        }
        let psi = self.moments.psi(var);
        // quantisation of integer counts: 1/12 count² per axis
        let floor = (var.iter().sum::<f64>() / 3.0) + 1.0 / (12.0 * scale * scale);
        let psi_raw = self.moments.psi(&[0.0; 3]);
        let mut best: Option<Solution> = None;
        let mut current: Option<Solution> = None;
        for st in Stage::ALL {
            let Some(f) = fit(
                st,
                &psi,
                &psi_raw,
                self.moments.weight,
                prior,
                self.settings.ridge,
                floor,
            ) else {
                continue;
            };
            let Ok(cal) = quadric(&f.u).to_calibration(scale, field) else {
                continue;
            };
            let b = cal.apply(raw_now);
            let sigma_cov_deg = heading_sigma_deg(&f, scale, field, up, &b);
            let sigma_model_deg = (self.settings.model_gain * f.model_misfit).to_degrees();
            let s = Solution {
                stage: st,
                calibration: cal,
                sigma_deg: sigma_cov_deg.hypot(sigma_model_deg),
                sigma_cov_deg,
                sigma_model_deg,
                model_misfit: f.model_misfit,
            };
            if !s.sigma_deg.is_finite() {
                continue;
            }
            if Some(st) == self.stage {
                current = Some(s.clone());
            }
            if best.as_ref().is_none_or(|b| s.sigma_deg < b.sigma_deg) {
                best = Some(s);
            }
        }
        let chosen = match (current, best) {
            (Some(c), Some(b)) if b.sigma_deg >= HYSTERESIS * c.sigma_deg => Some(c),
            (_, b) => b,
        };
        if let Some(c) = &chosen {
            self.stage = Some(c.stage);
        }
        chosen
    }

    /// The prior parameters for a calibration (or the unit sphere).
    pub fn prior_of(cal: Option<&Calibration>, scale: f64, field: f64) -> U {
        cal.and_then(|c| stage::u_of(c, scale, field))
            .unwrap_or_else(|| {
                let mut u = U::zeros();
                u[8] = -1.0;
                u
            })
    }
}

/// The quadric of a parameter vector (re-exported for tests and tools).
pub fn quadric_of(u: &U) -> Quadric {
    quadric(u)
}
