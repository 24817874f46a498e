//! `headingd check-config [FILE]`: the configuration checked exactly as
//! `run` checks it (same code path: [`headingd::config::load`]), without
//! touching the device or the socket. For `ExecStartPre=` and for people.

use headingd::config;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Configuration file (default: /etc/headingd/headingd.toml if present,
    /// else the built-in defaults).
    pub file: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<(), String> {
    let cfg = config::load(a.file.as_deref(), &config::Overrides::default())
        .map_err(|e| e.to_string())?;
    let origin = match &a.file {
        Some(f) => f.display().to_string(),
        None if std::path::Path::new(config::DEFAULT_PATH).exists() => {
            config::DEFAULT_PATH.to_string()
        }
        None => "built-in defaults".to_string(),
    };
    println!(
        "{origin}: ok (device {} at {} baud, {} Hz; socket {}; at most {} clients)",
        cfg.device_path.display(),
        cfg.baud,
        cfg.rate_hz,
        cfg.socket.display(),
        cfg.service.max_clients
    );
    Ok(())
}
