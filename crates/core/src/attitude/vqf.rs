//! Gyro-aided attitude (`mode = "vqf"`): VQF (Laidig and Seel, *Information Fusion* 2023,
//! the `vqf-rs` port of the reference implementation) with headingd's
//! vehicle model around it.
//!
//! ```text
//! gyro ──────────────────────────────► VQF: q ← q ⊗ Exp(ω dt)   (bias removed inside)
//! accel ─► − car force [a, v·ω_z, 0] ─► VQF: inclination (low-pass, τ_acc)
//! mag (calibrated, not flagged) ─────► VQF: heading (τ_mag, its own disturbance rejection)
//! ```
//!
//! VQF estimates the gyro bias at rest and in motion and rejects magnetic
//! disturbances on its own; the calibrator's `L`/`P` flags keep a field it
//! has seen disturbed away from it too. With `vehicle = "car"` the
//! [`CarModel`] predicts the force a car feels beyond gravity and takes it
//! off the accelerometer while the motion fits a car, and steps aside when
//! it does not. Time steps come from sample times, never the clock. When
//! each reading applies is learned on the way in ([`GyroTiming`]).

use super::ahrs::{Input, Vehicle};
use super::align::Align;
use super::backlog::Backlog;
use super::car::{CarConfig, CarModel};
use super::tilt::{heading_deg, Attitude};
use super::timing::GyroTiming;
use crate::geometry::{angle_diff_deg, heading_pitch_roll_deg};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use std::f64::consts::PI;

const G: f64 = 9.806_65;

/// Settings of the VQF-based filter and the car model around it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VqfConfig {
    /// Which vehicle model runs around the filter.
    pub vehicle: Vehicle,
    /// The car model's accelerometer noise plus what it leaves out, g.
    pub accel_noise_g: f64,
    /// Car model: longitudinal acceleration, its typical size, m/s².
    pub accel_sd_ms2: f64,
    /// Car model: correlation time of the longitudinal acceleration, s.
    pub accel_tau_s: f64,
    /// VQF's accelerometer time constant, s: how slowly inclination follows
    /// the accelerometer.
    pub tau_acc_s: f64,
    /// VQF's magnetometer time constant, s: how slowly heading follows the
    /// magnetometer.
    pub tau_mag_s: f64,
    /// VQF rejects a field whose magnitude or dip departs from its reference.
    pub mag_dist_rejection: bool,
    /// VQF learns the gyro bias while at rest.
    pub rest_bias_est: bool,
    /// VQF learns the gyro bias while moving too.
    pub motion_bias_est: bool,
    /// When the gyro's reading applies, in samples (see [`GyroTiming`]):
    /// 0 = the mean rate over the step just ended, −0.5 = the rate at its
    /// end, positive = later still.
    pub gyro_timing: f64,
    /// Learn the timing from the accelerometer while turning.
    pub gyro_timing_learn: bool,
    /// A timing learned below `gyro_timing` is the accelerometer's lag (a
    /// module that filters its accelerometer as it filters its gyro): the
    /// accelerometer is brought forward along the rotation by it, the gyro
    /// kept at `gyro_timing`.
    pub accel_timing_learn: bool,
}

impl Default for VqfConfig {
    fn default() -> VqfConfig {
        VqfConfig {
            vehicle: Vehicle::Car,
            accel_noise_g: 0.02,
            accel_sd_ms2: 1.5,
            accel_tau_s: 3.0,
            tau_acc_s: 3.0,
            tau_mag_s: 10.0,
            mag_dist_rejection: true,
            rest_bias_est: true,
            motion_bias_est: true,
            gyro_timing: 0.0,
            gyro_timing_learn: true,
            accel_timing_learn: false,
        }
    }
}

/// `vqf_rs::VQF` with `Clone` and `Debug`: its parameters and state are
/// plain data, and the coefficients follow from the parameters.
struct Vqf {
    ts: f64,
    f: vqf_rs::VQF,
}

