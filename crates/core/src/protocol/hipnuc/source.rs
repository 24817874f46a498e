//! HI91 frames → samples. One frame is one sample; its time field counts
//! from power-on, so samples take the host time of the read that completed
//! the frame. Checked frames with another payload count as `unknown_type`,
//! HI91 frames with bad values as `malformed` (whole frames, in bytes).

use super::{hi91::Hi91, Decoder};
use crate::protocol::{DecodeCounters, SampleSource};
use crate::sample::Sample;
use crate::time::Timestamp;
use nalgebra::Vector3;

/// HiPNUC bytes → samples.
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

fn v3(a: [f32; 3]) -> Vector3<f64> {
    Vector3::new(f64::from(a[0]), f64::from(a[1]), f64::from(a[2]))
}

impl SampleSource for Source {
    fn push(&mut self, bytes: &[u8], host_time: Timestamp, out: &mut Vec<Sample>) {
        self.decoder.push(bytes);
        while let Some(f) = self.decoder.next_frame() {
            if f.payload.first() != Some(&super::hi91::TAG) {
                self.decoder.counters_mut().unknown_type += f.len as u64;
                continue;
            }
            let Some(h) = Hi91::parse(&f.payload) else {
                self.decoder.counters_mut().malformed += f.len as u64;
                continue;
            };
            let mut s = Sample::empty(self.seq, host_time);
            self.seq += 1;
            s.accel_g = Some(v3(h.accel_g));
            s.gyro_dps = Some(v3(h.gyro_dps));
            s.mag_raw = Some(v3(h.mag_ut));
            s.temp_c = Some(f64::from(h.temp_c));
            s.module_euler_deg = Some(h.euler_deg.map(f64::from));
            s.quaternion = Some(h.quaternion.map(f64::from));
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
    use super::super::{frame, hi91};
    use super::*;

    #[test]
    fn frames_become_samples_and_others_are_counted() {
        let mut bytes = frame(&hi91::VECTOR_PAYLOAD);
        let other = frame(&[0x92, 1, 2, 3]);
        let short = frame(&hi91::VECTOR_PAYLOAD[..40]);
        bytes.extend_from_slice(&other);
        bytes.extend_from_slice(&short);
        bytes.extend_from_slice(&frame(&hi91::VECTOR_PAYLOAD));
        let mut src = Source::new();
        let mut out = Vec::new();
        src.push(&bytes, Timestamp(7), &mut out);
        assert_eq!(out.len(), 2);
        let s = &out[0];
        assert_eq!(s.accel_g, Some(Vector3::new(0.0, 0.0, 1.0)));
        assert_eq!(s.gyro_dps, Some(Vector3::new(1.5, -2.5, 0.25)));
        assert_eq!(s.mag_raw, Some(Vector3::new(20.0, -5.0, -40.0)));
        assert_eq!(s.temp_c, Some(25.0));
        assert_eq!(s.time, Timestamp(7));
        let c = src.counters();
        assert_eq!(c.frames, 4);
        assert_eq!(c.unknown_type, other.len() as u64);
        assert_eq!(c.malformed, short.len() as u64);
    }
}
