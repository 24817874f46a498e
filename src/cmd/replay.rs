//! `headingd replay FILE...`: recorded bytes through the same pipeline, as
//! fast as it goes, NDJSON to stdout; a summary with throughput to stderr.
//!
//! A capture file (`[capture] dir`) starts with a header naming the
//! protocol, the output rate and the start time: replay uses them, so
//! samples without module time are stamped `start + n / rate` and the
//! declination is the one of that date. Several files (a rotated capture)
//! are replayed as one stream, in the order given. A file without a header
//! (`headingd sim --output`) is raw bytes: the configuration says what they
//! are, and the clock starts at the Unix epoch.

use super::ConfigArg;
use headingd::capture::Header;
use headingd::config::{self, Overrides};
use headingd_core::pipeline::Pipeline;
use headingd_core::protocol::ProtocolSetting;
use headingd_core::time::Timestamp;
use std::io::Write;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The recorded bytes (capture files or raw).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    #[command(flatten)]
    pub config: ConfigArg,
    /// The module family, overriding the capture header and the configuration.
    #[arg(long, value_parser = ["witmotion", "vectornav", "hipnuc", "auto"])]
    pub protocol: Option<String>,
    /// Decode and compute but write no records (for timing the core alone).
    #[arg(long)]
    pub quiet: bool,
    /// Continue from this calibration state if it exists, and save the
    /// state reached at the end of the file there.
    #[arg(long, value_name = "PATH")]
    pub state_file: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<(), String> {
    let mut cfg = config::load(a.config.config.as_deref(), &Overrides::default())
        .map_err(|e| e.to_string())?;
    let mut data = Vec::new();
    let mut first: Option<Header> = None;
    for f in &a.files {
        let bytes = std::fs::read(f).map_err(|e| format!("{}: {e}", f.display()))?;
        let (h, body) = Header::split(&bytes);
        data.extend_from_slice(body);
        if first.is_none() {
            first = h;
        }
    }
    let header = first.unwrap_or_default();
    let from_header = ProtocolSetting::from_name(&header.protocol);
    if let Some(p) = a
        .protocol
        .as_deref()
        .and_then(ProtocolSetting::from_name)
        .or(from_header)
    {
        cfg.core.protocol = p;
    }
    // A file has no read times: samples without module time are stamped at
    // the recorded output rate from the recorded start, so output is
    // repeatable.
    let start = header.start.unwrap_or(Timestamp(0));
    let rate = header.rate_hz.unwrap_or(cfg.rate_hz);
    let mut p = Pipeline::new(cfg.core.clone()).with_synthetic_clock(start, rate);
    if let Some(path) = &a.state_file {
        match headingd::statefile::peek(path) {
            Ok(Some(st)) => p
                .restore_calibration(&st)
                .map_err(|e| format!("{}: {e}", path.display()))?,
            Ok(None) => {}
            Err(e) => return Err(format!("{}: {e}", path.display())),
        }
    }
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::with_capacity(1 << 16, stdout.lock());
    let mut records = Vec::new();
    let mut line = Vec::with_capacity(1024);
    let (mut n_att, mut n_rec) = (0u64, 0u64);
    let started = std::time::Instant::now();
    let mut emit = |records: &mut Vec<headingd_core::report::Record>| -> std::io::Result<()> {
        for r in records.drain(..) {
            n_rec += 1;
            n_att += u64::from(matches!(r, headingd_core::report::Record::Att(_)));
            line.clear();
            r.write_json(&mut line);
            if !a.quiet {
                out.write_all(&line)?;
            }
        }
        Ok(())
    };
    for chunk in data.chunks(4096) {
        p.push(chunk, start, &mut records);
        emit(&mut records).map_err(|e| e.to_string())?;
    }
    p.finish(&mut records);
    emit(&mut records).map_err(|e| e.to_string())?;
    out.flush().map_err(|e| e.to_string())?;
    if let (Some(path), Some(st)) = (&a.state_file, p.calibration_state()) {
        headingd::statefile::save(path, &st).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    let secs = started.elapsed().as_secs_f64();
    let c = p.counters();
    eprintln!(
        "replay: {} bytes, {} samples, {} records ({} ATT) in {:.3} s = {:.0} samples/s; protocol {}; dropped bytes: header {} type {} checksum {} length {} malformed {}",
        data.len(),
        c.samples,
        n_rec,
        n_att,
        secs,
        c.samples as f64 / secs.max(1e-9),
        p.protocol().map_or("undetected", |p| p.name()),
        c.decode.bad_header,
        c.decode.unknown_type,
        c.decode.bad_checksum,
        c.decode.bad_length,
        c.decode.malformed,
    );
    Ok(())
}
