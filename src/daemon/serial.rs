//! The serial reader: the one place bytes enter and the host clock is read.
//!
//! Opens the configured path (8N1, no flow control, exclusive), reads with a
//! short timeout (a timeout means "no data", and is when the stop flag is
//! checked), stamps each read with the host time, runs the pure core and
//! hands the encoded lines to the broadcast channel, which never blocks.
//! A read error or end of file closes the port and reopens it by path after
//! a pause; the core, and with it the calibration, is kept.

use super::stats::Stats;
use super::Line;
use crate::config::Config;
use crate::pipeline::Pipeline;
use crate::statefile::Saver;
use crate::time::Timestamp;
use serialport::{DataBits, FlowControl, Parity, StopBits, TTYPort};
use std::io::{self, Read};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};
use tokio::sync::broadcast;

/// How long one read waits for data before the stop flag is looked at.
const READ_TIMEOUT: Duration = Duration::from_millis(100);
/// Pause before reopening a device that failed.
const REOPEN_DELAY: Duration = Duration::from_secs(1);

pub fn open(cfg: &Config) -> serialport::Result<TTYPort> {
    let path = cfg.device_path.to_string_lossy();
    let mut port = serialport::new(path, cfg.baud)
        .data_bits(DataBits::Eight)
        .parity(Parity::None)
        .stop_bits(StopBits::One)
        .flow_control(FlowControl::None)
        .timeout(READ_TIMEOUT)
        .open_native()?;
    port.set_exclusive(true)?;
    Ok(port)
}

pub fn run(
    cfg: &Config,
    mut pipeline: Pipeline,
    tx: &broadcast::Sender<Line>,
    stop: &AtomicBool,
    stats: &Stats,
) {
    let mut saver = start_saver(cfg, &pipeline);
    let mut last_complaint: Option<Instant> = None;
    let mut capture = crate::capture::Recorder::start(cfg);
    while !stop.load(Ordering::Relaxed) {
        match crate::baud::open_probing(cfg, open) {
            Ok(port) => {
                capture.opened(serialport::SerialPort::baud_rate(&port).ok());
                Stats::add(&stats.opens, 1);
                last_complaint = None;
                tracing::info!(device = %cfg.device_path.display(), baud = cfg.baud, "device open");
                match read_until_error(
                    port,
                    &mut pipeline,
                    tx,
                    stop,
                    stats,
                    saver.as_mut(),
                    &capture,
                ) {
                    Ok(()) => break,
                    Err(e) => {
                        tracing::warn!(device = %cfg.device_path.display(), error = %e, "device lost; reopening")
                    }
                }
            }
            Err(e) => {
                // say it once a minute, not once a second
                if last_complaint.is_none_or(|t| t.elapsed() >= Duration::from_secs(60)) {
                    tracing::warn!(device = %cfg.device_path.display(), error = %e, "cannot open device; retrying");
                    last_complaint = Some(Instant::now());
                }
            }
        }
        let until = Instant::now() + REOPEN_DELAY;
        while Instant::now() < until && !stop.load(Ordering::Relaxed) {
            std::thread::sleep(READ_TIMEOUT);
        }
    }
    if let Some(s) = saver {
        let learned = pipeline.calibrator().counters().learned;
        if let Err(e) = s.finish(learned, pipeline.calibration_state()) {
            tracing::warn!(error = %e, "cannot save the calibration at exit");
        }
    }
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

/// Reads until `stop` (returns Ok) or a device error (returns it).
fn read_until_error(
    mut port: TTYPort,
    pipeline: &mut Pipeline,
    tx: &broadcast::Sender<Line>,
    stop: &AtomicBool,
    stats: &Stats,
    mut saver: Option<&mut Saver>,
    capture: &crate::capture::Recorder,
) -> io::Result<()> {
    let mut buf = [0u8; 4096];
    let mut records = Vec::new();
    let mut line = Vec::with_capacity(1024);
    while !stop.load(Ordering::Relaxed) {
        if let Some(s) = saver.as_deref_mut() {
            let learned = pipeline.calibrator().counters().learned;
            s.maybe_save(Instant::now(), learned, || pipeline.calibration_state());
        }
        let n = match port.read(&mut buf) {
            Ok(0) => return Err(io::Error::new(io::ErrorKind::UnexpectedEof, "end of file")),
            Ok(n) => n,
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::TimedOut
                        | io::ErrorKind::Interrupted
                        | io::ErrorKind::WouldBlock
                ) =>
            {
                continue
            }
            Err(e) => return Err(e),
        };
        let now = Timestamp::now();
        capture.record(&buf[..n]);
        Stats::add(&stats.bytes_read, n as u64);
        pipeline.push(&buf[..n], now, &mut records);
        for r in records.drain(..) {
            line.clear();
            r.write_json(&mut line);
            Stats::add(&stats.records, 1);
            // no receivers is fine: nobody is listening right now
            let _ = tx.send(Line::from(line.as_slice()));
        }
    }
    Ok(())
}