impl Clone for Vqf {
    fn clone(&self) -> Vqf {
        let mut f = vqf_rs::VQF::new(self.ts, None, None, Some(*self.f.params()));
        *f.state_mut() = *self.f.state();
        Vqf { ts: self.ts, f }
    }
}

impl std::fmt::Debug for Vqf {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let q = self.f.quat_9d();
        f.debug_struct("Vqf")
            .field("ts", &self.ts)
            .field("quat_9d", &[q.0, q.1, q.2, q.3])
            .field("bias", &self.f.bias_estimate())
            .finish()
    }
}

/// VQF (vqf-rs, the reference filter's port) fed with the calibrated field, with the car model's predicted force taken off the accelerometer while the motion fits a car.
#[derive(Clone, Debug)]
pub struct VqfAhrs {
    cfg: VqfConfig,
    /// Made at the first sample, whose period sets VQF's sample time.
    vqf: Option<Vqf>,
    car: Option<CarModel>,
    /// A bias to start from, rad/s (restored with the calibration).
    start_bias: Option<Vector3<f64>>,
    /// Heading rate, °/s clockwise, of the last step.
    rate_dps: f64,
    was_trusted: bool,
    /// How long the calibration of the fields given has been the same, s.
    unchanged_s: f64,
    /// The filter's heading being moved onto a newly trusted calibration's.
    align: Option<Align>,
    /// Mean square of the field's heading less the filter's, deg², over
    /// about [`DISAGREEMENT_TAU_S`].
    disagree_sq: Option<f64>,
    /// Seconds of field the disagreement has been measured over.
    disagree_s: f64,
    /// A field has reached the filter since it started.
    had_mag: bool,
    /// The raw field before that, for the first heading.
    backlog: Backlog,
    creep: Creep,
    timing: GyroTiming,
    /// Time since the filter started, s.
    run_s: f64,
    parked: ParkedBias,
}

/// The gyro's mean while the car model says parked: VQF's own rest
/// detection looks for a calm accelerometer, which an idling engine's
/// vibration never gives.
#[derive(Clone, Debug, Default)]
struct ParkedBias {
    sum: Vector3<f64>,
    n: u32,
    t_s: f64,
}

/// Parked this long before the mean replaces VQF's bias, s.
const PARKED_BIAS_S: f64 = 3.0;
/// Uncertainty given to a bias measured while parked, rad/s (0.02°/s).
const PARKED_BIAS_SIGMA: f64 = 0.02 * std::f64::consts::PI / 180.0;

impl ParkedBias {
    /// The mean rate (rad/s) of the samples taken `parked`, once there
    /// are enough; a jolt that breaks `parked` but not `stopped` (a door,
    /// a passenger) only pauses it, moving off resets it.
    fn update(
        &mut self,
        parked: bool,
        stopped: bool,
        w: &Vector3<f64>,
        dt: f64,
    ) -> Option<Vector3<f64>> {
        if !stopped {
            *self = ParkedBias::default();
            return None;
        }
        if parked {
            self.sum += w;
            self.n += 1;
            self.t_s += dt;
        }
        (self.t_s >= PARKED_BIAS_S).then(|| self.sum / f64::from(self.n))
    }
}

/// Time constant of the mean square heading disagreement, s.
const DISAGREEMENT_TAU_S: f64 = 1.0;

/// The car model starts this long after the filter, s.
const CAR_START_S: f64 = 1.0;

/// Slow rotation that VQF's rest detection cannot see (its test is how
/// much the gyro varies, so a steady 1°/s about a level axis looks like
/// bias): the direction of gravity drifting in body axes. Two low-passes of
/// it lag apart by the rate times the difference of their time constants.
#[derive(Clone, Debug, Default)]
struct Creep {
    up: Option<(Vector3<f64>, Vector3<f64>)>,
}

