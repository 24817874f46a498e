//! The module's byte stream for simulated samples, and the truth lines.

use super::generate::SimSample;
use headingd_core::protocol::witmotion::{encoder, Scales};
use headingd_core::report::round;

/// One output cycle as the module sends it: [time], accel, gyro, angle, mag.
pub fn encode_sample(s: &SimSample, send_time: bool, scales: &Scales, out: &mut Vec<u8>) {
    if send_time {
        out.extend_from_slice(&encoder::time(s.time));
    }
    out.extend_from_slice(&encoder::accel(s.accel_g.into(), 25.0, scales));
    out.extend_from_slice(&encoder::gyro(s.gyro_dps.into(), scales));
    // the module's own yaw is counter-clockwise positive
    out.extend_from_slice(&encoder::angle(s.roll_deg, s.pitch_deg, -s.heading_deg));
    out.extend_from_slice(&encoder::mag(s.mag_counts, 25.0));
}

/// The `--truth` line of one sample: its time and true attitude.
pub fn truth_line(s: &SimSample) -> String {
    format!(
        "{{\"time\":\"{}\",\"t_s\":{},\"heading\":{},\"mheading\":{},\"pitch\":{},\"roll\":{}}}\n",
        s.time,
        round(s.t_s, 3),
        round(s.heading_deg, 4),
        round(s.mheading_deg, 4),
        round(s.pitch_deg, 4),
        round(s.roll_deg, 4)
    )
}
