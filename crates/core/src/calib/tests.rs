use super::batch::BatchLs;
use super::rls::RlsSettings;
use super::*;
use crate::calib::spiral;
use nalgebra::Matrix3;

fn distorted(m_inv: &Matrix3<f64>, h0: &Vector3<f64>, field: f64, n: usize) -> Vec<Vector3<f64>> {
    spiral(n).map(|u| m_inv * (u * field) + h0).collect()
}

fn cfg(estimator: EstimatorKind, field: f64) -> CalibratorConfig {
    CalibratorConfig {
        estimator,
        field_strength: field,
        ..CalibratorConfig::default()
    }
}

#[test]
fn recursion_matches_batch_least_squares() {
    let m_inv = Matrix3::new(0.9, 0.04, 0.0, 0.04, 1.1, -0.03, 0.0, -0.03, 0.8);
    let h0 = Vector3::new(120.0, -80.0, 40.0);
    // a little deterministic "noise" so the fit is not exact
    let data: Vec<_> = distorted(&m_inv, &h0, 500.0, 400)
        .into_iter()
        .enumerate()
        .map(|(i, v)| {
            v + Vector3::new(
                (i as f64 * 1.3).sin(),
                (i as f64 * 0.7).cos(),
                (i as f64 * 2.9).sin(),
            )
        })
        .collect();
    let scale = 500.0;
    let settings = RlsSettings::default();
    let mut r = PaperRls::new(settings);
    let mut b = BatchLs::default();
    for v in &data {
        r.update(&(v / scale));
        b.add(&(v / scale));
    }
    let exact = b
        .solve_with_prior(
            &rls::unit_sphere(),
            settings.noise,
            settings.initial_covariance,
        )
        .unwrap();
    let plain = b.solve().unwrap();
    let rel = (r.xi - exact).norm() / exact.norm();
    assert!(rel < 1e-7, "recursion vs batch-with-prior: {rel:e}");
    let rel = (r.xi - plain).norm() / plain.norm();
    assert!(rel < 1e-3, "recursion vs plain batch: {rel:e}");
}

#[test]
fn noise_free_data_give_back_the_true_model() {
    let m = Matrix3::new(1.25, 0.02, 0.0, 0.02, 1.2, 0.01, 0.0, 0.01, 1.3);
    let m_inv = m.try_inverse().unwrap();
    let h0 = Vector3::new(1000.0, 1000.0, 1000.0);
    for est in [EstimatorKind::Rls, EstimatorKind::Als] {
        let mut c = Calibrator::new(cfg(est, 557.3));
        for (i, v) in distorted(&m_inv, &h0, 557.3, 2000).iter().enumerate() {
            c.update(v, None, Timestamp(i as i64 * 100_000));
        }
        let cal = c.current().unwrap();
        // RLS: exact but for its weak prior toward the unit sphere
        assert!(
            (cal.h0 - h0).norm() / h0.norm() < 1e-4,
            "{est:?} {}",
            cal.h0
        );
        assert!((cal.m - m).norm() / m.norm() < 2e-4, "{est:?} {}", cal.m);
        let q = c.quality();
        assert_eq!(q.coverage, 1.0);
        assert!(q.residual_pct.unwrap() < 0.05, "{:?}", q.residual_pct);
        assert_eq!(c.status(), MagStatus::Normal, "{est:?}");
    }
}

#[test]
fn staged_estimator_promotes_to_the_model_the_data_need() {
    let cases = [
        (Matrix3::identity() * 0.8, Stage::Sphere),
        (
            Matrix3::from_diagonal(&Vector3::new(0.9, 1.1, 1.0)),
            Stage::Diagonal,
        ),
        (
            Matrix3::new(0.95, 0.05, -0.04, 0.05, 1.05, 0.04, -0.04, 0.04, 1.0),
            Stage::Full,
        ),
    ];
    for (m_inv, want) in cases {
        let mut c = Calibrator::new(cfg(EstimatorKind::Als, 1.0));
        c.cfg.noise_counts = Some(0.0);
        for (i, v) in distorted(&m_inv, &Vector3::new(40.0, -30.0, 20.0), 500.0, 3000)
            .iter()
            .enumerate()
        {
            c.update(v, None, Timestamp(i as i64 * 100_000));
        }
        assert_eq!(c.quality().stage, Some(want), "{m_inv}");
    }
}

