//! The calibration state file: atomic writes, careful reads, and a saver
//! that keeps fsync off the sensor path.
//!
//! Writing: the JSON goes to `<file>.tmp` in the same directory, is fsynced,
//! renamed over the file, and the directory is fsynced, so after a crash or
//! power cut the file is the old version or the new one, never a mix.
//! Reading: a missing file is a fresh start; a truncated, corrupt or
//! future-format file gives one clear reason, is moved aside to
//! `<file>.bad-<unix seconds>` (kept for a person to look at), and is also a
//! fresh start. Nothing here panics.

use headingd_core::calib::state::{CalState, FORMAT};
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

fn tmp_path(path: &Path) -> PathBuf {
    let mut p = path.as_os_str().to_owned();
    p.push(".tmp");
    PathBuf::from(p)
}

/// Writes `bytes` to `path` atomically (temp file, fsync, rename, fsync dir).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&dir)?;
    let tmp = tmp_path(path);
    let written = (|| {
        let mut f = OpenOptions::new()
            .write(true)
            .create(true)
            .truncate(true)
            .open(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if let Err(e) = written {
        // a half-written temporary file is of no use to anyone
        let _ = fs::remove_file(&tmp);
        return Err(e);
    }
    File::open(&dir)?.sync_all()
}

pub fn save(path: &Path, state: &CalState) -> io::Result<()> {
    let bytes = serde_json::to_vec_pretty(state).map_err(io::Error::other)?;
    write_atomic(path, &bytes)
}

/// What reading the state file gave.
#[derive(Debug)]
pub enum Loaded {
    /// No file: a fresh start.
    Missing,
    Ok(Box<CalState>),
    /// Unusable: why, and where it was moved (if it could be).
    Bad {
        reason: String,
        moved_to: Option<PathBuf>,
    },
}

/// Moves an unusable file out of the way, keeping it.
pub fn set_aside(path: &Path, now_unix_s: u64) -> Option<PathBuf> {
    let mut p = path.as_os_str().to_owned();
    p.push(format!(".bad-{now_unix_s}"));
    let to = PathBuf::from(p);
    fs::rename(path, &to).ok().map(|_| to)
}

/// Reads the state without touching the file (for `calibration show`):
/// `Ok(None)` if there is none, `Err(reason)` if it is unusable.
pub fn peek(path: &Path) -> Result<Option<CalState>, String> {
    match read(path) {
        Ok(None) => Ok(None),
        Ok(Some(text)) => parse(&text).map(Some),
        Err(e) => Err(e),
    }
}

/// The file's bytes; `Ok(None)` if there is none. Anything but a regular
/// file (a FIFO, a device, a directory) is refused without being opened,
/// so reading never waits.
fn read(path: &Path) -> Result<Option<Vec<u8>>, String> {
    match fs::metadata(path) {
        Ok(md) if !md.is_file() => return Err("not a regular file".into()),
        Ok(_) => {}
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(format!("cannot read: {e}")),
    }
    match fs::read(path) {
        Ok(t) => Ok(Some(t)),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(format!("cannot read: {e}")),
    }
}

fn parse(text: &[u8]) -> Result<CalState, String> {
    // Read the format first, so a future file says so instead of failing
    // on a field this build does not know.
    let format = serde_json::from_slice::<serde_json::Value>(text)
        .ok()
        .and_then(|v| v.get("format").and_then(serde_json::Value::as_u64));
    match format {
        Some(f) if f != u64::from(FORMAT) => {
            Err(format!("format {f}, this build reads format {FORMAT}"))
        }
        _ => serde_json::from_slice::<CalState>(text)
            .map_err(|e| format!("not a calibration state: {e}")),
    }
}

/// Reads the state. A file that cannot be read or is not a state is moved
/// aside (kept for a person); if it cannot be moved either, `moved_to` is
/// `None` and the file must not be written over.
pub fn load(path: &Path) -> Loaded {
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let bad = |reason: String| Loaded::Bad {
        reason,
        moved_to: set_aside(path, now),
    };
    match read(path) {
        Ok(None) => Loaded::Missing,
        Ok(Some(text)) => match parse(&text) {
            Ok(s) => Loaded::Ok(Box::new(s)),
            Err(reason) => bad(reason),
        },
        Err(reason) => bad(reason),
    }
}

/// Saves periodically from a writer thread: the serial thread only
/// serialises (about a millisecond) and hands the bytes over; a save that
/// finds the writer still busy is made at the next chance. The state
/// counts as saved only once the writer reports the file written; a failed
/// save (disk full, read-only) is reported and tried again after
/// [`RETRY_AFTER`] (or the interval, if shorter), and the save at stop is
/// then made.
pub struct Saver {
    path: PathBuf,
    interval: Duration,
    last: Option<Instant>,
    /// `learned` of the newest state on disk.
    saved_learned: Option<u64>,
    /// `learned` of the state the writer has now, and whether it is trusted.
    in_flight: Option<(u64, bool)>,
    /// A trusted (mag_st "N") state is on disk.
    saved_trusted: bool,
    /// When the last failed save was reported.
    failed_at: Option<Instant>,
    /// Saves that failed since the start.
    pub failures: u64,
    tx: Option<mpsc::SyncSender<(u64, Vec<u8>)>>,
    done: mpsc::Receiver<(u64, io::Result<()>)>,
    writer: Option<std::thread::JoinHandle<()>>,
}

/// A failed save is tried again after this long at most.
pub const RETRY_AFTER: Duration = Duration::from_secs(10);

impl Saver {
    pub fn new(path: PathBuf, interval: Duration) -> io::Result<Saver> {
        let (tx, rx) = mpsc::sync_channel::<(u64, Vec<u8>)>(1);
        let (done_tx, done) = mpsc::channel();
        let p = path.clone();
        let writer = std::thread::Builder::new()
            .name("state-writer".into())
            .spawn(move || {
                for (learned, bytes) in rx {
                    if done_tx.send((learned, write_atomic(&p, &bytes))).is_err() {
                        break;
                    }
                }
            })?;
        Ok(Saver {
            path,
            interval,
            last: None,
            saved_learned: None,
            in_flight: None,
            saved_trusted: false,
            failed_at: None,
            failures: 0,
            tx: Some(tx),
            done,
            writer: Some(writer),
        })
    }

    /// A restored state counts as saved.
    pub fn mark_saved(&mut self, learned: u64) {
        self.saved_learned = Some(learned);
    }

    /// Waits until the save in flight, if any, is finished (or `limit`
    /// passed), and takes its outcome.
    pub fn wait_for_writer(&mut self, limit: Duration) {
        if self.in_flight.is_some() {
            if let Ok(done) = self.done.recv_timeout(limit) {
                self.finished(Instant::now(), done);
            }
        }
    }

    /// What the writer finished since the last look.
    fn collect(&mut self, now: Instant) {
        while let Ok(done) = self.done.try_recv() {
            self.finished(now, done);
        }
    }

    fn finished(&mut self, now: Instant, (learned, r): (u64, io::Result<()>)) {
        {
            let trusted = self.in_flight.take().is_some_and(|(_, t)| t);
            match r {
                Ok(()) => {
                    if self.failed_at.take().is_some() {
                        tracing::info!(path = %self.path.display(), "calibration saved again after failures");
                    } else {
                        tracing::info!(path = %self.path.display(), "calibration saved");
                    }
                    self.saved_learned = Some(learned);
                    self.saved_trusted |= trusted;
                }
                Err(e) => {
                    self.failures += 1;
                    self.failed_at = Some(now);
                    tracing::warn!(path = %self.path.display(), error = %e, failures = self.failures, "cannot save the calibration; it stays unsaved and is tried again");
                }
            }
        }
    }

    /// Saves when the calibration learned since the last save on disk and
    /// either it is `trusted` (mag_st "N") and no trusted state is on disk
    /// yet, or the interval has passed (or a failed save is due again).
    pub fn maybe_save(
        &mut self,
        now: Instant,
        learned: u64,
        trusted: bool,
        state: impl FnOnce() -> Option<CalState>,
    ) {
        self.collect(now);
        let last = *self.last.get_or_insert(now);
        let wait = match self.failed_at {
            Some(_) => self.interval.min(RETRY_AFTER),
            None => self.interval,
        };
        let first_trusted = trusted && !self.saved_trusted && self.failed_at.is_none();
        if (!first_trusted && now.duration_since(last) < wait)
            || self.saved_learned == Some(learned)
            || self.in_flight.is_some()
        {
            return;
        }
        let Some(st) = state() else { return };
        let Ok(bytes) = serde_json::to_vec_pretty(&st) else {
            return;
        };
        if let Some(tx) = &self.tx {
            if tx.try_send((learned, bytes)).is_ok() {
                self.last = Some(now);
                self.in_flight = Some((learned, trusted));
            }
        }
    }

    /// The last save, made now and waited for (shutdown), unless the file
    /// already holds this state.
    pub fn finish(mut self, learned: u64, state: Option<CalState>) -> io::Result<()> {
        // let the writer drain first so the final state lands last
        drop(self.tx.take());
        if let Some(w) = self.writer.take() {
            let _ = w.join();
        }
        self.collect(Instant::now());
        match state {
            Some(st) if self.saved_learned != Some(learned) => {
                save(&self.path, &st)?;
                tracing::info!(path = %self.path.display(), "calibration saved");
                Ok(())
            }
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use headingd_core::calib::{Calibrator, CalibratorConfig};
    use headingd_core::time::Timestamp;
    use nalgebra::Vector3;

    fn some_state() -> CalState {
        let mut c = Calibrator::new(CalibratorConfig::default());
        for i in 0..50 {
            let a = f64::from(i) * 0.5;
            c.update(
                &Vector3::new(a.cos() * 100.0, a.sin() * 100.0, 20.0),
                None,
                Timestamp(i64::from(i) * 100_000),
            );
        }
        c.snapshot("dev", Timestamp(0)).unwrap()
    }

    fn dir(tag: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("headingd-statefile-{tag}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn save_then_load_round_trips() {
        let d = dir("rt");
        let p = d.join("cal.json");
        assert!(matches!(load(&p), Loaded::Missing));
        let st = some_state();
        save(&p, &st).unwrap();
        match load(&p) {
            Loaded::Ok(back) => assert_eq!(*back, st),
            other => panic!("{other:?}"),
        }
        assert!(!tmp_path(&p).exists());
        let _ = fs::remove_dir_all(&d);
    }

    #[test]
    fn truncated_corrupt_and_future_files_are_set_aside() {
        let d = dir("bad");
        let p = d.join("cal.json");
        let good = serde_json::to_string(&some_state()).unwrap();
        let future = good.replacen("\"format\":1", "\"format\":2", 1);
        for (text, why) in [
            (&good[..good.len() / 2], "not a calibration state"),
            ("\u{0}garbage", "not a calibration state"),
            (future.as_str(), "format 2"),
        ] {
            fs::write(&p, text).unwrap();
            match load(&p) {
                Loaded::Bad { reason, moved_to } => {
                    assert!(reason.contains(why), "{reason}");
                    let moved = moved_to.expect("moved aside");
                    assert_eq!(fs::read_to_string(&moved).unwrap(), text);
                    assert!(!p.exists());
                    fs::remove_file(moved).unwrap();
                }
                other => panic!("{other:?}"),
            }
        }
        let _ = fs::remove_dir_all(&d);
    }

    #[test]
    fn the_saver_saves_only_changes_and_the_last_state_on_finish() {
        let d = dir("saver");
        let p = d.join("cal.json");
        let st = some_state();
        let t0 = Instant::now();
        let mut s = Saver::new(p.clone(), Duration::from_secs(60)).unwrap();
        s.maybe_save(t0, 1, false, || Some(st.clone()));
        s.maybe_save(t0 + Duration::from_secs(30), 2, false, || {
            panic!("too early to serialise")
        });
        s.finish(2, Some(st.clone())).unwrap();
        assert!(matches!(load(&p), Loaded::Ok(_)));
        // nothing learned since the last save: finish writes nothing
        fs::remove_file(&p).unwrap();
        let mut s = Saver::new(p.clone(), Duration::from_secs(60)).unwrap();
        s.mark_saved(7);
        s.finish(7, Some(st)).unwrap();
        assert!(!p.exists());
        let _ = fs::remove_dir_all(&d);
    }

    #[test]
    fn the_first_trusted_state_is_saved_at_once_later_changes_at_the_interval() {
        let d = dir("trusted");
        let p = d.join("cal.json");
        let st = some_state();
        let t0 = Instant::now();
        let mut s = Saver::new(p.clone(), Duration::from_secs(300)).unwrap();
        s.mark_saved(3);
        s.maybe_save(t0, 4, false, || panic!("not trusted, too early"));
        let mut saved = 0;
        s.maybe_save(t0 + Duration::from_secs(1), 5, true, || {
            saved += 1;
            Some(st.clone())
        });
        assert_eq!(saved, 1, "saved as soon as trusted");
        s.wait_for_writer(Duration::from_secs(30));
        s.maybe_save(t0 + Duration::from_secs(2), 6, true, || {
            panic!("trusted again: waits for the interval")
        });
        s.maybe_save(t0 + Duration::from_secs(302), 6, true, || {
            saved += 1;
            Some(st.clone())
        });
        assert_eq!(saved, 2, "a change after the interval");
        // finish with nothing new writes nothing itself: the file is the writer's
        s.finish(6, Some(st)).unwrap();
        assert!(matches!(load(&p), Loaded::Ok(_)));
        let _ = fs::remove_dir_all(&d);
    }
}
