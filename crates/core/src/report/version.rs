//! `VERSION`: the first line every client receives, as gpsd sends it.

use serde::Serialize;

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Version {
    pub class: &'static str,
    pub release: &'static str,
    pub rev: &'static str,
    pub proto_major: u32,
    pub proto_minor: u32,
    /// Which daemon this is (gpsd clients ignore unknown fields).
    pub daemon: &'static str,
}

impl Version {
    pub fn current() -> Version {
        Version {
            class: "VERSION",
            release: env!("CARGO_PKG_VERSION"),
            rev: env!("CARGO_PKG_VERSION"),
            proto_major: 3,
            proto_minor: 14,
            daemon: "headingd",
        }
    }

    pub fn json_line() -> String {
        let mut s = serde_json::to_string(&Version::current()).unwrap_or_default();
        s.push('\n');
        s
    }
}
