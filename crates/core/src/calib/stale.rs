//! Whether the calibration in use still explains the field.
//!
//! A lasting change of hard or soft iron too small for the disturbance
//! test (a few per cent of the field: a phone holder, a tool box) turns
//! the heading by degrees. The fit keeps every sample it learned, so it
//! would take about as long again as it has run to outweigh the old field,
//! and its misfit grows as it mixes the two, so that its own bound hides
//! the change. Such a change shows as the calibrated field's magnitude
//! swinging as the body turns, by about the change's size.
//!
//! The test keeps the spread of magnitude the calibration should show (the
//! sensor's noise and the misfit its fit left), taken while it is trusted
//! and explains the field, and measures the spread of the last seconds
//! ([`TAU_S`]). Beyond [`FACTOR`] times what it should be, the calibration
//! is not `N` and learns nothing (what passes, a bridge or a tunnel, must
//! not be learnt); lasting [`LASTING_S`], learning starts again from the
//! samples that follow, what was learnt kept aside, the calibration in use
//! served until a fit of the new samples is as precise as `N` asks and
//! predicts the field better. If the calibration in use explains the field
//! again first, what it had learnt is put back.

use crate::time::Timestamp;

/// Time constant of the recent spread, seconds of sample time.
pub const TAU_S: f64 = 10.0;
/// The recent spread, as a multiple of the one expected, beyond which the
/// calibration no longer explains the field (the default of
/// `magnetometer.stale_factor`).
pub const FACTOR: f64 = 3.0;
/// The expected spread is taken again while the recent one is within this
/// multiple of it (the fit refined, the sensor warmed).
pub const REFRESH: f64 = 2.0;
/// Seconds the spread must stay beyond [`FACTOR`] before learning starts
/// again: longer than what passes (a bridge, a tunnel; a step of the
/// field's magnitude holds the spread up for tens of seconds).
pub const LASTING_S: f64 = 60.0;
/// Seconds of samples after which the spread of a calibration given or
/// restored is judged (one just learnt is measured over [`TAU_S`] first).
pub const MIN_SPAN_S: f64 = 3.0;
/// The least spread expected, relative: a sensor reported noiseless, with
/// a perfect fit, still has its quantisation.
pub const MIN_EXPECTED: f64 = 0.002;

/// What the test says at a tick.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    /// The calibration explains the field (or the test is not armed).
    Fine,
    /// It does not: not `N`.
    Stale,
    /// It has not for [`LASTING_S`]: learn again.
    Restart,
}

/// The recent spread of the calibrated field's relative magnitude, and
/// the one expected.
#[derive(Clone, Debug, Default)]
pub struct Staleness {
    /// Exponentially weighted sums of `r` and `r²`, and of the weights
    /// (what the sums are divided by: no sample stands for the time
    /// before the first).
    mean: f64,
    sq: f64,
    weight: f64,
    last: Option<Timestamp>,
    /// Seconds of samples measured since the last reset.
    span_s: f64,
    /// Seconds of samples the spread is judged after.
    min_span_s: f64,
    expected: Option<f64>,
    /// The spread predicted when the test was armed: what is expected
    /// never falls under it (a fit mixing two fields predicts more).
    floor: f64,
    /// Armed, the spread the calibration shows not yet measured.
    measuring: bool,
    beyond_since: Option<Timestamp>,
}

impl Staleness {
    /// Adds a sample judged undisturbed: `r` is its calibrated magnitude's
    /// relative misfit, |B| / F − 1.
    pub fn observe(&mut self, r: f64, time: Timestamp) {
        // unarmed, nothing is measured (arming starts the measurement)
        if !r.is_finite() || self.expected.is_none() {
            return;
        }
        let dt = match self.last {
            Some(l) if time >= l => time.secs_since(l).min(1.0),
            _ => {
                // the first sample starts the measurement
                self.mean = 0.0;
                self.sq = 0.0;
                self.weight = 0.0;
                self.span_s = 0.0;
                self.last = Some(time);
                return;
            }
        };
        self.last = Some(time);
        self.span_s += dt;
        let w = dt / TAU_S;
        self.mean += w * (r - self.mean);
        self.sq += w * (r * r - self.sq);
        self.weight += w * (1.0 - self.weight);
    }

    /// The recent spread, once enough samples were measured.
    pub fn spread(&self) -> Option<f64> {
        let enough = self.span_s >= self.min_span_s.max(MIN_SPAN_S) && self.weight > 0.0;
        enough.then(|| {
            let (m, sq) = (self.mean / self.weight, self.sq / self.weight);
            (sq - m * m).max(0.0).sqrt()
        })
    }

    /// The recent spread as a multiple of the expected one, once both
    /// are known.
    pub fn ratio(&self) -> Option<f64> {
        let expected = self.expected?;
        Some(self.spread()? / expected)
    }

    /// Whether the recent spread is now beyond `factor` times what is
    /// expected (armed, and what is expected measured): the calibration
    /// is not to be trusted from this sample on, not from the next tick.
    pub fn beyond(&self, factor: f64) -> bool {
        !self.measuring && self.ratio().is_some_and(|x| x > factor)
    }

    /// The recent RMS of the relative misfit (how well the calibration in
    /// use predicts the field's magnitude), once measured.
    pub fn rms(&self) -> Option<f64> {
        self.spread()?;
        Some((self.sq / self.weight).max(0.0).sqrt())
    }