#[test]
fn bad_readings_are_refused_and_counted() {
    let mut c = Calibrator::new(CalibratorConfig::default());
    assert_eq!(
        c.update(&Vector3::new(f64::NAN, 1.0, 1.0), None, Timestamp(0)),
        None
    );
    assert_eq!(c.update(&Vector3::zeros(), None, Timestamp(0)), None);
    assert_eq!(c.counters().rejected_invalid, 2);
    assert_eq!(c.counters().learned, 0);
    assert_eq!(c.scale_counts(), None);
}

#[test]
fn one_bad_first_reading_neither_sets_the_scale_nor_is_learned() {
    let m_inv = Matrix3::new(0.95, 0.05, -0.04, 0.05, 1.05, 0.04, -0.04, 0.04, 1.0);
    let h0 = Vector3::new(40.0, -30.0, 20.0);
    // a slow turn through every direction: consecutive readings agree
    let data: Vec<_> = (0..3000)
        .map(|i| {
            let t = i as f64 * 0.01;
            let u = Vector3::new(
                t.cos() * (0.3 * t).cos(),
                t.sin() * (0.3 * t).cos(),
                (0.3 * t).sin(),
            );
            m_inv * (u * 500.0) + h0
        })
        .collect();
    let run = |first: Option<Vector3<f64>>| {
        let mut c = Calibrator::new(cfg(EstimatorKind::Als, 1.0));
        let mut t = 0;
        for v in first.iter().chain(&data) {
            c.update(v, None, Timestamp(t));
            t += 100_000;
        }
        c
    };
    let clean = run(None);
    for bad in [Vector3::new(5000.0, 0.0, 0.0), Vector3::new(2.0, 0.0, 0.0)] {
        let c = run(Some(bad));
        let scale = c.scale_counts().unwrap();
        assert!(
            (scale - data[0].norm()).abs() < 1e-9,
            "{bad}: scale {scale}, the first good reading's is {}",
            data[0].norm()
        );
        assert_eq!(c.counters().rejected_magnitude, 1, "{bad}");
        assert_eq!(c.counters().learned, clean.counters().learned, "{bad}");
        assert_eq!(c.status(), clean.status(), "{bad}");
        let (a, b) = (c.current().unwrap(), clean.current().unwrap());
        assert!(
            (a.h0 - b.h0).norm() < 1e-3 * b.h0.norm(),
            "{bad}: H0 {} vs {}",
            a.h0,
            b.h0
        );
    }
}

#[test]
fn a_circle_alone_never_counts_as_calibrated() {
    for est in [EstimatorKind::Rls, EstimatorKind::Als] {
        let mut c = Calibrator::new(cfg(est, 1.0));
        for i in 0..3000 {
            let a = (i as f64 * 3.0).to_radians();
            let v = Vector3::new(300.0 * a.cos() + 50.0, 300.0 * a.sin(), -400.0);
            c.update(&v, Some(&Vector3::z()), Timestamp(i * 100_000));
            assert_eq!(c.status(), MagStatus::Calibrating, "{est:?} at {i}");
        }
    }
}

