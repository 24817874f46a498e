//! Whether the heading has settled on a newly trusted calibration.
//!
//! When the calibration becomes trusted the attitude filter moves its
//! heading onto the field's: what it serves is then, in effect, the mean of
//! the field's headings since, less what it has still to turn while it is
//! being moved. That mean is only as good as their spread allows: with `D` the RMS disagreement between the field's heading and
//! the filter's (over about [`CORRELATION_S`], the time the disagreement
//! takes to change), the mean of `1 + Δt / CORRELATION_S` independent
//! stretches is off by about `D / √(1 + Δt / CORRELATION_S)`. The status
//! stays "C" until that, with what is left to turn, is under half the `N`
//! bound (its 95 % within the bound); the filter is told the calibration
//! is trusted at once.

use crate::attitude::Disagreement;
use crate::calib::MagStatus;
use crate::time::Timestamp;

pub use crate::attitude::align::CORRELATION_S;

/// Tracks the last time the calibration became trusted.
#[derive(Clone, Debug, Default)]
pub struct Settle {
    /// When the calibration last became trusted, while not yet settled.
    since: Option<Timestamp>,
    /// The calibrator's status at the previous sample.
    prev: Option<MagStatus>,
}

impl Settle {
    /// Whether the heading at `time` is still settling, for the
    /// calibrator's `status`, the filter's disagreement with the field (a
    /// filter without the measure never settles) and the `N` bound.
    pub fn settling(
        &mut self,
        status: MagStatus,
        time: Timestamp,
        disagreement: Disagreement,
        n_bound_deg: f64,
    ) -> bool {
        let prev = self.prev.replace(status);
        if status != MagStatus::Normal {
            if status == MagStatus::Calibrating {
                self.since = None;
            }
            return false;
        }
        // the end of a disturbance leaves the heading anchored as it was
        if prev.is_none() || prev == Some(MagStatus::Calibrating) {
            self.since = Some(time);
        }
        // a filter that had not been trusted before the disturbance is
        // moved onto the calibration after it
        if matches!(disagreement, Disagreement::Aligning { .. }) && self.since.is_none() {
            self.since = Some(time);
        }
        let Some(since) = self.since else {
            return false;
        };
        let (d, left) = match disagreement {
            Disagreement::NoMeasure => {
                self.since = None;
                return false;
            }
            Disagreement::RmsDeg(d) if d.is_finite() => (d, 0.0),
            Disagreement::Aligning {
                rms_deg: Some(d),
                left_deg,
            } if d.is_finite() && left_deg.is_finite() => (d, left_deg.abs()),
            // no field has reached the filter yet: nothing is anchored
            _ => return true,
        };
        let dt = if time >= since {
            time.secs_since(since)
        } else {
            0.0
        };
        // the mean's error, and what the filter has still to turn to reach it
        let spread = d / (1.0 + dt / CORRELATION_S).sqrt() + left;
        if 2.0 * spread <= n_bound_deg {
            self.since = None;
            return false;
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Disagreement::{NoFieldYet, NoMeasure, RmsDeg};

    fn at(s: f64) -> Timestamp {
        Timestamp::from_secs_f64(s)
    }

    #[test]
    fn a_scattered_field_heading_settles_as_its_mean_does() {
        let mut st = Settle::default();
        assert!(!st.settling(MagStatus::Calibrating, at(0.0), RmsDeg(6.0), 3.0));
        // D = 6°: settled once 6 / √(1 + Δt) ≤ 1.5, Δt ≥ 15 s
        assert!(st.settling(MagStatus::Normal, at(1.0), RmsDeg(6.0), 3.0));
        assert!(st.settling(MagStatus::Normal, at(15.0), RmsDeg(6.0), 3.0));
        assert!(!st.settling(MagStatus::Normal, at(16.0), RmsDeg(6.0), 3.0));
        // settled stays settled while trusted
        assert!(!st.settling(MagStatus::Normal, at(17.0), RmsDeg(9.0), 3.0));
    }

    #[test]
    fn an_agreeing_field_is_settled_at_once_and_a_disturbance_is_no_new_start() {
        let mut st = Settle::default();
        assert!(!st.settling(MagStatus::Calibrating, at(0.0), RmsDeg(0.3), 3.0));
        assert!(!st.settling(MagStatus::Normal, at(1.0), RmsDeg(0.3), 3.0));
        assert!(!st.settling(MagStatus::Low, at(2.0), RmsDeg(8.0), 3.0));
        assert!(!st.settling(MagStatus::Normal, at(3.0), RmsDeg(8.0), 3.0));
        // trusted anew after "C": settling again
        assert!(!st.settling(MagStatus::Calibrating, at(4.0), RmsDeg(8.0), 3.0));
        assert!(st.settling(MagStatus::Normal, at(5.0), RmsDeg(8.0), 3.0));
    }

    #[test]
    fn a_heading_still_being_turned_is_settling_until_little_is_left() {
        let mut st = Settle::default();
        let aligning = |left_deg| Disagreement::Aligning {
            rms_deg: Some(0.5),
            left_deg,
        };
        assert!(!st.settling(MagStatus::Calibrating, at(0.0), RmsDeg(0.5), 3.0));
        assert!(st.settling(MagStatus::Normal, at(0.1), aligning(-8.0), 3.0));
        assert!(st.settling(MagStatus::Normal, at(4.0), aligning(1.4), 3.0));
        // 0.5 / √(1 + 4.5) + 1.0 ≤ 1.5
        assert!(!st.settling(MagStatus::Normal, at(4.5), aligning(-1.0), 3.0));
        // trusted after a disturbance that followed "C": the filter is
        // moved onto the calibration then, and settles as from "C"
        let mut st = Settle::default();
        assert!(!st.settling(MagStatus::Calibrating, at(0.0), RmsDeg(0.5), 3.0));
        assert!(!st.settling(MagStatus::Low, at(0.5), RmsDeg(0.5), 3.0));
        assert!(st.settling(MagStatus::Normal, at(1.0), aligning(-8.0), 3.0));
        assert!(!st.settling(MagStatus::Normal, at(5.5), aligning(-1.0), 3.0));
        let mut st = Settle::default();
        let unmeasured = Disagreement::Aligning {
            rms_deg: None,
            left_deg: 0.0,
        };
        assert!(st.settling(MagStatus::Normal, at(0.0), unmeasured, 3.0));
    }

    #[test]
    fn no_field_yet_is_settling_and_a_filter_without_the_measure_never_is() {
        let mut st = Settle::default();
        assert!(st.settling(MagStatus::Normal, at(0.0), NoFieldYet, 3.0));
        assert!(!st.settling(MagStatus::Normal, at(0.1), RmsDeg(0.2), 3.0));
        let mut st = Settle::default();
        assert!(!st.settling(MagStatus::Normal, at(0.0), NoMeasure, 3.0));
        assert!(!st.settling(MagStatus::Normal, at(0.1), NoMeasure, 3.0));
    }
}
