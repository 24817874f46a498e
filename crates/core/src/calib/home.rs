//! The calibration a re-learnt one replaced ([`super::relearn`]), kept for
//! as long as the change might still go away.
//!
//! While it is kept, the field is not the one the kept calibration knows:
//! `mag_st` says so (`L`/`P`, on the side the change was flagged), while
//! the heading is computed with the re-learnt calibration, which explains
//! the field as it is now. When the field fits the kept calibration
//! clearly better than the re-learnt one for [`BACK_TAU_S`] (the magnet
//! was taken away), the kept calibration comes back at once, with what it
//! had learned. Once the change has lasted the configured time
//! (`relearn_keep_s`), it is accepted and the kept calibration forgotten.

use super::coverage::Coverage;
use super::disturbance::Disturbance;
use super::{Calibration, Calibrator, Engine, Stage};
use crate::time::Timestamp;

/// Time constant of the field's fit to either calibration, s.
pub const BACK_TAU_S: f64 = 2.0;
/// The kept calibration comes back when its RMS misfit is at most this
/// share of the re-learnt one's.
pub const CLEARLY: f64 = 0.5;

/// What the calibrator had learned before the change, as it was.
#[derive(Clone, Debug)]
pub(super) struct Saved {
    engine: Engine,
    coverage: Coverage,
    current: Option<Calibration>,
    stage: Option<Stage>,
    sigma_deg: Option<f64>,
    sigma_fit_deg: Option<f64>,
    misfit: Option<f64>,
    misfit_floor: Option<f64>,
    misfit_sq: Option<f64>,
    misfit_mean: Option<f64>,
    determined: bool,
    given: bool,
    trusted: bool,
    /// The dip the disturbance test had learned.
    dip_deg: Option<f64>,
}

impl Saved {
    /// The parts of `c` a re-learnt calibration replaces.
    pub(super) fn of(c: &Calibrator) -> Saved {
        Saved {
            engine: c.engine.clone(),
            coverage: c.coverage.clone(),
            current: c.current,
            stage: c.stage,
            sigma_deg: c.sigma_deg,
            sigma_fit_deg: c.sigma_fit_deg,
            misfit: c.misfit,
            misfit_floor: c.misfit_floor,
            misfit_sq: c.misfit_sq,
            misfit_mean: c.misfit_mean,
            determined: c.determined,
            given: c.given,
            trusted: c.trusted,
            dip_deg: c.detector.dip_ref_deg,
        }
    }

    /// Puts them back into `c`.
    pub(super) fn restore(self, c: &mut Calibrator) {
        c.engine = self.engine;
        c.coverage = self.coverage;
        c.coverage_points = 0;
        c.current = self.current;
        c.stage = self.stage;
        c.sigma_deg = self.sigma_deg;
        c.sigma_fit_deg = self.sigma_fit_deg;
        c.misfit = self.misfit;
        c.misfit_floor = self.misfit_floor;
        c.misfit_sq = self.misfit_sq;
        c.misfit_mean = self.misfit_mean;
        c.determined = self.determined;
        c.given = self.given;
        c.trusted = self.trusted;
        c.detector = super::Detector::expecting(self.dip_deg.or(c.cfg.expected_dip_deg));
        c.forget_stale();
    }

    /// The calibration it served, if any.
    pub(super) fn calibration(&self) -> Option<&Calibration> {
        self.current.as_ref()
    }
}

/// The kept calibration and how the field fits it.
#[derive(Clone, Debug)]
pub(super) struct Home {
    saved: Saved,
    /// When the re-learnt calibration took over.
    since: Timestamp,
    /// The side the change was flagged on against the kept calibration.
    side: Disturbance,
    last: Timestamp,
    /// Seconds of samples judged since, and how many.
    judged_s: f64,
    judged: u32,
    /// Weighted mean squared relative misfit to the kept calibration and
    /// to the one in use.
    home_sq: f64,
    now_sq: f64,
}

impl Home {
    /// Keeps `saved`, replaced at `time` after a change flagged on `side`.
    pub(super) fn new(saved: Saved, time: Timestamp, side: Disturbance) -> Home {
        Home {
            saved,
            since: time,
            side,
            last: time,
            judged_s: 0.0,
            judged: 0,
            home_sq: 0.0,
            now_sq: 0.0,
        }
    }

    /// The calibration kept, if it served one.
    pub(super) fn saved(&self) -> &Saved {
        &self.saved
    }

    /// Gives back what was kept.
    pub(super) fn into_saved(self) -> Saved {
        self.saved
    }

    /// The side the field is off the kept calibration on.
    pub(super) fn side(&self) -> Disturbance {
        self.side
    }

    /// Seconds the re-learnt calibration has served at `time`.
    pub(super) fn age_s(&self, time: Timestamp) -> Option<f64> {
        (time >= self.since).then(|| time.secs_since(self.since))
    }

    /// Judges one reading: `home` and `now` are its relative misfits
    /// (|B| / field - 1) with the kept calibration and the one in use, and
    /// `margin` the largest RMS misfit of a field that fits. Returns
    /// whether the field has come back to the kept calibration.
    pub(super) fn fits_again(&mut self, home: f64, now: f64, margin: f64, time: Timestamp) -> bool {
        if !(home.is_finite() && now.is_finite()) {
            return false;
        }
        let dt = if time >= self.last {
            time.secs_since(self.last).min(1.0)
        } else {
            0.0
        };
        self.last = time;
        // the first readings weigh as their mean, then as the time constant
        self.judged = self.judged.saturating_add(1);
        let w = (dt / BACK_TAU_S).max(1.0 / f64::from(self.judged)).min(1.0);
        self.home_sq += w * (home * home - self.home_sq);
        self.now_sq += w * (now * now - self.now_sq);
        self.judged_s += dt;
        self.judged_s >= BACK_TAU_S
            && self.home_sq <= margin * margin
            && self.home_sq <= CLEARLY * CLEARLY * self.now_sq
    }
}
