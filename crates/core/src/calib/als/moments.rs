//! Running sums of every monomial `xᵃ yᵇ zᶜ` with `a + b + c ≤ 4` of the
//! normalised samples: 35 numbers that hold everything a least-squares fit of
//! a quadric (of any of our stages) needs, in O(1) memory.
//!
//! The moment matrix `Ψ = Σ φ φᵀ` of the quadric regressor
//! `φ = [x², y², z², 2xy, 2xz, 2yz, 2x, 2y, 2z, 1]` is read straight from the
//! sums. Its noise-corrected form (adjusted least squares, Kukush, Markovsky
//! & Van Huffel) replaces each power of a noisy coordinate by its unbiased
//! estimate given the noise variance σ² of that axis (Hermite polynomials:
//! `x² → x² - σ²`, `x³ → x³ - 3σ²x`, `x⁴ → x⁴ - 6σ²x² + 3σ⁴`); noise being
//! independent between axes, mixed monomials take the product. Its
//! expectation is then the moment matrix of the noise-free samples, which a
//! true ellipsoid annihilates: the fit is consistent where the plain one is
//! biased.

use nalgebra::{SMatrix, Vector3};

/// 10 × 10 moment matrix of the quadric regressor.
pub type Psi = SMatrix<f64, 10, 10>;

/// Exponents and weight of each regressor entry, in the order of `φ`.
pub const REGRESSOR: [([usize; 3], f64); 10] = [
    ([2, 0, 0], 1.0),
    ([0, 2, 0], 1.0),
    ([0, 0, 2], 1.0),
    ([1, 1, 0], 2.0),
    ([1, 0, 1], 2.0),
    ([0, 1, 1], 2.0),
    ([1, 0, 0], 2.0),
    ([0, 1, 0], 2.0),
    ([0, 0, 1], 2.0),
    ([0, 0, 0], 1.0),
];

/// Weighted sums of every monomial of degree four or less of the learned samples: all the adjusted least squares needs.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Moments {
    /// `s[a][b][c] = Σ w xᵃ yᵇ zᶜ` for `a + b + c ≤ 4` (others stay 0).
    s: [[[f64; 5]; 5]; 5],
    /// Total weight of the samples (their count without forgetting).
    pub weight: f64,
}

impl Default for Moments {
    fn default() -> Moments {
        Moments {
            s: [[[0.0; 5]; 5]; 5],
            weight: 0.0,
        }
    }
}

/// Coefficients of the unbiased estimator of `x^k` as a polynomial in the
/// noisy `x`: `t_k(x) = Σ_j c[k][j] x^j`.
fn hermite(var: f64) -> [[f64; 5]; 5] {
    [
        [1.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0, 0.0],
        [-var, 0.0, 1.0, 0.0, 0.0],
        [0.0, -3.0 * var, 0.0, 1.0, 0.0],
        [3.0 * var * var, 0.0, -6.0 * var, 0.0, 1.0],
    ]
}

impl Moments {
    /// The mean squared norm of the samples, `None` before any.
    pub fn mean_square_norm(&self) -> Option<f64> {
        let sq = self.s[2][0][0] + self.s[0][2][0] + self.s[0][0][2];
        (self.weight > 0.0)
            .then(|| sq / self.weight)
            .filter(|m| m.is_finite() && *m > 0.0)
    }

    /// Adds one normalised sample with weight 1, after multiplying what was
    /// there by `keep` (1 = no forgetting).
    pub fn add(&mut self, h: &Vector3<f64>, keep: f64) {
        let pw = |v: f64| [1.0, v, v * v, v * v * v, v * v * v * v];
        let (px, py, pz) = (pw(h.x), pw(h.y), pw(h.z));
        for (a, xa) in px.iter().enumerate() {
            for (b, yb) in py.iter().enumerate().take(5 - a) {
                let xy = xa * yb;
                for (c, zc) in pz.iter().enumerate().take(5 - a - b) {
                    let s = &mut self.s[a][b][c];
                    *s = *s * keep + xy * zc;
                }
            }
        }
        self.weight = self.weight * keep + 1.0;
    }

