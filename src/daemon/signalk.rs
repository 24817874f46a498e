//! Signal K deltas over UDP (`[output.signalk]`), for a Signal K server's
//! own input (a "Signal K" data connection of type UDP): from each `ATT`
//! the rate admits, with `mag_st` "N", radians throughout:
//!
//! | path | from |
//! |---|---|
//! | `navigation.headingMagnetic` | `mheading` |
//! | `navigation.headingTrue` | `heading` (only when a declination is known) |
//! | `navigation.magneticVariation` | `heading - mheading` (likewise) |
//! | `navigation.attitude` `{roll, pitch, yaw}` | `roll`, `pitch`, `yaw` = true heading, else magnetic |
//! | `navigation.rateOfTurn` | `rot` (°/min → rad/s, + to starboard) |
//!
//! Pitch and roll go out while calibrating too (they need no magnetometer);
//! the headings only once the calibration is trusted. Each update carries
//! `source.label` = `output.signalk.source`. The sender reads its own copy
//! of the lines the socket clients get: the sensor path never waits.

use super::mqtt::RateGate;
use super::Line;
use crate::config::outputs::SignalkOutput;
use headingd_core::time::Timestamp;
use serde_json::{json, Value};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use tokio::sync::{broadcast, watch};

/// Counters of the Signal K output.
#[derive(Debug, Default)]
pub struct SignalkStats {
    /// Deltas sent, and sends that failed (nothing listening, network down).
    pub sent: AtomicU64,
    pub failed: AtomicU64,
    /// Lines skipped because this task fell behind the tap.
    pub skipped: AtomicU64,
}

pub struct Signalk {
    pub stats: Arc<SignalkStats>,
    task: tokio::task::JoinHandle<()>,
}

impl Signalk {
    pub async fn join(self) {
        let _ = self.task.await;
    }
}

/// The delta for one ATT record, if it has anything to say.
pub fn delta(att: &Value, source: &str) -> Option<Value> {
    let f = |k: &str| att.get(k).and_then(Value::as_f64);
    let rad = f64::to_radians;
    let trusted = att["mag_st"] == "N";
    let mh = f("mheading").filter(|_| trusted);
    let th = f("heading").filter(|_| trusted);
    let mut values = Vec::new();
    if let Some(h) = mh {
        values.push(json!({"path": "navigation.headingMagnetic", "value": rad(h)}));
    }
    if let Some(h) = th {
        values.push(json!({"path": "navigation.headingTrue", "value": rad(h)}));
        if let Some(m) = mh {
            let var = headingd_core::geometry::angle_diff_deg(h, m);
            values.push(json!({"path": "navigation.magneticVariation", "value": rad(var)}));
        }
    }
    if let (Some(p), Some(r)) = (f("pitch"), f("roll")) {
        let mut a = json!({"roll": rad(r), "pitch": rad(p)});
        if let Some(y) = th.or(mh) {
            a["yaw"] = json!(rad(y));
        }
        values.push(json!({"path": "navigation.attitude", "value": a}));
    }
    if let Some(rot) = f("rot") {
        values.push(json!({"path": "navigation.rateOfTurn", "value": rad(rot / 60.0)}));
    }
    if values.is_empty() {
        return None;
    }
    Some(json!({
        "context": "vessels.self",
        "updates": [{
            "source": {"label": source, "type": "headingd", "src": source},
            "timestamp": att["time"],
            "values": values,
        }]
    }))
}

/// Starts sending to `cfg.udp`; fails if no local socket can be had.
pub fn start(
    cfg: &SignalkOutput,
    mut lines: broadcast::Receiver<Line>,
    mut stop: watch::Receiver<bool>,
) -> std::io::Result<Signalk> {
    let local = if cfg.udp.is_ipv4() {
        "0.0.0.0:0"
    } else {
        "[::]:0"
    };
    let std_sock = std::net::UdpSocket::bind(local)?;
    std_sock.set_nonblocking(true)?;
    let sock = tokio::net::UdpSocket::from_std(std_sock)?;
    let stats = Arc::new(SignalkStats::default());
    let st = stats.clone();
    let cfg = cfg.clone();
    tracing::info!(to = %cfg.udp, source = %cfg.source, "Signal K deltas over UDP");
    let task = tokio::spawn(async move {
        let mut gate = RateGate::new(cfg.rate_hz);
        loop {
            let l = tokio::select! {
                _ = stop.changed() => break,
                r = lines.recv() => match r {
                    Ok(l) => l,
                    Err(broadcast::error::RecvError::Lagged(n)) => {
                        st.skipped.fetch_add(n, Ordering::Relaxed);
                        continue;
                    }
                    Err(broadcast::error::RecvError::Closed) => break,
                },
            };
            if !l.starts_with(b"{\"class\":\"ATT\"") {
                continue;
            }
            let Ok(att) = serde_json::from_slice::<Value>(&l) else {
                continue;
            };
            let t = att["time"].as_str().and_then(Timestamp::parse_iso);
            if !t.is_some_and(|t| gate.admit(t)) {
                continue;
            }
            let Some(d) = delta(&att, &cfg.source) else {
                continue;
            };
            let mut bytes = serde_json::to_vec(&d).unwrap_or_default();
            bytes.push(b'\n');
            match sock.send_to(&bytes, cfg.udp).await {
                Ok(_) => st.sent.fetch_add(1, Ordering::Relaxed),
                Err(_) => st.failed.fetch_add(1, Ordering::Relaxed),
            };
        }
    });
    Ok(Signalk { stats, task })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_trusted_att_becomes_radians_on_signal_k_paths() {
        let att = json!({"class":"ATT","time":"2026-01-01T00:00:00.000Z","mag_st":"N",
            "heading":350.0,"mheading":10.0,"pitch":2.0,"roll":-3.0,"rot":-60.0});
        let d = delta(&att, "headingd").unwrap();
        let u = &d["updates"][0];
        assert_eq!(u["source"]["label"], "headingd");
        let v: std::collections::HashMap<&str, &Value> = u["values"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| (v["path"].as_str().unwrap(), &v["value"]))
            .collect();
        let close = |a: &Value, b: f64| (a.as_f64().unwrap() - b).abs() < 1e-12;
        assert!(close(v["navigation.headingMagnetic"], 10f64.to_radians()));
        assert!(close(v["navigation.headingTrue"], 350f64.to_radians()));
        assert!(close(
            v["navigation.magneticVariation"],
            (-20f64).to_radians()
        ));
        assert!(close(
            &v["navigation.attitude"]["roll"],
            (-3f64).to_radians()
        ));
        assert!(close(&v["navigation.attitude"]["yaw"], 350f64.to_radians()));
        assert!(close(v["navigation.rateOfTurn"], (-1f64).to_radians()));
    }

    #[test]
    fn no_heading_while_calibrating_and_no_true_heading_without_declination() {
        let att =
            json!({"class":"ATT","time":"t","mag_st":"C","mheading":10.0,"pitch":2.0,"roll":-3.0});
        let d = delta(&att, "h").unwrap().to_string();
        assert!(
            !d.contains("navigation.heading") && !d.contains("yaw") && d.contains("attitude"),
            "{d}"
        );
        let att =
            json!({"class":"ATT","time":"t","mag_st":"N","mheading":10.0,"pitch":2.0,"roll":-3.0});
        let d = delta(&att, "h").unwrap().to_string();
        assert!(
            d.contains("headingMagnetic") && !d.contains("headingTrue"),
            "{d}"
        );
        assert!(delta(&json!({"class":"ATT","mag_st":"C"}), "h").is_none());
    }
}
