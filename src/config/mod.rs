//! Configuration, once: the TOML file ([`raw`]) → checked values
//! ([`validate`]) → the [`Config`] the daemon and the core use.
//!
//! Without `--config` the daemon reads `/etc/headingd/headingd.toml` if it
//! exists, else the built-in defaults. Command-line flags override the file.

pub mod forms;
pub mod locate;
pub mod outputs;
pub mod ranges;
pub mod raw;
pub mod validate;

use headingd_core::pipeline::CoreConfig;
use raw::RawConfig;
use std::fmt;
use std::path::{Path, PathBuf};

pub const DEFAULT_PATH: &str = "/etc/headingd/headingd.toml";

/// The socket when `output.socket` is not set (systemd's RuntimeDirectory);
/// `run`, `watch` and `status` all default to it.
pub const DEFAULT_SOCKET: &str = "/run/headingd/headingd.sock";

/// The rates tried, most likely first: the datasheet default, then the
/// rate many USB-enclosed units ship at, then the rest.
pub const BAUD_CANDIDATES: [u32; 8] = [
    9600, 115_200, 19_200, 38_400, 57_600, 230_400, 460_800, 921_600,
];

/// The validated configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    pub device_path: PathBuf,
    pub baud: u32,
    pub rate_hz: f64,
    pub socket: PathBuf,
    pub client_queue: usize,
    pub client_timeout: std::time::Duration,
    /// Calibration kept across restarts here, if set.
    pub state_file: Option<PathBuf>,
    /// Least time between periodic saves of the calibration.
    pub save_interval: std::time::Duration,
    pub core: CoreConfig,
    /// `device.baud = "auto"`: probe the usual rates (`baud` is then the first).
    pub baud_auto: bool,
    /// NMEA 0183 over TCP and/or UDP, when configured.
    pub nmea: Option<NmeaOutput>,
    /// Raw byte capture, when configured.
    pub capture: Option<crate::capture::CaptureConfig>,
    /// WitMotion registers to write after each open (empty = write nothing).
    pub witmotion_setup: headingd_core::protocol::witmotion::command::Setup,
    pub service: ServiceConfig,
    /// gpsd over TCP, and the other network outputs.
    pub outputs: outputs::NetOutputs,
}

/// What `[output] nmea_tcp`, `nmea_udp` and their companions configure.
#[derive(Clone, Debug, PartialEq)]
pub struct NmeaOutput {
    /// TCP address to listen on (loopback unless the user binds elsewhere).
    pub tcp: Option<std::net::SocketAddr>,
    /// UDP address every burst is sent to (broadcast allowed).
    pub udp: Option<std::net::SocketAddr>,
    /// The rate limit, whether the heading is true, the talker.
    pub encoder: headingd_core::nmea::EncoderConfig,
}

/// How the daemon watches the device and serves clients.
#[derive(Clone, Debug, PartialEq)]
pub struct ServiceConfig {
    /// No sample for this long after the last one (or the open): `stale`.
    pub stale_after: std::time::Duration,
    /// Clients served at once; the next is refused.
    pub max_clients: usize,
    /// Kernel send buffer of each client socket, bytes.
    pub client_buffer_bytes: usize,
    /// Group id given to the socket file; `None` = the daemon's own.
    pub socket_gid: Option<u32>,
    /// `output.batch_ms`: lines gathered this long go out together; zero =
    /// each serial read's lines at once.
    pub batch: std::time::Duration,
}

impl ServiceConfig {
    /// The defaults for a module sending at `rate_hz`.
    pub fn for_rate(rate_hz: f64) -> ServiceConfig {
        ServiceConfig {
            stale_after: stale_after(rate_hz, 0.25),
            max_clients: 64,
            client_buffer_bytes: 65536,
            socket_gid: None,
            batch: std::time::Duration::ZERO,
        }
    }
}

/// Two output periods plus `margin_s`.
pub fn stale_after(rate_hz: f64, margin_s: f64) -> std::time::Duration {
    std::time::Duration::from_secs_f64(2.0 / rate_hz + margin_s)
}

/// Why a configuration was refused; the text names the file and key.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigError(pub String);

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ConfigError {}

/// Flags that override the file.
#[derive(Clone, Debug, Default)]
pub struct Overrides {
    pub device: Option<PathBuf>,
    pub baud: Option<u32>,
    pub socket: Option<PathBuf>,
    /// `--nmea-tcp ADDR` (overrides output.nmea_tcp).
    pub nmea_tcp: Option<String>,
    /// `--lat`, `--lon` (override location.lat, location.lon).
    pub lat: Option<f64>,
    pub lon: Option<f64>,
    pub state_file: Option<PathBuf>,
}

/// Parses TOML text; `origin` names the file in messages.
pub fn parse(text: &str, origin: &str) -> Result<RawConfig, ConfigError> {
    toml::from_str(text).map_err(|e| ConfigError(locate::describe(&e, text, origin)))
}

/// Reads the file given, else the default path if present, else defaults.
pub fn read_raw(path: Option<&Path>) -> Result<RawConfig, ConfigError> {
    let path = match path {
        Some(p) => p.to_path_buf(),
        None if Path::new(DEFAULT_PATH).exists() => PathBuf::from(DEFAULT_PATH),
        None => return Ok(RawConfig::default()),
    };
    let text = std::fs::read_to_string(&path)
        .map_err(|e| ConfigError(format!("{}: cannot read: {e}", path.display())))?;
    parse(&text, &path.display().to_string())
}

/// The file given, else the default path if present: `(origin, text)`.
pub fn read_source(path: Option<&Path>) -> Result<Option<(String, String)>, ConfigError> {
    let path = match path {
        Some(p) => p.to_path_buf(),
        None if Path::new(DEFAULT_PATH).exists() => PathBuf::from(DEFAULT_PATH),
        None => return Ok(None),
    };
    let text = std::fs::read_to_string(&path)
        .map_err(|e| ConfigError(format!("{}: cannot read: {e}", path.display())))?;
    Ok(Some((path.display().to_string(), text)))
}

/// Reads, applies flags, validates; range errors name the file and line.
/// `run`, `check-config` and SIGHUP all come through here.
pub fn load(path: Option<&Path>, overrides: &Overrides) -> Result<Config, ConfigError> {
    let source = read_source(path)?;
    let mut raw = match &source {
        Some((origin, text)) => parse(text, origin)?,
        None => RawConfig::default(),
    };
    if let Some(d) = &overrides.device {
        raw.device.path = d.clone();
    }
    if let Some(b) = overrides.baud {
        raw.device.baud = raw::RawBaud::Rate(b);
    }
    if let Some(s) = &overrides.socket {
        raw.output.socket = s.clone();
    }
    if let Some(a) = &overrides.nmea_tcp {
        raw.output.nmea_tcp = Some(a.clone());
    }
    if let Some(v) = overrides.lat {
        raw.location.lat = Some(v);
    }
    if let Some(v) = overrides.lon {
        raw.location.lon = Some(v);
    }
    if let Some(s) = &overrides.state_file {
        raw.calibration.state_file = Some(s.clone());
    }
    validate::validate(&raw).map_err(|e| match &source {
        Some((origin, text)) => locate::annotate(&e, text, origin),
        None => e,
    })
}
