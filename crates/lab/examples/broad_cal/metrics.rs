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
    let (mut sum_h, mut sum_i) = (0.0f64, 0.0f64);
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
        sum_h += heading_error_rad(&d).powi(2);
        sum_i += inclination_error_rad(&d).powi(2);
    }
    let rms = |s: f64| {
        if n_evaluated == 0 {
            f64::NAN
        } else {
            (s / n_evaluated as f64).sqrt().to_degrees()
        }
    };
    TrialMetrics {
        heading_rmse_deg: rms(sum_h),
        inclination_rmse_deg: rms(sum_i),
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
