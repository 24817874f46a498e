//! The geometry every stage shares, at the ground floor: angle differences,
//! heading from vectors, Euler angles of a rotation, and constants. Body
//! frame x forward, y left, z up; earth frame east-north-up.

use nalgebra::{Matrix3, Vector3};

/// Standard gravity, m/s² (what 1 g means on the wire).
pub const G_MS2: f64 = 9.806_65;

/// `a - b` wrapped into [-180, 180), degrees.
pub fn angle_diff_deg(a: f64, b: f64) -> f64 {
    wrap_360(a - b + 540.0) - 180.0
}

/// `x.rem_euclid(360.0)`, bit for bit, without the division where `x` is
/// in (-360, 1080): there subtracting 360 or 720 is exact (Sterbenz), as
/// the remainder is, and below 0 it adds 360 as `rem_euclid` does.
pub fn wrap_360(x: f64) -> f64 {
    if (0.0..360.0).contains(&x) {
        x
    } else if (360.0..720.0).contains(&x) {
        x - 360.0
    } else if (720.0..1080.0).contains(&x) {
        x - 720.0
    } else if x > -360.0 && x < 0.0 {
        x + 360.0
    } else {
        x.rem_euclid(360.0)
    }
}

/// `(roll, pitch)` in degrees; `None` in free fall or for non-finite input.
pub fn roll_pitch_deg(accel_g: &Vector3<f64>) -> Option<(f64, f64)> {
    let n = accel_g.norm();
    if !(n > 1e-3) || !n.is_finite() {
        return None;
    }
    let roll = accel_g.y.atan2(accel_g.z);
    let pitch = accel_g.x.atan2(accel_g.y.hypot(accel_g.z));
    Some((roll.to_degrees(), pitch.to_degrees()))
}

/// Tilt-compensated heading in [0, 360) and dip, both degrees, from the
/// specific force (any units) and the calibrated field (any units).
/// `None` when either is degenerate or the field is (nearly) vertical.
pub fn heading_deg(accel: &Vector3<f64>, mag: &Vector3<f64>) -> Option<(f64, f64)> {
    let up = accel.try_normalize(1e-9)?;
    let east = mag.cross(&up);
    if !(east.norm() > 1e-6 * mag.norm()) {
        return None;
    }
    let north = up.cross(&east);
    let h = east.x.atan2(north.x).to_degrees();
    let heading = if h < 0.0 { h + 360.0 } else { h };
    // rounding can give exactly 360.0 for -1e-15
    let heading = if heading >= 360.0 { 0.0 } else { heading };
    let dip = (-mag.dot(&up) / mag.norm()).asin().to_degrees();
    Some((heading, dip))
}

/// The dip of [`heading_deg`] alone (and `None` where it is `None`).
pub fn dip_deg(accel: &Vector3<f64>, mag: &Vector3<f64>) -> Option<f64> {
    let up = accel.try_normalize(1e-9)?;
    let east = mag.cross(&up);
    if !(east.norm() > 1e-6 * mag.norm()) {
        return None;
    }
    Some((-mag.dot(&up) / mag.norm()).asin().to_degrees())
}

/// Heading (clockwise from north, [0, 360)), pitch (nose up) and roll
/// (right side down), degrees, of the rotation taking body axes (x forward,
/// y left, z up) to east-north-up.
pub fn heading_pitch_roll_deg(body_to_enu: &Matrix3<f64>) -> (f64, f64, f64) {
    let (pitch, roll) = pitch_roll_of_deg(body_to_enu);
    (heading_of_deg(body_to_enu), pitch, roll)
}

/// The heading of [`heading_pitch_roll_deg`] alone.
pub fn heading_of_deg(body_to_enu: &Matrix3<f64>) -> f64 {
    let r = body_to_enu;
    let h = wrap_360(r[(0, 0)].atan2(r[(1, 0)]).to_degrees());
    if h >= 360.0 {
        0.0
    } else {
        h
    }
}

/// The pitch and roll of [`heading_pitch_roll_deg`] alone.
pub fn pitch_roll_of_deg(body_to_enu: &Matrix3<f64>) -> (f64, f64) {
    let r = body_to_enu;
    let pitch = r[(2, 0)].atan2(r[(2, 1)].hypot(r[(2, 2)])).to_degrees();
    let roll = r[(2, 1)].atan2(r[(2, 2)]).to_degrees();
    (pitch, roll)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn the_parts_are_the_whole_bit_for_bit() {
        let mut rng = Rng::new(8);
        for _ in 0..20_000 {
            let mut v = || Vector3::new(rng.normal(), rng.normal(), rng.normal());
            let (a, m) = (v(), v());
            let whole = heading_deg(&a, &m).map(|x| x.1.to_bits());
            assert_eq!(dip_deg(&a, &m).map(f64::to_bits), whole);
            let r = nalgebra::Rotation3::new(v()).into_inner();
            let (h, p, ro) = heading_pitch_roll_deg(&r);
            let (p2, ro2) = pitch_roll_of_deg(&r);
            assert_eq!(heading_of_deg(&r).to_bits(), h.to_bits());
            assert_eq!((p2.to_bits(), ro2.to_bits()), (p.to_bits(), ro.to_bits()));
        }
        assert_eq!(dip_deg(&Vector3::z(), &Vector3::new(0.0, 0.0, -1.0)), None);
    }

    #[test]
    fn wrap_360_is_rem_euclid_bit_for_bit() {
        let mut rng = Rng::new(7);
        let mut xs = vec![
            0.0,
            -0.0,
            360.0,
            -360.0,
            720.0,
            1080.0,
            -1e-20,
            1e-300,
            360f64.next_down(),
            720f64.next_down(),
            1080f64.next_down(),
            (-360f64).next_up(),
            (-360f64).next_down(),
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for _ in 0..200_000 {
            xs.push((rng.uniform() - 0.3) * 1600.0);
            xs.push(rng.uniform() * 360.0 + 180.0);
        }
        for x in xs {
            assert_eq!(
                wrap_360(x).to_bits(),
                x.rem_euclid(360.0).to_bits(),
                "{x:e}"
            );
        }
    }
}
