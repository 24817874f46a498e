//! The benchmark's rows and how they print.

use super::run::{run_batch, run_scenario, Outcome};
use crate::eval::{stats_after, ErrorStats};
use crate::sim::Scenario;
use headingd_core::attitude::Mode;
use headingd_core::calib::{coverage, Calibration, EstimatorKind};
use std::fmt::Write;

/// A scenario as the benchmark runs it.
#[derive(Clone, Debug)]
pub struct Case {
    pub label: &'static str,
    pub scenario: Scenario,
    /// Run this first on the same pipeline state (a restored calibration).
    pub before: Option<Scenario>,
}

pub fn cases() -> Vec<Case> {
    let c = |label, scenario, before| Case {
        label,
        scenario,
        before,
    };
    vec![
        c("paper", Scenario::paper(), None),
        c("aniso (paper motion)", Scenario::aniso(), None),
        c("tumble", Scenario::tumble(), None),
        c(
            "yaw drive, restored",
            Scenario::yaw(),
            Some(Scenario::aniso()),
        ),
        c("yaw drive, fresh", Scenario::yaw(), None),
        c("disturbance +30% 3 s", Scenario::disturb(), None),
    ]
}

/// Figures over seeds for one case and estimator.
#[derive(Clone, Debug, Default)]
pub struct Row {
    pub case: String,
    pub estimator: String,
    pub seeds: usize,
    /// Per seed: converged at (2° for good), or never.
    pub converged: Vec<Option<f64>>,
    pub last40: Vec<ErrorStats>,
    pub whole: Vec<ErrorStats>,
    pub max_after_40: f64,
    pub max_after_80: f64,
    pub h0_err: Vec<f64>,
    pub m_err_pct: Vec<f64>,
    pub flagged_n: usize,
    pub bad_n: usize,
    /// Disturbance cases: largest turn of the calibration over the
    /// disturbance, degrees, and samples learned during it.
    pub disturbance_moved_deg: Option<f64>,
    pub disturbance_learned: Option<u64>,
    pub disturbance_flagged: Option<(usize, usize)>,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

impl Row {
    fn add(&mut self, sc: &Scenario, o: &Outcome) {
        self.seeds += 1;
        self.converged.push(o.converged_at());
        self.last40.push(o.stats_after(sc.duration_s - 40.0));
        self.whole.push(stats_after(&o.track, 0.0, 180.0));
        let t40 = stats_after(&o.track, 40.0, 180.0);
        let t80 = stats_after(&o.track, 80.0, 180.0);
        self.max_after_40 = self.max_after_40.max(t40.max);
        self.max_after_80 = self.max_after_80.max(t80.max);
        if let (Some(est), Some(truth)) = (
            o.final_calibration(),
            sc.true_calibration(sc.field_strength()),
        ) {
            self.push_cal_error(sc, &est, &truth);
        }
        let (n, bad) = o.flagged_n();
        self.flagged_n += n;
        self.bad_n += bad;
        if let Some(d) = sc.disturbance {
            self.add_disturbance(sc, o, d.start_s, d.end_s);
        }
    }

    fn push_cal_error(&mut self, sc: &Scenario, est: &Calibration, truth: &Calibration) {
        self.h0_err
            .push((est.h0 - truth.h0).norm() / sc.counts_per_unit);
        self.m_err_pct
            .push((est.m - truth.m).norm() / truth.m.norm() * 100.0);
    }

