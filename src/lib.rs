//! headingd: a serial compass daemon with the magnetometer calibration built in.
//!
//! # Conventions
//! Body frame: x forward, y left, z up (ROS REP-103). Heading: the clockwise
//! angle of the body x axis from north, in [0, 360); `heading` is true,
//! `mheading` magnetic. Pitch: positive nose up. Roll: positive right side
//! down. Accelerometer: specific force, +1 g on an axis pointing up at rest.
//! Angles on the wire are degrees; acceleration m/s²; angular rate °/s; the
//! calibrated field is in the unit of the configured local field strength.
//!
//! # Data flow
//! ```text
//! serial bytes → protocol (frames) → assembler (samples) → calib (field)
//!              → attitude (tilt, heading) → report (JSON) → daemon (socket fan-out)
//! ```
//! Everything between the serial read and the socket write ([`pipeline`]) is
//! pure: no I/O, no clock. Time is taken once where bytes enter, or from the
//! module's own time packets, and travels with the sample.

// `!(x > 0.0)` is how this crate refuses NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod accuracy;
pub mod assembler;
pub mod attitude;
pub mod baud;
pub mod calib;
pub mod capture;
pub mod client;
pub mod config;
pub mod daemon;
pub mod eval;
pub mod geomag;
pub mod mounting;
pub mod nmea;
pub mod pipeline;
pub mod plausible;
pub mod protocol;
pub mod report;
pub mod sample;
pub mod scenario_run;
pub mod sim;
pub mod statefile;
pub mod time;
