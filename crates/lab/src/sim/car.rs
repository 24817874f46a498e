//! A car's drive: speed and yaw rate by legs (parked, accelerating, turning
//! at realistic rates, braking, stopping), smoothed over one second so that
//! nothing is a step, plus road grade and camber and the body's own lean
//! (outward in turns, nose down when braking). The lap is tabulated once at
//! 1 ms and interpolated.
//!
//! A car's specific force is not gravity: along the body it feels
//! `dv/dt`, across it `v · yaw rate` (a left turn pushes toward +y, left),
//! and a module mounted ahead of the rear axle feels its own centripetal and
//! tangential acceleration on top ([`CarState::kinematic_accel_ms2`]).
//! Road bumps come from the scenario's noise (`Scenario::bumps_g`).

use nalgebra::Vector3;
use std::sync::OnceLock;

/// Legs: (seconds, yaw rate °/s counter-clockwise, longitudinal m/s²).
/// Speeds: 0 → 12 → 6 → 12 → 0 (stop) → 12 → 0 m/s; lateral force up to
/// 0.26 g, about 0.14 g in most turns.
const LEGS: [(f64, f64, f64); 20] = [
    (10.0, 0.0, 0.0),
    (8.0, 0.0, 1.5),
    (10.0, 0.0, 0.0),
    (11.25, 8.0, 0.0),
    (8.0, 0.0, 0.0),
    (4.0, 0.0, -1.5),
    (15.0, -12.0, 0.0),
    (4.0, 0.0, 1.5),
    (10.0, 0.0, 0.0),
    (22.5, 8.0, 0.0),
    (6.0, 0.0, -2.0),
    (5.0, 0.0, 0.0),
    (6.0, 0.0, 2.0),
    (15.0, 0.0, 0.0),
    (11.25, -8.0, 0.0),
    (20.0, 0.0, 0.0),
    (7.5, 12.0, 0.0),
    (10.0, 0.0, 0.0),
    (4.0, 0.0, -3.0),
    (2.5, 0.0, 0.0),
];

const STEP_S: f64 = 0.001;
/// Body lean per g of specific force: degrees.
const ROLL_PER_G: f64 = 4.0;
const PITCH_PER_G: f64 = 3.0;
const G: f64 = 9.806_65;

/// The car at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CarState {
    /// Counter-clockwise from north, degrees (PSINS yaw).
    pub yaw_deg: f64,
    pub yaw_rate_dps: f64,
    /// Yaw acceleration, °/s².
    pub yaw_accel_dps2: f64,
    pub speed_ms: f64,
    pub accel_ms2: f64,
    /// Distance driven, m (the road's shape is a function of it).
    pub distance_m: f64,
}

/// Where the module sits: this far ahead of the rear axle (the point the
/// car turns about), m. Its own centripetal and tangential accelerations
/// are what a model of the car's centre does not know about.
const LEVER_ARM_M: f64 = 1.5;

impl CarState {
    /// Acceleration of the car's rear axle in body axes (x forward, y left,
    /// z up), m/s²: `dv/dt` along, `v · yaw rate` across.
    pub fn axle_accel_ms2(&self) -> Vector3<f64> {
        Vector3::new(
            self.accel_ms2,
            self.speed_ms * self.yaw_rate_dps.to_radians(),
            0.0,
        )
    }

    /// Acceleration at the module: the axle's, plus the lever arm's
    /// `-ω² r` along and `dω/dt · r` across.
    pub fn kinematic_accel_ms2(&self) -> Vector3<f64> {
        let w = self.yaw_rate_dps.to_radians();
        let dw = self.yaw_accel_dps2.to_radians();
        self.axle_accel_ms2() + Vector3::new(-w * w * LEVER_ARM_M, dw * LEVER_ARM_M, 0.0)
    }

    /// Pitch and roll of the body, degrees: road (grade and camber, which
    /// change with distance, so a parked car keeps its attitude) plus lean.
    pub fn pitch_roll_deg(&self, tilt_deg: f64) -> (f64, f64) {
        let w = |length_m: f64| std::f64::consts::TAU * self.distance_m / length_m;
        let a = self.axle_accel_ms2() / G;
        let pitch = tilt_deg * (w(400.0) + 0.3).sin() + PITCH_PER_G * a.x;
        // a left turn (a.y > 0) leans the body right: right side down
        let roll = 0.75 * tilt_deg * (w(250.0) + 0.7).sin() + ROLL_PER_G * a.y;
        (pitch, roll)
    }
}

