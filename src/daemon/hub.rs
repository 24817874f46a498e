//! Fan-out from the serial thread to every client, without a thread hop.
//!
//! The serial thread hands over a [`Batch`]: every line of one serial read
//! (or of one `output.batch_ms` window), back to back in one buffer. It goes
//! straight into each client's socket with one non-blocking `send`: the
//! usual case costs one system call per client per batch and wakes nobody. Only when a socket is full does the rest go to that
//! client's pending buffer (bounded; beyond it whole records are skipped and
//! counted), and the client's task is woken to flush it when the socket
//! drains, or to drop the client if it stays full past the timeout.
//!
//! Order is kept: while a client has pending bytes or its task is flushing,
//! new lines are appended behind them instead of being sent.

use super::stats::Stats;
use super::status_line::{Counters, StatusLine};
use std::os::unix::io::RawFd;
use std::sync::{Arc, Mutex, MutexGuard};
use tokio::sync::Notify;

/// One client as the serial thread sees it.
#[derive(Debug)]
pub struct Outlet {
    fd: RawFd,
    state: Mutex<OutletState>,
    /// Wakes the client's task: there is something to flush, or it closed.
    pub wake: Notify,
}

#[derive(Debug, Default)]
struct OutletState {
    pending: Vec<u8>,
    /// Lines in `pending` (a cut line counts as one).
    pending_lines: usize,
    /// The task holds bytes taken from `pending` that are not written yet.
    flushing: bool,
    /// A send failed for good: the peer is gone.
    closed: bool,
}

/// Lines back to back in one buffer, with where each ends, so a client
/// that has to skip drops whole lines.
#[derive(Debug, Default)]
pub struct Batch {
    bytes: Vec<u8>,
    ends: Vec<usize>,
}

impl Batch {
    pub fn new() -> Batch {
        Batch {
            bytes: Vec::with_capacity(8192),
            ends: Vec::with_capacity(64),
        }
    }

    /// The buffer to append one line to; [`Batch::end_line`] closes it.
    pub fn buf(&mut self) -> &mut Vec<u8> {
        &mut self.bytes
    }

    /// Marks the end of the line just appended (nothing if it is empty).
    pub fn end_line(&mut self) {
        if self.ends.last().copied().unwrap_or(0) < self.bytes.len() {
            self.ends.push(self.bytes.len());
        }
    }

    /// Appends one whole line.
    pub fn push_line(&mut self, line: &[u8]) {
        self.bytes.extend_from_slice(line);
        self.end_line();
    }

    pub fn is_empty(&self) -> bool {
        self.ends.is_empty()
    }

    pub fn lines(&self) -> usize {
        self.ends.len()
    }

    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }

    pub fn clear(&mut self) {
        self.bytes.clear();
        self.ends.clear();
    }

    /// Line `i` as a byte range.
    fn line(&self, i: usize) -> std::ops::Range<usize> {
        let start = if i == 0 { 0 } else { self.ends[i - 1] };
        start..self.ends[i]
    }
}

/// What a client task gets from [`Outlet::take`].
pub enum Take {
    /// Bytes to write, in order.
    Bytes(Vec<u8>),
    /// Nothing pending.
    Idle,
    /// The peer is gone.
    Closed,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // a panic elsewhere must not take the fan-out down with it
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Non-blocking send of `buf` on `fd`: bytes sent, or the error.
fn send(fd: RawFd, buf: &[u8]) -> std::io::Result<usize> {
    // SAFETY: `fd` is open for as long as the outlet is in the hub (the
    // client task removes it from the hub before closing the socket), and
    // the pointer and length describe `buf`.
    let n = unsafe {
        libc::send(
            fd,
            buf.as_ptr().cast(),
            buf.len(),
            libc::MSG_DONTWAIT | libc::MSG_NOSIGNAL,
        )
    };
    if n < 0 {
        Err(std::io::Error::last_os_error())
    } else {
        Ok(n as usize)
    }
}

impl Outlet {
    /// Takes everything pending, to be written before the next take; until
    /// a take finds nothing, new lines queue behind what was taken.
    pub fn take(&self) -> Take {
        let mut st = lock(&self.state);
        if st.closed {
            return Take::Closed;
        }
        if st.pending.is_empty() {
            st.flushing = false;
            return Take::Idle;
        }
        st.flushing = true;
        st.pending_lines = 0;
        Take::Bytes(std::mem::take(&mut st.pending))
    }
}

/// Every connected client, and the newest STATUS line.
#[derive(Debug)]
pub struct Hub {
    outlets: Mutex<Vec<Arc<Outlet>>>,
    status: Mutex<StatusLine>,
    /// Largest pending buffer per client: bytes, and lines.
    limit: std::sync::atomic::AtomicUsize,
    limit_lines: std::sync::atomic::AtomicUsize,
    stats: Arc<Stats>,
}

impl Hub {
    /// A slow client's pending buffer holds at most `limit_bytes` and at
    /// most `limit_lines` lines; beyond either, whole lines are skipped.
    pub fn new(
        stats: Arc<Stats>,
        limit_bytes: usize,
        limit_lines: usize,
        status: StatusLine,
    ) -> Hub {
        Hub {
            outlets: Mutex::new(Vec::new()),
            status: Mutex::new(status),
            limit: limit_bytes.into(),
            limit_lines: limit_lines.into(),
            stats,
        }
    }

