//! The paper's estimator: recursive least squares on the ellipsoid equation.
//!
//! Per sample (normalised counts `x, y, z`): regressor
//! `α = [x², y², 2xy, 2xz, 2yz, 2x, 2y, 2z, 1]`, target `-z²`, and (paper eq. 6)
//!
//! ```text
//! K = P α / (αᵀ P α + R)
//! ξ = ξ + K (-z² - αᵀ ξ)
//! P = (I - K αᵀ) P / λ
//! ```
//!
//! `R` is the noise term, `λ` the forgetting factor (1 = none, the paper's
//! setting), `P₀ = p₀ I`, and `ξ₀` the unit sphere. The only addition to the
//! paper is numerical hygiene: `P` is kept symmetric after every update.

use super::ellipsoid::{Quadric, Xi};
use nalgebra::{SMatrix, Vector3};

/// A 9×9 matrix (the recursion's covariance).
pub type Mat9 = SMatrix<f64, 9, 9>;

/// Settings of the recursion.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RlsSettings {
    /// `p₀` in `P₀ = p₀ I` (normalised units²).
    pub initial_covariance: f64,
    /// The noise term `R` (normalised units²).
    pub noise: f64,
    /// `λ` in (0, 1]; 1 keeps every sample forever.
    pub forgetting: f64,
}

impl Default for RlsSettings {
    fn default() -> RlsSettings {
        RlsSettings {
            initial_covariance: 1.0e4,
            noise: 1.0,
            forgetting: 1.0,
        }
    }
}

/// The regressor row and target of one normalised sample.
pub fn regressor(h: &Vector3<f64>) -> (Xi, f64) {
    let (x, y, z) = (h.x, h.y, h.z);
    let a = Xi::from_column_slice(&[
        x * x,
        y * y,
        2.0 * x * y,
        2.0 * x * z,
        2.0 * y * z,
        2.0 * x,
        2.0 * y,
        2.0 * z,
        1.0,
    ]);
    (a, -z * z)
}

/// ξ of the unit sphere at the origin: x² + y² + z² - 1 = 0.
pub fn unit_sphere() -> Xi {
    Xi::from_column_slice(&[1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0])
}

/// The paper's recursive least squares (equation 6) with forgetting.
#[derive(Clone, Debug, PartialEq)]
pub struct PaperRls {
    /// Its settings.
    pub settings: RlsSettings,
    /// The quadric's parameters.
    pub xi: Xi,
    /// Their covariance.
    pub p: Mat9,
    /// Samples learned.
    pub samples: u64,
}

impl PaperRls {
    /// A recursion started from the unit sphere.
    pub fn new(settings: RlsSettings) -> PaperRls {
        PaperRls {
            settings,
            xi: unit_sphere(),
            p: Mat9::identity() * settings.initial_covariance,
            samples: 0,
        }
    }

    /// One step of equation 6 with the normalised sample `h`.
    pub fn update(&mut self, h: &Vector3<f64>) {
        let (a, y) = regressor(h);
        let pa = self.p * a;
        let denom = a.dot(&pa) + self.settings.noise;
        let k = pa / denom;
        let innovation = y - a.dot(&self.xi);
        self.xi += k * innovation;
        // (I - K αᵀ) P = P - K (P α)ᵀ, since P is symmetric.
        self.p -= k * pa.transpose();
        self.p = (self.p + self.p.transpose()) * (0.5 / self.settings.forgetting);
        self.samples += 1;
    }

    /// The quadric of the current parameters.
    pub fn quadric(&self) -> Quadric {
        Quadric::from_xi(&self.xi)
    }
}
