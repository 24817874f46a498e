//! The serial reader: the one place bytes enter and the host clock is read.
//!
//! Opens the configured path (8N1, no flow control, exclusive: TIOCEXCL and
//! an exclusive lock), reads with a short timeout (a timeout means "no
//! data": it is when control messages and staleness are looked at), in one
//! `read` per wake-up where the wait allows ([`super::tty_read`]), stamps
//! each read with the host time, runs the pure core and writes the encoded
//! lines straight into the clients' sockets through the [`Hub`], which
//! never blocks.
//!
//! End of file, a hang-up or any read error closes the port; the path is
//! opened again with backoff ([`super::device::Backoff`]), by path, so a udev
//! symlink now pointing at another `/dev/ttyUSBn` is followed. The core, and
//! with it the calibration, is kept. Every change of device state goes to
//! clients as a `STATUS` record and to systemd as `STATUS=`.

use super::device::{self, Backoff, Complaints, Tracker};
use super::hub::{Batch, Hub};
use super::notify::Notifier;
use super::stats::Stats;
use super::status_line::{Counters, StatusLine};
use super::tty_read;
use super::Line;
use crate::config::Config;
use crate::statefile::Saver;
use headingd_core::calib::MagStatus;
use headingd_core::nmea::Encoder;
use headingd_core::pipeline::Pipeline;
use headingd_core::report::{DeviceState, Status};
use headingd_core::report::{Record, RecordWriter};
use serialport::{DataBits, FlowControl, Parity, SerialPort, StopBits, TTYPort};
use std::io::{self, Read};
use std::os::unix::io::AsRawFd;
use std::sync::mpsc;
use std::sync::Arc;
use std::time::{Duration, Instant};
use tokio::sync::broadcast;

/// Longest a read waits for data before control messages are looked at.
const READ_TIMEOUT_MAX: Duration = Duration::from_millis(100);

/// One read takes up to this much of what has arrived (a second of a
/// 921,600-baud line fits in a few reads).
const READ_BUFFER: usize = 16 * 1024;

/// What the daemon tells the serial thread.
#[derive(Debug)]
pub enum Control {
    /// Finish the current read and return.
    Stop,
    /// Close the port and open it again with this configuration.
    Reload(Box<Config>),
}

/// Where the serial thread's output goes.
pub struct Outputs {
    /// Every record and status line, straight to every client.
    pub hub: Arc<Hub>,
    /// NMEA bursts for the NMEA server, when one is configured.
    pub nmea: Option<broadcast::Sender<Line>>,
    pub stats: Arc<Stats>,
}

pub fn open(cfg: &Config, read_timeout: Duration) -> serialport::Result<TTYPort> {
    let path = cfg.device_path.to_string_lossy();
    // serialport opens exclusively by default (TIOCEXCL + flock); say so.
    let mut port = serialport::new(path, cfg.baud)
        .data_bits(DataBits::Eight)
        .parity(Parity::None)
        .stop_bits(StopBits::One)
        .flow_control(FlowControl::None)
        .timeout(read_timeout)
        .open_native()?;
    port.set_exclusive(true)?;
    Ok(port)
}

/// The device loop; returns the core (with its calibration) on `Stop`.
pub fn run(
    cfg: Config,
    pipeline: Pipeline,
    out: &Outputs,
    control: &mpsc::Receiver<Control>,
    notifier: Notifier,
) -> Pipeline {
    let mut r = Reader {
        saver: start_saver(&cfg, &pipeline),
        capture: crate::capture::Recorder::start(&cfg),
        nmea: cfg.nmea.as_ref().map(|n| Encoder::new(&n.encoder)),
        tracker: Tracker::new(cfg.service.stale_after),
        cfg,
        pipeline,
        out,
        notifier,
        status_error: None,
        opens: 0,
        backoff: Backoff::default(),
        complaints: Complaints::default(),
        batch: Batch::new(),
        writer: RecordWriter::default(),
        cal_log: Default::default(),
        at_open: Default::default(),
        timing_told: (None, 0, Instant::now()),
        status_line: None,
        dropped_told: (0, Instant::now()),
    };
    r.announce();
    loop {
        let timeout = r.read_timeout();
        // at the configured rate or, with baud = "auto", the one the bytes
        // prove; then the configured module setup, if any
        let end = match crate::baud::open_probing(&r.cfg, |c| open(c, timeout)) {
            Ok(port) => r.serve(port, control),
            Err(e) => {
                r.open_failed(&e);
                None
            }
        };
        let end = match end {
            Some(end) => Some(end),
            None => match control.recv_timeout(r.backoff.next_delay()) {
                Ok(c) => Some(c),
                Err(mpsc::RecvTimeoutError::Timeout) => None,
                Err(mpsc::RecvTimeoutError::Disconnected) => Some(Control::Stop),
            },
        };
        // waiting for the device is legitimate: the watchdog is fed
        r.feed_watchdog(Instant::now());
        match end {
            Some(Control::Stop) => break,
            Some(Control::Reload(c)) => r.reload(*c),
            None => {}
        }
    }
    // The port is closed, no more samples will come, clients are still
    // connected: the calibration is saved now, before the daemon goes on to
    // close them.
    r.finish_saver();
    r.pipeline
}

