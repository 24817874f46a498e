//! Once a second of sample time: the `als` solve and the adoption of
//! the fits it gives, the adoption of a re-learnt calibration, and the
//! stability, coverage and trust judged from the calibration in use.

use super::als::{self, StagedAls};
use super::disturbance::Detector;
use super::model::Calibration;
use super::rules::{
    determined_fit, judge_rls, offset_within_field, predicts_better, trusted_als, CLEARLY_BETTER,
    WIDE_COVERAGE,
};
use super::{coverage, home, relearn, stale, Calibrator, Engine, MIN_POINTS};
use crate::time::Timestamp;
use nalgebra::Vector3;

impl Calibrator {
    /// Once per second of sample time: solve (`als`), remember the
    /// calibration, measure how far it moved, judge coverage and the state.
    pub(super) fn tick(&mut self, time: Timestamp, raw: &Vector3<f64>) {
        if let Some(last) = self.last_tick {
            if time >= last && time.secs_since(last) < 1.0 {
                return;
            }
            if time < last {
                // time went backwards (a new stream): start the window again
                self.history.clear();
            }
        }
        self.last_tick = Some(time);
        if self.fixed {
            return;
        }
        let scale = self.scale.unwrap_or(1.0);
        let field = self.cfg.field_strength;
        let var = self
            .noise_var()
            .unwrap_or([0.0; 3])
            .map(|v| v / (scale * scale));
        let spread = self.spread();
        if let Engine::Als(a) = &mut self.engine {
            // told not to serve fits, there is nothing to solve for
            if self.cfg.serve_fits
                && self.counters.learned != self.learned_at_tick
                && self.coverage.points() >= MIN_POINTS
            {
                self.learned_at_tick = self.counters.learned;
                let prior = StagedAls::prior_of(self.current.as_ref(), scale, field);
                let solved = a.solve(&var, scale, field, &prior, &self.up, raw).map(|s| {
                    let fit_rms = a.predictors.rms(s.stage);
                    (s, fit_rms)
                });
                match solved {
                    Some((s, fit_rms)) if self.servable(&s, fit_rms, spread, scale) => {
                        let clearly_better = matches!(
                            (spread, fit_rms),
                            (Some(st), Some(f)) if st >= CLEARLY_BETTER * f
                        );
                        if self.learning_afresh() {
                            // the new samples' calibration replaces the
                            // one that no longer explained the field
                            self.forget_served();
                        }
                        self.serve_determined(&s, clearly_better, raw, scale);
                    }
                    // what the data do not determine is not served: the
                    // prior (or the last good fit) stays
                    _ => self.counters.unusable_fits += 1,
                }
            }
        }
        self.challenge(time, raw, &var);
        let Some(cur) = self.current else { return };
        self.history.push_back((time, cur));
        let window = self.cfg.stability_window_s;
        while self.history.len() > 2 && time.secs_since(self.history[1].0) >= window {
            self.history.pop_front();
        }
        let (oldest_t, oldest) = self.history[0];
        self.change_deg = if time.secs_since(oldest_t) >= window {
            Some(self.direction_change_deg(&cur, &oldest, field))
        } else {
            None
        };
        // Walking every remembered point costs more than the rest of a
        // tick: redo it when the memory grew, else every tenth tick (the
        // calibration it is judged with moves slowly by then).
        self.coverage_ticks += 1;
        if self.coverage.points() != self.coverage_points || self.coverage_ticks >= 10 {
            self.coverage_points = self.coverage.points();
            self.coverage_ticks = 0;
            self.coverage_fraction = self.coverage.fraction_at(&cur, scale);
        }
        let was_trusted = self.trusted;
        self.trusted = match self.engine {
            Engine::Rls(_) => judge_rls(&self.cfg, &self.quality()),
            // learning started again: the calibration in use no longer
            // explains the field
            Engine::Als(_) if self.learning_afresh() => false,
            Engine::Als(_) => {
                self.determined
                    && trusted_als(self.sigma_deg, self.sigma_fit_deg, &self.cfg, self.trusted)
            }
            // the user vouches for a calibration given as it is
            Engine::Fixed => true,
        };
        self.judge_staleness(time, &var);
        if self.trusted && !was_trusted && !self.given {
            // what the test learned so far (the dip, a disturbance under
            // way) was judged against fits not yet trusted
            self.detector = Detector::expecting(self.cfg.expected_dip_deg);
        }
    }

