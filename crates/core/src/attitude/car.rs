//! The car model around the attitude filter: what a car's specific force is
//! beyond gravity, and whether the motion is a car's at all.
//!
//! ```text
//! state:     speed v (m/s, ≥ 0), longitudinal acceleration a (m/s²),
//!            the filter's gravity error along the body's x axis b (m/s²)
//! propagate: v ← v + a dt,  a ← a e^(−dt/τ),  b ← b e^(−dt/τ_tilt)
//! measure:   r = f − Rᵀ g_up  (what the accelerometer reads beyond gravity)
//!            r_x = a + b,  r_y = v ω_z          (a car: dv/dt along, v·yaw across)
//! at rest:   v = 0, a = 0   (only if the speed is already near 0)
//! ```
//!
//! The predicted force `[a, v ω_z, 0]` is taken off the accelerometer before
//! the filter sees it, so a turn or a braking car does not tilt the
//! attitude. `b` is what is left: a pitch error of the filter reads as a
//! force along x that the speed seen in turns does not integrate to, so it
//! is kept apart from `a` and left on the accelerometer for the filter to
//! level itself with (it decays as the filter corrects it, over τ_tilt). The model checks itself every sample: a body tilted beyond
//! 30°, rotating fast about a horizontal axis, or feeling a lateral or
//! vertical force the model cannot explain (yaw without the lateral force
//! the speed implies, translation without turning) is not driving. The
//! model then steps aside (no force is taken off: the generic filter
//! carries on) while it keeps estimating in the background, and comes back
//! once the motion has fitted a car for [`RETURN_S`].

use nalgebra::{Matrix3, Vector2, Vector3};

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

/// Largest rate of a parked car, smoothed over 0.2 s, rad/s (0.5°/s: the
/// gyro's bias is below it).
const MAX_PARKED_RATE: f64 = 0.5 * std::f64::consts::PI / 180.0;
/// Stood aside this long, s, the model forgets the car it saw.
const FORGET_S: f64 = 10.0;
/// A turn at this speed, m/s, shows a car.
const CONFIRM_SPEED: f64 = 3.0;
/// How long a speed counts as recent, s.
const RECENT_S: f64 = 3.0;
/// A car that was this fast moments ago may still be braking when the
/// model's speed reaches 0, m/s.
const BRAKING_SPEED: f64 = 4.0;
/// Farthest a module may sit from the axle the car turns about, m.
const LEVER_MAX_M: f64 = 2.0;

/// The car model's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CarConfig {
    /// Accelerometer noise plus what the model leaves out, g.
    pub accel_noise_g: f64,
    /// Longitudinal acceleration: its typical size, m/s².
    pub accel_sd_ms2: f64,
    /// Correlation time of the longitudinal acceleration, s.
    pub accel_tau_s: f64,
    /// How fast the filter around the model corrects its tilt, s.
    pub tilt_tau_s: f64,
}

/// Size of the filter's gravity error along x at the start, m/s² (0.3:
/// about 1.8°).
const TILT_SD_MS2: f64 = 0.3;
/// How fast that error can grow, m/s² per √s: only as fast as the gyro
/// drifts (0.02: about 0.1°/√s), so a force that sets in within seconds
/// is the car's acceleration, not the filter's tilt.
const TILT_WALK: f64 = 0.02;

/// Speed and acceleration of the car, and whether the motion is a car's.
#[derive(Clone, Debug)]
pub struct CarModel {
    cfg: CarConfig,
    /// Speed (m/s), longitudinal acceleration (m/s²) and the filter's
    /// gravity error along x (m/s²).
    x: Vector3<f64>,
    p: Matrix3<f64>,
    /// Smoothed force no car motion explains (body x scaled, y, z), and smoothed
    /// rotation rate about the horizontal body axes.
    misfit: Vector3<f64>,
    level_rate: Vector2<f64>,
    /// How long the motion has fitted a car, s.
    fits_s: f64,
    active: bool,
    still: Still,
    /// Yaw rate (rad/s) of the last sample and its smoothed rate of change
    /// (rad/s²).
    yaw: Option<f64>,
    yaw_accel: f64,
    /// Parked, by [`Still`], at the last sample.
    parked: bool,
    /// The highest speed of the last few seconds, decaying over
    /// [`RECENT_S`], m/s.
    recent_speed: f64,
    /// A turn has shown the speed since the model last stepped aside or
    /// the car last parked.
    seen_speed: bool,
    /// How long the model has stood aside, s.
    aside_s: f64,
    /// The decay factors of the last step's length.
    decay: Decay,
}

