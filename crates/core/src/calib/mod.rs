//! Online magnetometer calibration: raw counts in, calibrated field out.
//!
//! The [`Calibrator`] is the front of the estimators: it normalises counts,
//! gates what is learned, detects disturbances, keeps the last good
//! [`Calibration`], and decides `mag_st`. It is pure: time and the
//! accelerometer reading come with each sample.
//!
//! Two estimators:
//! - `als` (default, [`als`]): staged (sphere → diagonal → full), noise-bias
//!   compensated least squares from running moments; `N` when the predicted
//!   heading error from the calibration, as a 95 % bound (2σ), is under
//!   `max_heading_unc_deg`.
//! - `rls` ([`rls`]): the paper's recursive least squares, learning from
//!   every sample as the paper does; `N` by the coverage / residual /
//!   stability rule of [`judge_rls`].
//!
//! Either way, `L`/`P` flag a disturbance (field magnitude or dip off from
//! what was learned), and the `als` estimator learns nothing while it lasts.

pub mod als;
pub mod batch;
mod config;
pub mod coverage;
pub mod disturbance;
pub mod ellipsoid;
mod home;
mod learn;
pub mod model;
pub mod noise;
mod persist;
pub mod relearn;
mod rest;
pub mod rls;
mod rules;
pub mod stale;
mod stand_in;
pub mod state;
mod status;
mod tick;
mod turning;
pub mod uncertainty;

use crate::time::Timestamp;
use als::params::Stage;
use als::StagedAls;
pub use config::{CalibratorConfig, EstimatorKind};
use coverage::Coverage;
use disturbance::{Detector, Disturbance, DisturbanceConfig};
use learn::Seen;
pub use model::Calibration;
use nalgebra::Vector3;
use noise::{NoiseEstimator, SamplePeriod};
use rls::PaperRls;
pub use rules::{
    determined_fit, judge_rls, offset_within_field, plausible, plausible_shape, predicts_better,
    trusted_als, ADOPT_BOUND_DEG, CLEARLY_BETTER, CONVERGED_DEG, HOLD_FACTOR, MAX_AXIS_RATIO,
    MAX_OFFSET_FIELDS, WIDE_COVERAGE,
};
pub use status::{CalCounters, MagStatus, Quality};
use std::collections::VecDeque;

/// One per calibrator: the size difference between variants costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug)]
enum Engine {
    Rls(PaperRls),
    Als(StagedAls),
    Fixed,
}

