//! The daemon: the serial reader thread feeding the pure core, and the Unix
//! socket fan-out to clients.
//!
//! ```text
//!  serial thread: open ─► read ─► crate::clock::now() ─► Pipeline ─► JSON lines (one batch per read
//!    (device state ─► STATUS lines, systemd STATUS=/WATCHDOG=1)      │  or per output.batch_ms)
//!                                                                    ▼ hub: one non-blocking send
//!                                                                      of the batch to each socket
//!  tokio: accept ─► one task per client: reads its input, flushes what a full socket left
//! ```
//! The sensor path never waits for a client: the hub's sends do not block,
//! a client that falls behind skips whole records (counted) once its
//! bounded pending buffer is full, and one whose socket stays full past a
//! timeout is dropped. The usual case (clients keep up) costs one system
//! call per client per serial read (or per `output.batch_ms` window) and no
//! thread wake-up.
//!
//! Shutdown is ordered: stop reading (the serial thread finishes its last
//! read and hands back the core, where the calibration is saved) → close the
//! clients → remove the socket file.

pub mod calib_log;
pub mod device;
pub mod diagnose;
pub mod gpsd_proto;
pub mod gpsd_tcp;
pub mod hub;
pub mod mqtt;
pub mod nmea_server;
pub mod nmea_udp;
pub mod notify;
pub mod serial;
pub mod server;
pub mod signalk;
pub mod stats;
pub mod status_line;
pub mod tap;
pub mod tty_read;

use crate::config::{Config, ConfigError};
use headingd_core::pipeline::Pipeline;
use headingd_core::report::{DeviceState, Status};
use serial::{Control, Outputs};
use server::ClientSettings;
use stats::Stats;
use std::io;
use std::sync::{mpsc, Arc};
use tokio::sync::{broadcast, watch};

/// One encoded NDJSON line, shared by every client.
pub type Line = Arc<[u8]>;

/// A running daemon. Dropping it without [`DaemonHandle::shutdown`] leaves
/// the tasks to die with the runtime.
pub struct DaemonHandle {
    control: mpsc::Sender<Control>,
    serial: Option<std::thread::JoinHandle<Pipeline>>,
    stop_server: watch::Sender<bool>,
    server: tokio::task::JoinHandle<()>,
    settings: watch::Sender<ClientSettings>,
    hub: Arc<hub::Hub>,
    pub stats: Arc<Stats>,
    cfg: Config,
    socket_id: server::SocketId,
    /// The NMEA 0183 TCP server, when configured.
    pub nmea: Option<crate::daemon::nmea_server::NmeaServer>,
    /// NMEA 0183 over UDP, when configured.
    pub nmea_udp: Option<nmea_udp::NmeaUdp>,
    /// gpsd's JSON protocol over TCP, when configured.
    pub gpsd: Option<gpsd_tcp::GpsdServer>,
    /// MQTT publishing, when configured.
    pub mqtt: Option<mqtt::Mqtt>,
    /// Signal K deltas over UDP, when configured.
    pub signalk: Option<signalk::Signalk>,
    /// The hub's lines for the network outputs, when any is configured.
    tap: Option<tap::Tap>,
}

impl DaemonHandle {
    /// Binds the socket (so clients can connect when this returns), then
    /// starts the serial reader and the accept loop. Must be called inside
    /// a tokio runtime.
    pub fn start(cfg: Config) -> io::Result<DaemonHandle> {
        DaemonHandle::start_noting(cfg, |_| {})
    }

