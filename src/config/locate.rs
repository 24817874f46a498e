//! Where a key is written: turns "key: problem" messages from
//! [`super::validate`] into "file: line N: key: problem", so a range error
//! points at its line just as serde's unknown-key and wrong-type errors do.

use super::ConfigError;
use toml::de::{DeTable, DeValue};

/// The 1-based line of the dotted `key` (e.g. `magnetometer.rls.noise`) in
/// `text`, if it is written there.
pub fn key_line(text: &str, key: &str) -> Option<usize> {
    let root = DeTable::parse(text).ok()?;
    let mut table = root.get_ref();
    let mut parts = key.split('.').peekable();
    while let Some(part) = parts.next() {
        let (k, v) = table.iter().find(|(k, _)| k.get_ref().as_ref() == part)?;
        if parts.peek().is_none() {
            let offset = k.span().start;
            return Some(text[..offset.min(text.len())].matches('\n').count() + 1);
        }
        match v.get_ref() {
            DeValue::Table(t) => table = t,
            _ => return None,
        }
    }
    None
}

/// Prefixes each "key: ..." line of `e` with `origin` and, when the key is
/// written in `text`, its line.
pub fn annotate(e: &ConfigError, text: &str, origin: &str) -> ConfigError {
    let lines: Vec<String> =
        e.0.lines()
            .map(|l| {
                let key = l.split(':').next().unwrap_or("");
                match key_line(text, key) {
                    Some(n) => format!("{origin}: line {n}: {l}"),
                    None => format!("{origin}: {l}"),
                }
            })
            .collect();
    ConfigError(lines.join("\n"))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = "# c\n[device]\nbaud = 9600\n\n[magnetometer.rls]\nnoise = -1\n";

    #[test]
    fn finds_nested_keys_and_nothing_else() {
        assert_eq!(key_line(TEXT, "device.baud"), Some(3));
        assert_eq!(key_line(TEXT, "magnetometer.rls.noise"), Some(6));
        assert_eq!(key_line(TEXT, "device.rate_hz"), None);
        assert_eq!(key_line(TEXT, "output.socket"), None);
    }

    #[test]
    fn annotates_every_line() {
        let e = ConfigError("device.baud: bad\ndevice.rate_hz: bad".into());
        let a = annotate(&e, TEXT, "f.toml");
        assert_eq!(
            a.0,
            "f.toml: line 3: device.baud: bad\nf.toml: device.rate_hz: bad"
        );
    }
}
