//! headingd's lab: what measures the daemon without being part of it.
//!
//! The simulator ([`sim`]) makes a module's byte stream with the truth beside
//! it; [`accuracy`] and [`eval`] score what the core makes of it. The CLI's
//! `sim`, `demo` and `bench` and the tests use this crate; the daemon's path
//! from serial port to socket never does.

// `!(x > 0.0)` is how this crate refuses NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod accuracy;
pub mod broad;
pub mod eval;
pub mod sim;
pub mod throughput;
