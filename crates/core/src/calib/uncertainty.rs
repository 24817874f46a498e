//! How far the heading could be off because the calibration is uncertain.
//!
//! The heading is measured on probe readings: the current field turned
//! about "up" to eight headings, with "up" the current one and the current
//! one tilted by 10° four ways (the vehicle at about its present tilt,
//! facing every way; a bump within the next second must not find a hidden
//! error), and the worst probe is reported.
//!
//! [`heading_sigma_of`] propagates the parameter covariance to each probe's
//! heading to first order, `σ² = J Σ Jᵀ`, with `J` the heading's exact
//! derivative by the nine parameters (through the centre, the quadric's
//! scale and the derivative of the matrix square root).
//! [`heading_sigma_probed_deg`], the reference it is checked against, pushes
//! the parameters one standard deviation both ways along each principal
//! direction of the covariance and takes central differences of the
//! headings (18 calibrations and 720 headings a call: 283,000 instructions
//! against 60,000, callgrind).
//! Over `bench accuracy` and BROAD they agree within 1.2 % below 3° (0.6 %
//! between 1.2° and 1.8°, where the `N` rule is decided) and
//! within 10 % up to 10°; beyond, where a one-σ step is no longer small,
//! the probes see the curvature and the ±1σ quadrics may not be
//! ellipsoids (the reference then says infinity).

use super::als::params::{quadric, U};
use super::ellipsoid::Centred;
use super::Calibration;
use crate::geometry::{angle_diff_deg, heading_deg};
use nalgebra::DMatrix;
use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

/// Tilt of the extra probes, radians.
const PROBE_TILT_RAD: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// The heading σ (degrees) that parameters `u` with covariance `cov` imply,
/// for a vehicle whose accelerometer reads `up` and whose field (body,
/// output units) is `b`, by central differences. Infinity when a one-σ
/// change of the parameters is no ellipsoid at all. The reference the
/// tests hold [`heading_sigma_of`] to.
#[cfg(test)]
pub fn heading_sigma_probed_deg(
    u: &U,
    cov: &DMatrix<f64>,
    scale: f64,
    field: f64,
    up: &Vector3<f64>,
    b: &Vector3<f64>,
) -> f64 {
    let Ok(nominal) = quadric(u).to_calibration(scale, field) else {
        return f64::INFINITY;
    };
    let Some(probes) = probes(&nominal, up, b) else {
        return f64::INFINITY;
    };
    // One standard deviation along each principal direction.
    let eig = cov.clone().symmetric_eigen();
    if eig.eigenvalues.iter().any(|l| !l.is_finite()) {
        return f64::INFINITY;
    }
    let n = eig.eigenvalues.len();
    let l = nalgebra::DMatrix::from_fn(n, n, |i, j| {
        eig.eigenvectors[(i, j)] * eig.eigenvalues[j].max(0.0).sqrt()
    });
    let mut var = vec![0.0; probes.len()];
    for j in 0..n {
        let mut plus = *u;
        let mut minus = *u;
        for i in 0..n {
            plus[i] += l[(i, j)];
            minus[i] -= l[(i, j)];
        }
        let (Ok(cp), Ok(cm)) = (
            quadric(&plus).to_calibration(scale, field),
            quadric(&minus).to_calibration(scale, field),
        ) else {
            return f64::INFINITY;
        };
        for (k, (u, h)) in probes.iter().enumerate() {
            match (heading_deg(u, &cp.apply(h)), heading_deg(u, &cm.apply(h))) {
                (Some((hp, _)), Some((hm, _))) => {
                    let d = angle_diff_deg(hp, hm) / 2.0;
                    var[k] += d * d;
                }
                _ => return f64::INFINITY,
            }
        }
    }
    var.iter().copied().fold(0.0, f64::max).sqrt()
}