/// Time constants of the two low-passes, s.
const CREEP_FAST_S: f64 = 0.2;
const CREEP_SLOW_S: f64 = 1.0;
/// Angle between the two above which the body is turning, rad (0.25°:
/// about 0.3°/s).
const CREEP_ANGLE: f64 = 0.25 * std::f64::consts::PI / 180.0;

impl Creep {
    /// Whether gravity is turning in body axes (`accel` in any unit).
    fn turning(&mut self, accel: &Vector3<f64>, dt: f64) -> bool {
        let Some(u) = accel.try_normalize(1e-9) else {
            return false;
        };
        let (fast, slow) = self.up.get_or_insert((u, u));
        *fast += (u - *fast) * (dt / CREEP_FAST_S).min(1.0);
        *slow += (u - *slow) * (dt / CREEP_SLOW_S).min(1.0);
        apart(fast, slow)
    }
}

/// `a.angle(b) > CREEP_ANGLE`, the arccosine worked out only where the
/// cosine is within 10⁻⁹ of the threshold's: across that margin the angle
/// moves by 2·10⁻⁷ rad, far beyond the arccosine's rounding, so outside it
/// the cosine alone decides as the angle would.
fn apart(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
    // as `angle` computes it
    let (n1, n2) = (a.norm(), b.norm());
    if n1 != 0.0 && n2 != 0.0 {
        let c = a.dot(b) / (n1 * n2);
        if c < COS_CREEP_ANGLE - 1e-9 {
            return true;
        }
        if c > COS_CREEP_ANGLE + 1e-9 {
            return false;
        }
    }
    a.angle(b) > CREEP_ANGLE
}

/// cos([`CREEP_ANGLE`]) to 10⁻¹⁶ (a test checks it).
const COS_CREEP_ANGLE: f64 = 0.999_990_480_720_734_5;

/// A car a turn has shown moving, still faster than this, is not at rest
/// however steady its gyro (a straight road at a steady speed), m/s.
const DRIVING_SPEED_MS: f64 = 1.0;

/// Uncertainty of a restored gyro bias, rad/s (0.05°/s).
const RESTORED_BIAS_SIGMA: f64 = 0.05 * std::f64::consts::PI / 180.0;

impl VqfAhrs {
    /// A filter not yet started (it starts from the first usable sample).
    pub fn new(cfg: VqfConfig) -> VqfAhrs {
        VqfAhrs {
            cfg,
            vqf: None,
            car: (cfg.vehicle == Vehicle::Car).then(|| {
                CarModel::new(CarConfig {
                    accel_noise_g: cfg.accel_noise_g,
                    accel_sd_ms2: cfg.accel_sd_ms2,
                    accel_tau_s: cfg.accel_tau_s,
                    tilt_tau_s: cfg.tau_acc_s,
                })
            }),
            start_bias: None,
            rate_dps: 0.0,
            was_trusted: false,
            unchanged_s: 0.0,
            align: None,
            disagree_sq: None,
            disagree_s: 0.0,
            had_mag: false,
            backlog: Backlog::default(),
            creep: Creep::default(),
            run_s: 0.0,
            parked: ParkedBias::default(),
            timing: GyroTiming {
                last: None,
                s: cfg.gyro_timing,
                pivot: cfg.gyro_timing,
                accel_late: cfg.accel_timing_learn,
            },
        }
    }

    fn params(&self) -> vqf_rs::Params {
        vqf_rs::Params {
            tau_acc: self.cfg.tau_acc_s,
            tau_mag: self.cfg.tau_mag_s,
            mag_dist_rejection_enabled: self.cfg.mag_dist_rejection,
            rest_bias_est_enabled: self.cfg.rest_bias_est,
            motion_bias_est_enabled: self.cfg.motion_bias_est,
            ..vqf_rs::Params::default()
        }
    }

