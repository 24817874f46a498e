//! Mounting: the rotation from the sensor's axes to the body frame
//! (x forward, y left, z up), applied to the accelerometer, gyroscope and
//! magnetometer of every sample before calibration and attitude.
//!
//! Written as named axes, `"x-forward,z-up"` (the identity): two sensor axes
//! and where each points on the vehicle (`forward`, `back`, `left`, `right`,
//! `up`, `down`); the third follows from the right-hand rule. Or as a 3×3
//! matrix `M` with `v_body = M · v_sensor` (rows as written). Either way the
//! result is checked to be a proper rotation (orthonormal, determinant +1):
//! a mirror would silently turn clockwise into counter-clockwise.

use crate::sample::Sample;
use nalgebra::{Matrix3, Vector3};

/// The rotation from the sensor's axes to the body frame (x forward, y left, z up).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mounting {
    body_from_sensor: Matrix3<f64>,
}

impl Default for Mounting {
    fn default() -> Mounting {
        Mounting::identity()
    }
}

/// How far from orthonormal a configured matrix may be (rounded entries
/// such as 0.7071 must pass).
const TOLERANCE: f64 = 1e-3;

fn direction(word: &str) -> Option<Vector3<f64>> {
    Some(match word {
        "forward" => Vector3::x(),
        "back" => -Vector3::x(),
        "left" => Vector3::y(),
        "right" => -Vector3::y(),
        "up" => Vector3::z(),
        "down" => -Vector3::z(),
        _ => return None,
    })
}

fn axis(word: &str) -> Option<usize> {
    match word {
        "x" => Some(0),
        "y" => Some(1),
        "z" => Some(2),
        _ => None,
    }
}

impl Mounting {
    /// Sensor axes are body axes.
    pub fn identity() -> Mounting {
        Mounting {
            body_from_sensor: Matrix3::identity(),
        }
    }

    /// Whether this is the identity (no rotation applied).
    pub fn is_identity(&self) -> bool {
        self.body_from_sensor == Matrix3::identity()
    }

    /// `v_body = m · v_sensor`.
    pub fn matrix(&self) -> Matrix3<f64> {
        self.body_from_sensor
    }

    /// Parses `"x-forward,z-up"` style names.
    pub fn from_named(text: &str) -> Result<Mounting, String> {
        let want = "two clauses like \"x-forward,z-up\" (axes x, y, z; directions forward, back, left, right, up, down)";
        let clauses: Vec<&str> = text.split(',').map(str::trim).collect();
        if clauses.len() != 2 {
            return Err(format!("must be {want} (got \"{text}\")"));
        }
        let mut cols: [Option<Vector3<f64>>; 3] = [None; 3];
        for c in &clauses {
            let (a, d) = c
                .split_once('-')
                .ok_or_else(|| format!("must be {want} (got \"{text}\")"))?;
            let (Some(a), Some(d)) = (axis(a.trim()), direction(d.trim())) else {
                return Err(format!("must be {want} (got \"{text}\")"));
            };
            if cols[a].is_some() {
                return Err(format!("names one sensor axis twice (\"{text}\")"));
            }
            cols[a] = Some(d);
        }
        // the missing axis c completes (a, b, c) in cyclic order
        let missing = (0..3).find(|&i| cols[i].is_none()).unwrap_or(2);
        let (a, b) = ((missing + 1) % 3, (missing + 2) % 3);
        let (ea, eb) = (cols[a].unwrap_or_default(), cols[b].unwrap_or_default());
        if ea.dot(&eb).abs() > 0.5 {
            return Err(format!(
                "names two sensor axes pointing the same way or opposite (\"{text}\")"
            ));
        }
        cols[missing] = Some(ea.cross(&eb));
        let m = Matrix3::from_columns(&cols.map(|c| c.unwrap_or_default()));
        Mounting::from_matrix(m)
    }

