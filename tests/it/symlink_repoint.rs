//! A silent open device whose path is a symlink pointed elsewhere (as udev
//! does when the module comes back as another /dev/ttyUSBn): the daemon
//! leaves the silent one and reads the device the path names now.

use crate::common::{is_status, next_where, write_cycles};
use headingd::client::Client;
use headingd::daemon::DaemonHandle;
use headingd::harness::{encode_cycles, scenario_config, TempDir};
use headingd_lab::sim::link::PtyLink;
use headingd_lab::sim::{generate, Scenario};
use std::time::Duration;

const T: Duration = Duration::from_secs(10);

/// Points `link` at `target` in one step (a new symlink renamed over it).
fn repoint(link: &std::path::Path, target: &std::path::Path) {
    let tmp = link.with_extension("new");
    std::os::unix::fs::symlink(target, &tmp).unwrap();
    std::fs::rename(&tmp, link).unwrap();
}

#[test]
fn a_silent_device_is_left_when_its_symlink_names_another() {
    crate::support::runtime().block_on(async {
        let sc = Scenario::tumble();
        let sim = generate(&sc, 1);
        let dir = TempDir::new("repoint").unwrap();
        // two modules, each still connected (neither end closes)
        let mut a = PtyLink::open(None).unwrap();
        let mut b = PtyLink::open(None).unwrap();
        let imu = dir.0.join("imu");
        repoint(&imu, a.path());
        let cfg = scenario_config(&sc, &imu, &dir.0);
        let daemon = DaemonHandle::start(cfg.clone()).unwrap();
        let mut c = Client::connect(&cfg.socket).await.unwrap();
        assert_eq!(c.next(T).await.unwrap().unwrap()["class"], "VERSION");
        let cycles = encode_cycles(&sc, &sim[..60], &cfg.core.scales);
        write_cycles(&mut a, &cycles[..20]);
        next_where(
            &mut c,
            "ATT from the first module",
            T,
            |_| {},
            |v| v["class"] == "ATT" && v["time"] == sim[18].time.to_string(),
        )
        .await;
        // the first goes silent, its port still open
        next_where(&mut c, "STATUS stale", T, |_| {}, |v| is_status(v, "stale")).await;
        repoint(&imu, b.path());
        let v = next_where(
            &mut c,
            "the path's new device opened",
            T,
            |_| {},
            |v| is_status(v, "syncing"),
        )
        .await;
        assert!(v["class"] == "STATUS", "{v}");
        write_cycles(&mut b, &cycles[20..60]);
        next_where(
            &mut c,
            "ATT from the second module",
            T,
            |_| {},
            |v| v["class"] == "ATT" && v["time"] == sim[58].time.to_string(),
        )
        .await;
        daemon.shutdown().await;
        drop((a, b));
    });
}
