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

    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        self.m.iter().chain(self.h0.iter()).all(|v| v.is_finite())
    }
}
