//! The fits: the full model under a prior, and a stage's own.
//!
//! The noise-corrected moments are the data; a prior holds what the data do
//! not determine — the shape near a sphere (soft iron of typical size), the
//! offsets near the last calibration. Each second:
//!
//! 1. the full model is fitted under the prior ([`fit`] with every
//!    parameter free): its posterior covariance says which groups of shape
//!    parameters the data determine ([`DETERMINED`]) and whether they differ
//!    from a sphere's significantly (a χ² test);
//! 2. [`allowed_stage`] allows the diagonal stage when the per-axis scales
//!    are determined and significant, the full stage when the cross terms
//!    are, and withdraws that when it stops being true (forgetting);
//! 3. each stage is fitted with only its own parameters free, the rest held
//!    at the sphere's shape: weak data (yaw-only driving) cannot make them
//!    wander. Which allowed stage is used is decided by how well each
//!    predicts samples it has not seen yet ([`super::predict`]), so a sphere
//!    that fits stays a sphere and a shape fitted to noise is not used.
//!
//! The predicted heading error uses the full model's posterior covariance:
//! a shape the data have not shown yet counts as uncertainty, not as zero.

use super::moments::Psi;
use super::params::{basis_column, quadric, theta, theta_fixed, Stage, U};
use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

/// Prior standard deviations of `u`: the size of soft and hard iron a fit
/// expects before the data say otherwise.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Prior {
    /// δ1, δ2: about twice the relative scale difference between axes.
    pub diagonal: f64,
    /// o12, o13, o23: about twice the relative cross-axis coupling.
    pub off_diagonal: f64,
    /// b, d: normalised units (the field's radius is about 1).
    pub offset: f64,
}

impl Default for Prior {
    fn default() -> Prior {
        Prior {
            diagonal: 0.2,
            off_diagonal: 0.1,
            offset: 2.0,
        }
    }
}

impl Prior {
    fn sd(&self, j: usize) -> f64 {
        match j {
            0 | 1 => self.diagonal,
            2..=4 => self.off_diagonal,
            _ => self.offset,
        }
    }
}

/// Posterior variance below this fraction of the prior's: determined.
pub const DETERMINED: f64 = 0.5;
/// χ² (per degree of freedom) above which a group of shape parameters
/// differs significantly from a sphere's; half of it to stay promoted.
pub const SIGNIFICANT: f64 = 6.0;

/// Parameters each stage frees.
pub fn free(stage: Stage) -> &'static [usize] {
    match stage {
        Stage::Sphere => &[5, 6, 7, 8],
        Stage::Diagonal => &[0, 1, 5, 6, 7, 8],
        Stage::Full => &[0, 1, 2, 3, 4, 5, 6, 7, 8],
    }
}

/// One stage's solve: the parameters and how well the data determine them.
#[derive(Clone, Debug)]
pub struct Fit {
    /// The fitted parameters (the free ones of the stage; the rest at the sphere's values).
    pub u: U,
    /// The posterior information's Cholesky factor (free parameters, in
    /// `free` order): [`Fit::cov`] inverts it where a covariance is wanted.
    pub info: Cholesky<f64, Dyn>,
    /// `cᵀAc - d` of the fitted quadric: its squared radius in the trace-3
    /// normalisation, which scales the noise of the algebraic residual.
    pub denom: f64,
    /// RMS radial misfit of the noise-free data to the fitted surface,
    /// relative to its radius: what the model cannot explain.
    pub model_misfit: f64,
}

