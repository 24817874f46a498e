//! BROAD (Laidig et al. 2021), real IMU recordings with optical ground
//! truth: the trials ([`data`]), the dataset's own error metrics
//! ([`metrics`]), what a trial's rows say of its magnetometer
//! ([`kinematics`]), headingd's pure pipeline and VQF over a trial ([`run`]),
//! the benchmark's table and chart ([`table`]), and what the calibration
//! state said against the truth ([`status`]).

pub mod data;
pub mod kinematics;
pub mod metrics;
pub mod run;
pub mod status;
pub mod table;

pub use data::{load_dir, load_trial, short_name, Trial};
pub use metrics::{evaluate, TrialMetrics};
pub use run::{run_headingd, run_vqf, Start};
