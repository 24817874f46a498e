//! Online estimate of the magnetometer noise, per axis, in counts.
//!
//! Second differences `h[k] - 2h[k-1] + h[k-2]` cancel any motion that is
//! locally linear and leave `6σ²` of white noise; they are used only while
//! the field barely moves, so turning does not pass for noise. "Barely
//! moves" is judged on earlier samples (`h[k-3] - h[k-5]` under
//! `slow_counts`) whose noise is independent of the difference being used:
//! judging on the same samples would keep the quiet ones and bias the
//! estimate low. A spike far outside the current estimate is skipped. The
//! estimate is a running mean that turns into an exponential average over
//! [`WINDOW_S`] of samples at the module's rate ([`SamplePeriod`]), never
//! fewer than [`WINDOW`]: the sensor's noise is the same whatever the rate,
//! so its memory is a time, not a count.

use crate::time::Timestamp;
use nalgebra::Vector3;

/// The least memory of the estimate, samples (30 s at 10 Hz).
pub const WINDOW: f64 = 300.0;
/// The estimate's memory, seconds of samples at the module's rate.
pub const WINDOW_S: f64 = 30.0;
/// Samples before the estimate is offered.
pub const MIN_SAMPLES: u64 = 30;

/// The magnetometer's noise per axis, from differences of consecutive samples (so slow motion does not count as noise).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NoiseEstimator {
    /// The last samples, newest first.
    prev: Vec<Vector3<f64>>,
    var: [f64; 3],
    n: u64,
}

impl NoiseEstimator {
    /// Takes one raw sample (counts); `slow_counts` is the largest change
    /// between samples that still counts as "not moving", `period` the
    /// module's, which sets the estimate's memory ([`SamplePeriod::window`],
    /// worked out only for a sample that is used).
    pub fn update(&mut self, h: &Vector3<f64>, slow_counts: f64, period: &SamplePeriod) {
        // newest first, six kept: shifted in place once full (a fixed-size
        // move instead of a call to shift the vector's front)
        if self.prev.len() >= 6 {
            self.prev.truncate(6);
            self.prev.copy_within(0..5, 1);
            self.prev[0] = *h;
        } else {
            self.prev.insert(0, *h);
        }
        let [h0, h1, h2, h3, _, h5] = self.prev[..] else {
            return;
        };
        if (h3 - h5).norm() >= slow_counts || (h0 - h2).norm() >= 4.0 * slow_counts {
            return;
        }
        let d2 = h0 - 2.0 * h1 + h2;
        let spike = self.n >= MIN_SAMPLES
            && (0..3).any(|i| d2[i] * d2[i] > 6.0 * 25.0 * self.var[i].max(1.0));
        if spike {
            return;
        }
        self.n += 1;
        let w = 1.0 / (self.n as f64).min(period.window());
        for i in 0..3 {
            self.var[i] += w * (d2[i] * d2[i] / 6.0 - self.var[i]);
        }
    }

    /// Noise variance per axis, counts², once enough still samples were seen.
    pub fn variance(&self) -> Option<[f64; 3]> {
        (self.n >= MIN_SAMPLES).then_some(self.var)
    }

    /// Samples seen.
    pub fn samples(&self) -> u64 {
        self.n
    }
}

/// The module's sample period, measured from the times of consecutive
/// samples (an exponential average; gaps and steps back are left out).
#[derive(Clone, Debug, Default)]
pub struct SamplePeriod {
    last: Option<Timestamp>,
    period_s: Option<f64>,
}

/// Weight of the newest step in the period's average.
const PERIOD_WEIGHT: f64 = 0.01;

impl SamplePeriod {
    /// Notes a sample taken at `time`.
    pub fn observe(&mut self, time: Timestamp) {
        if let Some(last) = self.last.filter(|&l| time > l) {
            let dt = time.secs_since(last);
            if dt <= 1.0 {
                let p = self.period_s.get_or_insert(dt);
                *p += PERIOD_WEIGHT * (dt - *p);
            }
        }
        self.last = Some(time);
    }