fn start_saver(cfg: &Config, pipeline: &Pipeline) -> Option<Saver> {
    let path = cfg.state_file.clone()?;
    match Saver::new(path, cfg.save_interval) {
        Ok(mut s) => {
            s.mark_saved(pipeline.calibrator().counters().learned);
            Some(s)
        }
        Err(e) => {
            tracing::warn!(error = %e, "cannot start the calibration saver; calibration will not be kept");
            None
        }
    }
}

struct Reader<'a> {
    /// Saves the calibration periodically and at the end.
    saver: Option<Saver>,
    /// Records the raw bytes, when `[capture]` is configured.
    capture: crate::capture::Recorder,
    /// NMEA bursts from the same ATT values the JSON lines are written from.
    nmea: Option<Encoder>,
    cfg: Config,
    pipeline: Pipeline,
    out: &'a Outputs,
    notifier: Notifier,
    tracker: Tracker,
    status_error: Option<String>,
    opens: u64,
    backoff: Backoff,
    complaints: Complaints,
    /// Lines encoded and not yet sent to clients.
    batch: Batch,
    /// Writes the records into the batch (it keeps the last CAL's bytes).
    writer: RecordWriter,
    /// Logs each change of the calibration's state.
    cal_log: super::calib_log::CalLog,
    /// Bytes read and the decoder's counts when the port was opened.
    at_open: (u64, headingd_core::protocol::counters::DecodeCounters),
    /// The measured rate and lost cycles STATUS last carried, and when.
    timing_told: (Option<f64>, u64, Instant),
    /// The last STATUS announced (its state, error and time), and the
    /// dropped bytes the last one sent to clients carried, and when.
    status_line: Option<StatusLine>,
    dropped_told: (u64, Instant),
}

/// Least time between STATUS records sent to connected clients only because
/// more bytes were dropped (a client connecting gets the counters of the
/// last read whenever it connects).
const DROPPED_REPORT_INTERVAL: Duration = Duration::from_secs(10);

/// Least time between STATUS records sent only because more cycles were
/// lost.
const LOST_REPORT_INTERVAL: Duration = Duration::from_secs(10);