#[test]
fn a_snapshot_restores_to_the_same_behaviour() {
    let m_inv = Matrix3::new(0.95, 0.05, -0.04, 0.05, 1.05, 0.04, -0.04, 0.04, 1.0);
    let data = distorted(&m_inv, &Vector3::new(400.0, -300.0, 200.0), 5000.0, 3000);
    for est in [EstimatorKind::Rls, EstimatorKind::Als] {
        let mut a = Calibrator::new(cfg(est, 1.0));
        for (i, v) in data[..2000].iter().enumerate() {
            a.update(v, Some(&Vector3::z()), Timestamp(i as i64 * 100_000));
        }
        let st = a.snapshot("dev", Timestamp(0)).unwrap();
        // through the file format and back
        let text = serde_json::to_string(&st).unwrap();
        let st: state::CalState = serde_json::from_str(&text).unwrap();
        let mut b = Calibrator::new(cfg(est, 1.0));
        b.restore(&st).unwrap();
        assert_eq!(b.current(), a.current(), "{est:?}");
        assert_eq!(b.counters(), a.counters());
        for (i, v) in data[2000..].iter().enumerate() {
            let t = Timestamp((2000 + i) as i64 * 100_000);
            assert_eq!(
                a.update(v, Some(&Vector3::z()), t),
                b.update(v, Some(&Vector3::z()), t),
                "{est:?} at {i}"
            );
        }
        assert_eq!(b.current(), a.current());
    }
}

#[test]
fn a_snapshot_of_another_estimator_or_format_is_refused() {
    let mut a = Calibrator::new(cfg(EstimatorKind::Rls, 1.0));
    // two readings that agree: the scale is known, so there is a state
    a.update(&Vector3::new(1.0, 2.0, 3.0), None, Timestamp(0));
    a.update(&Vector3::new(1.0, 2.1, 3.0), None, Timestamp(100_000));
    let mut st = a.snapshot("dev", Timestamp(0)).unwrap();
    let mut b = Calibrator::new(cfg(EstimatorKind::Als, 1.0));
    assert!(b.restore(&st).unwrap_err().contains("rls"));
    st.format = 99;
    let mut c = Calibrator::new(cfg(EstimatorKind::Rls, 1.0));
    assert!(c.restore(&st).unwrap_err().contains("99"));
    assert!(c.current().is_none());
}

/// Samples within a small cap of directions (the module hardly turning),
/// one per second of sample time, with a little deterministic noise.
fn feed_cap(c: &mut Calibrator, h0: &Vector3<f64>, field: f64, seconds: usize) {
    let mut t = Timestamp::from_secs_f64(1000.0);
    for i in 0..seconds * 10 {
        let a = (i as f64 * 0.05).sin() * 0.15;
        let b = (i as f64 * 0.031).cos() * 0.15;
        let u = Vector3::new(a, b, 1.0).normalize();
        let n = Vector3::new((i as f64 * 1.7).sin(), (i as f64 * 2.3).cos(), 0.0) * 0.002;
        c.update(&((u + n) * field + h0), Some(&Vector3::z()), t);
        t = t.add_secs(0.1);
    }
}

#[test]
fn a_small_cap_of_directions_serves_no_wild_offset() {
    // already calibrated counts seen from a small cap: no correction stays
    let mut c = Calibrator::new(cfg(EstimatorKind::Als, 1.0));
    feed_cap(&mut c, &Vector3::zeros(), 4400.0, 120);
    // (a fit may replace the stand-in only where it predicts new samples
    // better: never with an offset the cap cannot show)
    let cur = c.current().expect("a calibration is served");
    assert!(cur.h0.norm() < 0.01 * 4400.0, "offset served: {}", cur.h0);
    assert_ne!(c.status(), MagStatus::Normal);
    // and a configured prior is what is served instead
    let prior = Calibration {
        m: Matrix3::identity() * (1.0 / 4400.0),
        h0: Vector3::new(30.0, -20.0, 10.0),
    };
    let mut c = Calibrator::new(CalibratorConfig {
        prior: Some(prior),
        ..cfg(EstimatorKind::Als, 1.0)
    });
    feed_cap(&mut c, &prior.h0, 4400.0, 120);
    let cur = c.current().unwrap();
    assert!((cur.h0 - prior.h0).norm() < 0.01 * 4400.0, "{}", cur.h0);
}

