//! Gyro-aided attitude: a multiplicative extended Kalman filter that knows
//! what a car is.
//!
//! ```text
//! nominal: q (body → east-north-up), gyro bias b, speed v, longitudinal accel a
//! error:   δx = [δθ (3, nav frame), δb (3), δv, δa]
//! propagate with the gyro:  q ← q ⊗ Exp((ω − b) dt),  v ← v + a dt,  a ← a e^(−dt/τ)
//! accelerometer:  f = Rᵀ g_up + [a, v (ω_z − b_z), 0]      (car)   or  Rᵀ g_up (generic)
//! magnetometer:   heading of the calibrated field, levelled with the filter's own tilt
//! still:          ω = b and v = 0 (fast bias learning while parked)
//! ```
//!
//! A car's specific force is gravity plus `dv/dt` along the body and
//! `v · yaw rate` across it; modelling the speed as a slowly varying state,
//! observed from how lateral force follows yaw rate, separates turns from
//! tilt where a generic filter can only distrust the accelerometer. Whatever
//! the model does not explain is weighed down by the innovation test (a
//! bump, a pothole). The magnetometer corrects heading only, so a magnetic
//! disturbance (skipped anyway when the calibrator flags it) never tilts the
//! attitude. Time steps come from sample times, never the clock.

use super::tilt::{heading_deg, roll_pitch_deg, Attitude};
use crate::geometry::angle_diff_deg;
use crate::geometry::{dip_deg, heading_of_deg, pitch_roll_of_deg};
use nalgebra::{Matrix3, Rotation3, SMatrix, SVector, UnitQuaternion, Vector3};

type Mat8 = SMatrix<f64, 8, 8>;
type Vec8 = SVector<f64, 8>;

const G: f64 = 9.806_65;

/// What the vehicle is: how its specific force differs from gravity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Vehicle {
    /// Lateral force = speed × yaw rate, longitudinal = dv/dt.
    Car,
    /// No model: any specific force other than gravity is an error.
    Generic,
}

/// Settings of the gyro-aided EKF.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AhrsConfig {
    /// Which vehicle model the filter assumes.
    pub vehicle: Vehicle,
    /// Gyro white noise per sample, °/s.
    pub gyro_noise_dps: f64,
    /// Gyro bias random walk, °/s per √s.
    pub gyro_bias_walk_dps: f64,
    /// Accelerometer noise plus what the model leaves out, g.
    pub accel_noise_g: f64,
    /// Heading noise of the magnetometer measurement, degrees.
    pub heading_noise_deg: f64,
    /// Longitudinal acceleration: its typical size, m/s².
    pub accel_sd_ms2: f64,
    /// Correlation time of the longitudinal acceleration, s.
    pub accel_tau_s: f64,
}

impl Default for AhrsConfig {
    fn default() -> AhrsConfig {
        AhrsConfig {
            vehicle: Vehicle::Car,
            gyro_noise_dps: 0.1,
            gyro_bias_walk_dps: 0.002,
            accel_noise_g: 0.02,
            heading_noise_deg: 2.0,
            accel_sd_ms2: 1.5,
            accel_tau_s: 3.0,
        }
    }
}

/// One step's inputs.
pub struct Input<'a> {
    /// Seconds since the previous sample.
    pub dt_s: f64,
    /// Angular rate, body axes, °/s.
    pub gyro_dps: &'a Vector3<f64>,
    /// Specific force, body axes, g.
    pub accel_g: &'a Vector3<f64>,
    /// Calibrated field, body axes, if there is a usable one now.
    pub mag: Option<&'a Vector3<f64>>,
    /// Whether that calibration is trusted (`mag_st` "N"). While it is not,
    /// the heading follows the magnetometer without gating: the calibration
    /// is still moving, and the filter must move with it.
    pub mag_trusted: bool,
}

/// Time still before zero-rate updates start, s.
const STILL_S: f64 = 1.0;
/// Innovation χ² per degree of freedom above which a measurement is
/// weighed down in proportion.
const GATE: f64 = 9.0;

