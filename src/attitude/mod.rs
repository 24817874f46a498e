//! Attitude and heading from calibrated vectors.
//!
//! Conventions (fixed for the whole crate): body x forward, y left, z up;
//! heading is the clockwise angle of the body x axis from north, [0, 360);
//! pitch is positive nose up; roll is positive right side down.

pub mod tilt;

pub use tilt::{heading_deg, roll_pitch_deg, Attitude};