    /// [`WINDOW_S`] in whole samples at the measured period, at least
    /// [`WINDOW`].
    pub fn window(&self) -> f64 {
        match self.period_s {
            Some(p) if p > 0.0 => (WINDOW_S / p).round().max(WINDOW),
            _ => WINDOW,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn the_last_six_are_kept_newest_first_whatever_was_restored() {
        let v = |k: usize| Vector3::new(k as f64, -(k as f64), 0.5);
        for start in [0, 3, 6, 9] {
            let mut e = NoiseEstimator {
                prev: (0..start).map(v).collect(),
                ..NoiseEstimator::default()
            };
            let mut expected = e.prev.clone();
            for k in 100..110 {
                e.update(&v(k), 1.0, &SamplePeriod::default());
                expected.insert(0, v(k));
                expected.truncate(6);
                assert_eq!(e.prev, expected, "{start} {k}");
            }
        }
    }

    #[test]
    fn finds_the_noise_of_a_still_sensor_and_ignores_turning() {
        let mut rng = Rng::new(9);
        let mut e = NoiseEstimator::default();
        let base = Vector3::new(1000.0, -2000.0, 3000.0);
        for k in 0..2000 {
            // still for the first half, then turning fast
            let turn = if k < 1000 {
                0.0
            } else {
                (k - 1000) as f64 * 0.3
            };
            let moving = Vector3::new(3000.0 * turn.cos(), 3000.0 * turn.sin(), 0.0);
            let n = Vector3::new(rng.normal(), rng.normal(), rng.normal()) * 10.0;
            e.update(&(base + moving + n), 100.0, &SamplePeriod::default());
        }
        let v = e.variance().unwrap();
        for (i, vi) in v.iter().enumerate() {
            assert!((vi.sqrt() - 10.0).abs() < 0.6, "axis {i}: σ {}", vi.sqrt());
        }
        assert!(
            e.samples() < 1010,
            "turning samples were used: {}",
            e.samples()
        );
    }

    #[test]
    fn the_memory_is_thirty_seconds_of_samples_at_the_measured_rate() {
        let window_at = |rate_hz: f64| {
            let mut p = SamplePeriod::default();
            for k in 0..1000 {
                p.observe(Timestamp::from_secs_f64(k as f64 / rate_hz));
            }
            p.window()
        };
        assert_eq!(window_at(10.0), 300.0, "10 Hz keeps its 300 samples");
        assert_eq!(window_at(1.0), WINDOW, "never under 300 samples");
        assert_eq!(window_at(285.714), 8571.0);
        assert_eq!(SamplePeriod::default().window(), WINDOW, "before a period");
        // a gap and a step back are not periods
        let mut p = SamplePeriod::default();
        for t in [0.0, 0.005, 0.010, 5.0, 5.005, 1.0, 1.005] {
            p.observe(Timestamp::from_secs_f64(t));
        }
        assert_eq!(p.window(), 6000.0);
    }

    #[test]
    fn two_seconds_of_a_noisier_field_barely_move_the_estimate_at_200_hz() {
        // a hand-held or vibrating module passes for "still" between
        // samples at a high rate: with a memory of 300 samples the estimate
        // followed two seconds of it; with thirty seconds' it does not
        let run = |rate_hz: f64| {
            let mut period = SamplePeriod::default();
            for k in 0..2 {
                period.observe(Timestamp::from_secs_f64(k as f64 / rate_hz));
            }
            let mut rng = Rng::new(3);
            let mut e = NoiseEstimator::default();
            let base = Vector3::new(1000.0, -2000.0, 3000.0);
            for k in 0..8000 {
                let sigma = if k >= 7600 { 20.0 } else { 10.0 };
                let n = Vector3::new(rng.normal(), rng.normal(), rng.normal()) * sigma;
                e.update(&(base + n), 1000.0, &period);
            }
            e.variance().unwrap()[0].sqrt()
        };
        let (short, long) = (run(10.0), run(200.0));
        assert!(short > 15.0, "10 Hz, 300 samples: σ {short:.2}");
        assert!(long < 11.5, "200 Hz, 6000 samples: σ {long:.2}");
    }
}
