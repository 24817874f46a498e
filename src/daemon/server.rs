//! The Unix socket: bind, accept, and one task per client.
//!
//! Each client first gets `VERSION`, then every line from the broadcast
//! channel. Input from clients is read and ignored (gpsd clients send
//! `?WATCH=...`; the stream flows without it). A client that lags skips
//! records; one whose socket stays full for the configured timeout is dropped.

use super::stats::Stats;
use super::Line;
use crate::report::Version;
use std::io;
use std::os::unix::fs::PermissionsExt;
use std::path::Path;
use std::sync::Arc;
use std::time::Duration;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::{UnixListener, UnixStream};
use tokio::sync::{broadcast, watch};

/// Binds the socket: a stale file left by a crash is replaced, a socket some
/// other process still serves is refused. Mode 0660.
pub fn bind(path: &Path) -> io::Result<UnixListener> {
    if path.exists() {
        if std::os::unix::net::UnixStream::connect(path).is_ok() {
            return Err(io::Error::new(
                io::ErrorKind::AddrInUse,
                format!("{} is served by another process", path.display()),
            ));
        }
        std::fs::remove_file(path)?;
    }
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir)?;
        }
    }
    let l = std::os::unix::net::UnixListener::bind(path)
        .map_err(|e| io::Error::new(e.kind(), format!("bind {}: {e}", path.display())))?;
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o660))?;
    l.set_nonblocking(true)?;
    UnixListener::from_std(l)
}

pub async fn accept_loop(
    listener: UnixListener,
    tx: broadcast::Sender<Line>,
    mut stop: watch::Receiver<bool>,
    stats: Arc<Stats>,
    write_timeout: Duration,
) {
    let mut clients = tokio::task::JoinSet::new();
    loop {
        tokio::select! {
            _ = stop.changed() => break,
            r = listener.accept() => match r {
                Ok((stream, _)) => {
                    // subscribe before VERSION is written: nothing after the
                    // connect is missed
                    let rx = tx.subscribe();
                    clients.spawn(client(stream, rx, stop.clone(), stats.clone(), write_timeout));
                }
                Err(e) => {
                    tracing::warn!(error = %e, "accept failed");
                    tokio::time::sleep(Duration::from_millis(100)).await;
                }
            },
            Some(_) = clients.join_next(), if !clients.is_empty() => {}
        }
    }
    clients.shutdown().await;
}

async fn client(
    stream: UnixStream,
    mut rx: broadcast::Receiver<Line>,
    mut stop: watch::Receiver<bool>,
    stats: Arc<Stats>,
    write_timeout: Duration,
) {
    Stats::add(&stats.clients, 1);
    Stats::add(&stats.clients_total, 1);
    let (mut rd, mut wr) = stream.into_split();
    let mut scratch = [0u8; 512];
    let mut ok = matches!(
        tokio::time::timeout(write_timeout, wr.write_all(Version::json_line().as_bytes())).await,
        Ok(Ok(()))
    );
    while ok {
        tokio::select! {
            _ = stop.changed() => break,
            r = rx.recv() => match r {
                Ok(line) => match tokio::time::timeout(write_timeout, wr.write_all(&line)).await {
                    Ok(Ok(())) => {}
                    Ok(Err(_)) => ok = false,
                    Err(_) => {
                        Stats::add(&stats.clients_dropped, 1);
                        tracing::debug!("client dropped: socket full");
                        ok = false;
                    }
                },
                Err(broadcast::error::RecvError::Lagged(n)) => Stats::add(&stats.records_skipped, n),
                Err(broadcast::error::RecvError::Closed) => break,
            },
            n = rd.read(&mut scratch) => if !matches!(n, Ok(k) if k > 0) { break },
        }
    }
    stats
        .clients
        .fetch_sub(1, std::sync::atomic::Ordering::Relaxed);
}
