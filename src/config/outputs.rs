//! The network outputs beyond the Unix socket and NMEA: gpsd's JSON
//! protocol over TCP (`[output] gpsd_tcp`). Each is off unless configured.

use super::raw::RawOutput;
use std::net::SocketAddr;

/// What the network output keys configure.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NetOutputs {
    /// gpsd's JSON protocol over TCP: the address to listen on.
    pub gpsd_tcp: Option<SocketAddr>,
}

impl NetOutputs {
    /// Whether any of them is on (they share one in-process feed).
    pub fn any(&self) -> bool {
        self.gpsd_tcp.is_some()
    }
}

/// Checks the keys; each problem names its key and goes to `problems`.
pub fn validate(o: &RawOutput, problems: &mut Vec<String>) -> NetOutputs {
    NetOutputs {
        gpsd_tcp: o
            .gpsd_tcp
            .as_deref()
            .and_then(|a| address("output.gpsd_tcp", a, "127.0.0.1:2947", problems)),
    }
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
}
