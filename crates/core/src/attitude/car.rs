//! The car model around the attitude filter: what a car's specific force is
//! beyond gravity, and whether the motion is a car's at all.
//!
//! ```text
//! state:     speed v (m/s, ≥ 0), longitudinal acceleration a (m/s²)
//! propagate: v ← v + a dt,  a ← a e^(−dt/τ)
//! measure:   r = f − Rᵀ g_up  (what the accelerometer reads beyond gravity)
//!            r_x = a,  r_y = v ω_z              (a car: dv/dt along, v·yaw across)
//! at rest:   v = 0, a = 0   (only if the speed is already near 0)
//! ```
//!
//! The predicted force `[a, v ω_z, 0]` is taken off the accelerometer before
//! the filter sees it, so a turn or a braking car does not tilt the
//! attitude. The model checks itself every sample: a body tilted beyond
//! 30°, rotating fast about a horizontal axis, or feeling a lateral or
//! vertical force the model cannot explain (yaw without the lateral force
//! the speed implies, translation without turning) is not driving. The
//! model then steps aside (no force is taken off: the generic filter
//! carries on) while it keeps estimating in the background, and comes back
//! once the motion has fitted a car for [`RETURN_S`].

use nalgebra::{Matrix2, Vector2, Vector3};

const G: f64 = 9.806_65;

/// cos 30°: beyond this tilt the body is not a car on a road.
const MAX_TILT_COS: f64 = 0.866;
/// Largest smoothed rotation rate about a horizontal body axis, rad/s (8°/s):
/// a car pitches and rolls only as its suspension lets it.
const MAX_LEVEL_RATE: f64 = 8.0 * std::f64::consts::PI / 180.0;
/// Largest smoothed force no car motion explains, across the body or
/// vertically, m/s² (0.08 g): more is a hand, a robot or a boat.
const MAX_MISFIT: f64 = 0.08 * G;
/// Largest smoothed deceleration at a standstill, m/s² (0.03 g).
const MAX_REVERSE: f64 = 0.03 * G;
/// Yaw rate above which a lateral force can be a turn's, rad/s (2°/s).
const TURN_RATE: f64 = 2.0 * std::f64::consts::PI / 180.0;
/// Fastest car, m/s: a lateral force needing more speed is not a turn's.
const MAX_SPEED: f64 = 70.0;
/// Smoothing of the fit signals, s: vibration and bumps average out.
const SMOOTH_S: f64 = 0.4;
/// The motion must fit this long before the model comes back, s.
pub const RETURN_S: f64 = 2.0;
/// How fast the speed may change beyond what the model's acceleration
/// says, (m/s)² per s: a new turn re-learns the speed within a second.
const SPEED_WALK: f64 = 0.25;

/// The car model's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CarConfig {
    /// Accelerometer noise plus what the model leaves out, g.
    pub accel_noise_g: f64,
    /// Longitudinal acceleration: its typical size, m/s².
    pub accel_sd_ms2: f64,
    /// Correlation time of the longitudinal acceleration, s.
    pub accel_tau_s: f64,
}

/// Speed and acceleration of the car, and whether the motion is a car's.
#[derive(Clone, Debug)]
pub struct CarModel {
    cfg: CarConfig,
    /// Speed (m/s) and longitudinal acceleration (m/s²).
    x: Vector2<f64>,
    p: Matrix2<f64>,
    /// Smoothed force no car motion explains (body x scaled, y, z), and smoothed
    /// rotation rate about the horizontal body axes.
    misfit: Vector3<f64>,
    level_rate: Vector2<f64>,
    /// How long the motion has fitted a car, s.
    fits_s: f64,
    active: bool,
    still: Still,
}

/// Parked, as a car's IMU shows it through engine vibration: the rate and
/// the force, each averaged over 0.2 s, steady for a second.
#[derive(Clone, Debug, Default)]
struct Still {
    rate: Vector3<f64>,
    fast: Option<Vector3<f64>>,
    slow: Vector3<f64>,
    for_s: f64,
}

impl Still {
    fn update(
        &mut self,
        f: &Vector3<f64>,
        gravity: &Vector3<f64>,
        w: &Vector3<f64>,
        dt: f64,
    ) -> bool {
        let k = |tau: f64| (dt / tau).min(1.0);
        self.rate += (w - self.rate) * k(0.2);
        let fast = self.fast.get_or_insert(*f);
        *fast += (f - *fast) * k(0.2);
        if self.slow == Vector3::zeros() {
            self.slow = *fast;
        }
        self.slow += (*fast - self.slow) * k(1.0);
        // steady, and gravity alone by its size (a steady acceleration is
        // steady too; the direction is the filter's to find)
        let calm = self.rate.norm() < 0.5f64.to_radians()
            && (*fast - self.slow).norm() < 0.1
            && (fast.norm() - gravity.norm()).abs() < 0.05;
        self.for_s = if calm { self.for_s + dt } else { 0.0 };
        self.for_s >= 1.0
    }
}

impl CarModel {
    /// A car model that has seen no motion yet.
    pub fn new(cfg: CarConfig) -> CarModel {
        CarModel {
            cfg,
            // parked at the start (the daemon starts with the ignition)
            x: Vector2::zeros(),
            p: Matrix2::new(1.0, 0.0, 0.0, 0.25),
            misfit: Vector3::zeros(),
            level_rate: Vector2::zeros(),
            fits_s: RETURN_S,
            active: true,
            still: Still::default(),
        }
    }

    /// Estimated speed, m/s.
    pub fn speed_ms(&self) -> f64 {
        self.x[0]
    }