impl Reader<'_> {
    fn read_timeout(&self) -> Duration {
        (self.tracker.stale_after() / 4).clamp(Duration::from_millis(10), READ_TIMEOUT_MAX)
    }

    /// Sends the current state to clients, the log and systemd.
    fn announce(&mut self) {
        // lines gathered before the change leave before it
        self.flush();
        let mut s = Status::new(
            self.cfg.core.device.clone(),
            crate::clock::now(),
            self.tracker.state(),
        );
        s.error = self.status_error.clone();
        s.opens = self.opens;
        s.heading_note = self.cfg.core.heading_note();
        let tb = self.pipeline.timebase();
        s.measured_rate_hz = tb.rate_hz().map(|r| headingd_core::report::round(r, 3));
        if tb.rate_hz().is_some() || tb.lost_cycles() > 0 {
            s.lost_cycles = Some(tb.lost_cycles());
        }
        self.timing_told = (tb.rate_hz(), tb.lost_cycles(), Instant::now());
        let counters = self.counters();
        self.dropped_told = (counters.decode.dropped_bytes(), Instant::now());
        let mut line = StatusLine::new(&s);
        line.set_counters(counters);
        self.out.hub.send_status(&line);
        self.status_line = Some(line);
        Stats::add(&self.out.stats.status_changes, 1);
        tracing::info!(
            device = %self.cfg.device_path.display(),
            state = s.state.name(),
            error = s.error.as_deref().unwrap_or(""),
            "device state"
        );
        let text = self.status_text();
        self.notifier.status_now(&text);
    }

    /// After a read: the STATUS a client connecting now gets carries the
    /// counters as of this read; connected clients get a STATUS when more
    /// bytes were dropped, at most every [`DROPPED_REPORT_INTERVAL`].
    fn refresh_counters(&mut self, now: Instant) {
        let decode = self.pipeline.counters().decode;
        let dropped = decode.dropped_bytes();
        let (told, at) = self.dropped_told;
        if dropped != told && now.duration_since(at) >= DROPPED_REPORT_INTERVAL {
            let d = &decode;
            tracing::info!(
                dropped_bytes = dropped,
                bad_header = d.bad_header,
                unknown_type = d.unknown_type,
                bad_checksum = d.bad_checksum,
                bad_length = d.bad_length,
                malformed = d.malformed,
                "bytes dropped on the line"
            );
            self.flush();
            self.dropped_told = (dropped, now);
            self.publish_counters(true);
        } else {
            self.publish_counters(false);
        }
    }

    /// Bytes read and the decoder's counts now.
    fn counters(&self) -> Counters {
        Counters {
            bytes_read: Stats::get(&self.out.stats.bytes_read),
            decode: self.pipeline.counters().decode,
        }
    }

    /// The last STATUS with today's counters: sent to every client, or
    /// only the counters kept for clients connecting later.
    fn publish_counters(&mut self, send: bool) {
        let counters = self.counters();
        let Some(line) = self.status_line.as_mut() else {
            return;
        };
        if send {
            line.set_counters(counters);
            self.out.hub.send_status(line);
            Stats::add(&self.out.stats.status_changes, 1);
        } else {
            self.out.hub.keep_counters(counters);
        }
    }

    /// Called once per loop turn: the loop made progress or is waiting on
    /// purpose. A hung loop stops calling this and systemd restarts us.
    fn feed_watchdog(&mut self, now: Instant) {
        if self.notifier.due(now) {
            let text = self.status_text();
            self.notifier.progress(now, &text);
        }
    }

    fn set_error(&mut self, e: Option<String>) -> bool {
        let changed = self.status_error != e;
        self.status_error = e;
        changed
    }

    fn status_text(&self) -> String {
        let clients = *self.out.stats.clients.borrow();
        format!(
            "device {} {}; calibration {}; {} client{}",
            self.tracker.state().name(),
            self.cfg.device_path.display(),
            self.pipeline.calibrator().status().letter(),
            clients,
            if clients == 1 { "" } else { "s" }
        )
    }

    fn open_failed(&mut self, e: &serialport::Error) {
        let text = device::open_failure_text(e);
        let changed = match device::open_failure_state(e) {
            DeviceState::Absent => self.tracker.absent(),
            _ => self.tracker.opening(),
        };
        if self.set_error(Some(text.clone())) | changed {
            self.announce();
        }
        if self.complaints.should_log(&text, Instant::now()) {
            tracing::warn!(device = %self.cfg.device_path.display(), error = %text, "cannot open device; retrying (repeats are logged once a minute)");
        }
    }

    /// Saves the calibration one last time and stops the saver.
    fn finish_saver(&mut self) {
        if let Some(s) = self.saver.take() {
            let learned = self.pipeline.calibrator().counters().learned;
            if let Err(e) = s.finish(learned, self.pipeline.calibration_state()) {
                tracing::warn!(error = %e, "cannot save the calibration at exit");
            }
        }
    }

    fn reload(&mut self, new: Config) {
        if new.core != self.cfg.core || new.state_file != self.cfg.state_file {
            // as a restart would: save under the old settings, then start
            // from what the new state file holds
            tracing::info!("core or state file settings changed; the calibration is saved and restored under the new ones");
            self.finish_saver();
            let mut p = Pipeline::new(new.core.clone());
            let writable = super::restore_calibration(&new, &mut p);
            self.pipeline = p;
            self.saver = if writable {
                start_saver(&new, &self.pipeline)
            } else {
                None
            };
        } else if new.save_interval != self.cfg.save_interval {
            self.finish_saver();
            self.saver = start_saver(&new, &self.pipeline);
        }
        if new.nmea.as_ref().map(|n| n.encoder) != self.cfg.nmea.as_ref().map(|n| n.encoder) {
            self.nmea = new.nmea.as_ref().map(|n| Encoder::new(&n.encoder));
        }
        if new.capture != self.cfg.capture {
            self.capture = crate::capture::Recorder::start(&new);
        }
        self.tracker = Tracker::new(new.service.stale_after);
        self.cfg = new;
        self.backoff.reset();
        self.complaints.clear();
        self.set_error(None);
        self.announce();
        tracing::info!(device = %self.cfg.device_path.display(), baud = self.cfg.baud, "configuration reloaded; reopening the device");
    }

    /// Says when the host clock first measures the module's rate (loudly
    /// if `rate_hz` disagrees: the measured one is used) and, at most every
    /// [`LOST_REPORT_INTERVAL`], that more cycles were lost.
    fn check_timing(&mut self, now: Instant) {
        let tb = self.pipeline.timebase();
        let (rate, lost) = (tb.rate_hz(), tb.lost_cycles());
        let (told_rate, told_lost, told_at) = self.timing_told;
        if let (Some(r), None) = (rate, told_rate) {
            let configured = self.cfg.rate_hz;
            if (r / configured - 1.0).abs() > headingd_core::timebase::DISAGREE_FRACTION {
                tracing::warn!(measured_hz = r, rate_hz = configured, "the module sends at {r:.2} Hz, not the configured rate_hz = {configured}: integrating at the measured rate; set device.rate_hz to match");
            } else {
                tracing::info!(measured_hz = r, "module rate measured");
            }
            // a slower module than configured is not stale between samples
            self.tracker
                .allow_silence(crate::config::stale_after(r, 0.25));
            self.announce();
        } else if lost != told_lost && now.duration_since(told_at) >= LOST_REPORT_INTERVAL {
            tracing::info!(lost_cycles = lost, "cycles lost on the line");
            self.announce();
        }
    }

    /// Reads an open port until it fails (`None`: reopen) or a control
    /// message arrives.
    fn serve(&mut self, port: TTYPort, control: &mpsc::Receiver<Control>) -> Option<Control> {
        self.capture.opened(port.baud_rate().ok());
        // another module may be on the line now
        self.pipeline.redetect();
        self.at_open = (
            Stats::get(&self.out.stats.bytes_read),
            self.pipeline.counters().decode,
        );
        self.opens += 1;
        Stats::add(&self.out.stats.opens, 1);
        self.backoff.reset();
        self.complaints.clear();
        self.set_error(None);
        self.tracker.opened(Instant::now());
        self.announce();
        tracing::info!(device = %self.cfg.device_path.display(), port = port.name().unwrap_or_default(), baud = self.cfg.baud, "device open");
        let opened = device::Identity::of_port(&port);
        let end = self.read_until_error(port, opened, control);
        // A cycle cut by the failure must not be completed by the next device.
        self.pipeline.discard_partial();
        match end {
            Ok(c) => Some(c),
            Err(e) => {
                tracing::warn!(device = %self.cfg.device_path.display(), error = %e, "device lost; reopening");
                self.tracker.opening();
                self.set_error(Some(e.to_string()));
                self.announce();
                None
            }
        }
    }

    /// Encodes records into the batch (and NMEA bursts to their server).
    fn encode(&mut self, records: &mut Vec<Record>) {
        for r in records.drain(..) {
            self.cal_log.observe(&r);
            self.writer.write(&r, self.batch.buf());
            self.batch.end_line();
            Stats::add(&self.out.stats.records, 1);
            if let (Some(tx), Some(enc), Record::Att(a)) = (&self.out.nmea, self.nmea.as_mut(), &r)
            {
                if let Some(burst) = enc.on_att(a) {
                    // no receivers is fine: no NMEA client right now
                    let _ = tx.send(Line::from(burst.as_bytes()));
                }
            }
        }
    }

    /// Sends the gathered lines to every client, one write each.
    fn flush(&mut self) {
        if !self.batch.is_empty() {
            self.out.hub.send_batch(&self.batch);
            self.batch.clear();
        }
    }

    fn read_until_error(
        &mut self,
        mut port: TTYPort,
        opened: Option<device::Identity>,
        control: &mpsc::Receiver<Control>,
    ) -> io::Result<Control> {
        let mut buf = vec![0u8; READ_BUFFER];
        let mut records = Vec::new();
        let window = self.cfg.service.batch;
        let idle_timeout = self.read_timeout();
        let fd = port.as_raw_fd();
        // one system call per wake-up, where the wait allows it
        let timed = match tty_read::set_timed_reads(fd) {
            Ok(()) => true,
            Err(e) => {
                tracing::debug!(error = %e, "cannot set timed reads; polling before each read");
                false
            }
        };
        // when the lines gathered so far are due to leave
        let mut due: Option<Instant> = None;
        // the last read found bytes
        let mut streaming = false;
        // when the last read returned
        let mut now = Instant::now();
        loop {
            if let Some(s) = self.saver.as_mut() {
                let p = &self.pipeline;
                let trusted = p.calibrator().status() == MagStatus::Normal;
                s.maybe_save(now, p.calibrator().counters().learned, trusted, || {
                    p.calibration_state()
                });
            }
            match control.try_recv() {
                Ok(c) => {
                    self.flush();
                    return Ok(c);
                }
                Err(mpsc::TryRecvError::Disconnected) => {
                    self.flush();
                    return Ok(Control::Stop);
                }
                Err(mpsc::TryRecvError::Empty) => {}
            }
            // With a batch window, while bytes keep coming, sleep to the
            // window's end and take in one read whatever arrived meanwhile:
            // one wake-up per window, not per cycle. Without a window, or
            // once a read found nothing, wait for the next bytes.
            if due.is_none() && streaming && !window.is_zero() {
                due = Some(Instant::now() + window);
            }
            let timeout = match due {
                Some(d) => {
                    let left = d.saturating_duration_since(Instant::now());
                    if !left.is_zero() {
                        std::thread::sleep(left);
                    }
                    Duration::ZERO
                }
                None => idle_timeout,
            };
            // A timed read waits up to tty_read::WAIT, which may be longer
            // than the idle timeout: only while staleness is further off.
            let read = if timed
                && due.is_none()
                && self
                    .tracker
                    .until_stale(now)
                    .is_none_or(|d| d >= tty_read::WAIT)
            {
                tty_read::read(fd, &mut buf, now)
            } else {
                if port.timeout() != timeout {
                    let _ = port.set_timeout(timeout);
                }
                port.read(&mut buf)
            };
            now = Instant::now();
            let result = match read {
                Ok(0) => Err(io::Error::new(io::ErrorKind::UnexpectedEof, "end of file")),
                Ok(n) => {
                    let host_time = crate::clock::now();
                    self.capture.record(&buf[..n]);
                    Stats::add(&self.out.stats.bytes_read, n as u64);
                    let before = self.pipeline.counters().samples;
                    let refused = self.pipeline.restore_failures().0;
                    self.pipeline.push(&buf[..n], host_time, &mut records);
                    if let (n, Some(why)) = self.pipeline.restore_failures() {
                        if n > refused {
                            tracing::warn!(reason = why, "restored calibration does not fit this module's field; calibrating afresh");
                        }
                    }
                    if self.pipeline.counters().samples > before && self.tracker.sample(now) {
                        self.set_error(None);
                        self.announce();
                    }
                    self.check_timing(now);
                    self.encode(&mut records);
                    self.refresh_counters(now);
                    streaming = true;
                    if due.is_none() && !self.batch.is_empty() && !window.is_zero() {
                        due = Some(now + window);
                    }
                    Ok(())
                }
                // serialport's timeout means "no data", not an error
                Err(e)
                    if matches!(
                        e.kind(),
                        io::ErrorKind::TimedOut
                            | io::ErrorKind::Interrupted
                            | io::ErrorKind::WouldBlock
                    ) =>
                {
                    streaming = false;
                    Ok(())
                }
                Err(e) => Err(e),
            };
            if due.is_none_or(|d| now >= d) || result.is_err() {
                self.flush();
                due = None;
            }
            result?;
            if self.tracker.tick(now) {
                // no old heading is presented as new: drop the cut cycle
                self.pipeline.discard_partial();
                let limit = self.tracker.stale_after().as_secs_f64();
                let read = Stats::get(&self.out.stats.bytes_read) - self.at_open.0;
                let decoded =
                    super::diagnose::since(&self.pipeline.counters().decode, &self.at_open.1);
                let why = super::diagnose::no_frame(read, &decoded)
                    .unwrap_or_else(|| format!("no sample for {limit:.2} s"));
                self.set_error(Some(why));
                self.announce();
            }
            // A silent device whose path now names another one (a udev
            // symlink pointed at a new /dev/ttyUSBn) is left for that one.
            if !streaming && self.tracker.state() == DeviceState::Stale {
                let now_named = device::Identity::of_path(&self.cfg.device_path);
                if opened.is_some() && now_named.is_some() && now_named != opened {
                    return Err(io::Error::other(format!(
                        "{} now names another device",
                        self.cfg.device_path.display()
                    )));
                }
            }
            self.feed_watchdog(now);
        }
    }
}
