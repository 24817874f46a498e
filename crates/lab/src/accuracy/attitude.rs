//! The attitude benchmark: heading, pitch and roll errors of each attitude
//! mode on the driving scenarios (after a restored calibration, as a car
//! runs), on turning in place (yaw with no lateral force: a tracked vehicle,
//! a robot, a boat swinging, which the car model must recognise as no car)
//! and on the paper's and the tumbling scenarios (which must not get worse
//! than tilt-only).

use super::run::{core_config, run_scenario, run_scenario_with};
use crate::eval::ErrorStats;
use crate::sim::Scenario;
use headingd_core::attitude::Mode;
use headingd_core::calib::EstimatorKind;
use std::fmt::Write;

#[derive(Clone, Debug)]
pub struct AttCase {
    pub label: &'static str,
    pub scenario: Scenario,
    pub before: Option<Scenario>,
    /// Errors are counted from this time on (s).
    pub from_s: f64,
}

pub fn cases() -> Vec<AttCase> {
    vec![
        AttCase {
            label: "drive, restored calibration",
            scenario: Scenario::drive(),
            before: Some(Scenario::aniso()),
            from_s: 0.0,
        },
        AttCase {
            label: "drive with vibration, restored",
            scenario: Scenario::drive_rough(),
            before: Some(Scenario::aniso()),
            from_s: 0.0,
        },
        AttCase {
            label: "turning in place, restored",
            scenario: Scenario::yaw(),
            before: Some(Scenario::aniso()),
            from_s: 0.0,
        },
        AttCase {
            label: "paper (after 40 s)",
            scenario: Scenario::paper(),
            before: None,
            from_s: 40.0,
        },
        AttCase {
            label: "tumble (after 40 s)",
            scenario: Scenario::tumble(),
            before: None,
            from_s: 40.0,
        },
    ]
}

#[derive(Clone, Debug, Default)]
pub struct AttRow {
    pub case: String,
    pub mode: String,
    pub heading: Vec<ErrorStats>,
    pub pitch: Vec<ErrorStats>,
    pub roll: Vec<ErrorStats>,
}

fn stats(errs: &[Option<f64>], t: &[(f64, Option<f64>)], from_s: f64) -> ErrorStats {
    ErrorStats::of(
        errs.iter()
            .zip(t)
            .filter(|(_, p)| p.0 >= from_s)
            .map(|(e, _)| e.unwrap_or(180.0)),
    )
}

pub fn run_all(seeds: u64) -> Vec<AttRow> {
    run_all_timed(seeds, &Timing::default())
}

/// How the simulated module times its readings, and how the filter is
/// told to take them.
#[derive(Clone, Copy, Debug, Default)]
pub struct Timing {
    /// The gyro this many samples late (negative: early).
    pub delay_samples: f64,
    /// Time stamp jitter, σ, s.
    pub jitter_s: f64,
    /// Each reading the mean over its output period.
    pub averaged: bool,
    /// The `vqf` filter's `accel_timing_learn`.
    pub accel_timing_learn: bool,
}