    /// [`DaemonHandle::start`], telling `bound` which socket file it made as
    /// soon as it is made: a caller that gives up on a start-up that hangs
    /// (a file system that does not answer) removes that file, and only it.
    pub fn start_noting(
        cfg: Config,
        bound: impl FnOnce(server::SocketId),
    ) -> io::Result<DaemonHandle> {
        let (listener, socket_id) = server::bind(&cfg.socket, cfg.service.socket_gid)?;
        bound(socket_id);
        let stats = Arc::new(Stats::default());
        let first = {
            let mut s = Status::new(
                cfg.core.device.clone(),
                crate::clock::now(),
                DeviceState::Opening,
            );
            s.heading_note = cfg.core.heading_note();
            status_line::StatusLine::new(&s)
        };
        let hub = Arc::new(hub::Hub::new(
            stats.clone(),
            cfg.service.client_buffer_bytes,
            cfg.client_queue,
            first,
        ));
        let (stop_server, stop_rx) = watch::channel(false);
        let (settings, settings_rx) = watch::channel(ClientSettings::of(&cfg));
        let server = tokio::spawn(server::accept_loop(
            listener,
            hub.clone(),
            stop_rx,
            stats.clone(),
            settings_rx,
        ));
        // the NMEA server reads the bursts from a broadcast channel,
        // made only when it is configured
        let (nmea_tx, nmea, nmea_udp) = match &cfg.nmea {
            Some(n) => {
                let (tx, _) = broadcast::channel::<Line>(cfg.client_queue);
                let started = (|| {
                    let server = n
                        .tcp
                        .map(|addr| {
                            crate::daemon::nmea_server::start(
                                addr,
                                n.encoder.rate_hz,
                                tx.subscribe(),
                                stop_server.subscribe(),
                                crate::daemon::nmea_server::Limits {
                                    queue: cfg.client_queue,
                                    write_timeout: cfg.client_timeout,
                                    max_clients: cfg.service.max_clients,
                                    send_buffer_bytes: cfg.service.client_buffer_bytes,
                                },
                            )
                        })
                        .transpose()?;
                    let udp = n
                        .udp
                        .map(|to| nmea_udp::start(to, tx.subscribe(), stop_server.subscribe()))
                        .transpose()?;
                    Ok::<_, io::Error>((server, udp))
                })();
                match started {
                    Ok((server, udp)) => (Some(tx), server, udp),
                    Err(e) => {
                        // the socket file is ours: do not leave it behind
                        socket_id.remove_if_ours(&cfg.socket);
                        return Err(e);
                    }
                }
            }
            None => (None, None, None),
        };
        let tap = if cfg.outputs.any() {
            Some(tap::Tap::start(
                hub.clone(),
                cfg.client_queue,
                cfg.service.client_buffer_bytes,
                stop_server.subscribe(),
            )?)
        } else {
            None
        };
        let gpsd = match (&cfg.outputs.gpsd_tcp, &tap) {
            (Some(addr), Some(tap)) => Some(gpsd_tcp::start(
                *addr,
                tap.subscribe(),
                stop_server.subscribe(),
                settings.subscribe(),
                cfg.client_queue,
                gpsd_proto::DeviceInfo {
                    path: cfg.core.device.to_string(),
                    bps: cfg.baud,
                    cycle_s: 1.0 / cfg.rate_hz,
                },
            )?),
            _ => None,
        };
        let mqtt = match (&cfg.outputs.mqtt, &tap) {
            (Some(m), Some(tap)) => Some(mqtt::start(m, tap.subscribe(), stop_server.subscribe())),
            _ => None,
        };
        let signalk = match (&cfg.outputs.signalk, &tap) {
            (Some(k), Some(tap)) => {
                Some(signalk::start(k, tap.subscribe(), stop_server.subscribe())?)
            }
            _ => None,
        };
        let (control, control_rx) = mpsc::channel();
        let serial = {
            let out = Outputs {
                hub: hub.clone(),
                nmea: nmea_tx,
                stats: stats.clone(),
            };
            let mut pipeline = Pipeline::new(cfg.core.clone());
            let mut cfg = cfg.clone();
            if !restore_calibration(&cfg, &mut pipeline) {
                cfg.state_file = None;
            }
            let notifier = notify::Notifier::from_env();
            std::thread::Builder::new()
                .name("serial".into())
                .spawn(move || serial::run(cfg, pipeline, &out, &control_rx, notifier))?
        };
        tracing::info!(socket = %cfg.socket.display(), device = %cfg.device_path.display(), "headingd serving");
        Ok(DaemonHandle {
            control,
            serial: Some(serial),
            stop_server,
            server,
            settings,
            hub,
            stats,
            cfg,
            socket_id,
            nmea,
            nmea_udp,
            gpsd,
            mqtt,
            signalk,
            tap,
        })
    }

