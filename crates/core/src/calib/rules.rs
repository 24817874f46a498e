//! The rules fits and calibrations are judged by: whether the data
//! determine a fit, whether it predicts the field better than the
//! stand-in, whether its offset and shape are plausible, and when a
//! calibration is trusted ("N"), with the limits they use.

use super::als;
use super::model::Calibration;
use super::{CalibratorConfig, Quality};

/// Largest hard-iron offset a fit may have, in units of the field: beyond
/// it the offset is the data's lack of coverage, not a magnet.
pub const MAX_OFFSET_FIELDS: f64 = 1.0;
/// Largest ratio of the soft-iron matrix's largest to smallest axis.
pub const MAX_AXIS_RATIO: f64 = 2.0;
/// A fit is served once its predicted heading error (95 %) is under this,
/// degrees (and the "N" bound): before that the prior is the better guess.
pub const ADOPT_BOUND_DEG: f64 = 60.0;

/// Share of the direction bins the samples must reach, with the fit, for
/// an offset beyond the field to be believed (a vehicle's hard iron can be
/// that large; a fit to a small cap of directions often is).
pub const WIDE_COVERAGE: f64 = 0.75;

/// Whether the data determine the solution `s` well enough to serve it:
/// a bounded heading error and a soft iron of plausible shape (the offset
/// is judged with the coverage, [`offset_within_field`]).
pub fn determined_fit(s: &als::Solution, n_bound_deg: f64) -> bool {
    let adopt = ADOPT_BOUND_DEG.max(n_bound_deg);
    s.sigma_deg.is_finite() && 2.0 * s.sigma_deg <= adopt && plausible_shape(&s.calibration)
}

/// How many times better than the stand-in a first fit must predict the
/// field's magnitude for the stand-in to count as wrong rather than noisy.
pub const CLEARLY_BETTER: f64 = 2.0;

/// Whether a first fit predicts new samples (`fit_rms`, relative RMS of
/// the field's magnitude, scored before they are learned) better than the
/// uncorrected stand-in does (`stand_in_rms`): else the stand-in stays.
pub fn predicts_better(fit_rms: Option<f64>, stand_in_rms: Option<f64>) -> bool {
    match (fit_rms, stand_in_rms) {
        (Some(f), Some(s)) => f < s,
        _ => false,
    }
}

/// The hard-iron offset is smaller than the field.
pub fn offset_within_field(c: &Calibration, field: f64) -> bool {
    (c.m * c.h0).norm() <= MAX_OFFSET_FIELDS * field
}

/// A finite soft iron whose axes differ by at most [`MAX_AXIS_RATIO`].
pub fn plausible_shape(c: &Calibration) -> bool {
    let sv = c.m.singular_values();
    let (lo, hi) = (sv.min(), sv.max());
    c.is_finite() && lo > 0.0 && hi <= MAX_AXIS_RATIO * lo
}

/// An offset within the field and a plausible shape.
pub fn plausible(c: &Calibration, field: f64) -> bool {
    offset_within_field(c, field) && plausible_shape(c)
}

/// The fit's own spread (95 %, degrees) must be under this for "N",
/// whatever the bound: the calibration has converged, and what is left of
/// the predicted error is what the sensor's misfit costs, which more data
/// would not shrink.
pub const CONVERGED_DEG: f64 = 1.0;

/// The `als` rule for "N": the predicted heading error `sigma_deg` (1σ:
/// the fit's spread and the misfit the sensor shows), as a 95 % bound, is
/// under `n_bound_deg`, and the fit's own spread `sigma_fit_deg` under
/// [`CONVERGED_DEG`].
/// Once met, the rule is kept until the figures exceed its limits by
/// [`HOLD_FACTOR`] (they follow the vehicle's attitude and wander).
pub fn trusted_als(
    sigma_deg: Option<f64>,
    sigma_fit_deg: Option<f64>,
    cfg: &CalibratorConfig,
    was_trusted: bool,
) -> bool {
    let k = if was_trusted { HOLD_FACTOR } else { 1.0 };
    let fit = sigma_fit_deg.or(sigma_deg);
    sigma_deg.is_some_and(|s| 2.0 * s <= k * cfg.n_bound_deg)
        && fit.is_some_and(|s| 2.0 * s <= k * CONVERGED_DEG.min(cfg.n_bound_deg))
}

/// How far past the "N" rule's limits a trusted calibration may go before
/// it is "C" again.
pub const HOLD_FACTOR: f64 = 1.5;

/// The `rls` rule for "N": a valid calibration, enough of the sphere seen,
/// a small misfit, and no direction moved over the stability window.
pub fn judge_rls(cfg: &CalibratorConfig, q: &Quality) -> bool {
    q.coverage >= cfg.min_coverage
        && q.residual_pct.is_some_and(|r| r <= cfg.max_residual_pct)
        && q.change_deg.is_some_and(|c| c <= cfg.max_change_deg)
}
