//! gpsd's request side: the commands clients send (`?WATCH={...};`,
//! `?POLL;`, `?DEVICES;`, `?VERSION;`, `?DEVICE;`) cut from their byte
//! stream, and the replies gpsd gives, as CRLF-terminated JSON lines.
//!
//! A command ends at `;`, a line end, or (for `?NAME={...}`) the brace that
//! closes its object: python-gps sends `?WATCH={...}\n`, libgps
//! `?WATCH={...};\n`, some scripts nothing at all after the `}`.

use headingd_core::report::Version;
use serde_json::{json, Value};

/// Longest command kept while waiting for its end; longer is dropped.
pub const MAX_COMMAND: usize = 1024;

/// One request.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// `?WATCH;` (report the policy) or `?WATCH={...}` (change it).
    Watch(Option<Value>),
    Poll,
    Devices,
    Version,
    Device,
    /// Anything else, or a `?WATCH=` whose object does not parse.
    Bad(String),
}

/// Cuts commands out of a client's bytes.
#[derive(Debug, Default)]
pub struct Commands {
    buf: Vec<u8>,
}

impl Commands {
    /// Appends `bytes`; returns every command now complete.
    pub fn push(&mut self, bytes: &[u8]) -> Vec<Command> {
        self.buf.extend_from_slice(bytes);
        let mut out = Vec::new();
        loop {
            let start = self
                .buf
                .iter()
                .position(|b| !matches!(b, b';' | b'\r' | b'\n' | b' ' | b'\t'));
            let Some(start) = start else {
                self.buf.clear();
                break;
            };
            self.buf.drain(..start);
            match cut(&self.buf) {
                Some((cmd, used)) => {
                    self.buf.drain(..used);
                    out.push(cmd);
                }
                None => {
                    if self.buf.len() > MAX_COMMAND {
                        self.buf.clear();
                        out.push(Command::Bad("request too long".into()));
                    }
                    break;
                }
            }
        }
        out
    }
}

/// One command at the start of `b` and the bytes it used, or `None` if its
/// end has not arrived.
fn cut(b: &[u8]) -> Option<(Command, usize)> {
    let is_end = |c: u8| matches!(c, b';' | b'\r' | b'\n');
    if b[0] != b'?' {
        let end = b.iter().position(|&c| is_end(c))?;
        let text = String::from_utf8_lossy(&b[..end]).into_owned();
        return Some((Command::Bad(format!("Unrecognized request '{text}'")), end));
    }
    let name_end = b[1..]
        .iter()
        .position(|c| !c.is_ascii_alphabetic())
        .map(|i| i + 1)?;
    let name = String::from_utf8_lossy(&b[1..name_end]).to_ascii_uppercase();
    let (arg, used) = if b[name_end] == b'=' {
        let len = object_len(&b[name_end + 1..])?;
        let text = &b[name_end + 1..name_end + 1 + len];
        (Some(text), name_end + 1 + len)
    } else if is_end(b[name_end]) {
        (None, name_end)
    } else {
        let end = b.iter().position(|&c| is_end(c))?;
        let text = String::from_utf8_lossy(&b[..end]).into_owned();
        return Some((Command::Bad(format!("Unrecognized request '{text}'")), end));
    };
    let cmd = match (name.as_str(), arg) {
        ("WATCH", None) => Command::Watch(None),
        ("WATCH", Some(text)) => match serde_json::from_slice::<Value>(text) {
            Ok(v) if v.is_object() => Command::Watch(Some(v)),
            _ => Command::Bad("Invalid WATCH: not a JSON object".into()),
        },
        ("POLL", _) => Command::Poll,
        ("DEVICES", _) => Command::Devices,
        ("VERSION", _) => Command::Version,
        ("DEVICE", _) => Command::Device,
        (other, _) => Command::Bad(format!("Unrecognized request '{other}'")),
    };
    Some((cmd, used))
}

