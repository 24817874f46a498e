//! Turns a [`Scenario`] into the samples a module would send, with the truth
//! beside each.

use super::motion::heading_pitch_roll_deg;
use super::rng::Rng;
use super::scenario::Scenario;
use headingd_core::time::Timestamp;
use nalgebra::Vector3;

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
            let disturbed = sc.disturbance.filter(|d| t_s >= d.start_s && t_s < d.end_s);
            let field = sc.field_enu * disturbed.map_or(1.0, |d| d.factor);
            let h_body = r.transpose() * field;
            let added = sc
                .iron_change
                .filter(|c| t_s >= c.start_s)
                .map_or(Vector3::zeros(), |c| c.h0_add);
            let raw = sc.m_inv * h_body + sc.h0 + added + noise3(&mut rng, sc.mag_noise);
            let counts =
                (raw * sc.counts_per_unit).map(|v| v.round().clamp(-32768.0, 32767.0) as i16);
            let vibration = Vector3::new(0.3, 0.5, 1.0)
                * sc.vibration_g
                * (std::f64::consts::TAU * 13.7 * t_s).sin();
            // a bump: a tenth of a second of vertical jolt, about every 5 s
            let bump = if sc.bumps_g > 0.0 && (t_s * 10.0).floor() as u64 % 50 == 17 {
                Vector3::z() * sc.bumps_g * (t_s * 31.4).sin().signum()
            } else {
                Vector3::zeros()
            };
            let accel_g = r.transpose() * Vector3::z()
                + sc.motion.kinematic_accel_ms2(t_s) / headingd_core::geometry::G_MS2
                + vibration
                + bump
                + noise3(&mut rng, sc.accel_noise_g);
            let gyro_dps = sc.motion.body_rate_dps((t_s - sc.gyro_delay_s).max(0.0))
                + sc.gyro_bias_dps
                + noise3(&mut rng, sc.gyro_noise_dps);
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
