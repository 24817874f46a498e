//! While a change is being learned on the side: the calibrated field's
//! direction against a reading from before, turned as the gyro says the
//! body turned.
//!
//! The field as learned turns with the body; a new hard iron is fixed to
//! it and does not, so a change passing through the magnitude it replaced
//! (which the magnitude test takes for calm) still points elsewhere than
//! the field would. The reference is a calm reading: one from before the
//! change, as long as no calm reading since agreed with it well (within
//! half of what is allowed, as the disturbance test leaves within half
//! its margin): one only just inside may be the change itself.

use crate::time::Timestamp;
use nalgebra::{UnitQuaternion, Vector3};

/// Allowed on top of the margin, per radian the body turned since the
/// reference: the gyro's scale error (a few % on a MEMS gyro).
pub const TURN_ERROR: f64 = 0.03;
/// Allowed on top of the margin, per second of the reference's age: what
/// a gyro bias left uncorrected turns it by, °/s.
pub const DRIFT_DPS: f64 = 0.3;
/// How much older than the gyro's account of the turn a reading may be,
/// s: magnetometers are sampled slower than gyros, hold or interpolate
/// their last reading in between, and filter inside (on BROAD's
/// recordings the field lags the gyro by 14 ms and is held up to 10 ms
/// more). What the body turns in that time, at the rate of the last step,
/// is allowed at the reading and at the reference.
pub const LAG_S: f64 = 0.03;
/// A reference is renewed from a calm reading that agreed with it (or,
/// while nothing is being learned on the side, any) once it is this old,
/// s.
pub const RENEW_S: f64 = 1.0;

/// A calm reading to judge against, and the body's last turn.
#[derive(Clone, Debug, Default)]
pub(super) struct Turning {
    /// The reference's direction (unit, body axes), when, how the body had
    /// turned then, and what the body turned in [`LAG_S`] then (radians).
    reference: Option<(Timestamp, Vector3<f64>, UnitQuaternion<f64>, f64)>,
    /// How the body had turned at the reading before the last, and at the
    /// last, and when.
    prev: Option<(Timestamp, UnitQuaternion<f64>)>,
    last: Option<(Timestamp, UnitQuaternion<f64>)>,
}

impl Turning {
    /// Notes how the body had turned (`turned`, body to the frame the gyro
    /// started in) at the reading at `time`; called for every reading.
    pub(super) fn note(&mut self, turned: &UnitQuaternion<f64>, time: Timestamp) {
        self.prev = self.last.replace((time, *turned));
    }

    /// What the body turns in [`LAG_S`] at the rate of the last step,
    /// radians (worked out only when a reading is judged or kept).
    fn lag_turn(&self) -> f64 {
        match (self.prev, self.last) {
            (Some((t, q)), Some((now, turned))) if now > t => {
                let rate = q.angle_to(&turned) / now.secs_since(t);
                if rate.is_finite() {
                    rate * LAG_S
                } else {
                    0.0
                }
            }
            _ => 0.0,
        }
    }

    /// Forgets the reference (the calibration changed, or no gyro).
    pub(super) fn forget(&mut self) {
        self.reference = None;
    }

