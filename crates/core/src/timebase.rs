//! The time step of samples that carry no module time, from the host clock
//! at each read.
//!
//! A module without a time packet sends one cycle per output period; the
//! host time at which each cycle's first byte was read shows that period
//! (whatever `rate_hz` says) and the cycles that never arrived (a gap of
//! two periods is one lost cycle). Reads are late by a latency that varies
//! (USB frames, scheduling) and several cycles can arrive in one read, so:
//!
//! * the period is measured over a window of at least [`MEASURE_S`]: the
//!   window's span over the number of periods in it, each gap between reads
//!   counted as the whole number of periods nearest to it, and at least one
//!   per sample the read brought (cycles read together are not a gap);
//! * once measured, each sample's step is that whole number of periods
//!   times the measured period, so jitter does not enter the integration
//!   and a lost cycle's share of a turn is not lost;
//! * before it is measured, the step is the host time per sample between
//!   reads (right on average, if noisy) and the attitude is not vouched for;
//! * a stream arriving faster than [`MAX_RATE_HZ`] is not paced by a module
//!   (a file, a pty fed at full speed): the configured period is used.

use std::collections::VecDeque;

/// Least span of host time the period is measured over, seconds.
pub const MEASURE_S: f64 = 1.0;
/// Longest window of reads kept before the period is measured, seconds.
const WINDOW_S: f64 = 4.0;
/// A gap longer than this is a pause of the stream (the device went silent
/// or was reopened), not lost cycles: the measurement starts again.
const PAUSE_S: f64 = 1.0;
/// Fastest rate a module sends at (the largest `rate_hz` accepted): a stream
/// arriving faster is not paced by the module (a file, a pty fed at full
/// speed), and its host times say nothing about the period.
pub const MAX_RATE_HZ: f64 = 1000.0;
/// Measured and configured rates further apart than this fraction disagree.
pub const DISAGREE_FRACTION: f64 = 0.1;

/// What the host clock says about the stream.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Timebase {
    /// Reads before the period is measured: host time, seconds, and how
    /// many samples each gave.
    reads: VecDeque<(f64, usize)>,
    /// Once measured: the cycle index given to recent reads and their host
    /// time (the period is the slope), and their lateness against the
    /// cycle clock.
    fit: VecDeque<(f64, f64)>,
    late: VecDeque<f64>,
    /// Time per sample between recent reads, seconds; their median is the
    /// coarse period the cycle clock counts cycles with.
    per_sample: VecDeque<f64>,
    coarse_s: f64,
    /// The cycle clock: index and time of the newest cycle.
    cycle: f64,
    clock_s: f64,
    /// The measured period, seconds.
    period_s: Option<f64>,
    /// Host time of the current read.
    last_read_s: Option<f64>,
    /// Samples of the current read still to come, and the step of each.
    group_left: usize,
    group_dt: f64,
    /// Cycles missing (net of reads first taken for a loss and then shown
    /// to be only late) since the start.
    lost: i64,
    /// The stream came faster than any module sends: host times are not
    /// the module's, and the configured rate is used.
    unpaced: bool,
}

/// Reads the fine period is measured over.
const FIT_LEN: usize = 400;
/// Reads the lateness floor is taken over (short, so that what is left of
/// the coarse period's error does not pile up in it).
const LATE_LEN: usize = 20;
/// Reads the coarse period (a median) is taken over.
const COARSE_LEN: usize = 201;

impl Timebase {
    /// The measured output period, seconds, if measured.
    pub fn period_s(&self) -> Option<f64> {
        self.period_s
    }

    /// The measured output rate, Hz, if measured.
    pub fn rate_hz(&self) -> Option<f64> {
        self.period_s.map(|p| 1.0 / p)
    }

    /// Whether the host clock still has to measure the period before steps
    /// can be vouched for (false once measured, or once the stream proved
    /// not to be paced by a module).
    pub fn unmeasured(&self) -> bool {
        self.period_s.is_none() && !self.unpaced
    }

    /// Cycles missing from the stream since the start.
    pub fn lost_cycles(&self) -> u64 {
        self.lost.max(0) as u64
    }