/// The gyro-aided multiplicative EKF: attitude, gyro bias and, with the car model, speed and longitudinal acceleration.
#[derive(Clone, Debug)]
pub struct Ahrs {
    cfg: AhrsConfig,
    q: UnitQuaternion<f64>,
    /// `q` as a rotation matrix, once asked for since `q` last changed.
    rot: Option<Matrix3<f64>>,
    bias: Vector3<f64>,
    v: f64,
    a: f64,
    p: Mat8,
    started: bool,
    /// How long the body has been still, s.
    still_s: f64,
    /// Smoothed accelerometer reading (g) and bias-corrected rate (rad/s):
    /// vibration averages out of them, a bump does not.
    smooth_accel: Vector3<f64>,
    smooth_rate: Vector3<f64>,
    /// The previous gyro reading, rad/s (for the mean rate over a step).
    last_gyro: Option<Vector3<f64>>,
    /// Heading rate, °/s clockwise, of the last step.
    rate_dps: f64,
    /// Running estimates of each measurement's noise (adaptive R):
    /// accelerometer per axis, (m/s²)², and heading, rad².
    accel_var: f64,
    heading_var: f64,
    /// How long the magnetometer has disagreed beyond the gate, s.
    disagree_s: f64,
    /// Whether the car model applies to the current sample.
    car_now: bool,
    /// The calibration was trusted at the last heading update (a first
    /// trusted heading that disagrees is taken at once).
    was_trusted: bool,
}

/// cos 30°: beyond this tilt the car model is off.
const CAR_MAX_TILT_COS: f64 = 0.866;

/// A disagreement with the magnetometer lasting this long resets heading, s.
/// A real field strays from the gyro-carried heading by several degrees for
/// seconds at a time (tilt in motion, iron nearby): only a longer one says
/// the filter is wrong.
const HEADING_RESET_S: f64 = 10.0;

/// Weight of a new innovation in the adaptive noise estimates (about 2 s
/// at 50 Hz).
const ADAPT: f64 = 0.01;
/// The adaptive noise may fall to this fraction of the configured one.
const ADAPT_FLOOR: f64 = 0.1;

impl Ahrs {
    /// A filter not yet started (it starts from the first usable sample).
    pub fn new(cfg: AhrsConfig) -> Ahrs {
        Ahrs {
            cfg,
            q: UnitQuaternion::identity(),
            rot: None,
            bias: Vector3::zeros(),
            v: 0.0,
            a: 0.0,
            p: Mat8::identity(),
            started: false,
            still_s: 0.0,
            smooth_accel: Vector3::z(),
            smooth_rate: Vector3::zeros(),
            last_gyro: None,
            rate_dps: 0.0,
            accel_var: (cfg.accel_noise_g * G).powi(2),
            heading_var: cfg.heading_noise_deg.to_radians().powi(2),
            disagree_s: 0.0,
            car_now: cfg.vehicle == Vehicle::Car,
            was_trusted: false,
        }
    }

    /// The gyro bias estimate, °/s.
    pub fn gyro_bias_dps(&self) -> Vector3<f64> {
        self.bias.map(f64::to_degrees)
    }

    /// Starts from a known gyro bias (restored with the calibration).
    pub fn set_gyro_bias_dps(&mut self, b: &Vector3<f64>) {
        if b.iter().all(|v| v.is_finite() && v.abs() < 10.0) {
            self.bias = b.map(f64::to_radians);
            self.p[(3, 3)] = (0.05f64.to_radians()).powi(2);
            self.p[(4, 4)] = self.p[(3, 3)];
            self.p[(5, 5)] = self.p[(3, 3)];
        }
    }

    /// Estimated speed, m/s (car model).
    pub fn speed_ms(&self) -> f64 {
        self.v
    }

    /// The filter's magnetic heading, degrees, once started.
    pub fn mheading_deg(&self) -> Option<f64> {
        self.started
            .then(|| heading_of_deg(&self.q.to_rotation_matrix().into_inner()))
    }

    /// Heading rate, °/s clockwise (negative = turning to port).
    pub fn heading_rate_dps(&self) -> f64 {
        self.rate_dps
    }

    fn start(&mut self, accel_g: &Vector3<f64>, mag: Option<&Vector3<f64>>) -> bool {
        let Some((roll, pitch)) = roll_pitch_deg(accel_g) else {
            return false;
        };
        let heading = mag
            .and_then(|m| heading_deg(accel_g, m))
            .map_or(0.0, |h| h.0);
        self.set_q(from_hpr(heading, pitch, roll));
        let d = |deg: f64| deg.to_radians().powi(2);
        let yaw_var = if mag.is_some() { d(10.0) } else { d(180.0) };
        // A car is taken to start parked (the daemon starts with the
        // ignition): speed 0 ± 1 m/s. If it was moving, the first turn says
        // so (lateral force = speed × yaw rate).
        let diag = [d(3.0), d(3.0), yaw_var, d(0.5), d(0.5), d(0.5), 1.0, 0.25];
        self.p = Mat8::from_diagonal(&Vec8::from_column_slice(&diag));
        self.smooth_accel = *accel_g;
        self.started = true;
        true
    }

