//! The network outputs beyond the Unix socket and NMEA: gpsd's JSON
//! protocol over TCP (`[output] gpsd_tcp`), MQTT (`[output.mqtt]`) and
//! Signal K deltas over UDP (`[output.signalk]`).
//! Each is off unless configured.

use super::raw::RawOutput;
use serde::Deserialize;
use std::net::SocketAddr;

/// `[output.mqtt]` as written.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RawMqtt {
    /// Broker, `mqtt://host:port` (or `tcp://`; port 1883 if absent).
    pub url: String,
    /// Topics are `<topic_prefix>/att`, `/cal`, `/status`.
    pub topic_prefix: String,
    /// 0, 1 or 2.
    pub qos: u8,
    /// Most ATT messages per second of sample time, Hz.
    pub rate_hz: f64,
    /// Messages kept while the broker is unreachable; beyond, the oldest go.
    pub queue: usize,
    /// MQTT client id; absent = "headingd-<host name>".
    pub client_id: Option<String>,
}

impl Default for RawMqtt {
    fn default() -> RawMqtt {
        RawMqtt {
            url: String::new(),
            topic_prefix: "headingd".into(),
            qos: 1,
            rate_hz: 1.0,
            queue: 10_000,
            client_id: None,
        }
    }
}

/// `[output.signalk]` as written.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RawSignalk {
    /// The Signal K server's UDP input, address and port.
    pub udp: String,
    /// `source.label` of every update.
    pub source: String,
    /// Most deltas per second of sample time, Hz.
    pub rate_hz: f64,
}

impl Default for RawSignalk {
    fn default() -> RawSignalk {
        RawSignalk {
            udp: String::new(),
            source: "headingd".into(),
            rate_hz: 10.0,
        }
    }
}

/// The checked `[output.signalk]`.
#[derive(Clone, Debug, PartialEq)]
pub struct SignalkOutput {
    pub udp: SocketAddr,
    pub source: String,
    pub rate_hz: f64,
}

/// The checked `[output.mqtt]`.
#[derive(Clone, Debug, PartialEq)]
pub struct MqttOutput {
    pub host: String,
    pub port: u16,
    pub topic_prefix: String,
    pub qos: u8,
    pub rate_hz: f64,
    pub queue: usize,
    pub client_id: String,
}

/// What the network output keys configure.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NetOutputs {
    /// gpsd's JSON protocol over TCP: the address to listen on.
    pub gpsd_tcp: Option<SocketAddr>,
    pub mqtt: Option<MqttOutput>,
    pub signalk: Option<SignalkOutput>,
}

impl NetOutputs {
    /// Whether any of them is on (they share one in-process feed).
    pub fn any(&self) -> bool {
        self.gpsd_tcp.is_some() || self.mqtt.is_some() || self.signalk.is_some()
    }
}

/// Checks the keys; each problem names its key and goes to `problems`.
pub fn validate(o: &RawOutput, problems: &mut Vec<String>) -> NetOutputs {
    NetOutputs {
        gpsd_tcp: o
            .gpsd_tcp
            .as_deref()
            .and_then(|a| address("output.gpsd_tcp", a, "127.0.0.1:2947", problems)),
        mqtt: o.mqtt.as_ref().and_then(|m| mqtt(m, problems)),
        signalk: o.signalk.as_ref().and_then(|k| signalk(k, problems)),
    }
}

fn signalk(k: &RawSignalk, problems: &mut Vec<String>) -> Option<SignalkOutput> {
    let n = problems.len();
    let udp = address("output.signalk.udp", &k.udp, "127.0.0.1:8375", problems);
    if k.source.is_empty() {
        problems.push("output.signalk.source: must be a label (got \"\")".into());
    }
    if !(k.rate_hz.is_finite() && k.rate_hz > 0.0 && k.rate_hz <= 1000.0) {
        problems.push(format!(
            "output.signalk.rate_hz: must be in (0, 1000] (got {})",
            k.rate_hz
        ));
    }
    (problems.len() == n).then_some(SignalkOutput {
        udp: udp?,
        source: k.source.clone(),
        rate_hz: k.rate_hz,
    })
}

