//! One NMEA 0183 sentence on the wire.
//!
//! ```text
//!  $ T T S S S , field , field ... * H H \r \n      (at most 82 characters)
//!    └─ talker + kind + fields ──┘   └ XOR of every character between $ and *
//! ```

/// Longest sentence the standard allows, `$` to LF inclusive.
pub const MAX_LEN: usize = 82;

/// XOR of the bytes between `$` and `*`.
pub fn checksum(body: &str) -> u8 {
    body.bytes().fold(0, |x, b| x ^ b)
}

/// `$` + talker + kind + `,`-joined fields + `*HH\r\n`; `None` if it would
/// exceed [`MAX_LEN`] or a field holds a character the framing reserves.
pub fn sentence(talker: &str, kind: &str, fields: &[&str]) -> Option<String> {
    let mut body = String::with_capacity(MAX_LEN);
    body.push_str(talker);
    body.push_str(kind);
    for f in fields {
        if f.contains(['$', '*', ',', '!', '\r', '\n']) {
            return None;
        }
        body.push(',');
        body.push_str(f);
    }
    let s = format!("${body}*{:02X}\r\n", checksum(&body));
    (s.len() <= MAX_LEN).then_some(s)
}

/// A number with `decimals` places, never `-0.0`.
pub fn num(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn protocol_vectors() {
        assert_eq!(
            sentence("GP", "HDT", &["274.07", "T"]).unwrap(),
            "$GPHDT,274.07,T*03\r\n"
        );
        assert_eq!(
            sentence("HE", "ROT", &["0.0", "A"]).unwrap(),
            "$HEROT,0.0,A*2B\r\n"
        );
    }

    #[test]
    fn too_long_or_reserved_characters_are_refused() {
        let long = "1".repeat(80);
        assert_eq!(sentence("HC", "HDT", &[&long]), None);
        assert_eq!(sentence("HC", "HDT", &["1*2"]), None);
        assert_eq!(sentence("HC", "HDT", &["1,2"]), None);
    }

    #[test]
    fn no_negative_zero() {
        assert_eq!(num(-0.04, 1), "0.0");
        assert_eq!(num(-0.06, 1), "-0.1");
        assert_eq!(num(359.96, 1), "360.0");
    }
}