    /// VQF's gyro bias estimate, °/s.
    pub fn gyro_bias_dps(&self) -> Vector3<f64> {
        match &self.vqf {
            Some(v) => Vector3::from(v.f.bias_estimate().0).map(f64::to_degrees),
            None => self.start_bias.unwrap_or_default().map(f64::to_degrees),
        }
    }

    /// Starts from a known gyro bias (restored with the calibration).
    pub fn set_gyro_bias_dps(&mut self, b: &Vector3<f64>) {
        if b.iter().all(|v| v.is_finite() && v.abs() < 10.0) {
            let b = b.map(f64::to_radians);
            self.start_bias = Some(b);
            if let Some(v) = &mut self.vqf {
                v.f.set_bias_estimate([b.x, b.y, b.z], Some(RESTORED_BIAS_SIGMA));
            }
        }
    }

    /// How long the fields given have been calibrated by the same
    /// calibration, s. One the filter has followed unchanged for its
    /// time constant τ_mag is already what its heading shows: once
    /// trusted, there is nothing to move the heading onto.
    pub fn calibration_unchanged_s(&mut self, s: f64) {
        self.unchanged_s = s;
    }

    /// Takes the heading afresh from the next fields (VQF's own start: the
    /// first, then their running mean until its time constant takes over).
    pub fn reanchor_heading(&mut self) {
        if let Some(v) = self.vqf.as_mut().filter(|_| self.had_mag) {
            v.f.state_mut().k_mag_init = 1.0;
        }
    }

    /// Keeps the raw field `raw` of the sample just taken while the filter
    /// has had no calibrated one, for [`Self::anchor_heading`].
    pub fn keep_raw_field(&mut self, raw: &Vector3<f64>) {
        if let Some(v) = self.vqf.as_ref().filter(|_| !self.had_mag) {
            self.backlog
                .push(self.run_s, raw, || rotation(v.f.quat_6d()));
        }
    }

    /// Before the first calibrated field reaches the filter: starts its
    /// heading from the raw fields kept over the last [`BACKLOG_S`](super::backlog::BACKLOG_S),
    /// calibrated by `calibrate`, as the mean VQF starts with (the fields
    /// to come join it, each weighing as much as a sample of the kept time,
    /// until its time constant takes over). None kept: VQF's own start.
    pub fn anchor_heading(&mut self, calibrate: &dyn Fn(&Vector3<f64>) -> Option<Vector3<f64>>) {
        if self.had_mag {
            return;
        }
        let offset = self.backlog.offset_rad(calibrate);
        let span_s = self.backlog.span_s();
        self.backlog.clear();
        if let (Some(v), Some(delta)) = (self.vqf.as_mut(), offset) {
            v.f.state_mut().delta = delta;
            // VQF's running mean: the next field weighs 1 / (n + 1)
            let n = span_s / v.ts;
            v.f.state_mut().k_mag_init = 1.0 / (n + 1.0);
        }
    }

    /// Estimated speed, m/s (car model; 0 without one).
    pub fn speed_ms(&self) -> f64 {
        self.car.as_ref().map_or(0.0, CarModel::speed_ms)
    }

    /// Whether the car model is in use now.
    pub fn car_active(&self) -> bool {
        self.car.as_ref().is_some_and(CarModel::active)
    }

    /// While the heading is being moved onto a newly trusted calibration's
    /// ([`Align`]), what is still to be turned, degrees clockwise.
    pub fn align_left_deg(&self) -> Option<f64> {
        self.align.as_ref().map(Align::left_deg)
    }

    /// RMS of the field's heading (levelled with the filter's tilt) less
    /// the filter's over about the last second, degrees.
    /// `None` until it has been measured over [`DISAGREEMENT_TAU_S`].
    pub fn heading_disagreement_deg(&self) -> Option<f64> {
        self.disagree_sq
            .filter(|_| self.disagree_s >= DISAGREEMENT_TAU_S)
            .map(f64::sqrt)
    }