#[test]
fn implausible_offsets_and_shapes_are_no_calibration() {
    let field = 1.0;
    let good = Calibration {
        m: Matrix3::identity() * 0.01,
        h0: Vector3::new(50.0, 0.0, 0.0),
    };
    assert!(plausible(&good, field));
    // an offset of twice the field
    let far = Calibration {
        h0: Vector3::new(200.0, 0.0, 0.0),
        ..good
    };
    assert!(!plausible(&far, field));
    // one axis four times another
    let flat = Calibration {
        m: Matrix3::from_diagonal(&Vector3::new(0.01, 0.01, 0.0025)),
        ..good
    };
    assert!(!plausible(&flat, field));
}

#[test]
fn fixed_serves_the_given_calibration_and_watches_the_field_from_the_start() {
    let given = Calibration {
        m: Matrix3::identity() * (1.0 / 500.0),
        h0: Vector3::new(100.0, -50.0, 20.0),
    };
    let mut c = Calibrator::new(CalibratorConfig {
        prior: Some(given),
        ..cfg(EstimatorKind::Fixed, 1.0)
    });
    let mut t = Timestamp::from_secs_f64(1000.0);
    for u in spiral(50) {
        let body = c.update(&(u * 500.0 + given.h0), None, t).unwrap();
        assert!((body - u).norm() < 1e-9);
        t = t.add_secs(1.0);
    }
    assert_eq!(c.status(), MagStatus::Normal);
    assert_eq!(c.counters().learned, 0);
    assert_eq!(c.current(), Some(&given));
    // a field 40 % stronger is a disturbance at once
    c.update(&(Vector3::z() * 700.0 + given.h0), None, t);
    assert_eq!(c.status(), MagStatus::High);
}

/// Raw readings over every direction (a tumble), 10 per second from
/// `t0_s`, with the hard iron `h0`, and a little deterministic dither.
fn tumble(h0: &Vector3<f64>, t0_s: f64, n: usize) -> Vec<(Vector3<f64>, Timestamp)> {
    spiral(n)
        .enumerate()
        .map(|(i, u)| {
            let k = i as f64;
            let d = Vector3::new((k * 1.3).sin(), (k * 0.7).cos(), (k * 2.9).sin());
            let t = Timestamp(((t0_s + k * 0.1) * 1e6) as i64);
            (u * 500.0 + h0 + d, t)
        })
        .collect()
}

fn relearning_calibrator() -> (Calibrator, Calibration) {
    let mut c = Calibrator::new(CalibratorConfig {
        noise_counts: Some(1.0),
        ..cfg(EstimatorKind::Als, 1.0)
    });
    for (v, t) in tumble(&Vector3::new(120.0, -80.0, 40.0), 0.0, 600) {
        c.update(&v, None, t);
    }
    assert_eq!(c.status(), MagStatus::Normal, "{:?}", c.quality());
    let old = *c.current().unwrap();
    (c, old)
}

#[test]
fn a_lasting_change_of_hard_iron_is_flagged_then_relearned() {
    let (mut c, old) = relearning_calibrator();
    let h0 = Vector3::new(370.0, -280.0, 140.0);
    let mut flagged = 0;
    let mut old_kept_s: f64 = 0.0;
    let probes: Vec<_> = spiral(20).map(|u| u * 500.0 + h0).collect();
    for (v, t) in tumble(&h0, 60.0, 900) {
        c.update(&v, None, t);
        flagged += usize::from(matches!(c.status(), MagStatus::Low | MagStatus::High));
        let cur = c.current().unwrap();
        if c.counters().relearned == 0 && cur.max_direction_change_deg(&old, &probes) < 1.0 {
            // kept until the next sample at least
            old_kept_s = t.as_secs_f64() + 0.1 - 60.0;
        }
    }
    // flagged first, the old calibration kept while the change might go away
    assert!(flagged >= 50, "{flagged} samples flagged");
    assert!(
        old_kept_s >= relearn::MIN_LASTING_S - 1e-6,
        "old kept {old_kept_s:.1} s"
    );
    // then learned: the new field fits, the old one is remembered
    assert_eq!(c.counters().relearned, 1);
    let prev = c.previous().unwrap();
    assert!((prev.h0 - old.h0).norm() < 0.1, "{prev:?} vs {old:?}");
    let cal = c.current().unwrap();
    for (v, _) in tumble(&h0, 0.0, 50) {
        let r = cal.apply(&v).norm();
        assert!((r - 1.0).abs() < 0.01, "|B| = {r}");
    }
}