    /// One sample through the filter; `None` until it can start.
    pub fn update(&mut self, inp: &Input) -> Option<Attitude> {
        let finite = inp
            .gyro_dps
            .iter()
            .chain(inp.accel_g.iter())
            .all(|v| v.is_finite());
        if !finite {
            return None;
        }
        let first = !self.started;
        if first && !self.start(inp.accel_g, inp.mag) {
            return None;
        }
        self.car_now = self.judge_car();
        // the first sample is where the attitude starts: nothing to propagate
        let dt = if first { 0.0 } else { inp.dt_s.clamp(0.0, 1.0) };
        let w_m = inp.gyro_dps.map(f64::to_radians);
        // the mean rate over the step, not its end point: at 10 Hz and
        // 30°/s that is the difference between 0.1° and 1° per step
        let w_mean = self.last_gyro.map_or(w_m, |p| (p + w_m) * 0.5);
        self.last_gyro = Some(w_m);
        self.propagate(&w_mean, dt);
        let f = inp.accel_g * G;
        self.detect_still(inp, &w_m, dt);
        // A car cruising straight on a smooth road looks still to an IMU:
        // only one the filter is sure has stopped (speed near 0, and known
        // to within ±0.7 m/s) gets the zero-rate update.
        let stopped = !self.car() || (self.v < 0.5 && self.p[(6, 6)] < 0.5);
        if self.still_s >= STILL_S && stopped {
            self.zero_rate(&w_m);
        }
        self.accel_update(&f, &w_m);
        if let Some(m) = inp.mag {
            self.heading_update(m, inp.mag_trusted, dt);
        }
        let r = self.r();
        self.rate_dps = -(r * (w_m - self.bias)).z.to_degrees();
        let (pitch, roll) = pitch_roll_of_deg(&r);
        let up = r.transpose() * Vector3::z();
        let dip = inp.mag.and_then(|m| dip_deg(&up, m));
        Some(Attitude {
            roll_deg: roll,
            pitch_deg: pitch,
            mheading_deg: inp.mag.map(|_| heading_of_deg(&r)),
            dip_deg: dip,
        })
    }

    /// The car model applies: configured, and the body is the right way up
    /// (within 30° of level). Tilted further, whatever it is doing, it is
    /// not driving, and lateral force is not speed × yaw rate. Judged once
    /// a sample (see `update`), not in every step that asks.
    fn set_q(&mut self, q: UnitQuaternion<f64>) {
        self.q = q;
        self.rot = None;
    }

    /// The attitude as a matrix, converted once per change of `q`.
    fn r(&mut self) -> Matrix3<f64> {
        *self
            .rot
            .get_or_insert_with(|| self.q.to_rotation_matrix().into_inner())
    }

    fn car(&self) -> bool {
        self.car_now
    }

    fn judge_car(&mut self) -> bool {
        if self.cfg.vehicle != Vehicle::Car {
            return false;
        }
        let up = self.r().transpose() * Vector3::z();
        up.z > CAR_MAX_TILT_COS
    }

    fn propagate(&mut self, w_m: &Vector3<f64>, dt: f64) {
        let w = w_m - self.bias;
        self.set_q(self.q * UnitQuaternion::from_scaled_axis(w * dt));
        let r = self.r();
        let car = self.car();
        let phi_a = (-dt / self.cfg.accel_tau_s).exp();
        // Φ = I except Φ[θ,b] = -R dt and, for a car, Φ[v,a] = dt and
        // Φ[a,a] = e^(-dt/τ): Φ P Φᵀ applied by blocks, not as 8×8 products
        let rdt = r * dt;
        let mut a = self.p;
        {
            let pb = self.p.fixed_rows::<3>(3).into_owned();
            let mut top = a.fixed_rows_mut::<3>(0);
            top -= rdt * pb;
        }
        if car {
            for c in 0..8 {
                a[(6, c)] += dt * self.p[(7, c)];
                a[(7, c)] *= phi_a;
            }
        }
        let mut p = a;
        {
            let ab = a.fixed_columns::<3>(3).into_owned();
            let mut left = p.fixed_columns_mut::<3>(0);
            left -= ab * rdt.transpose();
        }
        if car {
            for row in 0..8 {
                p[(row, 6)] += dt * a[(row, 7)];
                p[(row, 7)] *= phi_a;
            }
        }
        let sg = self.cfg.gyro_noise_dps.to_radians() * dt;
        let sb = self.cfg.gyro_bias_walk_dps.to_radians();
        for i in 0..3 {
            p[(i, i)] += sg * sg;
            p[(3 + i, 3 + i)] += sb * sb * dt;
        }
        if car {
            self.v = (self.v + self.a * dt).max(0.0);
            self.a *= phi_a;
            p[(6, 6)] += 0.01 * dt;
            p[(7, 7)] += self.cfg.accel_sd_ms2.powi(2) * (1.0 - phi_a * phi_a);
        }
        self.p = p;
    }

