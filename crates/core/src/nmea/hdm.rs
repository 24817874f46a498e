//! `HDM`: heading, magnetic.
//!
//! ```text
//!  $HCHDM,285.2,M*24
//!         │     └ M = magnetic
//!         └ heading, degrees from magnetic north [0, 360)
//! ```

use super::hdt::heading_field;
use super::sentence::sentence;

/// `HDM`, magnetic heading; `None` if it is not finite.
pub fn hdm(talker: &str, mheading_deg: f64) -> Option<String> {
    sentence(talker, "HDM", &[&heading_field(mheading_deg), "M"])
}

#[cfg(test)]
mod tests {
    #[test]
    fn exact_string() {
        assert_eq!(super::hdm("HC", 285.24).unwrap(), "$HCHDM,285.2,M*24\r\n");
    }
}
