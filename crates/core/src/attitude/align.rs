//! Moving a filter's heading onto a newly trusted calibration's.
//!
//! One sample's difference between the field's heading and the filter's
//! would do where the field is clean, but a real sensor's field under fast
//! rotation is off by several degrees for seconds at a time: a jump onto
//! one sample, or a running mean that starts from it, serves that error
//! and the filter's smoothing then takes tens of seconds to undo it. The
//! filter is instead turned, sample by sample, by `dt / ALIGN_S` of the
//! difference it had when the alignment began: after [`ALIGN_S`] it has
//! been turned by the mean difference over the window, no sample having
//! weighed more than its share. A clean field (a difference that agrees
//! with itself, well outside its noise) is followed sooner: after
//! [`EARLY_S`] the filter is turned at once to the mean so far, shrunk by
//! its uncertainty.

/// Length of the alignment, s.
pub const ALIGN_S: f64 = 5.0;
/// Time after which a mean difference well outside its own noise is taken
/// at once, s.
pub const EARLY_S: f64 = 2.0;
/// Time over which a real field's heading error against the filter's
/// stays correlated (the filter's measure of that disagreement averages
/// over as long), s.
pub const CORRELATION_S: f64 = 1.0;

/// An alignment under way.
#[derive(Clone, Debug, Default)]
pub struct Align {
    t_s: f64,
    /// Turned so far, degrees clockwise.
    turned_deg: f64,
    /// Integrals over the window of the difference before anything was
    /// turned, and of its square.
    sum: f64,
    sum_sq: f64,
}

impl Align {
    /// One sample: `diff_deg` is the field's heading less the filter's now
    /// (in (-180, 180]), `dt` the time since the last. Returns how far to
    /// turn the filter's heading clockwise, degrees, and whether the
    /// alignment is over.
    pub fn step(&mut self, diff_deg: f64, dt: f64) -> (f64, bool) {
        // the window's last sample counts for what is left of it
        let left = ALIGN_S - self.t_s;
        let dt = dt.min(left);
        self.t_s += dt;
        let turn = if diff_deg.is_finite() && dt.is_finite() && dt > 0.0 {
            // the difference before anything was turned
            let d = diff_deg + self.turned_deg;
            self.sum += d * dt;
            self.sum_sq += d * d * dt;
            // the ramp: the mean so far × t / ALIGN_S
            let ramp = self.sum / ALIGN_S;
            let target = match self.determined() {
                Some(m) if m.abs() > ramp.abs() => m,
                _ => ramp,
            };
            target - self.turned_deg
        } else {
            0.0
        };
        self.turned_deg += turn;
        (turn, dt >= left)
    }

    /// After [`EARLY_S`], the mean difference so far shrunk by its own
    /// uncertainty: `m (1 − s² / m²)`, `s²` the difference's variance over
    /// the window divided by the independent stretches in it (one per
    /// [`CORRELATION_S`]). About `m` where the field agrees with itself,
    /// nothing where the mean is within its noise.
    fn determined(&self) -> Option<f64> {
        if self.t_s < EARLY_S {
            return None;
        }
        let m = self.sum / self.t_s;
        let var = (self.sum_sq / self.t_s - m * m).max(0.0) / (1.0 + self.t_s / CORRELATION_S);
        Some(m * (1.0 - var / (m * m)).clamp(0.0, 1.0)).filter(|x| x.is_finite())
    }

    /// What is still to be turned, degrees clockwise, were the difference
    /// over the rest of the window the mean seen so far (0 before any).
    pub fn left_deg(&self) -> f64 {
        if self.t_s > 0.0 {
            self.sum / self.t_s - self.turned_deg
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_constant_difference_is_taken_out_over_the_window() {
        let mut a = Align::default();
        let (mut heading, field, dt) = (0.0, 11.0, 0.01);
        let mut steps = 0;
        loop {
            let (turn, done) = a.step(field - heading, dt);
            heading += turn;
            steps += 1;
            // never past the field
            assert!(heading <= field + 1e-9 && turn >= -1e-9);
            if done {
                break;
            }
        }
        assert!((steps as f64 * dt - ALIGN_S).abs() < 2.0 * dt);
        assert!(a.left_deg().abs() < 1e-9);
        assert!((heading - field).abs() < 0.05, "{heading}");
    }

    #[test]
    fn what_is_left_is_the_mean_so_far_over_the_rest_of_the_window() {
        let mut a = Align::default();
        assert_eq!(a.left_deg(), 0.0);
        let mut heading = 0.0;
        // one second of a steady 10° difference: 2° turned, 8° left
        for _ in 0..100 {
            let (turn, _) = a.step(10.0 - heading, 0.01);
            heading += turn;
        }
        assert!((heading - 2.0).abs() < 1e-9, "{heading}");
        assert!((a.left_deg() - 8.0).abs() < 1e-9, "{}", a.left_deg());
    }

    #[test]
    fn a_clean_difference_is_taken_at_once_after_the_early_time() {
        let mut a = Align::default();
        let (mut heading, dt) = (0.0, 0.01);
        let mut t = 0.0;
        let mut jitter = 0.1;
        while t < EARLY_S + 0.5 {
            jitter = -jitter;
            let (turn, _) = a.step(9.0 + jitter - heading, dt);
            heading += turn;
            t += dt;
        }
        assert!((heading - 9.0).abs() < 0.05, "{heading}");
        assert!(a.left_deg().abs() < 0.05, "{}", a.left_deg());
    }

    #[test]
    fn a_passing_excursion_moves_the_heading_by_its_share_only() {
        // 10° off for the first second of five, right afterwards
        let mut a = Align::default();
        let (mut heading, dt) = (0.0, 0.01);
        let mut t = 0.0;
        loop {
            let field = if t < 1.0 { 10.0 } else { 0.0 };
            let (turn, done) = a.step(field - heading, dt);
            heading += turn;
            t += dt;
            if done {
                break;
            }
        }
        // the window's mean is 2°; a jump onto the first sample would be 10°
        assert!((heading - 2.0).abs() < 0.1, "{heading}");
    }
}
