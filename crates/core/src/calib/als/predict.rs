//! Out-of-sample check of each stage: every new sample is calibrated with
//! each stage's latest fit *before* it is learned from, and the squared
//! radial error `(|B| / F - 1)²` is averaged per stage. A stage fitted to
//! too little data (a shape that only follows the noise, or a band of data
//! extrapolated) predicts new directions badly and loses to a simpler one;
//! a real anisotropy makes the sphere predict badly and the richer stage
//! win. This is what chooses among the stages the data allow.

use super::params::Stage;
use crate::calib::Calibration;
use nalgebra::Vector3;

/// Samples over which the prediction error is averaged (then exponential).
const WINDOW: f64 = 30.0;
/// Predictions a stage needs before it can be chosen.
pub const MIN_PREDICTIONS: u32 = 20;
/// A stage replaces the current one only if it predicts this much better.
const HYSTERESIS: f64 = 0.8;

/// How well one stage's calibration predicts samples it was not fitted to: the running mean squared misfit of their magnitudes.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Predictor {
    cal: Option<Calibration>,
    sq: f64,
    n: u32,
}

/// One predictor per stage, in `Stage::ALL` order.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Predictors(pub [Predictor; 3]);

fn index(s: Stage) -> usize {
    Stage::ALL.iter().position(|&x| x == s).unwrap_or(0)
}

impl Predictors {
    /// Scores a new raw sample (counts) against each stage's latest fit.
    pub fn observe(&mut self, raw: &Vector3<f64>, field: f64) {
        for p in &mut self.0 {
            if let Some(c) = &p.cal {
                let r = c.apply(raw).norm() / field - 1.0;
                if r.is_finite() {
                    p.n = p.n.saturating_add(1);
                    let w = 1.0 / f64::from(p.n).min(WINDOW);
                    p.sq += w * (r * r - p.sq);
                }
            }
        }
    }

    /// The fit each stage will be scored with from now on.
    pub fn set(&mut self, stage: Stage, cal: Option<Calibration>) {
        self.0[index(stage)].cal = cal;
    }

    /// RMS relative prediction error of a stage, once it has enough.
    pub fn rms(&self, stage: Stage) -> Option<f64> {
        let p = &self.0[index(stage)];
        (p.n >= MIN_PREDICTIONS).then(|| p.sq.sqrt())
    }

    /// Among the stages up to `allowed`, the one that predicts best, kept
    /// unless another beats it clearly; the sphere until any has a record.
    pub fn choose(&self, allowed: Stage, current: Option<Stage>) -> Stage {
        let candidates: Vec<(Stage, f64)> = Stage::ALL
            .iter()
            .filter(|&&s| s <= allowed)
            .filter_map(|&s| Some((s, self.rms(s)?)))
            .collect();
        let best = candidates
            .iter()
            .copied()
            .min_by(|a, b| a.1.total_cmp(&b.1));
        let current = current.filter(|&c| c <= allowed);
        match (current, best) {
            (Some(c), Some((b, e))) => match self.rms(c) {
                Some(ec) if e < HYSTERESIS * ec => b,
                Some(_) => c,
                None => b,
            },
            (Some(c), None) => c,
            (None, Some((b, _))) => b,
            (None, None) => Stage::Sphere,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    fn cal(k: f64) -> Calibration {
        Calibration {
            m: Matrix3::identity() * k,
            h0: Vector3::zeros(),
        }
    }

    #[test]
    fn the_stage_that_predicts_best_wins_within_what_is_allowed() {
        let mut p = Predictors::default();
        p.set(Stage::Sphere, Some(cal(1.02)));
        p.set(Stage::Diagonal, Some(cal(1.0)));
        p.set(Stage::Full, Some(cal(0.9)));
        for _ in 0..50 {
            p.observe(&Vector3::new(1.0, 0.0, 0.0), 1.0);
        }
        assert_eq!(p.choose(Stage::Full, None), Stage::Diagonal);
        assert_eq!(
            p.choose(Stage::Sphere, Some(Stage::Diagonal)),
            Stage::Sphere
        );
        // a small gain does not replace the current stage
        let mut q = Predictors::default();
        q.set(Stage::Sphere, Some(cal(1.010)));
        q.set(Stage::Diagonal, Some(cal(1.009)));
        for _ in 0..50 {
            q.observe(&Vector3::new(1.0, 0.0, 0.0), 1.0);
        }
        assert_eq!(q.choose(Stage::Full, Some(Stage::Sphere)), Stage::Sphere);
        assert_eq!(
            Predictors::default().choose(Stage::Full, None),
            Stage::Sphere
        );
    }
}
