//! `headingd`: the command line. Each subcommand lives in `cmd/`.

mod cmd;

use clap::Parser;
use std::process::ExitCode;

/// Logs go to the journal when systemd gave us one (JOURNAL_STREAM is set
/// and the journal answers), else to stderr, coloured only on a terminal.
fn init_logging(filter: tracing_subscriber::EnvFilter) {
    use std::io::IsTerminal;
    use tracing_subscriber::prelude::*;
    if std::env::var_os("JOURNAL_STREAM").is_some() {
        if let Ok(journald) = tracing_journald::layer() {
            tracing_subscriber::registry()
                .with(filter)
                .with(journald.with_syslog_identifier("headingd".into()))
                .init();
            return;
        }
    }
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_ansi(std::io::stderr().is_terminal())
        .with_writer(std::io::stderr)
        .init();
}

fn main() -> ExitCode {
    let cli = cmd::Cli::parse();
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(cli.default_log_level()));
    init_logging(filter);
    match cmd::dispatch(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("headingd: {e}");
            ExitCode::FAILURE
        }
    }
}