    /// Whether the model is in use (the motion fits a car).
    pub fn active(&self) -> bool {
        self.active
    }

    /// One sample: `f` the accelerometer (m/s²), `gravity` where the filter
    /// puts gravity in body axes (m/s², pointing up), `w` the bias-corrected
    /// rate (rad/s), `rest` whether the body looks at rest. Returns the
    /// force to take off the accelerometer (zero while stepped aside).
    pub fn step(
        &mut self,
        f: &Vector3<f64>,
        gravity: &Vector3<f64>,
        w: &Vector3<f64>,
        dt: f64,
        rest: bool,
    ) -> Vector3<f64> {
        self.propagate(dt);
        let r = f - gravity;
        // what no car explains: a lateral force without the yaw of a turn
        // (or against it, or needing an impossible speed), a vertical force
        let turn = w.z.abs() > TURN_RATE && r.y * w.z > 0.0 && (r.y / w.z) < MAX_SPEED;
        let lateral = if turn { 0.0 } else { r.y - self.x[0] * w.z };
        // and braking at a standstill: a car does not reverse at once, a
        // hand moving back and forth does
        let reversing = if self.x[0] <= 0.0 && r.x < 0.0 {
            r.x * MAX_MISFIT / MAX_REVERSE
        } else {
            0.0
        };
        let unexplained = Vector3::new(reversing, lateral, r.z);
        let k = (dt / SMOOTH_S).min(1.0);
        self.misfit += (unexplained - self.misfit) * k;
        self.level_rate += (w.xy() - self.level_rate) * k;
        let level = gravity.z > MAX_TILT_COS * gravity.norm();
        let fits =
            level && self.level_rate.norm() < MAX_LEVEL_RATE && self.misfit.amax() < MAX_MISFIT;
        self.fits_s = if fits { self.fits_s + dt } else { 0.0 };
        self.active = self.fits_s >= RETURN_S;
        // A car cruising straight on a smooth road looks at rest to an
        // IMU: only one whose speed is already near 0 gets the zero update.
        let rest = self.still.update(f, gravity, w, dt) || rest;
        if rest && self.x[0] < 0.5 {
            self.measure(Vector2::new(1.0, 0.0), -self.x[0], 0.01);
            self.measure(Vector2::new(0.0, 1.0), -self.x[1], 0.01);
        } else {
            let var = (self.cfg.accel_noise_g * G).powi(2);
            self.measure(Vector2::new(0.0, 1.0), r.x - self.x[1], var);
            self.measure(Vector2::new(w.z, 0.0), r.y - self.x[0] * w.z, var);
        }
        self.x[0] = self.x[0].clamp(0.0, MAX_SPEED);
        if self.active {
            Vector3::new(self.x[1], self.x[0] * w.z, 0.0)
        } else {
            Vector3::zeros()
        }
    }

    fn propagate(&mut self, dt: f64) {
        let phi = (-dt / self.cfg.accel_tau_s).exp();
        let f = Matrix2::new(1.0, dt, 0.0, phi);
        self.x = f * self.x;
        self.p = f * self.p * f.transpose()
            + Matrix2::new(
                SPEED_WALK * dt,
                0.0,
                0.0,
                self.cfg.accel_sd_ms2.powi(2) * (1.0 - phi * phi),
            );
    }

    fn measure(&mut self, h: Vector2<f64>, nu: f64, r: f64) {
        let ph = self.p * h;
        let s = h.dot(&ph) + r;
        if !(s > 0.0) || !nu.is_finite() {
            return;
        }
        let k = ph / s;
        self.x += k * nu;
        self.p -= k * ph.transpose();
        self.p = (self.p + self.p.transpose()) * 0.5;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg() -> CarConfig {
        CarConfig {
            accel_noise_g: 0.02,
            accel_sd_ms2: 1.5,
            accel_tau_s: 3.0,
        }
    }

    const UP: Vector3<f64> = Vector3::new(0.0, 0.0, G);

    #[test]
    fn learns_the_speed_from_a_turn_and_explains_its_lateral_force() {
        let mut c = CarModel::new(cfg());
        let w = Vector3::new(0.0, 0.0, 0.15);
        let f = UP + Vector3::new(0.0, 10.0 * 0.15, 0.0);
        let mut out = Vector3::zeros();
        for _ in 0..500 {
            out = c.step(&f, &UP, &w, 0.02, false);
        }
        assert!(c.active());
        assert!((c.speed_ms() - 10.0).abs() < 0.3, "{}", c.speed_ms());
        assert!((out.y - 1.5).abs() < 0.05, "{out}");
    }

    #[test]
    fn steps_aside_within_a_second_of_lateral_force_without_yaw_and_comes_back() {
        let mut c = CarModel::new(cfg());
        let still = Vector3::zeros();
        let side = UP + Vector3::new(0.0, 2.0, 0.0);
        let mut n = 0;
        while c.active() {
            c.step(&side, &UP, &still, 0.02, false);
            n += 1;
            assert!(n < 50, "still a car after 1 s of sideways force");
        }
        for _ in 0..50 {
            c.step(&UP, &UP, &still, 0.02, false);
        }
        assert!(!c.active(), "back before RETURN_S");
        for _ in 0..150 {
            c.step(&UP, &UP, &still, 0.02, false);
        }
        assert!(c.active(), "not back after the motion fitted again");
    }

    #[test]
    fn steps_aside_when_rolling_fast() {
        let mut c = CarModel::new(cfg());
        let roll = Vector3::new(0.6, 0.0, 0.0);
        for _ in 0..50 {
            c.step(&UP, &UP, &roll, 0.02, false);
        }
        assert!(!c.active());
    }
}
