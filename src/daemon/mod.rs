//! The daemon: the serial reader thread feeding the pure core, and the Unix
//! socket fan-out to clients.
//!
//! ```text
//!  serial thread: open ─► read ─► Timestamp::now() ─► Pipeline ─► JSON lines ─┐
//!                                                                            ▼
//!  tokio: accept ─► one task per client ◄── broadcast (bounded, lagging clients skip)
//! ```
//! The sensor path never waits for a client: `broadcast::send` does not block,
//! a client that falls behind skips records (counted), and one whose socket
//! stays full past a timeout is dropped.

pub mod serial;
pub mod server;
pub mod stats;

use crate::config::Config;
use crate::pipeline::Pipeline;
use stats::Stats;
use std::io;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use tokio::sync::{broadcast, watch};

/// One encoded NDJSON line, shared by every client.
pub type Line = Arc<[u8]>;

/// A running daemon. Dropping it without [`DaemonHandle::shutdown`] leaves
/// the tasks to die with the runtime.
pub struct DaemonHandle {
    stop_serial: Arc<AtomicBool>,
    serial: Option<std::thread::JoinHandle<()>>,
    stop_server: watch::Sender<bool>,
    server: tokio::task::JoinHandle<()>,
    pub stats: Arc<Stats>,
    socket: std::path::PathBuf,
    /// The NMEA 0183 TCP server, when configured.
    pub nmea: Option<crate::nmea::server::NmeaServer>,
}

impl DaemonHandle {
    /// Binds the socket (so clients can connect when this returns), then
    /// starts the serial reader and the accept loop. Must be called inside
    /// a tokio runtime.
    pub fn start(cfg: Config) -> io::Result<DaemonHandle> {
        let listener = server::bind(&cfg.socket)?;
        let stats = Arc::new(Stats::default());
        let (tx, _) = broadcast::channel::<Line>(cfg.client_queue);
        let (stop_server, stop_rx) = watch::channel(false);
        let server = tokio::spawn(server::accept_loop(
            listener,
            tx.clone(),
            stop_rx,
            stats.clone(),
            cfg.client_timeout,
        ));
        let nmea = match &cfg.nmea {
            Some(n) => Some(crate::nmea::server::start(
                n,
                tx.subscribe(),
                stop_server.subscribe(),
                cfg.client_queue,
                cfg.client_timeout,
            )?),
            None => None,
        };
        let stop_serial = Arc::new(AtomicBool::new(false));
        let serial = {
            let stop = stop_serial.clone();
            let stats = stats.clone();
            let mut pipeline = Pipeline::new(cfg.core.clone());
            restore_calibration(&cfg, &mut pipeline);
            let cfg = cfg.clone();
            std::thread::Builder::new()
                .name("serial".into())
                .spawn(move || serial::run(&cfg, pipeline, &tx, &stop, &stats))?
        };
        tracing::info!(socket = %cfg.socket.display(), device = %cfg.device_path.display(), "headingd serving");
        Ok(DaemonHandle {
            stop_serial,
            serial: Some(serial),
            stop_server,
            server,
            stats,
            socket: cfg.socket,
            nmea,
        })
    }

    /// Stops reading, closes every client, removes the socket file.
    pub async fn shutdown(mut self) {
        self.stop_serial.store(true, Ordering::Relaxed);
        if let Some(h) = self.serial.take() {
            let _ = tokio::task::spawn_blocking(move || h.join()).await;
        }
        let _ = self.stop_server.send(true);
        let _ = (&mut self.server).await;
        if let Some(n) = self.nmea.take() {
            n.join().await;
        }
        let _ = std::fs::remove_file(&self.socket);
        tracing::info!("headingd stopped");
    }
}

/// Continues from the configured state file, if any; any problem with it is
/// said once and means a fresh start.
fn restore_calibration(cfg: &Config, pipeline: &mut Pipeline) {
    use crate::statefile::{load, set_aside, Loaded};
    let Some(path) = &cfg.state_file else { return };
    match load(path) {
        Loaded::Missing => {
            tracing::info!(path = %path.display(), "no saved calibration; starting fresh")
        }
        Loaded::Ok(st) => match pipeline.restore_calibration(&st) {
            Ok(()) => {
                tracing::info!(path = %path.display(), saved = %st.saved, learned = st.counters.learned, "calibration restored")
            }
            Err(why) => {
                let moved = set_aside(path, crate::time::Timestamp::now().0 as u64 / 1_000_000);
                tracing::warn!(path = %path.display(), moved_to = ?moved, reason = %why, "saved calibration not usable; starting fresh");
            }
        },
        Loaded::Bad { reason, moved_to } => {
            tracing::warn!(path = %path.display(), moved_to = ?moved_to, reason = %reason, "saved calibration not usable; starting fresh")
        }
    }
}

/// `headingd run`: serve until SIGINT or SIGTERM.
pub async fn run_until_signal(cfg: Config) -> io::Result<()> {
    let handle = DaemonHandle::start(cfg)?;
    let mut term = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())?;
    tokio::select! {
        _ = tokio::signal::ctrl_c() => {}
        _ = term.recv() => {}
    }
    tracing::info!("signal received, shutting down");
    handle.shutdown().await;
    Ok(())
}
