//! Re-learning after a lasting change of hard iron (the `relearn`
//! scenario): how long after the change the heading is within 2° for good,
//! the heading error until then, and how much of that time was flagged
//! `L`/`P`.

use super::run::run_scenario;
use crate::eval::converged_at;
use crate::sim::Scenario;
use headingd_core::attitude::Mode;
use headingd_core::calib::EstimatorKind;
use std::fmt::Write;

/// One seed's figures.
#[derive(Clone, Debug, Default)]
pub struct Relearned {
    /// Seconds from the change to the heading within 2° for good.
    pub after_s: Option<f64>,
    /// Heading error from the change until then: RMS and max, degrees (a
    /// sample without a heading counts as 180°).
    pub rms_deg: f64,
    pub max_deg: f64,
    /// Samples flagged `L`/`P` until then, and all of them.
    pub flagged: usize,
    pub samples: usize,
    /// "N" samples more than 2° off after the change.
    pub bad_n: usize,
}

/// Runs the scenario for one seed (the `als` estimator, tilt-compensated
/// heading, as `bench accuracy`).
pub fn run_seed(sc: &Scenario, seed: u64) -> Relearned {
    let o = run_scenario(sc, seed, EstimatorKind::Als, Mode::Tilt, None);
    let start = sc.iron_change.map_or(0.0, |c| c.start_s);
    let k0 = o.track.iter().position(|(t, _)| *t >= start).unwrap_or(0);
    let after = &o.track[k0..];
    let at = converged_at(after, 2.0);
    let k1 = at.map_or(o.track.len(), |t| {
        k0 + after
            .iter()
            .position(|(x, _)| *x >= t)
            .unwrap_or(after.len())
    });
    let errs: Vec<f64> = o.track[k0..k1]
        .iter()
        .map(|(_, e)| e.map_or(180.0, f64::abs))
        .collect();
    let n = errs.len().max(1) as f64;
    Relearned {
        after_s: at.map(|t| t - start),
        rms_deg: (errs.iter().map(|e| e * e).sum::<f64>() / n).sqrt(),
        max_deg: errs.iter().copied().fold(0.0, f64::max),
        flagged: o.status[k0..k1]
            .iter()
            .filter(|s| matches!(s.as_str(), "L" | "P"))
            .count(),
        samples: k1 - k0,
        bad_n: o.track[k0..]
            .iter()
            .zip(&o.status[k0..])
            .filter(|((_, e), s)| *s == "N" && e.is_none_or(|e| e.abs() > 2.0))
            .count(),
    }
}

/// The table over `seeds` seeds: a new hard iron of half the field (flagged,
/// learnt on the side), and one of 5 % (too small to flag, found by the
/// calibrated field's spread) after 2 and after 15 minutes.
pub fn markdown(seeds: u64) -> String {
    let cases = [
        (
            "hard iron +0.5 field at 120 s (tumble)",
            Scenario::relearn(),
        ),
        (
            "hard iron +0.05 field at 120 s (tumble)",
            Scenario::relearn_small(120.0),
        ),
        (
            "hard iron +0.05 field at 900 s (tumble)",
            Scenario::relearn_small(900.0),
        ),
    ];
    let mut s = String::new();
    let _ = writeln!(
        s,
        "\n| lasting change | seed | re-learned after, s | heading RMS until then, ° | max, ° | flagged L/P until then | \"N\" > 2° after the change |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|");
    for (case, sc) in &cases {
        for seed in 1..=seeds {
            let r = run_seed(sc, seed);
            let _ = writeln!(
                s,
                "| {case} | {seed} | {} | {:.2} | {:.2} | {} of {} | {} |",
                r.after_s.map_or("never".into(), |t| format!("{t:.1}")),
                r.rms_deg,
                r.max_deg,
                r.flagged,
                r.samples,
                r.bad_n,
            );
        }
    }
    s
}