/// The three decay factors of a step, `exp(−dt/τ)`, made again only when
/// the step's length changes (a stream's steps are mostly one value).
#[derive(Clone, Copy, Debug)]
struct Decay {
    dt: f64,
    /// Of the longitudinal acceleration (`accel_tau_s`).
    accel: f64,
    /// Of the filter's gravity error (`tilt_tau_s`).
    tilt: f64,
    /// Of the recent speed ([`RECENT_S`]).
    recent: f64,
}

impl Decay {
    /// Nothing made yet: NaN throughout, which is also what a NaN step gives.
    const NONE: Decay = Decay {
        dt: f64::NAN,
        accel: f64::NAN,
        tilt: f64::NAN,
        recent: f64::NAN,
    };

    fn of(&mut self, dt: f64, cfg: &CarConfig) -> Decay {
        if self.dt.to_bits() != dt.to_bits() {
            *self = Decay {
                dt,
                accel: (-dt / cfg.accel_tau_s).exp(),
                tilt: (-dt / cfg.tilt_tau_s.max(1e-3)).exp(),
                recent: (-dt / RECENT_S).exp(),
            };
        }
        *self
    }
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
        let calm = self.rate.norm() < MAX_PARKED_RATE
            && (*fast - self.slow).norm() < 0.1
            && (self.slow.norm() - gravity.norm()).abs() < 0.05;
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
            x: Vector3::zeros(),
            p: Matrix3::from_diagonal(&Vector3::new(1.0, 0.25, TILT_SD_MS2 * TILT_SD_MS2)),
            misfit: Vector3::zeros(),
            level_rate: Vector2::zeros(),
            fits_s: RETURN_S,
            active: true,
            still: Still::default(),
            yaw: None,
            yaw_accel: 0.0,
            parked: false,
            recent_speed: 0.0,
            seen_speed: false,
            aside_s: 0.0,
            decay: Decay::NONE,
        }
    }

    /// Estimated speed, m/s.
    pub fn speed_ms(&self) -> f64 {
        self.x[0]
    }

    /// Whether the car is parked (engine vibration allowed): steady rate
    /// and force for a second, at a speed known to be near 0.
    pub fn parked(&self) -> bool {
        self.parked
    }

    /// Whether the car is stopped: its speed near 0 and not turning (a
    /// jolt may shake it).
    pub fn stopped(&self) -> bool {
        self.x[0] < 0.3 && self.still.rate.norm() < MAX_PARKED_RATE
    }

    /// Whether the car is driving: the model in use, a speed shown by a
    /// turn, and still above `min_ms` (m/s).
    pub fn driving(&self, min_ms: f64) -> bool {
        self.active && self.seen_speed && self.x[0] > min_ms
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
        if let Some(last) = self.yaw.filter(|_| dt > 0.0) {
            self.yaw_accel += ((w.z - last) / dt - self.yaw_accel) * (dt / SMOOTH_S).min(1.0);
        }
        self.yaw = Some(w.z);
        let r = f - gravity;
        // what no car explains: a lateral force without the yaw of a turn
        // (or against it, or needing an impossible speed), a vertical force
        let turn = w.z.abs() > TURN_RATE && r.y * w.z > 0.0 && (r.y / w.z) < MAX_SPEED;
        let lateral = if turn { 0.0 } else { r.y - self.x[0] * w.z };
        // and braking at a standstill: a car does not reverse at once, a
        // hand moving back and forth does
        // (a car braking to a stop from speed, whose speed in the model
        // ran out first, is still a car)
        self.recent_speed = self.x[0].max(self.recent_speed * self.decay.of(dt, &self.cfg).recent);
        let reversing = if self.x[0] <= 0.0 && self.recent_speed < BRAKING_SPEED && r.x < 0.0 {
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
        let still = self.still.update(f, gravity, w, dt);
        let rest = still || rest;
        let var = (self.cfg.accel_noise_g * G).powi(2);
        if !self.active {
            // the filter has felt forces no model took off: its tilt may
            // be off by anything since
            self.p[(2, 2)] = self.p[(2, 2)].max(TILT_SD_MS2 * TILT_SD_MS2);
        }
        if rest && self.x[0] < 0.5 + 2.0 * self.p[(0, 0)].sqrt() {
            self.measure(Vector3::new(1.0, 0.0, 0.0), -self.x[0], 0.01);
            self.measure(Vector3::new(0.0, 1.0, 0.0), -self.x[1], 0.01);
        } else {
            // a module ahead of the axle feels the yaw's own acceleration
            // across: while the turn changes, the speed is less certain
            let lever = (LEVER_MAX_M * self.yaw_accel).powi(2);
            self.measure(
                Vector3::new(w.z, 0.0, 0.0),
                r.y - self.x[0] * w.z,
                var + lever,
            );
        }
        // the filter's tilt is told apart from the car's acceleration only
        // by the speed that turns show; until a turn has shown one, the
        // model takes the whole force along x as acceleration
        if w.z.abs() > TURN_RATE && self.x[0] > CONFIRM_SPEED && self.p[(0, 0)] < 1.0 {
            self.seen_speed = true;
        }
        self.aside_s = if self.active { 0.0 } else { self.aside_s + dt };
        if self.aside_s > FORGET_S {
            self.seen_speed = false;
        }
        if self.seen_speed {
            self.measure(
                Vector3::new(0.0, 1.0, 1.0),
                r.x - self.x[1] - self.x[2],
                var,
            );
        } else {
            self.x[2] = 0.0;
            self.p[(2, 2)] = TILT_SD_MS2 * TILT_SD_MS2;
            self.p[(0, 2)] = 0.0;
            self.p[(2, 0)] = 0.0;
            self.p[(1, 2)] = 0.0;
            self.p[(2, 1)] = 0.0;
            self.measure(Vector3::new(0.0, 1.0, 0.0), r.x - self.x[1], var);
        }
        self.x[0] = self.x[0].clamp(0.0, MAX_SPEED);
        // still at a speed the model knows to be near 0 (a smooth cruise
        // is still too)
        self.parked = still && self.x[0] + 2.0 * self.p[(0, 0)].sqrt() < 0.5;
        if self.active {
            Vector3::new(self.x[1], self.x[0] * w.z, 0.0)
        } else {
            Vector3::zeros()
        }
    }

    fn propagate(&mut self, dt: f64) {
        let d = self.decay.of(dt, &self.cfg);
        let (phi, phi_b) = (d.accel, d.tilt);
        let f = Matrix3::new(1.0, dt, 0.0, 0.0, phi, 0.0, 0.0, 0.0, phi_b);
        self.x = f * self.x;
        self.p = f * self.p * f.transpose()
            + Matrix3::from_diagonal(&Vector3::new(
                SPEED_WALK * dt,
                self.cfg.accel_sd_ms2.powi(2) * (1.0 - phi * phi),
                TILT_WALK.powi(2) * dt,
            ));
    }

    fn measure(&mut self, h: Vector3<f64>, nu: f64, r: f64) {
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
            tilt_tau_s: 3.0,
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
    fn a_parked_car_leaves_the_filters_tilt_error_on_the_accelerometer() {
        let mut c = CarModel::new(cfg());
        // a turn at 10 m/s shows a car, which brakes to a stop ...
        let turn = Vector3::new(0.0, 0.0, 0.15);
        for _ in 0..500 {
            c.step(&(UP + Vector3::new(0.0, 1.5, 0.0)), &UP, &turn, 0.02, false);
        }
        let still = Vector3::zeros();
        for _ in 0..250 {
            c.step(
                &(UP + Vector3::new(-2.0, 0.0, 0.0)),
                &UP,
                &still,
                0.02,
                false,
            );
        }
        // ... and parks, with the filter's gravity 1° off in pitch: the
        // force along x is the filter's error, not the car's acceleration
        let off = G * 1f64.to_radians().sin();
        let tilted = UP + Vector3::new(-off, 0.0, 0.0);
        let mut out = Vector3::zeros();
        for _ in 0..500 {
            out = c.step(&UP, &tilted, &still, 0.02, false);
        }
        assert!(c.active());
        assert!(c.parked());
        assert!(out.x.abs() < 0.1 * off, "{out} of {off}");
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
