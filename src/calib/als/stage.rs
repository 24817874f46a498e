//! The three nested models and their least-squares fit from [`Moments`].
//!
//! One parameter vector serves all stages, so a stage is just the set of
//! parameters it frees:
//!
//! ```text
//! u = [δ1, δ2, o12, o13, o23, b1, b2, b3, d]
//! A = [[1+δ1, o12, o13], [o12, 1+δ2, o23], [o13, o23, 1-δ1-δ2]]   (trace 3)
//! quadric: hᵀ A h + 2 bᵀ h + d = 0
//! Sphere   (4 unknowns):  b, d                      hard iron + field
//! Diagonal (7 unknowns):  δ1, δ2, b, d              + per-axis scale
//! Full    (10 unknowns):  δ1, δ2, o12, o13, o23, b, d  + symmetric soft iron
//! ```
//!
//! Fixing the trace rather than one coefficient (the paper fixes A33 = 1)
//! treats the axes alike. The fit minimises `θᵀ Ψ θ` over the free
//! parameters with `Ψ` the noise-corrected moment matrix, plus a small ridge
//! toward a prior `u` that only matters where the data say nothing.

use super::moments::Psi;
use crate::calib::ellipsoid::Quadric;
use crate::calib::Calibration;
use nalgebra::{DMatrix, DVector, Matrix3, SVector, Vector3};

pub type U = SVector<f64, 9>;

#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    Sphere,
    Diagonal,
    Full,
}

impl Stage {
    pub const ALL: [Stage; 3] = [Stage::Sphere, Stage::Diagonal, Stage::Full];

    /// Indices into `u` this stage estimates.
    pub fn free(self) -> &'static [usize] {
        match self {
            Stage::Sphere => &[5, 6, 7, 8],
            Stage::Diagonal => &[0, 1, 5, 6, 7, 8],
            Stage::Full => &[0, 1, 2, 3, 4, 5, 6, 7, 8],
        }
    }

    /// Parameters of the model, the scale included (4 / 7 / 10).
    pub fn unknowns(self) -> usize {
        self.free().len() + 1
    }

    pub fn name(self) -> &'static str {
        match self {
            Stage::Sphere => "sphere",
            Stage::Diagonal => "diagonal",
            Stage::Full => "full",
        }
    }
}

/// `θ = θ_fixed + B u`, in the order of the regressor `φ`.
fn basis_column(j: usize) -> SVector<f64, 10> {
    let mut c = SVector::<f64, 10>::zeros();
    match j {
        0 => {
            c[0] = 1.0;
            c[2] = -1.0;
        }
        1 => {
            c[1] = 1.0;
            c[2] = -1.0;
        }
        2..=8 => c[j + 1] = 1.0,
        _ => {}
    }
    c
}

fn theta_fixed() -> SVector<f64, 10> {
    let mut t = SVector::<f64, 10>::zeros();
    t[0] = 1.0;
    t[1] = 1.0;
    t[2] = 1.0;
    t
}

/// The quadric coefficients `θ` of a parameter vector.
pub fn theta(u: &U) -> SVector<f64, 10> {
    let mut t = theta_fixed();
    for j in 0..9 {
        t += basis_column(j) * u[j];
    }
    t
}

/// The quadric `hᵀAh + 2bᵀh + d` of a parameter vector.
pub fn quadric(u: &U) -> Quadric {
    let t = theta(u);
    Quadric {
        a: Matrix3::new(t[0], t[3], t[4], t[3], t[1], t[5], t[4], t[5], t[2]),
        b: Vector3::new(t[6], t[7], t[8]),
        c: t[9],
    }
}

/// The parameter vector of the calibration `cal` (counts in, units of
/// `field` out) for samples divided by `scale`: the inverse of [`quadric`]
/// followed by `to_calibration(scale, field)`.
///
/// On the ellipsoid `|M s (h - c)| = F` with `c = H0 / s`, i.e.
/// `(h - c)ᵀ K (h - c) = 1` with `K = s² MᵀM / F²`; scaled to trace 3,
/// `A = α K` with `α = 3 / tr K`, `b = -A c`, `d = cᵀ A c - α`.
pub fn u_of(cal: &Calibration, scale: f64, field: f64) -> Option<U> {
    let k = cal.m.transpose() * cal.m * (scale * scale / (field * field));
    let tr = k.trace();
    if !(tr > 0.0) || !tr.is_finite() {
        return None;
    }
    let alpha = 3.0 / tr;
    let a = k * alpha;
    let c = cal.h0 / scale;
    let b = -(a * c);
    let d = (c.transpose() * a * c)[(0, 0)] - alpha;
    Some(U::from_column_slice(&[
        a[(0, 0)] - 1.0,
        a[(1, 1)] - 1.0,
        a[(0, 1)],
        a[(0, 2)],
        a[(1, 2)],
        b.x,
        b.y,
        b.z,
        d,
    ]))
}

/// One stage fitted to the data.
#[derive(Clone, Debug)]
pub struct StageFit {
    pub stage: Stage,
    /// All nine parameters; those the stage does not free are 0 (sphere and
    /// diagonal shapes).
    pub u: U,
    /// Covariance of the free parameters, in the order of `stage.free()`.
    pub cov: DMatrix<f64>,
    /// RMS algebraic residual of the samples (noise included).
    pub residual_rms: f64,
    /// RMS radial misfit of the noise-free data to the fitted surface,
    /// relative to its radius: what the model cannot explain.
    pub model_misfit: f64,
}

