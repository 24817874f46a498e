//! The calibrator's full state as saved across restarts: parameters,
//! moments or covariance, stage, noise estimate, the raw-space memory, and
//! metadata. Versioned; a file of another format is refused, not guessed at.

use super::als::params::Stage;
use super::als::StagedAls;
use super::disturbance::Detector;
use super::noise::NoiseEstimator;
use super::rls::{Mat9, PaperRls, RlsSettings};
use super::{CalCounters, Calibration, EstimatorKind};
use crate::calib::ellipsoid::Xi;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// Bumped whenever the meaning of a field changes.
pub const FORMAT: u32 = 1;

/// Everything the calibrator learned, as saved in the state file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalState {
    /// The file format's version ([`FORMAT`]).
    pub format: u32,
    /// The estimator that learned it.
    pub estimator: EstimatorKind,
    /// The device it was learned on.
    pub device: String,
    /// Sample time of the last update, ISO 8601.
    pub saved: String,
    /// The counts divided out before fitting.
    pub scale_counts: f64,
    /// The local field strength in output units.
    pub field_strength: f64,
    /// What happened to the samples.
    pub counters: CalCounters,
    /// The calibration in use, if any.
    pub calibration: Option<SavedCalibration>,
    /// The model stage in use (`als`).
    pub stage: Option<Stage>,
    /// The predicted heading error from the calibration, 1σ, degrees.
    pub sigma_deg: Option<f64>,
    /// The part of `sigma_deg` more data would shrink (the fit's own
    /// spread), 1σ, degrees; absent in older files (then `sigma_deg`).
    #[serde(default)]
    pub sigma_fit_deg: Option<f64>,
    /// RMS relative misfit of the fit in use (absent in older files).
    #[serde(default)]
    pub misfit: Option<f64>,
    /// Whether the calibration was trusted ("N") when saved.
    pub trusted: bool,
    /// The estimator's own state.
    pub engine: EngineState,
    /// Remembered raw points `[x, y, z, count]`, normalised.
    pub cells: Vec<[f64; 4]>,
    /// The noise estimate.
    pub noise: NoiseEstimator,
    /// The disturbance test's state.
    pub detector: Detector,
    /// The attitude filter's gyro bias, °/s (absent in files from before it).
    #[serde(default)]
    pub gyro_bias_dps: Option<[f64; 3]>,
    /// The sensor-to-body mounting the calibration was learned under (rows);
    /// a calibration learned in one frame is wrong in another.
    #[serde(default)]
    pub mounting: Option<[[f64; 3]; 3]>,
}

/// A calibration as saved: plain arrays.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SavedCalibration {
    /// Rows, output units per count.
    pub m: [[f64; 3]; 3],
    /// Counts.
    pub h0: [f64; 3],
}

impl SavedCalibration {
    /// The saved form of `c`.
    pub fn of(c: &Calibration) -> SavedCalibration {
        SavedCalibration {
            m: [0, 1, 2].map(|r| [0, 1, 2].map(|k| c.m[(r, k)])),
            h0: [c.h0.x, c.h0.y, c.h0.z],
        }
    }

    /// The calibration this holds.
    pub fn to_calibration(&self) -> Calibration {
        Calibration {
            m: Matrix3::from_fn(|r, k| self.m[r][k]),
            h0: Vector3::from(self.h0),
        }
    }
}

/// One per saved state: the size difference between variants costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EngineState {
    /// The paper's recursion.
    Rls {
        /// Its settings.
        settings: RlsSettings,
        /// The quadric's nine parameters.
        xi: Vec<f64>,
        /// Row-major 9×9.
        p: Vec<f64>,
        /// Samples learned.
        samples: u64,
    },
    /// The staged least squares (its sums and fits).
    Als(StagedAls),
    /// `fixed`: nothing learned.
    Fixed,
}

impl EngineState {
    /// The saved form of the recursion `r`.
    pub fn of_rls(r: &PaperRls) -> EngineState {
        EngineState::Rls {
            settings: r.settings,
            xi: r.xi.iter().copied().collect(),
            p: (0..81).map(|i| r.p[(i / 9, i % 9)]).collect(),
            samples: r.samples,
        }
    }

    /// The recursion back, if the arrays have the right sizes.
    pub fn to_rls(settings: &RlsSettings, xi: &[f64], p: &[f64], samples: u64) -> Option<PaperRls> {
        if xi.len() != 9 || p.len() != 81 {
            return None;
        }
        let mut r = PaperRls::new(*settings);
        r.xi = Xi::from_column_slice(xi);
        r.p = Mat9::from_fn(|i, j| p[i * 9 + j]);
        r.samples = samples;
        Some(r)
    }
}
