//! The annotated configuration file that ships is valid and states the
//! defaults the code uses.

use headingd::config::{self, raw::RawConfig};

#[test]
fn shipped_config_parses_and_matches_the_defaults() {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/config/headingd.toml"))
            .unwrap();
    let raw = config::parse(&text, "config/headingd.toml").unwrap();
    assert_eq!(raw, RawConfig::default());
    config::validate::validate(&raw).unwrap();
}