    /// `Σ w xᵃ yᵇ zᶜ` with each coordinate's powers replaced by their
    /// unbiased estimates for noise variances `var` (0 = the raw sum).
    pub fn moment(&self, e: [usize; 3], var: &[f64; 3]) -> f64 {
        let h = [hermite(var[0]), hermite(var[1]), hermite(var[2])];
        self.moment_with(e, &h)
    }

    /// [`Moments::moment`] with the three axes' Hermite tables given.
    fn moment_with(&self, e: [usize; 3], h: &[[[f64; 5]; 5]; 3]) -> f64 {
        let mut m = 0.0;
        for (j, cj) in h[0][e[0]].iter().enumerate().take(e[0] + 1) {
            if *cj == 0.0 {
                continue;
            }
            for (k, ck) in h[1][e[1]].iter().enumerate().take(e[1] + 1) {
                if *ck == 0.0 {
                    continue;
                }
                for (l, cl) in h[2][e[2]].iter().enumerate().take(e[2] + 1) {
                    if *cl != 0.0 {
                        m += cj * ck * cl * self.s[j][k][l];
                    }
                }
            }
        }
        m
    }

    /// `Ψ` with every moment corrected for the per-axis noise variances.
    /// Each of the 35 monomials is corrected once, though up to three
    /// entries of `Ψ` share it.
    pub fn psi(&self, var: &[f64; 3]) -> Psi {
        if var.iter().all(|&v| v == 0.0) {
            return self.psi_raw();
        }
        let h = [hermite(var[0]), hermite(var[1]), hermite(var[2])];
        let mut corrected = [[[None::<f64>; 5]; 5]; 5];
        let mut psi = Psi::zeros();
        for (p, (ep, wp)) in REGRESSOR.iter().enumerate() {
            for (q, (eq, wq)) in REGRESSOR.iter().enumerate().skip(p) {
                let e = [ep[0] + eq[0], ep[1] + eq[1], ep[2] + eq[2]];
                let slot = &mut corrected[e[0]][e[1]][e[2]];
                let m = *slot.get_or_insert_with(|| self.moment_with(e, &h));
                let v = wp * wq * m;
                psi[(p, q)] = v;
                psi[(q, p)] = v;
            }
        }
        psi
    }

    /// `Ψ` of the sums as they are: what [`Moments::psi`] computes for no
    /// noise (every Hermite coefficient but the leading one is zero and
    /// skipped, which leaves `0 + sum`), without the tables.
    fn psi_raw(&self) -> Psi {
        let mut psi = Psi::zeros();
        for (p, (ep, wp)) in REGRESSOR.iter().enumerate() {
            for (q, (eq, wq)) in REGRESSOR.iter().enumerate().skip(p) {
                let m = 0.0 + self.s[ep[0] + eq[0]][ep[1] + eq[1]][ep[2] + eq[2]];
                let v = wp * wq * m;
                psi[(p, q)] = v;
                psi[(q, p)] = v;
            }
        }
        psi
    }

    /// Whether every sum is finite.
    pub fn is_finite(&self) -> bool {
        self.weight.is_finite() && self.s.iter().flatten().flatten().all(|v| v.is_finite())
    }
}