    /// Once a tick: `predicted` is the spread the calibration in use should
    /// show (noise and misfit). The test is armed when the calibration is
    /// `trusted`; the spread a fit just learnt then shows over [`TAU_S`],
    /// if larger than predicted, is what is expected of it (it may still be
    /// refined), while of one `given` (configured or restored) `predicted`
    /// is expected from the start. While the calibration explains the
    /// field, what is expected follows it down as the fit is refined, never
    /// under what was predicted when the test was armed.
    /// The calibration is stale beyond `factor` times what is expected.
    pub fn judge(
        &mut self,
        predicted: Option<f64>,
        trusted: bool,
        given: bool,
        factor: f64,
        time: Timestamp,
    ) -> Verdict {
        let predicted = predicted
            .filter(|e| e.is_finite())
            .map(|e| e.max(MIN_EXPECTED));
        let Some(expected) = self.expected else {
            if let Some(p) = predicted.filter(|_| trusted) {
                // armed: the spread is measured from here, not over the
                // calibrations that were being learned
                self.last = None;
                self.span_s = 0.0;
                self.expected = Some(p);
                self.floor = p;
                self.measuring = !given;
                self.min_span_s = if given { MIN_SPAN_S } else { TAU_S };
            }
            return Verdict::Fine;
        };
        let Some(spread) = self.spread() else {
            return Verdict::Fine;
        };
        if std::mem::take(&mut self.measuring) {
            self.expected = Some(expected.max(spread));
            return Verdict::Fine;
        }
        let ratio = spread / expected;
        if trusted && ratio <= REFRESH {
            self.expected = Some(self.floor.max(spread.min(expected)));
        }
        if ratio > factor {
            let since = *self.beyond_since.get_or_insert(time);
            if time >= since && time.secs_since(since) >= LASTING_S {
                return Verdict::Restart;
            }
            return Verdict::Stale;
        }
        self.beyond_since = None;
        Verdict::Fine
    }

    /// Starts again, unarmed (another calibration in use, or learning
    /// started again).
    pub fn reset(&mut self) {
        *self = Staleness::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(s: f64) -> Timestamp {
        Timestamp((s * 1e6) as i64)
    }

    /// Feeds `secs` of samples at 10 Hz whose misfit swings by `amp`.
    fn feed(st: &mut Staleness, from: f64, secs: f64, amp: f64) -> f64 {
        let n = (secs * 10.0) as usize;
        for i in 0..n {
            let t = from + i as f64 * 0.1;
            st.observe(amp * (t * 0.7).sin(), at(t));
        }
        from + secs
    }

    #[test]
    fn a_field_as_expected_is_fine_and_a_swinging_one_stale_then_learnt_again() {
        let mut st = Staleness::default();
        // not armed until trusted
        let mut t = feed(&mut st, 0.0, 20.0, 0.05);
        assert_eq!(
            st.judge(Some(0.003), false, false, FACTOR, at(t)),
            Verdict::Fine
        );
        assert_eq!(st.ratio(), None);
        assert_eq!(
            st.judge(Some(0.003), true, false, FACTOR, at(t)),
            Verdict::Fine
        );
        // the swings before it was armed are not counted
        for _ in 0..30 {
            t = feed(&mut st, t, 1.0, 0.003);
            assert_eq!(
                st.judge(Some(0.003), true, false, FACTOR, at(t)),
                Verdict::Fine
            );
        }
        // a change of 5 % of the field: stale within seconds, whatever the
        // fit mixing the two fields predicts, and learnt again LASTING_S on
        let mut verdicts = Vec::new();
        for _ in 0..(LASTING_S as usize + 20) {
            t = feed(&mut st, t, 1.0, 0.05);
            verdicts.push(st.judge(Some(0.04), true, false, FACTOR, at(t)));
        }
        let stale = verdicts.iter().position(|v| *v == Verdict::Stale);
        let stale = stale.unwrap_or_else(|| panic!("{verdicts:?}"));
        assert!(stale < 5, "{verdicts:?}");
        let restart = verdicts.iter().position(|v| *v == Verdict::Restart);
        assert_eq!(restart, Some(stale + LASTING_S as usize), "{verdicts:?}");
        // not armed once reset
        st.reset();
        t = feed(&mut st, t, 20.0, 0.05);
        assert_eq!(
            st.judge(Some(0.003), false, false, FACTOR, at(t)),
            Verdict::Fine
        );
    }

    #[test]
    fn a_fit_just_learnt_is_expected_to_show_its_spread_and_followed_down() {
        let mut st = Staleness::default();
        // trusted while still being refined: its spread is what is expected
        assert_eq!(
            st.judge(Some(0.002), true, false, FACTOR, at(0.0)),
            Verdict::Fine
        );
        let mut t = feed(&mut st, 0.0, 11.0, 0.012);
        assert_eq!(
            st.judge(Some(0.002), true, false, FACTOR, at(t)),
            Verdict::Fine
        );
        let measured = st.expected.unwrap();
        assert!(measured > 0.006, "{measured}");
        // refined: what is expected follows the spread down, to the floor
        for _ in 0..60 {
            t = feed(&mut st, t, 1.0, 0.001);
            assert_eq!(
                st.judge(Some(0.002), true, false, FACTOR, at(t)),
                Verdict::Fine
            );
        }
        assert_eq!(st.expected, Some(0.002));
    }

    #[test]
    fn a_given_calibration_is_expected_to_show_what_it_predicts_from_the_start() {
        let mut st = Staleness::default();
        assert_eq!(
            st.judge(Some(0.003), true, true, FACTOR, at(0.0)),
            Verdict::Fine
        );
        // a change present from the start is not taken for its spread
        let t = feed(&mut st, 0.0, 11.0, 0.05);
        assert_eq!(
            st.judge(Some(0.003), true, true, FACTOR, at(t)),
            Verdict::Stale
        );
        // never under MIN_EXPECTED
        let mut st = Staleness::default();
        st.judge(Some(0.0), true, true, FACTOR, at(0.0));
        assert_eq!(st.expected, Some(MIN_EXPECTED));
    }
}
