//! The paper's levelling: roll and pitch from the accelerometer alone, then a
//! tilt-compensated magnetic heading.
//!
//! At rest the accelerometer reads `f = g·[sin θ, sin φ cos θ, cos φ cos θ]`
//! in our body frame (x forward, y left, z up), so `φ = atan2(f_y, f_z)` and
//! `θ = atan2(f_x, √(f_y² + f_z²))`. The heading needs no Euler angles: with
//! `u` the unit "up" and `m` the field, east is `m × u` and north `u × east`;
//! the heading is `atan2(x·east, x·north)` for the body x axis.

pub use crate::geometry::{heading_deg, roll_pitch_deg};
use nalgebra::Vector3;

/// Roll, pitch and heading, degrees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attitude {
    /// Roll, degrees, positive right side down.
    pub roll_deg: f64,
    /// Pitch, degrees, positive nose up.
    pub pitch_deg: f64,
    /// Magnetic heading, or `None` if there is no usable field.
    pub mheading_deg: Option<f64>,
    /// Angle of the field below the horizontal, degrees.
    pub dip_deg: Option<f64>,
}

/// Roll, pitch, heading and dip of one sample.
pub fn attitude(accel_g: &Vector3<f64>, mag: Option<&Vector3<f64>>) -> Option<Attitude> {
    let (roll_deg, pitch_deg) = roll_pitch_deg(accel_g)?;
    let hd = mag.and_then(|m| heading_deg(accel_g, m));
    Some(Attitude {
        roll_deg,
        pitch_deg,
        mheading_deg: hd.map(|x| x.0),
        dip_deg: hd.map(|x| x.1),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Rotation3};

    /// North-east-down field at inclination `incl` (down positive), as the
    /// usual aerospace texts write it.
    fn field_ned(incl_deg: f64) -> Vector3<f64> {
        let i = incl_deg.to_radians();
        Vector3::new(i.cos(), 0.0, i.sin())
    }

    /// Body (forward-right-down) from NED by aerospace ZYX Euler angles.
    fn dcm_ned_to_frd(yaw: f64, pitch: f64, roll: f64) -> Matrix3<f64> {
        let r = Rotation3::from_euler_angles(roll, pitch, yaw); // R = Rz·Ry·Rx, body→NED
        r.matrix().transpose()
    }

    /// The textbook tilt-compensation formula in forward-right-down axes,
    /// written independently of the vector method above.
    fn reference_heading(mag_frd: &Vector3<f64>, roll: f64, pitch: f64) -> f64 {
        let (sr, cr) = roll.sin_cos();
        let (sp, cp) = pitch.sin_cos();
        let xh = mag_frd.x * cp + mag_frd.y * sr * sp + mag_frd.z * cr * sp;
        let yh = mag_frd.y * cr - mag_frd.z * sr;
        (-yh).atan2(xh).to_degrees().rem_euclid(360.0)
    }

    fn frd_to_flu(v: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(v.x, -v.y, -v.z)
    }

    fn angle_diff(a: f64, b: f64) -> f64 {
        (a - b + 540.0).rem_euclid(360.0) - 180.0
    }

    /// Sensor readings (FLU) for a given attitude.
    fn readings(yaw: f64, pitch: f64, roll: f64, incl: f64) -> (Vector3<f64>, Vector3<f64>) {
        let c = dcm_ned_to_frd(yaw, pitch, roll);
        let mag = frd_to_flu(&(c * field_ned(incl)));
        // specific force: minus gravity; gravity is +z in NED
        let f = frd_to_flu(&(c * Vector3::new(0.0, 0.0, -1.0)));
        (f, mag)
    }

    #[test]
    fn cardinal_points_level() {
        for (yaw, want) in [
            (0.0, 0.0),
            (90.0, 90.0),
            (180.0, 180.0),
            (270.0, 270.0),
            (45.0, 45.0),
        ] {
            let (f, m) = readings(f64::to_radians(yaw), 0.0, 0.0, 64.0);
            let (h, dip) = heading_deg(&f, &m).unwrap();
            assert!(angle_diff(h, want).abs() < 1e-9, "yaw {yaw}: {h}");
            assert!((dip - 64.0).abs() < 1e-9);
            assert!((0.0..360.0).contains(&h));
        }
    }

    #[test]
    fn signs_of_pitch_and_roll() {
        // nose up 10°: forward axis reads +sin 10° g
        let (f, _) = readings(0.3, 10f64.to_radians(), 0.0, 60.0);
        let (roll, pitch) = roll_pitch_deg(&f).unwrap();
        assert!((pitch - 10.0).abs() < 1e-9 && roll.abs() < 1e-9);
        // right side down 20°: the left axis points up a little
        let (f, _) = readings(0.3, 0.0, 20f64.to_radians(), 60.0);
        assert!(f.y > 0.0);
        let (roll, pitch) = roll_pitch_deg(&f).unwrap();
        assert!((roll - 20.0).abs() < 1e-9 && pitch.abs() < 1e-9);
        // level: +1 g on z
        let (f, _) = readings(1.0, 0.0, 0.0, 60.0);
        assert!((f - Vector3::new(0.0, 0.0, 1.0)).norm() < 1e-12);
    }

    #[test]
    fn matches_the_textbook_formula_over_random_attitudes() {
        // a small LCG keeps the test self-contained and deterministic
        let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut next = || {
            s = s
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..20_000 {
            let yaw = next() * std::f64::consts::TAU;
            let pitch = (next() - 0.5) * 170f64.to_radians();
            let roll = (next() - 0.5) * 340f64.to_radians();
            let incl = (next() - 0.5) * 160.0;
            let (f, m) = readings(yaw, pitch, roll, incl);
            let (r_deg, p_deg) = roll_pitch_deg(&f).unwrap();
            assert!(angle_diff(r_deg, roll.to_degrees()).abs() < 1e-7);
            assert!((p_deg - pitch.to_degrees()).abs() < 1e-7);
            let (h, _) = heading_deg(&f, &m).unwrap();
            let reference = reference_heading(&frd_to_flu(&m), roll, pitch);
            assert!(angle_diff(h, reference).abs() < 1e-6, "{h} vs {reference}");
            assert!(angle_diff(h, yaw.to_degrees()).abs() < 1e-6, "{h} vs truth");
        }
    }

    #[test]
    fn degenerate_inputs_give_none() {
        assert!(roll_pitch_deg(&Vector3::zeros()).is_none());
        assert!(roll_pitch_deg(&Vector3::new(f64::NAN, 0.0, 1.0)).is_none());
        // field straight down: no horizontal component, no heading
        assert!(heading_deg(&Vector3::z(), &Vector3::new(0.0, 0.0, -1.0)).is_none());
    }
}
