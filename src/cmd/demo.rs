//! `headingd demo`: the simulator on a pty feeding the real daemon (serial
//! open, decode, calibrate, socket), a live view from a real client, and at
//! the end the paper's section 3.1 reproduced: heading error before and
//! after compensation, convergence, and Table 2 (estimated M and H0) — for
//! the paper's RLS run on the same samples beside the daemon's default.

use headingd::harness::{errors_with, run_over_pty, AttPoint, RunResult};
use headingd_core::attitude::Mode;
use headingd_core::calib::{Calibration, EstimatorKind};
use headingd_lab::accuracy::run_scenario;
use headingd_lab::eval::{converged_at, stats_after, ErrorStats};
use headingd_lab::sim::{scenario, Scenario};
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
    summary(&sc, a.seed, &result);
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

/// One estimator's run, for the summary.
struct Column {
    track: Vec<(f64, Option<f64>)>,
    status: Vec<String>,
    cal: Option<Calibration>,
}

fn fmt_stats(s: ErrorStats) -> String {
    if s.n == 0 {
        return format!("{:>15}", "-");
    }
    format!("{:>7.2} {:>7.2}", s.max, s.rms)
}

fn summary(sc: &Scenario, seed: u64, r: &RunResult) {
    // The paper's estimator on the very same samples, in-process.
    let rls = run_scenario(sc, seed, EstimatorKind::Rls, Mode::Tilt, None);
    let cols = [
        Column {
            track: rls.track.clone(),
            status: rls.status.clone(),
            cal: rls.final_calibration(),
        },
        Column {
            track: r.track(),
            status: r.att.iter().map(|p| p.mag_st.clone()).collect(),
            cal: r.final_calibration(),
        },
    ];
    let last40 = sc.duration_s - 40.0;
    println!();
    println!(
        "Heading error, degrees (max, RMS)       paper's RLS (same samples)   headingd, as served"
    );
    let line = |label: &str, f: &dyn Fn(&Column) -> ErrorStats| {
        println!(
            "  {label:<38} {:>24}   {:>24}",
            fmt_stats(f(&cols[0])),
            fmt_stats(f(&cols[1]))
        );
    };
    let raw = Calibration::identity();
    let unc = stats_after(&errors_with(&r.sim, &raw), 0.0, 180.0);
    println!(
        "  {:<38} {:>24}",
        "uncompensated (raw counts)",
        fmt_stats(unc)
    );
    line("online, from the first heading", &|c| {
        stats_after(
            &c.track
                .iter()
                .filter(|p| p.1.is_some())
                .copied()
                .collect::<Vec<_>>(),
            0.0,
            180.0,
        )
    });
    line("online, after t = 40 s", &|c| {
        stats_after(&c.track, 40.0, 180.0)
    });
    line("online, last 40 s", &|c| {
        stats_after(&c.track, last40, 180.0)
    });
    line("final calibration on the whole run", &|c| {
        c.cal.map_or_else(ErrorStats::default, |cal| {
            stats_after(&errors_with(&r.sim, &cal), 0.0, 180.0)
        })
    });
    if let Some(t) = sc.true_calibration(sc.field_strength()) {
        let floor = stats_after(&errors_with(&r.sim, &t), 0.0, 180.0);
        println!(
            "  {:<38} {:>24}",
            "true calibration (the noise floor)",
            fmt_stats(floor)
        );
    }
    let conv = |c: &Column| {
        converged_at(&c.track, 2.0).map_or("never".to_string(), |t| format!("t = {t:.1} s"))
    };
    println!(
        "  {:<38} {:>24}   {:>24}",
        "within 2 deg from",
        conv(&cols[0]),
        conv(&cols[1])
    );
    let first_n = |c: &Column| {
        c.status
            .iter()
            .zip(&c.track)
            .find(|(s, _)| *s == "N")
            .map_or("never".to_string(), |(_, p)| format!("t = {:.1} s", p.0))
    };
    println!(
        "  {:<38} {:>24}   {:>24}",
        "first \"N\" (calibrated)",
        first_n(&cols[0]),
        first_n(&cols[1])
    );
    let bad_n = |c: &Column| {
        c.status
            .iter()
            .zip(&c.track)
            .filter(|(s, p)| *s == "N" && p.1.is_none_or(|e| e.abs() > 2.0))
            .count()
    };
    println!(
        "  {:<38} {:>24}   {:>24}",
        "\"N\" samples off by more than 2 deg",
        bad_n(&cols[0]),
        bad_n(&cols[1])
    );

    // daemon units are mGs per count; the paper's M is mGs per mGs
    let m_true = sc
        .m_inv
        .try_inverse()
        .unwrap_or_else(Matrix3::identity)
        .map(|v| v + 0.0);
    println!();
    println!("Table 2 (M dimensionless, H0 in mGs): the paper's RLS, headingd als, true");
    let part = |c: &Option<Calibration>, i: usize| match c {
        Some(c) => {
            let m = c.m * sc.counts_per_unit;
            format!("[{:>8.5} {:>8.5} {:>8.5}]", m[(i, 0)], m[(i, 1)], m[(i, 2)])
        }
        None => format!("{:>29}", "-"),
    };
    for i in 0..3 {
        println!(
            "  {} {}  {}  [{:>6.3} {:>6.3} {:>6.3}]",
            if i == 1 { "M " } else { "  " },
            part(&cols[0].cal, i),
            part(&cols[1].cal, i),
            m_true[(i, 0)],
            m_true[(i, 1)],
            m_true[(i, 2)]
        );
    }
    let h0 = |c: &Option<Calibration>| {
        c.map_or(format!("{:>29}", "-"), |c| {
            let h = c.h0 / sc.counts_per_unit;
            format!("[{:>8.3} {:>8.3} {:>8.3}]", h.x, h.y, h.z)
        })
    };
    println!(
        "  H0 {}  {}  [{:>6.1} {:>6.1} {:>6.1}]",
        h0(&cols[0].cal),
        h0(&cols[1].cal),
        sc.h0.x,
        sc.h0.y,
        sc.h0.z
    );
    println!();
    println!(
        "Records: {} ATT for {} samples ({} unmatched), {} CAL",
        r.att.len(),
        r.sim.len(),
        r.unmatched,
        r.cal.len()
    );
}