    /// The filter's magnetic heading, degrees, once a field has reached it.
    pub fn mheading_deg(&self) -> Option<f64> {
        let v = self.vqf.as_ref().filter(|_| self.had_mag)?;
        Some(heading_pitch_roll_deg(&rotation(v.f.quat_9d())).0)
    }

    /// The learned gyro timing (see [`GyroTiming`]), samples.
    pub fn gyro_timing(&self) -> f64 {
        self.timing.s
    }

    /// Heading rate, °/s clockwise (negative = turning to port).
    pub fn heading_rate_dps(&self) -> f64 {
        self.rate_dps
    }

    /// One sample through the filter; `None` for a sample it cannot use.
    pub fn update(&mut self, inp: &Input) -> Option<Attitude> {
        let finite = inp
            .gyro_dps
            .iter()
            .chain(inp.accel_g.iter())
            .all(|v| v.is_finite());
        if !finite || !(inp.accel_g.norm() > 1e-3) {
            return None;
        }
        if self.vqf.is_none() {
            let ts = if inp.dt_s > 0.0 && inp.dt_s <= 1.0 {
                inp.dt_s
            } else {
                0.1
            };
            let mut f = vqf_rs::VQF::new(ts, None, None, Some(self.params()));
            if let Some(b) = self.start_bias {
                f.set_bias_estimate([b.x, b.y, b.z], Some(RESTORED_BIAS_SIGMA));
            }
            self.vqf = Some(Vqf { ts, f });
        }
        let dt = inp.dt_s.clamp(0.0, 1.0);
        let w_m = inp.gyro_dps.map(f64::to_radians);
        let f_ms2 = inp.accel_g * G;
        let v = self.vqf.as_mut()?;
        let w_step = self.timing.rate(&w_m);
        v.f.update_gyr_with_ts([w_step.x, w_step.y, w_step.z], dt);
        let bias = Vector3::from(v.f.bias_estimate().0);
        let w = w_m - bias;
        self.run_s += dt;
        // the 6D attitude after the gyro step, for the car model and the
        // gyro timing (neither changes it)
        let car_on = self.car.is_some() && self.run_s > CAR_START_S;
        let r6 = (car_on || self.cfg.gyro_timing_learn).then(|| rotation(v.f.quat_6d()));
        let accel = match (&mut self.car, &r6) {
            // the filter's first inclination comes from the accelerometer:
            // the model starts once it has settled
            (Some(car), Some(r6)) if car_on => {
                let up = r6.transpose() * Vector3::new(0.0, 0.0, G);
                let force = car.step(&f_ms2, &up, &w, dt, v.f.rest_detected());
                let bias = self.parked.update(car.parked(), car.stopped(), &w_m, dt);
                // VQF's own rest detection, where it works, comes first
                if let Some(b) = bias.filter(|_| !v.f.rest_detected()) {
                    v.f.set_bias_estimate([b.x, b.y, b.z], Some(PARKED_BIAS_SIGMA));
                }
                f_ms2 - force
            }
            _ => f_ms2,
        };
        let driving = self
            .car
            .as_ref()
            .is_some_and(|c| c.driving(DRIVING_SPEED_MS));
        if driving || self.creep.turning(&f_ms2, dt) {
            // not at rest, whatever the gyro's steadiness says
            v.f.state_mut().rest_t = 0.0;
            v.f.state_mut().rest_detected = false;
        }
        let accel = self.timing.accel_at_step_end(&accel, &w, dt);
        if let Some(r6) = r6.filter(|_| self.cfg.gyro_timing_learn) {
            let up = r6.transpose() * Vector3::z();
            self.timing.learn(&up, &accel, &w, dt);
        }
        v.f.update_acc([accel.x, accel.y, accel.z]);
        if let Some(m) = inp.mag.filter(|m| m.iter().all(|x| x.is_finite())) {
            if !inp.mag_trusted {
                self.align = None;
            } else if !self.was_trusted && self.had_mag && self.unchanged_s < self.cfg.tau_mag_s {
                self.align = Some(Align::default());
            }
            match self.align.as_mut() {
                // the filter rides the gyro, turned towards the field
                Some(a) => {
                    let r = rotation(v.f.quat_9d());
                    let up = r.transpose() * Vector3::z();
                    let diff = heading_deg(&up, m).map_or(f64::NAN, |(hm, _)| {
                        angle_diff_deg(hm, heading_pitch_roll_deg(&r).0)
                    });
                    let (turn, done) = a.step(diff, dt);
                    turn_clockwise(&mut v.f, turn);
                    if done {
                        self.align = None;
                    }
                }
                None => v.f.update_mag([m.x, m.y, m.z]),
            }
            self.had_mag = true;
        }
        // a field withheld (flagged disturbed) leaves the trust as it was:
        // the end of a disturbance is no newly trusted calibration
        if inp.mag.is_some() {
            self.was_trusted = inp.mag_trusted;
        }
        let r = rotation(v.f.quat_9d());
        self.rate_dps = -(r * w).z.to_degrees();
        let (h, pitch, roll) = heading_pitch_roll_deg(&r);
        let up = r.transpose() * Vector3::z();
        let seen = inp.mag.and_then(|m| heading_deg(&up, m));
        if let Some((hm, _)) = seen {
            let d = angle_diff_deg(hm, h);
            let w = (dt / DISAGREEMENT_TAU_S).clamp(0.0, 1.0);
            self.disagree_s += dt;
            let m = self.disagree_sq.get_or_insert(d * d);
            *m += w * (d * d - *m);
        }
        let dip = seen.map(|x| x.1);
        Some(Attitude {
            roll_deg: roll,
            pitch_deg: pitch,
            mheading_deg: inp.mag.map(|_| h),
            dip_deg: dip,
        })
    }
}

