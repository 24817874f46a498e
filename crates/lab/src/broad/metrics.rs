//! The BROAD benchmark's error metrics, as its README states them.
//!
//! With `q` the estimate and `q_ref` the reference, both body → ENU as (w, x, y, z),
//! the earth-frame error is `d = q ⊗ q_ref⁻¹` (normalised). Then
//! - heading error `= 2·atan(|d_z / d_w|)` (rotation about the vertical),
//! - inclination error `= 2·acos(√(d_w² + d_z²))` (the rest: tilt),
//!
//! each as an RMS in degrees over the samples with `movement = 1` and a reference.
//!
//! Only `std` is used, so this module can be copied as is.

/// A quaternion (w, x, y, z).
pub type Quat = [f64; 4];

/// Hamilton product `a ⊗ b`.
pub fn quat_mul(a: &Quat, b: &Quat) -> Quat {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}

/// Conjugate, the inverse of a unit quaternion.
pub fn quat_conj(q: &Quat) -> Quat {
    [q[0], -q[1], -q[2], -q[3]]
}

/// `q / |q|`.
pub fn quat_normalize(q: &Quat) -> Quat {
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    [q[0] / n, q[1] / n, q[2] / n, q[3] / n]
}

/// The earth-frame error quaternion `d = q ⊗ q_ref⁻¹`, normalised.
///
/// `q_ref⁻¹` is taken as `conj(q_ref) / |q_ref|²`; since `d` is normalised
/// afterwards, the conjugate suffices.
pub fn error_quat(q: &Quat, q_ref: &Quat) -> Quat {
    quat_normalize(&quat_mul(q, &quat_conj(q_ref)))
}

/// Heading error of an error quaternion `d`, in radians: `2·atan(|d_z / d_w|)`.
pub fn heading_error_rad(d: &Quat) -> f64 {
    2.0 * (d[3] / d[0]).abs().atan()
}

/// Signed heading error of an error quaternion `d`, in radians: the
/// estimate's heading minus the reference's, clockwise positive
/// (`-2·atan(d_z / d_w)`, since `d_z > 0` turns the estimate anticlockwise
/// about ENU's up).
pub fn heading_error_signed_rad(d: &Quat) -> f64 {
    -2.0 * (d[3] / d[0]).atan()
}

/// Inclination error of an error quaternion `d`, in radians: `2·acos(√(d_w² + d_z²))`.
///
/// The square root is clamped to 1 against rounding.
pub fn inclination_error_rad(d: &Quat) -> f64 {
    2.0 * (d[0] * d[0] + d[3] * d[3]).sqrt().min(1.0).acos()
}

/// The metrics of one trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialMetrics {
    /// RMS heading error in degrees over the evaluated samples (NaN if there are none).
    pub heading_rmse_deg: f64,
    /// RMS inclination error in degrees over the evaluated samples (NaN if there are none).
    pub inclination_rmse_deg: f64,
    /// Mean signed heading error in degrees (the estimate's heading minus
    /// the reference's, clockwise positive): the part of the RMS that is a
    /// constant offset (NaN if there are no samples).
    pub heading_bias_deg: f64,
    /// Standard deviation of the signed heading error about its mean, in
    /// degrees: `heading_rmse_deg² = heading_bias_deg² + heading_spread_deg²`.
    pub heading_spread_deg: f64,
    /// Samples with `movement = 1`.
    pub n_movement: usize,
    /// Samples with `movement = 1` and a reference: the samples that should count.
    pub n_movement_ref: usize,
    /// Of those, the samples that also have an estimate: the samples the RMS is over.
    pub n_evaluated: usize,
}

impl TrialMetrics {
    /// Share (0..1) of the movement samples with a reference that have no estimate
    /// and so are left out of the RMS (0 if there are no such samples).
    pub fn missing_share(&self) -> f64 {
        if self.n_movement_ref == 0 {
            0.0
        } else {
            (self.n_movement_ref - self.n_evaluated) as f64 / self.n_movement_ref as f64
        }
    }
}

