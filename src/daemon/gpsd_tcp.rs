//! gpsd's JSON protocol over TCP, for the clients that already speak it
//! (`gpspipe -w`, cgps, python-gps, gpsd-py3): `VERSION` on connect; after
//! `?WATCH={"enable":true,"json":true}` the replies `DEVICES` and `WATCH`,
//! the newest `STATUS` and `CAL`, then every record (`ATT`, `CAL`,
//! `STATUS`: gpsd clients skip classes they do not know). `?POLL;`,
//! `?DEVICES;`, `?VERSION;` and `?DEVICE;` are answered. Lines end in
//! `\r\n`, as gpsd's do.
//!
//! ```text
//!  tap (the hub's lines) ─► relay task (newest STATUS/CAL/ATT, CRLF) ─► broadcast ─► client tasks
//! ```
//! The limits are the Unix socket's: at most `max_clients` (the next gets
//! an `ERROR` line), each client's kernel buffer `client_buffer_bytes`,
//! `client_queue` records behind before it skips (counted), dropped when its
//! socket stays full for `client_timeout_s`, closed when what it sends is
//! not protocol text or a line grows past the limit. Nothing here can delay
//! the sensor: the relay reads its own receiver of the tap.

use super::gpsd_proto::{self as proto, Command, DeviceInfo, Policy};
use super::server::{ClientSettings, InputCheck};
use super::Line;
use std::io;
use std::net::SocketAddr;
use std::os::unix::io::AsRawFd;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::tcp::OwnedWriteHalf;
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{broadcast, watch};

/// Counters of the gpsd TCP output.
#[derive(Debug, Default)]
pub struct GpsdStats {
    /// Clients connected now, and ever.
    pub clients: AtomicU64,
    pub clients_total: AtomicU64,
    /// Clients refused because `max_clients` were connected.
    pub clients_refused: AtomicU64,
    /// Records a slow client skipped, summed over clients.
    pub records_skipped: AtomicU64,
    /// Clients dropped because their socket stayed full.
    pub clients_dropped: AtomicU64,
    /// Clients closed because what they sent was not protocol text.
    pub clients_bad_input: AtomicU64,
    /// Requests answered.
    pub requests: AtomicU64,
}

/// A running gpsd TCP server.
pub struct GpsdServer {
    /// The address actually bound (port 0 in the configuration picks one).
    pub addr: SocketAddr,
    pub stats: Arc<GpsdStats>,
    task: tokio::task::JoinHandle<()>,
}

impl GpsdServer {
    /// Waits for the server's tasks to end (after the stop signal).
    pub async fn join(self) {
        let _ = self.task.await;
    }
}

/// The newest lines, for clients starting to watch or polling.
#[derive(Debug, Default)]
struct Latest {
    /// CRLF-terminated, as sent.
    status: Option<Line>,
    cal: Option<Line>,
    /// The newest ATT, parsed (for POLL).
    att: Option<Line>,
    /// When the device was opened, while it is open (for DEVICES).
    activated: Option<String>,
}