/// Fits the parameters `free` to the moments (`psi` noise-corrected,
/// `psi_raw` not, total sample weight `weight`) with the prior centred on
/// `prior_u`; the others are held at `prior_u`.
/// The data are weighed against the prior by the residual variance the
/// noise alone gives, `4 denom noise_var` (`noise_var` in normalised units²,
/// quantisation included; `denom` the last fit's, 1 before one): using the
/// observed residual instead would count a wrong model's misfit as noise
/// and weigh the data down just when they say the model is wrong.
/// `None` if the result is no ellipsoid.
#[allow(clippy::too_many_arguments)]
pub fn fit(
    psi: &Psi,
    psi_raw: &Psi,
    weight: f64,
    prior_u: &U,
    prior: &Prior,
    free: &[usize],
    denom: f64,
    noise_var: f64,
) -> Option<Fit> {
    if !(weight > 0.0) {
        return None;
    }
    let k = free.len();
    let b = DMatrix::from_fn(10, k, |r, c| basis_column(free[c])[r]);
    let psi_d = DMatrix::from_fn(10, 10, |r, c| psi[(r, c)]);
    // what the held parameters contribute: θ = θ_fixed + Σ_held u_j B_j + B x
    let mut t0 = DVector::from_column_slice(theta_fixed().as_slice());
    for j in (0..9).filter(|j| !free.contains(j)) {
        t0 += DVector::from_column_slice(basis_column(j).as_slice()) * prior_u[j];
    }
    let bt_psi = b.transpose() * &psi_d;
    let n = &bt_psi * &b;
    let g = -(&bt_psi * &t0);
    let s2 = (4.0 * denom * noise_var).max(f64::MIN_POSITIVE);
    let mut info = &n / s2;
    let mut rhs = &g / s2;
    for (i, &j) in free.iter().enumerate() {
        let w = 1.0 / (prior.sd(j) * prior.sd(j));
        info[(i, i)] += w;
        rhs[i] += w * prior_u[j];
    }
    let chol = info.cholesky()?;
    let x = chol.solve(&rhs);
    let mut u = *prior_u;
    for (i, &j) in free.iter().enumerate() {
        u[j] = x[i];
    }
    let th = theta(&u);
    let raw_ss = (th.transpose() * psi_raw * th)[(0, 0)];
    let corr_ss = (th.transpose() * psi * th)[(0, 0)];
    let q = quadric(&u);
    let centre = -q.a.cholesky()?.solve(&q.b);
    // e = φᵀθ ≈ 2 (h-c)ᵀA δh, and |A(h-c)|² ≈ denom for A near trace 3
    let denom = (centre.transpose() * q.a * centre)[(0, 0)] - q.c;
    if !(denom > 0.0) || !raw_ss.is_finite() {
        return None;
    }
    Some(Fit {
        u,
        info: chol,
        denom,
        model_misfit: (corr_ss / weight).max(0.0).sqrt() / (2.0 * denom),
    })
}

impl Fit {
    /// Posterior covariance of the free parameters (in `free` order).
    pub fn cov(&self) -> DMatrix<f64> {
        self.info.inverse()
    }
}

/// The highest stage the full fit `map` (every parameter free, posterior
/// covariance `cov`) supports, given the `current` one: a group of shape
/// parameters may be used when the data determine it and it differs from
/// the sphere's significantly.
pub fn allowed_stage(
    map: &Fit,
    cov: &DMatrix<f64>,
    prior: &Prior,
    current: Option<Stage>,
) -> Stage {
    let group = |idx: &[usize], was_used: bool| {
        let determined = idx
            .iter()
            .all(|&j| cov[(j, j)] < DETERMINED * prior.sd(j) * prior.sd(j));
        let sub = DMatrix::from_fn(idx.len(), idx.len(), |r, c| cov[(idx[r], idx[c])]);
        let v = DVector::from_iterator(idx.len(), idx.iter().map(|&j| map.u[j]));
        let chi2 = sub.cholesky().map_or(0.0, |c| v.dot(&c.solve(&v))) / idx.len() as f64;
        let bar = if was_used {
            SIGNIFICANT / 2.0
        } else {
            SIGNIFICANT
        };
        determined && chi2 > bar
    };
    let diag = group(&[0, 1], current >= Some(Stage::Diagonal));
    let off = group(&[2, 3, 4], current == Some(Stage::Full));
    let diag_known = [0, 1]
        .iter()
        .all(|&j| cov[(j, j)] < DETERMINED * prior.sd(j) * prior.sd(j));
    match (diag, off) {
        (_, true) if diag_known => Stage::Full,
        (true, _) => Stage::Diagonal,
        _ => Stage::Sphere,
    }
}

