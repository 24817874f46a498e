//! `THS`: true heading and status, the sentence that says how far to trust
//! the heading it carries.
//!
//! ```text
//!  $HCTHS,274.1,A*2B
//!         │     └ mode: A autonomous, E estimated, M manual, S simulator, V not valid
//!         └ heading, degrees from true north [0, 360); empty when not valid
//! ```
//! headingd says `A` when the calibration is trusted (`mag_st` "N") and a
//! declination is known; `E` when the field is disturbed (`mag_st` "L" or
//! "P": the magnetometer is set aside and the heading held by the gyro);
//! `V`, with no heading, while calibrating or when no declination is known
//! (the magnetic heading is not a true one). `M` and `S` are never sent:
//! headingd takes no manual input and cannot tell a simulated stream from a
//! module.

use super::hdt::heading_field;
use super::sentence::sentence;

/// The mode indicator of `THS`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Measured: a trusted calibration and a known declination.
    Autonomous,
    /// Dead reckoning: the heading is held by the gyro through a disturbance.
    Estimated,
    /// No valid true heading.
    NotValid,
}

impl Mode {
    /// The letter on the wire.
    pub fn letter(self) -> &'static str {
        match self {
            Mode::Autonomous => "A",
            Mode::Estimated => "E",
            Mode::NotValid => "V",
        }
    }

    /// The mode for a record's `mag_st`, given whether a true heading exists.
    pub fn of(mag_st: &str, true_heading: bool) -> Mode {
        match (mag_st, true_heading) {
            (_, false) => Mode::NotValid,
            ("N", true) => Mode::Autonomous,
            ("L" | "P", true) => Mode::Estimated,
            _ => Mode::NotValid,
        }
    }
}

/// `THS`: the heading is left empty when the mode is not valid.
pub fn ths(talker: &str, heading_deg: Option<f64>, mode: Mode) -> Option<String> {
    let h = match (mode, heading_deg) {
        (Mode::NotValid, _) | (_, None) => String::new(),
        (_, Some(h)) if h.is_finite() => heading_field(h),
        _ => return None,
    };
    let mode = if h.is_empty() { Mode::NotValid } else { mode };
    sentence(talker, "THS", &[&h, mode.letter()])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_strings_and_honest_modes() {
        assert_eq!(
            ths("HC", Some(274.07), Mode::Autonomous).unwrap(),
            "$HCTHS,274.1,A*2B\r\n"
        );
        assert_eq!(
            ths("HC", Some(274.07), Mode::Estimated).unwrap(),
            "$HCTHS,274.1,E*2F\r\n"
        );
        assert_eq!(
            ths("HC", Some(1.0), Mode::NotValid).unwrap(),
            "$HCTHS,,V*12\r\n"
        );
        assert_eq!(
            ths("HC", None, Mode::Autonomous).unwrap(),
            "$HCTHS,,V*12\r\n"
        );
        assert_eq!(ths("HC", Some(f64::NAN), Mode::Autonomous), None);
        assert_eq!(Mode::of("N", true), Mode::Autonomous);
        assert_eq!(Mode::of("P", true), Mode::Estimated);
        assert_eq!(Mode::of("C", true), Mode::NotValid);
        assert_eq!(Mode::of("N", false), Mode::NotValid);
    }
}
