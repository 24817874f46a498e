//! Error figures for heading accuracy: shared by the demo, the benchmarks
//! and the tests so that they all measure the same thing the same way.

pub use headingd_core::geometry::angle_diff_deg;

/// RMS and largest absolute value of a set of errors.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ErrorStats {
    pub n: usize,
    pub rms: f64,
    pub max: f64,
}

impl ErrorStats {
    pub fn of(errors: impl IntoIterator<Item = f64>) -> ErrorStats {
        let (mut n, mut ss, mut max) = (0usize, 0.0, 0.0f64);
        for e in errors {
            n += 1;
            ss += e * e;
            max = max.max(e.abs());
        }
        ErrorStats {
            n,
            rms: if n > 0 {
                (ss / n as f64).sqrt()
            } else {
                f64::NAN
            },
            max: if n > 0 { max } else { f64::NAN },
        }
    }
}

/// A heading error at a time: `(t_s, error_deg)`, or no heading at all.
pub type Track = [(f64, Option<f64>)];

/// Errors of the samples with `t_s >= from`; a missing heading is counted
/// as `missing` (callers usually use 180° so that gaps cannot look good).
pub fn stats_after(track: &Track, from: f64, missing: f64) -> ErrorStats {
    ErrorStats::of(
        track
            .iter()
            .filter(|(t, _)| *t >= from)
            .map(|(_, e)| e.unwrap_or(missing)),
    )
}

/// The time after which every error stays within `limit` degrees (`None` if
/// the last sample is still outside). A missing heading is outside.
pub fn converged_at(track: &Track, limit: f64) -> Option<f64> {
    let last_bad = track
        .iter()
        .rposition(|(_, e)| e.is_none_or(|e| e.abs() > limit));
    match last_bad {
        None => track.first().map(|(t, _)| *t),
        Some(i) => track.get(i + 1).map(|(t, _)| *t),
    }
}

/// The largest error in any window of `window_s` seconds starting at or
/// after `from` (equivalently: the largest error after `from`), and the
/// largest per-window RMS.
pub fn worst_window(track: &Track, from: f64, window_s: f64) -> (f64, f64) {
    let pts: Vec<(f64, f64)> = track
        .iter()
        .filter(|(t, _)| *t >= from)
        .map(|(t, e)| (*t, e.unwrap_or(180.0)))
        .collect();
    let mut worst_rms = 0.0f64;
    let mut start = 0;
    while start < pts.len() {
        let t0 = pts[start].0;
        let w = ErrorStats::of(
            pts[start..]
                .iter()
                .take_while(|(t, _)| *t < t0 + window_s)
                .map(|p| p.1),
        );
        worst_rms = worst_rms.max(w.rms);
        start += pts[start..]
            .iter()
            .take_while(|(t, _)| *t < t0 + window_s)
            .count()
            .max(1);
    }
    let worst_max = pts.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
    (worst_max, worst_rms)
}

/// Heading error of every simulated sample under a fixed calibration (the
/// paper's "after compensation" figure uses the final one).
pub fn errors_with(
    sim: &[crate::sim::SimSample],
    cal: &headingd_core::calib::Calibration,
) -> Vec<(f64, Option<f64>)> {
    sim.iter()
        .map(|s| {
            let raw = nalgebra::Vector3::new(
                f64::from(s.mag_counts[0]),
                f64::from(s.mag_counts[1]),
                f64::from(s.mag_counts[2]),
            );
            let e = headingd_core::geometry::heading_deg(&s.accel_g, &cal.apply(&raw))
                .map(|(h, _)| angle_diff_deg(h, s.mheading_deg));
            (s.t_s, e)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_across_north() {
        assert_eq!(angle_diff_deg(1.0, 359.0), 2.0);
        assert_eq!(angle_diff_deg(359.0, 1.0), -2.0);
        assert_eq!(angle_diff_deg(180.0, 0.0), -180.0);
    }

    #[test]
    fn convergence_is_the_end_of_the_last_bad_sample() {
        let tr = [
            (0.0, None),
            (1.0, Some(5.0)),
            (2.0, Some(0.5)),
            (3.0, Some(-3.0)),
            (4.0, Some(1.0)),
            (5.0, Some(0.1)),
        ];
        assert_eq!(converged_at(&tr, 2.0), Some(4.0));
        assert_eq!(converged_at(&tr[..4], 2.0), None);
        let s = stats_after(&tr, 4.0, 180.0);
        assert_eq!(s.n, 2);
        assert!((s.max - 1.0).abs() < 1e-12);
    }
}
