//! The model's parameter vector and the three nested stages.
//!
//! ```text
//! u = [δ1, δ2, o12, o13, o23, b1, b2, b3, d]
//! A = [[1+δ1, o12, o13], [o12, 1+δ2, o23], [o13, o23, 1-δ1-δ2]]   (trace 3)
//! quadric: hᵀ A h + 2 bᵀ h + d = 0
//! Sphere   (4 unknowns):  b, d                      hard iron + field
//! Diagonal (7 unknowns):  + δ1, δ2                  + per-axis scale
//! Full    (10 unknowns):  + o12, o13, o23           + symmetric soft iron
//! ```
//!
//! Fixing the trace rather than one coefficient (the paper fixes A33 = 1)
//! treats the axes alike, and makes the stages nested: a sphere is the
//! diagonal model with δ = 0, the diagonal one the full model with o = 0.

use crate::calib::ellipsoid::Quadric;
use crate::calib::Calibration;
use nalgebra::{Matrix3, SVector, Vector3};

/// The nine parameters of a quadric in the trace-3 normalisation.
pub type U = SVector<f64, 9>;

/// How much of the model is fitted.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    /// Offset and one scale: hard iron only.
    Sphere,
    /// Offset and a scale per axis.
    Diagonal,
    /// Offset and a full symmetric soft iron.
    Full,
}

impl Stage {
    /// Every stage, simplest first.
    pub const ALL: [Stage; 3] = [Stage::Sphere, Stage::Diagonal, Stage::Full];

    /// Parameters of the model, the scale included (4 / 7 / 10).
    pub fn unknowns(self) -> usize {
        match self {
            Stage::Sphere => 4,
            Stage::Diagonal => 7,
            Stage::Full => 10,
        }
    }

    /// The name on the wire and in the state file.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Sphere => "sphere",
            Stage::Diagonal => "diagonal",
            Stage::Full => "full",
        }
    }
}

/// `θ = θ_fixed + B u`, in the order of the regressor `φ`.
pub(super) fn basis_column(j: usize) -> SVector<f64, 10> {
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

pub(super) fn theta_fixed() -> SVector<f64, 10> {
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

#[cfg(test)]
mod tests {
    use super::*;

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
