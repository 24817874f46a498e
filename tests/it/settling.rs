//! `ATT` says `N` only once the heading has settled on a trusted
//! calibration: once measured (1 s) for a field whose heading agrees with the gyro's,
//! later for one whose heading strays from it, while the attitude filter
//! is told of the trust at once (the same headings either way).

use headingd_core::calib::Calibration;
use headingd_core::pipeline::{CoreConfig, Pipeline};
use headingd_core::report::Record;
use headingd_core::sample::Sample;
use headingd_core::time::Timestamp;
use nalgebra::{Matrix3, Rotation3, Vector3};

const RATE_HZ: f64 = 100.0;

/// `mag_st` per ATT over 20 s still, the field's heading swinging by
/// `swing_deg` either way every 0.2 s.
fn letters(swing_deg: f64) -> Vec<u8> {
    let cfg = CoreConfig {
        rate_hz: RATE_HZ,
        ..CoreConfig::default()
    };
    let field = cfg.calibrator.field_strength;
    let mut p = Pipeline::new(cfg);
    p.fix_calibration(Calibration {
        m: Matrix3::identity(),
        h0: Vector3::zeros(),
    });
    let north = Vector3::new(0.45, 0.0, -0.89).normalize() * field;
    let mut out = Vec::new();
    let mut st = Vec::new();
    for i in 0..(20.0 * RATE_HZ) as u64 {
        let mut s = Sample::empty(i, Timestamp::from_secs_f64(i as f64 / RATE_HZ));
        s.module_time = true;
        s.gyro_dps = Some(Vector3::zeros());
        s.accel_g = Some(Vector3::new(0.0, 0.0, 1.0));
        let deg = if (i / 20) % 2 == 0 {
            swing_deg
        } else {
            -swing_deg
        };
        let r = Rotation3::from_axis_angle(&Vector3::z_axis(), deg.to_radians());
        s.mag_raw = Some(r * north);
        p.process(&s, &mut out);
        for r in out.drain(..) {
            if let Record::Att(a) = r {
                st.push(a.mag_st.as_bytes()[0]);
            }
        }
    }
    st
}

#[test]
fn n_comes_at_once_for_a_steady_field_and_after_settling_for_a_straying_one() {
    let steady = letters(0.0);
    assert!(steady.len() > 1000, "{}", steady.len());
    // "C" while the agreement is measured (1 s), then "N" for good
    let first = steady.iter().position(|&c| c == b'N').expect("never N");
    assert!(first <= RATE_HZ as usize + 1, "{first}");
    assert!(steady[first..].iter().all(|&c| c == b'N'));
    let stray = letters(6.0);
    let first_n = stray.iter().position(|&c| c == b'N').expect("never N");
    // 6° RMS: settled once 6 / √(1 + Δt / 1 s) ≤ 1.5°, about 15 s
    assert!(
        first_n as f64 / RATE_HZ > 10.0 && (first_n as f64 / RATE_HZ) < 18.0,
        "{first_n}"
    );
    assert!(stray[first_n..].iter().all(|&c| c == b'N'));
}
