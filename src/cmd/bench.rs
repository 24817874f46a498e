//! `headingd bench accuracy`: the estimators against the simulator's truth,
//! as one table (Markdown) and an SVG chart of the paper scenario.

use headingd::accuracy::svg::{chart, Series};
use headingd::accuracy::{run_scenario, table};
use headingd::calib::EstimatorKind;
use headingd::sim::Scenario;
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
}

pub fn run(a: Args) -> Result<(), String> {
    match a.what {
        What::Accuracy { seeds, svg } => {
            let started = std::time::Instant::now();
            let rows = table::run_all(seeds.max(1));
            print!("{}", table::markdown(&rows, seeds.max(1)));
            if let Some(path) = svg {
                let sc = Scenario::paper();
                let rls = run_scenario(&sc, 1, EstimatorKind::Rls, None);
                let als = run_scenario(&sc, 1, EstimatorKind::Als, None);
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
