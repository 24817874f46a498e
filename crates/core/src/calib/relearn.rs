//! Re-learning after a persistent change of hard or soft iron (a magnet
//! fixed near the module, a new load in the vehicle).
//!
//! While the field is flagged disturbed against the calibration in use, a
//! second estimator (the challenger) learns from the flagged samples alone;
//! the calibration in use is kept and served, since the change may still
//! go away. The challenger is dropped once the field has been as learned
//! for [`CALM_DROP_S`]. It replaces the calibration when the change has
//! lasted [`MIN_LASTING_S`], its samples cover [`MIN_COVERAGE`] of the
//! directions (the new field is consistent over a range of orientations),
//! and its fit is determined and plausible with a misfit like a
//! calibration's, not a passing disturbance's.

use super::als::{AlsSettings, Solution, StagedAls};
use super::coverage::Coverage;
use super::disturbance::Disturbance;
use super::{determined_fit, offset_within_field};
use crate::time::Timestamp;
use nalgebra::Vector3;

/// Seconds of sample time with the field as learned after which the
/// change counts as gone.
pub const CALM_DROP_S: f64 = 10.0;
/// Seconds the change must have lasted before it is learned.
pub const MIN_LASTING_S: f64 = 15.0;
/// A challenger that has not won after this many seconds starts again
/// from the samples that follow: what it learned may mix two fields (the
/// change came and went, or changed again).
pub const RESTART_S: f64 = 45.0;
/// A challenger wins only while the field was flagged this recently, s.
pub const STILL_THERE_S: f64 = 1.0;
/// A change being learned stays flagged while it was flagged this
/// recently, s (the disturbance test's own hold comes first).
pub const HOLD_S: f64 = 0.5;
/// Share of the direction bins the challenger's samples must reach, with
/// its own fit.
pub const MIN_COVERAGE: f64 = 0.3;
/// Largest predicted heading error (95 %, degrees) of a fit that replaces
/// the calibration.
pub const MAX_BOUND_DEG: f64 = 10.0;
/// Largest RMS relative misfit of such a fit.
pub const MAX_MISFIT: f64 = 0.05;
/// An offset beyond the field (a magnet close by) is believed when the
/// challenger's samples cover this share of the directions, up to
/// [`WIDE_OFFSET_FIELDS`] fields (the calibrator's own fits need
/// [`super::WIDE_COVERAGE`]).
pub const RELEARN_WIDE_COVERAGE: f64 = 0.5;
/// Largest offset believed, in fields.
pub const WIDE_OFFSET_FIELDS: f64 = 3.0;

/// The estimator learning the field of a change while it lasts.
#[derive(Clone, Debug)]
pub struct Challenger {
    als: StagedAls,
    coverage: Coverage,
    started: Timestamp,
    last_flagged: Timestamp,
    learned: u64,
    learned_at_solve: u64,
    /// The side the test last flagged.
    side: Disturbance,
    /// The change was found against the field at rest (no calibration
    /// yet): it may have been found while still under way.
    from_rest: bool,
}

impl Challenger {
    /// A challenger that starts at `time` with nothing learned.
    pub fn new(settings: AlsSettings, time: Timestamp) -> Challenger {
        Challenger {
            als: StagedAls::new(settings),
            coverage: Coverage::default(),
            started: time,
            last_flagged: time,
            learned: 0,
            learned_at_solve: 0,
            side: Disturbance::High,
            from_rest: false,
        }
    }

    /// Learns from a sample of the change (`raw` in counts, `h`
    /// normalised); `flagged` is the disturbance test's own judgement of it
    /// (a change may be held past it).
    pub fn learn(
        &mut self,
        raw: &Vector3<f64>,
        h: &Vector3<f64>,
        field: f64,
        time: Timestamp,
        flagged: Disturbance,
    ) {
        if time < self.started || time.secs_since(self.started) >= RESTART_S {
            *self = Challenger::new(self.als.settings, time);
        }
        if flagged != Disturbance::None {
            self.last_flagged = time;
            self.side = flagged;
        }
        self.als.observe(raw, field);
        if self.coverage.count(h) < self.als.settings.duplicate_cap {
            self.als.learn(h);
            self.coverage.add(h);
            self.learned += 1;
        }
    }

    /// Whether the field has been as learned long enough for the change to
    /// count as gone.
    pub fn gone(&self, time: Timestamp) -> bool {
        time >= self.last_flagged && time.secs_since(self.last_flagged) >= CALM_DROP_S
            || time < self.started
    }

    /// A challenger for a change found against the field at rest.
    pub fn from_rest(settings: AlsSettings, time: Timestamp) -> Challenger {
        Challenger {
            from_rest: true,
            ..Challenger::new(settings, time)
        }
    }

    /// Whether the change was flagged within the last `secs`.
    pub fn flagged_within(&self, time: Timestamp, secs: f64) -> bool {
        time >= self.last_flagged && time.secs_since(self.last_flagged) <= secs
    }

    /// Fits the challenger (once a second, when it learned something new)
    /// and returns its solution if it should replace the calibration.
    #[allow(clippy::too_many_arguments)]
    pub fn verdict(
        &mut self,
        var: &[f64; 3],
        scale: f64,
        field: f64,
        n_bound_deg: f64,
        up: &Vector3<f64>,
        raw_now: &Vector3<f64>,
        time: Timestamp,
    ) -> Option<Solution> {
        if self.learned == self.learned_at_solve
            || time < self.started
            || time.secs_since(self.started) < MIN_LASTING_S
            // the change must still be there
            || !self.flagged_within(time, STILL_THERE_S)
            || self.coverage.points() < super::MIN_POINTS
        {
            return None;
        }
        self.learned_at_solve = self.learned;
        let prior = StagedAls::prior_of(None, scale, field);
        let s = self.als.solve(var, scale, field, &prior, up, raw_now)?;
        let cal = s.calibration;
        if s.misfit > MAX_MISFIT && self.from_rest {
            // no one field explains what was learned: the change was still
            // under way (a magnet being brought close) when it was found;
            // learn it again from here
            let (last_flagged, side) = (self.last_flagged, self.side);
            *self = Challenger::new(self.als.settings, time);
            self.last_flagged = last_flagged;
            self.side = side;
            self.from_rest = true;
            return None;
        }
        let covered = self.coverage.fraction(|h| cal.apply(&(h * scale)));
        (determined_fit(&s, n_bound_deg)
            && 2.0 * s.sigma_deg <= MAX_BOUND_DEG
            && s.misfit <= MAX_MISFIT
            && covered >= MIN_COVERAGE
            && (offset_within_field(&cal, field)
                || covered >= RELEARN_WIDE_COVERAGE
                    && (cal.m * cal.h0).norm() <= WIDE_OFFSET_FIELDS * field))
            .then_some(s)
    }

    /// What the calibrator continues with once the challenger has won: its
    /// estimator and the directions it has seen.
    pub fn into_parts(self) -> (StagedAls, Coverage) {
        (self.als, self.coverage)
    }

    /// The side the disturbance test last flagged the change on.
    pub fn side(&self) -> Disturbance {
        self.side
    }

    /// When the change began.
    pub fn started(&self) -> Timestamp {
        self.started
    }
}