    fn add_disturbance(&mut self, sc: &Scenario, o: &Outcome, start: f64, end: f64) {
        let k0 = o.track.iter().position(|(t, _)| *t >= start).unwrap_or(0);
        let k1 = o
            .track
            .iter()
            .position(|(t, _)| *t >= end)
            .unwrap_or(o.track.len());
        let before = k0.checked_sub(1).and_then(|k| o.calibrations[k]);
        let probes: Vec<_> = before
            .map(|c| {
                coverage::centres()
                    .iter()
                    .filter_map(|u| c.unapply(&(u * sc.field_strength())))
                    .collect()
            })
            .unwrap_or_default();
        let moved = (k0..k1)
            .filter_map(|k| Some(o.calibrations[k]?.max_direction_change_deg(&before?, &probes)))
            .fold(0.0, f64::max);
        self.disturbance_moved_deg = Some(self.disturbance_moved_deg.unwrap_or(0.0).max(moved));
        let learned =
            o.learned[k1.saturating_sub(1).max(k0)].saturating_sub(o.learned[k0.saturating_sub(1)]);
        self.disturbance_learned = Some(self.disturbance_learned.unwrap_or(0) + learned);
        let flagged = o.status[k0..k1]
            .iter()
            .filter(|s| *s == "L" || *s == "P")
            .count();
        let (f, n) = self.disturbance_flagged.unwrap_or((0, 0));
        self.disturbance_flagged = Some((f + flagged, n + (k1 - k0)));
    }
}

/// Runs every case for both estimators (and the batch optimum where the
/// case is a single fresh run) over `seeds` seeds.
pub fn run_all(seeds: u64) -> Vec<Row> {
    let mut rows = Vec::new();
    for case in cases() {
        for est in [EstimatorKind::Rls, EstimatorKind::Als] {
            let mut row = Row {
                case: case.label.to_string(),
                estimator: est.name().to_string(),
                ..Row::default()
            };
            for seed in 1..=seeds {
                let restored = case
                    .before
                    .as_ref()
                    .and_then(|b| run_scenario(b, seed + 1000, est, Mode::Tilt, None).state);
                let o = run_scenario(&case.scenario, seed, est, Mode::Tilt, restored.as_ref());
                row.add(&case.scenario, &o);
            }
            rows.push(row);
        }
        if case.before.is_none() && case.scenario.disturbance.is_none() {
            let mut row = Row {
                case: case.label.to_string(),
                estimator: "batch LS".to_string(),
                ..Row::default()
            };
            for seed in 1..=seeds {
                if let Some((cal, track)) = run_batch(&case.scenario, seed) {
                    let sc = &case.scenario;
                    row.seeds += 1;
                    row.last40
                        .push(stats_after(&track, sc.duration_s - 40.0, 180.0));
                    row.whole.push(stats_after(&track, 0.0, 180.0));
                    row.max_after_40 = row.max_after_40.max(stats_after(&track, 40.0, 180.0).max);
                    row.max_after_80 = row.max_after_80.max(stats_after(&track, 80.0, 180.0).max);
                    if let Some(truth) = sc.true_calibration(sc.field_strength()) {
                        row.push_cal_error(sc, &cal, &truth);
                    }
                }
            }
            rows.push(row);
        }
    }
    rows
}

fn conv_text(c: &[Option<f64>]) -> String {
    if c.is_empty() {
        return "-".into();
    }
    let never = c.iter().filter(|x| x.is_none()).count();
    let m = median(c.iter().flatten().copied().collect());
    match never {
        0 => format!("{m:.0} s"),
        n if n == c.len() => "never".into(),
        n => format!("{m:.0} s ({n} never)"),
    }
}

/// The table as Markdown.
pub fn markdown(rows: &[Row], seeds: u64) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| scenario | estimator | converged (2°) | last 40 s RMS | last 40 s max | max after 40 s | max after 80 s | whole run RMS | whole run max | H0 error, mGs | M error, % | \"N\" samples | \"N\" > 2° |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let f2 = |x: f64| {
        if x.is_finite() {
            format!("{x:.2}")
        } else {
            "-".into()
        }
    };
    for r in rows {
        let is_batch = r.converged.is_empty();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.case,
            r.estimator,
            conv_text(&r.converged),
            f2(median(r.last40.iter().map(|e| e.rms).collect())),
            f2(r.last40.iter().map(|e| e.max).fold(f64::NAN, f64::max)),
            f2(r.max_after_40),
            f2(r.max_after_80),
            f2(median(r.whole.iter().map(|e| e.rms).collect())),
            f2(r.whole.iter().map(|e| e.max).fold(f64::NAN, f64::max)),
            f2(median(r.h0_err.clone())),
            f2(median(r.m_err_pct.clone())),
            if is_batch {
                "-".into()
            } else {
                r.flagged_n.to_string()
            },
            if is_batch {
                "-".into()
            } else {
                r.bad_n.to_string()
            },
        );
    }
    let _ = writeln!(
        s,
        "\nHeading errors in degrees against the simulator's truth: RMS columns are medians over {seeds} seeds, max columns the largest over all seeds, \"N\" columns sums over seeds; a sample without a heading counts as 180° (so whole-run figures include the start, before any heading). Converged: the time after which the error stays within 2° (median). H0 and M errors: the final calibration against the true one."
    );
    let dist: Vec<&Row> = rows
        .iter()
        .filter(|r| r.disturbance_moved_deg.is_some())
        .collect();
    if !dist.is_empty() {
        let _ = writeln!(s, "\n| disturbance | estimator | calibration turned during it, ° | samples learned during it | samples flagged L/P |");
        let _ = writeln!(s, "|---|---|---|---|---|");
        for r in dist {
            let (f, n) = r.disturbance_flagged.unwrap_or((0, 0));
            let _ = writeln!(
                s,
                "| {} | {} | {:.4} | {} | {f} of {n} |",
                r.case,
                r.estimator,
                r.disturbance_moved_deg.unwrap_or(f64::NAN),
                r.disturbance_learned.unwrap_or(0)
            );
        }
    }
    s
}
