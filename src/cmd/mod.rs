//! Subcommands and their flags (the public command-line interface).

mod align;
mod bench;
mod calibration;
mod check_config;
mod demo;
mod docs;
mod replay;
mod run;
mod sim;
mod status;
mod view;
mod watch;

use clap::{Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "headingd",
    version,
    about = "Serial compass daemon with online magnetometer calibration"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run the daemon: read the module, calibrate, serve clients.
    Run(run::Args),
    /// Generate a module's byte stream from a simulated scenario.
    Sim(sim::Args),
    /// Simulator on a pty feeding the real daemon, with a live view and the
    /// paper's section 3.1 reproduced at the end.
    Demo(demo::Args),
    /// Print the daemon's live stream for people.
    Watch(watch::Args),
    /// Run a recorded byte stream through the pipeline; NDJSON to stdout.
    Replay(replay::Args),
    /// Check a configuration file as `run` would, touching nothing else.
    CheckConfig(check_config::Args),
    /// Ask the running daemon how it is: device, calibration, counters.
    Status(status::Args),
    /// Benchmarks: accuracy on the simulator and on BROAD's real recordings, CPU per stage.
    Bench(bench::Args),
    /// The saved calibration: show, reset, export or import it.
    Calibration(calibration::Args),
    /// Level now: with the vehicle still and level, measure the module's
    /// tilt from the running daemon and store the levelling (and, with
    /// --heading-deg, the heading offset) in the configuration file.
    Align(align::Args),
    /// Print the man page (roff) to stdout.
    Man(docs::ManArgs),
    /// Print shell completions to stdout (bash, zsh, fish, elvish, powershell).
    Completions(docs::CompletionsArgs),
}

impl Cli {
    /// Commands that print for people keep the log quiet.
    pub fn default_log_level(&self) -> &'static str {
        match self.command {
            Command::Run(_) => "info",
            _ => "warn",
        }
    }
}

pub fn dispatch(cli: Cli) -> Result<(), String> {
    match cli.command {
        Command::Run(a) => run::run(a),
        Command::Sim(a) => sim::run(a),
        Command::Demo(a) => demo::run(a),
        Command::Watch(a) => watch::run(a),
        Command::Replay(a) => replay::run(a),
        Command::CheckConfig(a) => check_config::run(a),
        Command::Status(a) => status::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Calibration(a) => calibration::run(a),
        Command::Align(a) => align::run(a),
        Command::Man(a) => docs::man(a),
        Command::Completions(a) => docs::completions(a),
    }
}

/// The configuration file flag shared by several commands.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct ConfigArg {
    /// Configuration file (default: /etc/headingd/headingd.toml if present).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
}

pub fn runtime() -> Result<tokio::runtime::Runtime, String> {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|e| format!("cannot start the async runtime: {e}"))
}
