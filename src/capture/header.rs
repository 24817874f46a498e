//! The capture header: a magic line, `key: value` lines, a blank line.
//! Unknown keys are kept (and ignored) so later versions can add some.

use headingd_core::time::Timestamp;

pub const MAGIC: &str = "# headingd capture 1\n";
/// Longest header read back; anything longer is not one of ours.
pub const MAX_HEADER: usize = 4096;

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Header {
    pub device: String,
    /// The configured protocol name (`witmotion`, ..., or `auto`).
    pub protocol: String,
    /// The line speed the port was open at, bits/s.
    pub baud: Option<u32>,
    /// The configured output rate, Hz (replay's clock for samples without
    /// module time).
    pub rate_hz: Option<f64>,
    /// Host time when the file was started.
    pub start: Option<Timestamp>,
}

impl Header {
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut s = String::from(MAGIC);
        s.push_str(&format!("device: {}\n", self.device.replace('\n', " ")));
        s.push_str(&format!("protocol: {}\n", self.protocol));
        if let Some(b) = self.baud {
            s.push_str(&format!("baud: {b}\n"));
        }
        if let Some(r) = self.rate_hz {
            s.push_str(&format!("rate_hz: {r}\n"));
        }
        if let Some(t) = self.start {
            s.push_str(&format!("start: {t}\n"));
        }
        s.push('\n');
        s.into_bytes()
    }

    /// Splits a file into its header and its bytes. `None` for the header
    /// when the file does not start with the magic line (raw bytes).
    pub fn split(file: &[u8]) -> (Option<Header>, &[u8]) {
        if !file.starts_with(MAGIC.as_bytes()) {
            return (None, file);
        }
        let window = &file[..file.len().min(MAX_HEADER)];
        let Some(end) = window.windows(2).position(|w| w == b"\n\n") else {
            return (None, file);
        };
        let text = String::from_utf8_lossy(&file[MAGIC.len()..end + 1]);
        let mut h = Header::default();
        for line in text.lines() {
            let Some((k, v)) = line.split_once(": ") else {
                continue;
            };
            match k {
                "device" => h.device = v.to_string(),
                "protocol" => h.protocol = v.to_string(),
                "baud" => h.baud = v.parse().ok(),
                "rate_hz" => h.rate_hz = v.parse().ok().filter(|r: &f64| *r > 0.0 && r.is_finite()),
                "start" => h.start = Timestamp::parse_iso(v),
                _ => {}
            }
        }
        (Some(h), &file[end + 2..])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_raw_files() {
        let h = Header {
            device: "/dev/imu0".into(),
            protocol: "vectornav".into(),
            baud: Some(115_200),
            rate_hz: Some(40.0),
            start: Timestamp::from_civil(2026, 12, 14, 16, 5, 9, 250),
        };
        let mut file = h.to_bytes();
        // data that itself holds blank lines and the magic
        file.extend_from_slice(b"\n\n# headingd capture 1\n\x55\x51");
        let (got, data) = Header::split(&file);
        assert_eq!(got, Some(h));
        assert_eq!(data, b"\n\n# headingd capture 1\n\x55\x51");
        let raw = [0x55u8, 0x51, 0x00];
        assert_eq!(Header::split(&raw), (None, &raw[..]));
        // a magic line with no end of header is data, not a header
        let odd = format!("{MAGIC}device: x");
        assert_eq!(Header::split(odd.as_bytes()).0, None);
    }
}