    /// The newest STATUS line (what a client connecting now is sent).
    pub fn status(&self) -> Line {
        Line::from(self.hub.status().as_slice())
    }

    /// Applies a new configuration without dropping clients: the device is
    /// closed and opened again with the new settings; client limits apply to
    /// new clients. The socket stays where it is (a new `output.socket` or
    /// `output.socket_group` needs a restart).
    pub fn reload(&mut self, mut cfg: Config) {
        if cfg.socket != self.cfg.socket || cfg.service.socket_gid != self.cfg.service.socket_gid {
            tracing::warn!(socket = %self.cfg.socket.display(), "output.socket and output.socket_group take effect at the next start");
            cfg.socket = self.cfg.socket.clone();
            cfg.service.socket_gid = self.cfg.service.socket_gid;
        }
        self.settings.send_replace(ClientSettings::of(&cfg));
        self.hub
            .set_limits(cfg.service.client_buffer_bytes, cfg.client_queue);
        let _ = self.control.send(Control::Reload(Box::new(cfg.clone())));
        self.cfg = cfg;
    }

    /// Stops reading, closes every client, removes the socket file. Returns
    /// the core as the serial thread left it (with its calibration).
    pub async fn shutdown(mut self) -> Option<Pipeline> {
        let _ = self.control.send(Control::Stop);
        let pipeline = match self.serial.take() {
            Some(h) => tokio::task::spawn_blocking(move || h.join().ok())
                .await
                .ok()
                .flatten(),
            None => None,
        };
        let _ = self.stop_server.send(true);
        let _ = (&mut self.server).await;
        if let Some(n) = self.nmea.take() {
            n.join().await;
        }
        if let Some(n) = self.nmea_udp.take() {
            n.join().await;
        }
        if let Some(g) = self.gpsd.take() {
            g.join().await;
        }
        if let Some(m) = self.mqtt.take() {
            m.join().await;
        }
        if let Some(k) = self.signalk.take() {
            k.join().await;
        }
        if let Some(t) = self.tap.take() {
            t.join().await;
        }
        self.socket_id.remove_if_ours(&self.cfg.socket);
        tracing::info!("headingd stopped");
        pipeline
    }
}

/// Continues from the configured state file, if any; any problem with it is
/// said once and means a fresh start. Returns whether the file may be
/// written: not when it is there, could not be used, and could not be moved
/// aside (what could not be read is never written over).
pub(crate) fn restore_calibration(cfg: &Config, pipeline: &mut Pipeline) -> bool {
    use crate::statefile::{load, set_aside, Loaded};
    let Some(path) = &cfg.state_file else {
        return true;
    };
    tracing::info!(path = %path.display(), "reading the saved calibration");
    let unusable = |reason: &str, moved_to: Option<std::path::PathBuf>| {
        if moved_to.is_none() && std::fs::symlink_metadata(path).is_ok() {
            tracing::error!(path = %path.display(), reason = %reason, "saved calibration not usable and cannot be moved aside; starting fresh and NOT saving, so the file is kept as it is");
            false
        } else {
            tracing::warn!(path = %path.display(), moved_to = ?moved_to, reason = %reason, "saved calibration not usable; starting fresh");
            true
        }
    };
    match load(path) {
        Loaded::Missing => {
            tracing::info!(path = %path.display(), "no saved calibration; starting fresh");
            true
        }
        Loaded::Ok(st) => match pipeline.restore_calibration(&st) {
            Ok(()) => {
                tracing::info!(path = %path.display(), saved = %st.saved, learned = st.counters.learned, "calibration restored");
                true
            }
            Err(why) => {
                let moved = set_aside(path, crate::clock::now().0 as u64 / 1_000_000);
                unusable(&why, moved)
            }
        },
        Loaded::Bad { reason, moved_to } => unusable(&reason, moved_to),
    }
}

