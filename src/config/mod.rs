//! Configuration, once: the TOML file ([`raw`]) → checked values
//! ([`validate`]) → the [`Config`] the daemon and the core use.
//!
//! Without `--config` the daemon reads `/etc/headingd/headingd.toml` if it
//! exists, else the built-in defaults. Command-line flags override the file.

pub mod forms;
pub mod raw;
pub mod validate;

use crate::pipeline::CoreConfig;
use raw::RawConfig;
use std::fmt;
use std::path::{Path, PathBuf};

pub const DEFAULT_PATH: &str = "/etc/headingd/headingd.toml";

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
    /// NMEA 0183 over TCP, when configured.
    pub nmea: Option<crate::nmea::NmeaOutput>,
    /// Raw byte capture, when configured.
    pub capture: Option<crate::capture::CaptureConfig>,
    /// WitMotion registers to write after each open (empty = write nothing).
    pub witmotion_setup: crate::protocol::witmotion::command::Setup,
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
    toml::from_str(text).map_err(|e| ConfigError(format!("{origin}: {e}")))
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

/// Reads, applies flags, validates.
pub fn load(path: Option<&Path>, overrides: &Overrides) -> Result<Config, ConfigError> {
    let mut raw = read_raw(path)?;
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
    validate::validate(&raw)
}
