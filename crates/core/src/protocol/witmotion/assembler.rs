//! Groups the packets of one output cycle into one [`Sample`].
//!
//! A module sends a cycle as a burst in ascending type order (50, 51, 52, 53,
//! 54, ...), so a type that is not above the previous one starts a new cycle.
//! After one complete cycle the assembler knows the cycle's last type and
//! emits a sample as soon as that packet arrives, instead of waiting for the
//! next burst. If a cycle loses packets it is emitted when the next one
//! starts; if the module's content changes the cycle is learned again.
//! Register read replies (0x5F) are not part of a cycle and are ignored.

use crate::protocol::witmotion::Packet;
use crate::sample::Sample;
use crate::time::Timestamp;
use nalgebra::Vector3;

/// Collects the packets of one output cycle into one sample.
#[derive(Debug, Default)]
pub struct Assembler {
    group: Option<Group>,
    /// The last type of a full cycle, once learned.
    cycle_last: Option<u8>,
    /// Consecutive cycles that ended below `cycle_last` (content shrank?).
    short_cycles: u32,
    /// The last type of the group emitted most recently.
    emitted_last: Option<u8>,
    next_seq: u64,
    /// For streams without read times (files): samples without module time
    /// are stamped `start + seq / rate_hz` instead of with the host time.
    synthetic: Option<(Timestamp, f64)>,
    /// Cycles that held no sensor data at all (time or status only).
    pub empty_cycles: u64,
}

#[derive(Debug)]
struct Group {
    host_time: Timestamp,
    last_kind: u8,
    max_kind: u8,
    module_time: Option<Timestamp>,
    sample: Sample,
}

fn kind_of(p: &Packet) -> u8 {
    match p {
        Packet::Time(_) => 0x50,
        Packet::Accel { .. } => 0x51,
        Packet::Gyro { .. } => 0x52,
        Packet::Angle { .. } => 0x53,
        Packet::Mag { .. } => 0x54,
        Packet::Quaternion { .. } => 0x59,
        Packet::Other { kind } => *kind,
    }
}

impl Assembler {
    /// An assembler with no cycle open.
    pub fn new() -> Assembler {
        Assembler::default()
    }

    /// Stamps samples that carry no module time at `rate_hz` from `start`.
    pub fn with_synthetic_clock(mut self, start: Timestamp, rate_hz: f64) -> Assembler {
        self.synthetic = Some((start, rate_hz));
        self
    }

    /// Takes one packet read at `host_time`; completed samples go to `out`.
    #[inline(always)]
    pub fn push(&mut self, packet: &Packet, host_time: Timestamp, out: &mut Vec<Sample>) {
        let kind = kind_of(packet);
        if kind == 0x5F {
            return;
        }
        match &self.group {
            Some(g) if kind <= g.last_kind => {
                let max = g.max_kind;
                if self.flush(out) {
                    self.learn(max);
                }
            }
            None => {
                if let (Some(prev), Some(learned)) = (self.emitted_last, self.cycle_last) {
                    if kind > prev && prev == learned {
                        // The cycle has grown a type: learn it again.
                        self.cycle_last = None;
                    }
                }
            }
            _ => {}
        }
        let seq = self.next_seq;
        let g = self.group.get_or_insert_with(|| Group {
            host_time,
            last_kind: kind,
            max_kind: kind,
            module_time: None,
            sample: Sample::empty(seq, host_time),
        });
        g.last_kind = kind;
        g.max_kind = g.max_kind.max(kind);
        let s = &mut g.sample;
        match *packet {
            Packet::Time(t) => g.module_time = t,
            Packet::Accel { accel_g, temp_c } => {
                s.accel_g = Some(Vector3::from(accel_g));
                s.temp_c = Some(temp_c);
            }
            Packet::Gyro { gyro_dps } => s.gyro_dps = Some(Vector3::from(gyro_dps)),
            Packet::Angle {
                roll_deg,
                pitch_deg,
                yaw_deg,
            } => s.module_euler_deg = Some([roll_deg, pitch_deg, yaw_deg]),
            Packet::Mag { mag_raw, .. } => {
                s.mag_raw = Some(Vector3::new(
                    f64::from(mag_raw[0]),
                    f64::from(mag_raw[1]),
                    f64::from(mag_raw[2]),
                ))
            }
            Packet::Quaternion { q } => s.quaternion = Some(q),
            Packet::Other { .. } => {}
        }
        if self.cycle_last == Some(kind) {
            self.short_cycles = 0;
            self.flush(out);
        }
    }

    /// Emits a cycle still waiting for its last packet (end of a stream).
    pub fn finish(&mut self, out: &mut Vec<Sample>) {
        self.flush(out);
    }

    /// A cycle ended by the next one's start reached `max`: learn where
    /// cycles end. Growth is taken at once; a cycle that ends early is taken
    /// as the new content only after it happened three times in a row (one
    /// lost last packet must not shorten every later cycle).
    fn learn(&mut self, max: u8) {
        match self.cycle_last {
            Some(c) if max < c => {
                self.short_cycles += 1;
                if self.short_cycles >= 3 {
                    self.cycle_last = Some(max);
                    self.short_cycles = 0;
                }
            }
            _ => {
                self.cycle_last = Some(max);
                self.short_cycles = 0;
            }
        }
    }