    pub fn set_limits(&self, bytes: usize, lines: usize) {
        use std::sync::atomic::Ordering::Relaxed;
        self.limit.store(bytes, Relaxed);
        self.limit_lines.store(lines, Relaxed);
    }

    pub fn clients(&self) -> usize {
        lock(&self.outlets).len()
    }

    /// The newest STATUS line.
    pub fn status(&self) -> Vec<u8> {
        lock(&self.status).to_vec()
    }

    /// Adds a client whose first bytes are `greeting` followed by the
    /// newest STATUS; every line sent after this call follows them.
    pub fn join(&self, fd: RawFd, greeting: &[u8]) -> Arc<Outlet> {
        let mut outlets = lock(&self.outlets);
        let mut pending = greeting.to_vec();
        lock(&self.status).write(&mut pending);
        let o = Arc::new(Outlet {
            fd,
            state: Mutex::new(OutletState {
                pending,
                ..OutletState::default()
            }),
            wake: Notify::new(),
        });
        o.wake.notify_one();
        outlets.push(o.clone());
        o
    }

    /// Removes a client; after this its socket may be closed.
    pub fn leave(&self, o: &Arc<Outlet>) {
        lock(&self.outlets).retain(|x| !Arc::ptr_eq(x, o));
    }

    /// A STATUS: remembered for clients joining later, and sent.
    pub fn send_status(&self, status: &StatusLine) {
        let outlets = lock(&self.outlets);
        let mut b = Batch::default();
        status.write(b.buf());
        b.end_line();
        *lock(&self.status) = status.clone();
        self.send_locked(&outlets, &b);
    }

    /// Newer counters for the STATUS clients joining later get; nothing is
    /// sent now.
    pub fn keep_counters(&self, c: Counters) {
        lock(&self.status).set_counters(c);
    }

    /// One record line to every client. Never blocks on a client.
    pub fn send(&self, line: &[u8]) {
        let mut b = Batch::default();
        b.push_line(line);
        self.send_batch(&b);
    }

    /// Every line of `batch` to every client, in order, with one `send` per
    /// client that keeps up. Never blocks on a client.
    pub fn send_batch(&self, batch: &Batch) {
        if batch.is_empty() {
            return;
        }
        let outlets = lock(&self.outlets);
        self.send_locked(&outlets, batch);
    }

    fn send_locked(&self, outlets: &[Arc<Outlet>], batch: &Batch) {
        let limit = self.limit.load(std::sync::atomic::Ordering::Relaxed);
        let limit_lines = self.limit_lines.load(std::sync::atomic::Ordering::Relaxed);
        let bytes = batch.bytes();
        for o in outlets {
            let mut st = lock(&o.state);
            if st.closed {
                continue;
            }
            if st.flushing || !st.pending.is_empty() {
                let skipped = queue(&mut st, batch, 0, limit, limit_lines);
                Stats::add(&self.stats.records_skipped, skipped);
                continue;
            }
            match send(o.fd, bytes) {
                Ok(n) if n == bytes.len() => {}
                Ok(n) => {
                    // the rest of a cut line always follows (a line is never
                    // sent in part only); whole lines behind it as they fit
                    let cut = batch.ends.partition_point(|&e| e <= n);
                    let r = batch.line(cut);
                    st.pending.extend_from_slice(&bytes[n..r.end]);
                    st.pending_lines += 1;
                    let skipped = queue(&mut st, batch, cut + 1, limit, limit_lines);
                    Stats::add(&self.stats.records_skipped, skipped);
                    o.wake.notify_one();
                }
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::Interrupted
                    ) =>
                {
                    let skipped = queue(&mut st, batch, 0, limit, limit_lines);
                    Stats::add(&self.stats.records_skipped, skipped);
                    o.wake.notify_one();
                }
                Err(_) => {
                    st.closed = true;
                    o.wake.notify_one();
                }
            }
        }
    }
}

