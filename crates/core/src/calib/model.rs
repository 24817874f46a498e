//! The magnetometer error model and its inverse.
//!
//! `H_body = M (H_raw - H0)`: `H0` gathers hard iron and sensor bias (raw
//! counts), `M` gathers scale, non-orthogonality and soft iron (output units
//! per count; symmetric). Output units are those of the configured local
//! field strength, so `|H_body|` equals it wherever the model holds.

use nalgebra::{Matrix3, Vector3};

/// A magnetometer calibration: `field = M (raw - H0)`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Calibration {
    /// Output units per raw count; symmetric positive definite.
    pub m: Matrix3<f64>,
    /// Hard-iron offset, raw counts.
    pub h0: Vector3<f64>,
}

impl Calibration {
    /// The uncalibrated model: counts passed through as they are.
    pub fn identity() -> Calibration {
        Calibration {
            m: Matrix3::identity(),
            h0: Vector3::zeros(),
        }
    }

    /// The calibrated field of a raw reading.
    pub fn apply(&self, raw: &Vector3<f64>) -> Vector3<f64> {
        self.m * (raw - self.h0)
    }

    /// The raw reading that calibrates to `body` (for probes and the simulator).
    pub fn unapply(&self, body: &Vector3<f64>) -> Option<Vector3<f64>> {
        Some(self.m.try_inverse()? * body + self.h0)
    }

    /// Largest angle, in degrees, between the directions this calibration and
    /// `other` give to the same raw readings `probes`.
    pub fn max_direction_change_deg(&self, other: &Calibration, probes: &[Vector3<f64>]) -> f64 {
        probes
            .iter()
            .map(|p| self.apply(p).angle(&other.apply(p)).to_degrees())
            .fold(0.0, f64::max)
    }

    /// Every number's bit pattern (`M` column by column, then `H0`): equal
    /// exactly when the two calibrations compute the same for any input.
    pub fn bits(&self) -> [u64; 12] {
        let mut out = [0u64; 12];
        for (o, v) in out.iter_mut().zip(self.m.iter().chain(self.h0.iter())) {
            *o = v.to_bits();
        }
        out
    }

    /// Whether the two give every raw reading the same direction: the
    /// same offset, and matrices one a positive multiple of the other
    /// (they differ at most in the field's scale, which turns no heading).
    pub fn same_directions(&self, other: &Calibration) -> bool {
        // the common case first: the very same numbers
        if self.m.as_slice() == other.m.as_slice() && self.h0.as_slice() == other.h0.as_slice() {
            return true;
        }
        if self.h0 != other.h0 {
            return false;
        }
        let k = other.m.norm() / self.m.norm();
        k.is_finite() && k > 0.0 && (other.m - self.m * k).norm() <= 1e-12 * other.m.norm()
    }

    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        self.m.iter().chain(self.h0.iter()).all(|v| v.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn calibrations_apart_only_in_scale_give_the_same_directions() {
        let a = Calibration {
            m: Matrix3::new(1.0, 0.1, 0.0, 0.1, 0.9, 0.0, 0.0, 0.0, 1.1),
            h0: Vector3::new(3.0, -2.0, 1.0),
        };
        let scaled = Calibration { m: a.m * 1.07, ..a };
        assert!(a.same_directions(&a) && a.same_directions(&scaled));
        let mut sheared = scaled;
        sheared.m[(0, 1)] += 0.01;
        assert!(!a.same_directions(&sheared));
        let moved = Calibration {
            h0: a.h0 + Vector3::new(0.0, 0.0, 0.5),
            ..a
        };
        assert!(!a.same_directions(&moved));
        let flipped = Calibration { m: -a.m, ..a };
        assert!(!a.same_directions(&flipped));
    }
}
