//! "N" covers the attitude too: with a calibration the daemon trusts from
//! the first sample (a given one, `estimator = "fixed"`), a stream without
//! the module's time is integrated on the host clock's measure of the
//! period, and until that is measured the heading is not vouched for: no
//! `N`. Once measured, `N`. Over a pty at real speed (the host clock is
//! what is measured).

use crate::support;
use headingd_core::calib::EstimatorKind;
use headingd_lab::sim::{generate, Scenario};

#[test]
fn no_n_before_the_host_clock_has_measured_the_period() {
    let mut sc = Scenario::tumble();
    sc.send_time = false;
    sc.duration_s = 3.0;
    let sim = generate(&sc, 1);
    let truth = sc.true_calibration(sc.field_strength()).unwrap();
    support::runtime().block_on(async {
        let mut live = support::start(&sc, "vouch", |c| {
            c.core.calibrator.estimator = EstimatorKind::Fixed;
            c.core.calibrator.prior = Some(truth);
        });
        let mut c = support::client(&live.cfg).await;
        let w = support::feed(
            &mut live.link,
            headingd_core::protocol::Protocol::Witmotion,
            &sc,
            &sim,
            1.0,
        );
        let (att, _) = support::collect(&mut c, sim.len() - 1).await;
        w.finish().unwrap();
        let st: Vec<&str> = att.iter().map(|a| a["mag_st"].as_str().unwrap()).collect();
        // the period is measured over at least a second of reads
        let first_second = (sc.rate_hz * 0.9) as usize;
        assert!(
            st[..first_second].iter().all(|s| *s != "N"),
            "N before the period was measured: {st:?}"
        );
        assert!(
            st[st.len() - 5..].iter().all(|s| *s == "N"),
            "never N once measured: {st:?}"
        );
        live.daemon.shutdown().await;
    });
}
