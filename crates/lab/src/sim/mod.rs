//! The simulator: a module's byte stream for a scenario, with the truth.
//!
//! Pure parts ([`scenario`], [`motion`], [`generate`], [`stream`]) make the
//! bytes; [`link`] is the only I/O: a pseudo-terminal pair and a paced writer.

pub mod car;
pub mod emit;
pub mod generate;
pub mod link;
pub mod motion;
pub mod mounted;
pub use headingd_core::rng;
pub mod scenario;
pub mod stream;

pub use generate::{generate, SimSample};
pub use scenario::Scenario;
