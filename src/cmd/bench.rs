//! `headingd bench accuracy`: the estimators against the simulator's truth,
//! as one table (Markdown) and an SVG chart of the paper scenario.
//! `headingd bench throughput`: what each stage of the core costs a sample.

use headingd_core::attitude::Mode;
use headingd_core::calib::EstimatorKind;
use headingd_lab::accuracy::svg::{chart, Series};
use headingd_lab::accuracy::{run_scenario, table};
use headingd_lab::sim::Scenario;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    pub what: What,
}

#[derive(clap::Subcommand, Debug)]
pub enum What {
    /// Heading accuracy of each estimator on every scenario.
    Accuracy {
        /// Noise seeds per scenario.
        #[arg(long, default_value_t = 5)]
        seeds: u64,
        /// Write the paper scenario's error-vs-time chart here.
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
    },
    /// Write a scenario's samples, with the magnetometer calibrated by the
    /// *true* calibration, as CSV for an outside filter (bench/fusion_reference.py).
    FusionInput {
        #[arg(long, default_value = "drive", value_parser = clap::builder::PossibleValuesParser::new(headingd_lab::sim::scenario::NAMES))]
        scenario: String,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long, value_name = "FILE")]
        output: PathBuf,
    },
    /// CPU time per sample of each stage (decode, calibrate, attitude,
    /// encode) and of the whole core, for every scenario and both estimators.
    Throughput {
        /// Rounds per stage; the least time is kept.
        #[arg(long, default_value_t = 3)]
        rounds: usize,
        /// One scenario only.
        #[arg(long, value_parser = clap::builder::PossibleValuesParser::new(headingd_lab::sim::scenario::NAMES))]
        scenario: Option<String>,
        /// The attitude mode (repeat for several rows per scenario); the
        /// default configuration's when not given.
        #[arg(long, value_parser = ["ahrs", "vqf", "tilt"])]
        mode: Vec<String>,
    },
    /// BROAD's real recordings through the pipeline: cold, warm and given
    /// calibration, VQF beside them, BROAD's own metrics.
    Broad {
        /// The directory of BROAD trials (`*.csv.gz`).
        #[arg(long, value_name = "DIR")]
        data: PathBuf,
        /// Write a bar chart of the per-trial errors here.
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
        /// The attitude mode, instead of the default configuration's.
        #[arg(long, value_parser = ["ahrs", "vqf", "tilt"])]
        mode: Option<String>,
        /// Each block of this many rows becomes one (their mean), as a
        /// module this many times slower would give them.
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
        decimate: u32,
        /// A configuration file whose `[attitude]` and `[magnetometer]`
        /// sections are run instead of the defaults' (`--mode` still
        /// overrides its mode; mounting and levelling are not applied).
        #[arg(long, value_name = "FILE")]
        config: Option<PathBuf>,
    },
    /// Heading, pitch and roll of each attitude mode, driving and still.
    Attitude {
        /// Noise seeds per scenario.
        #[arg(long, default_value_t = 3)]
        seeds: u64,
        /// Write the drive's (seed 1) heading-error-vs-time chart here.
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
        /// The simulated gyro this many samples late (negative: early).
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
        gyro_delay_samples: f64,
        /// Time stamp jitter of the simulated module, σ in milliseconds.
        #[arg(long, default_value_t = 0.0)]
        jitter_ms: f64,
        /// Run the `vqf` filter with `attitude.accel_timing_learn = true`.
        #[arg(long)]
        accel_timing_learn: bool,
        /// The simulated module sends each reading as its mean over the
        /// output period (filtered down to its rate), not at the instant.
        #[arg(long)]
        averaged: bool,
    },
}

