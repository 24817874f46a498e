//! `HDG`: heading, deviation and variation.
//!
//! ```text
//!  $HCHDG,285.2,,,11.1,W*07
//!         │     │ │ │    └ variation direction, E or W
//!         │     │ │ └ magnetic variation (declination), degrees
//!         │     └─┴ deviation and its direction: empty, the calibration
//!         │         has already removed it
//!         └ magnetic sensor heading, degrees
//! ```
//! Variation is empty when the declination is not known, so a chartplotter
//! applies its own.

use super::hdt::heading_field;
use super::sentence::{num, sentence};

/// `HDG` with deviation empty and the variation (true minus magnetic, degrees east) when known; `None` if the heading is not finite.
pub fn hdg(talker: &str, mheading_deg: f64, variation_deg: Option<f64>) -> Option<String> {
    let h = heading_field(mheading_deg);
    let (var, dir) = match variation_deg {
        Some(v) => (num(v.abs(), 1), if v < 0.0 { "W" } else { "E" }),
        None => (String::new(), ""),
    };
    sentence(talker, "HDG", &[&h, "", "", &var, dir])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_strings() {
        assert_eq!(
            hdg("HC", 285.2, Some(-11.1)).unwrap(),
            "$HCHDG,285.2,,,11.1,W*07\r\n"
        );
        assert_eq!(
            hdg("HC", 10.0, Some(3.5)).unwrap(),
            "$HCHDG,10.0,,,3.5,E*1E\r\n"
        );
        assert_eq!(hdg("HC", 285.2, None).unwrap(), "$HCHDG,285.2,,,,*4F\r\n");
    }
}
