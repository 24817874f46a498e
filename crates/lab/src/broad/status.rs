//! What `mag_st` said on the real recordings, against the truth (cold
//! start): when "N" first came, how many samples it covered and how far
//! off their heading was; how many samples were flagged `L`/`P` in the
//! disturbed trials (against those whose raw field really was off) and in
//! the undisturbed ones.

use super::data::{short_name, Trial};
use super::metrics::{error_quat, heading_error_rad};
use super::run::{run_headingd, Start};
use headingd_core::pipeline::CoreConfig;
use std::fmt::Write;

/// A raw field this far off the magnitude at rest counts as disturbed.
pub const OFF_FRACTION: f64 = 0.15;

/// One trial's status figures.
#[derive(Clone, Debug, Default)]
pub struct StatusRow {
    pub trial: String,
    /// The dataset calls it disturbed.
    pub disturbed: bool,
    /// Seconds from the first movement sample to the first "N".
    pub first_n_s: Option<f64>,
    /// Movement samples, and those flagged "N" with a heading and a reference.
    pub movement: usize,
    /// Heading error of the "N" samples, degrees.
    pub n_err_deg: Vec<f64>,
    /// Samples flagged `L`/`P`, of all.
    pub flagged: usize,
    pub samples: usize,
    /// Samples whose raw field is more than [`OFF_FRACTION`] off the rest
    /// magnitude, and of those the flagged ones.
    pub off: usize,
    pub off_flagged: usize,
}

/// Percentile `p` (0..1) of `v` (sorted here); NaN when empty.
pub fn percentile(v: &mut [f64], p: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * p).round() as usize]
}

fn norm(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// The status figures of one trial from a cold start.
pub fn trial_status(t: &Trial, cfg: &CoreConfig) -> StatusRow {
    let run = run_headingd(t, cfg, &Start::Cold);
    let first_move = t.movement.iter().position(|&m| m);
    let first_n_s = first_move.and_then(|k| {
        (k..t.len())
            .find(|&i| run.mag_st[i] == b'N')
            .map(|i| t.t_s[i] - t.t_s[k])
    });
    // the magnitude at rest before the movement (median)
    let mut rest: Vec<f64> = t
        .mag_ut
        .iter()
        .zip(&t.movement)
        .take_while(|(_, m)| !**m)
        .map(|(v, _)| norm(v))
        .collect();
    let rest_ut = percentile(&mut rest, 0.5);
    let mut row = StatusRow {
        trial: t.name.clone(),
        disturbed: t.name.contains("_disturbed_"),
        first_n_s,
        samples: t.len(),
        ..StatusRow::default()
    };
    for i in 0..t.len() {
        let flagged = matches!(run.mag_st[i], b'L' | b'P');
        row.flagged += usize::from(flagged);
        if rest_ut.is_finite() && (norm(&t.mag_ut[i]) / rest_ut - 1.0).abs() > OFF_FRACTION {
            row.off += 1;
            row.off_flagged += usize::from(flagged);
        }
        if !t.movement[i] {
            continue;
        }
        row.movement += 1;
        if run.mag_st[i] != b'N' {
            continue;
        }
        if let (Some(q), Some(r)) = (run.quat[i], t.ref_q[i]) {
            row.n_err_deg
                .push(heading_error_rad(&error_quat(&q, &r)).to_degrees());
        }
    }
    row
}

/// Every trial from a cold start.
pub fn run_all(trials: &[Trial], cfg: &CoreConfig) -> Vec<StatusRow> {
    trials.iter().map(|t| trial_status(t, cfg)).collect()
}

fn fmt(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.2}")
    } else {
        "—".into()
    }
}

/// The status table, then the totals.
pub fn markdown(rows: &[StatusRow]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "| trial (cold start) | first N, s | N share | N head err p50° | p99° | max° | L/P | raw field >15 % off | of those L/P |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    let pct = |a: usize, b: usize| {
        if b == 0 {
            "—".to_string()
        } else {
            format!("{:.1} %", 100.0 * a as f64 / b as f64)
        }
    };
    let mut all_n = Vec::new();
    // the trials whose `N` samples go beyond 5°, and how many of them
    let mut beyond = Vec::new();
    let (mut dist_off, mut dist_off_flag, mut und_flag, mut und_all) = (0, 0, 0, 0);
    for r in rows {
        let out = r.n_err_deg.iter().filter(|&&e| e > 5.0).count();
        if out > 0 {
            beyond.push(format!(
                "{} {out} of {}",
                short_name(&r.trial),
                r.n_err_deg.len()
            ));
        }
        let mut e = r.n_err_deg.clone();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.trial,
            r.first_n_s.map_or("never".into(), |x| format!("{x:.1}")),
            pct(r.n_err_deg.len(), r.movement),
            fmt(percentile(&mut e, 0.5)),
            fmt(percentile(&mut e, 0.99)),
            fmt(percentile(&mut e, 1.0)),
            r.flagged,
            r.off,
            pct(r.off_flagged, r.off),
        );
        all_n.extend_from_slice(&r.n_err_deg);
        if r.disturbed {
            dist_off += r.off;
            dist_off_flag += r.off_flagged;
        } else {
            und_flag += r.flagged;
            und_all += r.samples;
        }
    }
    let within5 = all_n.iter().filter(|&&e| e <= 5.0).count();
    let n = all_n.len();
    let beyond = if beyond.is_empty() {
        String::new()
    } else {
        format!(" (beyond it: {})", beyond.join(", "))
    };
    let _ = writeln!(
        s,
        "\n\"N\" samples: {n}, within 5°: {}{beyond}, heading error p50 {}°, p99 {}°, max {}°. Disturbed trials: {} of the samples with the raw field >15 % off are L/P ({dist_off_flag} of {dist_off}). Undisturbed trials: {} of the samples are L/P ({und_flag} of {und_all}).",
        pct(within5, n),
        fmt(percentile(&mut all_n.clone(), 0.5)),
        fmt(percentile(&mut all_n.clone(), 0.99)),
        fmt(percentile(&mut all_n, 1.0)),
        pct(dist_off_flag, dist_off),
        pct(und_flag, und_all),
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(trial: &str, n_err_deg: Vec<f64>) -> StatusRow {
        StatusRow {
            trial: trial.into(),
            disturbed: false,
            first_n_s: Some(1.0),
            movement: 10,
            n_err_deg,
            flagged: 0,
            samples: 10,
            off: 0,
            off_flagged: 0,
        }
    }

    #[test]
    fn the_totals_name_the_trials_whose_n_samples_go_beyond_5_degrees() {
        let rows = [
            row("01_slow", vec![1.0, 2.0, 4.9]),
            row("06_fast", vec![4.0, 5.5, 6.0, 3.0]),
        ];
        let md = markdown(&rows);
        assert!(
            md.contains("within 5°: 71.4 % (beyond it: 06 2 of 4),"),
            "{md}"
        );
        let md = markdown(&rows[..1]);
        assert!(md.contains("within 5°: 100.0 %, heading"), "{md}");
    }
}
