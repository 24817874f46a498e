//! The pure core: serial bytes in, records out.
//!
//! ```text
//! bytes ─► ModuleDecoder (any protocol) ─► Sample ─► mounting ─► Calibrator ─► tilt/heading ─► Record
//! ```
//!
//! No I/O and no clock: the caller passes the host time at which the bytes
//! were read, and it is used only when the module sends no time of its own.
//! The daemon, `replay`, `demo` and the tests all drive this one type, so a
//! stream gives the same records however fast it is fed.

use crate::attitude::{AttitudeConfig, AttitudeEngine};
use crate::calib::{Calibration, Calibrator, CalibratorConfig, MagStatus};
use crate::protocol::witmotion::Scales;
use crate::protocol::{DecodeCounters, ModuleDecoder, ProtocolSetting};
use crate::report::cal::CalMemo;
use crate::report::{Att, Cal, Record};
use crate::sample::Sample;
use crate::time::Timestamp;
use std::sync::Arc;

/// Everything the core needs to know, already validated.
#[derive(Clone, Debug, PartialEq)]
pub struct CoreConfig {
    /// Reported as `device` in every record.
    pub device: Arc<str>,
    /// Full-scale ranges of the WitMotion module (its packets carry fractions of them).
    pub scales: Scales,
    /// Which module family the bytes are, or `auto`.
    pub protocol: ProtocolSetting,
    /// The magnetometer calibrator's settings.
    pub calibrator: CalibratorConfig,
    /// Added to the magnetic heading to give the true heading, degrees east.
    pub declination_deg: f64,
    /// The module's output rate: the time step when it sends no time.
    pub rate_hz: f64,
    /// Which attitude engine, and its settings.
    pub attitude: AttitudeConfig,
    /// Sensor-to-body rotation, applied before calibration and attitude.
    pub mounting: crate::mounting::Mounting,
    /// Levelling of a module mounted not quite flat: applied after
    /// calibration (which lives in the mounted frame), before attitude.
    pub level: crate::level::Level,
    /// Added to the magnetic heading (and so to the true heading), degrees:
    /// a module turned on its mount.
    pub heading_offset_deg: f64,
    /// Where the vehicle is: declination from the World Magnetic Model for
    /// the sample's date, unless `declination_set`.
    pub location: Option<crate::geomag::Location>,
    /// Whether `declination_deg` was configured (it overrides the model).
    pub declination_set: bool,
}

/// Why `ATT.heading` (true) is omitted when no declination is known; said
/// in `CAL` and `STATUS` as `heading_note`.
pub const NO_DECLINATION: &str = "heading (true) omitted: no declination known; set heading.declination_deg or [location] lat, lon (mheading is magnetic)";

impl CoreConfig {
    /// Whether a true heading can be given: a declination is configured or
    /// the World Magnetic Model has a place to compute it at.
    pub fn declination_known(&self) -> bool {
        self.declination_set || self.location.is_some()
    }

    /// Why there is no true heading, when that is so for want of a
    /// declination.
    pub fn heading_note(&self) -> Option<&'static str> {
        (!self.declination_known()).then_some(NO_DECLINATION)
    }
}

impl Default for CoreConfig {
    fn default() -> CoreConfig {
        CoreConfig {
            device: Arc::from("sim"),
            scales: Scales::default(),
            protocol: ProtocolSetting::default(),
            calibrator: CalibratorConfig::default(),
            declination_deg: 0.0,
            rate_hz: 10.0,
            attitude: AttitudeConfig::default(),
            mounting: crate::mounting::Mounting::identity(),
            level: crate::level::Level::default(),
            heading_offset_deg: 0.0,
            location: None,
            declination_set: false,
        }
    }
}

/// Counters of the whole core, for status reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CoreCounters {
    /// What the frame decoder counted (frames, dropped bytes by reason).
    pub decode: DecodeCounters,
    /// Samples made from the frames.
    pub samples: u64,
    /// Output cycles that carried no usable field.
    pub empty_cycles: u64,
    /// Sample fields removed as implausible (NaN, infinite, out of range).
    pub implausible_values: u64,
}