/// Turns VQF's heading `deg` clockwise.
fn turn_clockwise(f: &mut vqf_rs::VQF, deg: f64) {
    // VQF's heading offset turns counter-clockwise about up
    let d = f.state().delta - deg.to_radians();
    f.state_mut().delta = (d + PI).rem_euclid(2.0 * PI) - PI;
}

/// VQF's quaternion (body → its earth frame: east-north-up for 9D) as a
/// rotation matrix.
fn rotation(q: vqf_rs::Quaternion) -> Matrix3<f64> {
    UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.0, q.1, q.2, q.3))
        .to_rotation_matrix()
        .into_inner()
}

#[cfg(test)]
mod tests {
    use super::super::ahrs::from_hpr;
    use super::*;

    /// Inclination error (degrees, RMS over the last half) of the filter
    /// on a module that averages both readings over each sample period (as
    /// an anti-alias filter does): the gyro is the step's mean rate, the
    /// accelerometer gravity's mean over the step, half a period late.
    fn block_mean_module_inclination_rms(cfg: VqfConfig) -> (f64, f64) {
        let (rate_hz, secs, sub) = (20.0, 120.0, 16);
        let dt = 1.0 / rate_hz;
        let angle =
            |t: f64| Vector3::new(0.7 * (1.3 * t).sin(), 0.5 * (0.9 * t + 1.0).sin(), 0.3 * t);
        let rot = |t: f64| UnitQuaternion::from_scaled_axis(angle(t));
        let mut a = VqfAhrs::new(cfg);
        let (mut sq, mut n) = (0.0, 0);
        let steps = (secs * rate_hz) as usize;
        for k in 1..=steps {
            let (t0, t1) = ((k - 1) as f64 * dt, k as f64 * dt);
            // body rotation over the step, in body axes, as a mean rate
            let step = rot(t0).inverse() * rot(t1);
            let gyro_dps = step.scaled_axis().map(f64::to_degrees) / dt;
            let accel_g = (0..sub)
                .map(|i| {
                    let t = t0 + (i as f64 + 0.5) * dt / sub as f64;
                    rot(t).inverse() * Vector3::z()
                })
                .sum::<Vector3<f64>>()
                / sub as f64;
            a.update(&Input {
                dt_s: dt,
                gyro_dps: &gyro_dps,
                accel_g: &accel_g,
                mag: None,
                mag_trusted: false,
            });
            if k > steps / 2 {
                let q = a.vqf.as_ref().unwrap().f.quat_6d();
                let up = rotation(q).transpose() * Vector3::z();
                let truth = rot(t1).inverse() * Vector3::z();
                sq += up.angle(&truth).to_degrees().powi(2);
                n += 1;
            }
        }
        ((sq / n as f64).sqrt(), a.gyro_timing())
    }

