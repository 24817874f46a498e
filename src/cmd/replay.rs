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
//!
//! The files are read in chunks and each chunk's records are written as
//! they come: memory stays the same whatever the files' size. On a terminal
//! (or with `--progress`) a line a second on stderr says how far it is.

use super::ConfigArg;
use headingd::capture::header::MAX_HEADER;
use headingd::capture::Header;
use headingd::config::{self, Overrides};
use headingd_core::pipeline::Pipeline;
use headingd_core::protocol::ProtocolSetting;
use headingd_core::time::Timestamp;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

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
    /// Samples, rate and time left on stderr once a second (the default
    /// when stderr is a terminal).
    #[arg(long)]
    pub progress: bool,
}

/// Bytes read from a file at a time.
const CHUNK: usize = 64 * 1024;

/// Bytes of records gathered before they are written to stdout.
const OUT_BUF: usize = 64 * 1024;

/// An open input file: the bytes after its header come from `rest` first.
struct Input {
    file: std::fs::File,
    name: PathBuf,
    rest: Vec<u8>,
    /// Bytes of the capture header (0 for a raw file).
    header_len: u64,
}

impl Input {
    /// Opens `path` and reads just enough to split off a capture header.
    fn open(path: &Path) -> Result<(Input, Option<Header>), String> {
        let err = |e: std::io::Error| format!("{}: {e}", path.display());
        let mut file = std::fs::File::open(path).map_err(err)?;
        // a header is at most MAX_HEADER bytes; read that much (or all)
        let mut head = Vec::with_capacity(MAX_HEADER);
        (&mut file)
            .take(MAX_HEADER as u64)
            .read_to_end(&mut head)
            .map_err(err)?;
        let (h, body) = Header::split(&head);
        let rest = body.to_vec();
        Ok((
            Input {
                file,
                name: path.to_path_buf(),
                header_len: (head.len() - rest.len()) as u64,
                rest,
            },
            h,
        ))
    }

    /// The next bytes into `buf` (replacing its contents); empty at the end.
    fn next(&mut self, buf: &mut Vec<u8>) -> Result<(), String> {
        if !self.rest.is_empty() {
            buf.clear();
            std::mem::swap(buf, &mut self.rest);
            return Ok(());
        }
        // read over what the last read left (its length kept): only bytes
        // the buffer never held are zeroed, not all 64 KiB every chunk
        buf.resize(CHUNK, 0);
        let n = loop {
            match self.file.read(buf) {
                Ok(n) => break n,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(format!("{}: {e}", self.name.display())),
            }
        };
        buf.truncate(n);
        Ok(())
    }
}

/// The once-a-second progress line.
struct Progress {
    started: Instant,
    next: Instant,
    total_bytes: u64,
    /// Overwrite one line (a terminal) or write a line each time.
    terminal: bool,
    shown: bool,
}

impl Progress {
    fn new(total_bytes: u64, terminal: bool) -> Progress {
        let now = Instant::now();
        Progress {
            started: now,
            next: now + Duration::from_secs(1),
            total_bytes,
            terminal,
            shown: false,
        }
    }

    fn tick(&mut self, bytes: u64, samples: u64) {
        let now = Instant::now();
        if now >= self.next {
            self.next = now + Duration::from_secs(1);
            self.show(now, bytes, samples);
        }
    }

    fn show(&mut self, now: Instant, bytes: u64, samples: u64) {
        let secs = now.duration_since(self.started).as_secs_f64().max(1e-9);
        let done = bytes as f64 / (self.total_bytes as f64).max(1.0);
        let eta = if done > 0.0 {
            secs * (1.0 - done) / done
        } else {
            f64::NAN
        };
        let text = format!(
            "replay: {samples} samples, {:.0} samples/s, {:.0} % of {} bytes, ETA {:.0} s",
            samples as f64 / secs,
            done * 100.0,
            self.total_bytes,
            eta
        );
        let mut err = std::io::stderr().lock();
        let _ = if self.terminal {
            write!(err, "\r{text}\x1b[K")
        } else {
            writeln!(err, "{text}")
        };
        self.shown = true;
    }

