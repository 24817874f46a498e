//! One valid-checksum outlier as the very first magnetometer frame: it
//! must not set the normalisation scale on its own nor be learned from,
//! so the calibration after it is as good as without it.

use crate::common;
use headingd::harness::{run_samples_over_pty, RunResult};
use headingd_lab::eval::stats_after;
use headingd_lab::sim::{generate, Scenario};

fn run_tumble(first_mag: [i16; 3]) -> RunResult {
    let sc = Scenario::tumble();
    let mut sim = generate(&sc, 1);
    sim[0].mag_counts = first_mag;
    common::runtime()
        .block_on(run_samples_over_pty(&sc, sim, 0.0, |_| {}))
        .expect("scenario run")
}

fn norm(m: &[i16; 3]) -> f64 {
    m.iter().map(|&c| f64::from(c).powi(2)).sum::<f64>().sqrt()
}

#[test]
fn an_outlier_as_the_first_sample_does_not_set_the_scale_or_poison_the_fit() {
    let sc = Scenario::tumble();
    // off the field's ellipsoid at a plausible magnitude (the example of
    // the report), far above it, and far below it
    for outlier in [[5000, 0, 0], [32000, 0, 0], [5, 0, 0]] {
        let r = run_tumble(outlier);
        common::assert_complete(&r);
        let (lo, hi) = r.sim[1..]
            .iter()
            .map(|s| norm(&s.mag_counts))
            .fold((f64::MAX, 0.0f64), |(lo, hi), n| (lo.min(n), hi.max(n)));
        let scale = r
            .cal
            .iter()
            .rev()
            .find_map(|c| c["scale_counts"].as_f64())
            .expect("a CAL record with scale_counts");
        assert!(
            scale >= lo && scale <= hi && scale != norm(&outlier),
            "{outlier:?}: scale_counts {scale} is not one of the field's ({lo:.0}..{hi:.0})"
        );
        let last = stats_after(&r.track(), sc.duration_s - 40.0, 180.0);
        assert!(
            last.rms <= 0.6 && last.max <= 2.0,
            "{outlier:?}: last 40 s RMS {:.3} max {:.3}",
            last.rms,
            last.max
        );
        common::assert_no_bad_n(&r, "tumble after an outlier");
        let n_end = r
            .att
            .iter()
            .rev()
            .take(100)
            .filter(|p| p.mag_st == "N")
            .count();
        assert_eq!(n_end, 100, "{outlier:?}: not calibrated at the end");
        let cal = r.cal.last().unwrap();
        assert_eq!(cal["state"], "calibrated", "{outlier:?}: {cal}");
    }
}
