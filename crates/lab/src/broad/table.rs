//! The BROAD benchmark: every trial from three starts and VQF beside them,
//! as a Markdown table and an SVG bar chart.

use super::data::{short_name, Trial};
use super::metrics::{evaluate, TrialMetrics};
use super::run::{as_saved, rest_field_ut, run_headingd, run_vqf, Start};
use headingd_core::pipeline::CoreConfig;
use std::fmt::Write;

/// The columns, in order.
pub const COLUMNS: [&str; 5] = ["cold", "warm", "given", "none", "VQF"];

/// Index of VQF's column in [`COLUMNS`].
pub const VQF: usize = 4;

/// One trial's figures, one entry per column of [`COLUMNS`].
#[derive(Clone, Debug)]
pub struct Row {
    pub trial: String,
    pub metrics: [TrialMetrics; 5],
}

/// Runs every trial. The warm start is the state trial `trials[0]` left
/// from a cold start; `given` scales the dataset's field by its magnitude
/// at rest before the first trial's movement; `none` is a cold start that
/// never serves a fit (no correction at all, judged as a cold start is).
pub fn run_all(trials: &[Trial], cfg: &CoreConfig) -> Result<Vec<Row>, String> {
    let first = trials.first().ok_or("no trials")?;
    let state = run_headingd(first, cfg, &Start::Cold)
        .state
        .and_then(|s| as_saved(&s))
        .ok_or("the first trial left no calibration state")?;
    let field_ut = rest_field_ut(first).ok_or("the first trial has no rest phase")?;
    let starts = [
        Start::Cold,
        Start::Warm(Box::new(state)),
        Start::Given { field_ut },
        Start::Uncorrected,
    ];
    Ok(trials
        .iter()
        .map(|t| {
            let m = |q: &[Option<[f64; 4]>]| evaluate(q, &t.ref_q, &t.movement);
            let [a, b, c, d] = starts.each_ref().map(|s| m(&run_headingd(t, cfg, s).quat));
            Row {
                trial: t.name.clone(),
                metrics: [a, b, c, d, m(&run_vqf(t))],
            }
        })
        .collect())
}

/// Mean over the trials of `f` of column `k`'s metrics.
fn mean_of(rows: &[Row], k: usize, f: impl Fn(&TrialMetrics) -> f64) -> f64 {
    rows.iter().map(|r| f(&r.metrics[k])).sum::<f64>() / rows.len().max(1) as f64
}

/// Mean (heading, inclination) RMSE of column `k`, degrees.
pub fn means(rows: &[Row], k: usize) -> (f64, f64) {
    (
        mean_of(rows, k, |m| m.heading_rmse_deg),
        mean_of(rows, k, |m| m.inclination_rmse_deg),
    )
}

/// Share of all movement samples (with a reference) without a heading, in
/// column `k`.
pub fn no_heading_share(rows: &[Row], k: usize) -> f64 {
    let (missing, all) = rows.iter().fold((0, 0), |(m, a), r| {
        let x = &r.metrics[k];
        (m + x.n_movement_ref - x.n_evaluated, a + x.n_movement_ref)
    });
    if all == 0 {
        0.0
    } else {
        missing as f64 / all as f64
    }
}

/// Largest (heading, inclination) excess of column `k` over VQF's on any trial.
pub fn worst_vs_vqf(rows: &[Row], k: usize) -> (f64, f64) {
    rows.iter().fold((f64::MIN, f64::MIN), |(h, i), r| {
        let (a, v) = (&r.metrics[k], &r.metrics[VQF]);
        (
            h.max(a.heading_rmse_deg - v.heading_rmse_deg),
            i.max(a.inclination_rmse_deg - v.inclination_rmse_deg),
        )
    })
}

fn fmt(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.2}")
    } else {
        "—".into()
    }
}

/// The table: heading / inclination RMSE (°) per trial and start, the share
/// of movement samples without a heading, then the means.
pub fn markdown(rows: &[Row]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| trial | cold head° | cold incl° | cold no hdg | warm head° | warm incl° | warm no hdg | given head° | given incl° | none head° | VQF head° | VQF incl° |"
    );
    let _ = writeln!(
        s,
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
    );
    let pct = |x: f64| format!("{:.1} %", 100.0 * x);
    for r in rows {
        let [c, w, g, u, v] = &r.metrics;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.trial,
            fmt(c.heading_rmse_deg),
            fmt(c.inclination_rmse_deg),
            pct(c.missing_share()),
            fmt(w.heading_rmse_deg),
            fmt(w.inclination_rmse_deg),
            pct(w.missing_share()),
            fmt(g.heading_rmse_deg),
            fmt(g.inclination_rmse_deg),
            fmt(u.heading_rmse_deg),
            fmt(v.heading_rmse_deg),
            fmt(v.inclination_rmse_deg),
        );
    }
    let m: Vec<(f64, f64)> = (0..COLUMNS.len()).map(|k| means(rows, k)).collect();
    let _ = writeln!(
        s,
        "| **mean** | **{}** | **{}** | {} | **{}** | **{}** | {} | **{}** | **{}** | **{}** | **{}** | **{}** |",
        fmt(m[0].0),
        fmt(m[0].1),
        pct(no_heading_share(rows, 0)),
        fmt(m[1].0),
        fmt(m[1].1),
        pct(no_heading_share(rows, 1)),
        fmt(m[2].0),
        fmt(m[2].1),
        fmt(m[3].0),
        fmt(m[VQF].0),
        fmt(m[VQF].1),
    );
    let (wh, wi) = worst_vs_vqf(rows, 1);
    let _ = writeln!(
        s,
        "\nRMS over the movement phase (BROAD's metrics). Warm start: worst trial vs VQF {wh:+.2}° heading, {wi:+.2}° inclination."
    );
    let list = |than: usize| {
        let w = worse_than(rows, 0, than);
        if w.is_empty() {
            "none".to_string()
        } else {
            w.iter()
                .map(|(t, d)| format!("{} {d:+.2}°", short_name(t)))
                .collect::<Vec<_>>()
                .join(", ")
        }
    };
    let _ = writeln!(
        s,
        "Cold start's heading worse than given on: {}; worse than none (no correction at all) on: {}.\n",
        list(2),
        list(3)
    );
    s
}

