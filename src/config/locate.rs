//! Where a key is written: turns "key: problem" messages from
//! [`super::validate`] into "file: line N: key: problem", and the parser's
//! wrong-type and unknown-key errors into the same form, so every refused
//! value names its dotted key and its line.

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

/// The dotted key in `table` (below `prefix`) whose key or value holds
/// byte `offset` of the text, the innermost one.
fn key_at(table: &DeTable<'_>, offset: usize, prefix: &str) -> Option<String> {
    table.iter().find_map(|(k, v)| {
        let holds = |r: std::ops::Range<usize>| r.contains(&offset);
        let key = format!("{prefix}{}", k.get_ref());
        // a table's span may be its header only: its keys are searched
        // wherever they are written
        let inner = match v.get_ref() {
            DeValue::Table(t) => key_at(t, offset, &format!("{key}.")),
            _ => None,
        };
        inner.or_else(|| (holds(k.span()) || holds(v.span())).then_some(key))
    })
}

/// A TOML or serde error (a wrong type, an unknown key) as
/// "file: line N: key: problem", like a range error; an error at no key
/// (broken syntax) keeps the parser's own description, with its excerpt.
pub fn describe(e: &toml::de::Error, text: &str, origin: &str) -> String {
    let placed = e.span().and_then(|span| {
        let root = DeTable::parse(text).ok()?;
        let key = key_at(root.get_ref(), span.start, "")?;
        let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
        Some(format!(
            "{origin}: line {line}: {key}: {}",
            e.message().trim_end()
        ))
    });
    placed.unwrap_or_else(|| format!("{origin}: {e}"))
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

    fn described(text: &str) -> String {
        let e = toml::from_str::<super::super::RawConfig>(text).unwrap_err();
        describe(&e, text, "f.toml")
    }

    #[test]
    fn wrong_types_and_unknown_keys_name_their_dotted_key_and_line() {
        assert_eq!(
            described("# c\n[magnetometer]\nfield_strength = \"abc\"\n"),
            "f.toml: line 3: magnetometer.field_strength: invalid type: string \"abc\", expected f64"
        );
        let unknown = described("[magnetometer.rls]\nforgeting = 0.99\n");
        assert!(
            unknown.starts_with("f.toml: line 2: magnetometer.rls.forgeting: unknown field"),
            "{unknown}"
        );
        let table = described("[devise]\nbaud = 9600\n");
        assert!(
            table.starts_with("f.toml: line 1: devise: unknown field"),
            "{table}"
        );
        // broken syntax names no key: the parser's own text, with its excerpt
        let syntax = described("[device\nbaud = 9600\n");
        assert!(
            syntax.starts_with("f.toml: TOML parse error at line 1"),
            "{syntax}"
        );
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
