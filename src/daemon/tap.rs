//! An in-process client of the [`Hub`]: the network outputs (gpsd over TCP
//! and the others) read the very lines the Unix socket clients get.
//!
//! ```text
//!  serial thread ─► hub ─► (socket pair, joined like any client) ─► reader task ─► broadcast ─► outputs
//! ```
//! The serial thread's path is the hub's as it always is: one non-blocking
//! send into one more socket. A flusher task writes what that socket could
//! not take at once (the hub bounds it, as for any client); the reader task
//! cuts the stream into lines and broadcasts them, never waiting for an
//! output (a lagging receiver skips lines and learns how many).

use super::hub::{Hub, Outlet, Take};
use super::Line;
use std::io;
use std::os::unix::io::AsRawFd;
use std::os::unix::net::UnixStream;
use std::sync::Arc;
use tokio::io::{AsyncBufReadExt, BufReader};
use tokio::sync::{broadcast, watch};

/// Longest line the tap passes on; a longer one is cut off and dropped.
const MAX_LINE: usize = 1 << 20;

/// The running tap: subscribe for every record and STATUS line (each ending
/// in `\n`), starting with the newest STATUS.
pub struct Tap {
    tx: broadcast::Sender<Line>,
    tasks: Vec<tokio::task::JoinHandle<()>>,
}

impl Tap {
    /// Joins the hub now; lines sent from here on are broadcast. Each
    /// subscriber may fall `queue` lines behind before it skips.
    pub fn start(
        hub: Arc<Hub>,
        queue: usize,
        buffer_bytes: usize,
        stop: watch::Receiver<bool>,
    ) -> io::Result<Tap> {
        let (ours, theirs) = UnixStream::pair()?;
        ours.set_nonblocking(true)?;
        theirs.set_nonblocking(true)?;
        crate::sys::set_send_buffer(ours.as_raw_fd(), buffer_bytes);
        let theirs = tokio::net::UnixStream::from_std(theirs)?;
        let outlet = hub.join(ours.as_raw_fd(), b"");
        let ours = tokio::net::UnixStream::from_std(ours)?;
        let (tx, _) = broadcast::channel(queue.max(16));
        let flusher = tokio::spawn(flush(ours, outlet, hub, stop.clone()));
        let reader = tokio::spawn(read(theirs, tx.clone(), stop));
        Ok(Tap {
            tx,
            tasks: vec![flusher, reader],
        })
    }

    pub fn subscribe(&self) -> broadcast::Receiver<Line> {
        self.tx.subscribe()
    }

    /// Waits for both tasks to end (after the stop signal).
    pub async fn join(self) {
        for t in self.tasks {
            let _ = t.await;
        }
    }
}

/// Writes what the hub left pending, in order, until stopped; then leaves
/// the hub before the socket closes.
async fn flush(
    ours: tokio::net::UnixStream,
    outlet: Arc<Outlet>,
    hub: Arc<Hub>,
    mut stop: watch::Receiver<bool>,
) {
    'serve: loop {
        tokio::select! {
            _ = stop.changed() => break,
            _ = outlet.wake.notified() => loop {
                match outlet.take() {
                    Take::Bytes(b) => {
                        if write_all(&ours, &b).await.is_err() {
                            break 'serve;
                        }
                    }
                    Take::Idle => break,
                    Take::Closed => break 'serve,
                }
            },
        }
    }
    hub.leave(&outlet);
    drop(ours);
}

async fn write_all(s: &tokio::net::UnixStream, mut buf: &[u8]) -> io::Result<()> {
    while !buf.is_empty() {
        match s.try_write(buf) {
            Ok(0) => return Err(io::ErrorKind::WriteZero.into()),
            Ok(n) => buf = &buf[n..],
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => s.writable().await?,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

/// Cuts the stream into lines and broadcasts each (none listening is fine).
async fn read(
    theirs: tokio::net::UnixStream,
    tx: broadcast::Sender<Line>,
    mut stop: watch::Receiver<bool>,
) {
    let mut r = BufReader::with_capacity(64 * 1024, theirs);
    let mut line = Vec::with_capacity(1024);
    loop {
        line.clear();
        let got = tokio::select! {
            _ = stop.changed() => break,
            g = read_line(&mut r, &mut line) => g,
        };
        match got {
            Ok(true) => {
                let _ = tx.send(Line::from(line.as_slice()));
            }
            Ok(false) => {}
            Err(_) => break,
        }
    }
}

/// One line into `out`: `Ok(true)` for a whole line, `Ok(false)` for one cut
/// off at [`MAX_LINE`] (dropped), an error at end of stream.
async fn read_line(
    r: &mut BufReader<tokio::net::UnixStream>,
    out: &mut Vec<u8>,
) -> io::Result<bool> {
    loop {
        let buf = r.fill_buf().await?;
        if buf.is_empty() {
            return Err(io::ErrorKind::UnexpectedEof.into());
        }
        let (used, done) = match buf.iter().position(|&b| b == b'\n') {
            Some(i) => (i + 1, true),
            None => (buf.len(), false),
        };
        if out.len() + used <= MAX_LINE {
            out.extend_from_slice(&buf[..used]);
        }
        let whole = out.last() == Some(&b'\n');
        r.consume(used);
        if done {
            return Ok(whole);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::daemon::stats::Stats;

    #[test]
    fn subscribers_get_the_newest_status_then_every_line_in_order() {
        let rt = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .unwrap();
        rt.block_on(async {
            let stats = Arc::new(Stats::default());
            let hub = Arc::new(Hub::new(
                stats,
                1 << 20,
                100_000,
                crate::daemon::status_line::StatusLine::from_line(b"S0\n"),
            ));
            let (stop_tx, stop) = watch::channel(false);
            let tap = Tap::start(hub.clone(), 100_000, 1 << 16, stop).unwrap();
            let mut rx = tap.subscribe();
            let big = "x".repeat(3000);
            for i in 0..200 {
                hub.send(format!("{i} {big}\n").as_bytes());
            }
            let first = rx.recv().await.unwrap();
            assert_eq!(&*first, b"S0\n");
            for i in 0..200 {
                let l = rx.recv().await.unwrap();
                assert!(l.starts_with(format!("{i} x").as_bytes()));
                assert!(l.ends_with(b"x\n"));
            }
            stop_tx.send(true).unwrap();
            tap.join().await;
            assert_eq!(hub.clients(), 0, "the tap left the hub");
        });
    }
}