    /// Still: over 0.2 s smoothing (vibration averages out, a bump does
    /// not), the bias-corrected gyro reads under 0.5°/s (a body settling
    /// after braking turns faster than that) and the accelerometer reads
    /// gravity where the attitude says it is (a car setting off slowly keeps
    /// |f| near 1 g, but its force points away from gravity). Judged over
    /// time, so any output rate works.
    fn detect_still(&mut self, inp: &Input, w_m: &Vector3<f64>, dt: f64) {
        let k = (dt / 0.2).min(1.0);
        self.smooth_accel += (inp.accel_g - self.smooth_accel) * k;
        self.smooth_rate += ((w_m - self.bias) - self.smooth_rate) * k;
        let calm_gyro = self.smooth_rate.norm() < 0.5f64.to_radians();
        let up = self.r().transpose() * Vector3::z();
        let calm_accel = (self.smooth_accel - up).norm() < 0.01;
        self.still_s = if calm_gyro && calm_accel {
            self.still_s + dt
        } else {
            0.0
        };
    }

    /// While still, the gyro reads its bias and the car does not move.
    fn zero_rate(&mut self, w_m: &Vector3<f64>) {
        let sg = self.cfg.gyro_noise_dps.to_radians();
        for i in 0..3 {
            let mut h = Vec8::zeros();
            h[3 + i] = 1.0;
            self.scalar_update(&h, w_m[i] - self.bias[i], sg * sg);
        }
        if self.car() {
            let mut h = Vec8::zeros();
            h[6] = 1.0;
            self.scalar_update(&h, -self.v, 0.01);
            let mut h = Vec8::zeros();
            h[7] = 1.0;
            self.scalar_update(&h, -self.a, 0.01);
        }
    }