/// `headingd run`: serve until SIGINT or SIGTERM; on SIGHUP call `reload`
/// for a fresh configuration and apply it (a bad one is logged and the
/// running one kept).
pub async fn run_until_signal(
    cfg: Config,
    reload: impl Fn() -> Result<Config, ConfigError>,
) -> io::Result<()> {
    use tokio::signal::unix::{signal, SignalKind};
    // Handlers first, so a signal that arrives while starting is not lost.
    let mut term = signal(SignalKind::terminate())?;
    let mut int = signal(SignalKind::interrupt())?;
    let mut hup = signal(SignalKind::hangup())?;
    let mut handle = match start_interruptibly(cfg, &mut term, &mut int).await? {
        Some(h) => h,
        None => return Ok(()),
    };
    let notifier = notify::Notifier::from_env();
    notifier.ready("serving; device opening");
    loop {
        tokio::select! {
            _ = int.recv() => break,
            _ = term.recv() => break,
            _ = hup.recv() => match reload() {
                Ok(c) => {
                    tracing::info!("SIGHUP: configuration read");
                    handle.reload(c);
                }
                Err(e) => tracing::error!(error = %e, "SIGHUP: configuration refused; keeping the running one"),
            },
        }
    }
    tracing::info!("signal received, shutting down");
    notifier.stopping();
    handle.shutdown().await;
    Ok(())
}

/// Longest start-up: binding the sockets and reading the saved calibration
/// take milliseconds, unless a file system does not answer.
pub const START_LIMIT: std::time::Duration = std::time::Duration::from_secs(30);

/// Starts the daemon on a thread of its own, so that a start-up step that
/// hangs (a state file or socket directory on a file system that does not
/// answer) neither ignores SIGTERM and SIGINT nor lasts beyond
/// [`START_LIMIT`]. Returns `None` when a signal ended the start-up; either
/// way the socket file it made is removed.
async fn start_interruptibly(
    cfg: Config,
    term: &mut tokio::signal::unix::Signal,
    int: &mut tokio::signal::unix::Signal,
) -> io::Result<Option<DaemonHandle>> {
    let socket = cfg.socket.clone();
    let made = Arc::new(std::sync::Mutex::new(None::<server::SocketId>));
    let (tx, rx) = tokio::sync::oneshot::channel();
    let rt = tokio::runtime::Handle::current();
    let noted = made.clone();
    std::thread::Builder::new()
        .name("start".into())
        .spawn(move || {
            let _rt = rt.enter();
            let started = DaemonHandle::start_noting(cfg, |id| {
                *noted.lock().unwrap_or_else(|e| e.into_inner()) = Some(id);
            });
            let _ = tx.send(started);
        })?;
    let abandon = |why: &str| {
        if let Some(id) = *made.lock().unwrap_or_else(|e| e.into_inner()) {
            id.remove_if_ours(&socket);
        }
        tracing::warn!(socket = %socket.display(), "{why}");
    };
    tokio::select! {
        started = rx => match started {
            Ok(r) => r.map(Some),
            Err(_) => Err(io::Error::other("start-up ended without a result")),
        },
        _ = term.recv() => {
            abandon("SIGTERM during start-up; stopping before serving");
            Ok(None)
        }
        _ = int.recv() => {
            abandon("SIGINT during start-up; stopping before serving");
            Ok(None)
        }
        _ = tokio::time::sleep(START_LIMIT) => {
            abandon("start-up did not finish");
            Err(io::Error::new(
                io::ErrorKind::TimedOut,
                format!(
                    "start-up did not finish within {} s (a state file or socket directory on a file system that does not answer?)",
                    START_LIMIT.as_secs()
                ),
            ))
        }
    }
}
