//! Levelling: the small rotation that takes out the tilt of a module
//! mounted not quite flat, applied after the mounting (and after
//! calibration, which lives in the mounted frame, so a saved calibration
//! stays valid when the levelling changes).
//!
//! Written as the roll and pitch the mounted module shows while the vehicle
//! stands level (`device.level_roll_deg`, `device.level_pitch_deg`, what
//! `headingd align` measures). At rest the mounted accelerometer then reads
//! `f = [sin θ, sin φ cos θ, cos φ cos θ]`; the correction is the shortest
//! rotation taking `f` to straight up, so it turns no heading of its own.

use nalgebra::{Matrix3, Rotation3, Vector3};

/// The levelling rotation, vehicle from mounted sensor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Level {
    roll_deg: f64,
    pitch_deg: f64,
    vehicle_from_mounted: Matrix3<f64>,
}

impl Default for Level {
    fn default() -> Level {
        Level::new(0.0, 0.0)
    }
}

/// "Up" as the mounted accelerometer reads it at rest, tilted by roll and pitch.
pub fn up_at(roll_deg: f64, pitch_deg: f64) -> Vector3<f64> {
    let (sr, cr) = roll_deg.to_radians().sin_cos();
    let (sp, cp) = pitch_deg.to_radians().sin_cos();
    Vector3::new(sp, sr * cp, cr * cp)
}

impl Level {
    /// The correction for a module showing `roll_deg`, `pitch_deg` on a
    /// level vehicle (|pitch| < 90°).
    pub fn new(roll_deg: f64, pitch_deg: f64) -> Level {
        let m = if roll_deg == 0.0 && pitch_deg == 0.0 {
            Matrix3::identity()
        } else {
            Rotation3::rotation_between(&up_at(roll_deg, pitch_deg), &Vector3::z())
                .map_or(Matrix3::identity(), |r| *r.matrix())
        };
        Level {
            roll_deg,
            pitch_deg,
            vehicle_from_mounted: m,
        }
    }

    /// Whether no correction is applied.
    pub fn is_identity(&self) -> bool {
        self.roll_deg == 0.0 && self.pitch_deg == 0.0
    }

    /// The configured roll and pitch, degrees.
    pub fn roll_pitch_deg(&self) -> (f64, f64) {
        (self.roll_deg, self.pitch_deg)
    }

    /// `v_vehicle = L · v_mounted`.
    pub fn matrix(&self) -> Matrix3<f64> {
        self.vehicle_from_mounted
    }

    /// A vector in the vehicle's frame.
    pub fn apply(&self, v: &Vector3<f64>) -> Vector3<f64> {
        if self.is_identity() {
            *v
        } else {
            self.vehicle_from_mounted * v
        }
    }

    /// The levelling that makes `accel_vehicle` (the mean specific force
    /// read through this levelling while the vehicle stood still and level)
    /// read straight up: what `headingd align` stores. `None` in free fall.
    pub fn relevelled(&self, accel_vehicle: &Vector3<f64>) -> Option<Level> {
        let mounted = self.vehicle_from_mounted.transpose() * accel_vehicle;
        let (roll, pitch) = crate::geometry::roll_pitch_deg(&mounted)?;
        Some(Level::new(roll, pitch))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tilt_it_was_given_reads_level() {
        for (r, p) in [(3.0, -2.0), (-10.0, 5.0), (0.5, 0.0), (45.0, 30.0)] {
            let l = Level::new(r, p);
            let up = l.apply(&up_at(r, p));
            assert!((up - Vector3::z()).norm() < 1e-12, "{r} {p}: {up}");
            // a rotation: lengths kept
            assert!((l.matrix().determinant() - 1.0).abs() < 1e-12);
        }
        assert!(Level::default().is_identity());
    }

    #[test]
    fn it_turns_no_heading_of_its_own() {
        // forward stays in the vertical plane it started in
        let l = Level::new(0.0, 4.0);
        let fwd = l.apply(&Vector3::x());
        assert!(fwd.y.abs() < 1e-12, "{fwd}");
        let l = Level::new(4.0, 0.0);
        let left = l.apply(&Vector3::y());
        assert!(left.x.abs() < 1e-12, "{left}");
    }

    #[test]
    fn relevelling_composes_with_the_old_correction() {
        let truth = (2.5, -1.5);
        // the old correction was part of the way there
        let old = Level::new(1.0, -0.5);
        let read = old.apply(&up_at(truth.0, truth.1));
        let new = old.relevelled(&read).unwrap();
        let (r, p) = new.roll_pitch_deg();
        assert!(
            (r - truth.0).abs() < 1e-9 && (p - truth.1).abs() < 1e-9,
            "{r} {p}"
        );
        assert_eq!(old.relevelled(&Vector3::zeros()), None);
    }
}