    fn accel_update(&mut self, f: &Vector3<f64>, w_m: &Vector3<f64>) {
        let r = self.r();
        let g_up = Vector3::new(0.0, 0.0, G);
        let wz = w_m.z - self.bias.z;
        let mut pred = r.transpose() * g_up;
        let mut h = SMatrix::<f64, 3, 8>::zeros();
        h.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(r.transpose() * skew(&g_up)));
        if self.car() {
            pred += Vector3::new(self.a, self.v * wz, 0.0);
            h[(1, 5)] = -self.v;
            h[(1, 6)] = wz;
            h[(0, 7)] = 1.0;
        }
        let nu = f - pred;
        // adaptive R: what the innovations say, above what the filter's own
        // uncertainty explains, between a floor and the configured noise
        let hph = h * self.p * h.transpose();
        let excess = (nu.norm_squared() - hph.trace()) / 3.0;
        let max_var = (self.cfg.accel_noise_g * G).powi(2);
        self.accel_var += ADAPT * (excess.clamp(0.0, 4.0 * max_var) - self.accel_var);
        let mut rm = self
            .accel_var
            .clamp(ADAPT_FLOOR * ADAPT_FLOOR * max_var, max_var);
        if !self.car() {
            // a generic body: force beyond gravity is distrusted outright
            let excess = (f.norm() / G - 1.0).abs();
            rm *= 1.0 + (excess / 0.02).powi(2);
        }
        // The gate is judged against the configured noise, not the adaptive
        // one: a quiet spell must not make the next honest correction look
        // like an outlier (that is how a filter stops listening and drifts).
        let Some(si_gate) = (hph + Matrix3::identity() * max_var.max(rm)).try_inverse() else {
            return;
        };
        let chi2 = (nu.transpose() * si_gate * nu)[(0, 0)] / 3.0;
        // A tilt error turns the measured force away from the predicted one
        // but keeps its size; a bump or an unmodelled acceleration changes
        // the size. Only the latter is weighed down: a filter that gated its
        // own tilt error would never recover from it.
        let size_off = (f.norm() - pred.norm()).abs() / G;
        let r_mat = if chi2 > GATE && size_off > 0.02 {
            // weigh down what the model does not explain
            Matrix3::identity() * max_var.max(rm) * (chi2 / GATE)
        } else {
            Matrix3::identity() * rm
        };
        let s = hph + r_mat;
        let Some(si) = s.try_inverse() else { return };
        let k = self.p * h.transpose() * si;
        let dx = k * nu;
        // the gain is optimal for the noise used: P - K S Kᵀ, O(n²)
        self.p -= k * s * k.transpose();
        self.apply(&dx);
    }

    /// The magnetometer's heading, levelled with the filter's tilt. With a
    /// trusted calibration an outlier is weighed down (adaptive noise and a
    /// χ² gate), but a disagreement that lasts `HEADING_RESET_S` is the
    /// filter that is wrong: its heading is reset to the magnetometer's.
    fn heading_update(&mut self, mag: &Vector3<f64>, trusted: bool, dt: f64) {
        let rot = self.r();
        let up = rot.transpose() * Vector3::z();
        let Some((psi_m, _)) = heading_deg(&up, mag) else {
            return;
        };
        let psi = heading_of_deg(&rot);
        let nu = angle_diff_deg(psi_m, psi).to_radians();
        let mut h = Vec8::zeros();
        h[2] = -1.0;
        let max_var = self.cfg.heading_noise_deg.to_radians().powi(2);
        if !trusted {
            self.disagree_s = 0.0;
            self.was_trusted = false;
            self.yaw_update(&h, nu, max_var, false);
            return;
        }
        if !self.was_trusted {
            // The calibration has just become trusted: until now the
            // heading followed a calibration that was still moving. Take
            // the trusted one's heading as it is.
            self.reset_heading(psi_m, &rot, max_var);
            return;
        }
        let excess = nu * nu - self.p[(2, 2)];
        self.heading_var += ADAPT * (excess.clamp(0.0, 4.0 * max_var) - self.heading_var);
        let r = self
            .heading_var
            .clamp(ADAPT_FLOOR * ADAPT_FLOOR * max_var, max_var);
        // gate against the configured noise (see the accelerometer's)
        let chi2 = nu * nu / (self.p[(2, 2)] + max_var);
        if chi2 > GATE {
            self.disagree_s += dt;
            if self.disagree_s >= HEADING_RESET_S {
                self.reset_heading(psi_m, &rot, max_var);
                return;
            }
            self.yaw_update(&h, nu, max_var * chi2 / GATE, true);
        } else {
            self.disagree_s = 0.0;
            self.yaw_update(&h, nu, r, true);
        }
    }

    /// Heading set to `psi_m` (tilt kept: that of `r`, the attitude now),
    /// its variance to `var`, and its correlations dropped.
    fn reset_heading(&mut self, psi_m: f64, r: &Matrix3<f64>, var: f64) {
        let (pitch, roll) = pitch_roll_of_deg(r);
        self.set_q(from_hpr(psi_m, pitch, roll));
        self.p[(2, 2)] = var;
        for j in (0..8).filter(|&j| j != 2) {
            self.p[(2, j)] = 0.0;
            self.p[(j, 2)] = 0.0;
        }
        self.disagree_s = 0.0;
        self.was_trusted = true;
    }

    /// A heading measurement corrects heading, and the gyro bias about the
    /// vertical that a heading drift implies — nothing else. Its value was
    /// levelled with the filter's own tilt, so letting it reach tilt (or the
    /// bias about horizontal axes, which is tilt's) through the correlations
    /// would have the filter chase its own errors: tumbling at 10 Hz that
    /// grew 20° of tilt error. The Joseph form keeps `P` honest for the gain
    /// actually used.
    fn yaw_update(&mut self, h: &Vec8, nu: f64, r: f64, learn_bias: bool) {
        let ph = self.p * h;
        let s = h.dot(&ph) + r;
        if !(s > 0.0) {
            return;
        }
        let full = ph / s;
        let up = self.r().transpose() * Vector3::z();
        let kb = Vector3::new(full[3], full[4], full[5]);
        // only a trusted calibration's heading may teach the bias
        let kb = if learn_bias {
            up * up.dot(&kb)
        } else {
            Vector3::zeros()
        };
        let mut k = Vec8::zeros();
        k[2] = full[2];
        k[3] = kb.x;
        k[4] = kb.y;
        k[5] = kb.z;
        self.joseph(&k, &ph, s);
        self.apply(&(k * nu));
    }

    fn scalar_update(&mut self, h: &Vec8, nu: f64, r: f64) {
        let ph = self.p * h;
        let s = h.dot(&ph) + r;
        if !(s > 0.0) {
            return;
        }
        let k = ph / s;
        self.joseph(&k, &ph, s);
        self.apply(&(k * nu));
    }

    /// `P ← (I - k hᵀ) P (I - k hᵀ)ᵀ + k r kᵀ` for a scalar measurement,
    /// valid for any gain `k`, expanded to O(n²): with `ph = P h` and
    /// `s = hᵀ P h + r` it is `P - k phᵀ - ph kᵀ + s k kᵀ`.
    fn joseph(&mut self, k: &Vec8, ph: &Vec8, s: f64) {
        let kp = k * ph.transpose();
        self.p += k * k.transpose() * s - kp - kp.transpose();
    }

    fn apply(&mut self, dx: &Vec8) {
        if !dx.iter().all(|v| v.is_finite()) {
            return;
        }
        let dtheta = Vector3::new(dx[0], dx[1], dx[2]);
        self.set_q(UnitQuaternion::from_scaled_axis(dtheta) * self.q);
        self.bias += Vector3::new(dx[3], dx[4], dx[5]);
        if self.car() {
            self.v = (self.v + dx[6]).max(0.0);
            self.a += dx[7];
        }
        self.p = (self.p + self.p.transpose()) * 0.5;
    }
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The body-to-east-north-up rotation of a heading, pitch and roll (the
/// inverse of [`crate::geometry::heading_pitch_roll_deg`]).
pub fn from_hpr(heading_deg: f64, pitch_deg: f64, roll_deg: f64) -> UnitQuaternion<f64> {
    // yaw about up (counter-clockwise = -heading), then pitch about the
    // body's left axis (nose up = negative rotation about y), then roll about
    // forward (right side down = positive rotation about x)
    let yaw = Rotation3::from_axis_angle(&Vector3::z_axis(), -heading_deg.to_radians());
    let pitch = Rotation3::from_axis_angle(&Vector3::y_axis(), -pitch_deg.to_radians());
    let roll = Rotation3::from_axis_angle(&Vector3::x_axis(), roll_deg.to_radians());
    // our body (FLU) starts facing north: x → north, y → west, z → up
    let base = Rotation3::from_matrix_unchecked(Matrix3::new(
        0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    ));
    UnitQuaternion::from_rotation_matrix(&(yaw * base * pitch * roll))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn from_hpr_inverts_the_euler_extraction() {
        for (h, p, r) in [
            (0.0, 0.0, 0.0),
            (30.0, 10.0, -5.0),
            (250.0, -40.0, 120.0),
            (359.0, 5.0, 170.0),
        ] {
            let q = from_hpr(h, p, r);
            let (h2, p2, r2) =
                crate::geometry::heading_pitch_roll_deg(&q.to_rotation_matrix().into_inner());
            assert!(
                angle_diff_deg(h2, h).abs() < 1e-9
                    && (p2 - p).abs() < 1e-9
                    && angle_diff_deg(r2, r).abs() < 1e-9,
                "{h} {p} {r} -> {h2} {p2} {r2}"
            );
        }
    }

    #[test]
    fn learns_the_gyro_bias_while_still_and_holds_attitude() {
        let mut a = Ahrs::new(AhrsConfig::default());
        let q = from_hpr(40.0, 3.0, -2.0);
        let r = q.to_rotation_matrix().into_inner();
        let accel = r.transpose() * Vector3::z();
        let mag = r.transpose() * Vector3::new(0.1, 0.45, -0.88);
        let bias = Vector3::new(0.3, -0.2, 0.25);
        let mut out = None;
        for _ in 0..1500 {
            out = a.update(&Input {
                dt_s: 0.02,
                gyro_dps: &bias,
                accel_g: &accel,
                mag: Some(&mag),
                mag_trusted: true,
            });
        }
        let o = out.unwrap();
        assert!(
            (a.gyro_bias_dps() - bias).norm() < 0.01,
            "{}",
            a.gyro_bias_dps()
        );
        assert!(
            (o.pitch_deg - 3.0).abs() < 0.05 && (o.roll_deg + 2.0).abs() < 0.05,
            "{o:?}"
        );
        let (h_true, _) = heading_deg(&accel, &mag).unwrap();
        assert!(
            angle_diff_deg(o.mheading_deg.unwrap(), h_true).abs() < 0.1,
            "{o:?}"
        );
    }
}
