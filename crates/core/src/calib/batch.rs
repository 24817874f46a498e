//! Batch least squares of the paper's equations: the optimum that the
//! recursion approaches. Used to check the recursion and as the reference
//! row of the accuracy benchmark; it keeps only the 9×9 normal equations.

use super::ellipsoid::{Quadric, Xi};
use super::rls::{regressor, Mat9};
use nalgebra::Vector3;

/// Batch least squares of the paper's equations (a reference for the recursion).
#[derive(Clone, Debug)]
pub struct BatchLs {
    ata: Mat9,
    atb: Xi,
    /// Samples added.
    pub samples: u64,
}

impl Default for BatchLs {
    fn default() -> BatchLs {
        BatchLs {
            ata: Mat9::zeros(),
            atb: Xi::zeros(),
            samples: 0,
        }
    }
}

impl BatchLs {
    /// Adds the normalised sample `h`.
    pub fn add(&mut self, h: &Vector3<f64>) {
        let (a, y) = regressor(h);
        self.ata += a * a.transpose();
        self.atb += a * y;
        self.samples += 1;
    }

    /// The least-squares ξ, or `None` while the normal equations are singular.
    pub fn solve(&self) -> Option<Xi> {
        self.ata.cholesky().map(|c| c.solve(&self.atb))
    }

    /// The least-squares ξ with the same prior the recursion starts from
    /// (`ξ₀` weighted by `R / p₀`): what RLS computes exactly.
    pub fn solve_with_prior(&self, xi0: &Xi, noise: f64, p0: f64) -> Option<Xi> {
        let w = noise / p0;
        let lhs = self.ata + Mat9::identity() * w;
        let rhs = self.atb + xi0 * w;
        lhs.cholesky().map(|c| c.solve(&rhs))
    }

    /// The fitted quadric, if the normal equations can be solved.
    pub fn quadric(&self) -> Option<Quadric> {
        self.solve().map(|xi| Quadric::from_xi(&xi))
    }
}
