//! Online magnetometer calibration: raw counts in, calibrated field out.
//!
//! The [`Calibrator`] owns the estimator, the normalisation of raw counts,
//! the last good [`Calibration`] and the figures that decide whether a heading
//! from it deserves `mag_st = "N"`. It is pure: time comes with each sample.
//!
//! The rule for "N" with the paper's estimator (documented in the README):
//! a valid calibration exists, the field directions seen cover at least
//! `min_coverage` of the sphere, the RMS misfit of recent samples to the
//! fitted sphere is under `max_residual_pct`, and over the last
//! `stability_window_s` of sample time the calibration turned no direction by
//! more than `max_change_deg`.

pub mod batch;
pub mod coverage;
pub mod ellipsoid;
pub mod model;
pub mod rls;

use crate::time::Timestamp;
use coverage::Coverage;
pub use model::Calibration;
use nalgebra::Vector3;
use rls::{PaperRls, RlsSettings};
use std::collections::VecDeque;

/// What the calibrator is configured with.
#[derive(Clone, Debug, PartialEq)]
pub struct CalibratorConfig {
    /// Local field strength in output units (1 = normalised).
    pub field_strength: f64,
    /// Counts divided out before fitting; `None` = the first sample's magnitude.
    pub scale_counts: Option<f64>,
    pub rls: RlsSettings,
    /// Fraction of direction bins that must have been seen for "N".
    pub min_coverage: f64,
    /// Largest RMS misfit, % of the field, for "N".
    pub max_residual_pct: f64,
    /// Largest turn of any direction over the stability window, degrees.
    pub max_change_deg: f64,
    /// Stability window, seconds of sample time.
    pub stability_window_s: f64,
}

impl Default for CalibratorConfig {
    fn default() -> CalibratorConfig {
        CalibratorConfig {
            field_strength: 1.0,
            scale_counts: None,
            rls: RlsSettings::default(),
            min_coverage: 0.5,
            max_residual_pct: 2.0,
            max_change_deg: 0.25,
            stability_window_s: 10.0,
        }
    }
}

/// The calibration state as clients see it (`mag_st`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum MagStatus {
    /// "C": calibrating; a heading, if present, is not yet trusted.
    Calibrating,
    /// "N": calibrated by the documented rule.
    Normal,
}

impl MagStatus {
    pub fn letter(self) -> &'static str {
        match self {
            MagStatus::Calibrating => "C",
            MagStatus::Normal => "N",
        }
    }
}

/// Counters of what happened to samples.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct CalCounters {
    /// Samples the estimator learned from.
    pub learned: u64,
    /// Samples refused: not finite, or all zero.
    pub rejected_invalid: u64,
    /// Estimator results refused as a calibration (kept the last good one).
    pub unusable_fits: u64,
}

/// The figures behind the state, for the CAL record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quality {
    pub coverage: f64,
    pub residual_pct: Option<f64>,
    pub change_deg: Option<f64>,
}

#[derive(Clone, Debug)]
pub struct Calibrator {
    cfg: CalibratorConfig,
    scale: Option<f64>,
    rls: PaperRls,
    current: Option<Calibration>,
    coverage: Coverage,
    /// Coverage judged with the current calibration at the last tick.
    coverage_fraction: f64,
    /// Exponentially weighted mean of (|B|/field - 1)².
    misfit_sq: Option<f64>,
    /// One calibration per second of sample time, oldest first.
    history: VecDeque<(Timestamp, Calibration)>,
    change_deg: Option<f64>,
    status: MagStatus,
    counters: CalCounters,
}

/// No calibration is published before the samples have reached this many
/// distinct cells of raw space: nine unknowns need nine different points.
/// Until then the estimate is the prior, and no heading is sent.
pub const MIN_POINTS: usize = 9;

/// Weight of the newest sample in the misfit average (about 100 samples).
const MISFIT_WEIGHT: f64 = 0.01;

impl Calibrator {
    pub fn new(cfg: CalibratorConfig) -> Calibrator {
        Calibrator {
            scale: cfg.scale_counts,
            rls: PaperRls::new(cfg.rls),
            cfg,
            current: None,
            coverage: Coverage::default(),
            coverage_fraction: 0.0,
            misfit_sq: None,
            history: VecDeque::new(),
            change_deg: None,
            status: MagStatus::Calibrating,
            counters: CalCounters::default(),
        }
    }