#[cfg(test)]
mod tests {
    use super::super::moments::Moments;
    use super::*;
    use crate::calib::spiral;
    use nalgebra::{Matrix3, Vector3};

    fn fit_of(mo: &Moments, var: f64, stage: Stage) -> Fit {
        let psi = mo.psi(&[0.0; 3]);
        let mut prior = U::zeros();
        prior[8] = -1.0;
        fit(
            &psi,
            &psi,
            mo.weight,
            &prior,
            &Prior::default(),
            free(stage),
            1.0,
            var,
        )
        .unwrap()
    }

    #[test]
    fn full_coverage_recovers_the_model_and_reaches_the_full_stage() {
        let h0 = Vector3::new(0.2, -0.1, 0.15);
        let m_inv = Matrix3::new(1.0, 0.05, -0.03, 0.05, 0.95, 0.04, -0.03, 0.04, 1.08);
        let mut mo = Moments::default();
        for p in spiral(500) {
            mo.add(&(m_inv * p * 0.8 + h0), 1.0);
        }
        let f = fit_of(&mo, 1e-8, Stage::Full);
        let cal = quadric(&f.u).to_calibration(1.0, 1.0).unwrap();
        assert!((cal.h0 - h0).norm() < 1e-4, "{}", cal.h0);
        let want = m_inv.try_inverse().unwrap() / 0.8;
        assert!((cal.m - want).norm() < 1e-4, "{}", cal.m);
        assert!(f.model_misfit < 1e-5, "{}", f.model_misfit);
        assert_eq!(
            allowed_stage(&f, &f.cov(), &Prior::default(), None),
            Stage::Full
        );
        // a sphere leaves a misfit the full model does not
        let s = fit_of(&mo, 1e-8, Stage::Sphere);
        assert!(s.model_misfit > 0.01, "{}", s.model_misfit);
    }

    #[test]
    fn a_sphere_stays_a_sphere_and_per_axis_scale_stops_at_diagonal() {
        for (m_inv, want) in [
            (Matrix3::identity(), Stage::Sphere),
            (
                Matrix3::from_diagonal(&Vector3::new(1.1, 0.9, 1.0)),
                Stage::Diagonal,
            ),
        ] {
            let mut mo = Moments::default();
            for p in spiral(500) {
                mo.add(&(m_inv * p * 0.8), 1.0);
            }
            let f = fit_of(&mo, 1e-6, Stage::Full);
            assert_eq!(
                allowed_stage(&f, &f.cov(), &Prior::default(), None),
                want,
                "{m_inv}"
            );
        }
    }

    #[test]
    fn a_band_of_data_leaves_the_shape_at_the_prior() {
        // within ±3° of the equator: the offsets are known, how the
        // ellipsoid bulges toward the poles (the z scale, δ1 + δ2) is not
        let mut mo = Moments::default();
        for k in 0..720 {
            let a = f64::from(k).to_radians();
            let z = 0.05 * (3.0 * a).sin();
            let r = (1.0 - z * z).sqrt();
            mo.add(&Vector3::new(r * a.cos() + 0.1, r * a.sin(), z), 1.0);
        }
        let f = fit_of(&mo, 1e-5, Stage::Full);
        let cov = f.cov();
        assert_eq!(
            allowed_stage(&f, &cov, &Prior::default(), None),
            Stage::Sphere
        );
        let p = Prior::default();
        let z_scale_sd = (cov[(0, 0)] + cov[(1, 1)] + 2.0 * cov[(0, 1)]).sqrt();
        assert!(z_scale_sd > 0.3 * p.diagonal, "{z_scale_sd}");
        assert!(
            cov[(5, 5)].sqrt() < 0.01,
            "offset x: {}",
            cov[(5, 5)].sqrt()
        );
    }
}
