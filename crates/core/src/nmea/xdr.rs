//! `XDR`: transducer measurements, here pitch and roll.
//!
//! ```text
//!  $IIXDR,A,5.2,D,PTCH,A,-3.1,D,ROLL*74
//!         │ │   │ │    └──────────── the same for roll
//!         │ │   │ └ name
//!         │ │   └ unit: D = degrees
//!         │ └ pitch, bow up positive
//!         └ A = angular displacement
//! ```
//! Roll is starboard (right side) down positive: our convention too.

use super::sentence::{num, sentence};

/// `XDR` with pitch and roll as two angle transducers (`PTCH`, `ROLL`); `None` if either is not finite.
pub fn xdr(talker: &str, pitch_deg: f64, roll_deg: f64) -> Option<String> {
    sentence(
        talker,
        "XDR",
        &[
            "A",
            &num(pitch_deg, 1),
            "D",
            "PTCH",
            "A",
            &num(roll_deg, 1),
            "D",
            "ROLL",
        ],
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn exact_string() {
        assert_eq!(
            super::xdr("II", 5.21, -3.12).unwrap(),
            "$IIXDR,A,5.2,D,PTCH,A,-3.1,D,ROLL*74\r\n"
        );
    }
}