/// How far (degrees, the worst probe) the heading `other` gives differs
/// from the one `fit` gives, on the probe readings of `fit` around the
/// vehicle's "up" and field `b` (body, output units, as `fit` calibrates
/// it). Infinity where a probe has no heading.
pub fn heading_difference_deg(
    fit: &Calibration,
    other: &Calibration,
    up: &Vector3<f64>,
    b: &Vector3<f64>,
) -> f64 {
    let Some(probes) = probes(fit, up, b) else {
        return f64::INFINITY;
    };
    probes.iter().fold(0.0, |worst: f64, (u, h)| {
        match (
            heading_deg(u, &fit.apply(h)),
            heading_deg(u, &other.apply(h)),
        ) {
            (Some((a, _)), Some((b, _))) => worst.max(angle_diff_deg(a, b).abs()),
            _ => f64::INFINITY,
        }
    })
}

/// The probe readings (raw counts) with their "up" (normalised): the field
/// `b` turned about "up" to eight headings, with "up" the current one and
/// the current one tilted by 10° four ways. `None` for a degenerate "up"
/// or a calibration that cannot be undone.
fn probes(
    nominal: &Calibration,
    up: &Vector3<f64>,
    b: &Vector3<f64>,
) -> Option<Vec<(Vector3<f64>, Vector3<f64>)>> {
    let up = Unit::try_new(*up, 1e-9)?;
    let mut probes: Vec<(Vector3<f64>, Vector3<f64>)> = Vec::with_capacity(40);
    let side = up
        .cross(&Vector3::x())
        .try_normalize(1e-6)
        .unwrap_or_else(|| up.cross(&Vector3::y()).normalize());
    let fwd = up.cross(&side);
    // `Calibration::unapply` of each probe, the matrix inverted once
    let m_inv = nominal.m.try_inverse()?;
    let tilts = [None, Some(side), Some(-side), Some(fwd), Some(-fwd)];
    let (tilt_sin, tilt_cos) = PROBE_TILT_RAD.sin_cos();
    // heading 0 is no turn (as `from_axis_angle` has it)
    let turns: [Option<(f64, f64)>; 8] =
        std::array::from_fn(|k| (k > 0).then(|| eighth(k).sin_cos()));
    for axis in tilts {
        let tilt = match axis {
            Some(a) => about(&Unit::new_normalize(a), tilt_sin, tilt_cos),
            None => Rotation3::identity(),
        };
        let u = tilt * up.into_inner();
        let Some(u_axis) = Unit::try_new(u, 1e-9) else {
            continue;
        };
        // the probe's "up" as `heading_deg` normalises it
        let u_n = u.try_normalize(1e-9)?;
        let tilted = tilt * b;
        for sc in &turns {
            let r = match sc {
                Some((sin, cos)) => about(&u_axis, *sin, *cos),
                None => Rotation3::identity(),
            };
            // the field keeps its angle to "up": tilt it with the vehicle
            probes.push((u_n, m_inv * (r * tilted) + nominal.h0));
        }
    }
    Some(probes)
}

/// The change of a quadric's `A`, `b` and `c`.
type Step = (Matrix3<f64>, Vector3<f64>, f64);

/// How the quadric's `A`, `b` and `c` change per unit of each parameter
/// (the quadric is affine in them): the same for every solve.
fn unit_steps() -> &'static [Step; 9] {
    static STEPS: std::sync::OnceLock<[Step; 9]> = std::sync::OnceLock::new();
    STEPS.get_or_init(|| {
        let q0 = quadric(&U::zeros());
        std::array::from_fn(|j| {
            let mut e = U::zeros();
            e[j] = 1.0;
            let qj = quadric(&e);
            (qj.a - q0.a, qj.b - q0.b, qj.c - q0.c)
        })
    })
}

/// The `k`-th of the eight headings the probes are turned to, radians.
fn eighth(k: usize) -> f64 {
    k as f64 * std::f64::consts::FRAC_PI_4
}

