//! The capture writer: rotating files, written from their own thread.
//!
//! File names are `capture-<start>-<n>.hdc` (UTC start, a counter), so they
//! sort in time order; past `max_files` the oldest are deleted. No file
//! passes `max_file_bytes` (a read is split across files if it must be:
//! replaying the files in order gives the bytes back exactly), and a new one
//! is started whenever the port is reopened (a new header: the baud may have
//! changed). The serial thread
//! only hands over chunks through a bounded queue (`try_send`): when the
//! disk falls behind, chunks are dropped and counted; a write error is
//! logged once and capture stops, and reading the sensor never does.

use super::{CaptureConfig, Header};
use headingd_core::time::Timestamp;
use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{sync_channel, SyncSender, TrySendError};
use std::sync::Arc;

/// Chunks queued for the writer thread before new ones are dropped.
const QUEUE: usize = 1024;

enum Msg {
    /// A new port session: start a new file with this header.
    Open(Header),
    Bytes(Vec<u8>),
}

/// Counters of the capture.
#[derive(Debug, Default)]
pub struct CaptureStats {
    pub bytes_written: AtomicU64,
    pub files: AtomicU64,
    /// Bytes dropped because the writer fell behind or failed.
    pub bytes_dropped: AtomicU64,
}

/// The serial thread's end. Without a configuration every call is a no-op.
pub struct Recorder {
    tx: Option<SyncSender<Msg>>,
    header: Header,
    pub stats: Arc<CaptureStats>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Recorder {
    /// Starts the writer thread when `[capture] dir` is set.
    pub fn start(cfg: &crate::config::Config) -> Recorder {
        let header = Header {
            device: cfg.device_path.display().to_string(),
            protocol: cfg.core.protocol.name().to_string(),
            baud: None,
            rate_hz: Some(cfg.rate_hz),
            start: None,
        };
        let stats = Arc::new(CaptureStats::default());
        let Some(c) = cfg.capture.clone() else {
            return Recorder {
                tx: None,
                header,
                stats,
                thread: None,
            };
        };
        let (tx, rx) = sync_channel::<Msg>(QUEUE);
        let st = stats.clone();
        let thread = std::thread::Builder::new()
            .name("capture".into())
            .spawn(move || writer(c, rx, st))
            .map_err(|e| tracing::warn!(error = %e, "capture thread not started"))
            .ok();
        Recorder {
            tx: thread.as_ref().map(|_| tx),
            header,
            stats,
            thread,
        }
    }

    /// The port was (re)opened: the following bytes go to a new file.
    pub fn opened(&mut self, baud: Option<u32>) {
        self.header.baud = baud;
        self.header.start = Some(crate::clock::now());
        let h = self.header.clone();
        self.send(Msg::Open(h), 0);
    }

    /// Records bytes as read. Never blocks.
    pub fn record(&self, bytes: &[u8]) {
        if self.tx.is_some() {
            self.send(Msg::Bytes(bytes.to_vec()), bytes.len());
        }
    }

    fn send(&self, m: Msg, n: usize) {
        if let Some(tx) = &self.tx {
            if let Err(TrySendError::Full(_) | TrySendError::Disconnected(_)) = tx.try_send(m) {
                self.stats
                    .bytes_dropped
                    .fetch_add(n as u64, Ordering::Relaxed);
            }
        }
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        self.tx = None; // the writer drains the queue, then ends
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

struct Current {
    file: io::BufWriter<File>,
    len: u64,
    header_len: u64,
    header: Header,
}

fn writer(cfg: CaptureConfig, rx: std::sync::mpsc::Receiver<Msg>, stats: Arc<CaptureStats>) {
    let mut cur: Option<Current> = None;
    let mut header = Header::default();
    let mut seq = 0u64;
    let mut failed = false;
    for m in rx {
        if failed {
            if let Msg::Bytes(b) = m {
                stats
                    .bytes_dropped
                    .fetch_add(b.len() as u64, Ordering::Relaxed);
            }
            continue;
        }
        let r = match m {
            Msg::Open(h) => {
                header = h;
                cur = None;
                Ok(())
            }
            Msg::Bytes(b) => write_bytes(&cfg, &mut cur, &header, &mut seq, &b, &stats),
        };
        if let Err(e) = r {
            tracing::warn!(dir = %cfg.dir.display(), error = %e, "capture failed; no more bytes are recorded");
            failed = true;
        }
    }
    if let Some(mut c) = cur {
        let _ = c.file.flush();
    }
}

fn write_bytes(
    cfg: &CaptureConfig,
    cur: &mut Option<Current>,
    header: &Header,
    seq: &mut u64,
    mut b: &[u8],
    stats: &CaptureStats,
) -> io::Result<()> {
    while !b.is_empty() {
        let room = cur.as_ref().map_or(0, |c| {
            let left = cfg.max_file_bytes.saturating_sub(c.len) as usize;
            // a header longer than the limit still gets its data
            if c.len == c.header_len {
                left.max(1)
            } else {
                left
            }
        });
        if room == 0 {
            // full (or none yet): the next file, with the session's header
            let mut h = match cur.take() {
                Some(mut old) => {
                    old.file.flush()?;
                    old.header
                }
                None => header.clone(),
            };
            h.start = Some(crate::clock::now());
            *cur = Some(new_file(cfg, h, seq, stats)?);
            continue;
        }
        let n = room.min(b.len());
        if let Some(c) = cur {
            c.file.write_all(&b[..n])?;
            // flushed per read: a capture must survive the daemon being killed
            c.file.flush()?;
            c.len += n as u64;
            stats.bytes_written.fetch_add(n as u64, Ordering::Relaxed);
        }
        b = &b[n..];
    }
    Ok(())
}

fn file_name(start: Timestamp, seq: u64) -> String {
    let (y, mo, d, h, mi, s, us) = start.to_civil();
    format!(
        "capture-{y:04}{mo:02}{d:02}T{h:02}{mi:02}{s:02}.{:03}Z-{seq:04}.hdc",
        us / 1000
    )
}

/// Capture files in `dir`, oldest first.
pub fn list(dir: &Path) -> io::Result<Vec<PathBuf>> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("capture-") && n.ends_with(".hdc"))
        })
        .collect();
    v.sort();
    Ok(v)
}

fn new_file(
    cfg: &CaptureConfig,
    header: Header,
    seq: &mut u64,
    stats: &CaptureStats,
) -> io::Result<Current> {
    std::fs::create_dir_all(&cfg.dir)?;
    let path = cfg
        .dir
        .join(file_name(header.start.unwrap_or_default(), *seq));
    *seq += 1;
    let mut file = io::BufWriter::new(File::create(&path)?);
    let h = header.to_bytes();
    file.write_all(&h)?;
    stats.files.fetch_add(1, Ordering::Relaxed);
    let existing = list(&cfg.dir)?;
    let excess = existing.len().saturating_sub(cfg.max_files as usize);
    for old in existing.iter().take(excess) {
        let _ = std::fs::remove_file(old);
    }
    Ok(Current {
        file,
        len: h.len() as u64,
        header_len: h.len() as u64,
        header,
    })
}