/// The pure core: bytes and the host time they were read at go in, records come out.
pub struct Pipeline {
    cfg: CoreConfig,
    decoder: ModuleDecoder,
    calibrator: Calibrator,
    attitude: AttitudeEngine,
    samples: Vec<Sample>,
    declination: crate::geomag::Declination,
    last_cal: Option<(Timestamp, MagStatus)>,
    /// The numbers of the calibration `CAL` reported last.
    cal_memo: CalMemo,
    last_time: Option<Timestamp>,
    last_module_time: bool,
    /// The calibration in use and the sample time it was first used at.
    serving: Option<(Calibration, Timestamp)>,
    n_samples: u64,
    implausible: u64,
    /// The host clock's view of a stream without module time.
    timebase: crate::timebase::Timebase,
    /// The module's time base, for cycles whose time packet was lost.
    module_clock: crate::module_clock::ModuleClock,
    /// Whether sample times without module time are host read times (not
    /// a synthetic clock): only then do they show the stream's rate.
    host_clock: bool,
    /// Samples after the one being processed read at the same host time.
    later_in_read: usize,
    /// A restored calibration still being checked against the field.
    probation: Option<crate::restored::Probation>,
    /// Restored calibrations dropped because they did not fit, and why
    /// the last one did not.
    restore_failures: u64,
    restore_failure: Option<String>,
    /// Whether the heading has settled on a newly trusted calibration.
    settle: crate::settle::Settle,
    /// Decimal places of the calibrated field in `ATT`.
    mag_places: i32,
}

/// The accelerometer reading if it shows gravity alone, as far as one
/// sample can tell: its magnitude within 1 % of 1 g and, with a gyro, the
/// body turning slower than 3°/s. The calibrator uses it for the dip test
/// and its error probes only; in a turn or under braking it gets `None`
/// rather than a tilted "up" that would look like a magnetic disturbance.
fn quiet_accel(s: &Sample) -> Option<nalgebra::Vector3<f64>> {
    let a = s.accel_g?;
    let turning = s.gyro_dps.is_some_and(|w| w.norm() > 3.0);
    ((a.norm() - 1.0).abs() < 0.01 && !turning).then_some(a)
}

/// Largest spread of the dip a restored calibration may show on its first
/// quiet samples, degrees.
const RESTORED_DIP_SPREAD_DEG: f64 = 5.0;

/// Interval between CAL records, seconds of sample time.
const CAL_INTERVAL_S: f64 = 1.0;

impl Pipeline {
    /// A pipeline with nothing learned yet.
    pub fn new(cfg: CoreConfig) -> Pipeline {
        Pipeline {
            calibrator: Calibrator::new(cfg.calibrator.clone()),
            attitude: AttitudeEngine::new(&cfg.attitude),
            decoder: ModuleDecoder::new(cfg.protocol, cfg.scales),
            declination: match (cfg.declination_set, cfg.location) {
                (true, _) => crate::geomag::Declination::Fixed(cfg.declination_deg),
                (false, Some(at)) => crate::geomag::Declination::model(at),
                (false, None) => crate::geomag::Declination::Unknown,
            },
            mag_places: crate::report::att::mag_places(cfg.calibrator.field_strength),
            cfg,
            samples: Vec::new(),
            last_cal: None,
            cal_memo: CalMemo::default(),
            last_time: None,
            last_module_time: false,
            serving: None,
            n_samples: 0,
            implausible: 0,
            timebase: crate::timebase::Timebase::default(),
            module_clock: Default::default(),
            host_clock: true,
            later_in_read: 0,
            probation: None,
            restore_failures: 0,
            restore_failure: None,
            settle: crate::settle::Settle::default(),
        }
    }

    /// For byte streams with no read times (files): samples without module
    /// time are stamped at `rate_hz` from `start`.
    pub fn with_synthetic_clock(mut self, start: Timestamp, rate_hz: f64) -> Pipeline {
        self.decoder = self.decoder.with_synthetic_clock(start, rate_hz);
        self.host_clock = false;
        self
    }

    /// Feeds bytes read at `host_time`; records for completed samples go to `out`.
    pub fn push(&mut self, bytes: &[u8], host_time: Timestamp, out: &mut Vec<Record>) {
        self.decoder.push(bytes, host_time, &mut self.samples);
        self.drain_samples(out);
    }

