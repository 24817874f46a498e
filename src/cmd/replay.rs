//! `headingd replay FILE`: a recorded byte stream through the same pipeline,
//! as fast as it goes, NDJSON to stdout; a summary with throughput to stderr.

use super::ConfigArg;
use headingd::config::{self, Overrides};
use headingd::pipeline::Pipeline;
use headingd::time::Timestamp;
use std::io::Write;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The recorded bytes.
    pub file: PathBuf,
    #[command(flatten)]
    pub config: ConfigArg,
    /// Decode and compute but write no records (for timing the core alone).
    #[arg(long)]
    pub quiet: bool,
    /// Continue from this calibration state if it exists, and save the
    /// state reached at the end of the file there.
    #[arg(long, value_name = "PATH")]
    pub state_file: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<(), String> {
    let cfg = config::load(a.config.config.as_deref(), &Overrides::default())
        .map_err(|e| e.to_string())?;
    let bytes = std::fs::read(&a.file).map_err(|e| format!("{}: {e}", a.file.display()))?;
    // A file has no read times: samples without module time are stamped at
    // the configured output rate from the Unix epoch, so output is repeatable.
    let mut p = Pipeline::new(cfg.core.clone()).with_synthetic_clock(Timestamp(0), cfg.rate_hz);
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
    let mut emit = |records: &mut Vec<headingd::report::Record>| -> std::io::Result<()> {
        for r in records.drain(..) {
            n_rec += 1;
            n_att += u64::from(matches!(r, headingd::report::Record::Att(_)));
            line.clear();
            r.write_json(&mut line);
            if !a.quiet {
                out.write_all(&line)?;
            }
        }
        Ok(())
    };
    for chunk in bytes.chunks(4096) {
        p.push(chunk, Timestamp(0), &mut records);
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
        "replay: {} bytes, {} samples, {} records ({} ATT) in {:.3} s = {:.0} samples/s; dropped bytes: header {} type {} checksum {}",
        bytes.len(),
        c.samples,
        n_rec,
        n_att,
        secs,
        c.samples as f64 / secs.max(1e-9),
        c.decode.bad_header,
        c.decode.unknown_type,
        c.decode.bad_checksum
    );
    Ok(())
}