    /// Forgets the measurement (the stream paused or another device came).
    pub fn restart(&mut self) {
        self.reads.clear();
        self.fit.clear();
        self.late.clear();
        self.per_sample.clear();
        self.period_s = None;
        self.last_read_s = None;
        self.group_left = 0;
        self.unpaced = false;
    }

    /// One sample read at `read_s` (host seconds), with `later_in_read`
    /// more samples of the same read after it. Returns the time step to it,
    /// seconds (`nominal_s` for the first sample, after a pause, and for a
    /// stream faster than any module).
    pub fn step(&mut self, read_s: f64, later_in_read: usize, nominal_s: f64) -> f64 {
        if self.group_left > 0 && self.last_read_s == Some(read_s) {
            self.group_left -= 1;
            return self.group_dt;
        }
        let n = later_in_read + 1;
        let prev = self.last_read_s.replace(read_s);
        let gap = prev.map_or(f64::NAN, |p| read_s - p);
        self.group_left = n - 1;
        if !(0.0..=PAUSE_S).contains(&gap) {
            self.restart();
            self.last_read_s = Some(read_s);
            self.reads.push_back((read_s, n));
            self.group_left = n - 1;
            self.group_dt = nominal_s;
            return nominal_s;
        }
        match self.period_s {
            Some(_) => {
                let (first, rest) = self.on_clock(read_s, gap, n);
                self.group_dt = rest;
                first
            }
            None => {
                self.reads.push_back((read_s, n));
                while self
                    .reads
                    .front()
                    .is_some_and(|&(f, _)| read_s - f > WINDOW_S && self.reads.len() > 2)
                {
                    self.reads.pop_front();
                }
                self.measure(read_s);
                // until measured: the host time per sample, which is right
                // on average whatever the rate, unless the stream comes
                // faster than a module sends (then the configured period)
                let per = gap / n as f64;
                let dt = if per * MAX_RATE_HZ >= 1.0 && !self.unpaced {
                    per
                } else {
                    nominal_s
                };
                self.group_dt = dt;
                dt
            }
        }
    }

    /// A read of `n` samples at `read_s` against the cycle clock: it brings
    /// the cycles up to the one nearest its time (measured from the least
    /// late recent read), at least `n - 1` of them; a read taken for a loss
    /// that the next read shows was only late is taken back (a step of 0).
    /// Cycles are counted with the coarse period (the median), which does
    /// not depend on the count; the step uses the fine one (span of the
    /// recent reads over the cycles counted in it).
    fn on_clock(&mut self, read_s: f64, gap: f64, n: usize) -> (f64, f64) {
        self.per_sample.push_back(gap / n as f64);
        while self.per_sample.len() > COARSE_LEN {
            self.per_sample.pop_front();
        }
        let mut sorted: Vec<f64> = self.per_sample.iter().copied().collect();
        sorted.sort_by(f64::total_cmp);
        let median = sorted[sorted.len() / 2];
        if median > 0.0 {
            self.coarse_s = median;
        }
        let c = self.coarse_s;
        let floor = self.late.iter().copied().fold(f64::INFINITY, f64::min);
        let floor = if floor.is_finite() { floor } else { 0.0 };
        let ahead = (read_s - floor - self.clock_s) / c;
        let cycles = ahead.round().max((n - 1) as f64);
        self.lost += cycles as i64 - n as i64;
        self.cycle += cycles;
        self.clock_s += cycles * c;
        self.fit.push_back((self.cycle, read_s));
        self.late.push_back(read_s - self.clock_s);
        while self.fit.len() > FIT_LEN {
            self.fit.pop_front();
        }
        while self.late.len() > LATE_LEN {
            self.late.pop_front();
        }
        self.refit();
        let p = self.period_s.unwrap_or(c);
        ((cycles - (n - 1) as f64) * p, p)
    }

    /// The fine period: the span of the recent reads over the cycles the
    /// clock counted in it.
    fn refit(&mut self) {
        let (Some(&(k0, t0)), Some(&(k1, t1))) = (self.fit.front(), self.fit.back()) else {
            return;
        };
        if t1 - t0 < MEASURE_S || k1 - k0 < 5.0 {
            return;
        }
        let p = (t1 - t0) / (k1 - k0);
        if p.is_finite() && p > 0.0 {
            self.period_s = Some(p);
        }
    }