    /// Ends the stream: a cycle still waiting for its last packet is emitted.
    pub fn finish(&mut self, out: &mut Vec<Record>) {
        self.decoder.finish(&mut self.samples);
        self.drain_samples(out);
    }

    /// Forgets the module family found by `protocol = "auto"`, so the next
    /// bytes decide it again (another module may be plugged in after a
    /// reopen). A fixed family is kept. The calibration is kept.
    pub fn redetect(&mut self) {
        if self.cfg.protocol == ProtocolSetting::Auto && self.decoder.protocol().is_some() {
            self.decoder = ModuleDecoder::new(self.cfg.protocol, self.cfg.scales);
        }
    }

    /// Forgets a cycle still waiting for packets (the device went silent or
    /// was reopened), so no sample mixes packets from before and after a
    /// gap, and the attitude starts afresh from the next samples (the gyro
    /// did not follow the motion across the gap). The calibration and the
    /// gyro bias are kept.
    pub fn discard_partial(&mut self) {
        self.decoder.finish(&mut self.samples);
        self.samples.clear();
        self.attitude.restart();
        self.timebase.restart();
        self.module_clock = Default::default();
    }

    fn drain_samples(&mut self, out: &mut Vec<Record>) {
        let mut samples = std::mem::take(&mut self.samples);
        for i in 0..samples.len() {
            let s = &samples[i];
            self.later_in_read = samples[i + 1..]
                .iter()
                .take_while(|n| !n.module_time && !s.module_time && n.time == s.time)
                .count();
            self.process(s, out);
        }
        self.later_in_read = 0;
        samples.clear();
        self.samples = samples;
    }

