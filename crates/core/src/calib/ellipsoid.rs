//! From the paper's ellipsoid parameters to a [`Calibration`].
//!
//! Raw samples satisfy
//! `a x² + b y² + z² + 2d xy + 2e xz + 2f yz + 2p x + 2q y + 2r z + g = 0`
//! (the z² coefficient normalised to 1). With
//! `E = [[a d e][d b f][e f 1]]`, `F = [p q r]`, `G = g`:
//! `H0 = -E⁻¹F`, `K = E / (H0ᵀ E H0 - G)`, and since `K = MᵀM / |H|²` for a
//! symmetric `M`, `M = |H| · K^½` (principal root, symmetric eigen-decomposition).
//! Every result is checked: finite, `E` positive definite, positive
//! denominator; anything else is refused and the caller keeps its last good
//! calibration.

use super::model::Calibration;
use nalgebra::{Cholesky, Matrix3, SymmetricEigen, Vector3, U3};

/// The nine unknowns `ξ = [a b d e f p q r g]`.
pub type Xi = nalgebra::SVector<f64, 9>;

/// Why a parameter vector is not a usable calibration.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Invalid {
    /// A parameter is NaN or infinite.
    NotFinite,
    /// `E` is not positive definite: the quadric is not an ellipsoid.
    NotEllipsoid,
    /// `H0ᵀ E H0 - G <= 0`: an empty (imaginary) ellipsoid.
    Empty,
}

/// A general quadric `hᵀ A h + 2 bᵀ h + c = 0` with `A` symmetric.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Quadric {
    /// The quadratic part, symmetric.
    pub a: Matrix3<f64>,
    /// The linear part.
    pub b: Vector3<f64>,
    /// The constant.
    pub c: f64,
}

impl Quadric {
    /// The paper's parameterisation.
    pub fn from_xi(xi: &Xi) -> Quadric {
        let (a, b, d, e, f) = (xi[0], xi[1], xi[2], xi[3], xi[4]);
        Quadric {
            a: Matrix3::new(a, d, e, d, b, f, e, f, 1.0),
            b: Vector3::new(xi[5], xi[6], xi[7]),
            c: xi[8],
        }
    }

    /// The calibration this quadric describes, for samples that were divided
    /// by `scale` before fitting and an output field strength `field`.
    pub fn to_calibration(&self, scale: f64, field: f64) -> Result<Calibration, Invalid> {
        self.centred()?.calibration(scale, field)
    }

    /// Centre, radius and shape of the ellipsoid, checked: the steps of
    /// [`Quadric::to_calibration`] before the units are put back.
    pub fn centred(&self) -> Result<Centred, Invalid> {
        let finite = self.a.iter().all(|v| v.is_finite())
            && self.b.iter().all(|v| v.is_finite())
            && self.c.is_finite();
        if !finite {
            return Err(Invalid::NotFinite);
        }
        let chol = self.a.cholesky().ok_or(Invalid::NotEllipsoid)?;
        let h0 = -chol.solve(&self.b);
        let denom = (h0.transpose() * self.a * h0)[(0, 0)] - self.c;
        if !(denom > 0.0) || !denom.is_finite() {
            return Err(Invalid::Empty);
        }
        let eig = SymmetricEigen::new(self.a / denom);
        if eig.eigenvalues.iter().any(|&l| !(l > 0.0)) {
            return Err(Invalid::NotEllipsoid);
        }
        let root_eigenvalues = eig.eigenvalues.map(f64::sqrt);
        let root = eig.eigenvectors
            * Matrix3::from_diagonal(&root_eigenvalues)
            * eig.eigenvectors.transpose();
        Ok(Centred {
            chol,
            h0,
            denom,
            eigenvectors: eig.eigenvectors,
            root_eigenvalues,
            root,
        })
    }
}

/// A quadric that is an ellipsoid, taken apart: `K = A / denom` is its
/// shape (`(h - h0)ᵀ K (h - h0) = 1`), `root` = `K^½`.
#[derive(Clone, Debug)]
pub struct Centred {
    /// Cholesky factor of `A`.
    pub chol: Cholesky<f64, U3>,
    /// The centre, in the quadric's units.
    pub h0: Vector3<f64>,
    /// `h0ᵀ A h0 - c` (positive).
    pub denom: f64,
    /// `K`'s eigenvectors (columns).
    pub eigenvectors: Matrix3<f64>,
    /// Square roots of `K`'s eigenvalues (positive).
    pub root_eigenvalues: Vector3<f64>,
    /// `K^½`, the principal root.
    pub root: Matrix3<f64>,
}