#[test]
fn a_relearnt_calibration_is_provisional_and_the_old_comes_back_with_the_old_field() {
    let (mut c, old) = relearning_calibrator();
    let h0 = Vector3::new(370.0, -280.0, 140.0);
    // a magnet fixed near the module for 60 s: learned, but still flagged
    let mut after_relearn = Vec::new();
    for (v, t) in tumble(&h0, 60.0, 600) {
        c.update(&v, None, t);
        if c.counters().relearned == 1 {
            after_relearn.push((c.status(), c.status_in_use(), c.provisional_s(t)));
        }
    }
    assert_eq!(c.counters().relearned, 1);
    assert!(
        after_relearn.len() > 100,
        "relearnt after {} samples",
        600 - after_relearn.len()
    );
    // (the sample the new fit was made at was judged before it)
    for (st, in_use, prov) in &after_relearn[1..] {
        // the field is not the vehicle's, though the new fit explains it
        assert!(matches!(st, MagStatus::Low | MagStatus::High), "{st:?}");
        assert!(
            !matches!(in_use, MagStatus::Low | MagStatus::High),
            "{in_use:?}"
        );
        assert!(prov.is_some());
    }
    // the provisional calibration is the magnet's ...
    let cal = *c.current().unwrap();
    assert!((cal.apply(&(Vector3::x() * 500.0 + h0)).norm() - 1.0).abs() < 0.01);
    // ... and what is saved is the kept one
    let saved = c.snapshot("/dev/imu0", Timestamp(120_000_000)).unwrap();
    let saved_h0 = saved.calibration.unwrap().to_calibration().h0;
    assert!(
        (saved_h0 - old.h0).norm() < 0.1,
        "{saved_h0:?} vs {:?}",
        old.h0
    );
    // the magnet taken away: the kept calibration comes back within seconds
    let mut back_after = None;
    for (i, (v, t)) in tumble(&old.h0, 120.0, 300).into_iter().enumerate() {
        c.update(&v, None, t);
        if back_after.is_none() && c.provisional_s(t).is_none() {
            back_after = Some(i as f64 * 0.1);
        }
    }
    let back_after = back_after.expect("the kept calibration never came back");
    assert!(back_after <= 5.0, "came back after {back_after:.1} s");
    assert_eq!(c.counters().relearned, 1, "not learned again");
    assert_eq!(c.status(), MagStatus::Normal);
    let moved = c.current().unwrap().max_direction_change_deg(
        &old,
        &spiral(20).map(|u| u * 500.0 + old.h0).collect::<Vec<_>>(),
    );
    assert!(moved < 1.0, "calibration turned {moved:.2}°");
}

#[test]
fn a_relearnt_calibration_is_accepted_once_the_change_has_lasted() {
    let mut c = Calibrator::new(CalibratorConfig {
        noise_counts: Some(1.0),
        relearn_keep_s: 30.0,
        ..cfg(EstimatorKind::Als, 1.0)
    });
    for (v, t) in tumble(&Vector3::new(120.0, -80.0, 40.0), 0.0, 600) {
        c.update(&v, None, t);
    }
    let h0 = Vector3::new(370.0, -280.0, 140.0);
    let mut accepted = None;
    for (v, t) in tumble(&h0, 60.0, 1200) {
        c.update(&v, None, t);
        if c.counters().relearned == 1 && accepted.is_none() && c.provisional_s(t).is_none() {
            accepted = Some(t);
        }
    }
    assert!(accepted.is_some(), "never accepted");
    assert_eq!(c.status(), MagStatus::Normal);
    // the new field is the calibration's now: the old one is not kept
    let saved = c.snapshot("/dev/imu0", Timestamp(200_000_000)).unwrap();
    let saved_h0 = saved.calibration.unwrap().to_calibration().h0;
    assert!((saved_h0 - h0).norm() < 5.0, "{saved_h0:?}");
}

