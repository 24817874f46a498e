//! The NMEA TCP server: the serial thread encodes each burst (from the same
//! ATT values as the JSON line) and broadcasts it; one task per client
//! writes them.
//!
//! ```text
//!  serial thread (encoder) ─► broadcast (bursts) ─► relay task ─► broadcast ─► client tasks
//! ```
//! The same pattern as the Unix socket: nothing here can delay the sensor.
//! The relay reads its own receiver of the serial thread's channel (if it
//! lags it skips, counted); each client has a bounded queue of bursts, skips when it
//! falls behind and is dropped when its socket stays full past the timeout.
//! Bytes from clients are read and ignored. Binding happens before
//! [`start`] returns, so a bad or busy address fails the daemon's start.

use crate::daemon::Line;
use std::io;
use std::net::SocketAddr;
use std::os::unix::io::AsRawFd;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{broadcast, watch};

/// Counters of the NMEA output.
#[derive(Debug, Default)]
pub struct NmeaStats {
    /// Clients connected now, and ever.
    pub clients: AtomicU64,
    pub clients_total: AtomicU64,
    /// Bursts encoded (one per due ATT record).
    pub bursts: AtomicU64,
    /// Bursts a slow client skipped, summed over clients; ATT lines the
    /// encoder itself skipped.
    pub bursts_skipped: AtomicU64,
    pub lines_skipped: AtomicU64,
    /// Clients dropped because their socket stayed full.
    pub clients_dropped: AtomicU64,
    /// Clients refused because `max_clients` were connected.
    pub clients_refused: AtomicU64,
}

/// The limits the Unix socket's clients have, applied to NMEA clients.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// Bursts queued for a client before it skips.
    pub queue: usize,
    /// A client whose socket stays full this long is dropped.
    pub write_timeout: Duration,
    /// Clients served at once; the next is closed at once.
    pub max_clients: usize,
    /// Kernel send buffer of each client socket, bytes.
    pub send_buffer_bytes: usize,
}

/// A running NMEA server.
pub struct NmeaServer {
    /// The address actually bound (port 0 in the configuration picks one).
    pub addr: SocketAddr,
    pub stats: Arc<NmeaStats>,
    task: tokio::task::JoinHandle<()>,
}

impl NmeaServer {
    /// Waits for the server's tasks to end (after the stop signal).
    pub async fn join(self) {
        let _ = self.task.await;
    }
}

/// Binds `addr` and serves until `stop` turns true.
pub fn start(
    addr: SocketAddr,
    rate_hz: f64,
    lines: broadcast::Receiver<Line>,
    stop: watch::Receiver<bool>,
    limits: Limits,
) -> io::Result<NmeaServer> {
    let std_listener = std::net::TcpListener::bind(addr)
        .map_err(|e| io::Error::new(e.kind(), format!("NMEA listen on {addr}: {e}")))?;
    std_listener.set_nonblocking(true)?;
    let listener = TcpListener::from_std(std_listener)?;
    let addr = listener.local_addr()?;
    let stats = Arc::new(NmeaStats::default());
    let (tx, _) = broadcast::channel::<Line>(limits.queue.max(16));
    let task = tokio::spawn(run(listener, lines, tx, stop, stats.clone(), limits));
    tracing::info!(%addr, rate_hz, "NMEA 0183 over TCP serving");
    Ok(NmeaServer { addr, stats, task })
}

async fn run(
    listener: TcpListener,
    mut lines: broadcast::Receiver<Line>,
    tx: broadcast::Sender<Line>,
    mut stop: watch::Receiver<bool>,
    stats: Arc<NmeaStats>,
    limits: Limits,
) {
    let mut clients = tokio::task::JoinSet::new();
    loop {
        tokio::select! {
            _ = stop.changed() => break,
            r = lines.recv() => match r {
                Ok(burst) => {
                    stats.bursts.fetch_add(1, Ordering::Relaxed);
                    let _ = tx.send(burst);
                }
                Err(broadcast::error::RecvError::Lagged(n)) => {
                    stats.lines_skipped.fetch_add(n, Ordering::Relaxed);
                }
                Err(broadcast::error::RecvError::Closed) => break,
            },
            r = listener.accept() => match r {
                Ok((stream, peer)) => {
                    if clients.len() >= limits.max_clients {
                        // closed at once: its descriptor is not kept
                        stats.clients_refused.fetch_add(1, Ordering::Relaxed);
                        tracing::debug!(%peer, max_clients = limits.max_clients, "NMEA client refused: too many clients");
                        drop(stream);
                        continue;
                    }
                    tracing::info!(%peer, "NMEA client connected");
                    let _ = stream.set_nodelay(true);
                    crate::sys::set_send_buffer(stream.as_raw_fd(), limits.send_buffer_bytes);
                    clients.spawn(client(stream, tx.subscribe(), stop.clone(), stats.clone(), limits.write_timeout));
                }
                Err(e) => {
                    // out of descriptors, most likely: let clients go first
                    tracing::warn!(error = %e, "NMEA accept failed");
                    tokio::time::sleep(Duration::from_millis(100)).await;
                }
            },
            Some(_) = clients.join_next(), if !clients.is_empty() => {}
        }
    }
    clients.shutdown().await;
}

async fn client(
    stream: TcpStream,
    mut rx: broadcast::Receiver<Line>,
    mut stop: watch::Receiver<bool>,
    stats: Arc<NmeaStats>,
    write_timeout: Duration,
) {
    stats.clients.fetch_add(1, Ordering::Relaxed);
    stats.clients_total.fetch_add(1, Ordering::Relaxed);
    let (mut rd, mut wr) = stream.into_split();
    let mut scratch = [0u8; 512];
    loop {
        tokio::select! {
            _ = stop.changed() => break,
            r = rx.recv() => match r {
                Ok(burst) => match tokio::time::timeout(write_timeout, wr.write_all(&burst)).await {
                    Ok(Ok(())) => {}
                    Ok(Err(_)) => break,
                    Err(_) => {
                        stats.clients_dropped.fetch_add(1, Ordering::Relaxed);
                        tracing::info!("NMEA client dropped: socket full");
                        break;
                    }
                },
                Err(broadcast::error::RecvError::Lagged(n)) => {
                    stats.bursts_skipped.fetch_add(n, Ordering::Relaxed);
                }
                Err(broadcast::error::RecvError::Closed) => break,
            },
            n = rd.read(&mut scratch) => if !matches!(n, Ok(k) if k > 0) { break },
        }
    }
    stats.clients.fetch_sub(1, Ordering::Relaxed);
    tracing::info!("NMEA client disconnected");
}