    /// Whether the solve `s`, whose stage predicts new samples to the
    /// relative RMS `fit_rms`, may serve: the data determine it; a first fit
    /// predicts better than the stand-in's `spread`; after learning started
    /// again, it is as precise as "N" asks, its samples cover a re-learnt
    /// calibration's share of the directions, and it predicts the field
    /// better than the calibration in use, which still does not explain it;
    /// an offset beyond the field only from samples all round.
    fn servable(
        &self,
        s: &als::Solution,
        fit_rms: Option<f64>,
        spread: Option<f64>,
        scale: f64,
    ) -> bool {
        let covered = || {
            self.coverage
                .fraction(|h| s.calibration.apply(&(h * scale)))
        };
        determined_fit(s, self.cfg.n_bound_deg)
            && if self.learning_afresh() {
                2.0 * s.sigma_deg <= self.cfg.n_bound_deg
                    && predicts_better(fit_rms, self.staleness.rms())
                    && self.staleness.beyond(self.cfg.stale_factor)
                    && covered() >= relearn::MIN_COVERAGE
            } else {
                self.determined || predicts_better(fit_rms, spread)
            }
            && (offset_within_field(&s.calibration, self.cfg.field_strength)
                || covered() >= WIDE_COVERAGE)
    }

    /// Whether the calibration in use still explains the field
    /// ([`stale`](super::stale)): not "N" while it does not, and learnt
    /// again once that has lasted (once no change is being learned on the
    /// side: that one replaces it, or is dropped). For `als` serving its
    /// fits.
    fn judge_staleness(&mut self, time: Timestamp, var: &[f64; 3]) {
        self.stale_now = false;
        let Engine::Als(a) = &self.engine else {
            return;
        };
        let settings = a.settings;
        let factor = self.cfg.stale_factor;
        if !self.cfg.serve_fits || factor <= 0.0 {
            return;
        }
        let noise_sq = var.iter().sum::<f64>() / 3.0;
        let expected = self.misfit.map(|m| (m * m + noise_sq).sqrt());
        let verdict = self
            .staleness
            .judge(expected, self.trusted, self.given, factor, time);
        if self.learning_afresh() {
            if self.staleness.ratio().is_some_and(|x| x <= stale::REFRESH) {
                // the calibration in use explains the field again before a
                // fit of the new samples replaced it: the change went away
                // (a bridge, a tunnel), and what was learned before it is
                // put back
                if let Some(stash) = self.stale_stash.take() {
                    let (engine, coverage) = *stash;
                    self.put_learning(engine, coverage);
                }
            } else {
                self.stale_now = true;
            }
            return;
        }
        match verdict {
            stale::Verdict::Fine => {}
            stale::Verdict::Restart if self.challenger.is_none() => {
                // what was learned mixes the field that was with the one
                // that is: learn from here, serving the calibration in use
                // (the prior of the fits to come) until a fit of the new
                // samples replaces it; what was learned is kept aside
                let fresh = Engine::Als(StagedAls::new(settings));
                let old = self.put_learning(fresh, super::Coverage::default());
                self.stale_stash = Some(Box::new(old));
                self.trusted = false;
                self.stale_now = true;
                self.counters.stale_restarts += 1;
            }
            stale::Verdict::Stale | stale::Verdict::Restart => self.stale_now = true,
        }
    }