/// Length of the JSON object at the start of `b` (through its closing
/// brace), or `None` if it has not ended yet. Not an object: up to the
/// next command end, so it is refused as bad JSON.
fn object_len(b: &[u8]) -> Option<usize> {
    if b.first() != Some(&b'{') {
        return b.iter().position(|&c| matches!(c, b';' | b'\r' | b'\n'));
    }
    let (mut depth, mut in_str, mut esc) = (0usize, false, false);
    for (i, &c) in b.iter().enumerate() {
        if in_str {
            match (esc, c) {
                (true, _) => esc = false,
                (false, b'\\') => esc = true,
                (false, b'"') => in_str = false,
                _ => {}
            }
            continue;
        }
        match c {
            b'"' => in_str = true,
            b'{' => depth += 1,
            b'}' => {
                depth -= 1;
                if depth == 0 {
                    return Some(i + 1);
                }
            }
            b'\r' | b'\n' => return Some(i),
            _ => {}
        }
    }
    None
}

/// A client's watch policy.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Policy {
    pub enable: bool,
    pub json: bool,
}

impl Policy {
    /// The policy after `?WATCH=<req>`: fields not given keep their value;
    /// enabling with neither `json` nor `nmea` means JSON, as gpsd does.
    /// NMEA is not served here (that is `output.nmea_tcp`): JSON is.
    pub fn apply(self, req: &Value) -> Policy {
        let flag = |k: &str| req.get(k).and_then(Value::as_bool);
        let enable = flag("enable").unwrap_or(true);
        Policy {
            enable,
            json: flag("json").unwrap_or(self.json || enable),
        }
    }

    /// Whether records stream to the client.
    pub fn streaming(self) -> bool {
        self.enable && self.json
    }
}

/// What the replies say about the device.
#[derive(Clone, Debug, PartialEq)]
pub struct DeviceInfo {
    pub path: String,
    pub bps: u32,
    /// Output period, seconds.
    pub cycle_s: f64,
}

/// `value` as one CRLF-terminated line.
pub fn line(value: &Value) -> Vec<u8> {
    let mut v = serde_json::to_vec(value).unwrap_or_default();
    v.extend_from_slice(b"\r\n");
    v
}

/// A `\n`-terminated line as a `\r\n`-terminated one.
pub fn crlf(l: &[u8]) -> Vec<u8> {
    let body = l.strip_suffix(b"\n").unwrap_or(l);
    let body = body.strip_suffix(b"\r").unwrap_or(body);
    let mut v = Vec::with_capacity(body.len() + 2);
    v.extend_from_slice(body);
    v.extend_from_slice(b"\r\n");
    v
}

pub fn version() -> Vec<u8> {
    crlf(Version::json_line().as_bytes())
}

/// `DEVICE`; `activated` is the time the device was opened, if it is.
pub fn device(d: &DeviceInfo, activated: Option<&str>) -> Value {
    let mut v = json!({
        "class": "DEVICE",
        "path": d.path,
        "driver": "headingd",
        "native": 0,
        "bps": d.bps,
        "parity": "N",
        "stopbits": 1,
        "cycle": d.cycle_s,
    });
    if let Some(t) = activated {
        v["activated"] = json!(t);
        v["flags"] = json!(1);
    }
    v
}

pub fn devices(d: &DeviceInfo, activated: Option<&str>) -> Vec<u8> {
    line(&json!({"class": "DEVICES", "devices": [device(d, activated)]}))
}

pub fn watch(p: Policy) -> Vec<u8> {
    line(&json!({
        "class": "WATCH",
        "enable": p.enable,
        "json": p.json,
        "nmea": false,
        "raw": 0,
        "scaled": false,
        "timing": false,
        "split24": false,
        "pps": false,
    }))
}

