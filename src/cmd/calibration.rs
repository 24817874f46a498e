//! `headingd calibration show|reset`: the saved calibration, for people.

use headingd::config::{self, Overrides};
use headingd::statefile;
use std::path::PathBuf;

/// Where the state file is when neither the flag nor the configuration says.
pub const DEFAULT_STATE_FILE: &str = "/var/lib/headingd/calibration.json";

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    pub what: What,
    /// State file (default: calibration.state_file of the configuration, else
    /// /var/lib/headingd/calibration.json).
    #[arg(long, value_name = "PATH", global = true)]
    pub state_file: Option<PathBuf>,
    #[command(flatten)]
    pub config: super::ConfigArg,
}

#[derive(clap::Subcommand, Debug)]
pub enum What {
    /// Print the saved calibration and its quality.
    Show,
    /// Delete the saved calibration (stop the daemon first: it saves its own
    /// calibration again when it stops).
    Reset,
    /// Save two different valid states in turn, as fast as it can, until
    /// killed (for the crash test: a SIGKILL at any moment must leave one of
    /// them, never a mix).
    #[command(hide = true)]
    SaveLoop,
}

fn path(a: &Args) -> Result<PathBuf, String> {
    if let Some(p) = &a.state_file {
        return Ok(p.clone());
    }
    let cfg = config::load(a.config.config.as_deref(), &Overrides::default())
        .map_err(|e| e.to_string())?;
    Ok(cfg
        .state_file
        .unwrap_or_else(|| PathBuf::from(DEFAULT_STATE_FILE)))
}

pub fn run(a: Args) -> Result<(), String> {
    let p = path(&a)?;
    match a.what {
        What::Show => {
            let st = statefile::peek(&p)
                .map_err(|e| format!("{}: {e}", p.display()))?
                .ok_or_else(|| format!("{}: no saved calibration", p.display()))?;
            print!("{}", describe(&p, &st));
            Ok(())
        }
        What::SaveLoop => save_loop(&p),
        What::Reset => match std::fs::remove_file(&p) {
            Ok(()) => {
                println!(
                    "{}: removed; the next start calibrates from scratch",
                    p.display()
                );
                Ok(())
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                println!("{}: no saved calibration", p.display());
                Ok(())
            }
            Err(e) => Err(format!("{}: {e}", p.display())),
        },
    }
}

fn save_loop(p: &std::path::Path) -> Result<(), String> {
    use headingd_core::calib::{Calibrator, CalibratorConfig};
    use headingd_core::time::Timestamp;
    // two states that differ in size and content
    let states: Vec<_> = [20, 400]
        .iter()
        .map(|&n| {
            let mut c = Calibrator::new(CalibratorConfig::default());
            for i in 0..n {
                let a = f64::from(i) * 0.37;
                let v = nalgebra::Vector3::new(
                    a.cos() * 300.0,
                    a.sin() * 280.0,
                    (a * 0.3).sin() * 250.0,
                );
                c.update(&v, None, Timestamp(i64::from(i) * 100_000));
            }
            c.snapshot("save-loop", Timestamp(0)).ok_or("no state")
        })
        .collect::<Result<_, _>>()?;
    // the two versions it alternates between, by their learned counts
    println!(
        "saving {} {}",
        states[0].counters.learned, states[1].counters.learned
    );
    let _ = std::io::Write::flush(&mut std::io::stdout());
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    loop {
        for st in &states {
            statefile::save(p, st).map_err(|e| format!("{}: {e}", p.display()))?;
            // one line per whole save, so a test can tell how far it got
            let _ = writeln!(out, "saved {}", st.counters.learned);
            let _ = std::io::Write::flush(&mut out);
        }
    }
}

fn describe(p: &std::path::Path, st: &headingd_core::calib::state::CalState) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let c = &st.counters;
    let _ = writeln!(s, "calibration state  {}", p.display());
    let _ = writeln!(s, "  device           {}", st.device);
    let _ = writeln!(s, "  saved at         {} (sample time)", st.saved);
    let _ = writeln!(s, "  estimator        {}", st.estimator.name());
    let _ = writeln!(
        s,
        "  stage            {}",
        st.stage.map_or("-".to_string(), |x| format!(
            "{} ({} unknowns)",
            x.name(),
            x.unknowns()
        ))
    );
    let _ = writeln!(
        s,
        "  state            {}",
        if st.trusted {
            "calibrated (N)"
        } else {
            "calibrating (C)"
        }
    );
    if let Some(sig) = st.sigma_deg {
        let _ = writeln!(
            s,
            "  heading error    {sig:.2}° predicted (1 sigma, from the calibration)"
        );
    }
    let _ = writeln!(
        s,
        "  samples          {} learned; refused: {} invalid, {} magnitude, {} duplicate, {} disturbance",
        c.learned, c.rejected_invalid, c.rejected_magnitude, c.rejected_duplicate, c.rejected_disturbance
    );
    let _ = writeln!(s, "  raw space seen   {} cells", st.cells.len());
    let _ = writeln!(s, "  field strength   {} (output unit)", st.field_strength);
    if let Some(cal) = &st.calibration {
        let _ = writeln!(
            s,
            "  H0 (counts)      [{:.3}, {:.3}, {:.3}]",
            cal.h0[0], cal.h0[1], cal.h0[2]
        );
        for (i, row) in cal.m.iter().enumerate() {
            let _ = writeln!(
                s,
                "  {}  [{:>12.6e} {:>12.6e} {:>12.6e}]",
                if i == 0 {
                    "M (per count)  "
                } else {
                    "               "
                },
                row[0],
                row[1],
                row[2]
            );
        }
    } else {
        let _ = writeln!(s, "  no calibration yet");
    }
    s
}