pub fn run(a: Args) -> Result<(), String> {
    match a.what {
        What::Throughput {
            rounds,
            scenario,
            mode,
        } => {
            use headingd_lab::throughput;
            let started = std::time::Instant::now();
            let modes: Vec<Mode> = if mode.is_empty() {
                vec![headingd_core::attitude::AttitudeConfig::default().mode]
            } else {
                mode.iter().map(|m| mode_of(m)).collect()
            };
            let rows = match scenario {
                None => throughput::run_all(rounds, &modes),
                Some(name) => {
                    let name = headingd_lab::sim::scenario::NAMES
                        .iter()
                        .copied()
                        .find(|n| *n == name)
                        .ok_or("unknown scenario")?;
                    let sc = Scenario::by_name(name).ok_or("unknown scenario")?;
                    throughput::run_scenario(name, &sc, rounds, &modes)
                }
            };
            print!("{}", throughput::markdown(&rows, rounds.max(1)));
            eprintln!("bench throughput: {:.1} s", started.elapsed().as_secs_f64());
            Ok(())
        }
        What::Broad {
            data,
            svg,
            mode,
            decimate,
            config,
        } => broad(
            &data,
            svg.as_deref(),
            mode.as_deref(),
            decimate as usize,
            config.as_deref(),
        ),
        What::FusionInput {
            scenario,
            seed,
            output,
        } => {
            let sc = Scenario::by_name(&scenario).ok_or("unknown scenario")?;
            let truth_cal = sc
                .true_calibration(1.0)
                .ok_or("scenario without a calibration")?;
            let mut text = String::from("t_s,gyro_x,gyro_y,gyro_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z,mheading,pitch,roll\n");
            for s in headingd_lab::sim::generate(&sc, seed) {
                let raw = nalgebra::Vector3::new(
                    f64::from(s.mag_counts[0]),
                    f64::from(s.mag_counts[1]),
                    f64::from(s.mag_counts[2]),
                );
                let m = truth_cal.apply(&raw);
                text.push_str(&format!(
                    "{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                    s.t_s,
                    s.gyro_dps.x,
                    s.gyro_dps.y,
                    s.gyro_dps.z,
                    s.accel_g.x,
                    s.accel_g.y,
                    s.accel_g.z,
                    m.x,
                    m.y,
                    m.z,
                    s.mheading_deg,
                    s.pitch_deg,
                    s.roll_deg
                ));
            }
            std::fs::write(&output, text).map_err(|e| format!("{}: {e}", output.display()))?;
            eprintln!(
                "wrote {} ({} Hz, {} s)",
                output.display(),
                sc.rate_hz,
                sc.duration_s
            );
            Ok(())
        }
        What::Attitude {
            seeds,
            svg,
            gyro_delay_samples,
            jitter_ms,
            accel_timing_learn,
            averaged,
        } => {
            let started = std::time::Instant::now();
            let timing = headingd_lab::accuracy::attitude::Timing {
                delay_samples: gyro_delay_samples,
                jitter_s: jitter_ms / 1000.0,
                averaged,
                accel_timing_learn,
            };
            let rows = headingd_lab::accuracy::attitude::run_all_timed(seeds.max(1), &timing);
            print!(
                "{}",
                headingd_lab::accuracy::attitude::markdown(&rows, seeds.max(1))
            );
            if let Some(path) = svg {
                let sc = Scenario::drive();
                let st = run_scenario(
                    &Scenario::aniso(),
                    1001,
                    EstimatorKind::Als,
                    Mode::Tilt,
                    None,
                )
                .state;
                let tilt = run_scenario(&sc, 1, EstimatorKind::Als, Mode::Tilt, st.as_ref());
                let ahrs = run_scenario(&sc, 1, EstimatorKind::Als, Mode::Ahrs, st.as_ref());
                let vqf = run_scenario(&sc, 1, EstimatorKind::Als, Mode::Vqf, st.as_ref());
                let text = chart(
                    "Drive (seed 1), restored calibration: |heading error|",
                    sc.duration_s,
                    20.0,
                    &[(2.0, "2° target")],
                    &[
                        Series {
                            label: "tilt (accelerometer only)",
                            colour: "#d62728",
                            points: &tilt.track,
                        },
                        Series {
                            label: "ahrs (car model)",
                            colour: "#1f77b4",
                            points: &ahrs.track,
                        },
                        Series {
                            label: "vqf (car model, the default)",
                            colour: "#2ca02c",
                            points: &vqf.track,
                        },
                    ],
                );
                std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
                eprintln!("wrote {}", path.display());
            }
            eprintln!("bench attitude: {:.1} s", started.elapsed().as_secs_f64());
            Ok(())
        }
        What::Accuracy { seeds, svg } => {
            let started = std::time::Instant::now();
            let rows = table::run_all(seeds.max(1));
            print!("{}", table::markdown(&rows, seeds.max(1)));
            print!(
                "{}",
                headingd_lab::accuracy::relearn::markdown(seeds.max(1))
            );
            if let Some(path) = svg {
                let sc = Scenario::paper();
                let rls = run_scenario(&sc, 1, EstimatorKind::Rls, Mode::Tilt, None);
                let als = run_scenario(&sc, 1, EstimatorKind::Als, Mode::Tilt, None);
                let text = chart(
                    "Paper scenario (seed 1): |heading error| of the online estimate",
                    sc.duration_s,
                    20.0,
                    &[(1.5, "1.5° target")],
                    &[
                        Series {
                            label: "rls (the paper)",
                            colour: "#d62728",
                            points: &rls.track,
                        },
                        Series {
                            label: "als (headingd default)",
                            colour: "#1f77b4",
                            points: &als.track,
                        },
                    ],
                );
                std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
                eprintln!("wrote {}", path.display());
            }
            eprintln!("bench accuracy: {:.1} s", started.elapsed().as_secs_f64());
            Ok(())
        }
    }
}

