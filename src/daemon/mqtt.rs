//! MQTT for fleets (`[output.mqtt]`): `ATT` at most `rate_hz` per second of
//! sample time to `<topic_prefix>/att`, `CAL` and `STATUS` when they change
//! to `<topic_prefix>/cal` and `/status`, retained (a dashboard connecting
//! later gets the newest at once). Payloads are the socket's JSON lines.
//!
//! ```text
//!  tap (the hub's lines) ─► this task: rate gate, outbox (bounded) ─► rumqttc ─► broker
//!                                 ▲ acks, connection state ── event-loop task
//! ```
//! Every message stays in the outbox until the broker acknowledges it
//! (QoS 1, 2) or it is written (QoS 0); a lost connection hands the
//! unacknowledged ones over again after the reconnect, so a broker restart
//! loses nothing while the outbox holds it. A full outbox drops its oldest
//! message (counted). The sensor path never waits: this task reads its own
//! receiver of the tap and skips (counted) if it ever falls behind.

use super::Line;
use crate::config::outputs::MqttOutput;
use headingd_core::time::Timestamp;
use rumqttc::{AsyncClient, Event, EventLoop, MqttOptions, Outgoing, Packet, QoS};
use std::collections::{HashMap, VecDeque};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::{broadcast, mpsc, watch};

/// Messages handed to the client at once, unacknowledged.
const WINDOW: usize = 64;
/// Reconnect delays: first, and the most.
const BACKOFF_MIN: Duration = Duration::from_millis(200);
const BACKOFF_MAX: Duration = Duration::from_secs(5);

/// Counters of the MQTT output.
#[derive(Debug, Default)]
pub struct MqttStats {
    /// Connected to the broker now.
    pub connected: AtomicBool,
    /// Connections made (the first and every reconnect).
    pub connects: AtomicU64,
    /// ATT lines seen from the tap (before the rate gate).
    pub att_seen: AtomicU64,
    /// Messages put in the outbox, and acknowledged by the broker.
    pub queued: AtomicU64,
    pub acked: AtomicU64,
    /// Messages dropped because the outbox was full.
    pub dropped: AtomicU64,
    /// Lines skipped because this task fell behind the tap.
    pub skipped: AtomicU64,
}

impl MqttStats {
    /// Messages waiting in the outbox (queued, not yet acknowledged or dropped).
    pub fn waiting(&self) -> u64 {
        let q = self.queued.load(Ordering::Relaxed);
        q.saturating_sub(self.acked.load(Ordering::Relaxed) + self.dropped.load(Ordering::Relaxed))
    }
}

/// A running MQTT output.
pub struct Mqtt {
    pub stats: Arc<MqttStats>,
    task: tokio::task::JoinHandle<()>,
}

impl Mqtt {
    /// Waits for the task to end (after the stop signal).
    pub async fn join(self) {
        let _ = self.task.await;
    }
}

/// One message to publish.
#[derive(Clone, Debug, PartialEq)]
pub struct Msg {
    pub topic: Arc<str>,
    pub payload: Vec<u8>,
    pub retain: bool,
}

/// The messages not yet acknowledged, oldest first, each with a sequence
/// number; at most `cap`.
#[derive(Debug)]
pub struct Outbox {
    items: VecDeque<(u64, Msg, bool)>,
    cap: usize,
    next_seq: u64,
    /// Sequence number of the next message to hand over on this connection.
    next_hand: u64,
}

impl Outbox {
    pub fn new(cap: usize) -> Outbox {
        Outbox {
            items: VecDeque::new(),
            cap: cap.max(1),
            next_seq: 0,
            next_hand: 0,
        }
    }

    /// Adds `m`; returns how many old ones were dropped to make room.
    pub fn push(&mut self, m: Msg) -> u64 {
        let mut dropped = 0;
        while self.items.len() >= self.cap {
            if let Some((_, _, acked)) = self.items.pop_front() {
                dropped += u64::from(!acked);
            }
        }
        self.items.push_back((self.next_seq, m, false));
        self.next_seq += 1;
        dropped
    }

    /// The next message to hand over on this connection, with its number.
    pub fn next_to_hand(&mut self) -> Option<(u64, &Msg)> {
        let front = self.items.front()?.0;
        self.next_hand = self.next_hand.max(front);
        let i = (self.next_hand - front) as usize;
        let (seq, m, _) = self.items.iter().skip(i).find(|(_, _, acked)| !acked)?;
        Some((*seq, m))
    }

