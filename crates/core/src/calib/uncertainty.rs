//! How far the heading could be off because the calibration is uncertain.
//!
//! Linearised propagation by central differences: for each principal
//! direction of the parameter covariance (eigenvectors scaled by the square
//! root of their eigenvalue: one standard deviation each) the parameters are
//! pushed both ways, and the heading change is measured on probe readings:
//! the current field turned about "up" to eight headings, with "up" the
//! current one and the current one tilted by 10° four ways (the vehicle at
//! about its present tilt, facing every way; a bump within the next second
//! must not find a hidden error). The standard deviation is the root sum of
//! squares over directions, and the worst probe is reported. Cheap enough to
//! run once a second; it needs no derivative of the matrix square root.

use super::als::params::{quadric, U};
use super::Calibration;
use crate::geometry::angle_diff_deg;
use nalgebra::DMatrix;
use nalgebra::{Rotation3, Unit, Vector3};

/// Tilt of the extra probes, radians.
const PROBE_TILT_RAD: f64 = 10.0 * std::f64::consts::PI / 180.0;

/// The heading σ (degrees) that parameters `u` with covariance `cov` imply,
/// for a vehicle whose accelerometer reads `up` and whose field (body,
/// output units) is `b`. Infinity when a one-σ change of the parameters is
/// no ellipsoid at all.
pub fn heading_sigma_deg(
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
            match (heading_of(u, &cp.apply(h)), heading_of(u, &cm.apply(h))) {
                (Some(hp), Some(hm)) => {
                    let d = angle_diff_deg(hp, hm) / 2.0;
                    var[k] += d * d;
                }
                _ => return f64::INFINITY,
            }
        }
    }
    var.iter().copied().fold(0.0, f64::max).sqrt()
}

/// The probe readings (raw counts) with their "up" (normalised): the field
/// `b` turned about "up" to eight headings, with "up" the current one and
/// the current one tilted by 10° four ways. `None` for a degenerate "up".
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
    let tilts = [None, Some(side), Some(-side), Some(fwd), Some(-fwd)];
    for axis in tilts {
        let tilt = match axis {
            Some(a) => Rotation3::from_axis_angle(&Unit::new_normalize(a), PROBE_TILT_RAD),
            None => Rotation3::identity(),
        };
        let u = tilt * up.into_inner();
        let Some(u_axis) = Unit::try_new(u, 1e-9) else {
            continue;
        };
        // the probe's "up" as `heading_deg` normalises it
        let u_n = u.try_normalize(1e-9)?;
        let tilted = tilt * b;
        for k in 0..8 {
            let r = Rotation3::from_axis_angle(&u_axis, f64::from(k) * std::f64::consts::FRAC_PI_4);
            // the field keeps its angle to "up": tilt it with the vehicle
            if let Some(h) = nominal.unapply(&(r * tilted)) {
                probes.push((u_n, h));
            }
        }
    }
    Some(probes)
}

/// [`crate::geometry::heading_deg`]'s heading, bit for bit, for an `up`
/// already normalised as it normalises it, without the dip.
fn heading_of(up: &Vector3<f64>, mag: &Vector3<f64>) -> Option<f64> {
    let east = mag.cross(up);
    if !(east.norm() > 1e-6 * mag.norm()) {
        return None;
    }
    let north = up.cross(&east);
    let h = east.x.atan2(north.x).to_degrees();
    let heading = if h < 0.0 { h + 360.0 } else { h };
    Some(if heading >= 360.0 { 0.0 } else { heading })
}
