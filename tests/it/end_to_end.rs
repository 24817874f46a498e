//! The whole path on real parts: the simulated module on a pseudo-terminal,
//! the daemon reading the slave end with the serial port code it uses in the
//! field, a client on the Unix socket; records checked against the truth.

use crate::common;

use headingd_lab::eval::{angle_diff_deg, stats_after};
use headingd_lab::sim::Scenario;

#[test]
fn paper_scenario_meets_its_targets_over_the_last_40_s() {
    // The paper's own pipeline: its estimator and accelerometer-only tilt.
    let sc = Scenario::paper();
    let r = common::run_with(&sc, 1, 100.0, |c| {
        c.core.calibrator.estimator = headingd_core::calib::EstimatorKind::Rls;
        c.core.attitude.mode = headingd_core::attitude::Mode::Tilt;
    });
    common::assert_complete(&r);
    let last = stats_after(&r.track(), sc.duration_s - 40.0, 180.0);
    assert_eq!(last.n, 400);
    assert!(last.rms <= 0.7, "last 40 s RMS {:.3}", last.rms);
    assert!(last.max <= 2.0, "last 40 s max {:.3}", last.max);
    // true heading = magnetic + the configured declination
    for p in r.att.iter().filter(|p| p.t_s >= 160.0) {
        let truth = r.sim[p.index].heading_deg;
        let e = angle_diff_deg(p.heading.expect("true heading"), truth);
        assert!(e.abs() <= 2.0, "true heading error {e} at {}", p.t_s);
    }
    // pitch and roll from the accelerometer: exact but for quantisation
    for p in &r.att {
        let s = &r.sim[p.index];
        assert!(
            (p.pitch.unwrap() - s.pitch_deg).abs() < 0.05,
            "pitch at {}",
            p.t_s
        );
        assert!(
            angle_diff_deg(p.roll.unwrap(), s.roll_deg).abs() < 0.05,
            "roll at {}",
            p.t_s
        );
    }
}

#[test]
fn general_case_anisotropic_iron_tumbling() {
    let sc = Scenario::tumble();
    let r = common::run_with(&sc, 1, 100.0, |c| {
        c.core.calibrator.estimator = headingd_core::calib::EstimatorKind::Rls;
        c.core.attitude.mode = headingd_core::attitude::Mode::Tilt;
    });
    common::assert_complete(&r);
    let last = stats_after(&r.track(), sc.duration_s - 40.0, 180.0);
    assert!(last.rms <= 0.4, "last 40 s RMS {:.3}", last.rms);
    assert!(last.max <= 1.5, "last 40 s max {:.3}", last.max);
    // The final estimate is the true model within 0.5 % (M) and 1 mGs (H0).
    let est = r.final_calibration().expect("a calibration");
    let truth = sc.true_calibration(sc.field_strength()).unwrap();
    let m_err = (est.m - truth.m).norm() / truth.m.norm();
    let h0_err = (est.h0 - truth.h0).norm() / sc.counts_per_unit;
    assert!(m_err < 0.005, "M relative error {m_err}");
    assert!(h0_err < 1.0, "H0 error {h0_err} mGs");
}

#[test]
fn no_sample_flagged_n_is_off_by_more_than_2_degrees() {
    for sc in [Scenario::paper(), Scenario::tumble()] {
        let r = common::run(&sc, 2, 0.0);
        common::assert_complete(&r);
        common::assert_no_bad_n(&r, sc.name);
        // the tumble covers the sphere, so the state must get there
        if sc.name == "tumble" {
            assert!(
                r.att.iter().any(|p| p.mag_st == "N"),
                "tumble never calibrated"
            );
        }
    }
}

#[test]
fn no_heading_is_sent_before_a_calibration_exists() {
    let sc = Scenario::paper();
    let r = common::run(&sc, 3, 0.0);
    // the first sample: a single point fits no ellipsoid
    let first = &r.att_json[0];
    assert!(
        first.get("heading").is_none() && first.get("mheading").is_none(),
        "{first}"
    );
    assert!(first.get("pitch").is_some() && first.get("acc_z").is_some());
    assert_eq!(first["mag_st"], "C");
    // no NaN, no null anywhere
    for v in &r.att_json {
        let line = v.to_string();
        assert!(!line.contains("null") && !line.contains("NaN"), "{line}");
    }
}