    /// Takes `v_body = m · v_sensor`, refusing anything but a rotation.
    pub fn from_matrix(m: Matrix3<f64>) -> Result<Mounting, String> {
        if !m.iter().all(|v| v.is_finite()) {
            return Err("must hold finite numbers".into());
        }
        let off = (m.transpose() * m - Matrix3::identity()).abs().max();
        if off > TOLERANCE {
            return Err(format!(
                "must be a rotation: rows of unit length at right angles (MᵀM differs from I by {off:.4})"
            ));
        }
        if m.determinant() < 0.0 {
            return Err("must be a proper rotation (determinant +1), not a mirror".into());
        }
        Ok(Mounting {
            body_from_sensor: m,
        })
    }

    /// A mounting from the rows of a rotation matrix (body from sensor); refused, with the reason, unless it is a proper rotation.
    pub fn from_rows(rows: [[f64; 3]; 3]) -> Result<Mounting, String> {
        Mounting::from_matrix(Matrix3::from_fn(|r, c| rows[r][c]))
    }

    /// The sample in body axes. Fields the module did not send stay `None`.
    pub fn apply(&self, s: &Sample) -> Sample {
        let m = &self.body_from_sensor;
        Sample {
            accel_g: s.accel_g.map(|v| m * v),
            gyro_dps: s.gyro_dps.map(|v| m * v),
            mag_raw: s.mag_raw.map(|v| m * v),
            ..s.clone()
        }
    }
}

/// Names the tests and documentation cover, each with its matrix.
pub const NAMED: &[&str] = &[
    "x-forward,z-up",
    "y-forward,z-up",
    "x-forward,z-down",
    "x-back,z-up",
    "y-left,z-up",
    "x-right,z-up",
    "z-forward,x-up",
    "x-forward,y-up",
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::time::Timestamp;

    fn m(name: &str) -> Matrix3<f64> {
        Mounting::from_named(name).unwrap().matrix()
    }

    #[test]
    fn named_axes_give_the_expected_matrices() {
        assert_eq!(m("x-forward,z-up"), Matrix3::identity());
        assert!(Mounting::from_named("x-forward,z-up")
            .unwrap()
            .is_identity());
        assert_eq!(m("z-up,x-forward"), Matrix3::identity());
        // sensor y forward, z up: sensor x points right
        assert_eq!(
            m("y-forward,z-up"),
            Matrix3::new(0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0)
        );
        // upside down, x still forward: y points right
        assert_eq!(
            m("x-forward,z-down"),
            Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0)
        );
        for name in NAMED {
            let r = m(name);
            assert!((r.determinant() - 1.0).abs() < 1e-12, "{name}");
        }
    }

    #[test]
    fn bad_names_and_matrices_are_refused() {
        for bad in [
            "",
            "x-forward",
            "x-forward,x-up",
            "x-forward,y-forward",
            "x-forward,y-back",
            "w-forward,z-up",
            "x-ahead,z-up",
            "x-forward,z-up,y-left",
        ] {
            assert!(Mounting::from_named(bad).is_err(), "accepted {bad:?}");
        }
        let mirror = [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]];
        assert!(Mounting::from_rows(mirror).unwrap_err().contains("mirror"));
        let skew = [[1.0, 0.2, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert!(Mounting::from_rows(skew).is_err());
        // entries rounded to four places still pass as a rotation
        let c = 0.7072;
        let r45 = [[c, -c, 0.0], [c, c, 0.0], [0.0, 0.0, 1.0]];
        assert!(Mounting::from_rows(r45).is_ok());
    }

    #[test]
    fn applies_to_all_three_sensors_and_keeps_absent_ones_absent() {
        let mut s = Sample::empty(0, Timestamp(0));
        s.accel_g = Some(Vector3::new(1.0, 2.0, 3.0));
        s.mag_raw = Some(Vector3::new(4.0, 5.0, 6.0));
        let r = Mounting::from_named("y-forward,z-up").unwrap().apply(&s);
        assert_eq!(r.accel_g, Some(Vector3::new(2.0, -1.0, 3.0)));
        assert_eq!(r.mag_raw, Some(Vector3::new(5.0, -4.0, 6.0)));
        assert_eq!(r.gyro_dps, None);
    }
}
