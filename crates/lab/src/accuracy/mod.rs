//! The accuracy benchmark: simulator scenarios through the pure pipeline,
//! one row per scenario and estimator, over several noise seeds, plus the
//! batch least-squares optimum of the paper's equations where it applies.
//! Runs in-process (no pty: the integration tests cover the I/O path, this
//! measures the estimators) and prints one table; [`svg`] draws the paper
//! scenario's heading error over time.

pub mod attitude;
pub mod relearn;
pub mod run;
pub mod svg;
pub mod table;

pub use run::{run_batch, run_scenario, Outcome};