    pub fn estimator_name(&self) -> &'static str {
        "rls"
    }

    /// Learns from one raw reading taken at `time`, then returns it
    /// calibrated with the newest good calibration (`None` before one exists).
    pub fn update(&mut self, raw: &Vector3<f64>, time: Timestamp) -> Option<Vector3<f64>> {
        if !raw.iter().all(|v| v.is_finite()) || raw.norm() == 0.0 {
            self.counters.rejected_invalid += 1;
            return self
                .current
                .map(|c| c.apply(raw))
                .filter(|v| v.iter().all(|x| x.is_finite()));
        }
        let scale = *self.scale.get_or_insert(raw.norm());
        let h = raw / scale;
        self.rls.update(&h);
        self.coverage.add(&h);
        self.counters.learned += 1;
        if self.coverage.points() >= MIN_POINTS {
            match self
                .rls
                .quadric()
                .to_calibration(scale, self.cfg.field_strength)
            {
                Ok(c) => self.current = Some(c),
                Err(_) => self.counters.unusable_fits += 1,
            }
        }
        let body = self.current.map(|c| c.apply(raw));
        if let Some(b) = body {
            let r = b.norm() / self.cfg.field_strength - 1.0;
            let m = self.misfit_sq.get_or_insert(r * r);
            *m += MISFIT_WEIGHT * (r * r - *m);
        }
        self.tick(time);
        self.status = self.judge();
        body
    }

    /// Once per second of sample time: remember the calibration and measure
    /// how far it moved over the stability window.
    fn tick(&mut self, time: Timestamp) {
        let Some(cur) = self.current else { return };
        if let Some(&(last, _)) = self.history.back() {
            if time < last {
                // time went backwards (a new stream): start the window again
                self.history.clear();
            } else if time.secs_since(last) < 1.0 {
                return;
            }
        }
        self.history.push_back((time, cur));
        let scale = self.scale.unwrap_or(1.0);
        self.coverage_fraction = self.coverage.fraction(|h| cur.apply(&(h * scale)));
        let window = self.cfg.stability_window_s;
        while self.history.len() > 2 && time.secs_since(self.history[1].0) >= window {
            self.history.pop_front();
        }
        let (oldest_t, oldest) = self.history[0];
        self.change_deg = if time.secs_since(oldest_t) >= window {
            let probes: Vec<Vector3<f64>> = coverage::centres()
                .iter()
                .filter_map(|u| cur.unapply(&(u * self.cfg.field_strength)))
                .collect();
            Some(cur.max_direction_change_deg(&oldest, &probes))
        } else {
            None
        };
    }

    fn judge(&self) -> MagStatus {
        let q = self.quality();
        let ok = self.current.is_some()
            && q.coverage >= self.cfg.min_coverage
            && q.residual_pct
                .is_some_and(|r| r <= self.cfg.max_residual_pct)
            && q.change_deg.is_some_and(|c| c <= self.cfg.max_change_deg);
        if ok {
            MagStatus::Normal
        } else {
            MagStatus::Calibrating
        }
    }

    pub fn current(&self) -> Option<&Calibration> {
        self.current.as_ref()
    }

    pub fn status(&self) -> MagStatus {
        self.status
    }

    pub fn counters(&self) -> CalCounters {
        self.counters
    }

    pub fn scale_counts(&self) -> Option<f64> {
        self.scale
    }

    pub fn quality(&self) -> Quality {
        Quality {
            coverage: self.coverage_fraction,
            residual_pct: self.misfit_sq.map(|m| 100.0 * m.sqrt()),
            change_deg: self.change_deg,
        }
    }

    /// The recursion itself, for tests and benchmarks.
    pub fn rls(&self) -> &PaperRls {
        &self.rls
    }
}

#[cfg(test)]
mod tests {
    use super::batch::BatchLs;
    use super::*;
    use nalgebra::Matrix3;