    /// The first measure: the median time per sample between reads (a lost
    /// cycle or a late read moves single gaps, not the median), once
    /// [`MEASURE_S`] of reads were seen; then the cycle clock starts.
    fn measure(&mut self, read_s: f64) {
        if self.unpaced {
            return;
        }
        let (Some(&(first, _)), Some(&(last, _))) = (self.reads.front(), self.reads.back()) else {
            return;
        };
        let span = last - first;
        let samples: usize = self.reads.iter().skip(1).map(|r| r.1).sum();
        if samples >= 20 && (samples as f64) > span * MAX_RATE_HZ {
            self.unpaced = true;
            return;
        }
        if span < MEASURE_S || self.reads.len() < 6 {
            return;
        }
        let mut per: Vec<f64> = self
            .reads
            .iter()
            .zip(self.reads.iter().skip(1))
            .map(|(a, b)| (b.0 - a.0) / b.1 as f64)
            .collect();
        let in_order = per.clone();
        per.sort_by(f64::total_cmp);
        let p = per[per.len() / 2];
        if !(p.is_finite() && p > 0.0) {
            return;
        }
        // the cycles lost before there was a period to see them by
        let periods: f64 = self
            .reads
            .iter()
            .zip(self.reads.iter().skip(1))
            .map(|(a, b)| ((b.0 - a.0) / p).round().max(b.1 as f64))
            .sum();
        self.lost += (periods as i64 - samples as i64).max(0);
        self.period_s = Some(p);
        self.coarse_s = p;
        self.per_sample = in_order.into();
        self.cycle = 0.0;
        self.clock_s = read_s;
        self.fit.clear();
        self.late.clear();
        self.fit.push_back((0.0, read_s));
        self.late.push_back(0.0);
        self.reads.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measures_the_true_period_and_counts_lost_cycles_through_jitter() {
        let mut tb = Timebase::default();
        let period = 0.02;
        let mut total = 0.0;
        let mut x: u64 = 12345;
        let mut lost = 0;
        let mut from = 0;
        for k in 0..1000u64 {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            if k > 10 && (x >> 33) % 20 == 0 {
                lost += 1;
                continue;
            }
            let jitter = ((x >> 40) % 4000) as f64 * 1e-6; // 0..4 ms late
            let measured = !tb.unmeasured();
            let dt = tb.step(k as f64 * period + jitter, 0, 0.1);
            if measured {
                total += dt;
            } else {
                assert!(
                    k == 0 || dt < 0.05,
                    "the host time per sample until measured"
                );
                from = k;
            }
        }
        let p = tb.period_s().unwrap();
        assert!((p - period).abs() < 2e-5, "{p}");
        assert!(
            tb.lost_cycles().abs_diff(lost) <= 1,
            "{} vs {lost}",
            tb.lost_cycles()
        );
        // the steps add up to the time the stream covered
        assert!(
            (total - (999 - from) as f64 * period).abs() < 0.05,
            "{total}"
        );
    }

    #[test]
    fn a_stream_faster_than_any_module_is_not_measured() {
        let mut tb = Timebase::default();
        for k in 0..100u64 {
            assert_eq!(tb.step(k as f64 * 1e-5, 0, 0.1), 0.1);
        }
        assert!(!tb.unmeasured());
        assert_eq!(tb.period_s(), None);
    }

    #[test]
    fn cycles_read_together_are_not_lost_cycles() {
        let mut tb = Timebase::default();
        // two cycles of 0.1 s per read
        for k in 0..60u64 {
            let read = (k / 2 * 2 + 1) as f64 * 0.1;
            let later = if k % 2 == 0 { 1 } else { 0 };
            tb.step(read, later, 0.1);
        }
        let p = tb.period_s().unwrap();
        assert!((p - 0.1).abs() < 1e-3, "{p}");
        assert_eq!(tb.lost_cycles(), 0);
    }
}