/// [`run_all`] with the module's readings timed as `timing` says in every
/// scenario, the calibrating run before the drives included.
pub fn run_all_timed(seeds: u64, timing: &Timing) -> Vec<AttRow> {
    let Timing {
        delay_samples,
        jitter_s,
        averaged,
        accel_timing_learn,
    } = *timing;
    let mut rows = Vec::new();
    for c in cases() {
        let c = AttCase {
            scenario: c.scenario.with_timing(delay_samples, jitter_s, averaged),
            before: c
                .before
                .map(|b| b.with_timing(delay_samples, jitter_s, averaged)),
            ..c
        };
        for mode in [Mode::Tilt, Mode::Ahrs, Mode::Vqf] {
            let mut row = AttRow {
                case: c.label.to_string(),
                mode: match mode {
                    Mode::Tilt => "tilt (accelerometer only)".into(),
                    Mode::Ahrs => "ahrs (car model)".into(),
                    Mode::Vqf => "vqf (car model)".into(),
                },
                ..AttRow::default()
            };
            for seed in 1..=seeds {
                let st = c.before.as_ref().and_then(|b| {
                    run_scenario(b, seed + 1000, EstimatorKind::Als, Mode::Tilt, None).state
                });
                let mut core = core_config(&c.scenario, EstimatorKind::Als, mode);
                core.attitude.vqf.accel_timing_learn = accel_timing_learn;
                let o = run_scenario_with(&c.scenario, seed, core, st.as_ref());
                let heading: Vec<Option<f64>> = o.track.iter().map(|p| p.1).collect();
                row.heading.push(stats(&heading, &o.track, c.from_s));
                row.pitch.push(stats(&o.pitch_err, &o.track, c.from_s));
                row.roll.push(stats(&o.roll_err, &o.track, c.from_s));
            }
            rows.push(row);
        }
    }
    rows
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

pub fn markdown(rows: &[AttRow], seeds: u64) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "| scenario | attitude | heading RMS | heading max | pitch RMS | roll RMS | pitch/roll max |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|");
    for r in rows {
        let max = |v: &[ErrorStats]| v.iter().map(|e| e.max).fold(0.0, f64::max);
        let _ = writeln!(
            s,
            "| {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {:.2} |",
            r.case,
            r.mode,
            median(r.heading.iter().map(|e| e.rms).collect()),
            max(&r.heading),
            median(r.pitch.iter().map(|e| e.rms).collect()),
            median(r.roll.iter().map(|e| e.rms).collect()),
            max(&r.pitch).max(max(&r.roll)),
        );
    }
    let _ = writeln!(
        s,
        "\nDegrees against the simulator's truth; RMS medians over {seeds} seeds, max over all seeds. The drives start from the calibration an `aniso` run left (the daemon's own, not the true one)."
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vqf_holds_the_tumble_with_the_gyro_half_a_sample_late_at_10_hz() {
        let sc = Scenario::tumble().with_timing(0.5, 0.0, false);
        assert_eq!(sc.rate_hz, 10.0);
        let o = run_scenario(&sc, 1, EstimatorKind::Als, Mode::Vqf, None);
        let heading: Vec<Option<f64>> = o.track.iter().map(|p| p.1).collect();
        let h = stats(&heading, &o.track, 40.0);
        let p = stats(&o.pitch_err, &o.track, 40.0);
        let r = stats(&o.roll_err, &o.track, 40.0);
        // measured 0.04° / 0.01° / 0.02° RMS; tilt alone: 0.26° / 0.01° / 0.01°
        assert!(h.rms < 0.2 && h.max < 1.0, "heading {h:?}");
        assert!(p.rms < 0.1 && r.rms < 0.1, "pitch {p:?} roll {r:?}");
    }

    /// A case of [`cases`] in the default attitude mode with the gyro half
    /// a sample late, from the calibration the case's `before` run left.
    fn default_mode_on(label: &str) -> (ErrorStats, ErrorStats) {
        let c = cases().into_iter().find(|c| c.label == label).unwrap();
        let sc = c.scenario.with_timing(0.5, 0.0, false);
        let st = c.before.as_ref().and_then(|b| {
            let b = b.clone().with_timing(0.5, 0.0, false);
            run_scenario(&b, 1001, EstimatorKind::Als, Mode::Tilt, None).state
        });
        let mode = headingd_core::attitude::AttitudeConfig::default().mode;
        let o = run_scenario(&sc, 1, EstimatorKind::Als, mode, st.as_ref());
        let heading: Vec<Option<f64>> = o.track.iter().map(|p| p.1).collect();
        (
            stats(&heading, &o.track, c.from_s),
            stats(&o.pitch_err, &o.track, c.from_s),
        )
    }

    #[test]
    fn the_default_mode_drives_within_a_degree_with_the_gyro_half_a_sample_late() {
        for label in [
            "drive, restored calibration",
            "drive with vibration, restored",
        ] {
            let (h, p) = default_mode_on(label);
            // measured 0.36° / 1.12° (drive) and 0.41° / 1.44° (vibration)
            assert!(h.rms < 1.0 && h.max < 3.0, "{label}: heading {h:?}");
            assert!(p.rms < 1.0, "{label}: pitch {p:?}");
        }
    }

    #[test]
    fn the_default_mode_turns_in_place_without_reading_it_as_a_car() {
        let (h, p) = default_mode_on("turning in place, restored");
        // measured 0.12° / 0.48°; the car model stands aside
        assert!(h.rms < 1.0 && h.max < 2.0, "heading {h:?}");
        assert!(p.rms < 0.5, "pitch {p:?}");
    }

    #[test]
    fn the_default_mode_is_no_worse_than_tilt_on_the_paper_and_the_tumble() {
        let mode = headingd_core::attitude::AttitudeConfig::default().mode;
        for sc in [Scenario::paper(), Scenario::tumble()] {
            let sc = sc.with_timing(0.5, 0.0, false);
            let (mut worst, mut worst_tilt) = (0.0f64, 0.0f64);
            for seed in 1..=5 {
                let run = |m| {
                    let o = run_scenario(&sc, seed, EstimatorKind::Als, m, None);
                    let heading: Vec<Option<f64>> = o.track.iter().map(|p| p.1).collect();
                    stats(&heading, &o.track, 40.0)
                };
                let (h, t) = (run(mode), run(Mode::Tilt));
                assert!(
                    h.rms <= t.rms,
                    "{} seed {seed}: {h:?} vs tilt {t:?}",
                    sc.name
                );
                worst = worst.max(h.max);
                worst_tilt = worst_tilt.max(t.max);
            }
            // measured: paper 0.45° (tilt 1.10°), tumble 0.13° (tilt 1.17°)
            assert!(
                worst <= worst_tilt,
                "{}: worst {worst:.2}° vs tilt {worst_tilt:.2}°",
                sc.name
            );
        }
    }
}