/// The regressor `φ` of one normalised sample.
pub fn regressor(h: &Vector3<f64>) -> SMatrix<f64, 10, 1> {
    let mut phi = SMatrix::<f64, 10, 1>::zeros();
    for (i, (e, w)) in REGRESSOR.iter().enumerate() {
        phi[i] = w * h.x.powi(e[0] as i32) * h.y.powi(e[1] as i32) * h.z.powi(e[2] as i32);
    }
    phi
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    #[test]
    fn raw_psi_is_the_sum_of_outer_products() {
        let mut m = Moments::default();
        let mut direct = Psi::zeros();
        let mut rng = Rng::new(3);
        for _ in 0..200 {
            let h = Vector3::new(rng.normal(), rng.normal(), rng.normal());
            m.add(&h, 1.0);
            let phi = regressor(&h);
            direct += phi * phi.transpose();
        }
        let psi = m.psi(&[0.0; 3]);
        assert!((psi - direct).norm() / direct.norm() < 1e-12);
        assert_eq!(m.weight, 200.0);
    }

    #[test]
    fn the_mean_square_norm_is_that_of_the_samples_added() {
        let mut m = Moments::default();
        assert_eq!(m.mean_square_norm(), None);
        m.add(&Vector3::new(1.0, 0.0, 0.0), 1.0);
        m.add(&Vector3::new(0.0, 2.0, 2.0), 1.0);
        let ms = m.mean_square_norm().unwrap();
        assert!((ms - 4.5).abs() < 1e-12, "{ms}");
    }

    #[test]
    fn corrected_moments_remove_the_noise_on_average() {
        // The same noise-free points, observed many times with noise: the
        // corrected Ψ per sample approaches the noise-free Ψ, the raw one
        // does not.
        let pts: Vec<Vector3<f64>> = (0..50)
            .map(|i| {
                let a = i as f64 * 0.7;
                Vector3::new(0.3 + a.cos(), -0.1 + a.sin() * 0.9, 0.2 + (a * 0.37).sin())
            })
            .collect();
        let mut clean = Moments::default();
        for p in &pts {
            clean.add(p, 1.0);
        }
        let sigma = 0.05;
        let mut noisy = Moments::default();
        let mut rng = Rng::new(11);
        let reps = 4000;
        for _ in 0..reps {
            for p in &pts {
                let n = Vector3::new(rng.normal(), rng.normal(), rng.normal()) * sigma;
                noisy.add(&(p + n), 1.0);
            }
        }
        let truth = clean.psi(&[0.0; 3]);
        let var = [sigma * sigma; 3];
        let corrected = noisy.psi(&var) / reps as f64;
        let raw = noisy.psi(&[0.0; 3]) / reps as f64;
        let err_c = (corrected - truth).norm() / truth.norm();
        let err_r = (raw - truth).norm() / truth.norm();
        assert!(err_c < 2e-3, "corrected {err_c}");
        assert!(err_r > 5.0 * err_c, "raw {err_r} vs corrected {err_c}");
    }

    #[test]
    fn the_raw_psi_is_the_corrected_one_for_no_noise_to_the_bit() {
        let mut m = Moments::default();
        let mut rng = Rng::new(7);
        for _ in 0..100 {
            let h = Vector3::new(rng.normal(), rng.normal(), rng.normal());
            m.add(&h, 0.999);
        }
        let h = [hermite(0.0), hermite(0.0), hermite(0.0)];
        let raw = m.psi(&[0.0; 3]);
        for (p, (ep, wp)) in REGRESSOR.iter().enumerate() {
            for (q, (eq, wq)) in REGRESSOR.iter().enumerate() {
                let e = [ep[0] + eq[0], ep[1] + eq[1], ep[2] + eq[2]];
                let want = wp * wq * m.moment_with(e, &h);
                assert_eq!(raw[(p, q)].to_bits(), want.to_bits(), "{p} {q}");
            }
        }
    }

    #[test]
    fn forgetting_weights_old_samples_down() {
        let mut m = Moments::default();
        m.add(&Vector3::new(1.0, 0.0, 0.0), 1.0);
        m.add(&Vector3::new(2.0, 0.0, 0.0), 0.5);
        assert_eq!(m.weight, 1.5);
        assert_eq!(m.moment([1, 0, 0], &[0.0; 3]), 0.5 + 2.0);
    }
}
