//! When the gyro's and the accelerometer's readings apply, learned from how
//! they disagree while the body turns.

use crate::geometry::G_MS2 as G;
use nalgebra::Vector3;

/// When the gyro's reading applies, learned from how the accelerometer
/// disagrees with it. The rate used over a step is `g_k + s (g_k − g_{k−1})`:
/// `s = 0` takes the reading as the mean over the step just ended (a module
/// whose gyro is filtered, VQF's convention), `s = −½` as the rate at the
/// step's end (the mean of both ends), `s > 0` a gyro later still. A wrong
/// `s` leaves the attitude behind (or ahead of) the rotation by
/// `Δs · dt · ω`, which shows as gravity predicted off the measured one
/// along `up × ω`; `s` moves against that correlation.
///
/// The accelerometer's disagreement tells how late one reading is against
/// the other, not which of the two is off. Read at the sample's instant,
/// both give `s = −½` (the gyro's rate at the step's end); filtered alike
/// (a module's anti-alias filter, a block mean), they give `s = −½` too,
/// but there the gyro's mean rate is right and the accelerometer is half a
/// period late. With `accel_late`, a timing below `pivot` (the configured
/// one) is taken as the accelerometer's lag, `(pivot − s)` samples, and the
/// accelerometer is brought forward by it; the gyro stays at `pivot`.
#[derive(Clone, Debug)]
pub(super) struct GyroTiming {
    pub(super) last: Option<Vector3<f64>>,
    pub(super) s: f64,
    pub(super) pivot: f64,
    pub(super) accel_late: bool,
}

/// Adaptation gain of the gyro timing, per second of turning: the same
/// learning time whatever the sample rate (0.01 a sample at 10 Hz).
const TIMING_GAIN_PER_S: f64 = 0.1;

impl GyroTiming {
    /// The rate to integrate over this step, rad/s.
    pub(super) fn rate(&mut self, g: &Vector3<f64>) -> Vector3<f64> {
        let s = if self.accel_late {
            self.s.max(self.pivot)
        } else {
            self.s
        };
        let w = self.last.map_or(*g, |p| g + (g - p) * s);
        self.last = Some(*g);
        w
    }

    /// The accelerometer's reading `f` brought forward by its lag, as the
    /// body turning at `w` (rad/s) over steps of `dt` would have read it at
    /// the step's end: gravity in body axes turns as `ḟ = f × w`.
    pub(super) fn accel_at_step_end(
        &self,
        f: &Vector3<f64>,
        w: &Vector3<f64>,
        dt: f64,
    ) -> Vector3<f64> {
        let lag_s = (self.pivot - self.s) * dt;
        if !self.accel_late || !(lag_s > 0.0) {
            return *f;
        }
        let moved = f + f.cross(w) * lag_s;
        match moved.try_normalize(1e-12) {
            Some(u) => u * f.norm(),
            None => *f,
        }
    }

    /// Learns from gravity predicted (`up_pred`) and measured (`f`, m/s²)
    /// while the body turns at `w` (rad/s) over steps of `dt`.
    pub(super) fn learn(
        &mut self,
        up_pred: &Vector3<f64>,
        f: &Vector3<f64>,
        w: &Vector3<f64>,
        dt: f64,
    ) {
        let Some(u) = f.try_normalize(1e-9) else {
            return;
        };
        if ((f.norm() / G) - 1.0).abs() > 0.03 || w.norm() < 0.1 || !(dt > 0.0) {
            return;
        }
        let axis = u.cross(w);
        let n2 = axis.norm_squared();
        if n2 < 1e-4 {
            return;
        }
        let d = up_pred.normalize() - u;
        let step = d.dot(&axis) / (dt * n2);
        if step.is_finite() {
            self.s = (self.s - TIMING_GAIN_PER_S * dt * step.clamp(-5.0, 5.0)).clamp(-2.0, 1.5);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Vector3};

    fn timing(s: f64, accel_late: bool) -> GyroTiming {
        GyroTiming {
            last: None,
            s,
            pivot: 0.0,
            accel_late,
        }
    }

    #[test]
    fn a_late_accelerometer_is_brought_forward_along_the_rotation() {
        // turning at 1 rad/s about body x; gravity in body axes 50 ms ago
        let w = Vector3::new(1.0, 0.2, 0.0);
        let dt = 0.1;
        let up_at = |t: f64| Rotation3::new(w * t).transpose() * Vector3::z() * G;
        let late = up_at(1.0 - 0.05);
        let now = up_at(1.0);
        let t = timing(-0.5, true);
        let moved = t.accel_at_step_end(&late, &w, dt);
        assert!((moved - now).norm() < 2e-3 * G, "{moved} vs {now}");
        assert!((moved.norm() - late.norm()).abs() < 1e-12);
        // not late (or not taken as the accelerometer's): left as read
        assert_eq!(timing(0.3, true).accel_at_step_end(&late, &w, dt), late);
        assert_eq!(timing(-0.5, false).accel_at_step_end(&late, &w, dt), late);
    }

    #[test]
    fn a_timing_below_the_pivot_moves_the_gyro_only_without_accel_late() {
        let g0 = Vector3::new(1.0, 0.0, 0.0);
        let g1 = Vector3::new(2.0, 0.0, 0.0);
        for (accel_late, expected) in [(false, 1.5), (true, 2.0)] {
            let mut t = timing(-0.5, accel_late);
            t.rate(&g0);
            assert_eq!(t.rate(&g1).x, expected, "{accel_late}");
        }
        // above the pivot the gyro is moved either way
        let mut t = timing(0.5, true);
        t.rate(&g0);
        assert_eq!(t.rate(&g1).x, 2.5);
    }
}
