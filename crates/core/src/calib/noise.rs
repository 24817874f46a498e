//! Online estimate of the magnetometer noise, per axis, in counts.
//!
//! Second differences `h[k] - 2h[k-1] + h[k-2]` cancel any motion that is
//! locally linear and leave `6σ²` of white noise; they are used only while
//! the field barely moves, so turning does not pass for noise. "Barely
//! moves" is judged on earlier samples (`h[k-3] - h[k-5]` under
//! `slow_counts`) whose noise is independent of the difference being used:
//! judging on the same samples would keep the quiet ones and bias the
//! estimate low. A spike far outside the current estimate is skipped. The estimate is a running mean that turns into an
//! exponential average after `WINDOW` samples.

use nalgebra::Vector3;

const WINDOW: f64 = 300.0;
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
    /// between samples that still counts as "not moving".
    pub fn update(&mut self, h: &Vector3<f64>, slow_counts: f64) {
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
        let w = 1.0 / (self.n as f64).min(WINDOW);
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
                e.update(&v(k), 1.0);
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
            e.update(&(base + moving + n), 100.0);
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
}
