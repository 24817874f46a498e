//! `headingd align` against the real daemon: a module mounted tilted and
//! turned on a vehicle standing still (the simulator's samples of one
//! moment, repeated, through a pty), the daemon binary serving them,
//! `headingd align --heading-deg` reading its socket and writing the
//! levelling and heading offset into the configuration file (its comments
//! kept), then SIGHUP: the daemon reads the vehicle level and the heading
//! given.

use crate::common::next_where;
use crate::service::{config, Daemon};
use headingd::client::Client;
use headingd::harness::{encode_cycles, TempDir, Writer};
use headingd_core::geometry::angle_diff_deg;
use headingd_lab::sim::link::PtyLink;
use headingd_lab::sim::{generate, Scenario, SimSample};
use nalgebra::Vector3;
use std::time::Duration;

const T: Duration = Duration::from_secs(20);

fn f(v: &serde_json::Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or(f64::NAN)
}

#[test]
fn align_levels_the_module_and_sets_the_heading_the_user_gives() {
    let _quiet = crate::support::counted_process();
    let sc = Scenario::tumble();
    let sim = generate(&sc, 1);
    // a moment where the module is tilted a few degrees both ways
    let k = (0..sim.len())
        .find(|&i| {
            let s = &sim[i];
            (2.0..8.0).contains(&s.pitch_deg.abs()) && (2.0..8.0).contains(&s.roll_deg.abs())
        })
        .expect("a moment tilted 2-8° in pitch and roll");
    let moment = sim[k].clone();
    // the vehicle stands still there: the same readings, no rotation
    let still: Vec<SimSample> = (0..3000)
        .map(|i| SimSample {
            t_s: i as f64 / sc.rate_hz,
            time: sim[0].time.add_secs(i as f64 / sc.rate_hz),
            gyro_dps: Vector3::zeros(),
            ..moment.clone()
        })
        .collect();
    let d = TempDir::new("align").unwrap();
    let mut link = PtyLink::open(Some(&d.0.join("imu0"))).unwrap();
    let cal = sc.true_calibration(sc.field_strength()).unwrap();
    let rows = |m: &nalgebra::Matrix3<f64>| {
        format!(
            "[{}]",
            (0..3)
                .map(|r| format!("[{}, {}, {}]", m[(r, 0)], m[(r, 1)], m[(r, 2)]))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    let cfg = config(
        &d.0,
        link.path(),
        &format!(
            "[heading]\ndeclination_deg = {}\n[magnetometer]\nestimator = \"fixed\"\nfield_strength = {}\n\
             [magnetometer.fixed]\nM = {}\nH0 = [{}, {}, {}]\n",
            sc.declination_deg(),
            sc.field_strength(),
            rows(&cal.m),
            cal.h0.x,
            cal.h0.y,
            cal.h0.z
        ),
    );
    // a comment of the user's that align must keep
    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("[device]\n", "[device]\n# fitted under the dashboard\n");
    std::fs::write(&cfg, text).unwrap();
    let daemon = Daemon::start(&[], &cfg, &[]);
    let cycles = encode_cycles(&sc, &still, &Default::default());
    let w = Writer::start(&mut link, cycles, 5.0).unwrap();
    let want_heading = (moment.heading_deg + 5.0).rem_euclid(360.0);
    let sock = d.0.join("s.sock");
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    let before = rt.block_on(async {
        let mut c = Client::connect(&sock).await.unwrap();
        next_where(
            &mut c,
            "a trusted ATT",
            T,
            |_| {},
            |v| v["class"] == "ATT" && v["mag_st"] == "N",
        )
        .await
    });
    // the daemon sees the module's tilt and the true heading of the moment
    assert!(
        (f(&before, "pitch") - moment.pitch_deg).abs() < 0.5,
        "{before}"
    );
    assert!(
        (f(&before, "roll") - moment.roll_deg).abs() < 0.5,
        "{before}"
    );
    let out = crate::support::command(env!("CARGO_BIN_EXE_headingd"))
        .arg("align")
        .arg("--config")
        .arg(&cfg)
        .arg("--socket")
        .arg(&sock)
        .args(["--seconds", "2", "--wait", "20", "--heading-deg"])
        .arg(format!("{want_heading:.3}"))
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "align: {said}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        said.contains("wrote ") && said.contains("level_roll_deg"),
        "{said}"
    );
    let written = std::fs::read_to_string(&cfg).unwrap();
    assert!(
        written.contains("# fitted under the dashboard"),
        "{written}"
    );
    let raw = headingd::config::parse(&written, "aligned").unwrap();
    let dv = &raw.device;
    assert!(
        (dv.level_roll_deg - moment.roll_deg).abs() < 0.3
            && (dv.level_pitch_deg - moment.pitch_deg).abs() < 0.3,
        "stored roll {} pitch {} for a module at roll {} pitch {}",
        dv.level_roll_deg,
        dv.level_pitch_deg,
        moment.roll_deg,
        moment.pitch_deg
    );
    assert!(
        (dv.heading_offset_deg - 5.0).abs() < 1.5,
        "offset {}",
        dv.heading_offset_deg
    );
    // applied on reload: the vehicle now reads level, at the heading given
    daemon.signal(libc::SIGHUP);
    daemon.wait_log("configuration reloaded");
    let after = rt.block_on(async {
        let mut c = Client::connect(&sock).await.unwrap();
        // past what the old settings produced, a settled trusted record
        let n = std::cell::Cell::new(0);
        next_where(
            &mut c,
            "trusted ATT records after the reload",
            T,
            |_| {},
            |v| {
                if v["class"] == "ATT" && v["mag_st"] == "N" {
                    n.set(n.get() + 1);
                }
                n.get() > 100
            },
        )
        .await
    });
    assert!(
        f(&after, "pitch").abs() < 0.2 && f(&after, "roll").abs() < 0.2,
        "{after}"
    );
    let h = f(&after, "heading");
    assert!(
        angle_diff_deg(h, want_heading).abs() < 0.5,
        "heading {h} after align, {want_heading} given"
    );
    // aligning again changes (almost) nothing: the old levelling is composed
    let again = crate::support::command(env!("CARGO_BIN_EXE_headingd"))
        .arg("align")
        .arg("--config")
        .arg(&cfg)
        .arg("--socket")
        .arg(&sock)
        .args(["--seconds", "1", "--dry-run"])
        .output()
        .unwrap();
    w.finish().unwrap();
    let said = String::from_utf8_lossy(&again.stdout);
    assert!(
        again.status.success() && said.contains("would write"),
        "{said}{}",
        String::from_utf8_lossy(&again.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(&cfg).unwrap(),
        written,
        "--dry-run wrote"
    );
    println!("{said}");
}