    /// One assembled sample through calibration and heading: what `push`
    /// does with each decoded sample, callable with samples from elsewhere.
    pub fn process(&mut self, s: &Sample, out: &mut Vec<Record>) {
        self.n_samples += 1;
        // NaN, infinite and absurd values go before anything uses them
        let mut checked = s.clone();
        self.implausible += crate::plausible::sanitize(&mut checked);
        // a cycle whose time packet was lost keeps the module's time base
        self.module_clock
            .stamp(&mut checked, 1.0 / self.cfg.rate_hz);
        let mounted = self.cfg.mounting.apply(&checked);
        let s = &mounted;
        let declination = self.declination.at(s.time);
        let dt_s = self.step_s(s);
        // without module time the attitude is integrated on the host
        // clock's measure of the period: not vouched for until it has one
        let unmeasured = self.host_clock && !s.module_time && self.timebase.unmeasured();
        self.last_time = Some(s.time);
        self.last_module_time = s.module_time;
        let level = quiet_accel(s);
        if let Some(w) = &s.gyro_dps {
            let bias = self.attitude.gyro_bias_dps().unwrap_or_default();
            self.calibrator.turned(&((w - bias) * dt_s));
        }
        let was_determined = self.calibrator.determined();
        let mut mag = s
            .mag_raw
            .and_then(|raw| self.calibrator.update(&raw, level.as_ref(), s.time));
        if self.calibrator.determined()
            && !was_determined
            && self.calibrator.replaced_poor_stand_in()
        {
            // the first calibration the data determine replaces a stand-in
            // that was plainly wrong, which the filter followed only slowly:
            // its heading is taken afresh from the field (where the two are
            // close, the filter's smoothing is worth more)
            self.attitude.reanchor_heading();
        }
        let mut status = self.calibrator.status();
        // a restored calibration not yet shown to fit, or a clock not yet
        // measured, is not vouched for
        let mut held_back = unmeasured;
        if let Some(p) = &mut self.probation {
            if let Some(m) = &mag {
                p.add(m, self.cfg.calibrator.field_strength, level.as_ref());
            }
            match p.verdict(self.cfg.calibrator.gate_pct, RESTORED_DIP_SPREAD_DEG) {
                crate::restored::Verdict::Pending => held_back = true,
                crate::restored::Verdict::Passed => self.probation = None,
                crate::restored::Verdict::Failed(why) => {
                    self.calibrator = Calibrator::new(self.cfg.calibrator.clone());
                    self.restore_failures += 1;
                    self.restore_failure = Some(why);
                    self.probation = None;
                    mag = None;
                    status = self.calibrator.status();
                }
            }
        }
        if held_back && status == MagStatus::Normal {
            status = MagStatus::Calibrating;
        }
        // the calibration is learned in the mounted frame; attitude and
        // the record are in the levelled vehicle frame
        let levelled;
        let (s, mag) = if self.cfg.level.is_identity() {
            (s, mag)
        } else {
            let l = &self.cfg.level;
            levelled = Sample {
                accel_g: s.accel_g.map(|v| l.apply(&v)),
                gyro_dps: s.gyro_dps.map(|v| l.apply(&v)),
                ..s.clone()
            };
            (&levelled, mag.map(|m| l.apply(&m)))
        };
        let for_attitude = match self.calibrator.status_for_attitude() {
            MagStatus::Normal if held_back => MagStatus::Calibrating,
            other => other,
        };
        if let (Some(_), Some(cal)) = (&mag, self.calibrator.current()) {
            let level = &self.cfg.level;
            self.attitude
                .anchor_heading(&|raw| Some(level.apply(&cal.apply(raw))));
        }
        self.note_serving(s.time);
        let angles = self
            .attitude
            .update(s, mag.as_ref(), for_attitude, dt_s)
            .map(|t| {
                let mut a = t.attitude;
                let offset = self.cfg.heading_offset_deg;
                if offset != 0.0 {
                    a.mheading_deg = a.mheading_deg.map(|h| (h + offset).rem_euclid(360.0));
                }
                let true_h = a
                    .mheading_deg
                    .and_then(|h| declination.map(|d| (h + d).rem_euclid(360.0)));
                let unc = if a.mheading_deg.is_some() && self.calibrator.determined() {
                    self.calibrator
                        .heading_sigma_deg()
                        .filter(|s| s.is_finite())
                        .map(|s| crate::report::round(2.0 * s, 2))
                } else {
                    None
                };
                let rot = t
                    .rot_dpm
                    .filter(|r| r.is_finite())
                    .map(|r| crate::report::round(r, 2));
                (a, true_h, unc, rot)
            });
        // "N" once the heading moved onto a newly trusted calibration has
        // settled (the filter was told at once, above)
        let settling = self.settle.settling(
            status,
            s.time,
            self.attitude.heading_disagreement(),
            self.calibrator.n_bound_deg(),
        );
        // the record is made where it is kept (it is 360 bytes: a copy
        // each way costs more than the rest of this), so it is made by
        // `resize_with`, which writes it in place once there is room
        let letter = if settling {
            MagStatus::Calibrating
        } else {
            status
        };
        out.resize_with(out.len() + 1, || {
            Record::Att(Att::new(self.cfg.device.clone(), s.time, letter.letter()))
        });
        if let Some(Record::Att(att)) = out.last_mut() {
            if let Some(a) = &s.accel_g {
                att.set_accel_g(a);
            }
            if let Some((a, true_h, unc, rot)) = angles {
                att.set_angles(true_h, a.mheading_deg, a.pitch_deg, a.roll_deg, a.dip_deg);
                att.heading_unc_deg = unc;
                att.rot = rot;
            }
            if let Some(m) = &mag {
                att.set_mag_places(m, self.mag_places);
            }
            if let Some(w) = &s.gyro_dps {
                att.set_gyro_dps(w);
            }
            att.temp = s.temp_c.map(|t| crate::report::round(t, 2));
        }

        let due = match self.last_cal {
            None => true,
            Some((t, st)) => st != status || s.time < t || s.time.secs_since(t) >= CAL_INTERVAL_S,
        };
        if due {
            self.last_cal = Some((s.time, status));
            let mut cal = Cal::from_calibrator(
                self.cfg.device.clone(),
                s.time,
                &self.calibrator,
                &mut self.cal_memo,
            );
            cal.heading_note = self.cfg.heading_note();
            out.push(Record::Cal(Box::new(cal)));
        }
    }

