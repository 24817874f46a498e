//! The field at rest: before any fit is determined, and while the gyro
//! says the body has hardly turned, the raw field is judged against what
//! it was at rest.
//!
//! At one orientation the raw field's magnitude cannot change whatever
//! the sensor's calibration, so a change is a disturbance (a magnet
//! brought close), found before anything is calibrated. While the body is
//! also still, the raw field's direction is judged against a recent
//! reading: it cannot have moved further than the body turned, on any
//! plausible soft iron, and the margin allow.

use super::disturbance::Disturbance;
use super::MAX_AXIS_RATIO;
use crate::time::Timestamp;
use nalgebra::{UnitQuaternion, Vector3};

/// Until the body has turned this far (degrees) since the scale was set,
/// and before any fit is determined, once the raw field has been seen
/// steady at rest ([`REST_KNOWN_S`]), the field's magnitude is judged
/// against the scale (the magnitude of the first readings). A disturbance
/// found so stays judged so until it is gone.
pub const STILL_TURN_DEG: f64 = 15.0;
/// While the body is still and has turned less than this (degrees) since
/// a reading of the last [`REST_REF_S`], the raw field's direction is
/// judged against that reading too, not only its magnitude.
pub const STILL_VECTOR_DEG: f64 = 5.0;
/// A change from the field at rest this large (relative magnitude) is a
/// strong field close by: while it lasts nothing is learned from it, even
/// where its magnitude passes through the old one.
pub const LARGE_CHANGE: f64 = 0.3;
/// The field at rest is what it is judged against once the raw field has
/// stayed within `gate_pct` of one reading this long, s.
pub const REST_KNOWN_S: f64 = 1.0;
/// How old the reading the direction is judged against may grow, s.
pub const REST_REF_S: f64 = 1.0;

/// What is known of the field at rest, and whether it is what the field
/// is judged against.
#[derive(Clone, Debug, Default)]
pub(super) struct AtRest {
    /// How the body has turned since the scale was set (from the gyro);
    /// `None` without a gyro.
    turned: Option<UnitQuaternion<f64>>,
    /// The field is judged against its magnitude at rest.
    armed: bool,
    /// The field at rest has been seen steady for [`REST_KNOWN_S`].
    known: bool,
    /// Since when, and from which raw reading, it has been steady.
    steady: Option<(Timestamp, Vector3<f64>)>,
    /// The largest relative change of the field's magnitude from the
    /// field at rest while a change found so lasts.
    change: f64,
    /// A recent raw reading judged so (counts), when, and how the body
    /// had turned then.
    reference: Option<(Timestamp, Vector3<f64>, UnitQuaternion<f64>)>,
}

impl AtRest {
    /// Notes that the body turned by the rotation vector `step_deg`
    /// (degrees).
    pub(super) fn turned(&mut self, step_deg: &Vector3<f64>) {
        let step = UnitQuaternion::from_scaled_axis(step_deg.map(f64::to_radians));
        let q = self.turned.get_or_insert_with(UnitQuaternion::identity);
        *q *= step;
    }

    /// How the body has turned since the scale was set (body to the frame
    /// the gyro started in); `None` without a gyro.
    pub(super) fn turned_so_far(&self) -> Option<UnitQuaternion<f64>> {
        self.turned
    }

    /// Whether the field is judged against its magnitude at rest.
    pub(super) fn armed(&self) -> bool {
        self.armed
    }

    /// Decides, at the reading `raw`, whether the field is judged at rest:
    /// `eligible` when no fit is determined or given, `scale_known` once
    /// the normalisation is set, `change_under_way` while a disturbance is
    /// flagged or learned. Returns whether it has just stopped being so.
    pub(super) fn update(
        &mut self,
        raw: &Vector3<f64>,
        time: Timestamp,
        gate_frac: f64,
        scale_known: bool,
        eligible: bool,
        change_under_way: bool,
    ) -> bool {
        let was = self.armed;
        // the field at rest is known once it has been seen steady a while
        if !self.known && scale_known && self.turned.is_some() {
            match self.steady {
                Some((t0, r)) if (raw - r).norm() <= gate_frac * r.norm() => {
                    self.known = time >= t0 && time.secs_since(t0) >= REST_KNOWN_S;
                }
                _ => self.steady = Some((time, *raw)),
            }
        }
        // without a gyro, nothing says the body has not turned (the angle
        // is only worked out when the rest of the rule leaves it to decide)
        let still = || {
            let turned_deg = self
                .turned
                .map_or(f64::INFINITY, |q| q.angle().to_degrees());
            turned_deg < STILL_TURN_DEG
        };
        self.armed = eligible && self.known && (still() || self.armed && change_under_way);
        was && !self.armed
    }

    /// While armed, judges the raw field's direction: the body is still
    /// (`still`: an accelerometer reading) and has hardly turned since a
    /// reading of the last [`REST_REF_S`] (renewed while `calm`, the
    /// disturbance test's verdict), so the raw field cannot have moved
    /// further than that turn and `margin` (a fraction) allow. Returns the
    /// side of a field that did.
    pub(super) fn moved(
        &mut self,
        raw: &Vector3<f64>,
        time: Timestamp,
        calm: bool,
        still: bool,
        margin: f64,
    ) -> Option<Disturbance> {
        if !self.armed {
            self.reference = None;
            return None;
        }
        let renew = match self.reference {
            Some((t, _, _)) => calm && (time < t || time.secs_since(t) >= REST_REF_S),
            None => true,
        };
        let now = self.turned.unwrap_or_else(UnitQuaternion::identity);
        if renew {
            self.reference = Some((time, *raw, now));
        }
        let (r, turn) = self
            .reference
            .map_or((*raw, 0.0), |(_, r, q)| (r, q.angle_to(&now)));
        let allow = margin + turn * MAX_AXIS_RATIO;
        (calm
            && still
            && turn.to_degrees() < STILL_VECTOR_DEG
            && (raw - r).norm() > allow * r.norm())
        .then(|| {
            if raw.norm() < r.norm() {
                Disturbance::Low
            } else {
                Disturbance::High
            }
        })
    }

    /// Follows the largest change from the field at rest (`ratio`, the
    /// raw magnitude over the scale) while one is being learned.
    pub(super) fn note_change(&mut self, learning: bool, ratio: f64) {
        self.change = match learning {
            true if self.armed && ratio.is_finite() => self.change.max((ratio - 1.0).abs()),
            true if self.armed => self.change,
            _ => 0.0,
        };
    }

    /// Whether a change this large from the field at rest is being learned
    /// that what seems calm may be the change passing through the old
    /// magnitude.
    pub(super) fn large_change(&self, learning: bool) -> bool {
        self.armed && learning && self.change >= LARGE_CHANGE
    }
}