struct Table {
    lap_s: f64,
    yaw_per_lap: f64,
    distance_per_lap: f64,
    /// (yaw, yaw rate, speed, accel, distance) every STEP_S over one lap.
    rows: Vec<[f64; 5]>,
}

fn table() -> &'static Table {
    static T: OnceLock<Table> = OnceLock::new();
    T.get_or_init(|| {
        let lap_s: f64 = LEGS.iter().map(|l| l.0).sum();
        let n = (lap_s / STEP_S).round() as usize;
        // piecewise-constant inputs, then a 1 s moving average
        let raw: Vec<(f64, f64)> = (0..n)
            .map(|i| {
                let t = i as f64 * STEP_S;
                let mut acc = 0.0;
                for (d, r, a) in LEGS {
                    if t < acc + d {
                        return (r, a);
                    }
                    acc += d;
                }
                (0.0, 0.0)
            })
            .collect();
        let half = (0.5 / STEP_S) as usize;
        let smooth = |k: usize, f: &dyn Fn(&(f64, f64)) -> f64| {
            let lo = k.saturating_sub(half);
            let hi = (k + half).min(n - 1);
            raw[lo..=hi].iter().map(f).sum::<f64>() / (hi - lo + 1) as f64
        };
        let mut rows = Vec::with_capacity(n);
        let (mut yaw, mut v, mut dist) = (0.0, 0.0f64, 0.0);
        for k in 0..n {
            let r = smooth(k, &|x| x.0);
            let a = if v <= 0.0 {
                smooth(k, &|x| x.1).max(0.0)
            } else {
                smooth(k, &|x| x.1)
            };
            rows.push([yaw, r, v, a, dist]);
            yaw += r * STEP_S;
            dist += v * STEP_S;
            v = (v + a * STEP_S).max(0.0);
        }
        Table {
            lap_s,
            yaw_per_lap: yaw,
            distance_per_lap: dist,
            rows,
        }
    })
}

/// The car at `t_s` (laps repeat, each continuing the last one's heading).
pub fn state(t_s: f64) -> CarState {
    let tb = table();
    let laps = (t_s.max(0.0) / tb.lap_s).floor();
    let tl = t_s.max(0.0) - laps * tb.lap_s;
    let x = tl / STEP_S;
    let i = (x.floor() as usize).min(tb.rows.len() - 2);
    let f = (x - i as f64).clamp(0.0, 1.0);
    let lerp = |j: usize| tb.rows[i][j] * (1.0 - f) + tb.rows[i + 1][j] * f;
    CarState {
        yaw_deg: laps * tb.yaw_per_lap + lerp(0),
        yaw_rate_dps: lerp(1),
        yaw_accel_dps2: (tb.rows[i + 1][1] - tb.rows[i][1]) / STEP_S,
        speed_ms: lerp(2).max(0.0),
        accel_ms2: lerp(3),
        distance_m: laps * tb.distance_per_lap + lerp(4),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lap_parks_drives_turns_and_stops() {
        let tb = table();
        assert!((tb.lap_s - 190.0).abs() < 1e-9);
        assert!(state(5.0).speed_ms < 1e-9, "parked at the start");
        assert!(
            (state(25.0).speed_ms - 12.0).abs() < 0.05,
            "{}",
            state(25.0).speed_ms
        );
        // the first left turn: 8°/s at 12 m/s, about 0.17 g to the left
        let s = state(35.0);
        assert!((s.yaw_rate_dps - 8.0).abs() < 1e-6);
        let lat_g = s.axle_accel_ms2().y / G;
        assert!((lat_g - 0.171).abs() < 0.01, "{lat_g}");
        // net turn over a lap: +90°
        assert!((tb.yaw_per_lap - 90.0).abs() < 0.5, "{}", tb.yaw_per_lap);
        // stopped again at the lap's end
        assert!(state(189.0).speed_ms < 0.05, "{}", state(189.0).speed_ms);
        // continuous across the lap boundary
        assert!((state(190.0 - 1e-6).yaw_deg - state(190.0).yaw_deg).abs() < 1e-3);
    }
}
