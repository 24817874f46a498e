//! The default estimator: staged, noise-bias-compensated least squares.
//!
//! Samples go into [`moments::Moments`] (35 running sums, O(1) memory). Once
//! a second every stage is fitted from the noise-corrected moments ([`fit`]);
//! the one used is, among those the data determine, the one that best
//! predicts samples it has not yet seen ([`predict`]). The predicted heading error combines
//! the spread the full model's posterior covariance implies
//! ([`crate::calib::uncertainty`]) with what the stage cannot explain (its
//! misfit to the noise-free data, which the correction measures).

pub mod fit;
pub mod moments;
pub mod params;
pub mod predict;

use super::uncertainty::heading_sigma_of;
use super::Calibration;
use fit::Prior;
use moments::Moments;
use nalgebra::Vector3;
use params::{quadric, Stage, U};
use predict::Predictors;

/// Settings of the staged adjusted least squares.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AlsSettings {
    /// Weight kept per new sample, (0, 1]; 1 = no forgetting.
    pub forgetting: f64,
    /// Samples learned per cell of raw space before more are duplicates.
    pub duplicate_cap: u32,
    /// Heading error (radians) per unit of the stage's relative misfit
    /// that the full model explains (a shape the stage leaves out).
    pub model_gain: f64,
    /// What is assumed before the data say otherwise.
    pub prior: Prior,
}

impl Default for AlsSettings {
    fn default() -> AlsSettings {
        AlsSettings {
            forgetting: 1.0,
            duplicate_cap: 32,
            model_gain: 6.0,
            prior: Prior::default(),
        }
    }
}

/// The result of one solve.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// The stage (model) the calibration comes from.
    pub stage: Stage,
    /// The calibration of that stage.
    pub calibration: Calibration,
    /// Predicted heading error from the calibration alone, degrees (1σ):
    /// the posterior's spread and the stage's misfit combined.
    pub sigma_deg: f64,
    /// The posterior's spread alone, degrees (1σ): what more data would
    /// shrink (the misfit's share stays whatever the sensor shows).
    pub sigma_fit_deg: f64,
    /// RMS relative misfit of the learned samples to the stage's fit.
    pub misfit: f64,
    /// The part of it the full model leaves too (no stage removes it).
    pub misfit_floor: f64,
}

/// Heading error (radians) per unit of the relative misfit no stage
/// removes: a radial misfit of that size, with as much across, turns the
/// horizontal field by about as much.
pub const FLOOR_GAIN: f64 = 1.0;

/// Staged adjusted least squares: running moment sums of the learned samples, a fit per stage, and the stage that best predicts samples it has not seen.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StagedAls {
    /// Its settings.
    pub settings: AlsSettings,
    /// The running sums of the learned samples.
    pub moments: Moments,
    /// `cᵀAc - d` of the last fit (scales the residual's noise).
    pub denom: f64,
    /// The stage in use.
    pub stage: Option<Stage>,
    /// How well each stage predicts new samples.
    pub predictors: Predictors,
}

impl StagedAls {
    /// An estimator with nothing learned.
    pub fn new(settings: AlsSettings) -> StagedAls {
        StagedAls {
            settings,
            moments: Moments::default(),
            denom: 1.0,
            stage: None,
            predictors: Predictors::default(),
        }
    }

    /// Scores a new raw sample (counts) against every stage's fit; call it
    /// before the sample is learned from.
    pub fn observe(&mut self, raw: &Vector3<f64>, field: f64) {
        self.predictors.observe(raw, field);
    }

    /// Adds the normalised sample `h` to the sums.
    pub fn learn(&mut self, h: &Vector3<f64>) {
        self.moments.add(h, self.settings.forgetting);
    }

    /// Fits the model. `var` is the noise variance per axis in normalised
    /// units; `prior_u` the parameters undetermined ones lean to; `up` and
    /// `raw_now` (counts) place the probes of the heading error.
    pub fn solve(
        &mut self,
        var: &[f64; 3],
        scale: f64,
        field: f64,
        prior_u: &U,
        up: &Vector3<f64>,
        raw_now: &Vector3<f64>,
    ) -> Option<Solution> {
        if !self.moments.is_finite() {
            return None;
        }
        let psi = self.moments.psi(var);
        let psi_raw = self.moments.psi(&[0.0; 3]);
        // quantisation of integer counts: 1/12 count² per axis
        let noise = var.iter().sum::<f64>() / 3.0 + 1.0 / (12.0 * scale * scale);
        let p = &self.settings.prior;
        let w = self.moments.weight;
        let all = fit::free(Stage::Full);
        let map = fit::fit(&psi, &psi_raw, w, prior_u, p, all, self.denom, noise);
        let map_cov = map.as_ref().map(|m| m.cov());
        // Early on the full model may not even be an ellipsoid: then the
        // sphere is all there is, and its error cannot be bounded yet.
        let allowed = match (&map, &map_cov) {
            (Some(m), Some(cov)) => fit::allowed_stage(m, cov, p, self.stage),
            _ => Stage::Sphere,
        };
        let mut fits = Vec::with_capacity(3);
        for st in Stage::ALL {
            // the full stage's fit is the one just made (same inputs)
            let f = match st {
                Stage::Full => map.clone(),
                _ => fit::fit(
                    &psi,
                    &psi_raw,
                    w,
                    prior_u,
                    p,
                    fit::free(st),
                    self.denom,
                    noise,
                ),
            };
            // `Quadric::to_calibration`, the ellipsoid kept for the heading σ
            let centred = f.as_ref().and_then(|f| {
                let q = quadric(&f.u);
                q.centred().ok().map(|c| (q.a, c))
            });
            let cal = centred
                .as_ref()
                .and_then(|(_, c)| c.calibration(scale, field).ok());
            self.predictors.set(st, cal);
            fits.push((f, centred, cal));
        }
        let stage = self.predictors.choose(allowed, self.stage);
        let (f, centred, cal) = &fits[Stage::ALL.iter().position(|&s| s == stage).unwrap_or(0)];
        let f = f.clone()?;
        self.denom = f.denom;
        self.stage = Some(stage);
        let calibration = (*cal)?;
        let b = calibration.apply(raw_now);
        let sigma_cov_deg = match (&map_cov, centred) {
            (Some(cov), Some((a, c))) => heading_sigma_of(a, c, cov, scale, field, up, &b),
            _ => f64::INFINITY,
        };
        // What the full model cannot explain either is the sensor's and the
        // room's (no ellipsoid removes it): it costs heading about its own
        // size. What the stage leaves out beyond that is a shape it lacks.
        let floor = map
            .as_ref()
            .map_or(0.0, |m| m.model_misfit.min(f.model_misfit));
        let shape = (f.model_misfit.powi(2) - floor.powi(2)).max(0.0).sqrt();
        let sigma_model_deg = (FLOOR_GAIN * floor)
            .hypot(self.settings.model_gain * shape)
            .to_degrees();
        Some(Solution {
            stage,
            calibration,
            sigma_deg: sigma_cov_deg.hypot(sigma_model_deg),
            sigma_fit_deg: sigma_cov_deg,
            misfit: f.model_misfit,
            misfit_floor: floor,
        })
    }

    /// The prior's centre: the shape of a sphere, the offsets of the last
    /// calibration (or of the unit sphere at the origin).
    pub fn prior_of(cal: Option<&Calibration>, scale: f64, field: f64) -> U {
        let mut u = U::zeros();
        u[8] = -1.0;
        if let Some(c) = cal.and_then(|c| params::u_of(c, scale, field)) {
            for j in 5..9 {
                u[j] = c[j];
            }
        }
        u
    }
}