    #[test]
    fn a_module_filtering_both_readings_alike_is_followed_closer_with_accel_timing() {
        let (plain, plain_s) = block_mean_module_inclination_rms(VqfConfig::default());
        let (late, late_s) = block_mean_module_inclination_rms(VqfConfig {
            accel_timing_learn: true,
            ..VqfConfig::default()
        });
        // both find the accelerometer behind the gyro (the gyro moved back
        // half a period; the accelerometer brought forward, its lag learnt
        // through VQF's own low-pass of it)
        assert!(plain_s < -0.3, "{plain_s}");
        assert!(late_s < -0.1, "{late_s}");
        // the gyro moved to match lags the body; the accelerometer moved does not
        assert!(late < 0.7 * plain, "{late:.3} vs {plain:.3}");
    }

    #[test]
    fn learns_the_gyro_bias_while_still_and_holds_attitude() {
        let mut a = VqfAhrs::new(VqfConfig::default());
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
            (a.gyro_bias_dps() - bias).norm() < 0.02,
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

    #[test]
    fn the_disagreement_is_small_for_a_steady_field_and_follows_a_jittering_one() {
        let accel = Vector3::new(0.0, 0.0, 1.0);
        let still = Vector3::zeros();
        let north = Vector3::new(0.4, 0.0, -0.9);
        let mut a = VqfAhrs::new(VqfConfig::default());
        assert_eq!(a.heading_disagreement_deg(), None);
        let step = |a: &mut VqfAhrs, m: &Vector3<f64>| {
            a.update(&Input {
                dt_s: 0.01,
                gyro_dps: &still,
                accel_g: &accel,
                mag: Some(m),
                mag_trusted: true,
            });
        };
        for _ in 0..1000 {
            step(&mut a, &north);
        }
        let steady = a.heading_disagreement_deg().unwrap();
        assert!(steady < 0.1, "{steady}");
        // the field's heading swings ±6° about north every 0.2 s
        let swing = |deg: f64| {
            let r = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), deg.to_radians());
            r * north
        };
        for k in 0..500 {
            let deg = if (k / 20) % 2 == 0 { 6.0 } else { -6.0 };
            step(&mut a, &swing(deg));
        }
        let jitter = a.heading_disagreement_deg().unwrap();
        assert!(jitter > 3.0 && jitter < 9.0, "{jitter}");
    }

    #[test]
    fn the_first_heading_comes_from_the_fields_kept_before_any_calibration() {
        // still, heading 40°, a hard iron on the raw field; then the first
        // calibration arrives while a jolted field points 30° away
        let q = from_hpr(40.0, 0.0, 0.0);
        let r = q.to_rotation_matrix().into_inner();
        let accel = r.transpose() * Vector3::z();
        let field = r.transpose() * Vector3::new(0.0, 0.45, -0.88);
        let h0 = Vector3::new(0.3, -0.2, 0.1);
        let still = Vector3::zeros();
        let run = |kept: bool| {
            let mut a = VqfAhrs::new(VqfConfig::default());
            let step = |a: &mut VqfAhrs, m: Option<&Vector3<f64>>| {
                a.update(&Input {
                    dt_s: 0.01,
                    gyro_dps: &still,
                    accel_g: &accel,
                    mag: m,
                    mag_trusted: false,
                })
            };
            for _ in 0..1000 {
                step(&mut a, None);
                if kept {
                    a.keep_raw_field(&(field + h0));
                }
            }
            a.anchor_heading(&|raw| Some(raw - h0));
            let jolted = nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), 0.5) * field;
            step(&mut a, Some(&jolted)).unwrap().mheading_deg.unwrap()
        };
        // without the kept fields, VQF starts from the one it is given
        let (with, without) = (run(true), run(false));
        assert!(angle_diff_deg(with, 40.0).abs() < 0.1, "{with}");
        assert!(angle_diff_deg(without, 40.0).abs() > 20.0, "{without}");
    }

    #[test]
    fn the_creep_test_without_the_arccosine_is_the_angles() {
        assert!((CREEP_ANGLE.cos() - COS_CREEP_ANGLE).abs() < 1e-15);
        // the margins are far from the threshold in angle
        assert!((COS_CREEP_ANGLE - 1e-9).acos() > CREEP_ANGLE + 1e-7);
        assert!((COS_CREEP_ANGLE + 1e-9).acos() < CREEP_ANGLE - 1e-7);
        let mut rng = crate::rng::Rng::new(11);
        let z = Vector3::new(0.0, 0.0, 1.0);
        for i in 0..200_000 {
            // angles from 0 to 2.5 times the threshold, some on it
            let t = CREEP_ANGLE
                * if i % 10 == 0 {
                    1.0
                } else {
                    2.5 * rng.uniform()
                };
            let axis = Vector3::new(rng.uniform() - 0.5, rng.uniform() - 0.5, 0.0);
            let r = nalgebra::Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), t);
            let a = z * (0.5 + rng.uniform());
            let b = r * z * (0.5 + rng.uniform());
            assert_eq!(apart(&a, &b), a.angle(&b) > CREEP_ANGLE, "{a} {b}");
        }
        let zero = Vector3::zeros();
        assert_eq!(apart(&zero, &z), zero.angle(&z) > CREEP_ANGLE);
        let nan = Vector3::new(f64::NAN, 0.0, 1.0);
        assert_eq!(apart(&nan, &z), nan.angle(&z) > CREEP_ANGLE);
    }

    #[test]
    fn a_calibration_followed_unchanged_for_tau_mag_is_trusted_without_an_alignment() {
        let accel = Vector3::new(0.0, 0.0, 1.0);
        let still = Vector3::zeros();
        let north = Vector3::new(0.4, 0.0, -0.9);
        let run = |unchanged_s: f64| {
            let mut a = VqfAhrs::new(VqfConfig::default());
            for k in 0..=100 {
                if k == 100 {
                    a.calibration_unchanged_s(unchanged_s);
                }
                a.update(&Input {
                    dt_s: 0.01,
                    gyro_dps: &still,
                    accel_g: &accel,
                    mag: Some(&north),
                    // trusted from the last sample on
                    mag_trusted: k == 100,
                });
            }
            a.align_left_deg()
        };
        // a calibration new to the filter: its heading is moved onto it
        assert!(run(1.0).is_some());
        // one it has followed for its time constant: nothing to move onto
        let tau = VqfConfig::default().tau_mag_s;
        assert_eq!(run(tau), None);
    }

    #[test]
    fn a_clone_continues_exactly_as_the_original() {
        let mut a = VqfAhrs::new(VqfConfig::default());
        let w = Vector3::new(5.0, -3.0, 20.0);
        let f = Vector3::new(0.1, 0.0, 0.99);
        let m = Vector3::new(0.3, 0.1, -0.9);
        let inp = Input {
            dt_s: 0.01,
            gyro_dps: &w,
            accel_g: &f,
            mag: Some(&m),
            mag_trusted: true,
        };
        for _ in 0..100 {
            a.update(&inp);
        }
        let mut b = a.clone();
        assert_eq!(a.update(&inp), b.update(&inp));
    }
}
