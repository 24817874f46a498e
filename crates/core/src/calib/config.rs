//! What the calibrator is configured with: the estimator and the
//! settings, margins and rules it learns and judges by.

use super::als::AlsSettings;
use super::disturbance::DisturbanceConfig;
use super::model::Calibration;
use super::rls::RlsSettings;

/// Which estimator learns the calibration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EstimatorKind {
    /// The paper's recursive least squares.
    Rls,
    /// Staged adjusted least squares (the default).
    Als,
    /// A calibration from elsewhere (the factory, MotionCal, Magneto), used
    /// as it is: nothing is learned.
    Fixed,
}

impl EstimatorKind {
    /// The name in the configuration and the state file.
    pub fn name(self) -> &'static str {
        match self {
            EstimatorKind::Rls => "rls",
            EstimatorKind::Als => "als",
            EstimatorKind::Fixed => "fixed",
        }
    }
}

/// What the calibrator is configured with.
#[derive(Clone, Debug, PartialEq)]
pub struct CalibratorConfig {
    /// Local field strength in output units (1 = normalised).
    pub field_strength: f64,
    /// The field's dip where the vehicle is (World Magnetic Model), if known:
    /// the disturbance test uses it from the start instead of learning it.
    pub expected_dip_deg: Option<f64>,
    /// Counts divided out before fitting; `None` = the magnitude of the
    /// first reading the next one agrees with.
    pub scale_counts: Option<f64>,
    /// Which estimator learns the calibration.
    pub estimator: EstimatorKind,
    /// The paper's recursion's settings.
    pub rls: RlsSettings,
    /// The staged least squares' settings.
    pub als: AlsSettings,
    /// Magnetometer noise σ per axis, counts; `None` = estimated online.
    pub noise_counts: Option<f64>,
    /// `als`: "N" when the predicted heading error, as a 95 % bound (2σ), is
    /// under this, degrees.
    pub n_bound_deg: f64,
    /// A calibration given by the user (counts in, output units out): what
    /// `fixed` serves, and the prior `als` serves until the data determine
    /// a fit of their own.
    pub prior: Option<Calibration>,
    /// `als`: once calibrated, samples whose field is off by more than this
    /// (% of the field) are not learned from.
    pub gate_pct: f64,
    /// When the field counts as disturbed.
    pub disturbance: DisturbanceConfig,
    /// `rls`: fraction of direction bins that must have been seen for "N".
    pub min_coverage: f64,
    /// `rls`: largest RMS misfit, % of the field, for "N".
    pub max_residual_pct: f64,
    /// `rls`: largest turn of any direction over the stability window, degrees.
    pub max_change_deg: f64,
    /// Stability window, seconds of sample time.
    pub stability_window_s: f64,
    /// `als`: seconds of sample time a re-learnt calibration stays
    /// provisional: the one it replaced is kept (and comes back if the
    /// field fits it again), and `mag_st` says the field is disturbed.
    /// 0 accepts a re-learnt calibration at once.
    pub relearn_keep_s: f64,
    /// `als`: how many times the spread of the calibrated field's
    /// magnitude may exceed what the trusted calibration showed before it
    /// no longer explains the field (not "N"; lasting
    /// [`LASTING_S`](super::stale::LASTING_S), learnt again:
    /// [`stale`](super::stale)). 0 turns the test off.
    pub stale_factor: f64,
    /// `als`: serve the fits the data determine, learned and re-learnt.
    /// `false` keeps the uncorrected stand-in throughout, the calibrator
    /// judging and flagging as before: what no correction at all would
    /// give, for comparison (not a configuration key).
    pub serve_fits: bool,
}

impl Default for CalibratorConfig {
    fn default() -> CalibratorConfig {
        CalibratorConfig {
            field_strength: 1.0,
            expected_dip_deg: None,
            scale_counts: None,
            estimator: EstimatorKind::Als,
            rls: RlsSettings::default(),
            als: AlsSettings::default(),
            noise_counts: None,
            n_bound_deg: 3.0,
            prior: None,
            gate_pct: 15.0,
            disturbance: DisturbanceConfig::default(),
            min_coverage: 0.5,
            max_residual_pct: 2.0,
            max_change_deg: 0.25,
            stability_window_s: 10.0,
            relearn_keep_s: 300.0,
            stale_factor: super::stale::FACTOR,
            serve_fits: true,
        }
    }
}