    /// Deterministic points spread over a sphere (golden-angle spiral).
    fn spiral(n: usize) -> impl Iterator<Item = Vector3<f64>> {
        (0..n).map(move |i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = i as f64 * 2.399_963_229_728_653;
            Vector3::new(r * phi.cos(), r * phi.sin(), z)
        })
    }

    fn distorted(
        m_inv: &Matrix3<f64>,
        h0: &Vector3<f64>,
        field: f64,
        n: usize,
    ) -> Vec<Vector3<f64>> {
        spiral(n).map(|u| m_inv * (u * field) + h0).collect()
    }

    #[test]
    fn recursion_matches_batch_least_squares() {
        let m_inv = Matrix3::new(0.9, 0.04, 0.0, 0.04, 1.1, -0.03, 0.0, -0.03, 0.8);
        let h0 = Vector3::new(120.0, -80.0, 40.0);
        // a little deterministic "noise" so the fit is not exact
        let data: Vec<_> = distorted(&m_inv, &h0, 500.0, 400)
            .into_iter()
            .enumerate()
            .map(|(i, v)| {
                v + Vector3::new(
                    (i as f64 * 1.3).sin(),
                    (i as f64 * 0.7).cos(),
                    (i as f64 * 2.9).sin(),
                )
            })
            .collect();
        let scale = 500.0;
        let settings = RlsSettings::default();
        let mut r = PaperRls::new(settings);
        let mut b = BatchLs::default();
        for v in &data {
            r.update(&(v / scale));
            b.add(&(v / scale));
        }
        let exact = b
            .solve_with_prior(
                &rls::unit_sphere(),
                settings.noise,
                settings.initial_covariance,
            )
            .unwrap();
        let plain = b.solve().unwrap();
        let rel = (r.xi - exact).norm() / exact.norm();
        assert!(rel < 1e-7, "recursion vs batch-with-prior: {rel:e}");
        let rel = (r.xi - plain).norm() / plain.norm();
        assert!(rel < 1e-3, "recursion vs plain batch: {rel:e}");
    }

    #[test]
    fn noise_free_data_give_back_the_true_model() {
        let m = Matrix3::new(1.25, 0.02, 0.0, 0.02, 1.2, 0.01, 0.0, 0.01, 1.3);
        let m_inv = m.try_inverse().unwrap();
        let h0 = Vector3::new(1000.0, 1000.0, 1000.0);
        let mut c = Calibrator::new(CalibratorConfig {
            field_strength: 557.3,
            ..CalibratorConfig::default()
        });
        for (i, v) in distorted(&m_inv, &h0, 557.3, 2000).iter().enumerate() {
            c.update(v, Timestamp(i as i64 * 100_000));
        }
        let cal = c.current().unwrap();
        // exact but for the weak prior toward the unit sphere (R/p0 = 1e-4)
        assert!((cal.h0 - h0).norm() / h0.norm() < 1e-4, "{}", cal.h0);
        assert!((cal.m - m).norm() / m.norm() < 2e-4, "{}", cal.m);
        let q = c.quality();
        assert_eq!(q.coverage, 1.0);
        assert!(q.residual_pct.unwrap() < 0.05, "{:?}", q.residual_pct);
        assert_eq!(c.status(), MagStatus::Normal);
    }

    #[test]
    fn bad_readings_are_refused_and_counted() {
        let mut c = Calibrator::new(CalibratorConfig::default());
        assert_eq!(
            c.update(&Vector3::new(f64::NAN, 1.0, 1.0), Timestamp(0)),
            None
        );
        assert_eq!(c.update(&Vector3::zeros(), Timestamp(0)), None);
        assert_eq!(c.counters().rejected_invalid, 2);
        assert_eq!(c.counters().learned, 0);
        assert_eq!(c.scale_counts(), None);
    }

    #[test]
    fn a_circle_alone_never_counts_as_calibrated() {
        let mut c = Calibrator::new(CalibratorConfig::default());
        for i in 0..3000 {
            let a = (i as f64 * 3.0).to_radians();
            let v = Vector3::new(300.0 * a.cos() + 50.0, 300.0 * a.sin(), -400.0);
            c.update(&v, Timestamp(i * 100_000));
            assert_eq!(c.status(), MagStatus::Calibrating);
        }
    }
}
