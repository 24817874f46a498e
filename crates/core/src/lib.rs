//! headingd's pure core: serial bytes in, records out, with no I/O and no
//! clock.
//!
//! # Conventions
//! Body frame: x forward, y left, z up (after the configured mounting).
//! Heading: the clockwise angle of the body x axis from north, in [0, 360);
//! `heading` is true, `mheading` magnetic. Pitch: positive nose up. Roll:
//! positive right side down. Accelerometer: specific force, +1 g on an axis
//! pointing up at rest. Angles on the wire are degrees; acceleration m/s²;
//! angular rate °/s; the calibrated field is in the unit of the configured
//! local field strength.
//!
//! # Data flow
//! ```text
//! bytes ─► protocol (frames → samples) ─► mounting ─► calib (field)
//!       ─► attitude (tilt, heading) ─► report (JSON) / nmea (sentences)
//! ```
//! [`pipeline::Pipeline`] drives the stages. The caller passes the host time
//! at which the bytes were read; it is used only when the module sends no
//! time of its own. The crate depends on no I/O crate, and its `clippy.toml`
//! refuses the clock and the file system by name.

// `!(x > 0.0)` is how this crate refuses NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
#![deny(missing_docs)]

pub mod attitude;
pub mod calib;
pub mod geomag;
pub mod geometry;
pub mod level;
pub mod module_clock;
pub mod mounting;
pub mod nmea;
pub mod pipeline;
pub mod plausible;
pub mod protocol;
pub mod report;
pub mod restored;
pub mod rng;
pub mod sample;
pub mod settle;
pub mod time;
pub mod timebase;