/// Computes BROAD's metrics for one trial.
///
/// `est[i]` is the estimate at sample `i` (`None`, or a quaternion with a non-finite
/// component, means no estimate); `ref_q[i]` the reference (`None` where it is missing);
/// `movement[i]` whether the sample is in the movement phase. The slices must have the
/// same length.
///
/// # Panics
/// If the lengths differ.
pub fn evaluate(est: &[Option<Quat>], ref_q: &[Option<Quat>], movement: &[bool]) -> TrialMetrics {
    assert_eq!(
        est.len(),
        ref_q.len(),
        "estimate and reference lengths differ"
    );
    assert_eq!(
        est.len(),
        movement.len(),
        "estimate and movement lengths differ"
    );
    let (mut n_movement, mut n_movement_ref, mut n_evaluated) = (0usize, 0usize, 0usize);
    let (mut sum_h, mut sum_i, mut sum_signed) = (0.0f64, 0.0f64, 0.0f64);
    for ((e, r), &m) in est.iter().zip(ref_q).zip(movement) {
        if !m {
            continue;
        }
        n_movement += 1;
        let Some(r) = r else { continue };
        n_movement_ref += 1;
        let Some(q) = e.filter(|q| q.iter().all(|x| x.is_finite())) else {
            continue;
        };
        n_evaluated += 1;
        let d = error_quat(&q, r);
        // the unsigned error is its size: one arctangent for both
        let h = heading_error_signed_rad(&d);
        sum_h += h * h;
        sum_signed += h;
        sum_i += inclination_error_rad(&d).powi(2);
    }
    let rms = |s: f64| {
        if n_evaluated == 0 {
            f64::NAN
        } else {
            (s / n_evaluated as f64).sqrt().to_degrees()
        }
    };
    let bias_rad = sum_signed / n_evaluated as f64;
    let heading_rmse_deg = rms(sum_h);
    // NaN without samples (`f64::max` would turn it into 0)
    let spread_rad = if n_evaluated == 0 {
        f64::NAN
    } else {
        (heading_rmse_deg.to_radians().powi(2) - bias_rad * bias_rad)
            .max(0.0)
            .sqrt()
    };
    TrialMetrics {
        heading_rmse_deg,
        inclination_rmse_deg: rms(sum_i),
        heading_bias_deg: bias_rad.to_degrees(),
        heading_spread_deg: spread_rad.to_degrees(),
        n_movement,
        n_movement_ref,
        n_evaluated,
    }
}

/// Mean over trials of (heading RMSE, inclination RMSE), in degrees: BROAD's summary.
pub fn mean_rmse(metrics: &[TrialMetrics]) -> (f64, f64) {
    let n = metrics.len() as f64;
    let h = metrics.iter().map(|m| m.heading_rmse_deg).sum::<f64>() / n;
    let i = metrics.iter().map(|m| m.inclination_rmse_deg).sum::<f64>() / n;
    (h, i)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis_angle(axis: [f64; 3], angle_deg: f64) -> Quat {
        let h = angle_deg.to_radians() / 2.0;
        [
            h.cos(),
            axis[0] * h.sin(),
            axis[1] * h.sin(),
            axis[2] * h.sin(),
        ]
    }

    #[test]
    fn pure_heading_and_pure_tilt() {
        let r = quat_normalize(&[0.9, 0.1, -0.3, 0.2]);
        // error applied in the earth frame: q = e ⊗ q_ref
        let q = quat_mul(&axis_angle([0.0, 0.0, 1.0], 10.0), &r);
        let d = error_quat(&q, &r);
        assert!((heading_error_rad(&d).to_degrees() - 10.0).abs() < 1e-9);
        assert!(inclination_error_rad(&d).to_degrees() < 1e-6);
        let q = quat_mul(&axis_angle([1.0, 0.0, 0.0], 5.0), &r);
        let d = error_quat(&q, &r);
        assert!(heading_error_rad(&d).to_degrees() < 1e-9);
        assert!((inclination_error_rad(&d).to_degrees() - 5.0).abs() < 1e-6);
        // sign of the quaternion does not matter
        let neg = [-q[0], -q[1], -q[2], -q[3]];
        let d = error_quat(&neg, &r);
        assert!((inclination_error_rad(&d).to_degrees() - 5.0).abs() < 1e-6);
    }

    #[test]
    fn rms_skips_rest_missing_reference_and_missing_estimate() {
        let id = [1.0, 0.0, 0.0, 0.0];
        let h10 = axis_angle([0.0, 0.0, 1.0], 10.0);
        let est = vec![Some(h10), Some(h10), None, Some(h10), Some(id)];
        let refq = vec![Some(id), None, Some(id), Some(id), Some(id)];
        let mov = vec![false, true, true, true, true];
        let m = evaluate(&est, &refq, &mov);
        assert_eq!((m.n_movement, m.n_movement_ref, m.n_evaluated), (4, 3, 2));
        assert!((m.missing_share() - 1.0 / 3.0).abs() < 1e-12);
        assert!((m.heading_rmse_deg - (100.0f64 / 2.0).sqrt()).abs() < 1e-9);
        assert!(m.inclination_rmse_deg.abs() < 1e-6);
        // errors −10° and 0°: a bias of −5° with 5° either side of it
        assert!((m.heading_bias_deg + 5.0).abs() < 1e-9);
        assert!((m.heading_spread_deg - 5.0).abs() < 1e-9);
    }

    #[test]
    fn signed_heading_is_clockwise_positive() {
        let r = quat_normalize(&[0.9, 0.1, -0.3, 0.2]);
        // turned 10° anticlockwise about ENU's up: its heading is 10° less
        let q = quat_mul(&axis_angle([0.0, 0.0, 1.0], 10.0), &r);
        let d = error_quat(&q, &r);
        assert!((heading_error_signed_rad(&d).to_degrees() + 10.0).abs() < 1e-9);
        let q = quat_mul(&axis_angle([0.0, 0.0, 1.0], -7.0), &r);
        let d = error_quat(&q, &r);
        assert!((heading_error_signed_rad(&d).to_degrees() - 7.0).abs() < 1e-9);
        let m = evaluate(&[Some(q), Some(q)], &[Some(r), Some(r)], &[true, true]);
        assert!((m.heading_bias_deg - 7.0).abs() < 1e-9);
        assert!(m.heading_spread_deg < 1e-6);
    }
}
