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
use headingd_core::protocol::hipnuc::{self, hi91::Hi91};
use headingd_core::protocol::vectornav::encoder::{self as vn, Check};
use headingd_core::protocol::witmotion::Scales;
use headingd_core::protocol::Protocol;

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

/// The byte stream of each simulated cycle, with its scenario time.
pub fn encode_cycles(
    sc: &super::Scenario,
    sim: &[super::SimSample],
    scales: &headingd_core::protocol::witmotion::Scales,
) -> Vec<(f64, Vec<u8>)> {
    sim.iter()
        .map(|s| {
            let mut b = Vec::with_capacity(64);
            super::stream::encode_sample(s, sc.send_time, scales, &mut b);
            (s.t_s, b)
        })
        .collect()
}

/// Auto-detection (in the core) against the streams the simulator writes.
#[cfg(test)]
mod detect_tests {
    use crate::sim::{emit, generate, Scenario};
    use headingd_core::protocol::witmotion::Scales;
    use headingd_core::protocol::{ModuleDecoder, Protocol, ProtocolSetting};
    use headingd_core::time::Timestamp;

    /// Random bytes (a fixed xorshift), as a wrong baud rate would give.
    fn garbage(n: usize, seed: u64) -> Vec<u8> {
        let mut x = seed | 1;
        (0..n)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                (x >> 24) as u8
            })
            .collect()
    }

    #[test]
    fn each_family_is_recognised_behind_garbage_and_loses_nothing() {
        let sc = Scenario::tumble();
        let sim = generate(&sc, 1);
        for p in Protocol::ALL {
            let mut bytes = garbage(3000, 99);
            for s in &sim[..50] {
                emit::encode(p, s, true, &Scales::default(), &mut bytes);
            }
            let mut fixed = ModuleDecoder::new(ProtocolSetting::Fixed(p), Scales::default());
            let mut auto = ModuleDecoder::new(ProtocolSetting::Auto, Scales::default());
            let (mut a, mut b) = (Vec::new(), Vec::new());
            for chunk in bytes.chunks(64) {
                fixed.push(chunk, Timestamp(0), &mut a);
                auto.push(chunk, Timestamp(0), &mut b);
            }
            fixed.finish(&mut a);
            auto.finish(&mut b);
            assert_eq!(auto.protocol(), Some(p));
            assert_eq!(a.len(), 50, "{p:?}");
            assert_eq!(a, b, "{p:?}: auto lost or changed samples");
            assert_eq!(auto.counters(), fixed.counters());
            assert!(auto.counters().dropped_bytes() >= 3000 - 20);
        }
    }

    #[test]
    fn garbage_alone_decides_nothing() {
        let mut d = ModuleDecoder::new(ProtocolSetting::Auto, Scales::default());
        let mut out = Vec::new();
        for seed in 1..20 {
            d.push(&garbage(10_000, seed), Timestamp(0), &mut out);
        }
        assert_eq!(d.protocol(), None);
        assert!(out.is_empty());
        assert_eq!(d.counters().bad_header, 190_000);
    }
}
