//! NMEA 0183 over UDP (`[output] nmea_udp`): each burst the encoder makes
//! goes out as one datagram to the configured address, the way marine
//! networks carry NMEA (port 10110 by custom, often to the subnet's
//! broadcast address, so `SO_BROADCAST` is set).
//!
//! The sender reads its own receiver of the serial thread's bursts: if it
//! falls behind it skips (counted); a failed send (no route, network down)
//! is counted and the next burst is tried. Nothing here can delay the
//! sensor.

use super::Line;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use tokio::sync::{broadcast, watch};

/// Counters of the UDP output.
#[derive(Debug, Default)]
pub struct NmeaUdpStats {
    /// Datagrams sent, and sends that failed.
    pub sent: AtomicU64,
    pub failed: AtomicU64,
    /// Bursts skipped because this task fell behind the encoder.
    pub skipped: AtomicU64,
}

/// A running UDP sender.
pub struct NmeaUdp {
    /// Where the datagrams go.
    pub to: SocketAddr,
    pub stats: Arc<NmeaUdpStats>,
    task: tokio::task::JoinHandle<()>,
}

impl NmeaUdp {
    pub async fn join(self) {
        let _ = self.task.await;
    }
}

/// Starts sending every burst of `bursts` to `to`; fails if no local socket
/// can be had.
pub fn start(
    to: SocketAddr,
    mut bursts: broadcast::Receiver<Line>,
    mut stop: watch::Receiver<bool>,
) -> std::io::Result<NmeaUdp> {
    let local = if to.is_ipv4() { "0.0.0.0:0" } else { "[::]:0" };
    let std_sock = std::net::UdpSocket::bind(local)
        .map_err(|e| std::io::Error::new(e.kind(), format!("NMEA over UDP to {to}: {e}")))?;
    if to.is_ipv4() {
        std_sock.set_broadcast(true)?;
    }
    std_sock.set_nonblocking(true)?;
    let sock = tokio::net::UdpSocket::from_std(std_sock)?;
    let stats = Arc::new(NmeaUdpStats::default());
    let st = stats.clone();
    tracing::info!(%to, "NMEA 0183 over UDP");
    let task = tokio::spawn(async move {
        let mut told = false;
        loop {
            let burst = tokio::select! {
                _ = stop.changed() => break,
                r = bursts.recv() => match r {
                    Ok(b) => b,
                    Err(broadcast::error::RecvError::Lagged(n)) => {
                        st.skipped.fetch_add(n, Ordering::Relaxed);
                        continue;
                    }
                    Err(broadcast::error::RecvError::Closed) => break,
                },
            };
            match sock.send_to(&burst, to).await {
                Ok(_) => {
                    st.sent.fetch_add(1, Ordering::Relaxed);
                    told = false;
                }
                Err(e) => {
                    st.failed.fetch_add(1, Ordering::Relaxed);
                    if !told {
                        tracing::warn!(%to, error = %e, "NMEA over UDP: send failed");
                        told = true;
                    }
                }
            }
        }
    });
    Ok(NmeaUdp { to, stats, task })
}
