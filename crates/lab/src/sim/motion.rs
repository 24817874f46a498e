//! Motion profiles: the attitude of the body as a function of time.
//!
//! Angles follow the PSINS toolbox the paper builds on: `[pitch, roll, yaw]`
//! with yaw counter-clockwise about "up", body axes right-forward-up, and
//! `Cnb = Rz(yaw)·Rx(pitch)·Ry(roll)`. [`Motion::body_to_enu`] converts to
//! our body frame (x forward, y left, z up).

use nalgebra::{Matrix3, Rotation3, Vector3};

/// Piecewise-constant Euler-angle rates, `[pitch, roll, yaw]` in °/s, each
/// held until `until_s`.
#[derive(Clone, Debug, PartialEq)]
pub struct Segment {
    pub until_s: f64,
    pub rates_dps: [f64; 3],
}

#[derive(Clone, Debug, PartialEq)]
pub enum Motion {
    /// The paper's Table 1 style: integrate piecewise-constant Euler rates.
    EulerRates(Vec<Segment>),
    /// A smooth tumble through most orientations (sums of sinusoids), for
    /// the general case: pitch within ±55°, roll through ±160°, yaw turning.
    Tumble,
    /// Driving: turns at realistic yaw rates between straight stretches
    /// (`DRIVE_LEGS`, repeated), pitch and roll within ±`tilt_deg` (slow
    /// sinusoids: road grade, camber).
    Drive { tilt_deg: f64 },
    /// A car ([`super::car`]): speed, turns, stops, and the specific force
    /// they cause; pitch and roll from the road (±`tilt_deg`) and the lean.
    Car { tilt_deg: f64 },
}

/// A drive's legs: (seconds, yaw rate °/s counter-clockwise). One lap takes
/// 120 s and turns through every heading.
pub const DRIVE_LEGS: [(f64, f64); 12] = [
    (10.0, 0.0),
    (6.0, 15.0),
    (12.0, 0.0),
    (6.0, 20.0),
    (8.0, 0.0),
    (9.0, 20.0),
    (15.0, 0.0),
    (12.0, -15.0),
    (10.0, 0.0),
    (8.0, 25.0),
    (14.0, 0.0),
    (10.0, -18.0),
];

fn drive_yaw_deg(t_s: f64) -> f64 {
    let lap: f64 = DRIVE_LEGS.iter().map(|l| l.0).sum();
    let per_lap: f64 = DRIVE_LEGS.iter().map(|l| l.0 * l.1).sum();
    let laps = (t_s / lap).floor();
    let mut yaw = laps * per_lap;
    let mut t = t_s - laps * lap;
    for (d, r) in DRIVE_LEGS {
        let dt = t.min(d);
        yaw += r * dt;
        t -= dt;
        if t <= 0.0 {
            break;
        }
    }
    yaw
}

/// Table 1 of the paper (section 3.1), columns read as [pitch, roll, yaw].
pub fn paper_table1() -> Vec<Segment> {
    let s = |until_s, p, r, y| Segment {
        until_s,
        rates_dps: [p, r, y],
    };
    vec![
        s(10.0, 0.0, 0.0, 0.0),
        s(19.0, 1.0, 1.0, 40.0),
        s(29.0, 1.0, 1.0, 0.0),
        s(39.0, -1.0, 1.0, 1.0),
        s(49.0, 0.0, 4.0, 0.0),
        s(59.0, 0.0, -4.0, 0.0),
        s(77.0, 0.0, 0.0, -10.0),
        s(87.0, 1.0, 1.0, 0.0),
        s(97.0, -1.0, 1.0, 1.0),
        s(115.0, 0.0, 0.0, -10.0),
        s(125.0, 1.0, 1.0, 0.0),
        s(135.0, -1.0, 1.0, 1.0),
        s(145.0, 1.0, 1.0, 0.0),
        s(155.0, -1.0, 1.0, 1.0),
        s(173.0, 0.0, 0.0, 10.0),
        s(200.0, 0.0, 0.0, 0.0),
    ]
}

