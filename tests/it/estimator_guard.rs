//! NaN, infinities and absurd values never reach the estimator: 10⁶ samples,
//! most of them corrupt in some way, through the pure core. The estimator's
//! state stays finite, the E of every calibration it publishes is positive
//! definite, no record carries a null, and it ends bit-for-bit where a
//! calibrator fed only the good field readings ends.

use headingd_core::calib::{Calibrator, EstimatorKind};
use headingd_core::pipeline::{CoreConfig, Pipeline};
use headingd_core::rng::Rng;
use headingd_core::sample::Sample;
use headingd_core::time::Timestamp;
use nalgebra::{Matrix3, Vector3};

/// A corrupt number of some kind.
fn bad(rng: &mut Rng) -> f64 {
    match rng.next_u64() % 8 {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => f64::NEG_INFINITY,
        3 => 1e300,
        4 => -1e30,
        5 => 1e-310, // subnormal
        6 => f64::MAX,
        _ => f64::MIN_POSITIVE,
    }
}

/// A good field reading: a distorted sphere plus noise, raw counts.
fn good_mag(rng: &mut Rng, m_inv: &Matrix3<f64>, h0: &Vector3<f64>) -> Vector3<f64> {
    let u = Vector3::new(rng.normal(), rng.normal(), rng.normal());
    let u = u / u.norm().max(1e-9);
    m_inv * (u * 8000.0) + h0 + Vector3::new(rng.normal(), rng.normal(), rng.normal()) * 20.0
}

/// The estimator's whole state has no NaN or infinity (Debug prints every
/// number it holds, those as `NaN` and `inf`).
fn finite_state(c: &Calibrator) -> bool {
    c.snapshot("t", Timestamp(0)).is_none_or(|st| {
        let text = format!("{st:?}");
        !text
            .split(|ch: char| !ch.is_ascii_alphanumeric())
            .any(|w| w == "NaN" || w == "inf")
    })
}

/// The accelerometer reading as the gate passes it on.
fn plausible_accel(a: &Vector3<f64>) -> Option<&Vector3<f64>> {
    a.iter()
        .all(|x| x.is_finite() && x.abs() <= 1000.0)
        .then_some(a)
}

fn run(estimator: EstimatorKind, n: usize) {
    let m_inv = Matrix3::new(1.1, 0.05, 0.0, 0.05, 0.9, -0.02, 0.0, -0.02, 1.05);
    let h0 = Vector3::new(900.0, -400.0, 300.0);
    let mut rng = Rng::new(42);
    let mut core_cfg = CoreConfig::default();
    core_cfg.calibrator.estimator = estimator;
    let mut core = Pipeline::new(core_cfg.clone());
    let mut reference = Calibrator::new(core_cfg.calibrator.clone());
    let mut records = Vec::new();
    let mut line = Vec::new();
    let (mut n_good, mut n_bad_mag) = (0u64, 0u64);
    for i in 0..n {
        let time = Timestamp(i as i64 * 10_000);
        let mut s = Sample::empty(i as u64, time);
        let kind = rng.next_u64() % 10;
        // the motion turns the field through every direction
        let mut mag = good_mag(&mut rng, &m_inv, &h0);
        let mag_is_good = match kind {
            0..=2 => true,
            3 => {
                // one absurd component (a tiny one would be a fine reading)
                let mut v = bad(&mut rng);
                while v.abs() < 1.0 {
                    v = bad(&mut rng);
                }
                mag[(rng.next_u64() % 3) as usize] = v;
                false
            }
            4 => {
                mag = Vector3::new(bad(&mut rng), bad(&mut rng), bad(&mut rng));
                false
            }
            5 => {
                mag = Vector3::zeros();
                false
            }
            _ => true,
        };
        s.mag_raw = Some(mag);
        let mut accel = Vector3::new(0.0, 0.0, 1.0);
        if kind >= 6 {
            accel[(rng.next_u64() % 3) as usize] = bad(&mut rng);
        }
        s.accel_g = Some(accel);
        s.gyro_dps = Some(Vector3::new(
            0.0,
            if kind == 7 { bad(&mut rng) } else { 0.1 },
            0.0,
        ));
        s.temp_c = Some(if kind == 8 { bad(&mut rng) } else { 25.0 });
        if mag_is_good {
            n_good += 1;
            reference.update(&mag, plausible_accel(&accel), time);
        } else {
            n_bad_mag += 1;
        }
        core.process(&s, &mut records);
        let c = core.calibrator();
        if let Some(cal) = c.current() {
            assert!(
                cal.m.iter().chain(cal.h0.iter()).all(|v| v.is_finite()),
                "sample {i}"
            );
            // M = |H| K^(1/2) with K = E / (H0' E H0 - G): E is positive
            // definite exactly when the symmetric M is
            let m = cal.m;
            assert!(
                (m - m.transpose()).norm() <= 1e-9 * m.norm(),
                "sample {i}: M not symmetric"
            );
            assert!(
                m.cholesky().is_some(),
                "sample {i}: E not positive definite: {m}"
            );
        }
        if let Some(r) = c.rls() {
            if c.counters().learned >= 1000 && i % 97 == 0 {
                let e = r.quadric().a;
                assert!(
                    e.cholesky().is_some(),
                    "sample {i}: RLS E not positive definite: {e}"
                );
            }
        }
        if i % 1000 == 0 {
            assert!(finite_state(c), "sample {i}: estimator state not finite");
        }
        for r in records.drain(..) {
            line.clear();
            r.write_json(&mut line);
            let text = std::str::from_utf8(&line).unwrap();
            assert!(!text.contains("null") && !text.contains("NaN"), "{text}");
        }
    }
    let c = core.calibrator();
    assert!(finite_state(c));
    assert!(
        n_bad_mag > n as u64 / 5 && n_good > n as u64 / 2,
        "{n_bad_mag} {n_good}"
    );
    assert!(core.counters().implausible_values > n as u64 / 4);
    // the gate and the calibrator's own check refused every bad reading:
    // the state is exactly that of a calibrator that saw only the good ones
    let end = Timestamp(n as i64 * 10_000);
    let mut got = c.snapshot("t", end).expect("a state");
    let want = reference.snapshot("t", end).expect("a state");
    assert!(
        got.counters.rejected_invalid > 0,
        "NaN and zero fields are counted"
    );
    got.counters.rejected_invalid = want.counters.rejected_invalid;
    assert!(got == want, "bad values reached the estimator");
    // and it learned the truth from the good ones
    let cal = c.current().expect("a calibration");
    assert!((cal.h0 - h0).norm() < 10.0, "H0 {}", cal.h0);
}

#[test]
fn a_million_mostly_corrupt_samples_leave_the_default_estimator_as_the_good_ones_alone_would() {
    run(EstimatorKind::Als, 1_000_000);
}

#[test]
fn the_papers_rls_is_guarded_the_same_way() {
    run(EstimatorKind::Rls, 200_000);
}
