//! The Unix socket: bind, accept, and one task per client.
//!
//! Each client first gets `VERSION`, then the newest `STATUS`, then every
//! line the serial thread sends through the [`Hub`] (written straight into
//! the socket; this task only flushes what a full socket left pending). Client input is read and ignored as long
//! as it looks like protocol text (gpsd clients send `?WATCH=...;`); binary
//! garbage or an endless line closes that client alone. A client that lags
//! skips whole records once its pending buffer is full; one whose socket
//! stays full for the configured timeout is dropped. At most `max_clients` are served; the next gets an `ERROR` line.
//!
//! The socket file has mode 0660 (and the configured group) from the moment
//! it appears at its path: it is bound under a temporary name, given its
//! mode, then renamed into place.

use super::hub::{Hub, Outlet, Take};
use super::stats::Stats;
use headingd_core::report::Version;
use std::io;
use std::io::{Read, Write};
use std::os::unix::fs::{FileTypeExt, MetadataExt, PermissionsExt};
use std::os::unix::io::AsRawFd;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;
use tokio::io::unix::AsyncFd;
use tokio::io::Interest;
use tokio::net::{UnixListener, UnixStream};
use tokio::sync::watch;

/// Longest input line a client may send (gpsd commands are short).
pub const MAX_INPUT_LINE: usize = 1024;

/// How clients are served; may change on SIGHUP.
#[derive(Clone, Debug, PartialEq)]
pub struct ClientSettings {
    /// A client whose socket stays full this long is dropped.
    pub write_timeout: Duration,
    pub max_clients: usize,
    /// SO_SNDBUF of each client socket, bytes.
    pub buffer_bytes: usize,
}

impl ClientSettings {
    pub fn of(cfg: &crate::config::Config) -> ClientSettings {
        ClientSettings {
            write_timeout: cfg.client_timeout,
            max_clients: cfg.service.max_clients,
            buffer_bytes: cfg.service.client_buffer_bytes,
        }
    }
}

/// Identity of the socket file we made, so shutdown removes only our own.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SocketId {
    dev: u64,
    ino: u64,
}

impl SocketId {
    fn of(path: &Path) -> io::Result<SocketId> {
        let m = std::fs::symlink_metadata(path)?;
        Ok(SocketId {
            dev: m.dev(),
            ino: m.ino(),
        })
    }

    /// Removes `path` if it is still the socket we bound.
    pub fn remove_if_ours(self, path: &Path) {
        if SocketId::of(path).ok() == Some(self) {
            let _ = std::fs::remove_file(path);
        }
    }
}

