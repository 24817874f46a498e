//! Module configuration commands: sent only when `[witmotion]` asks for
//! them, as exact bytes, once after each open.
//!
//! ```text
//!  FF AA REG DL DH     write register REG = DH:DL (no checksum, no reply)
//!  FF AA 69 88 B5      unlock (writes are refused without it)
//!  FF AA 00 00 00      save to flash
//! ```
//! A setup is `unlock, writes..., save`, and must finish within about 10 s
//! of the unlock. Registers: 0x02 content (RSW: bit n enables type 0x50+n),
//! 0x03 output rate, 0x04 baud. The baud write is last before the save: the
//! module answers at the new rate from then on.

/// What `[witmotion]` configures; `None` = leave the module's setting alone.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Setup {
    /// Output rate to set, Hz.
    pub rate_hz: Option<f64>,
    /// Baud rate to set.
    pub baud: Option<u32>,
    /// Packet types, by name (see [`CONTENT_NAMES`]).
    pub content: Option<Vec<String>>,
}

/// Unlocks the configuration registers.
pub const UNLOCK: [u8; 5] = [0xFF, 0xAA, 0x69, 0x88, 0xB5];
/// Saves the registers to the module's flash.
pub const SAVE: [u8; 5] = [0xFF, 0xAA, 0x00, 0x00, 0x00];

/// Writes `value` to register `reg`.
pub fn write(reg: u8, value: u16) -> [u8; 5] {
    let [lo, hi] = value.to_le_bytes();
    [0xFF, 0xAA, reg, lo, hi]
}

/// Output rates the register takes, Hz, with their codes.
pub const RATES: &[(f64, u16)] = &[
    (0.2, 0x01),
    (0.5, 0x02),
    (1.0, 0x03),
    (2.0, 0x04),
    (5.0, 0x05),
    (10.0, 0x06),
    (20.0, 0x07),
    (50.0, 0x08),
    (100.0, 0x09),
    (200.0, 0x0B),
];

/// Line speeds the register takes, with their codes.
pub const BAUDS: &[(u32, u16)] = &[
    (4800, 0x01),
    (9600, 0x02),
    (19_200, 0x03),
    (38_400, 0x04),
    (57_600, 0x05),
    (115_200, 0x06),
    (230_400, 0x07),
    (460_800, 0x08),
    (921_600, 0x09),
];

/// Content names: bit n of RSW enables packet type 0x50 + n.
pub const CONTENT_NAMES: &[&str] = &[
    "time",
    "accel",
    "gyro",
    "angle",
    "mag",
    "port",
    "pressure",
    "gps",
    "velocity",
    "quaternion",
    "gps_accuracy",
];

/// The RATE register's code for `hz`; `None` if the module has no such rate.
pub fn rate_code(hz: f64) -> Option<u16> {
    RATES.iter().find(|(r, _)| *r == hz).map(|(_, c)| *c)
}

/// The BAUD register's code for `baud`; `None` if the module has no such rate.
pub fn baud_code(baud: u32) -> Option<u16> {
    BAUDS.iter().find(|(b, _)| *b == baud).map(|(_, c)| *c)
}

/// The RSW word for a list of content names; `Err` names the first unknown.
pub fn content_word(names: &[String]) -> Result<u16, String> {
    names.iter().try_fold(0u16, |w, n| {
        CONTENT_NAMES
            .iter()
            .position(|c| c == n)
            .map(|bit| w | (1 << bit))
            .ok_or_else(|| {
                format!(
                    "unknown content \"{n}\" (one of {})",
                    CONTENT_NAMES.join(", ")
                )
            })
    })
}

impl Setup {
    /// Whether nothing is to be written.
    pub fn is_empty(&self) -> bool {
        self.rate_hz.is_none() && self.baud.is_none() && self.content.is_none()
    }

    /// Checks every value; messages name the key.
    pub fn check(&self) -> Result<(), String> {
        if let Some(r) = self.rate_hz {
            rate_code(r).ok_or_else(|| {
                let all: Vec<String> = RATES.iter().map(|(r, _)| r.to_string()).collect();
                format!(
                    "witmotion.set_rate_hz: must be one of {} (got {r})",
                    all.join(", ")
                )
            })?;
        }
        if let Some(b) = self.baud {
            baud_code(b).ok_or_else(|| {
                let all: Vec<String> = BAUDS.iter().map(|(b, _)| b.to_string()).collect();
                format!(
                    "witmotion.set_baud: must be one of {} (got {b})",
                    all.join(", ")
                )
            })?;
        }
        if let Some(c) = &self.content {
            content_word(c).map_err(|e| format!("witmotion.set_content: {e}"))?;
        }
        Ok(())
    }

    /// The exact commands, in order; empty when nothing is configured.
    pub fn commands(&self) -> Vec<[u8; 5]> {
        if self.is_empty() {
            return Vec::new();
        }
        let mut v = vec![UNLOCK];
        if let Some(w) = self.content.as_deref().and_then(|c| content_word(c).ok()) {
            v.push(write(0x02, w));
        }
        if let Some(c) = self.rate_hz.and_then(rate_code) {
            v.push(write(0x03, c));
        }
        if let Some(c) = self.baud.and_then(baud_code) {
            v.push(write(0x04, c));
        }
        v.push(SAVE);
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_bytes_in_order() {
        let s = Setup {
            rate_hz: Some(10.0),
            baud: Some(115_200),
            content: Some(
                ["time", "accel", "gyro", "angle", "mag"]
                    .map(String::from)
                    .to_vec(),
            ),
        };
        assert_eq!(
            s.commands(),
            vec![
                [0xFF, 0xAA, 0x69, 0x88, 0xB5],
                [0xFF, 0xAA, 0x02, 0x1F, 0x00],
                [0xFF, 0xAA, 0x03, 0x06, 0x00],
                [0xFF, 0xAA, 0x04, 0x06, 0x00],
                [0xFF, 0xAA, 0x00, 0x00, 0x00],
            ]
        );
        // the datasheet's default content, 0x001E: accel, gyro, angle, mag
        let d = Setup {
            content: Some(["accel", "gyro", "angle", "mag"].map(String::from).to_vec()),
            ..Setup::default()
        };
        assert_eq!(d.commands()[1], [0xFF, 0xAA, 0x02, 0x1E, 0x00]);
        assert_eq!(
            Setup {
                content: Some(vec!["quaternion".into()]),
                ..Setup::default()
            }
            .commands()[1],
            [0xFF, 0xAA, 0x02, 0x00, 0x02]
        );
        assert_eq!(write(0x03, 0x0B), [0xFF, 0xAA, 0x03, 0x0B, 0x00]);
    }

    #[test]
    fn nothing_configured_sends_nothing() {
        assert!(Setup::default().commands().is_empty());
    }

    #[test]
    fn bad_values_name_their_key() {
        let bad = |s: Setup| s.check().unwrap_err();
        assert!(bad(Setup {
            rate_hz: Some(7.0),
            ..Setup::default()
        })
        .starts_with("witmotion.set_rate_hz"));
        assert!(bad(Setup {
            baud: Some(1234),
            ..Setup::default()
        })
        .starts_with("witmotion.set_baud"));
        let e = bad(Setup {
            content: Some(vec!["magnet".into()]),
            ..Setup::default()
        });
        assert!(
            e.starts_with("witmotion.set_content") && e.contains("magnet"),
            "{e}"
        );
    }
}
