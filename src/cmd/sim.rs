//! `headingd sim`: the simulated module's byte stream, to a pty or a file.

use headingd::harness::encode_cycles;
use headingd_core::protocol::witmotion::Scales;
use headingd_lab::sim::link::{write_paced, PtyLink};
use headingd_lab::sim::{generate, scenario, stream, Scenario};
use std::io::Write;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Scenario name.
    #[arg(long, default_value = "paper", value_parser = clap::builder::PossibleValuesParser::new(scenario::NAMES))]
    pub scenario: String,
    /// Times real time; 0 = as fast as the reader takes it. Default: 1 with
    /// --link, 0 with --output (a file need not wait for the clock).
    #[arg(long)]
    pub speed: Option<f64>,
    /// Noise seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Make a pseudo-terminal and symlink its slave end at PATH.
    #[arg(
        long,
        value_name = "PATH",
        conflicts_with = "output",
        required_unless_present = "output"
    )]
    pub link: Option<PathBuf>,
    /// Write the bytes to FILE instead.
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Write one JSON line of truth per sample to FILE.
    #[arg(long, value_name = "FILE")]
    pub truth: Option<PathBuf>,
    /// Do not send the module's time packets (0x50), as a module with the
    /// default content register does not.
    #[arg(long)]
    pub no_time: bool,
    /// The module's protocol.
    #[arg(long, default_value = "witmotion", value_parser = ["witmotion", "vectornav", "hipnuc"])]
    pub protocol: String,
    /// Mount the simulated module like this (the daemon then needs the same
    /// `device.mounting`), e.g. "y-forward,z-up".
    #[arg(long, value_name = "AXES")]
    pub mounting: Option<String>,
}

/// The pace: as given, else real time into a pty and no pacing into a file.
fn speed(given: Option<f64>, to_file: bool) -> f64 {
    given.unwrap_or(if to_file { 0.0 } else { 1.0 })
}

pub fn run(a: Args) -> Result<(), String> {
    let speed = speed(a.speed, a.output.is_some());
    if !(speed >= 0.0 && speed.is_finite()) {
        return Err("--speed must be a number >= 0".into());
    }
    let mut sc = Scenario::by_name(&a.scenario).ok_or("unknown scenario")?;
    sc.send_time = !a.no_time;
    let mut samples = generate(&sc, a.seed);
    if let Some(m) = &a.mounting {
        let m = headingd_core::mounting::Mounting::from_named(m)
            .map_err(|e| format!("--mounting {e}"))?;
        let sensor_from_body = m.matrix().transpose();
        for s in samples.iter_mut() {
            *s = headingd_lab::sim::mounted::rotate(s, &sensor_from_body);
        }
    }
    let protocol =
        headingd_core::protocol::Protocol::from_name(&a.protocol).ok_or("unknown protocol")?;
    let cycles = if protocol == headingd_core::protocol::Protocol::Witmotion {
        encode_cycles(&sc, &samples, &Scales::default())
    } else {
        headingd_lab::sim::emit::encode_cycles_as(protocol, &sc, &samples, &Scales::default())
    };
    if let Some(path) = &a.truth {
        let text: String = samples.iter().map(stream::truth_line).collect();
        std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    }
    let stop = AtomicBool::new(false);
    let iter = cycles.iter().map(|(t, b)| (*t, b.as_slice()));
    if let Some(out) = &a.output {
        let mut f = std::io::BufWriter::new(
            std::fs::File::create(out).map_err(|e| format!("{}: {e}", out.display()))?,
        );
        write_paced(&mut f, iter, speed, &stop).map_err(|e| e.to_string())?;
        f.flush().map_err(|e| e.to_string())?;
        eprintln!("wrote {} samples to {}", samples.len(), out.display());
    } else if let Some(link) = &a.link {
        let mut pty = PtyLink::open(Some(link)).map_err(|e| format!("{}: {e}", link.display()))?;
        println!("{} -> {}", link.display(), pty.slave_path.display());
        let _ = std::io::stdout().flush();
        write_paced(pty.master(), iter, speed, &stop).map_err(|e| e.to_string())?;
        eprintln!(
            "sent {} samples ({} s of scenario {})",
            samples.len(),
            sc.duration_s,
            sc.name
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_file_is_written_unpaced_a_pty_in_real_time_unless_told() {
        assert_eq!(super::speed(None, true), 0.0);
        assert_eq!(super::speed(None, false), 1.0);
        assert_eq!(super::speed(Some(5.0), true), 5.0);
    }
}
