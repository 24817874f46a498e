//! `headingd demo`: the simulator on a pty feeding the real daemon (serial
//! open, decode, calibrate, socket), a live view from a real client, and at
//! the end the paper's section 3.1 reproduced: heading error before and
//! after compensation, convergence, and Table 2 (estimated M and H0).

use headingd::eval::{converged_at, stats_after, ErrorStats};
use headingd::scenario_run::{errors_with, run_over_pty, AttPoint, RunResult};
use headingd::sim::{scenario, Scenario};
use nalgebra::Matrix3;
use serde_json::Value;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Times real time (the paper's 200 s take 10 s at 20).
    #[arg(long, default_value_t = 20.0)]
    pub speed: f64,
    /// Noise seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Scenario name.
    #[arg(long, default_value = "paper", value_parser = clap::builder::PossibleValuesParser::new(scenario::NAMES))]
    pub scenario: String,
}

/// Seconds of scenario time between lines of the live view.
const VIEW_EVERY_S: f64 = 10.0;

pub fn run(a: Args) -> Result<(), String> {
    if !(a.speed >= 0.0 && a.speed.is_finite()) {
        return Err("--speed must be a number >= 0".into());
    }
    let sc = Scenario::by_name(&a.scenario).ok_or("unknown scenario")?;
    header(&sc, a.speed);
    let mut next_view = 0.0;
    let mut cal_state = String::from("-");
    let mut coverage = 0.0;
    let live = |v: &Value, p: Option<&AttPoint>| {
        if v.get("class").and_then(Value::as_str) == Some("CAL") {
            let state = v
                .get("state")
                .and_then(Value::as_str)
                .unwrap_or("-")
                .to_string();
            coverage = v.get("coverage").and_then(Value::as_f64).unwrap_or(0.0);
            if state != cal_state {
                let t = v.get("time").and_then(Value::as_str).unwrap_or("");
                println!("          calibration: {state} (at {t})");
                cal_state = state;
            }
        }
        if let Some(p) = p {
            if p.t_s + 1e-9 >= next_view {
                next_view += VIEW_EVERY_S;
                let f = |x: Option<f64>| x.map_or("     -".to_string(), |x| format!("{x:>7.2}"));
                println!(
                    "{:>7.1} {:>8.2} {} {} {:>6} {:>8.0}%",
                    p.t_s,
                    p.truth,
                    f(p.mheading),
                    f(p.error),
                    p.mag_st,
                    coverage * 100.0
                );
            }
        }
    };
    let result = super::runtime()?
        .block_on(run_over_pty(&sc, a.seed, a.speed, |_| {}, live))
        .map_err(|e| format!("demo run failed: {e}"))?;
    summary(&sc, &result);
    Ok(())
}

fn header(sc: &Scenario, speed: f64) {
    let f = sc.field_enu;
    println!(
        "headingd demo: scenario '{}' through a pty, the daemon and its socket",
        sc.name
    );
    println!(
        "  {} Hz for {} s; field ENU [{:.3}, {:.3}, {:.3}] mGs (|H| {:.1}); noise {} mGs; {}x real time",
        sc.rate_hz,
        sc.duration_s,
        f.x,
        f.y,
        f.z,
        sc.field_strength(),
        sc.mag_noise,
        speed
    );
    println!();
    println!("    t/s    true°   est°    err°  mag_st coverage");
}

fn row(label: &str, s: ErrorStats) {
    println!("  {label:<52} {:>7.2} {:>7.2}", s.max, s.rms);
}

fn summary(sc: &Scenario, r: &RunResult) {
    let track = r.track();
    let last40 = sc.duration_s - 40.0;
    println!();
    println!("{:<54} {:>7} {:>7}", "Heading error, degrees", "max", "RMS");
    let raw = headingd::calib::Calibration::identity();
    row(
        "uncompensated (raw counts)",
        stats_after(&errors_with(&r.sim, &raw), 0.0, 180.0),
    );
    let with_heading: Vec<_> = track.iter().filter(|(_, e)| e.is_some()).copied().collect();
    let first = with_heading.first().map_or(f64::NAN, |p| p.0);
    row(
        &format!("online, as served, from t = {first:.1} s (first heading)"),
        stats_after(&with_heading, 0.0, 180.0),
    );
    row(
        "online, as served, last 40 s",
        stats_after(&track, last40, 180.0),
    );
    let fin = r.final_calibration();
    if let Some(c) = &fin {
        row(
            "final calibration applied to the whole run",
            stats_after(&errors_with(&r.sim, c), 0.0, 180.0),
        );
    }
    if let Some(t) = sc.true_calibration(sc.field_strength()) {
        row(
            "true calibration (the noise floor)",
            stats_after(&errors_with(&r.sim, &t), 0.0, 180.0),
        );
    }
    match converged_at(&track, 2.0) {
        Some(t) => println!("Convergence: online error within 2 deg from t = {t:.1} s on"),
        None => println!("Convergence: online error still above 2 deg at the end"),
    }
    let first_n = r.att.iter().find(|p| p.mag_st == "N").map(|p| p.t_s);
    let bad_n = r
        .att
        .iter()
        .filter(|p| p.mag_st == "N" && p.error.is_none_or(|e| e.abs() > 2.0))
        .count();
    match first_n {
        Some(t) => println!(
            "Status: first \"N\" at t = {t:.1} s; \"N\" samples with error > 2 deg: {bad_n}"
        ),
        None => println!("Status: never \"N\" (the calibration never met the documented rule)"),
    }
    if let Some(c) = &fin {
        // daemon units are mGs per count; the paper's M is mGs per mGs
        let m = c.m * sc.counts_per_unit;
        let h0 = c.h0 / sc.counts_per_unit;
        // (+ 0.0 turns -0 into 0 for printing)
        let m_true = sc
            .m_inv
            .try_inverse()
            .unwrap_or_else(Matrix3::identity)
            .map(|v| v + 0.0);
        println!();
        println!("Table 2: estimated (paper units: M dimensionless, H0 mGs) vs true");
        for i in 0..3 {
            println!(
                "  {}  [{:>9.5} {:>9.5} {:>9.5}]   [{:>7.4} {:>7.4} {:>7.4}]   H0 {:>9.3}  true {:>8.3}",
                if i == 1 { "M" } else { " " },
                m[(i, 0)],
                m[(i, 1)],
                m[(i, 2)],
                m_true[(i, 0)],
                m_true[(i, 1)],
                m_true[(i, 2)],
                h0[i],
                sc.h0[i]
            );
        }
    }
    println!();
    println!(
        "Records: {} ATT for {} samples ({} unmatched), {} CAL",
        r.att.len(),
        r.sim.len(),
        r.unmatched,
        r.cal.len()
    );
}