/// Appends the lines of `batch` from `from` on to a client's pending
/// buffer while they fit its bounds; returns how many were skipped.
fn queue(
    st: &mut OutletState,
    batch: &Batch,
    from: usize,
    limit: usize,
    limit_lines: usize,
) -> u64 {
    let mut skipped = 0;
    for i in from..batch.lines() {
        let r = batch.line(i);
        if st.pending.len() + r.len() <= limit && st.pending_lines < limit_lines {
            st.pending.extend_from_slice(&batch.bytes()[r]);
            st.pending_lines += 1;
        } else {
            skipped += 1;
        }
    }
    skipped
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;
    use std::os::unix::io::AsRawFd;

    #[test]
    fn lines_arrive_in_order_behind_the_greeting_and_a_full_socket_skips_whole_records() {
        let (ours, mut theirs) = std::os::unix::net::UnixStream::pair().unwrap();
        ours.set_nonblocking(true).unwrap();
        let stats = Arc::new(Stats::default());
        let hub = Hub::new(stats.clone(), 100, 1000, StatusLine::from_line(b"S0\n"));
        let o = hub.join(ours.as_raw_fd(), b"V\n");
        hub.send(b"a\n"); // behind the greeting, pending
        let Take::Bytes(first) = o.take() else {
            panic!("greeting pending")
        };
        assert_eq!(first, b"V\nS0\na\n");
        hub.send(b"b\n"); // still flushing: appended
        assert!(matches!(o.take(), Take::Bytes(b) if b == b"b\n"));
        assert!(matches!(o.take(), Take::Idle));
        hub.send(b"c\n"); // idle: straight into the socket
        let mut got = [0u8; 2];
        theirs.read_exact(&mut got).unwrap();
        assert_eq!(&got, b"c\n");
        // fill the socket, then the pending buffer
        let big = vec![b'x'; 4096];
        for _ in 0..1000 {
            hub.send(&big);
        }
        assert!(Stats::get(&stats.records_skipped) > 0);
        hub.leave(&o);
        assert_eq!(hub.clients(), 0);
    }

    #[test]
    fn a_batch_cut_by_a_full_socket_leaves_whole_lines_in_order_and_skips_whole_ones() {
        let (ours, mut theirs) = std::os::unix::net::UnixStream::pair().unwrap();
        ours.set_nonblocking(true).unwrap();
        let stats = Arc::new(Stats::default());
        let hub = Hub::new(stats.clone(), 100_000, 1000, StatusLine::default());
        let o = hub.join(ours.as_raw_fd(), b"");
        assert!(matches!(o.take(), Take::Idle), "nothing pending at first");
        let mut b = Batch::new();
        for i in 0..2000 {
            let mut line = format!("{i:04} ").into_bytes();
            line.resize(999, b'x');
            line.push(b'\n');
            b.push_line(&line);
        }
        hub.send_batch(&b);
        // what the socket took, then what was left pending
        theirs.set_nonblocking(true).unwrap();
        let mut got = Vec::new();
        let _ = theirs.read_to_end(&mut got);
        let in_socket = got.len();
        assert!(in_socket > 0 && in_socket < b.bytes().len(), "{in_socket}");
        let Take::Bytes(rest) = o.take() else {
            panic!("the rest of the batch is pending")
        };
        got.extend_from_slice(&rest);
        assert_eq!(got.len() % 1000, 0, "a line was cut for good");
        let lines: Vec<&[u8]> = got
            .split(|&c| c == b'\n')
            .filter(|l| !l.is_empty())
            .collect();
        for (i, l) in lines.iter().enumerate() {
            assert_eq!(&l[..5], format!("{i:04} ").as_bytes(), "line {i}");
            assert_eq!(l.len(), 999);
        }
        let skipped = Stats::get(&stats.records_skipped);
        assert!(skipped > 0, "the bound was never reached");
        assert_eq!(lines.len() as u64 + skipped, 2000);
    }
}