impl Motion {
    /// PSINS angles `[pitch, roll, yaw]` in degrees at `t_s`.
    pub fn psins_angles_deg(&self, t_s: f64) -> [f64; 3] {
        match self {
            Motion::EulerRates(segs) => {
                let mut a = [0.0; 3];
                let mut from = 0.0;
                for seg in segs {
                    let dt = (t_s.min(seg.until_s) - from).max(0.0);
                    for (ai, r) in a.iter_mut().zip(seg.rates_dps) {
                        *ai += r * dt;
                    }
                    if t_s <= seg.until_s {
                        break;
                    }
                    from = seg.until_s;
                }
                a
            }
            Motion::Tumble => {
                let w = |period: f64| std::f64::consts::TAU * t_s / period;
                [
                    55.0 * w(41.0).sin(),
                    160.0 * (w(29.0) + 0.5).sin(),
                    12.0 * t_s + 30.0 * w(53.0).sin(),
                ]
            }
            Motion::Car { tilt_deg } => {
                let c = super::car::state(t_s);
                let (pitch, roll) = c.pitch_roll_deg(*tilt_deg);
                [pitch, roll, c.yaw_deg]
            }
            Motion::Drive { tilt_deg } => {
                let w = |period: f64| std::f64::consts::TAU * t_s / period;
                [
                    tilt_deg * w(23.0).sin(),
                    tilt_deg * (w(13.0) + 1.0).sin(),
                    drive_yaw_deg(t_s),
                ]
            }
        }
    }

    /// Rotation taking our body axes (x forward, y left, z up) to east-north-up.
    pub fn body_to_enu(&self, t_s: f64) -> Matrix3<f64> {
        let [p, r, y] = self.psins_angles_deg(t_s).map(f64::to_radians);
        let cnb = Rotation3::from_axis_angle(&Vector3::z_axis(), y)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), p)
            * Rotation3::from_axis_angle(&Vector3::y_axis(), r);
        // our (forward, left, up) expressed in PSINS (right, forward, up)
        let flu_to_rfu = Matrix3::new(0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
        cnb.matrix() * flu_to_rfu
    }

    /// Acceleration of the body other than gravity, body axes, m/s².
    pub fn kinematic_accel_ms2(&self, t_s: f64) -> Vector3<f64> {
        match self {
            Motion::Car { .. } => super::car::state(t_s).kinematic_accel_ms2(),
            _ => Vector3::zeros(),
        }
    }

    /// Body angular rate (our axes), °/s, by a central difference.
    pub fn body_rate_dps(&self, t_s: f64) -> Vector3<f64> {
        let d = 1e-5;
        let r = self.body_to_enu(t_s);
        let w = (r.transpose() * self.body_to_enu(t_s + d)
            - r.transpose() * self.body_to_enu(t_s - d))
            / (2.0 * d);
        // w ≈ [ω×]; take the skew part
        Vector3::new(
            w[(2, 1)] - w[(1, 2)],
            w[(0, 2)] - w[(2, 0)],
            w[(1, 0)] - w[(0, 1)],
        )
        .map(|v| (v / 2.0).to_degrees())
    }
}

pub use headingd_core::geometry::heading_pitch_roll_deg;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_profile_ends_where_the_paper_says() {
        let m = Motion::EulerRates(paper_table1());
        let [p, r, y] = m.psins_angles_deg(200.0);
        assert!((p - 9.0).abs() < 1e-9 && (r - 89.0).abs() < 1e-9 && (y - 220.0).abs() < 1e-9);
    }

    #[test]
    fn psins_angles_map_to_our_conventions() {
        // yaw 30° counter-clockwise = heading 330°; pitch and roll keep their sign
        let m = Motion::EulerRates(vec![Segment {
            until_s: 1.0,
            rates_dps: [10.0, 20.0, 30.0],
        }]);
        let (h, p, r) = heading_pitch_roll_deg(&m.body_to_enu(1.0));
        assert!((h - 330.0).abs() < 1e-9, "{h}");
        assert!((p - 10.0).abs() < 1e-9, "{p}");
        assert!((r - 20.0).abs() < 1e-9, "{r}");
    }

    #[test]
    fn a_drive_lap_turns_through_every_heading_with_small_tilts() {
        let m = Motion::Drive { tilt_deg: 3.0 };
        let mut seen = [false; 36];
        for k in 0..1200 {
            let t = k as f64 * 0.1;
            let (h, p, r) = heading_pitch_roll_deg(&m.body_to_enu(t));
            assert!(p.abs() <= 3.0 + 1e-9 && r.abs() <= 3.0 + 1e-9);
            seen[(h / 10.0) as usize % 36] = true;
        }
        assert!(seen.iter().all(|&s| s), "{seen:?}");
    }

    #[test]
    fn body_rate_of_a_pure_yaw_turn() {
        let m = Motion::EulerRates(vec![Segment {
            until_s: 10.0,
            rates_dps: [0.0, 0.0, 40.0],
        }]);
        let w = m.body_rate_dps(5.0);
        assert!((w - Vector3::new(0.0, 0.0, 40.0)).norm() < 1e-4, "{w}");
    }
}