/// The online magnetometer calibrator: gates the samples, learns from them, judges the result and serves the calibration in use.
#[derive(Clone, Debug)]
pub struct Calibrator {
    cfg: CalibratorConfig,
    scale: Option<f64>,
    engine: Engine,
    current: Option<Calibration>,
    coverage: Coverage,
    coverage_fraction: f64,
    /// Remembered points when coverage was last judged, and ticks since.
    coverage_points: usize,
    coverage_ticks: u32,
    /// Exponentially weighted mean of (|B|/field - 1)².
    misfit_sq: Option<f64>,
    /// Exponentially weighted mean of |B|/field - 1, the same samples.
    misfit_mean: Option<f64>,
    /// One calibration per second of sample time, oldest first.
    history: VecDeque<(Timestamp, Calibration)>,
    change_deg: Option<f64>,
    /// The last direction change computed, with the bit patterns of the
    /// two calibrations and the field it was computed from.
    change_memo: Option<([u64; 25], f64)>,
    last_tick: Option<Timestamp>,
    learned_at_tick: u64,
    stage: Option<Stage>,
    sigma_deg: Option<f64>,
    /// The fit's own spread, the part of `sigma_deg` more data shrink.
    sigma_fit_deg: Option<f64>,
    /// Misfit of the fit in use (relative, RMS).
    misfit: Option<f64>,
    /// The part of it no stage removes.
    misfit_floor: Option<f64>,
    /// The calibration served is one the data determined (or one given or
    /// restored), not the uncorrected stand-in.
    determined: bool,
    /// The first fit the data determined explained the field clearly
    /// better than the uncorrected stand-in it replaced.
    replaced_poor_stand_in: bool,
    /// The calibration in use is the uncorrected stand-in, which the fits
    /// the data determine neither predict clearly better nor turn the
    /// heading from by more than their own bound.
    confirmed_stand_in: bool,
    /// The fit in use replaced the stand-in by turning the heading from it,
    /// not by predicting the field clearly better: later fits are still
    /// weighed against the stand-in ([`stand_in`]).
    disputed: bool,
    /// Solves in a row that contradicted the choice between the stand-in
    /// and the fits ([`stand_in::PERSIST`]).
    contradictions: u32,
    /// A calibration was given (configured or restored): the field it
    /// learned is known from the start, and the disturbance test runs.
    given: bool,
    noise: NoiseEstimator,
    /// The module's sample period, for the noise estimate's memory.
    period: SamplePeriod,
    detector: Detector,
    /// The calibration met its rule at the last tick.
    trusted: bool,
    status: MagStatus,
    counters: CalCounters,
    up: Vector3<f64>,
    /// A calibration given from outside: nothing is learned, it is trusted.
    fixed: bool,
    /// Learning the field of a change while it is flagged ([`relearn`]).
    challenger: Option<relearn::Challenger>,
    /// The calibration a re-learnt one replaced.
    previous: Option<Calibration>,
    /// It, with what it had learned, while the change might still go away.
    home: Option<home::Home>,
    /// The status against the calibration in use (`status` says the field
    /// is disturbed while a re-learnt one is provisional).
    status_in_use: MagStatus,
    /// Before the scale is known: the readings so far, waiting for one to
    /// be confirmed by the next.
    unconfirmed: Vec<Seen>,
    /// The field at rest, and whether the field is judged against it
    /// ([`rest`]).
    rest: rest::AtRest,
    /// The calibrated field's direction against the turn the gyro measured
    /// ([`turning`]).
    turning: turning::Turning,
    /// Whether the calibration in use still explains the field ([`stale`]).
    staleness: stale::Staleness,
    /// The calibration in use does not explain the field now: not "N".
    stale_now: bool,
    /// Learning started again because the calibration in use stopped
    /// explaining the field: the estimator and the directions it had seen,
    /// put back if it explains the field again (the change went away
    /// before a fit of the new samples replaced it).
    stale_stash: Option<Box<(Engine, Coverage)>>,
}

pub use rest::{LARGE_CHANGE, REST_KNOWN_S, REST_REF_S, STILL_TURN_DEG, STILL_VECTOR_DEG};

/// No calibration is published before the samples have reached this many
/// distinct cells of raw space: nine unknowns need nine different points.
/// Until then no heading is sent (unless a calibration was given); then
/// the prior is served until a fit is determined.
pub const MIN_POINTS: usize = 9;

/// Weight of the newest sample in the misfit average (about 100 samples).
const MISFIT_WEIGHT: f64 = 0.01;

/// "Not moving" for the noise estimate: change between samples, fraction of
/// the normalisation scale (about 0.6° of rotation).
const SLOW_FRACTION: f64 = 0.01;

/// Disturbance margin per unit of relative misfit of the fit in use.
const MISFIT_MARGIN: f64 = 6.5;
/// The disturbance margin grows by this many noise σ of one reading.
const NOISE_MARGIN_SIGMAS: f64 = 3.0;
/// The misfit widens the margin to at most this, % of the field: a fit
/// that bad has learned two fields (a change), not one noisy one.
const MAX_WIDENED_PCT: f64 = 20.0;