#[test]
fn a_passing_change_is_flagged_and_not_learned() {
    let (mut c, old) = relearning_calibrator();
    let mut flagged = 0;
    // five seconds with a magnet near, then gone
    for (v, t) in tumble(&Vector3::new(370.0, -280.0, 140.0), 60.0, 50) {
        c.update(&v, None, t);
        flagged += usize::from(matches!(c.status(), MagStatus::Low | MagStatus::High));
    }
    for (v, t) in tumble(&Vector3::new(120.0, -80.0, 40.0), 65.0, 400) {
        c.update(&v, None, t);
    }
    assert!(flagged >= 25, "{flagged} samples flagged");
    assert_eq!(c.counters().relearned, 0);
    assert!(!c.relearning());
    let moved = c.current().unwrap().max_direction_change_deg(
        &old,
        &[Vector3::new(500.0, 0.0, 0.0) + Vector3::new(120.0, -80.0, 40.0)],
    );
    assert!(moved < 1.0, "calibration turned {moved:.2}°");
}

#[test]
fn normal_needs_a_converged_fit_and_the_misfit_within_the_bound() {
    let c = CalibratorConfig::default();
    assert_eq!(c.n_bound_deg, 3.0);
    // the misfit a real sensor shows (2σ = 2.4°) within the bound
    assert!(trusted_als(Some(1.2), Some(0.4), &c, false));
    // a fit still spread more than 1° (95 %) is not converged
    assert!(!trusted_als(Some(1.2), Some(0.6), &c, false));
    // once trusted, kept until half as much again over the limits
    assert!(trusted_als(Some(1.2), Some(0.6), &c, true));
    assert!(!trusted_als(Some(2.3), Some(0.4), &c, true));
    assert!(!trusted_als(None, None, &c, true));
}

/// A module lying still at 100 Hz (the gyro says so when `gyro`), its
/// raw field `rest` for 3 s, then `rest + magnet` for 1 s.
fn magnet_brought_to_a_still_module(
    gyro: bool,
    magnet: Vector3<f64>,
) -> (Calibrator, Vec<MagStatus>) {
    let mut c = Calibrator::new(cfg(EstimatorKind::Als, 1.0));
    let rest = Vector3::new(180.0, 40.0, -410.0);
    let up = Vector3::z();
    let mut after = Vec::new();
    for i in 0..400 {
        if gyro {
            c.turned(&Vector3::new(0.0, 0.0, 0.001));
        }
        let raw = if i < 300 { rest } else { rest + magnet };
        c.update(&raw, Some(&up), Timestamp(i * 10_000));
        if i >= 300 {
            after.push(c.status());
        }
    }
    (c, after)
}

#[test]
fn a_magnet_brought_to_a_still_module_is_flagged_before_any_fit() {
    // 30 % stronger: flagged at once, nothing learned from it
    let (c, after) = magnet_brought_to_a_still_module(true, Vector3::new(40.0, 10.0, -100.0));
    assert!(after.iter().all(|s| *s == MagStatus::High), "{after:?}");
    assert!(c.counters().rejected_disturbance >= 100);
    assert!(c.relearning(), "the change is learned on the side");
    // the same magnitude, the direction turned by 25° with the gyro still
    let (_, after) = magnet_brought_to_a_still_module(true, Vector3::new(190.0, 0.0, 80.0));
    assert!(
        after
            .iter()
            .all(|s| matches!(s, MagStatus::Low | MagStatus::High)),
        "{after:?}"
    );
    // without a gyro nothing says the module did not turn
    let (c, after) = magnet_brought_to_a_still_module(false, Vector3::new(40.0, 10.0, -100.0));
    assert!(
        after.iter().all(|s| *s == MagStatus::Calibrating),
        "{after:?}"
    );
    assert_eq!(c.counters().rejected_disturbance, 0);
}