/// The attitude mode of its configuration name (`ahrs` for any other).
fn mode_of(name: &str) -> Mode {
    match name {
        "vqf" => Mode::Vqf,
        "tilt" => Mode::Tilt,
        _ => Mode::Ahrs,
    }
}

/// The daemon's default configuration (no file), with the filter and
/// calibrator of the one in `config` if given, on BROAD's trials.
fn broad(
    dir: &std::path::Path,
    svg: Option<&std::path::Path>,
    mode: Option<&str>,
    decimate: usize,
    config: Option<&std::path::Path>,
) -> Result<(), String> {
    use headingd_lab::broad;
    let started = std::time::Instant::now();
    let mut trials = broad::load_dir(dir).map_err(|e| e.to_string())?;
    if decimate > 1 {
        trials = trials.iter().map(|t| t.decimated(decimate)).collect();
    }
    if trials.is_empty() {
        return Err(format!("{}: no *.csv.gz trials", dir.display()));
    }
    let (text, origin) = match config {
        Some(p) => (
            std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()))?,
            p.display().to_string(),
        ),
        None => (String::new(), "defaults".to_string()),
    };
    let core_of = |text: &str, origin: &str| {
        headingd::config::parse(text, origin)
            .and_then(|raw| headingd::config::validate::validate(&raw))
            .map(|c| c.core)
            .map_err(|e| e.to_string())
    };
    let mut cfg = core_of("", "defaults")?;
    // the file's filter and calibrator; its mounting, levelling and
    // heading offset would turn the body away from BROAD's reference
    let file = core_of(&text, &origin)?;
    (cfg.attitude, cfg.calibrator) = (file.attitude, file.calibrator);
    cfg.attitude.mode = mode.map_or(cfg.attitude.mode, mode_of);
    if let Some(t) = trials.iter().find(|t| t.len() < 2) {
        return Err(format!(
            "--decimate {decimate} leaves {} with {} rows",
            t.name,
            t.len()
        ));
    }
    if decimate > 1 {
        println!(
            "Every {decimate} rows averaged into one: {:.1} Hz.\n",
            trials[0].rate_hz
        );
    }
    let rows = broad::table::run_all(&trials, &cfg)?;
    print!("{}", broad::table::markdown(&rows));
    print!("{}", broad::table::bias_markdown(&rows));
    println!();
    let status = broad::status::run_all(&trials, &cfg);
    print!("{}", broad::status::markdown(&status));
    if let Some(path) = svg {
        std::fs::write(path, broad::table::svg(&rows, 10.0))
            .map_err(|e| format!("{}: {e}", path.display()))?;
        eprintln!("wrote {}", path.display());
    }
    eprintln!(
        "bench broad: {} trials in {:.1} s",
        trials.len(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