/// `POLL`: gpsd's fields (no fix: empty `tpv`, `gst`, `sky`) and the newest
/// `ATT` in `att`.
pub fn poll(time: &str, active: bool, att: Option<Value>) -> Vec<u8> {
    line(&json!({
        "class": "POLL",
        "time": time,
        "active": u32::from(active),
        "tpv": [],
        "gst": [],
        "sky": [],
        "att": att.into_iter().collect::<Vec<_>>(),
    }))
}

pub fn error(message: &str) -> Vec<u8> {
    line(&json!({"class": "ERROR", "message": message}))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_end_at_semicolon_line_end_or_the_closing_brace() {
        let mut c = Commands::default();
        assert_eq!(
            c.push(b"?WATCH={\"enable\":true,\"json\":true};\n?POLL;"),
            vec![
                Command::Watch(Some(json!({"enable": true, "json": true}))),
                Command::Poll
            ]
        );
        // python-gps: newline, no semicolon; split across reads
        assert!(c.push(b"?WATCH={\"enable\":tr").is_empty());
        assert_eq!(
            c.push(b"ue}\n"),
            vec![Command::Watch(Some(json!({"enable": true})))]
        );
        // nothing after the brace at all
        assert_eq!(
            c.push(b"?WATCH={\"x\":\"};{\"}"),
            vec![Command::Watch(Some(json!({"x": "};{"})))]
        );
        assert_eq!(
            c.push(b"?devices;?VERSION;\r\n?DEVICE;"),
            vec![Command::Devices, Command::Version, Command::Device]
        );
        assert!(matches!(&c.push(b"?FOO;")[..], [Command::Bad(m)] if m.contains("FOO")));
        assert!(matches!(&c.push(b"hello\n")[..], [Command::Bad(_)]));
        assert!(matches!(&c.push(b"?WATCH=nope;")[..], [Command::Bad(m)] if m.contains("WATCH")));
        assert!(c.push(b"?POLL").is_empty(), "waits for the end");
        assert_eq!(c.push(b"\n"), vec![Command::Poll]);
        let long = vec![b'{'; MAX_COMMAND + 10];
        let mut c = Commands::default();
        assert!(matches!(
            &c.push(&[b"?WATCH=".as_slice(), &long].concat())[..],
            [Command::Bad(_)]
        ));
        assert!(c.buf.is_empty());
    }

    #[test]
    fn watch_policy_follows_gpsd() {
        let p = Policy::default().apply(&json!({"enable": true, "json": true}));
        assert!(p.streaming());
        let p = Policy::default().apply(&json!({"enable": true}));
        assert!(p.streaming(), "enable alone means JSON");
        assert!(!p.apply(&json!({"enable": false})).streaming());
        assert!(!Policy::default()
            .apply(&json!({"enable": true, "json": false}))
            .streaming());
        assert!(
            Policy::default()
                .apply(&json!({"enable": true, "nmea": true}))
                .streaming(),
            "NMEA is asked for, JSON is what this port serves"
        );
    }

    #[test]
    fn replies_are_crlf_terminated_json() {
        let d = DeviceInfo {
            path: "/dev/imu0".into(),
            bps: 9600,
            cycle_s: 0.1,
        };
        for l in [
            version(),
            devices(&d, Some("2026-01-01T00:00:00.000Z")),
            watch(Policy {
                enable: true,
                json: true,
            }),
            poll(
                "2026-01-01T00:00:00.000Z",
                true,
                Some(json!({"class": "ATT"})),
            ),
            error("x"),
            crlf(b"{\"class\":\"ATT\"}\n"),
        ] {
            assert!(l.ends_with(b"}\r\n"), "{}", String::from_utf8_lossy(&l));
            let v: Value = serde_json::from_slice(&l).unwrap();
            assert!(v["class"].is_string());
        }
        let v: Value = serde_json::from_slice(&devices(&d, None)).unwrap();
        assert_eq!(v["devices"][0]["path"], "/dev/imu0");
        assert!(v["devices"][0].get("activated").is_none());
    }
}
