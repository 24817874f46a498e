//! NaN, infinities and absurd values never reach the estimator: 10⁶ samples,
//! most of them corrupt in some way, through the pure core. The estimator's
//! state stays finite, its E stays positive definite once it has data, no
//! record carries a null, and the recursion ends bit-for-bit where a
//! calibrator fed only the good field readings ends.

use headingd::calib::{Calibrator, CalibratorConfig};
use headingd::pipeline::{CoreConfig, Pipeline};
use headingd::sample::Sample;
use headingd::sim::rng::Rng;
use headingd::time::Timestamp;
use nalgebra::{Matrix3, Vector3};

const N: usize = 1_000_000;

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

fn finite_state(c: &Calibrator) -> bool {
    let r = c.rls();
    r.xi.iter().all(|v| v.is_finite()) && r.p.iter().all(|v| v.is_finite())
}

#[test]
fn a_million_mostly_corrupt_samples_leave_the_estimator_as_the_good_ones_alone_would() {
    let m_inv = Matrix3::new(1.1, 0.05, 0.0, 0.05, 0.9, -0.02, 0.0, -0.02, 1.05);
    let h0 = Vector3::new(900.0, -400.0, 300.0);
    let mut rng = Rng::new(42);
    let mut core = Pipeline::new(CoreConfig::default());
    let mut reference = Calibrator::new(CalibratorConfig::default());
    let mut records = Vec::new();
    let mut line = Vec::new();
    let (mut n_good, mut n_bad_mag) = (0u64, 0u64);
    for i in 0..N {
        let time = Timestamp(i as i64 * 10_000);
        let mut s = Sample::empty(i as u64, time);
        let kind = rng.next_u64() % 10;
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
            reference.update(&mag, time);
        } else {
            n_bad_mag += 1;
        }
        core.process(&s, &mut records);
        let c = core.calibrator();
        assert!(finite_state(c), "sample {i}: estimator state not finite");
        if c.counters().learned >= 1000 && i % 97 == 0 {
            let e = c.rls().quadric().a;
            assert!(
                e.cholesky().is_some(),
                "sample {i}: E not positive definite: {e}"
            );
        }
        for r in records.drain(..) {
            line.clear();
            r.write_json(&mut line);
            let text = std::str::from_utf8(&line).unwrap();
            assert!(!text.contains("null") && !text.contains("NaN"), "{text}");
        }
    }
    let c = core.calibrator();
    assert_eq!(c.counters().learned, n_good);
    assert_eq!(
        c.rls().xi,
        reference.rls().xi,
        "bad values reached the recursion"
    );
    assert_eq!(c.rls().p, reference.rls().p);
    assert!(
        n_bad_mag > 200_000 && n_good > 600_000,
        "{n_bad_mag} {n_good}"
    );
    assert!(core.counters().implausible_values > 300_000);
    // and it learned the truth from the good ones
    let cal = c.current().expect("a calibration");
    assert!((cal.h0 - h0).norm() < 5.0, "H0 {}", cal.h0);
}