/// The trials where column `k`'s heading RMSE is above column `than`'s,
/// with the excess (degrees), in order.
pub fn worse_than(rows: &[Row], k: usize, than: usize) -> Vec<(String, f64)> {
    rows.iter()
        .filter_map(|r| {
            let d = r.metrics[k].heading_rmse_deg - r.metrics[than].heading_rmse_deg;
            (d > 0.0).then(|| (r.trial.clone(), d))
        })
        .collect()
}

/// The heading RMSE taken apart: per trial and start, the mean signed
/// heading error (the estimate's heading minus the reference's, clockwise
/// positive) and the spread about it, RMS² = bias² + spread². Then the
/// means of |bias| and of the spread.
pub fn bias_markdown(rows: &[Row]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| trial | cold bias° | cold spread° | warm bias° | warm spread° | given bias° | given spread° | none bias° | none spread° | VQF bias° | VQF spread° |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let signed = |x: f64| {
        if x.is_finite() {
            // no "-0.00"
            let x = if x.abs() < 0.005 { 0.0 } else { x };
            format!("{x:+.2}")
        } else {
            "—".into()
        }
    };
    for r in rows {
        let _ = write!(s, "| {} |", r.trial);
        for m in &r.metrics {
            let _ = write!(
                s,
                " {} | {} |",
                signed(m.heading_bias_deg),
                fmt(m.heading_spread_deg)
            );
        }
        let _ = writeln!(s);
    }
    let _ = write!(s, "| **mean** (of \\|bias\\|) |");
    for k in 0..COLUMNS.len() {
        let b = mean_of(rows, k, |m| m.heading_bias_deg.abs());
        let sp = mean_of(rows, k, |m| m.heading_spread_deg);
        let _ = write!(s, " **{}** | **{}** |", fmt(b), fmt(sp));
    }
    let _ = writeln!(
        s,
        "\n\nHeading error = bias (its mean over the movement phase) and spread (its SD about that mean); RMS² = bias² + spread².\n"
    );
    s
}

/// Grouped bars: heading RMSE per trial (top) and inclination RMSE
/// (bottom), one bar per column, clipped at `clip` degrees.
pub fn svg(rows: &[Row], clip: f64) -> String {
    let colours = ["#d62728", "#1f77b4", "#2ca02c", "#ff7f0e", "#7f7f7f"];
    let (w, panel, left, top) = (960.0, 220.0, 50.0, 40.0);
    let h = top + 2.0 * panel + 80.0;
    let slot = (w - left - 20.0) / rows.len().max(1) as f64;
    let bar = slot / (COLUMNS.len() + 1) as f64;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="11">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{left}" y="20" font-size="14">BROAD: RMSE per trial, heading (top) and inclination (bottom), clipped at {clip}°</text>"#
    );
    for (p, pick) in [0usize, 1].iter().enumerate() {
        let y0 = top + p as f64 * (panel + 20.0);
        let y = |e: f64| y0 + panel * (1.0 - e.min(clip) / clip);
        for k in 0..=4 {
            let e = clip * f64::from(k) / 4.0;
            let _ = writeln!(
                s,
                r##"<line x1="{left}" x2="{}" y1="{:.1}" y2="{:.1}" stroke="#ddd"/><text x="{}" y="{:.1}" text-anchor="end">{e:.1}°</text>"##,
                w - 20.0,
                y(e),
                y(e),
                left - 4.0,
                y(e) + 4.0
            );
        }
        for (t, r) in rows.iter().enumerate() {
            for (k, m) in r.metrics.iter().enumerate() {
                let e = if *pick == 0 {
                    m.heading_rmse_deg
                } else {
                    m.inclination_rmse_deg
                };
                let e = if e.is_finite() { e } else { 0.0 };
                let x = left + t as f64 * slot + (k as f64 + 0.5) * bar;
                let _ = writeln!(
                    s,
                    r#"<rect x="{x:.1}" y="{:.1}" width="{bar:.1}" height="{:.1}" fill="{}"/>"#,
                    y(e),
                    y0 + panel - y(e),
                    colours[k]
                );
            }
            if p == 1 {
                let _ = writeln!(
                    s,
                    r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                    left + (t as f64 + 0.5) * slot,
                    y0 + panel + 14.0,
                    short_name(&r.trial)
                );
            }
        }
    }
    for (k, c) in COLUMNS.iter().enumerate() {
        let x = left + 90.0 * k as f64;
        let _ = writeln!(
            s,
            r#"<rect x="{x}" y="{}" width="12" height="12" fill="{}"/><text x="{}" y="{}">{c}</text>"#,
            h - 30.0,
            colours[k],
            x + 16.0,
            h - 20.0
        );
    }
    s.push_str("</svg>\n");
    s
}
