//! `headingd run`: the daemon.

use super::ConfigArg;
use headingd::config::{self, Overrides};
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub config: ConfigArg,
    /// Serial device (overrides device.path).
    #[arg(long, value_name = "PATH")]
    pub device: Option<PathBuf>,
    /// Line speed (overrides device.baud).
    #[arg(long, value_name = "N")]
    pub baud: Option<u32>,
    /// Client socket (overrides output.socket).
    #[arg(long, value_name = "PATH")]
    pub socket: Option<PathBuf>,
    /// Serve NMEA 0183 over TCP at ADDR, e.g. 127.0.0.1:10110 (overrides output.nmea_tcp).
    #[arg(long = "nmea-tcp", value_name = "ADDR")]
    pub nmea_tcp: Option<String>,
    /// Latitude, degrees north, for true heading (overrides location.lat).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub lat: Option<f64>,
    /// Longitude, degrees east, for true heading (overrides location.lon).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub lon: Option<f64>,
    /// Calibration state file (overrides calibration.state_file).
    #[arg(long, value_name = "PATH")]
    pub state_file: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<(), String> {
    let overrides = Overrides {
        device: a.device,
        baud: a.baud,
        socket: a.socket,
        nmea_tcp: a.nmea_tcp,
        lat: a.lat,
        lon: a.lon,
        state_file: a.state_file,
    };
    let file = a.config.config;
    // Refused before the device is touched; SIGHUP reads the same way.
    let cfg = config::load(file.as_deref(), &overrides).map_err(|e| e.to_string())?;
    let reload = move || config::load(file.as_deref(), &overrides);
    super::runtime()?
        .block_on(headingd::daemon::run_until_signal(cfg, reload))
        .map_err(|e| e.to_string())
}