struct Shared {
    /// Held while a line is recorded and sent, and while a client
    /// subscribes and copies it: a client starting to watch gets each line
    /// exactly once.
    latest: Mutex<Latest>,
    tx: broadcast::Sender<Line>,
    device: DeviceInfo,
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// Binds `addr` and serves until `stop` turns true.
pub fn start(
    addr: SocketAddr,
    lines: broadcast::Receiver<Line>,
    stop: watch::Receiver<bool>,
    settings: watch::Receiver<ClientSettings>,
    queue: usize,
    device: DeviceInfo,
) -> io::Result<GpsdServer> {
    let std_listener = std::net::TcpListener::bind(addr)
        .map_err(|e| io::Error::new(e.kind(), format!("gpsd_tcp listen on {addr}: {e}")))?;
    std_listener.set_nonblocking(true)?;
    let listener = TcpListener::from_std(std_listener)?;
    let addr = listener.local_addr()?;
    let stats = Arc::new(GpsdStats::default());
    let (tx, _) = broadcast::channel::<Line>(queue.max(16));
    let shared = Arc::new(Shared {
        latest: Mutex::new(Latest::default()),
        tx,
        device,
    });
    let task = tokio::spawn(run(listener, lines, shared, stop, stats.clone(), settings));
    tracing::info!(%addr, "gpsd JSON protocol over TCP serving");
    Ok(GpsdServer { addr, stats, task })
}

async fn run(
    listener: TcpListener,
    mut lines: broadcast::Receiver<Line>,
    shared: Arc<Shared>,
    mut stop: watch::Receiver<bool>,
    stats: Arc<GpsdStats>,
    settings: watch::Receiver<ClientSettings>,
) {
    let mut clients = tokio::task::JoinSet::new();
    loop {
        tokio::select! {
            _ = stop.changed() => break,
            r = lines.recv() => match r {
                Ok(l) => relay(&shared, &l),
                Err(broadcast::error::RecvError::Lagged(n)) => {
                    stats.records_skipped.fetch_add(n, Ordering::Relaxed);
                }
                Err(broadcast::error::RecvError::Closed) => break,
            },
            r = listener.accept() => match r {
                Ok((stream, peer)) => {
                    let s = settings.borrow().clone();
                    if stats.clients.load(Ordering::Relaxed) >= s.max_clients as u64 {
                        stats.clients_refused.fetch_add(1, Ordering::Relaxed);
                        tracing::info!(%peer, max_clients = s.max_clients, "gpsd client refused: too many clients");
                        clients.spawn(refuse(stream, s.max_clients));
                        continue;
                    }
                    stats.clients.fetch_add(1, Ordering::Relaxed);
                    stats.clients_total.fetch_add(1, Ordering::Relaxed);
                    tracing::info!(%peer, "gpsd client connected");
                    clients.spawn(client(stream, peer, shared.clone(), stop.clone(), stats.clone(), s));
                }
                Err(e) => {
                    tracing::warn!(error = %e, "gpsd_tcp accept failed");
                    tokio::time::sleep(Duration::from_millis(100)).await;
                }
            },
            Some(_) = clients.join_next(), if !clients.is_empty() => {}
        }
    }
    clients.shutdown().await;
}

/// Records one line from the tap and sends it on, CRLF-terminated.
fn relay(shared: &Shared, l: &[u8]) {
    let class = class_of(l);
    if class == Some("VERSION") {
        return;
    }
    let out = Line::from(proto::crlf(l));
    let mut latest = lock(&shared.latest);
    match class {
        Some("ATT") => latest.att = Some(Line::from(l)),
        Some("CAL") => latest.cal = Some(out.clone()),
        Some("STATUS") => {
            latest.status = Some(out.clone());
            let v: serde_json::Value = serde_json::from_slice(l).unwrap_or_default();
            let open = matches!(v["state"].as_str(), Some("syncing" | "streaming" | "stale"));
            if !open {
                latest.activated = None;
            } else if latest.activated.is_none() {
                latest.activated = v["time"].as_str().map(str::to_string);
            }
        }
        _ => {}
    }
    let _ = shared.tx.send(out);
}

/// The `class` of a record line (records start with it).
fn class_of(l: &[u8]) -> Option<&str> {
    let rest = l.strip_prefix(b"{\"class\":\"")?;
    let end = rest.iter().position(|&b| b == b'"')?;
    std::str::from_utf8(&rest[..end]).ok()
}

async fn refuse(mut stream: TcpStream, max: usize) {
    let msg = proto::error(&format!(
        "too many clients (max_clients = {max}); try later"
    ));
    let _ = tokio::time::timeout(Duration::from_secs(1), async {
        let _ = stream.write_all(&proto::version()).await;
        let _ = stream.write_all(&msg).await;
        let _ = stream.shutdown().await;
    })
    .await;
}

#[derive(Debug, PartialEq)]
enum Fail {
    Gone,
    Stalled,
}

async fn send(wr: &mut OwnedWriteHalf, buf: &[u8], timeout: Duration) -> Result<(), Fail> {
    match tokio::time::timeout(timeout, wr.write_all(buf)).await {
        Ok(Ok(())) => Ok(()),
        Ok(Err(_)) => Err(Fail::Gone),
        Err(_) => Err(Fail::Stalled),
    }
}

/// The next record for a watching client; never ready for one that is not.
async fn next(
    rx: &mut Option<broadcast::Receiver<Line>>,
) -> Result<Line, broadcast::error::RecvError> {
    match rx {
        Some(rx) => rx.recv().await,
        None => std::future::pending().await,
    }
}

async fn client(
    stream: TcpStream,
    peer: SocketAddr,
    shared: Arc<Shared>,
    mut stop: watch::Receiver<bool>,
    stats: Arc<GpsdStats>,
    s: ClientSettings,
) {
    let _ = stream.set_nodelay(true);
    crate::sys::set_send_buffer(stream.as_raw_fd(), s.buffer_bytes);
    let (mut rd, mut wr) = stream.into_split();
    let mut result = send(&mut wr, &proto::version(), s.write_timeout).await;
    let mut policy = Policy::default();
    let mut rx: Option<broadcast::Receiver<Line>> = None;
    let mut commands = proto::Commands::default();
    let mut check = InputCheck::default();
    let mut scratch = [0u8; 512];
    while result.is_ok() {
        tokio::select! {
            _ = stop.changed() => break,
            r = next(&mut rx) => match r {
                Ok(l) => result = send(&mut wr, &l, s.write_timeout).await,
                Err(broadcast::error::RecvError::Lagged(n)) => {
                    stats.records_skipped.fetch_add(n, Ordering::Relaxed);
                }
                Err(broadcast::error::RecvError::Closed) => break,
            },
            n = rd.read(&mut scratch) => {
                let k = match n {
                    Ok(k) if k > 0 => k,
                    _ => break,
                };
                if !check.accept(&scratch[..k]) {
                    stats.clients_bad_input.fetch_add(1, Ordering::Relaxed);
                    tracing::info!(%peer, "gpsd client closed: input is not protocol text");
                    let _ = send(&mut wr, &proto::error("input is not protocol text; closing"), Duration::from_millis(100)).await;
                    break;
                }
                for cmd in commands.push(&scratch[..k]) {
                    stats.requests.fetch_add(1, Ordering::Relaxed);
                    let reply = answer(&shared, cmd, &mut policy, &mut rx);
                    result = send(&mut wr, &reply, s.write_timeout).await;
                    if result.is_err() {
                        break;
                    }
                }
            },
        }
    }
    if result == Err(Fail::Stalled) {
        stats.clients_dropped.fetch_add(1, Ordering::Relaxed);
        tracing::info!(%peer, "gpsd client dropped: socket full");
    }
    stats.clients.fetch_sub(1, Ordering::Relaxed);
    tracing::info!(%peer, "gpsd client disconnected");
}

/// The reply to one request; starts or stops the client's stream.
fn answer(
    shared: &Shared,
    cmd: Command,
    policy: &mut Policy,
    rx: &mut Option<broadcast::Receiver<Line>>,
) -> Vec<u8> {
    let latest = lock(&shared.latest);
    let devices = || proto::devices(&shared.device, latest.activated.as_deref());
    match cmd {
        Command::Watch(None) => proto::watch(*policy),
        Command::Watch(Some(req)) => {
            let was = policy.streaming();
            *policy = policy.apply(&req);
            let mut out = devices();
            out.extend(proto::watch(*policy));
            match (was, policy.streaming()) {
                (false, true) => {
                    // subscribed under the lock: no line is missed or doubled
                    *rx = Some(shared.tx.subscribe());
                    for l in [&latest.status, &latest.cal].into_iter().flatten() {
                        out.extend_from_slice(l);
                    }
                }
                (true, false) => *rx = None,
                _ => {}
            }
            out
        }
        Command::Devices => devices(),
        Command::Device => proto::line(&proto::device(&shared.device, latest.activated.as_deref())),
        Command::Version => proto::version(),
        Command::Poll => {
            let att = latest
                .att
                .as_ref()
                .and_then(|l| serde_json::from_slice(l).ok());
            let now = crate::clock::now();
            proto::poll(&now.to_string(), latest.activated.is_some(), att)
        }
        Command::Bad(why) => proto::error(&why),
    }
}