    /// `seq` was handed over.
    pub fn handed(&mut self, seq: u64) {
        self.next_hand = seq + 1;
    }

    /// `seq` is acknowledged; returns whether it was still waiting.
    pub fn ack(&mut self, seq: u64) -> bool {
        let Some(front) = self.items.front().map(|i| i.0) else {
            return false;
        };
        let Some(item) = seq
            .checked_sub(front)
            .and_then(|i| self.items.get_mut(i as usize))
        else {
            return false;
        };
        let was = !item.2;
        item.2 = true;
        while self.items.front().is_some_and(|i| i.2) {
            self.items.pop_front();
        }
        was
    }

    /// The connection is gone: everything unacknowledged is handed over
    /// again on the next one.
    pub fn reset(&mut self) {
        self.next_hand = self.items.front().map_or(self.next_seq, |i| i.0);
    }

    pub fn len(&self) -> usize {
        self.items.iter().filter(|i| !i.2).count()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// At most one ATT per `1 / rate_hz` seconds of sample time.
#[derive(Debug)]
pub struct RateGate {
    period_s: f64,
    last: Option<Timestamp>,
}

impl RateGate {
    pub fn new(rate_hz: f64) -> RateGate {
        RateGate {
            period_s: 1.0 / rate_hz,
            last: None,
        }
    }

    /// Whether a record of time `t` goes out; time going back restarts.
    pub fn admit(&mut self, t: Timestamp) -> bool {
        let due = match self.last {
            None => true,
            Some(l) => t < l || t.secs_since(l) >= self.period_s - 1e-4,
        };
        if due {
            self.last = Some(t);
        }
        due
    }
}

/// Starts publishing to the broker of `cfg` (connecting in the background).
pub fn start(
    cfg: &MqttOutput,
    lines: broadcast::Receiver<Line>,
    stop: watch::Receiver<bool>,
) -> Mqtt {
    let stats = Arc::new(MqttStats::default());
    let mut opts = MqttOptions::new(cfg.client_id.clone(), cfg.host.clone(), cfg.port);
    opts.set_keep_alive(Duration::from_secs(5));
    // the outbox is the session: on a reconnect it hands over again what
    // was not acknowledged, so the broker's session need not survive
    opts.set_clean_session(true);
    opts.set_max_packet_size(1 << 20, 1 << 20);
    opts.set_inflight(WINDOW as u16);
    let (client, eventloop) = AsyncClient::new(opts, WINDOW * 2);
    let (ev_tx, ev_rx) = mpsc::unbounded_channel();
    let driver = tokio::spawn(drive(eventloop, ev_tx, stop.clone()));
    let task = tokio::spawn(run(
        cfg.clone(),
        client,
        lines,
        ev_rx,
        driver,
        stop,
        stats.clone(),
    ));
    tracing::info!(broker = %format!("{}:{}", cfg.host, cfg.port), topic_prefix = %cfg.topic_prefix, "MQTT output starting");
    Mqtt { stats, task }
}

/// What the event loop tells the publishing task.
#[derive(Debug)]
enum Net {
    Connected,
    Lost(String),
    /// A publish was written, with its packet id (0 for QoS 0).
    Written(u16),
    /// The broker acknowledged this packet id.
    Acked(u16),
}

/// Polls the event loop (which reconnects when polled after an error),
/// waiting with backoff between failed attempts.
async fn drive(mut el: EventLoop, tx: mpsc::UnboundedSender<Net>, mut stop: watch::Receiver<bool>) {
    let mut backoff = BACKOFF_MIN;
    loop {
        let ev = tokio::select! {
            _ = stop.changed() => break,
            ev = el.poll() => ev,
        };
        let msg = match ev {
            Ok(Event::Incoming(Packet::ConnAck(_))) => {
                backoff = BACKOFF_MIN;
                Net::Connected
            }
            Ok(Event::Incoming(Packet::PubAck(a))) => Net::Acked(a.pkid),
            Ok(Event::Incoming(Packet::PubComp(a))) => Net::Acked(a.pkid),
            Ok(Event::Outgoing(Outgoing::Publish(pkid))) => Net::Written(pkid),
            Ok(_) => continue,
            Err(e) => {
                let _ = tx.send(Net::Lost(e.to_string()));
                tokio::select! {
                    _ = stop.changed() => break,
                    _ = tokio::time::sleep(backoff) => {}
                }
                backoff = (backoff * 2).min(BACKOFF_MAX);
                continue;
            }
        };
        if tx.send(msg).is_err() {
            break;
        }
    }
}

/// The `class` of a record line (records start with it).
fn class_of(l: &[u8]) -> Option<&str> {
    let rest = l.strip_prefix(b"{\"class\":\"")?;
    let end = rest.iter().position(|&b| b == b'"')?;
    std::str::from_utf8(&rest[..end]).ok()
}

/// The `time` of a record line.
fn time_of(l: &[u8]) -> Option<Timestamp> {
    let s = std::str::from_utf8(l).ok()?;
    let i = s.find("\"time\":\"")? + 8;
    let end = s[i..].find('"')?;
    Timestamp::parse_iso(&s[i..i + end])
}

/// The parts of a CAL that make it a change worth publishing (not its time
/// or counters).
fn cal_key(l: &[u8]) -> Option<String> {
    let v: serde_json::Value = serde_json::from_slice(l).ok()?;
    Some(
        [
            "state",
            "mag_st",
            "stage",
            "disturbance",
            "M",
            "H0",
            "heading_note",
        ]
        .map(|k| v.get(k).map_or(String::new(), |x| x.to_string()))
        .join("|"),
    )
}

struct Publisher {
    cfg: MqttOutput,
    qos: QoS,
    client: AsyncClient,
    outbox: Outbox,
    gate: RateGate,
    topics: [Arc<str>; 3],
    last_cal: Option<String>,
    connected: bool,
    /// Handed over, not yet written: sequence numbers in order.
    handed: VecDeque<u64>,
    /// Written, awaiting the broker's acknowledgement.
    inflight: HashMap<u16, u64>,
    stats: Arc<MqttStats>,
}

async fn run(
    cfg: MqttOutput,
    client: AsyncClient,
    mut lines: broadcast::Receiver<Line>,
    mut net: mpsc::UnboundedReceiver<Net>,
    driver: tokio::task::JoinHandle<()>,
    mut stop: watch::Receiver<bool>,
    stats: Arc<MqttStats>,
) {
    let p = &cfg.topic_prefix;
    let mut pb = Publisher {
        qos: match cfg.qos {
            0 => QoS::AtMostOnce,
            1 => QoS::AtLeastOnce,
            _ => QoS::ExactlyOnce,
        },
        outbox: Outbox::new(cfg.queue),
        gate: RateGate::new(cfg.rate_hz),
        topics: [
            format!("{p}/att").into(),
            format!("{p}/cal").into(),
            format!("{p}/status").into(),
        ],
        last_cal: None,
        connected: false,
        handed: VecDeque::new(),
        inflight: HashMap::new(),
        client,
        cfg,
        stats,
    };
    loop {
        tokio::select! {
            _ = stop.changed() => break,
            r = lines.recv() => match r {
                Ok(l) => pb.line(&l),
                Err(broadcast::error::RecvError::Lagged(n)) => {
                    pb.stats.skipped.fetch_add(n, Ordering::Relaxed);
                }
                Err(broadcast::error::RecvError::Closed) => break,
            },
            ev = net.recv() => match ev {
                Some(ev) => pb.net(ev),
                None => break,
            },
        }
        pb.hand_over();
    }
    let _ = pb.client.try_disconnect();
    let _ = driver.await;
}

impl Publisher {
    fn line(&mut self, l: &[u8]) {
        let body = l.strip_suffix(b"\n").unwrap_or(l);
        let msg = match class_of(body) {
            Some("ATT") => {
                self.stats.att_seen.fetch_add(1, Ordering::Relaxed);
                match time_of(body) {
                    Some(t) if self.gate.admit(t) => (0, false),
                    _ => return,
                }
            }
            Some("CAL") => {
                let key = cal_key(body);
                if key.is_none() || key == self.last_cal {
                    return;
                }
                self.last_cal = key;
                (1, true)
            }
            Some("STATUS") => (2, true),
            _ => return,
        };
        let dropped = self.outbox.push(Msg {
            topic: self.topics[msg.0].clone(),
            payload: body.to_vec(),
            retain: msg.1,
        });
        self.stats.queued.fetch_add(1, Ordering::Relaxed);
        if dropped > 0 {
            self.stats.dropped.fetch_add(dropped, Ordering::Relaxed);
            tracing::debug!(
                dropped,
                queue = self.cfg.queue,
                "MQTT outbox full: oldest messages dropped"
            );
        }
    }

    fn net(&mut self, ev: Net) {
        match ev {
            Net::Connected => {
                self.connected = true;
                self.stats.connected.store(true, Ordering::Relaxed);
                self.stats.connects.fetch_add(1, Ordering::Relaxed);
                tracing::info!(broker = %format!("{}:{}", self.cfg.host, self.cfg.port), waiting = self.outbox.len(), "MQTT connected");
            }
            Net::Lost(why) => {
                if self.connected {
                    tracing::warn!(error = %why, waiting = self.outbox.len(), "MQTT connection lost; reconnecting");
                } else {
                    tracing::debug!(error = %why, "MQTT connect failed; retrying");
                }
                self.connected = false;
                self.stats.connected.store(false, Ordering::Relaxed);
                self.handed.clear();
                self.inflight.clear();
                self.outbox.reset();
            }
            Net::Written(pkid) => {
                let Some(seq) = self.handed.pop_front() else {
                    return;
                };
                if self.qos == QoS::AtMostOnce {
                    self.ack(seq);
                } else {
                    self.inflight.insert(pkid, seq);
                }
            }
            Net::Acked(pkid) => {
                if let Some(seq) = self.inflight.remove(&pkid) {
                    self.ack(seq);
                }
            }
        }
    }

    fn ack(&mut self, seq: u64) {
        if self.outbox.ack(seq) {
            self.stats.acked.fetch_add(1, Ordering::Relaxed);
        }
    }

    /// Hands the next messages to the client while connected, keeping at
    /// most [`WINDOW`] unacknowledged.
    fn hand_over(&mut self) {
        while self.connected && self.handed.len() + self.inflight.len() < WINDOW {
            let Some((seq, m)) = self.outbox.next_to_hand() else {
                break;
            };
            let (topic, payload, retain) = (m.topic.to_string(), m.payload.clone(), m.retain);
            if self
                .client
                .try_publish(topic, self.qos, retain, payload)
                .is_err()
            {
                break;
            }
            self.outbox.handed(seq);
            self.handed.push_back(seq);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn msg(i: u8) -> Msg {
        Msg {
            topic: "t".into(),
            payload: vec![i],
            retain: false,
        }
    }

    #[test]
    fn the_outbox_keeps_what_is_unacknowledged_and_drops_the_oldest_when_full() {
        let mut o = Outbox::new(3);
        for i in 0..3 {
            assert_eq!(o.push(msg(i)), 0);
        }
        let (s0, _) = o.next_to_hand().unwrap();
        o.handed(s0);
        let (s1, m) = o.next_to_hand().unwrap();
        assert_eq!(m.payload, [1]);
        o.handed(s1);
        assert!(o.ack(s1), "acknowledged out of order");
        // the connection drops: 0 and 2 go again, 1 does not
        o.reset();
        let (s, _) = o.next_to_hand().unwrap();
        assert_eq!(s, s0);
        o.handed(s);
        let (s, m) = o.next_to_hand().unwrap();
        assert_eq!(m.payload, [2]);
        o.handed(s);
        assert!(o.next_to_hand().is_none());
        assert!(o.ack(s0));
        assert_eq!(o.len(), 1);
        // full: the oldest unacknowledged goes
        assert_eq!(o.push(msg(3)), 0);
        assert_eq!(o.push(msg(4)), 0);
        assert_eq!(o.push(msg(5)), 1);
        assert_eq!(o.len(), 3);
        assert!(!o.ack(s), "dropped: no longer waiting");
    }

    #[test]
    fn the_rate_gate_counts_sample_time() {
        let mut g = RateGate::new(2.0);
        let kept: Vec<i64> = (0..20)
            .filter(|i| g.admit(Timestamp(i * 100_000)))
            .collect();
        assert_eq!(kept, [0, 5, 10, 15]);
        assert!(g.admit(Timestamp(0)), "time going back restarts");
    }

    #[test]
    fn lines_are_classified_and_timed() {
        let l = br#"{"class":"ATT","device":"d","time":"2026-01-01T00:00:01.500Z","mag_st":"N"}"#;
        assert_eq!(class_of(l), Some("ATT"));
        let t = time_of(l).unwrap();
        assert_eq!(t, Timestamp::from_civil(2026, 1, 1, 0, 0, 1, 500).unwrap());
        let a = br#"{"class":"CAL","time":"x","learned":5,"mag_st":"C","state":"calibrating"}"#;
        let b = br#"{"class":"CAL","time":"y","learned":6,"mag_st":"C","state":"calibrating"}"#;
        assert_eq!(cal_key(a), cal_key(b), "counters alone are no change");
    }
}