impl Calibrator {
    /// A calibrator with nothing learned (or the configured prior in use).
    pub fn new(cfg: CalibratorConfig) -> Calibrator {
        let expected_dip = cfg.expected_dip_deg;
        let engine = match cfg.estimator {
            EstimatorKind::Rls => Engine::Rls(PaperRls::new(cfg.rls)),
            EstimatorKind::Als => Engine::Als(StagedAls::new(cfg.als)),
            EstimatorKind::Fixed => Engine::Fixed,
        };
        let determined = cfg.prior.is_some();
        Calibrator {
            scale: cfg.scale_counts,
            engine,
            cfg,
            current: None,
            coverage: Coverage::default(),
            coverage_fraction: 0.0,
            coverage_points: 0,
            coverage_ticks: 0,
            misfit_sq: None,
            misfit_mean: None,
            history: VecDeque::new(),
            change_deg: None,
            change_memo: None,
            last_tick: None,
            learned_at_tick: 0,
            stage: None,
            sigma_deg: None,
            sigma_fit_deg: None,
            misfit: None,
            misfit_floor: None,
            determined,
            replaced_poor_stand_in: false,
            confirmed_stand_in: false,
            disputed: false,
            contradictions: 0,
            given: determined,
            noise: NoiseEstimator::default(),
            period: SamplePeriod::default(),
            detector: Detector::expecting(expected_dip),
            trusted: false,
            status: MagStatus::Calibrating,
            counters: CalCounters::default(),
            up: Vector3::z(),
            fixed: false,
            challenger: None,
            previous: None,
            home: None,
            status_in_use: MagStatus::Calibrating,
            unconfirmed: Vec::new(),
            rest: rest::AtRest::default(),
            turning: turning::Turning::default(),
            staleness: stale::Staleness::default(),
            stale_now: false,
            stale_stash: None,
        }
    }

    /// Uses `cal` from now on as a known calibration: trusted ("N" unless
    /// disturbed), never re-learned. For data calibrated elsewhere.
    pub fn fix(&mut self, cal: Calibration) {
        self.forget_stale();
        self.current = Some(cal);
        self.trusted = true;
        self.determined = true;
        self.given = true;
        self.fixed = true;
        self.status = MagStatus::Normal;
    }

    /// Notes that the body turned by the rotation vector `step_deg` (body
    /// axes, degrees: the gyro's rate, less its bias, times the step)
    /// before the next reading.
    pub fn turned(&mut self, step_deg: &Vector3<f64>) {
        if step_deg.iter().all(|v| v.is_finite()) && self.scale.is_some() {
            self.rest.turned(step_deg);
        }
    }

    /// Learning started again because the calibration in use stopped
    /// explaining the field, and no fit of the new samples has replaced it
    /// yet ([`stale`]).
    pub fn learning_afresh(&self) -> bool {
        self.stale_stash.is_some()
    }

    /// What the staleness test measured of the calibration in use, and the
    /// learning it set aside, is dropped: another calibration is in use.
    fn forget_stale(&mut self) {
        self.staleness.reset();
        self.stale_stash = None;
        self.stale_now = false;
    }

    /// The estimator configured.
    pub fn estimator(&self) -> EstimatorKind {
        self.cfg.estimator
    }