    /// The end: a terminal's line is cleared before the summary; a log
    /// gets the final figures.
    fn done(&mut self, bytes: u64, samples: u64) {
        if self.terminal {
            if self.shown {
                eprint!("\r\x1b[K");
            }
        } else {
            self.show(Instant::now(), bytes, samples);
        }
    }
}

pub fn run(a: Args) -> Result<(), String> {
    let mut cfg = config::load(a.config.config.as_deref(), &Overrides::default())
        .map_err(|e| e.to_string())?;
    // the first file's header says what the bytes are; every file's
    // header is skipped
    let mut inputs = Vec::with_capacity(a.files.len());
    let mut first: Option<Header> = None;
    let mut total_bytes = 0u64;
    for (i, f) in a.files.iter().enumerate() {
        total_bytes += std::fs::metadata(f)
            .map_err(|e| format!("{}: {e}", f.display()))?
            .len();
        if i == 0 {
            let (input, h) = Input::open(f)?;
            first = h;
            inputs.push(Some(input));
        } else {
            // opened when its turn comes
            inputs.push(None);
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
    let mut out = stdout.lock();
    let mut records = Vec::new();
    // the lines are written straight into one buffer, handed to stdout
    // whenever it holds OUT_BUF bytes: no copy of a line or a record
    let mut buf = Vec::with_capacity(OUT_BUF + 4096);
    let (mut n_att, mut n_rec) = (0u64, 0u64);
    let mut writer = headingd_core::report::RecordWriter::default();
    let started = std::time::Instant::now();
    let mut emit =
        |records: &mut Vec<headingd_core::report::Record>, end: bool| -> std::io::Result<()> {
            for r in records.iter() {
                n_rec += 1;
                n_att += u64::from(matches!(r, headingd_core::report::Record::Att(_)));
                writer.write(r, &mut buf);
                if a.quiet {
                    buf.clear();
                } else if buf.len() >= OUT_BUF {
                    out.write_all(&buf)?;
                    buf.clear();
                }
            }
            records.clear();
            if end {
                out.write_all(&buf)?;
                buf.clear();
                out.flush()?;
            }
            Ok(())
        };
    let terminal = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let mut progress = (a.progress || terminal).then(|| Progress::new(total_bytes, terminal));
    let mut chunk = Vec::with_capacity(CHUNK);
    let (mut body_bytes, mut read_bytes) = (0u64, 0u64);
    for (slot, f) in inputs.iter_mut().zip(&a.files) {
        let mut input = match slot.take() {
            Some(i) => i,
            None => Input::open(f)?.0,
        };
        read_bytes += input.header_len;
        loop {
            input.next(&mut chunk)?;
            if chunk.is_empty() {
                break;
            }
            body_bytes += chunk.len() as u64;
            read_bytes += chunk.len() as u64;
            p.push(&chunk, start, &mut records);
            emit(&mut records, false).map_err(|e| e.to_string())?;
            if let Some(pr) = progress.as_mut() {
                pr.tick(read_bytes, p.counters().samples);
            }
        }
    }
    if let Some(pr) = progress.as_mut() {
        pr.done(read_bytes, p.counters().samples);
    }
    p.finish(&mut records);
    emit(&mut records, true).map_err(|e| e.to_string())?;
    if let (Some(path), Some(st)) = (&a.state_file, p.calibration_state()) {
        headingd::statefile::save(path, &st).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    let secs = started.elapsed().as_secs_f64();
    let c = p.counters();
    eprintln!(
        "replay: {} bytes, {} samples, {} records ({} ATT) in {:.3} s = {:.0} samples/s; protocol {}; dropped bytes: header {} type {} checksum {} length {} malformed {}",
        body_bytes,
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
