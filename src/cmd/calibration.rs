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
    /// Print the saved calibration as a [magnetometer.fixed] table (TOML):
    /// M and H0, for another machine's configuration or another tool.
    Export,
    /// Save the calibration in FILE (TOML: a [magnetometer.fixed] table or
    /// top-level M and H0, e.g. from MotionCal or Magneto) as the state the
    /// daemon starts from (stop the daemon first).
    Import {
        /// The TOML file with M (rows, output units per count) and H0 (counts).
        file: PathBuf,
    },
    /// Save two different valid states in turn, as fast as it can, until
    /// killed (for the crash test: a SIGKILL at any moment must leave one of
    /// them, never a mix).
    #[command(hide = true)]
    SaveLoop,
}

/// `H_body = M (H_raw - H0)` as the configuration writes it.
#[derive(serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
struct Fixed {
    #[serde(rename = "M")]
    m: [[f64; 3]; 3],
    #[serde(rename = "H0")]
    h0: [f64; 3],
}

#[derive(serde::Deserialize)]
struct FixedMagnetometer {
    fixed: Fixed,
}

#[derive(serde::Deserialize)]
struct FixedFile {
    magnetometer: FixedMagnetometer,
}

/// M and H0 from a TOML text: a [magnetometer.fixed] table or top-level keys.
fn parse_fixed(text: &str) -> Result<Fixed, String> {
    let f = match toml::from_str::<FixedFile>(text) {
        Ok(f) => f.magnetometer.fixed,
        Err(e1) => toml::from_str::<Fixed>(text).map_err(|e2| {
            format!("neither a [magnetometer.fixed] table ({e1}) nor top-level M and H0 ({e2})")
        })?,
    };
    let m = nalgebra::Matrix3::from_fn(|r, c| f.m[r][c]);
    if !m.iter().chain(f.h0.iter()).all(|v| v.is_finite()) || m.determinant() == 0.0 {
        return Err("M must be a finite invertible 3x3 matrix and H0 three finite numbers".into());
    }
    Ok(f)
}

fn export_text(
    p: &std::path::Path,
    st: &headingd_core::calib::state::CalState,
) -> Result<String, String> {
    let cal = st
        .calibration
        .as_ref()
        .ok_or_else(|| format!("{}: no calibration yet", p.display()))?;
    let body = toml::to_string(&Fixed {
        m: cal.m,
        h0: cal.h0,
    })
    .map_err(|e| e.to_string())?;
    Ok(format!(
        "# headingd calibration from {} (device {}, saved {}), field_strength {}\n\
         # H_body = M (H_raw - H0): M in units of field_strength per count (rows), H0 in counts\n\
         [magnetometer.fixed]\n{body}",
        p.display(),
        st.device,
        st.saved,
        st.field_strength
    ))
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
        What::Export => {
            let st = statefile::peek(&p)
                .map_err(|e| format!("{}: {e}", p.display()))?
                .ok_or_else(|| format!("{}: no saved calibration", p.display()))?;
            print!("{}", export_text(&p, &st)?);
            Ok(())
        }
        What::Import { file } => {
            let text =
                std::fs::read_to_string(&file).map_err(|e| format!("{}: {e}", file.display()))?;
            let f = parse_fixed(&text).map_err(|e| format!("{}: {e}", file.display()))?;
            let cfg = config::load(a.config.config.as_deref(), &Overrides::default())
                .map_err(|e| e.to_string())?;
            let cal = headingd_core::calib::Calibration {
                m: nalgebra::Matrix3::from_fn(|r, c| f.m[r][c]),
                h0: nalgebra::Vector3::from(f.h0),
            };
            let core = &cfg.core;
            let mut st = headingd_core::calib::Calibrator::given_state(
                core.calibrator.clone(),
                cal,
                &core.device,
                headingd::clock::now(),
            )
            .ok_or_else(|| format!("{}: not a usable calibration", file.display()))?;
            let mm = core.mounting.matrix();
            st.mounting = Some([0, 1, 2].map(|r| [0, 1, 2].map(|c| mm[(r, c)])));
            statefile::save(&p, &st).map_err(|e| format!("{}: {e}", p.display()))?;
            println!(
                "{}: saved the calibration from {}; the next start uses it",
                p.display(),
                file.display()
            );
            Ok(())
        }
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
