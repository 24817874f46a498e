//! Euler angles of a body attitude in our conventions.

use nalgebra::Matrix3;

/// Heading (clockwise from north, [0, 360)), pitch (nose up) and roll
/// (right side down), degrees, of the rotation taking body axes (x forward,
/// y left, z up) to east-north-up.
pub fn heading_pitch_roll_deg(body_to_enu: &Matrix3<f64>) -> (f64, f64, f64) {
    let r = body_to_enu;
    let h = r[(0, 0)].atan2(r[(1, 0)]).to_degrees().rem_euclid(360.0);
    let heading = if h >= 360.0 { 0.0 } else { h };
    let pitch = r[(2, 0)].atan2(r[(2, 1)].hypot(r[(2, 2)])).to_degrees();
    let roll = r[(2, 1)].atan2(r[(2, 2)]).to_degrees();
    (heading, pitch, roll)
}