    /// Its name.
    pub fn estimator_name(&self) -> &'static str {
        self.cfg.estimator.name()
    }

    /// Learns from one raw reading taken at `time` (with the accelerometer's
    /// reading, if any, for the dip and the heading-error probes), then
    /// returns it calibrated with the newest good calibration (`None` before
    /// one exists).
    pub fn update(
        &mut self,
        raw: &Vector3<f64>,
        accel_g: Option<&Vector3<f64>>,
        time: Timestamp,
    ) -> Option<Vector3<f64>> {
        if !raw.iter().all(|v| v.is_finite()) || raw.norm() == 0.0 {
            self.counters.rejected_invalid += 1;
            return self
                .current
                .map(|c| c.apply(raw))
                .filter(|v| v.iter().all(|x| x.is_finite()));
        }
        if self.current.is_none() && self.cfg.prior.is_some() {
            self.current = self.cfg.prior;
        }
        let slow = SLOW_FRACTION * self.scale.unwrap_or(raw.norm());
        self.period.observe(time);
        self.noise.update(raw, slow, &self.period);
        if let Some(a) = accel_g.filter(|a| a.iter().all(|v| v.is_finite()) && a.norm() > 0.1) {
            self.up = *a;
        }
        self.watch_home(raw, time);
        let field = self.cfg.field_strength;
        let before = self.current.map(|c| c.apply(raw));
        // before a fit is determined, and while the body has not turned,
        // the field is judged against its magnitude at rest
        let change_under_way =
            self.detector.state() != Disturbance::None || self.challenger.is_some();
        let eligible = matches!(self.engine, Engine::Als(_)) && !self.determined && !self.given;
        let left_rest = self.rest.update(
            raw,
            time,
            self.cfg.gate_pct / 100.0,
            self.scale.is_some(),
            eligible,
            change_under_way,
        );
        let rest_armed = self.rest.armed();
        if left_rest {
            // the dip learned at rest was the uncorrected field's
            self.detector = Detector::expecting(self.cfg.expected_dip_deg);
        }
        let ratio = match (before, self.scale) {
            (Some(b), _) => b.norm() / field,
            (None, Some(s)) if rest_armed => raw.norm() / s,
            _ => f64::NAN,
        };
        // the field at rest, uncorrected, is what the dip is judged on
        // before any calibration is published
        let stand_in = match self.scale {
            Some(sc) if before.is_none() && rest_armed => Some(raw * (field / sc)),
            _ => before,
        };
        // (the dip alone: the heading's atan2 is not needed)
        let dip = stand_in.and_then(|b| accel_g.and_then(|a| crate::geometry::dip_deg(a, &b)));
        // the field is judged from the first fit the data determine (or
        // one given or restored) ...
        let armed = match self.engine {
            Engine::Rls(_) => self.trusted,
            Engine::Als(_) => self.trusted || self.given || self.determined || rest_armed,
            Engine::Fixed => true,
        };
        // ... but until the fit is trusted it may itself be what is off:
        // what it flags is still learned from
        let gating = match self.engine {
            // a change from the field at rest is no part of the sensor's
            // calibration: it is learned on the side
            Engine::Als(_) => self.trusted || self.given || rest_armed,
            _ => armed,
        };
        let mut margin = self.disturbance_margin();
        if rest_armed {
            // the field at one place says what it is there only: a module
            // moved about a room sees it that much apart
            margin.magnitude_pct = margin.magnitude_pct.max(self.cfg.gate_pct);
        }
        let mut flagged = self.detector.update(&margin, armed, ratio, dip);
        // at rest, the raw field's direction cannot have moved further than
        // the body turned
        if let Some(side) = self.rest.moved(
            raw,
            time,
            flagged == Disturbance::None,
            accel_g.is_some(),
            margin.magnitude_pct / 100.0,
        ) {
            flagged = self.detector.enter(side);
        }
        // while a change is learned on the side, a calm field must also
        // point where the field as learned would, the body turned as the
        // gyro says: one that does not is the change passing through the
        // old magnitude
        let turned = self.rest.turned_so_far();
        if let Some(q) = &turned {
            self.turning.note(q, time);
        }
        let turned_away = match (before, turned) {
            (Some(b), Some(q)) if gating && !rest_armed => {
                flagged == Disturbance::None
                    && self.turning.moved(
                        &b,
                        &q,
                        time,
                        self.challenger.is_some(),
                        margin.magnitude_pct / 100.0,
                    )
            }
            _ => {
                self.turning.forget();
                false
            }
        };
        // a magnitude alone cannot tell the field come back from a change
        // passing through it (a new hard iron turned with the body crosses
        // the old magnitude): a change being learned is over when it has
        // not been seen for a while (a change found at rest, longer)
        let hold_s = if rest_armed {
            relearn::STILL_THERE_S
        } else {
            relearn::HOLD_S
        };
        let dist = match &self.challenger {
            Some(c)
                if flagged == Disturbance::None
                    && (turned_away || c.flagged_within(time, hold_s)) =>
            {
                c.side()
            }
            _ => flagged,
        };
        self.rest.note_change(self.challenger.is_some(), ratio);
        let seen = Seen {
            raw: *raw,
            dist,
            flagged,
            ratio,
            gating,
            time,
        };
        match self.scale {
            Some(scale) => self.learn(&seen, scale),
            None => self.settle_scale(seen),
        }
        let scale = self.scale.unwrap_or(raw.norm());
        // until the data determine a fit, counts are passed through
        // ("no correction"), once there are enough points to fit at all
        if self.current.is_none()
            && matches!(self.engine, Engine::Als(_))
            && self.coverage.points() >= MIN_POINTS
        {
            self.current = Some(self.prior_or_uncorrected(scale));
        }
        self.tick(time, raw);
        let body = self.current.map(|c| c.apply(raw));
        if let (Some(b), Disturbance::None) = (body, dist) {
            let r = b.norm() / field - 1.0;
            let m = self.misfit_sq.get_or_insert(r * r);
            *m += MISFIT_WEIGHT * (r * r - *m);
            let m = self.misfit_mean.get_or_insert(r);
            *m += MISFIT_WEIGHT * (r - *m);
            self.staleness.observe(r, time);
            if self.cfg.stale_factor > 0.0 && self.staleness.beyond(self.cfg.stale_factor) {
                self.stale_now = true;
            }
        }
        self.status_in_use = self.status_of(dist);
        self.status = self.status_of(self.reported(dist));
        body
    }

    /// `mag_st` for the judgement `dist`.
    fn status_of(&self, dist: Disturbance) -> MagStatus {
        match dist {
            Disturbance::Low => MagStatus::Low,
            Disturbance::High => MagStatus::High,
            Disturbance::None if self.trusted && !self.stale_now => MagStatus::Normal,
            Disturbance::None => MagStatus::Calibrating,
        }
    }

    /// The judgement `dist` against the calibration in use as clients are
    /// told it: a field the re-learnt (provisional) calibration explains is
    /// still off the kept one.
    fn reported(&self, dist: Disturbance) -> Disturbance {
        match (dist, &self.home) {
            (Disturbance::None, Some(h)) => h.side(),
            (d, _) => d,
        }
    }

    /// While a re-learnt calibration is provisional: brings the kept one
    /// back when the field fits it again, forgets it once the change has
    /// lasted `relearn_keep_s`.
    fn watch_home(&mut self, raw: &Vector3<f64>, time: Timestamp) {
        let Some(h) = &self.home else { return };
        match h.age_s(time) {
            Some(age) if age < self.cfg.relearn_keep_s => {}
            // accepted (or a new stream began)
            _ => {
                self.home = None;
                return;
            }
        }
        let field = self.cfg.field_strength;
        let scale = self.scale.unwrap_or(raw.norm());
        let kept = h
            .saved()
            .calibration()
            .copied()
            .unwrap_or_else(|| self.prior_or_uncorrected(scale));
        let Some(now) = self.current else { return };
        let misfit = |c: &Calibration| c.apply(raw).norm() / field - 1.0;
        let margin = self.cfg.disturbance.magnitude_pct / 100.0;
        let (r_home, r_now) = (misfit(&kept), misfit(&now));
        let back = self
            .home
            .as_mut()
            .is_some_and(|h| h.fits_again(r_home, r_now, margin, time));
        if !back {
            return;
        }
        if let Some(h) = self.home.take() {
            h.into_saved().restore(self);
            self.turning.forget();
            self.challenger = None;
            self.history.clear();
            self.learned_at_tick = self.counters.learned;
        }
    }

    /// Seconds a re-learnt calibration has been provisional, while the one
    /// it replaced is kept.
    pub fn provisional_s(&self, time: Timestamp) -> Option<f64> {
        self.home.as_ref().and_then(|h| h.age_s(time))
    }

    /// The status against the calibration in use (`status` also flags a
    /// field off a kept calibration).
    pub fn status_in_use(&self) -> MagStatus {
        self.status_in_use
    }

    /// The status the attitude follows: the one against the calibration in
    /// use (`status` also flags a field off a kept calibration), a flag
    /// counting only against a field the calibrator vouches for (before
    /// that the flag may be the fit's).
    pub fn status_for_attitude(&self) -> MagStatus {
        match self.status_in_use {
            MagStatus::Low | MagStatus::High if !self.field_vouched() => MagStatus::Calibrating,
            s => s,
        }
    }

    /// The noise variance per axis the estimator corrects for, counts².
    fn noise_var(&self) -> Option<[f64; 3]> {
        match self.cfg.noise_counts {
            Some(s) => Some([s * s; 3]),
            None => self.noise.variance(),
        }
    }

    /// The calibration a re-learnt one replaced, if any.
    pub fn previous(&self) -> Option<&Calibration> {
        self.previous.as_ref()
    }

    /// Whether a change of the field is being learned on the side.
    pub fn relearning(&self) -> bool {
        self.challenger.is_some()
    }

    /// The calibration in use, if any.
    pub fn current(&self) -> Option<&Calibration> {
        self.current.as_ref()
    }

    /// Whether the first fit the data determined predicted the field's
    /// magnitude [`CLEARLY_BETTER`] times better than the uncorrected
    /// stand-in it replaced: the heading served before it was wrong, not
    /// merely noisy.
    pub fn replaced_poor_stand_in(&self) -> bool {
        self.replaced_poor_stand_in
    }

    /// Whether the calibration served is one the data determined, or one
    /// given or restored, or the uncorrected stand-in the data confirmed
    /// (not one merely standing in).
    pub fn determined(&self) -> bool {
        self.determined
    }

    /// Whether a disturbance flagged now is judged against a field the
    /// calibrator vouches for (its fit is trusted, or the calibration was
    /// given or restored); before that the fit itself may be what is off.
    pub fn field_vouched(&self) -> bool {
        self.fixed || self.given || self.trusted || self.rest.armed()
    }

    /// The bound "N" promises, 95 %, degrees.
    pub fn n_bound_deg(&self) -> f64 {
        self.cfg.n_bound_deg
    }

    /// The configured calibration, else counts passed through at the scale
    /// of the field ("no correction").
    fn prior_or_uncorrected(&self, scale: f64) -> Calibration {
        self.cfg.prior.unwrap_or(Calibration {
            m: nalgebra::Matrix3::identity() * (self.cfg.field_strength / scale),
            h0: Vector3::zeros(),
        })
    }

    /// The disturbance margins in use: the configured ones, widened to what
    /// the fit in use shows undisturbed samples do (a real sensor in a real
    /// room is no perfect ellipsoid).
    fn disturbance_margin(&self) -> DisturbanceConfig {
        let mut d = self.cfg.disturbance;
        if let Some(m) = self.misfit {
            let widened = (MISFIT_MARGIN * 100.0 * m).min(MAX_WIDENED_PCT);
            d.magnitude_pct = d.magnitude_pct.max(widened);
        }
        // one sample is judged: its noise must not reach the margin
        if let (Some(v), Some(scale)) = (self.noise_var(), self.scale) {
            let sigma = v.iter().copied().fold(0.0, f64::max).sqrt() / scale;
            if sigma.is_finite() {
                d.magnitude_pct += NOISE_MARGIN_SIGMAS * 100.0 * sigma;
            }
        }
        d
    }

    /// The calibration status.
    pub fn status(&self) -> MagStatus {
        self.status
    }

    /// What happened to the samples so far.
    pub fn counters(&self) -> CalCounters {
        self.counters
    }

    /// The counts divided out before fitting, once known.
    pub fn scale_counts(&self) -> Option<f64> {
        self.scale
    }

    /// The local field strength in output units.
    pub fn field_strength(&self) -> f64 {
        self.cfg.field_strength
    }

    /// The heading's error from the calibration, 1σ, degrees: `quality()`'s
    /// `heading_sigma_deg` without the rest of its figures.
    pub fn heading_sigma_deg(&self) -> Option<f64> {
        self.sigma_deg
    }

    /// The figures behind the status, for the CAL record.
    pub fn quality(&self) -> Quality {
        Quality {
            coverage: self.coverage_fraction,
            residual_pct: self.misfit_sq.map(|m| 100.0 * m.sqrt()),
            change_deg: self.change_deg,
            stage: self.stage,
            heading_sigma_deg: self.sigma_deg,
            heading_sigma_fit_deg: self.sigma_fit_deg,
            model_misfit: self.misfit,
            misfit_floor: self.misfit_floor,
            noise_counts: self.noise_var().map(|v| v.map(f64::sqrt)),
            disturbance: self.reported(self.detector.state()),
        }
    }

    /// The paper's recursion, when it is the estimator (tests, benchmarks).
    pub fn rls(&self) -> Option<&PaperRls> {
        match &self.engine {
            Engine::Rls(r) => Some(r),
            Engine::Als(_) | Engine::Fixed => None,
        }
    }
}

#[cfg(test)]
mod tests;

/// Deterministic points spread evenly over the unit sphere (golden-angle
/// spiral), for tests.
#[cfg(test)]
pub(crate) fn spiral(n: usize) -> impl Iterator<Item = Vector3<f64>> {
    (0..n).map(move |i| {
        let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
        let r = (1.0 - z * z).sqrt();
        let phi = i as f64 * 2.399_963_229_728_653;
        Vector3::new(r * phi.cos(), r * phi.sin(), z)
    })
}
