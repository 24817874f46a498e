//! The annotated configuration file that ships is valid and states the
//! defaults the code uses (and sets the state file the service keeps).

use headingd::config::{self, raw::RawConfig};

#[test]
fn shipped_config_parses_and_matches_the_defaults() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/config/headingd.toml"))
            .unwrap();
    let raw = config::parse(&text, "config/headingd.toml").unwrap();
    // the one key it sets beyond the defaults: the service keeps its
    // calibration in the unit's StateDirectory
    let mut want = RawConfig::default();
    want.calibration.state_file = Some("/var/lib/headingd/calibration.json".into());
    assert_eq!(raw, want);
    config::validate::validate(&raw).unwrap();
}