/// A tumble of a module whose raw field is `h0` off an already calibrated
/// one, its accelerometer turned with it (a field dipping 60°).
fn tumble_with_up(h0: &Vector3<f64>) -> Calibrator {
    tumble_with_up_serving(h0, true)
}

fn tumble_with_up_serving(h0: &Vector3<f64>, serve_fits: bool) -> Calibrator {
    let mut c = Calibrator::new(CalibratorConfig {
        noise_counts: Some(1.0),
        serve_fits,
        ..cfg(EstimatorKind::Als, 500.0)
    });
    let dip = 60f64.to_radians();
    let earth = Vector3::new(0.0, dip.cos(), -dip.sin());
    for (v, t) in tumble(h0, 0.0, 900) {
        let body = (v - h0).normalize();
        let r = nalgebra::Rotation3::rotation_between(&earth, &body)
            .unwrap_or_else(nalgebra::Rotation3::identity);
        c.update(&v, Some(&(r * Vector3::z())), t);
    }
    c
}

#[test]
fn an_already_calibrated_module_is_served_uncorrected_and_trusted() {
    // the fits predict the field no better than no correction does, and
    // turn the heading by less than their own bound: nothing is changed
    let c = tumble_with_up(&Vector3::zeros());
    let cal = c.current().unwrap();
    assert_eq!(cal.h0, Vector3::zeros());
    assert!((cal.m - Matrix3::identity()).norm() < 0.01, "{cal:?}");
    assert!(c.determined());
    // the stand-in is kept: nothing changes under the heading
    assert!(c.confirmed_stand_in);
    assert_eq!(c.status(), MagStatus::Normal, "{:?}", c.quality());
    assert!(!c.replaced_poor_stand_in());
}

#[test]
fn a_small_hard_iron_is_still_fitted_and_not_left_uncorrected() {
    // 4 % of the field: the fit predicts it clearly better
    let h0 = Vector3::new(12.0, -14.0, 8.0);
    let c = tumble_with_up(&h0);
    let cal = c.current().unwrap();
    assert!((cal.h0 - h0).norm() < 2.0, "{cal:?}");
    assert!(!c.confirmed_stand_in);
    assert_eq!(c.status(), MagStatus::Normal, "{:?}", c.quality());
}

#[test]
fn a_calibrator_told_not_to_serve_fits_keeps_no_correction() {
    // the same 4 % hard iron: learned and judged, never served
    let h0 = Vector3::new(12.0, -14.0, 8.0);
    let c = tumble_with_up_serving(&h0, false);
    let cal = c.current().unwrap();
    assert_eq!(cal.h0, Vector3::zeros());
    assert!(
        (cal.m - Matrix3::identity() * cal.m[(0, 0)]).norm() < 1e-12,
        "{cal:?}"
    );
    assert!(!c.determined());
    assert_eq!(c.status(), MagStatus::Calibrating);
    assert!(c.counters().learned > 100, "{:?}", c.counters());
}

