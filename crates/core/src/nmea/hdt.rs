//! `HDT`: heading, true.
//!
//! ```text
//!  $HCHDT,274.1,T*29
//!         │     └ T = true
//!         └ heading, degrees from true north [0, 360)
//! ```

use super::sentence::{num, sentence};

/// Heading in [0, 360) with one decimal (359.96 is sent as 0.0).
pub fn heading_field(deg: f64) -> String {
    let h = (deg * 10.0).round() / 10.0;
    num(if h >= 360.0 { h - 360.0 } else { h }, 1)
}

/// `HDT`, true heading; `None` if it is not finite.
pub fn hdt(talker: &str, heading_deg: f64) -> Option<String> {
    sentence(talker, "HDT", &[&heading_field(heading_deg), "T"])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_strings() {
        assert_eq!(hdt("HC", 274.07).unwrap(), "$HCHDT,274.1,T*29\r\n");
        assert_eq!(hdt("HC", 359.97).unwrap(), "$HCHDT,0.0,T*29\r\n");
    }
}