    /// The largest turn `cur` gives, against `oldest`, to the raw readings
    /// that `cur` calibrates to the bin centres at `field`
    /// ([`Calibration::max_direction_change_deg`]). The same two
    /// calibrations give the same figure, so the last one is kept with
    /// their bit patterns and given again while neither changes (once the
    /// fit has settled, at every tick).
    fn direction_change_deg(&mut self, cur: &Calibration, oldest: &Calibration, field: f64) -> f64 {
        let mut key = [0u64; 25];
        key[..12].copy_from_slice(&cur.bits());
        key[12..24].copy_from_slice(&oldest.bits());
        key[24] = field.to_bits();
        if let Some((k, v)) = &self.change_memo {
            if *k == key {
                return *v;
            }
        }
        // `unapply` of every centre, its inverse made once
        let v = match cur.m.try_inverse() {
            Some(inv) => {
                let probes = coverage::centres().map(|u| inv * (u * field) + cur.h0);
                cur.max_direction_change_deg(oldest, &probes)
            }
            None => cur.max_direction_change_deg(oldest, &[]),
        };
        self.change_memo = Some((key, v));
        v
    }

    /// How far the recent field's magnitude spreads about its own mean,
    /// relative RMS: the uncorrected stand-in's misfit to a sphere of its
    /// own radius (the scale set at rest need not be the field's elsewhere,
    /// and a wrong radius turns no heading).
    fn spread(&self) -> Option<f64> {
        let (sq, mean) = (self.misfit_sq?, self.misfit_mean?);
        Some((sq - mean * mean).max(0.0).sqrt())
    }

    /// Serves the solution `s`: its calibration, stage and figures.
    pub(super) fn adopt(&mut self, s: &als::Solution) {
        self.current = Some(s.calibration);
        self.stage = Some(s.stage);
        self.sigma_deg = Some(s.sigma_deg);
        self.sigma_fit_deg = Some(s.sigma_fit_deg);
        self.misfit = Some(s.misfit);
        self.misfit_floor = Some(s.misfit_floor);
    }

    /// Once a second: replaces the calibration by the challenger's when
    /// the change it learned has lasted and is determined.
    fn challenge(&mut self, time: Timestamp, raw: &Vector3<f64>, var: &[f64; 3]) {
        let (Engine::Als(_), Some(ch)) = (&self.engine, &mut self.challenger) else {
            return;
        };
        if !self.cfg.serve_fits {
            return;
        }
        let scale = self.scale.unwrap_or(1.0);
        let field = self.cfg.field_strength;
        let Some(s) = ch.verdict(var, scale, field, self.cfg.n_bound_deg, &self.up, raw, time)
        else {
            return;
        };
        let Some(ch) = self.challenger.take() else {
            return;
        };
        if self.home.is_none() && self.cfg.relearn_keep_s > 0.0 {
            // the vehicle's own calibration, should the change go away
            self.home = Some(home::Home::new(home::Saved::of(self), time, ch.side()));
        }
        let (als, coverage) = ch.into_parts();
        self.learn_afresh(als, coverage);
        self.previous = self.current;
        self.adopt(&s);
        self.determined = true;
        self.detector = Detector::expecting(self.cfg.expected_dip_deg);
        self.turning.forget();
        self.counters.relearned += 1;
    }

    /// Continues from `als` and the directions `coverage` has seen (a
    /// challenger's), forgetting what was judged of the calibration in use.
    fn learn_afresh(&mut self, als: StagedAls, coverage: super::Coverage) {
        self.put_learning(Engine::Als(als), coverage);
        self.forget_served();
    }

    /// Learns with `engine` from the directions `coverage` has seen from
    /// now on, nothing of it yet solved or walked; the estimator and
    /// directions it replaces are given back.
    fn put_learning(
        &mut self,
        engine: Engine,
        coverage: super::Coverage,
    ) -> (Engine, super::Coverage) {
        let old = (
            std::mem::replace(&mut self.engine, engine),
            std::mem::replace(&mut self.coverage, coverage),
        );
        self.coverage_points = 0;
        self.learned_at_tick = self.counters.learned;
        old
    }

    /// What was judged of the calibration served is forgotten, for
    /// another that replaces it: not trusted, nor taken as given (what it
    /// flags may be its own error), nor weighed against the stand-in, nor
    /// found stale.
    fn forget_served(&mut self) {
        self.stand_in_out_of_play();
        self.given = false;
        self.trusted = false;
        self.misfit_sq = None;
        self.misfit_mean = None;
        self.history.clear();
        self.forget_stale();
    }
}