/// Fits `stage` to the moments (`psi` corrected, `psi_raw` uncorrected, total
/// sample weight `weight`), with a ridge of relative strength `ridge` toward
/// `prior`. `noise_var` (normalised units², mean over axes, quantisation
/// included) floors the residual variance behind the covariance, so that
/// data that happen to fit exactly still show their unobserved directions.
/// `None` if the data do not determine the stage at all.
pub fn fit(
    stage: Stage,
    psi: &Psi,
    psi_raw: &Psi,
    weight: f64,
    prior: &U,
    ridge: f64,
    noise_var: f64,
) -> Option<StageFit> {
    let free = stage.free();
    let k = free.len();
    let b = DMatrix::from_fn(10, k, |r, c| basis_column(free[c])[r]);
    let psi_d = DMatrix::from_fn(10, 10, |r, c| psi[(r, c)]);
    let t0 = DVector::from_column_slice(theta_fixed().as_slice());
    let mut n = b.transpose() * &psi_d * &b;
    let mut g = -(b.transpose() * &psi_d * &t0);
    let lam = ridge * n.trace().abs() / k as f64;
    for (i, &j) in free.iter().enumerate() {
        n[(i, i)] += lam;
        g[i] += lam * prior[j];
    }
    let chol = n.clone().cholesky()?;
    let x = chol.solve(&g);
    let mut u = U::zeros();
    for (i, &j) in free.iter().enumerate() {
        u[j] = x[i];
    }
    let th = theta(&u);
    let raw_ss = (th.transpose() * psi_raw * th)[(0, 0)];
    let corr_ss = (th.transpose() * psi * th)[(0, 0)];
    if !(weight > 0.0) || !raw_ss.is_finite() {
        return None;
    }
    let q = quadric(&u);
    let centre = q.a.cholesky()?.solve(&q.b) * -1.0;
    let denom = (centre.transpose() * q.a * centre)[(0, 0)] - q.c;
    if !(denom > 0.0) {
        return None;
    }
    // e = φᵀθ ≈ 2 (h-c)ᵀA δh, and |A(h-c)|² ≈ denom for A near trace 3
    let resid_var = (raw_ss / weight).max(4.0 * denom * noise_var);
    let cov = chol.inverse() * resid_var;
    Some(StageFit {
        stage,
        u,
        cov,
        residual_rms: resid_var.sqrt(),
        model_misfit: (corr_ss / weight).max(0.0).sqrt() / (2.0 * denom),
    })
}

#[cfg(test)]
mod tests {
    use super::super::moments::Moments;
    use super::*;

    fn spiral(n: usize) -> impl Iterator<Item = Vector3<f64>> {
        (0..n).map(move |i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let phi = i as f64 * 2.399_963_229_728_653;
            Vector3::new(r * phi.cos(), r * phi.sin(), z)
        })
    }

    fn moments_of(m_inv: &Matrix3<f64>, h0: &Vector3<f64>) -> Moments {
        let mut m = Moments::default();
        for p in spiral(500) {
            m.add(&(m_inv * p * 0.8 + h0), 1.0);
        }
        m
    }

    #[test]
    fn each_stage_recovers_the_model_it_can_represent() {
        let h0 = Vector3::new(0.2, -0.1, 0.15);
        let cases = [
            (Stage::Sphere, Matrix3::identity() * 1.1),
            (
                Stage::Diagonal,
                Matrix3::from_diagonal(&Vector3::new(1.1, 0.9, 1.05)),
            ),
            (
                Stage::Full,
                Matrix3::new(1.0, 0.05, -0.03, 0.05, 0.95, 0.04, -0.03, 0.04, 1.08),
            ),
        ];
        for (stage, m_inv) in cases {
            let mo = moments_of(&m_inv, &h0);
            let psi = mo.psi(&[0.0; 3]);
            let f = fit(stage, &psi, &psi, mo.weight, &U::zeros(), 1e-12, 0.0).unwrap();
            let cal = quadric(&f.u).to_calibration(1.0, 1.0).unwrap();
            assert!((cal.h0 - h0).norm() < 1e-6, "{stage:?}: {}", cal.h0);
            let want = m_inv.try_inverse().unwrap() / 0.8;
            assert!((cal.m - want).norm() < 1e-6, "{stage:?}: {}", cal.m);
            assert!(f.model_misfit < 1e-6, "{stage:?}: {}", f.model_misfit);
        }
    }

    #[test]
    fn a_stage_too_simple_for_the_data_shows_its_misfit() {
        let m_inv = Matrix3::from_diagonal(&Vector3::new(1.1, 0.9, 1.0));
        let mo = moments_of(&m_inv, &Vector3::zeros());
        let psi = mo.psi(&[0.0; 3]);
        let sphere = fit(
            Stage::Sphere,
            &psi,
            &psi,
            mo.weight,
            &U::zeros(),
            1e-12,
            0.0,
        )
        .unwrap();
        let diag = fit(
            Stage::Diagonal,
            &psi,
            &psi,
            mo.weight,
            &U::zeros(),
            1e-12,
            0.0,
        )
        .unwrap();
        assert!(sphere.model_misfit > 0.03, "{}", sphere.model_misfit);
        assert!(diag.model_misfit < 1e-6);
    }

    #[test]
    fn u_of_inverts_quadric() {
        let cal = Calibration {
            m: Matrix3::new(1.2, 0.05, -0.02, 0.05, 0.9, 0.03, -0.02, 0.03, 1.1) * 0.01,
            h0: Vector3::new(30.0, -20.0, 15.0),
        };
        let (scale, field) = (100.0, 2.5);
        let u = u_of(&cal, scale, field).unwrap();
        let back = quadric(&u).to_calibration(scale, field).unwrap();
        assert!((back.m - cal.m).norm() < 1e-12, "{}", back.m);
        assert!((back.h0 - cal.h0).norm() < 1e-9);
    }
}
