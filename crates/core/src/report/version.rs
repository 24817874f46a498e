//! `VERSION`: the first line every client receives, as gpsd sends it.

use serde::Serialize;

/// `VERSION`: gpsd's greeting, the first line every client gets.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Version {
    /// Always `"VERSION"`.
    pub class: &'static str,
    /// headingd's version.
    pub release: &'static str,
    /// The revision it was built from.
    pub rev: &'static str,
    /// Protocol major version (gpsd's numbering).
    pub proto_major: u32,
    /// Protocol minor version.
    pub proto_minor: u32,
    /// Which daemon this is (gpsd clients ignore unknown fields).
    pub daemon: &'static str,
}

impl Version {
    /// This build's version.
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

    /// This build's version as one JSON line.
    pub fn json_line() -> String {
        let mut s = serde_json::to_string(&Version::current()).unwrap_or_default();
        s.push('\n');
        s
    }
}
