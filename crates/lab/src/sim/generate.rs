//! Turns a [`Scenario`] into the samples a module would send, with the truth
//! beside each.

use super::motion::heading_pitch_roll_deg;
use super::rng::Rng;
use super::scenario::Scenario;
use headingd_core::time::Timestamp;
use nalgebra::{Matrix3, Vector3};

/// One output cycle of the simulated module, and what was true at the time.
#[derive(Clone, Debug, PartialEq)]
pub struct SimSample {
    pub t_s: f64,
    pub time: Timestamp,
    /// What the module sends.
    pub accel_g: Vector3<f64>,
    pub gyro_dps: Vector3<f64>,
    pub mag_counts: [i16; 3],
    /// Truth, degrees: heading from true north and from magnetic north
    /// (both clockwise), pitch, roll.
    pub heading_deg: f64,
    pub mheading_deg: f64,
    pub pitch_deg: f64,
    pub roll_deg: f64,
}

fn noise3(rng: &mut Rng, sigma: f64) -> Vector3<f64> {
    if sigma == 0.0 {
        return Vector3::zeros();
    }
    Vector3::new(rng.normal(), rng.normal(), rng.normal()) * sigma
}

/// Sub-samples a reading averaged over its period is the mean of.
const AVERAGED_OVER: usize = 8;

/// What the sensors see at `t_s`, noise-free, the body turned by `r` (body
/// → ENU) then: the body field (before the soft and hard iron), the
/// specific force (g) and the body rate (°/s, the gyro's delay applied).
fn at_instant(
    sc: &Scenario,
    t_s: f64,
    r: &Matrix3<f64>,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let disturbed = sc.disturbance.filter(|d| t_s >= d.start_s && t_s < d.end_s);
    let field = sc.field_enu * disturbed.map_or(1.0, |d| d.factor);
    let h_body = r.transpose() * field;
    let vibration =
        Vector3::new(0.3, 0.5, 1.0) * sc.vibration_g * (std::f64::consts::TAU * 13.7 * t_s).sin();
    // a bump: a tenth of a second of vertical jolt, about every 5 s
    let bump = if sc.bumps_g > 0.0 && (t_s * 10.0).floor() as u64 % 50 == 17 {
        Vector3::z() * sc.bumps_g * (t_s * 31.4).sin().signum()
    } else {
        Vector3::zeros()
    };
    let accel_g = r.transpose() * Vector3::z()
        + sc.motion.kinematic_accel_ms2(t_s) / headingd_core::geometry::G_MS2
        + vibration
        + bump;
    let gyro_dps = sc.motion.body_rate_dps((t_s - sc.gyro_delay_s).max(0.0));
    (h_body, accel_g, gyro_dps)
}

/// [`at_instant`] at `t_s` (when the body is turned by `r`), or its mean
/// over the period before it for a module whose readings are `averaged`.
fn reading(
    sc: &Scenario,
    t_s: f64,
    r: &Matrix3<f64>,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    if !sc.averaged {
        return at_instant(sc, t_s, r);
    }
    let dt = 1.0 / sc.rate_hz;
    let mut sum = (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
    for i in 0..AVERAGED_OVER {
        let t = (t_s - dt + (i as f64 + 0.5) * dt / AVERAGED_OVER as f64).max(0.0);
        let (h, a, g) = at_instant(sc, t, &sc.motion.body_to_enu(t));
        sum = (sum.0 + h, sum.1 + a, sum.2 + g);
    }
    let n = AVERAGED_OVER as f64;
    (sum.0 / n, sum.1 / n, sum.2 / n)
}

/// All samples of a scenario for one noise seed.
pub fn generate(sc: &Scenario, seed: u64) -> Vec<SimSample> {
    let mut rng = Rng::new(seed);
    let decl = sc.declination_deg();
    (0..sc.samples())
        .map(|k| {
            let t_s = k as f64 / sc.rate_hz;
            let r = sc.motion.body_to_enu(t_s);
            let (heading_deg, pitch_deg, roll_deg) = heading_pitch_roll_deg(&r);
            let mheading_deg = (heading_deg - decl).rem_euclid(360.0);
            let (h_body, accel_clean, gyro_clean) = reading(sc, t_s, &r);
            let added = sc
                .iron_change
                .filter(|c| t_s >= c.start_s)
                .map_or(Vector3::zeros(), |c| c.h0_add);
            let raw = sc.m_inv * h_body + sc.h0 + added + noise3(&mut rng, sc.mag_noise);
            let counts =
                (raw * sc.counts_per_unit).map(|v| v.round().clamp(-32768.0, 32767.0) as i16);
            let accel_g = accel_clean + noise3(&mut rng, sc.accel_noise_g);
            let gyro_dps = gyro_clean + sc.gyro_bias_dps + noise3(&mut rng, sc.gyro_noise_dps);
            SimSample {
                t_s,
                time: sc.start.add_secs(if sc.time_jitter_s > 0.0 {
                    t_s + sc.time_jitter_s * noise3(&mut rng, 1.0).x
                } else {
                    t_s
                }),
                accel_g,
                gyro_dps,
                mag_counts: [counts.x, counts.y, counts.z],
                heading_deg,
                mheading_deg,
                pitch_deg,
                roll_deg,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_averaged_module_reads_half_a_period_late() {
        let sc = Scenario {
            accel_noise_g: 0.0,
            gyro_noise_dps: 0.0,
            ..Scenario::tumble()
        };
        let avg = Scenario {
            averaged: true,
            ..sc.clone()
        };
        let (instant, averaged) = (generate(&sc, 1), generate(&avg, 1));
        let dt = 1.0 / sc.rate_hz;
        let (mut at_t, mut half_before) = (0.0, 0.0);
        for (k, s) in averaged.iter().enumerate().skip(10).take(600) {
            at_t += (s.accel_g - instant[k].accel_g).norm();
            let t = s.t_s - dt / 2.0;
            let (_, a, _) = at_instant(&sc, t, &sc.motion.body_to_enu(t));
            half_before += (s.accel_g - a).norm();
        }
        // the mean over the period is the value at its middle, to second order
        assert!(half_before < 0.1 * at_t, "{half_before} vs {at_t}");
        // the samples' times, truth and noise draws are the instant module's
        assert!(averaged.iter().zip(&instant).all(|(a, i)| a.t_s == i.t_s
            && a.heading_deg == i.heading_deg
            && a.roll_deg == i.roll_deg));
    }
}