#[test]
fn a_small_lasting_change_unflagged_withdraws_trust_and_is_learnt_again() {
    let (mut c, old) = relearning_calibrator();
    // 6 % of the field: under the disturbance test's margin
    let h0 = Vector3::new(120.0, -80.0, 40.0) + Vector3::new(25.0, -20.0, 10.0);
    let probes: Vec<_> = spiral(20).map(|u| u * 500.0 + h0).collect();
    // how far a calibration is from explaining the new field (relative)
    let off = |cal: &Calibration| {
        probes
            .iter()
            .map(|p| (cal.apply(p).norm() - 1.0).abs())
            .fold(0.0, f64::max)
    };
    assert!(off(&old) > 0.04, "{}", off(&old));
    let (mut flagged, mut stale_normal, mut learnt_at) = (0, 0, None);
    for (v, t) in tumble(&h0, 60.0, 1500) {
        c.update(&v, None, t);
        flagged += usize::from(matches!(c.status(), MagStatus::Low | MagStatus::High));
        let cal = c.current().unwrap();
        if c.status() == MagStatus::Normal && off(cal) > 0.02 {
            stale_normal += 1;
        }
        if learnt_at.is_none() && off(cal) < 0.01 {
            learnt_at = Some(t.as_secs_f64() - 60.0);
        }
    }
    assert_eq!(flagged, 0);
    assert_eq!(c.counters().stale_restarts, 1);
    assert_eq!(c.counters().relearned, 0);
    // "N" with the old calibration only until the test has seen the spread
    assert!(
        stale_normal <= 30,
        "{stale_normal} samples N with the old calibration"
    );
    let learnt_at = learnt_at.expect("learnt again");
    // the change must have lasted stale::LASTING_S, then a fit of the new
    // samples replaces the calibration
    assert!(
        learnt_at < stale::LASTING_S + 60.0,
        "learnt again after {learnt_at:.1} s"
    );
    assert_eq!(c.status(), MagStatus::Normal);
}

#[test]
fn the_staleness_test_turned_off_leaves_a_small_change_to_the_fit() {
    let mut c = Calibrator::new(CalibratorConfig {
        noise_counts: Some(1.0),
        stale_factor: 0.0,
        ..cfg(EstimatorKind::Als, 1.0)
    });
    for (v, t) in tumble(&Vector3::new(120.0, -80.0, 40.0), 0.0, 600) {
        c.update(&v, None, t);
    }
    let h0 = Vector3::new(145.0, -100.0, 50.0);
    for (v, t) in tumble(&h0, 60.0, 900) {
        c.update(&v, None, t);
    }
    assert_eq!(c.counters().stale_restarts, 0);
}

#[test]
fn a_passing_change_too_small_to_flag_leaves_the_calibration_as_it_was() {
    let (mut c, old) = relearning_calibrator();
    let h0 = Vector3::new(120.0, -80.0, 40.0);
    // 40 s of a field 6 % stronger (a bridge, a tunnel), then the field again
    let mut t0 = 60.0;
    for (v, t) in tumble(&h0, t0, 400) {
        c.update(&((v - h0) * 1.06 + h0), None, t);
    }
    t0 += 40.0;
    let mut at_end = Vec::new();
    for (v, t) in tumble(&h0, t0, 1500) {
        c.update(&v, None, t);
        if t.as_secs_f64() > t0 + 140.0 {
            at_end.push(c.status());
        }
    }
    // the calibration is the one learnt before it (nothing of the change
    // learnt), and trusted again
    let cal = c.current().unwrap();
    let probes: Vec<_> = spiral(20).map(|u| u * 500.0 + h0).collect();
    assert!(
        cal.max_direction_change_deg(&old, &probes) < 0.5,
        "{cal:?} vs {old:?}"
    );
    assert!(
        at_end.len() > 50 && at_end.iter().all(|s| *s == MagStatus::Normal),
        "{at_end:?} {:?}",
        c.counters()
    );
}

#[test]
fn while_learning_again_the_state_saved_is_what_the_calibration_in_use_was_learnt_from() {
    let (mut c, _) = relearning_calibrator();
    let before = match c.snapshot("d", Timestamp(0)).unwrap().engine {
        state::EngineState::Als(a) => a.moments.weight,
        _ => panic!("als"),
    };
    let h0 = Vector3::new(145.0, -100.0, 50.0);
    let mut saved = None;
    for (v, t) in tumble(&h0, 60.0, 1500) {
        c.update(&v, None, t);
        if c.counters().stale_restarts == 1 && c.learning_afresh() {
            saved = c.snapshot("d", t);
            break;
        }
    }
    let saved = saved.expect("learning started again");
    // the estimator kept aside, not the fresh one (nothing learnt while stale)
    let state::EngineState::Als(a) = saved.engine else {
        panic!("als")
    };
    assert!(
        a.moments.weight >= before,
        "{} < {before}",
        a.moments.weight
    );
    assert!(!saved.trusted);
}
