//! The uncorrected stand-in weighed against the fits the data determine.
//!
//! A module may need no correction (many calibrate themselves). A fit
//! takes over from the uncorrected stand-in when it predicts the field's
//! magnitude clearly better, or when it turns the heading from the
//! stand-in's by more than its own 2σ; while the fits agree with the
//! stand-in, the stand-in is served ("confirmed"). A fit that took over by
//! turning the heading, not by predicting clearly better, leaves the
//! stand-in in contention ("disputed"): later fits are still weighed
//! against it.
//!
//! The test is made at every solve, once a second, and a right stand-in
//! fails a single 2σ test one time in twenty: within a minute by chance
//! alone. So a choice once made (the stand-in confirmed, or a fit serving
//! in its place) is changed only by [`PERSIST`] solves in a row that
//! contradict it, not by one.

use super::als::Solution;
use super::model::Calibration;
use super::{uncertainty, Calibrator, Engine};
use nalgebra::{Matrix3, Vector3};

/// Solves in a row that must contradict the choice between the stand-in
/// and the fits before it changes.
pub const PERSIST: u32 = 3;

impl Calibrator {
    /// Serves the determined solution `s`, or the stand-in it is weighed
    /// against (none where a prior is configured, or where `s` predicts
    /// the field `clearly_better`). `raw` (counts) places the heading's
    /// probes.
    pub(super) fn serve_determined(
        &mut self,
        s: &Solution,
        clearly_better: bool,
        raw: &Vector3<f64>,
        scale: f64,
    ) {
        // the stand-in is in use (nothing determined yet, or confirmed) or
        // in contention
        let in_play = !self.determined || self.confirmed_stand_in || self.disputed;
        let stand_in = (in_play && self.cfg.prior.is_none() && !clearly_better)
            .then(|| self.prior_or_uncorrected(scale));
        let verdict = stand_in.map(|c| {
            let b = s.calibration.apply(raw);
            let d = uncertainty::heading_difference_deg(&s.calibration, &c, &self.up, &b);
            (d, d <= 2.0 * s.sigma_deg)
        });
        // a solve that contradicts the choice in use
        let against = match verdict {
            Some((_, agrees)) => (self.confirmed_stand_in && !agrees) || (self.disputed && agrees),
            None => false,
        };
        if against && self.contradictions + 1 < PERSIST {
            self.contradictions += 1;
            if self.disputed {
                // the fit in use, refined
                self.adopt(s);
            }
            return;
        }
        self.contradictions = 0;
        if !self.determined {
            self.replaced_poor_stand_in = clearly_better;
            // the misfit so far measured the stand-in
            self.misfit_sq = None;
            self.misfit_mean = None;
        }
        self.determined = true;
        self.adopt(s);
        match verdict {
            // agreeing with the stand-in: it is served, with the fit's
            // uncertainty (and at least half the difference)
            Some((d, true)) => {
                self.current = Some(self.stand_in_at_learned_radius(scale));
                self.sigma_deg = Some(s.sigma_deg.max(d / 2.0));
                self.confirmed_stand_in = true;
                self.replaced_poor_stand_in = false;
                self.disputed = false;
            }
            // turned from the stand-in, not shown clearly better than it:
            // the fit is served, the stand-in stays in contention
            Some((_, false)) => {
                self.confirmed_stand_in = false;
                self.disputed = true;
            }
            None => {
                self.confirmed_stand_in = false;
                self.disputed = false;
            }
        }
    }

    /// The stand-in (no offset, no shape) at the radius of the samples
    /// learned, rather than of the field where the module lay: the field's
    /// magnitude where it was moved, which the disturbance test judges
    /// the field against (a radius turns no heading).
    fn stand_in_at_learned_radius(&self, scale: f64) -> Calibration {
        let ms = match &self.engine {
            Engine::Als(a) => a.moments.mean_square_norm(),
            _ => None,
        };
        match ms {
            Some(ms) => Calibration {
                m: Matrix3::identity() * (self.cfg.field_strength / (scale * ms.sqrt())),
                h0: Vector3::zeros(),
            },
            _ => self.prior_or_uncorrected(scale),
        }
    }
}
