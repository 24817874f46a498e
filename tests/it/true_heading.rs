//! True heading from the World Magnetic Model: with `[location]` set, the
//! core adds the model's declination for each sample's date; a configured
//! `heading.declination_deg` overrides it; outside the model's years there
//! is no true heading rather than a wrong one.

use headingd_core::geomag::{field_at, Location};
use headingd_core::pipeline::{CoreConfig, Pipeline};
use headingd_core::protocol::Protocol;
use headingd_core::report::Record;
use headingd_core::time::Timestamp;
use headingd_lab::sim::{emit, generate, Scenario};

const HARBIN: Location = Location {
    lat_deg: 45.75,
    lon_deg: 126.63,
    alt_m: 150.0,
};

/// (heading, mheading, time) of every ATT that has both.
fn run(sc: &Scenario, core: CoreConfig) -> Vec<(f64, f64, Timestamp)> {
    let sim = generate(sc, 1);
    let mut p = Pipeline::new(core);
    let mut out = Vec::new();
    for (_, b) in emit::encode_cycles_as(Protocol::Witmotion, sc, &sim, &Default::default()) {
        p.push(&b, Timestamp(0), &mut out);
    }
    out.iter()
        .filter_map(|r| match r {
            Record::Att(a) => Some((a.heading?, a.mheading?, a.time)),
            _ => None,
        })
        .collect()
}

fn diff(a: f64, b: f64) -> f64 {
    headingd_core::geometry::angle_diff_deg(a, b)
}

#[test]
fn heading_is_mheading_plus_the_models_declination_for_the_date() {
    for (y, m) in [(2026, 1), (2029, 6)] {
        let mut sc = Scenario::tumble();
        sc.duration_s = 30.0;
        sc.start = Timestamp::from_civil(y, m, 1, 0, 0, 0, 0).unwrap();
        let core = CoreConfig {
            location: Some(HARBIN),
            ..CoreConfig::default()
        };
        let att = run(&sc, core);
        assert!(att.len() > 100);
        let want = field_at(&HARBIN, sc.start).unwrap().declination_deg;
        assert!((-12.5..-10.5).contains(&want), "Harbin {y}: {want}");
        for (h, mh, t) in &att {
            assert!(t.0 >= sc.start.0);
            assert!(
                (diff(*h, *mh) - want).abs() < 0.002,
                "{y}: {h} - {mh} vs {want}"
            );
        }
    }
}

#[test]
fn a_configured_declination_overrides_the_model() {
    let mut sc = Scenario::tumble();
    sc.duration_s = 20.0;
    let core = CoreConfig {
        location: Some(HARBIN),
        declination_deg: 3.25,
        declination_set: true,
        ..CoreConfig::default()
    };
    for (h, mh, _) in run(&sc, core) {
        assert!((diff(h, mh) - 3.25).abs() < 0.002);
    }
}

#[test]
fn outside_the_models_years_there_is_no_true_heading() {
    let mut sc = Scenario::tumble();
    sc.duration_s = 20.0;
    sc.start = Timestamp::from_civil(2035, 1, 1, 0, 0, 0, 0).unwrap();
    let core = CoreConfig {
        location: Some(HARBIN),
        ..CoreConfig::default()
    };
    assert!(
        run(&sc, core).is_empty(),
        "a true heading from an expired model"
    );
}

/// With neither `heading.declination_deg` nor `[location]`, the daemon's
/// socket serves `mheading` and no `heading` (a magnetic heading is not a
/// true one: at Harbin it would be 11° off), and `CAL` and `STATUS` say
/// why and how to set one; the default configuration file is such a case.
#[test]
fn without_a_declination_heading_is_omitted_and_status_and_cal_say_why() {
    let c = headingd::config::validate::validate(&Default::default()).unwrap();
    assert!(
        !c.core.declination_known(),
        "the defaults know no declination"
    );
    let sc = Scenario::tumble();
    let sim = generate(&sc, 4);
    crate::support::runtime().block_on(async {
        let mut live = crate::support::start(&sc, "nodecl", |c| {
            c.core.declination_set = false;
            c.core.location = None;
        });
        let mut client = crate::support::client(&live.cfg).await;
        let status = client
            .next(std::time::Duration::from_secs(5))
            .await
            .unwrap()
            .unwrap();
        assert_eq!(status["class"], "STATUS");
        let note = status["heading_note"].as_str().expect("STATUS says why");
        assert!(
            note.contains("heading.declination_deg") && note.contains("[location]"),
            "{note}"
        );
        let w = crate::support::feed(&mut live.link, Protocol::Witmotion, &sc, &sim, 0.0);
        let (att, cal) = crate::support::collect(&mut client, 600).await;
        w.finish().unwrap();
        live.daemon.shutdown().await;
        let magnetic = att.iter().filter(|a| a["mheading"].is_number()).count();
        assert!(magnetic > 300, "only {magnetic} ATT with mheading");
        assert!(
            att.iter().all(|a| a.get("heading").is_none()),
            "a magnetic heading served as true"
        );
        assert!(!cal.is_empty());
        for c in &cal {
            assert_eq!(c["heading_note"].as_str(), Some(note), "{c}");
        }
    });
}
