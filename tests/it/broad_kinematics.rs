//! What the bundled real recordings say of their magnetometer, from the
//! gyro alone (`headingd_lab::broad::kinematics`): the figures the BROAD
//! notes argue from, checked on every machine.

use crate::broad_bundled::bundled;
use headingd_core::pipeline::CoreConfig;
use headingd_lab::broad::kinematics::{gyro_seen, held_share};
use headingd_lab::broad::run::{run_headingd_calibrations, Start};

#[test]
fn the_real_magnetometer_reads_behind_the_gyro_and_is_calibrated() {
    let t = bundled("01_undisturbed_slow_rotation_A_first90s");
    let seen = gyro_seen(&t, 0.035, 20.0).expect("the trial turns");
    // about 3 rows (11 ms at 285.7 Hz) behind, and a reading in three held
    assert!((2.5..4.0).contains(&seen.lag_rows), "{}", seen.lag_rows);
    let held = held_share(&t);
    assert!((0.25..0.33).contains(&held), "{held}");
    // the dataset's calibration left under 1.5 µT (3 % of the field)
    assert!(seen.h0_ut.norm() < 1.5, "{}", seen.h0_ut);
}

#[test]
fn an_attached_magnet_is_seen_by_the_gyro_and_the_cold_start_follows_it() {
    let t = bundled("32_disturbed_attached_magnet_1cm_first115s");
    let seen = gyro_seen(&t, 0.035, 10.0).expect("the trial turns");
    let ends: Vec<usize> = seen.windows.iter().map(|w| w.last_row).collect();
    let (_, served) = run_headingd_calibrations(&t, &CoreConfig::default(), &Start::Cold, &ends);
    let pairs: Vec<_> = seen
        .windows
        .iter()
        .zip(&served)
        .filter_map(|(w, c)| Some((t.t_s[w.last_row], w.h0_ut?, c.as_ref()?.h0)))
        .collect();
    // the magnet rides (tens of µT), then is taken away (under 2 µT)
    let on = pairs.iter().position(|(_, g, _)| g.norm() > 30.0);
    let off = on.and_then(|i| {
        pairs[i..]
            .iter()
            .position(|(_, g, _)| g.norm() < 2.0)
            .map(|j| i + j)
    });
    let (Some(on), Some(off)) = (on, off) else {
        panic!("the magnet neither came nor went: {pairs:?}");
    };
    // while it rides, the cold start re-learns it; once it has gone, the
    // calibration it replaced is back
    let (_, g, c) = pairs[on];
    assert!((g - c).norm() < 2.0, "riding: gyro {g}, calibration {c}");
    let (_, g, c) = pairs[off];
    assert!((g - c).norm() < 2.0, "gone: gyro {g}, calibration {c}");
}
