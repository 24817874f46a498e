//! The module's time base across cycles whose time packet was lost.
//!
//! A module that sends its own time (WitMotion's 0x50 packet, a VectorNav
//! or HiPNUC time field) stamps every cycle; when one cycle's time packet
//! is lost on the line the cycle still arrives, and stamping it with the
//! host clock instead would make `time` jump (the module's clock and the
//! host's differ, often by years). Such a cycle is stamped one period after
//! the last stamped cycle, the period being the module's own step between
//! its last two stamped cycles. Past [`BRIDGE_S`] without a time packet the
//! stream is taken to carry none any more and the host clock is used.

use crate::sample::Sample;
use crate::time::Timestamp;

/// Longest run of cycles without a time packet bridged, seconds.
pub const BRIDGE_S: f64 = 1.0;

/// The last module time and the module's period.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ModuleClock {
    last: Option<Timestamp>,
    period_s: Option<f64>,
    /// Cycles stamped since the last time packet.
    bridged: u32,
}

impl ModuleClock {
    /// Stamps `s` from the module's time base if its time packet is missing
    /// and the stream had one within [`BRIDGE_S`] (`nominal_s` is the
    /// period until the module's own is seen). Returns whether it did.
    pub fn stamp(&mut self, s: &mut Sample, nominal_s: f64) -> bool {
        if s.module_time {
            if let Some(t) = self.last.filter(|_| self.bridged == 0) {
                let dt = s.time.secs_since(t);
                if dt > 0.0 && dt <= BRIDGE_S {
                    self.period_s = Some(dt);
                }
            }
            self.last = Some(s.time);
            self.bridged = 0;
            return false;
        }
        let Some(t) = self.last else {
            return false;
        };
        let p = self.period_s.unwrap_or(nominal_s);
        if !(p > 0.0) || f64::from(self.bridged + 1) * p > BRIDGE_S {
            *self = ModuleClock::default();
            return false;
        }
        self.bridged += 1;
        let at = t.add_secs(p);
        s.time = at;
        s.module_time = true;
        self.last = Some(at);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(time: Timestamp, module_time: bool) -> Sample {
        Sample {
            module_time,
            ..Sample::empty(0, time)
        }
    }

    #[test]
    fn a_lost_time_packet_is_bridged_at_the_modules_period() {
        let mut c = ModuleClock::default();
        let module = Timestamp(1_000_000_000);
        let host = Timestamp(9_000_000_000_000);
        for k in 0..3 {
            let mut s = sample(module.add_secs(0.05 * k as f64), true);
            assert!(!c.stamp(&mut s, 0.1));
        }
        let mut s = sample(host, false);
        assert!(c.stamp(&mut s, 0.1));
        assert!(s.module_time);
        assert!(
            (s.time.secs_since(module) - 0.15).abs() < 1e-6,
            "{}",
            s.time
        );
    }

    #[test]
    fn a_stream_without_time_packets_keeps_the_host_clock() {
        let mut c = ModuleClock::default();
        let mut s = sample(Timestamp(5), false);
        assert!(!c.stamp(&mut s, 0.1));
        assert_eq!(s.time, Timestamp(5));
        // and one that stops sending them returns to it after BRIDGE_S
        let mut c = ModuleClock::default();
        c.stamp(&mut sample(Timestamp(0), true), 0.1);
        let bridged = (0..20)
            .filter(|_| c.stamp(&mut sample(Timestamp(7), false), 0.1))
            .count();
        assert_eq!(bridged, 10);
    }
}