impl Centred {
    /// The calibration, for samples that were divided by `scale` before
    /// fitting and an output field strength `field`.
    pub fn calibration(&self, scale: f64, field: f64) -> Result<Calibration, Invalid> {
        let cal = Calibration {
            m: self.root * (field / scale),
            h0: self.h0 * scale,
        };
        if cal.is_finite() {
            Ok(cal)
        } else {
            Err(Invalid::NotFinite)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ξ of the ellipsoid traced by `raw = M⁻¹ h + H0` for |h| = field.
    fn xi_of(m: &Matrix3<f64>, h0: &Vector3<f64>, field: f64) -> Xi {
        // (raw - H0)ᵀ MᵀM (raw - H0) = field²
        let a = m.transpose() * m;
        let b = -(a * h0);
        let c = (h0.transpose() * a * h0)[(0, 0)] - field * field;
        let n = a[(2, 2)];
        Xi::from_column_slice(&[
            a[(0, 0)] / n,
            a[(1, 1)] / n,
            a[(0, 1)] / n,
            a[(0, 2)] / n,
            a[(1, 2)] / n,
            b[0] / n,
            b[1] / n,
            b[2] / n,
            c / n,
        ])
    }

    #[test]
    fn recovers_a_known_symmetric_model() {
        let m = Matrix3::new(1.2, 0.05, -0.02, 0.05, 0.9, 0.03, -0.02, 0.03, 1.1);
        let h0 = Vector3::new(0.3, -0.2, 0.15);
        let cal = Quadric::from_xi(&xi_of(&m, &h0, 1.0))
            .to_calibration(1.0, 1.0)
            .unwrap();
        assert!((cal.m - m).norm() < 1e-12, "{}", cal.m);
        assert!((cal.h0 - h0).norm() < 1e-12);
    }

    #[test]
    fn scale_and_field_strength_set_units() {
        // Samples divided by 500 before the fit; output in units of 50.
        let m = Matrix3::identity() * 1.25;
        let h0 = Vector3::new(0.2, 0.2, 0.2);
        let cal = Quadric::from_xi(&xi_of(&m, &h0, 1.0))
            .to_calibration(500.0, 50.0)
            .unwrap();
        assert!((cal.h0 - Vector3::new(100.0, 100.0, 100.0)).norm() < 1e-9);
        // 400 counts from the centre, scaled: 400 / 500 · 1.25 · 50 = 50.
        let raw = Vector3::new(100.0, 100.0, 500.0);
        assert!((cal.apply(&raw).norm() - 50.0).abs() < 1e-9);
    }

    #[test]
    fn refuses_what_is_not_an_ellipsoid() {
        let mut xi = Xi::zeros();
        xi[0] = -1.0; // hyperboloid
        xi[1] = 1.0;
        xi[8] = -1.0;
        assert_eq!(
            Quadric::from_xi(&xi).to_calibration(1.0, 1.0),
            Err(Invalid::NotEllipsoid)
        );
        xi[0] = 1.0;
        xi[8] = 1.0; // x² + y² + z² + 1 = 0: empty
        assert_eq!(
            Quadric::from_xi(&xi).to_calibration(1.0, 1.0),
            Err(Invalid::Empty)
        );
        xi[3] = f64::NAN;
        assert_eq!(
            Quadric::from_xi(&xi).to_calibration(1.0, 1.0),
            Err(Invalid::NotFinite)
        );
    }

    #[test]
    fn square_root_squares_back() {
        let k = Matrix3::new(2.0, 0.3, 0.1, 0.3, 1.5, -0.2, 0.1, -0.2, 1.0);
        // centred at the origin with radius 1: K is A
        let q = Quadric {
            a: k,
            b: Vector3::zeros(),
            c: -1.0,
        };
        let r = q.centred().unwrap().root;
        assert!((r * r - k).norm() < 1e-12);
        assert!((r - r.transpose()).norm() < 1e-14);
    }
}
