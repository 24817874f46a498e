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
        // agreeing with the stand-in: it is served, with the fit's
        // uncertainty (and at least half the difference)
        if let Some((d, true)) = verdict {
            self.current = Some(self.stand_in_at_learned_radius(scale));
            self.sigma_deg = Some(s.sigma_deg.max(d / 2.0));
            self.replaced_poor_stand_in = false;
        }
        self.confirmed_stand_in = matches!(verdict, Some((_, true)));
        // turned from the stand-in, not shown clearly better than it: the
        // fit is served, the stand-in stays in contention
        self.disputed = matches!(verdict, Some((_, false)));
    }

    /// The stand-in is out of play: neither served nor weighed against
    /// the fits (a calibration restored or re-learnt replaced it).
    pub(super) fn stand_in_out_of_play(&mut self) {
        self.confirmed_stand_in = false;
        self.disputed = false;
        self.contradictions = 0;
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
            None => self.prior_or_uncorrected(scale),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calib::als::params::Stage;
    use crate::calib::{CalibratorConfig, EstimatorKind};

    const SCALE: f64 = 500.0;

    /// A fit with a hard iron of 5 % of the field, which turns the heading
    /// from the stand-in's by a few degrees: it agrees with the stand-in
    /// where its σ is large, and disagrees where it is small.
    fn fit(sigma_deg: f64) -> Solution {
        Solution {
            stage: Stage::Sphere,
            calibration: Calibration {
                m: Matrix3::identity(),
                h0: Vector3::new(25.0, 0.0, 0.0),
            },
            sigma_deg,
            sigma_fit_deg: sigma_deg,
            misfit: 0.01,
            misfit_floor: 0.01,
        }
    }

    fn calibrator() -> Calibrator {
        Calibrator::new(CalibratorConfig {
            estimator: EstimatorKind::Als,
            field_strength: SCALE,
            ..CalibratorConfig::default()
        })
    }

    const AGREES: f64 = 100.0;
    const DISAGREES: f64 = 0.01;

    fn serve(c: &mut Calibrator, sigma_deg: f64) {
        let raw = Vector3::new(300.0, 100.0, -380.0);
        c.serve_determined(&fit(sigma_deg), false, &raw, SCALE);
    }

    #[test]
    fn the_choice_between_stand_in_and_fit_changes_on_three_solves_in_a_row() {
        let mut c = calibrator();
        // a first fit that agrees confirms the stand-in at once
        serve(&mut c, AGREES);
        assert!(c.determined && c.confirmed_stand_in);
        assert_eq!(c.current().unwrap().h0, Vector3::zeros());
        // one or two disagreeing solves, broken by an agreeing one, do not
        // replace it
        for s in [DISAGREES, DISAGREES, AGREES, DISAGREES, DISAGREES] {
            serve(&mut c, s);
            assert!(c.confirmed_stand_in, "{s}");
        }
        // the third in a row does
        serve(&mut c, DISAGREES);
        assert!(!c.confirmed_stand_in && c.disputed);
        assert_eq!(c.current().unwrap().h0.x, 25.0);
        // the stand-in stays in contention: three agreeing solves bring it back
        serve(&mut c, AGREES);
        serve(&mut c, AGREES);
        assert!(c.disputed && !c.confirmed_stand_in);
        serve(&mut c, AGREES);
        assert!(c.confirmed_stand_in && !c.disputed);
        assert_eq!(c.current().unwrap().h0, Vector3::zeros());
    }

    #[test]
    fn a_fit_that_predicts_clearly_better_takes_over_for_good() {
        let mut c = calibrator();
        serve(&mut c, AGREES);
        let raw = Vector3::new(300.0, 100.0, -380.0);
        c.serve_determined(&fit(AGREES), true, &raw, SCALE);
        assert!(!c.confirmed_stand_in && !c.disputed);
        // no longer weighed against the stand-in
        for _ in 0..5 {
            serve(&mut c, AGREES);
        }
        assert_eq!(c.current().unwrap().h0.x, 25.0);
    }

    #[test]
    fn a_first_fit_that_disagrees_is_served_at_once_with_the_stand_in_in_contention() {
        let mut c = calibrator();
        serve(&mut c, DISAGREES);
        assert!(c.determined && c.disputed);
        assert_eq!(c.current().unwrap().h0.x, 25.0);
    }
}