    /// Tells the attitude engine how long the calibration in use (as of
    /// sample time `t`) has given the field the same directions.
    fn note_serving(&mut self, t: Timestamp) {
        let cur = self.calibrator.current();
        let same = match (&self.serving, cur) {
            (Some((a, _)), Some(b)) => a.same_directions(b),
            (None, None) => true,
            _ => false,
        };
        if !same {
            self.serving = cur.map(|c| (*c, t));
        }
        let unchanged_s = self.serving.map_or(0.0, |(_, since)| t.secs_since(since));
        self.attitude.calibration_unchanged_s(unchanged_s);
    }

    /// The time step to this sample: from the module's clock when both it
    /// and the previous sample carry it (and it is plausible); without
    /// module time, from the host clock's measure of the period and of the
    /// cycles lost ([`crate::timebase`]); else the configured output rate.
    fn step_s(&mut self, s: &Sample) -> f64 {
        let nominal = 1.0 / self.cfg.rate_hz;
        if self.host_clock && !s.module_time {
            return self
                .timebase
                .step(s.time.as_secs_f64(), self.later_in_read, nominal);
        }
        match self.last_time {
            Some(t) if s.module_time && self.last_module_time => {
                let dt = s.time.secs_since(t);
                if dt > 0.0 && dt <= 1.0 {
                    dt
                } else {
                    nominal
                }
            }
            _ => nominal,
        }
    }

    /// The module family in use; `None` while `auto` has not decided.
    pub fn protocol(&self) -> Option<crate::protocol::Protocol> {
        self.decoder.protocol()
    }

    /// The calibration state to save, stamped with the last sample's time;
    /// it carries the gyro bias too.
    pub fn calibration_state(&self) -> Option<crate::calib::state::CalState> {
        let mut st = self
            .calibrator
            .snapshot(&self.cfg.device, self.last_time?)?;
        st.gyro_bias_dps = self.attitude.gyro_bias_dps().map(|b| [b.x, b.y, b.z]);
        let m = self.cfg.mounting.matrix();
        st.mounting = Some([0, 1, 2].map(|r| [0, 1, 2].map(|c| m[(r, c)])));
        Some(st)
    }

    /// Continues from a saved calibration state (and gyro bias).
    pub fn restore_calibration(
        &mut self,
        st: &crate::calib::state::CalState,
    ) -> Result<(), String> {
        // the calibration lives in the mounted (body) frame
        if let Some(rows) = st.mounting {
            let saved = nalgebra::Matrix3::from_fn(|r, c| rows[r][c]);
            if (saved - self.cfg.mounting.matrix()).norm() > 1e-6 {
                return Err("learned under another device.mounting".into());
            }
        }
        crate::restored::plausible(st)?;
        self.calibrator.restore(st)?;
        if st.calibration.is_some() {
            self.probation = Some(crate::restored::Probation::default());
        }
        if let Some(b) = st.gyro_bias_dps {
            self.attitude.set_gyro_bias_dps(&nalgebra::Vector3::from(b));
        }
        Ok(())
    }

    /// The host clock's view of the stream: measured rate, lost cycles.
    pub fn timebase(&self) -> &crate::timebase::Timebase {
        &self.timebase
    }

    /// Restored calibrations dropped because they did not fit the first
    /// samples, with the reason for the last.
    pub fn restore_failures(&self) -> (u64, Option<&str>) {
        (self.restore_failures, self.restore_failure.as_deref())
    }

    /// Uses a calibration known from elsewhere instead of learning one.
    pub fn fix_calibration(&mut self, cal: crate::calib::Calibration) {
        self.calibrator.fix(cal);
    }

    /// The attitude engine.
    pub fn attitude(&self) -> &AttitudeEngine {
        &self.attitude
    }

    /// The calibrator, for its status, counters and state.
    pub fn calibrator(&self) -> &Calibrator {
        &self.calibrator
    }

    /// Counters of every stage so far.
    pub fn counters(&self) -> CoreCounters {
        CoreCounters {
            decode: self.decoder.counters(),
            samples: self.n_samples,
            empty_cycles: self.decoder.empty_cycles(),
            implausible_values: self.implausible,
        }
    }
}
