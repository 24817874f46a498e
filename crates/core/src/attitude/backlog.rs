//! The raw field kept, with the gyro's attitude at the time, while no
//! calibration exists yet.
//!
//! A filter that starts its heading from the first calibrated field (and
//! their running mean after it) takes it from whatever the body is doing
//! when the first fit arrives, which is usually in motion: a real sensor's
//! field under rotation is off by degrees for seconds at a time. The
//! readings taken before, often at rest, calibrated afterwards with that
//! first fit and turned into the gyro's frame of their time, give the same
//! heading from steadier data.

use nalgebra::{Matrix3, Vector3};
use std::collections::VecDeque;

/// How far back the readings are kept, s.
pub const BACKLOG_S: f64 = 10.0;
/// One reading kept per this much time, s.
const STEP_S: f64 = 0.05;

/// A raw reading and the body → gyro-frame rotation when it was taken.
#[derive(Clone, Debug)]
struct Entry {
    t_s: f64,
    raw: Vector3<f64>,
    r6: Matrix3<f64>,
}

/// Readings of the last [`BACKLOG_S`], one per [`STEP_S`].
#[derive(Clone, Debug, Default)]
pub struct Backlog {
    entries: VecDeque<Entry>,
}

impl Backlog {
    /// Keeps `raw` (taken at `t_s`, with the body turned by `r6()` into the
    /// gyro's frame) if the last one kept is [`STEP_S`] old; `r6` is only
    /// called for a reading kept.
    pub fn push(&mut self, t_s: f64, raw: &Vector3<f64>, r6: impl FnOnce() -> Matrix3<f64>) {
        if !raw.iter().all(|v| v.is_finite()) {
            return;
        }
        if self.entries.back().is_some_and(|e| t_s - e.t_s < STEP_S) {
            return;
        }
        while self
            .entries
            .front()
            .is_some_and(|e| t_s - e.t_s > BACKLOG_S)
        {
            self.entries.pop_front();
        }
        self.entries.push_back(Entry {
            t_s,
            raw: *raw,
            r6: r6(),
        });
    }

    /// The mean heading of the kept readings calibrated by `calibrate`, in
    /// the gyro's frame: the angle, radians counter-clockwise from that
    /// frame's y axis (VQF's heading offset), of the horizontal field's mean
    /// direction. `None` without readings.
    pub fn offset_rad(
        &self,
        calibrate: &dyn Fn(&Vector3<f64>) -> Option<Vector3<f64>>,
    ) -> Option<f64> {
        let (mut s, mut c, mut n) = (0.0, 0.0, 0);
        for e in &self.entries {
            let Some(m) = calibrate(&e.raw) else { continue };
            let h = e.r6 * m;
            let norm = h.x.hypot(h.y);
            if norm.is_finite() && norm > 0.0 {
                s += h.x / norm;
                c += h.y / norm;
                n += 1;
            }
        }
        (n > 0 && s.hypot(c) > 0.0).then(|| s.atan2(c))
    }

    /// The time the kept readings stand for, s (each for a step).
    pub fn span_s(&self) -> f64 {
        match (self.entries.front(), self.entries.back()) {
            (Some(a), Some(b)) => b.t_s - a.t_s + STEP_S,
            _ => 0.0,
        }
    }

    /// Forgets every reading.
    pub fn clear(&mut self) {
        self.entries.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_offset_is_the_mean_direction_of_the_calibrated_readings() {
        let mut b = Backlog::default();
        let id = Matrix3::identity();
        // a field pointing 30° and 40° from y towards x, offset by a hard iron
        let h0 = Vector3::new(5.0, -3.0, 1.0);
        for (i, deg) in [30.0f64, 40.0].iter().enumerate() {
            let r = deg.to_radians();
            let m = Vector3::new(r.sin(), r.cos(), -1.5) + h0;
            b.push(i as f64, &m, || id);
        }
        let off = b.offset_rad(&|raw| Some(raw - h0)).unwrap();
        assert!(
            (off.to_degrees() - 35.0).abs() < 1e-9,
            "{}",
            off.to_degrees()
        );
        // uncorrected, the hard iron turns it
        let raw = b.offset_rad(&|raw| Some(*raw)).unwrap();
        assert!((raw.to_degrees() - 35.0).abs() > 5.0);
    }

    #[test]
    fn only_the_last_seconds_are_kept_one_per_step() {
        let mut b = Backlog::default();
        let id = Matrix3::identity();
        for i in 0..10_000 {
            b.push(i as f64 * 0.01, &Vector3::new(1.0, 0.0, 0.0), || id);
        }
        // one per step (a step a sample late where the times round down)
        let n = b.entries.len() as f64;
        assert!(
            (BACKLOG_S / (STEP_S + 0.01)..=BACKLOG_S / STEP_S + 1.0).contains(&n),
            "{n}"
        );
        b.push(200.0, &Vector3::new(0.0, 1.0, 0.0), || id);
        assert_eq!(b.entries.len(), 1);
        assert_eq!(b.offset_rad(&|raw| Some(*raw)), Some(0.0));
    }

    #[test]
    fn nothing_kept_or_nothing_calibrated_gives_no_offset() {
        let mut b = Backlog::default();
        assert_eq!(b.offset_rad(&|raw| Some(*raw)), None);
        b.push(0.0, &Vector3::new(1.0, 0.0, 0.0), Matrix3::identity);
        assert_eq!(b.offset_rad(&|_| None), None);
        b.push(1.0, &Vector3::new(f64::NAN, 0.0, 0.0), Matrix3::identity);
        assert_eq!(b.entries.len(), 1);
    }
}