    /// Emits the open group; `false` if it held no sensor data.
    fn flush(&mut self, out: &mut Vec<Sample>) -> bool {
        let Some(g) = self.group.take() else {
            return false;
        };
        self.emitted_last = Some(g.last_kind);
        let mut s = g.sample;
        if s.accel_g.is_none() && s.gyro_dps.is_none() && s.mag_raw.is_none() {
            self.empty_cycles += 1;
            return false;
        }
        match g.module_time {
            Some(t) => {
                s.time = t;
                s.module_time = true;
            }
            None => {
                s.time = match self.synthetic {
                    Some((start, rate)) => start.add_secs(s.seq as f64 / rate),
                    None => g.host_time,
                }
            }
        }
        self.next_seq += 1;
        out.push(s);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn accel() -> Packet {
        Packet::Accel {
            accel_g: [0.0, 0.0, 1.0],
            temp_c: 20.0,
        }
    }
    fn mag(x: i16) -> Packet {
        Packet::Mag {
            mag_raw: [x, 0, 0],
            temp_c: 20.0,
        }
    }
    fn gyro() -> Packet {
        Packet::Gyro { gyro_dps: [0.0; 3] }
    }

    fn run(packets: &[Packet]) -> (Vec<Sample>, Vec<usize>) {
        // Returns the samples and, for each, the index of the packet after
        // which it was emitted.
        let mut a = Assembler::new();
        let mut out = Vec::new();
        let mut at = Vec::new();
        for (i, p) in packets.iter().enumerate() {
            let n = out.len();
            a.push(p, Timestamp(i as i64 * 1000), &mut out);
            at.extend(std::iter::repeat_n(i, out.len() - n));
        }
        (out, at)
    }

    #[test]
    fn first_cycle_waits_then_cycles_emit_on_their_last_packet() {
        let p = [
            accel(),
            gyro(),
            mag(1),
            accel(),
            gyro(),
            mag(2),
            accel(),
            gyro(),
            mag(3),
        ];
        let (s, at) = run(&p);
        assert_eq!(s.len(), 3);
        // the first cycle is emitted when the second starts (type order
        // learned), later ones on their own last packet
        assert_eq!(at, vec![3, 5, 8]);
        assert_eq!(s[2].mag_raw.unwrap().x, 3.0);
        assert_eq!(s.iter().map(|s| s.seq).collect::<Vec<_>>(), vec![0, 1, 2]);
    }

    #[test]
    fn module_time_wins_over_host_time() {
        let t = Timestamp::from_civil(2026, 1, 1, 0, 0, 0, 100).unwrap();
        let p = [
            Packet::Time(Some(t)),
            accel(),
            mag(1),
            Packet::Time(None),
            accel(),
            mag(2),
        ];
        let (s, _) = run(&p);
        assert_eq!(s[0].time, t);
        assert!(s[0].module_time);
        // invalid module time: host time of the cycle's first packet
        assert_eq!(s[1].time, Timestamp(3000));
        assert!(!s[1].module_time);
    }

    #[test]
    fn a_lost_packet_delays_but_does_not_merge_cycles() {
        let p = [accel(), mag(1), accel(), mag(2), accel(), accel(), mag(4)];
        let (s, at) = run(&p);
        assert_eq!(s.len(), 4);
        assert_eq!(at, vec![2, 3, 5, 6]);
        assert!(s[2].mag_raw.is_none());
        assert_eq!(s[3].mag_raw.unwrap().x, 4.0);
    }

    #[test]
    fn register_replies_and_time_only_cycles_make_no_sample() {
        let p = [
            Packet::Time(None),
            Packet::Other { kind: 0x5F },
            Packet::Time(None),
            accel(),
            mag(1),
        ];
        let mut a = Assembler::new();
        let mut out = Vec::new();
        for x in &p {
            a.push(x, Timestamp(0), &mut out);
        }
        a.finish(&mut out);
        assert_eq!(out.len(), 1);
        assert_eq!(a.empty_cycles, 1);
    }

    #[test]
    fn a_new_type_in_the_cycle_is_learned() {
        let p = [
            accel(),
            mag(1),
            accel(),
            mag(2),
            Packet::Quaternion {
                q: [1.0, 0.0, 0.0, 0.0],
            },
            accel(),
            mag(3),
            Packet::Quaternion {
                q: [1.0, 0.0, 0.0, 0.0],
            },
            accel(),
        ];
        let (s, _) = run(&p);
        // Cycle 2 is emitted at its mag packet (the old rule); the quaternion
        // that follows holds no sensor data on its own and makes no sample;
        // from then on cycles end at the quaternion.
        assert_eq!(s.len(), 3);
        assert!(s[2].quaternion.is_some());
        assert_eq!(s[2].mag_raw.unwrap().x, 3.0);
    }
}
