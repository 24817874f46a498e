//! `STATUS`: what the daemon knows about its device, sent to every client on
//! connect (after `VERSION`) and whenever the device state or its error
//! changes. Clients can tell "no heading because the module is unplugged"
//! from "no heading yet".
//!
//! ```json
//! {"class":"STATUS","device":"/dev/imu0","time":"2026-01-01T00:00:00.000Z","state":"absent","error":"No such file or directory","opens":0}
//! ```

use super::ser_time;
use crate::time::Timestamp;
use serde::Serialize;
use std::sync::Arc;

/// The device's state as clients see it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DeviceState {
    /// The path does not exist or names no device; retried with backoff.
    Absent,
    /// Trying to open it (or it is held by another process: see `error`).
    Opening,
    /// Open; no complete sample yet.
    Syncing,
    /// Samples arriving at the configured rate.
    Streaming,
    /// Open but silent for longer than two output periods plus a margin;
    /// no ATT is sent until samples arrive again.
    Stale,
}

impl DeviceState {
    /// The name on the wire.
    pub fn name(self) -> &'static str {
        match self {
            DeviceState::Absent => "absent",
            DeviceState::Opening => "opening",
            DeviceState::Syncing => "syncing",
            DeviceState::Streaming => "streaming",
            DeviceState::Stale => "stale",
        }
    }
}

/// `STATUS`: the device's state, sent on change and to each new client.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Status {
    /// Always `"STATUS"`.
    pub class: &'static str,
    /// The device path.
    pub device: Arc<str>,
    /// Host time of the change.
    #[serde(serialize_with = "ser_time")]
    pub time: Timestamp,
    /// What the device is doing.
    pub state: DeviceState,
    /// Why the device is not streaming, when there is a reason to give.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Times the device was opened since the daemon started.
    pub opens: u64,
    /// Why `ATT.heading` is omitted, when no declination is known.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub heading_note: Option<&'static str>,
    /// The module's output rate as the host clock measures it, Hz, for a
    /// stream without module time (once measured).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub measured_rate_hz: Option<f64>,
    /// Cycles that never arrived, by the host clock, since the daemon
    /// started (streams without module time, once the rate is measured).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lost_cycles: Option<u64>,
    /// Bytes read from the device since the daemon started.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bytes_read: Option<u64>,
    /// Frames decoded since the daemon started.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frames: Option<u64>,
    /// Bytes the decoder dropped since the daemon started.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dropped_bytes: Option<u64>,
    /// The same, by reason.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dropped: Option<Dropped>,
}

/// Bytes dropped by the decoder, by reason (each byte under one reason).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Dropped {
    /// No frame could start there (not a sync byte): often the wrong baud rate.
    pub bad_header: u64,
    /// A frame start followed by a type this daemon does not know or use.
    pub unknown_type: u64,
    /// A candidate frame whose checksum did not match: line noise.
    pub bad_checksum: u64,
    /// A candidate frame of impossible length.
    pub bad_length: u64,
    /// A checked frame that did not hold what its type says.
    pub malformed: u64,
}

impl Status {
    /// Sets the decoder's counters and the bytes read.
    pub fn set_counters(&mut self, bytes_read: u64, c: &crate::protocol::DecodeCounters) {
        self.bytes_read = Some(bytes_read);
        self.frames = Some(c.frames);
        self.dropped_bytes = Some(c.dropped_bytes());
        self.dropped = Some(Dropped {
            bad_header: c.bad_header,
            unknown_type: c.unknown_type,
            bad_checksum: c.bad_checksum,
            bad_length: c.bad_length,
            malformed: c.malformed,
        });
    }
}

impl Status {
    /// A status with no counters or error.
    pub fn new(device: Arc<str>, time: Timestamp, state: DeviceState) -> Status {
        Status {
            class: "STATUS",
            device,
            time,
            state,
            error: None,
            opens: 0,
            heading_note: None,
            measured_rate_hz: None,
            lost_cycles: None,
            bytes_read: None,
            frames: None,
            dropped_bytes: None,
            dropped: None,
        }
    }

    /// Appends the record and a newline to `out`.
    pub fn write_json(&self, out: &mut Vec<u8>) {
        if serde_json::to_writer(&mut *out, self).is_ok() {
            out.push(b'\n');
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encodes_with_gpsd_style_names_and_omits_what_is_unknown() {
        let mut s = Status::new(Arc::from("/dev/imu0"), Timestamp(0), DeviceState::Absent);
        let mut out = Vec::new();
        s.write_json(&mut out);
        assert_eq!(
            String::from_utf8(out.clone()).unwrap(),
            "{\"class\":\"STATUS\",\"device\":\"/dev/imu0\",\"time\":\"1970-01-01T00:00:00.000Z\",\"state\":\"absent\",\"opens\":0}\n"
        );
        s.error = Some("gone".into());
        s.state = DeviceState::Stale;
        out.clear();
        s.write_json(&mut out);
        let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
        assert_eq!(v["state"], "stale");
        assert_eq!(v["error"], "gone");
        let c = crate::protocol::DecodeCounters {
            frames: 7,
            bad_checksum: 11,
            unknown_type: 3,
            ..Default::default()
        };
        s.set_counters(500, &c);
        out.clear();
        s.write_json(&mut out);
        let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
        assert_eq!(
            (v["bytes_read"].as_u64(), v["frames"].as_u64()),
            (Some(500), Some(7))
        );
        assert_eq!(v["dropped_bytes"], 14);
        assert_eq!(v["dropped"]["bad_checksum"], 11);
        assert_eq!(v["dropped"]["unknown_type"], 3);
        assert_eq!(v["dropped"]["bad_header"], 0);
    }
}