fn mqtt(m: &RawMqtt, problems: &mut Vec<String>) -> Option<MqttOutput> {
    let n = problems.len();
    let broker = broker(&m.url);
    if broker.is_none() {
        problems.push(format!(
            "output.mqtt.url: must be mqtt://host[:port] or tcp://host[:port] (got \"{}\")",
            m.url
        ));
    }
    if m.topic_prefix.is_empty()
        || m.topic_prefix.contains(['+', '#'])
        || m.topic_prefix.ends_with('/')
    {
        problems.push(format!(
            "output.mqtt.topic_prefix: must be a topic without wildcards or a trailing / (got \"{}\")",
            m.topic_prefix
        ));
    }
    if m.qos > 2 {
        problems.push(format!(
            "output.mqtt.qos: must be 0, 1 or 2 (got {})",
            m.qos
        ));
    }
    if !(m.rate_hz.is_finite() && m.rate_hz > 0.0 && m.rate_hz <= 1000.0) {
        problems.push(format!(
            "output.mqtt.rate_hz: must be in (0, 1000] (got {})",
            m.rate_hz
        ));
    }
    if !(1..=1_000_000).contains(&m.queue) {
        problems.push(format!(
            "output.mqtt.queue: must be between 1 and 1000000 (got {})",
            m.queue
        ));
    }
    let (host, port) = broker?;
    (problems.len() == n).then(|| MqttOutput {
        host,
        port,
        topic_prefix: m.topic_prefix.clone(),
        qos: m.qos,
        rate_hz: m.rate_hz,
        queue: m.queue,
        client_id: m
            .client_id
            .clone()
            .unwrap_or_else(|| format!("headingd-{}", crate::sys::host_name())),
    })
}

/// `mqtt://host[:port]` → (host, port).
fn broker(url: &str) -> Option<(String, u16)> {
    let rest = url
        .strip_prefix("mqtt://")
        .or_else(|| url.strip_prefix("tcp://"))?;
    let rest = rest.strip_suffix('/').unwrap_or(rest);
    let (host, port) = if let Some(v6) = rest.strip_prefix('[') {
        let (h, after) = v6.split_once(']')?;
        let port = match after.strip_prefix(':') {
            Some(p) => p.parse().ok()?,
            None if after.is_empty() => 1883,
            None => return None,
        };
        (h.to_string(), port)
    } else {
        match rest.rsplit_once(':') {
            Some((h, p)) => (h.to_string(), p.parse().ok()?),
            None => (rest.to_string(), 1883),
        }
    };
    (!host.is_empty() && !host.contains(['/', '@', '?'])).then_some((host, port))
}

/// `text` as an address and port; a problem naming `key` if it is not one.
fn address(key: &str, text: &str, example: &str, problems: &mut Vec<String>) -> Option<SocketAddr> {
    match text.parse::<SocketAddr>() {
        Ok(a) => Some(a),
        Err(_) => {
            problems.push(format!(
                "{key}: must be an address and port such as \"{example}\" (got \"{text}\")"
            ));
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::{parse, validate::validate};

    #[test]
    fn gpsd_tcp_is_off_by_default_and_a_bad_address_is_named() {
        let c = validate(&Default::default()).unwrap();
        assert_eq!(c.outputs.gpsd_tcp, None);
        let c =
            validate(&parse("[output]\ngpsd_tcp = \"127.0.0.1:2948\"\n", "t").unwrap()).unwrap();
        assert_eq!(c.outputs.gpsd_tcp, Some("127.0.0.1:2948".parse().unwrap()));
        let e = validate(&parse("[output]\ngpsd_tcp = \"localhost\"\n", "t").unwrap()).unwrap_err();
        assert!(e.0.contains("output.gpsd_tcp"), "{e}");
    }

    #[test]
    fn mqtt_keys_are_checked_by_name() {
        let c =
            validate(&parse("[output.mqtt]\nurl = \"mqtt://broker.local:1884\"\n", "t").unwrap())
                .unwrap();
        let m = c.outputs.mqtt.unwrap();
        assert_eq!((m.host.as_str(), m.port, m.qos), ("broker.local", 1884, 1));
        assert_eq!(m.topic_prefix, "headingd");
        assert_eq!(super::broker("tcp://[::1]"), Some(("::1".into(), 1883)));
        assert_eq!(super::broker("mqtts://x"), None);
        let e = validate(
            &parse(
                "[output.mqtt]\nurl = \"http://x\"\nqos = 3\nrate_hz = 0\ntopic_prefix = \"a/#\"\nqueue = 0\n",
                "t",
            )
            .unwrap(),
        )
        .unwrap_err();
        for key in ["url", "qos", "rate_hz", "topic_prefix", "queue"] {
            assert!(e.0.contains(&format!("output.mqtt.{key}")), "{key}: {e}");
        }
        assert!(parse("[output.mqtt]\nurl = \"mqtt://x\"\nretain = 1\n", "t").is_err());
    }
}