/// Binds the socket: a stale socket file left by a crash is replaced; a
/// socket some other process still serves (even one whose backlog is full),
/// and any file that is not a socket, are refused. Mode 0660 and group `gid` before
/// the file appears at `path`.
pub fn bind(path: &Path, gid: Option<u32>) -> io::Result<(UnixListener, SocketId)> {
    match std::fs::symlink_metadata(path) {
        Ok(md) if !md.file_type().is_socket() => {
            return Err(io::Error::new(
                io::ErrorKind::AlreadyExists,
                format!(
                    "{} exists and is not a socket; refusing to replace it (only a stale socket is replaced)",
                    path.display()
                ),
            ));
        }
        Ok(_) => {
            if crate::sys::unix_socket_listened(path)? {
                return Err(io::Error::new(
                    io::ErrorKind::AddrInUse,
                    format!("{} is served by another process", path.display()),
                ));
            }
            std::fs::remove_file(path)?;
            tracing::info!(socket = %path.display(), "replaced a stale socket file");
        }
        Err(e) if e.kind() == io::ErrorKind::NotFound => {}
        Err(e) => {
            return Err(io::Error::new(
                e.kind(),
                format!(
                    "cannot use {} as the socket: {e} (set output.socket or --socket to a path this user may create)",
                    path.display()
                ),
            ))
        }
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&dir).map_err(|e| {
        io::Error::new(
            e.kind(),
            format!(
                "cannot make the socket's directory {} for {}: {e} (set output.socket or --socket to a path this user may create)",
                dir.display(),
                path.display()
            ),
        )
    })?;
    let name = path
        .file_name()
        .map_or("socket".into(), |n| n.to_string_lossy());
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let _ = std::fs::remove_file(&tmp);
    let ctx = |what: &str, e: io::Error| {
        io::Error::new(e.kind(), format!("{what} {}: {e}", path.display()))
    };
    let l = std::os::unix::net::UnixListener::bind(&tmp).map_err(|e| ctx("bind", e))?;
    let placed = (|| {
        std::fs::set_permissions(&tmp, std::fs::Permissions::from_mode(0o660))?;
        if gid.is_some() {
            std::os::unix::fs::chown(&tmp, None, gid)?;
        }
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = placed {
        let _ = std::fs::remove_file(&tmp);
        return Err(ctx("prepare", e));
    }
    let id = SocketId::of(path)?;
    l.set_nonblocking(true)?;
    Ok((UnixListener::from_std(l)?, id))
}

pub async fn accept_loop(
    listener: UnixListener,
    hub: Arc<Hub>,
    mut stop: watch::Receiver<bool>,
    stats: Arc<Stats>,
    settings: watch::Receiver<ClientSettings>,
) {
    let mut clients = tokio::task::JoinSet::new();
    loop {
        tokio::select! {
            _ = stop.changed() => break,
            r = listener.accept() => match r {
                Ok((stream, _)) => {
                    let s = settings.borrow().clone();
                    if *stats.clients.borrow() >= s.max_clients as u64 {
                        Stats::add(&stats.clients_refused, 1);
                        tracing::info!(max_clients = s.max_clients, "client refused: too many clients");
                        clients.spawn(refuse(stream, s.max_clients));
                        continue;
                    }
                    // counted before the task runs, so max_clients holds
                    // even for a burst of connects
                    stats.clients.send_modify(|n| *n += 1);
                    Stats::add(&stats.clients_total, 1);
                    tracing::info!(clients = *stats.clients.borrow(), "client connected");
                    // joined before anything is written: nothing sent after
                    // the connect is missed, VERSION and STATUS come first
                    crate::sys::set_send_buffer(stream.as_raw_fd(), s.buffer_bytes);
                    let outlet = hub.join(stream.as_raw_fd(), Version::json_line().as_bytes());
                    clients.spawn(client(stream, outlet, hub.clone(), stop.clone(), stats.clone(), s));
                }
                Err(e) => {
                    // out of descriptors, most likely: say so, back off, go on
                    tracing::warn!(error = %e, "accept failed");
                    tokio::time::sleep(Duration::from_millis(100)).await;
                }
            },
            Some(_) = clients.join_next(), if !clients.is_empty() => {}
        }
    }
    clients.shutdown().await;
}

/// One JSON line for a client that is being turned away or closed.
fn error_line(message: &str) -> Vec<u8> {
    let mut v = serde_json::to_vec(&serde_json::json!({"class": "ERROR", "message": message}))
        .unwrap_or_default();
    v.push(b'\n');
    v
}

async fn refuse(stream: UnixStream, max: usize) {
    let line = error_line(&format!("too many clients ({max}); try again later"));
    if let Ok(std) = stream.into_std() {
        let _ = write_all(&std, &line, Duration::from_secs(1)).await;
    }
}

/// Why a client stopped.
#[derive(Debug, PartialEq, Eq)]
enum Fail {
    /// The socket stayed full for the write timeout.
    Stalled,
    /// The peer went away.
    Gone,
}

/// Registers a socket with the runtime for `interest` only.
fn register(
    s: std::os::unix::net::UnixStream,
    interest: Interest,
) -> Option<AsyncFd<std::os::unix::net::UnixStream>> {
    // SAFETY: a UnixStream owns its descriptor, which stays open and the
    // same for as long as the AsyncFd owns the stream.
    unsafe { AsyncFd::register_with_interest(s, interest) }.ok()
}

/// Writes all of `buf` to a non-blocking socket: at once if it has room,
/// else waiting at most `timeout` for room each time it is full. Interest
/// in writability is registered only for that wait, so a client that keeps
/// up never wakes the runtime when its socket drains.
async fn write_all(
    stream: &std::os::unix::net::UnixStream,
    mut buf: &[u8],
    timeout: Duration,
) -> Result<(), Fail> {
    let mut waiter: Option<AsyncFd<std::os::unix::net::UnixStream>> = None;
    while !buf.is_empty() {
        match (&*stream).write(buf) {
            Ok(0) => return Err(Fail::Gone),
            Ok(n) => buf = &buf[n..],
            Err(e) if e.kind() == io::ErrorKind::WouldBlock => {
                if waiter.is_none() {
                    let dup = stream.try_clone().map_err(|_| Fail::Gone)?;
                    waiter = Some(register(dup, Interest::WRITABLE).ok_or(Fail::Gone)?);
                }
                let Some(w) = &waiter else {
                    return Err(Fail::Gone);
                };
                match tokio::time::timeout(timeout, w.writable()).await {
                    Ok(Ok(mut g)) => g.clear_ready(),
                    Ok(Err(_)) => return Err(Fail::Gone),
                    Err(_) => return Err(Fail::Stalled),
                }
            }
            Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
            Err(_) => return Err(Fail::Gone),
        }
    }
    Ok(())
}

/// Input checker: protocol text in lines of at most [`MAX_INPUT_LINE`].
#[derive(Debug, Default)]
pub struct InputCheck {
    line_len: usize,
}

impl InputCheck {
    /// `false` once the input is not protocol text.
    pub fn accept(&mut self, bytes: &[u8]) -> bool {
        for &b in bytes {
            match b {
                b'\n' => self.line_len = 0,
                b'\r' | b'\t' | 0x20..=0x7E => {
                    self.line_len += 1;
                    if self.line_len > MAX_INPUT_LINE {
                        return false;
                    }
                }
                _ => return false,
            }
        }
        true
    }
}

async fn client(
    stream: UnixStream,
    outlet: Arc<Outlet>,
    hub: Arc<Hub>,
    mut stop: watch::Receiver<bool>,
    stats: Arc<Stats>,
    s: ClientSettings,
) {
    // readable interest only: the hub writes, and writability is waited
    // for only when a socket is full (see write_all)
    let input = stream
        .into_std()
        .ok()
        .and_then(|std| register(std, Interest::READABLE));
    let mut result = Ok(());
    if let Some(input) = &input {
        let mut scratch = [0u8; 512];
        let mut check = InputCheck::default();
        'serve: while result.is_ok() {
            tokio::select! {
                _ = stop.changed() => break,
                _ = outlet.wake.notified() => loop {
                    // greeting, or what a full socket left pending: write it
                    // once there is room, or give up after the timeout
                    match outlet.take() {
                        Take::Bytes(b) => {
                            result = write_all(input.get_ref(), &b, s.write_timeout).await;
                            if result.is_err() {
                                break 'serve;
                            }
                        }
                        Take::Idle => break,
                        Take::Closed => break 'serve,
                    }
                },
                g = input.readable() => {
                    let Ok(mut g) = g else { break };
                    match g.try_io(|fd| fd.get_ref().read(&mut scratch)) {
                        Ok(Ok(k)) if k > 0 => {
                            if !check.accept(&scratch[..k]) {
                                Stats::add(&stats.clients_bad_input, 1);
                                tracing::info!("client closed: input is not protocol text");
                                hub.leave(&outlet);
                                let line = error_line("input is not protocol text; closing");
                                let _ = write_all(input.get_ref(), &line, Duration::from_millis(100)).await;
                                break;
                            }
                        }
                        Ok(Ok(_)) => break,
                        Ok(Err(e)) if e.kind() == io::ErrorKind::Interrupted => {}
                        Ok(Err(_)) => break,
                        Err(_would_block) => {}
                    }
                },
            }
        }
    }
    if result == Err(Fail::Stalled) {
        Stats::add(&stats.clients_dropped, 1);
        tracing::info!("client dropped: socket full");
    }
    // out of the hub before the descriptor closes (the serial thread writes
    // to it), and closed before the client stops being counted
    hub.leave(&outlet);
    drop(input);
    stats.clients.send_modify(|n| *n = n.saturating_sub(1));
    tracing::info!(clients = *stats.clients.borrow(), "client disconnected");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gpsd_commands_pass_garbage_does_not() {
        let mut c = InputCheck::default();
        assert!(c.accept(b"?WATCH={\"enable\":true,\"json\":true};\r\n"));
        assert!(c.accept(b"?POLL;\n"));
        assert!(!InputCheck::default().accept(&[0x55, 0x51, 0x00]));
        let mut c = InputCheck::default();
        assert!(c.accept(&[b'a'; MAX_INPUT_LINE]));
        assert!(!c.accept(b"a"), "an endless line is refused");
    }

    #[test]
    fn a_socket_directory_that_cannot_be_made_is_named() {
        // a regular file where the directory would have to be
        let base = std::env::temp_dir().join(format!("headingd-sockdir-{}", std::process::id()));
        std::fs::write(&base, b"x").unwrap();
        let path = base.join("sub").join("headingd.sock");
        let e = bind(&path, None).expect_err("refused");
        let _ = std::fs::remove_file(&base);
        let text = e.to_string();
        assert!(
            text.contains(&path.display().to_string()) && text.contains("--socket"),
            "{text}"
        );
    }

    #[test]
    fn group_names_and_numbers_resolve() {
        assert_eq!(crate::sys::group_id("0"), Some(0));
        assert_eq!(crate::sys::group_id("root"), Some(0));
        assert_eq!(crate::sys::group_id("no-such-group-headingd"), None);
    }
}