/// `Rotation3::from_axis_angle(axis, θ)` for a nonzero `θ` given by its
/// sine and cosine: the same products in the same order (so the same bits),
/// the sine and cosine computed once per heading rather than per tilt.
fn about(axis: &Unit<Vector3<f64>>, sin: f64, cos: f64) -> Rotation3<f64> {
    let (ux, uy, uz) = (axis.x, axis.y, axis.z);
    let (sqx, sqy, sqz) = (ux * ux, uy * uy, uz * uz);
    let one_m_cos = 1.0 - cos;
    Rotation3::from_matrix_unchecked(Matrix3::new(
        sqx + (1.0 - sqx) * cos,
        ux * uy * one_m_cos - uz * sin,
        ux * uz * one_m_cos + uy * sin,
        ux * uy * one_m_cos + uz * sin,
        sqy + (1.0 - sqy) * cos,
        uy * uz * one_m_cos - ux * sin,
        ux * uz * one_m_cos - uy * sin,
        uy * uz * one_m_cos + ux * sin,
        sqz + (1.0 - sqz) * cos,
    ))
}

/// The heading σ (degrees) that parameters with covariance `cov` (9×9)
/// imply, for a vehicle whose accelerometer reads `up` and whose field
/// (body, output units) is `b`, to first order: `σ² = J Σ Jᵀ` per probe.
/// The parameters are given as their quadric's quadratic part `a` and its
/// ellipsoid `c`, which the caller took apart for the calibration too. One
/// eigen-decomposition of a 3×3 matrix. Infinity when the covariance is
/// not finite.
#[allow(clippy::too_many_arguments)]
pub fn heading_sigma_of(
    a: &Matrix3<f64>,
    c: &Centred,
    cov: &DMatrix<f64>,
    scale: f64,
    field: f64,
    up: &Vector3<f64>,
    b: &Vector3<f64>,
) -> f64 {
    if cov.nrows() != 9 || cov.ncols() != 9 || !cov.iter().all(|v| v.is_finite()) {
        return f64::INFINITY;
    }
    let Ok(nominal) = c.calibration(scale, field) else {
        return f64::INFINITY;
    };
    let a_inv = c.chol.inverse();
    let (a, h0, denom) = (*a, c.h0, c.denom);
    let (v, root, s) = (c.eigenvectors, c.root_eigenvalues, c.root);
    // d(centre) and d(square root) along each parameter
    let mut d_s = [Matrix3::zeros(); 9];
    let mut d_h0 = [Vector3::zeros(); 9];
    for (j, (da, db, dc)) in unit_steps().iter().enumerate() {
        let dh0 = -(a_inv * (da * h0 + db));
        let dden =
            2.0 * (h0.transpose() * a * dh0)[(0, 0)] + (h0.transpose() * da * h0)[(0, 0)] - dc;
        let dk = da / denom - a * (dden / (denom * denom));
        // S² = K: in K's eigenbasis dS_ij = dK_ij / (√λi + √λj)
        let dkp = v.transpose() * dk * v;
        let dsp = Matrix3::from_fn(|r, c| dkp[(r, c)] / (root[r] + root[c]));
        d_s[j] = v * dsp * v.transpose();
        d_h0[j] = dh0;
    }
    let Some(probes) = probes(&nominal, up, b) else {
        return f64::INFINITY;
    };
    // the parts of each parameter's derivative no probe changes
    let s_dh0 = d_h0.map(|d| s * d);
    let cov: [[f64; 9]; 9] = std::array::from_fn(|r| std::array::from_fn(|c| cov[(r, c)]));
    let mut worst: f64 = 0.0;
    for (up, h) in &probes {
        let x = h / scale - h0;
        let body = s * x * field;
        let east = body.cross(up);
        let north = up.cross(&east);
        let den = east.x * east.x + north.x * north.x;
        if !(den > 0.0) {
            return f64::INFINITY;
        }
        let mut jac = [0.0; 9];
        for j in 0..9 {
            let d_body = (d_s[j] * x - s_dh0[j]) * field;
            let d_east = d_body.cross(up);
            let d_north = up.cross(&d_east);
            jac[j] = (north.x * d_east.x - east.x * d_north.x) / den;
        }
        let mut var = 0.0;
        for r in 0..9 {
            let row: f64 = (0..9).map(|c| cov[r][c] * jac[c]).sum();
            var += jac[r] * row;
        }
        worst = worst.max(var);
    }
    worst.max(0.0).sqrt().to_degrees()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// [`heading_sigma_of`] from the parameters `u` themselves; infinity
    /// when `u` is no ellipsoid.
    fn heading_sigma_deg(
        u: &U,
        cov: &DMatrix<f64>,
        scale: f64,
        field: f64,
        up: &Vector3<f64>,
        b: &Vector3<f64>,
    ) -> f64 {
        let q = quadric(u);
        match q.centred() {
            Ok(c) => heading_sigma_of(&q.a, &c, cov, scale, field, up, b),
            Err(_) => f64::INFINITY,
        }
    }

    /// A fit's parameters and a covariance of size `sd` (normalised units),
    /// correlated at random.
    fn case(rng: &mut Rng, sd: f64) -> (U, DMatrix<f64>) {
        let mut u = U::zeros();
        for j in 0..5 {
            u[j] = 0.1 * (rng.uniform() - 0.5);
        }
        for j in 5..8 {
            u[j] = rng.uniform() - 0.5;
        }
        u[8] = -1.0 + (u[5] * u[5] + u[6] * u[6] + u[7] * u[7]);
        let l = DMatrix::from_fn(9, 9, |_, _| sd * rng.normal());
        (u, &l * l.transpose() / 9.0)
    }

    #[test]
    fn the_jacobian_agrees_with_the_probes_where_steps_are_small() {
        let mut rng = Rng::new(3);
        let mut worst: f64 = 0.0;
        for k in 0..200 {
            let (u, cov) = case(&mut rng, 1e-4 * f64::from(1 + k % 20));
            let up = Vector3::new(rng.normal() * 0.2, rng.normal() * 0.2, 1.0);
            let b = Vector3::new(0.3, 0.5 * rng.uniform(), -0.8);
            let (scale, field) = (800.0, 50.0);
            let probed = heading_sigma_probed_deg(&u, &cov, scale, field, &up, &b);
            let jac = heading_sigma_deg(&u, &cov, scale, field, &up, &b);
            assert!(probed.is_finite() && probed > 0.0, "{probed}");
            if probed < 3.0 {
                worst = worst.max((jac / probed - 1.0).abs());
            }
        }
        assert!(worst < 0.01, "{worst}");
    }

    #[test]
    fn the_probes_turns_are_nalgebras_to_the_bit() {
        let mut rng = Rng::new(5);
        for _ in 0..500 {
            let v = Vector3::new(rng.normal(), rng.normal(), rng.normal());
            let axis = Unit::new_normalize(v);
            let angles = (1..8).map(eighth).chain([PROBE_TILT_RAD]);
            for (k, angle) in angles.enumerate() {
                let (sin, cos) = angle.sin_cos();
                let want = Rotation3::from_axis_angle(&axis, angle);
                let got = about(&axis, sin, cos);
                assert!(
                    want.matrix()
                        .iter()
                        .zip(got.matrix().iter())
                        .all(|(a, b)| a.to_bits() == b.to_bits()),
                    "{axis:?} {k}"
                );
            }
        }
    }

    #[test]
    fn no_ellipsoid_or_no_covariance_is_infinite() {
        let mut rng = Rng::new(4);
        let (mut u, cov) = case(&mut rng, 1e-3);
        let (up, b) = (Vector3::z(), Vector3::new(0.3, 0.1, -0.8));
        let mut bad = cov.clone();
        bad[(0, 0)] = f64::NAN;
        assert_eq!(
            heading_sigma_deg(&u, &bad, 1.0, 1.0, &up, &b),
            f64::INFINITY
        );
        u[0] = 5.0; // A no longer positive definite
        assert_eq!(
            heading_sigma_deg(&u, &cov, 1.0, 1.0, &up, &b),
            f64::INFINITY
        );
    }
}
