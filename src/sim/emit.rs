//! The simulated module's bytes in each family's protocol, so that every
//! decoder can be driven end to end exactly like the WitMotion one.
//!
//! Units as each module sends them: WitMotion counts (via [`super::stream`]);
//! VectorNav Gauss (1 count = 10⁻⁴ G, exact in its four decimals, which the
//! decoder turns back into the same counts), m/s² and rad/s in NED axes; HiPNUC µT (1 count = 0.01 µT), g and °/s. The
//! calibrator divides out the scale, so headings do not depend on the unit.

use super::generate::SimSample;
use super::scenario::Scenario;
use super::stream;
use crate::protocol::hipnuc::{self, hi91::Hi91};
use crate::protocol::vectornav::encoder::{self as vn, Check};
use crate::protocol::witmotion::Scales;
use crate::protocol::Protocol;

/// Gauss per simulated count in `$VNYMR`.
pub const VN_GAUSS_PER_COUNT: f64 = 1e-4;
/// µT per simulated count in HI91.
pub const HI91_UT_PER_COUNT: f64 = 0.01;

fn counts(s: &SimSample) -> [f64; 3] {
    s.mag_counts.map(f64::from)
}

/// One output cycle of `s` in `protocol`. `send_time` applies to WitMotion
/// only (the others carry no date).
pub fn encode(
    protocol: Protocol,
    s: &SimSample,
    send_time: bool,
    scales: &Scales,
    out: &mut Vec<u8>,
) {
    match protocol {
        Protocol::Witmotion => stream::encode_sample(s, send_time, scales, out),
        Protocol::Vectornav => {
            let l = vn::from_body(
                s.accel_g.into(),
                s.gyro_dps.into(),
                counts(s).map(|c| c * VN_GAUSS_PER_COUNT),
                [s.heading_deg, s.pitch_deg, s.roll_deg],
                Check::Crc,
            );
            out.extend_from_slice(l.as_bytes());
        }
        Protocol::Hipnuc => {
            let f = |v: nalgebra::Vector3<f64>| [v.x as f32, v.y as f32, v.z as f32];
            let h = Hi91 {
                status: 0,
                temp_c: 25,
                pressure_pa: 101_325.0,
                time_ms: (s.t_s * 1000.0).round() as u32,
                accel_g: f(s.accel_g),
                gyro_dps: f(s.gyro_dps),
                mag_ut: counts(s).map(|c| (c * HI91_UT_PER_COUNT) as f32),
                euler_deg: [s.roll_deg as f32, s.pitch_deg as f32, s.heading_deg as f32],
                quaternion: [1.0, 0.0, 0.0, 0.0],
            };
            out.extend_from_slice(&hipnuc::frame(&h.encode()));
        }
    }
}

/// Every cycle of a run in `protocol`, with its scenario time (the
/// counterpart of `scenario_run::encode_cycles`, which is WitMotion).
pub fn encode_cycles_as(
    protocol: Protocol,
    sc: &Scenario,
    sim: &[SimSample],
    scales: &Scales,
) -> Vec<(f64, Vec<u8>)> {
    sim.iter()
        .map(|s| {
            let mut b = Vec::with_capacity(160);
            encode(protocol, s, sc.send_time, scales, &mut b);
            (s.t_s, b)
        })
        .collect()
}
