//! `$VNYMR` lines → samples. One line is one sample; the line carries no
//! time, so samples take the host time of the read that completed the line.
//! The field goes to `mag_raw` in counts of the line's last printed digit
//! (10⁻⁴ G = 0.1 mG), so that, as for the binary modules, one raw unit is
//! the resolution: the calibrator's noise model counts quantisation in raw
//! units.
//! Checked lines of other kinds count as `unknown_type`, `$VNYMR` lines with
//! bad fields as `malformed` (whole lines, in bytes).

use super::{ymr::Ymr, Decoder};
use crate::protocol::{DecodeCounters, SampleSource};
use crate::sample::Sample;
use crate::time::Timestamp;
use nalgebra::Vector3;

/// Raw units per Gauss: the resolution of `$VNYMR`'s four decimals.
pub const COUNTS_PER_GAUSS: f64 = 1e4;

/// VectorNav bytes → samples.
#[derive(Debug, Default)]
pub struct Source {
    decoder: Decoder,
    seq: u64,
}

impl Source {
    /// A source with nothing decoded yet.
    pub fn new() -> Source {
        Source::default()
    }
}

impl SampleSource for Source {
    fn push(&mut self, bytes: &[u8], host_time: Timestamp, out: &mut Vec<Sample>) {
        self.decoder.push(bytes);
        while let Some(line) = self.decoder.next_line() {
            if !line.body.starts_with(super::ymr::TAG) {
                self.decoder.counters_mut().unknown_type += line.len as u64;
                continue;
            }
            let Some(y) = Ymr::parse(&line.body) else {
                self.decoder.counters_mut().malformed += line.len as u64;
                continue;
            };
            let b = y.to_body();
            let mut s = Sample::empty(self.seq, host_time);
            self.seq += 1;
            s.accel_g = Some(Vector3::from(b.accel_g));
            s.gyro_dps = Some(Vector3::from(b.gyro_dps));
            s.mag_raw = Some(Vector3::from(b.mag_gauss) * COUNTS_PER_GAUSS);
            s.module_euler_deg = Some([y.roll_deg, y.pitch_deg, y.yaw_deg]);
            out.push(s);
        }
    }

    fn finish(&mut self, _out: &mut Vec<Sample>) {}

    fn counters(&self) -> DecodeCounters {
        self.decoder.counters()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::vectornav::encoder::{line, Check};

    #[test]
    fn lines_become_samples_in_our_axes_and_others_are_counted() {
        let ymr = "VNYMR,+006.380,+000.023,-001.953,+1.0640,-0.2531,+3.0614,+00.005,+00.344,-09.758,-0.001222,-0.000450,-0.001218";
        let other = line("VNQMR,1,2", Check::Xor);
        let bad = line("VNYMR,1,2,3", Check::Xor);
        let mut bytes = line(ymr, Check::Xor).into_bytes();
        bytes.extend_from_slice(other.as_bytes());
        bytes.extend_from_slice(bad.as_bytes());
        bytes.extend_from_slice(line(ymr, Check::Crc).as_bytes());
        let mut src = Source::new();
        let mut out = Vec::new();
        src.push(&bytes, Timestamp(42), &mut out);
        assert_eq!(out.len(), 2);
        let s = &out[1];
        assert_eq!(s.seq, 1);
        assert_eq!(s.time, Timestamp(42));
        assert!(!s.module_time);
        assert!(s.accel_g.unwrap().z > 0.99);
        let m = s.mag_raw.unwrap();
        assert!(
            (m - Vector3::new(10_640.0, 2_531.0, -30_614.0)).norm() < 1e-9,
            "{m}"
        );
        let c = src.counters();
        assert_eq!(c.frames, 4);
        assert_eq!(c.unknown_type, other.len() as u64);
        assert_eq!(c.malformed, bad.len() as u64);
        assert_eq!(c.dropped_bytes(), (other.len() + bad.len()) as u64);
    }
}