    /// A calm reading: the calibrated field `b` at `time`, the body turned
    /// by `turned` (as last noted). With `judge` (a change is being learned
    /// on the side), returns whether its direction is further from the
    /// reference's, turned with the body, than `margin` (a fraction), the
    /// turn and the lag allow.
    pub(super) fn moved(
        &mut self,
        b: &Vector3<f64>,
        turned: &UnitQuaternion<f64>,
        time: Timestamp,
        judge: bool,
        margin: f64,
    ) -> bool {
        // nothing judged: the reference is only kept fresh, once a second
        if let Some((t, ..)) = self.reference {
            if !judge && time >= t && time.secs_since(t) < RENEW_S {
                return false;
            }
        }
        let Some(u) = b.try_normalize(0.0) else {
            return false;
        };
        let (moved, renew, lag_now) = match self.reference {
            Some((t, ..)) if time >= t && !judge => (false, true, None),
            Some((t, r, q, lag)) if time >= t => {
                let age_s = time.secs_since(t);
                let expected = turned.inverse() * (q * r);
                let lag_now = self.lag_turn();
                let allow = margin
                    + TURN_ERROR * q.angle_to(turned)
                    + DRIFT_DPS.to_radians() * age_s
                    + lag
                    + lag_now;
                let dev = (u - expected).norm();
                (
                    dev > allow,
                    dev <= allow / 2.0 && age_s >= RENEW_S,
                    Some(lag_now),
                )
            }
            _ => (false, true, None),
        };
        if renew {
            let lag = lag_now.unwrap_or_else(|| self.lag_turn());
            self.reference = Some((time, u, *turned, lag));
        }
        moved
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(s: f64) -> Timestamp {
        Timestamp::from_civil(2026, 1, 1, 0, 0, 0, 0)
            .unwrap_or_default()
            .add_secs(s)
    }

    /// Notes `q` at `s` seconds, then judges `b` there.
    fn judged(
        t: &mut Turning,
        b: Vector3<f64>,
        q: UnitQuaternion<f64>,
        s: f64,
        judge: bool,
    ) -> bool {
        t.note(&q, at(s));
        t.moved(&b, &q, at(s), judge, 0.1)
    }

    #[test]
    fn a_field_turning_with_the_body_agrees_a_fixed_offset_does_not() {
        let world = Vector3::new(0.2, 0.5, -0.8);
        let body_at = |deg: f64| UnitQuaternion::from_euler_angles(0.0, 0.3, deg.to_radians());
        let mut t = Turning::default();
        // the reference, before the change
        let q = body_at(0.0);
        assert!(!judged(&mut t, q.inverse() * world, q, 0.0, false));
        // the field as learned, the body turned 40°
        let q = body_at(40.0);
        assert!(!judged(&mut t, q.inverse() * world, q, 2.0, true));
        // a new hard iron of a third of the field, fixed to the body
        let offset = Vector3::new(0.3, -0.1, 0.1);
        assert!(judged(&mut t, q.inverse() * world + offset, q, 2.1, true));
        // not judged while nothing is learned on the side
        assert!(!judged(&mut t, q.inverse() * world + offset, q, 2.2, false));
    }

    #[test]
    fn a_reading_late_on_a_fast_turn_is_allowed_what_the_body_turned_meanwhile() {
        let world = Vector3::new(0.6, 0.0, -0.8);
        let body_at = |deg: f64| UnitQuaternion::from_euler_angles(0.0, 0.0, deg.to_radians());
        let mut t = Turning::default();
        let q = body_at(0.0);
        assert!(!judged(&mut t, q.inverse() * world, q, 0.0, false));
        // turning at 600°/s, sampled at 200 Hz: the reading is the field of
        // 15 ms before (9° back)
        let mut moved = false;
        for k in 1..=40 {
            let s = f64::from(k) * 0.005;
            let seen = body_at(600.0 * (s - 0.015)).inverse() * world;
            moved |= judged(&mut t, seen, body_at(600.0 * s), s, true);
        }
        assert!(!moved);
        // stopped there: the field seen as with a new hard iron is too far
        let q = body_at(600.0 * 0.2);
        let offset = Vector3::new(0.0, 0.5, 0.0);
        assert!(judged(&mut t, q.inverse() * world + offset, q, 0.205, true));
    }

    /// The x axis turned `deg` about z.
    fn toward_y(deg: f64) -> Vector3<f64> {
        UnitQuaternion::from_euler_angles(0.0, 0.0, deg.to_radians()) * Vector3::x()
    }

    #[test]
    fn a_reading_only_just_within_does_not_become_the_reference() {
        let q = UnitQuaternion::identity();
        let mut t = Turning::default();
        judged(&mut t, toward_y(0.0), q, 0.0, false);
        // 5.5° off: within the margin (5.7°), not within half of it
        assert!(!judged(&mut t, toward_y(5.5), q, 2.0, true));
        // 11° from the reference, 5.5° from that reading
        assert!(judged(&mut t, toward_y(11.0), q, 2.1, true));
        // 3° off agrees well: the reference from then on
        assert!(!judged(&mut t, toward_y(3.0), q, 2.2, true));
        assert!(!judged(&mut t, toward_y(8.5), q, 3.3, true));
    }

    #[test]
    fn an_old_reference_allows_what_a_gyro_bias_turned_it_by() {
        let q = UnitQuaternion::identity();
        let mut t = Turning::default();
        judged(&mut t, toward_y(0.0), q, 0.0, false);
        assert!(judged(&mut t, toward_y(20.0), q, 2.0, true));
        // a minute on, 18° of bias is allowed besides the margin
        assert!(!judged(&mut t, toward_y(20.0), q, 60.0, true));
        // that reading was not within half of it: the reference stays
        assert!(!judged(&mut t, toward_y(-5.0), q, 61.0, true));
    }
}
