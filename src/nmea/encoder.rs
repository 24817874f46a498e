//! From ATT records to NMEA bursts: what may be said, and how often.
//!
//! Reads the ATT line every client gets (so NMEA says exactly what the
//! JSON stream says), and per burst, in this order: `HDT` (true heading:
//! `mag_st` "N" and the declination known), `HDM` and `HDG` (`mag_st` "N"),
//! `ROT` (a gyro reading), `XDR` (pitch and roll). Rate-limited by *sample*
//! time, so a replayed or fast-fed stream gives the same sentences: bursts
//! keep a schedule of one per `1 / rate_hz`; a sample up to a tenth of a
//! period early or up to a period late takes its slot (host-time jitter
//! loses nothing), so the average never exceeds the rate. A gap, or time
//! that goes backwards (a new module clock), restarts the schedule.

use super::{hdg::hdg, hdm::hdm, hdt::hdt, rot, xdr::xdr, NmeaOutput, TALKER, XDR_TALKER};
use crate::time::Timestamp;
use nalgebra::Vector3;
use serde::Deserialize;

/// The ATT fields NMEA uses.
#[derive(Clone, Debug, Default, Deserialize, PartialEq)]
pub struct AttView {
    pub class: String,
    pub time: String,
    pub heading: Option<f64>,
    pub mheading: Option<f64>,
    pub mag_st: Option<String>,
    pub pitch: Option<f64>,
    pub roll: Option<f64>,
    pub acc_x: Option<f64>,
    pub acc_y: Option<f64>,
    pub acc_z: Option<f64>,
    pub gyro_x: Option<f64>,
    pub gyro_y: Option<f64>,
    pub gyro_z: Option<f64>,
}

fn v3(x: Option<f64>, y: Option<f64>, z: Option<f64>) -> Option<Vector3<f64>> {
    Some(Vector3::new(x?, y?, z?))
}

#[derive(Clone, Debug)]
pub struct Encoder {
    period_us: i64,
    next_due: Option<i64>,
    declination_known: bool,
}

impl Encoder {
    pub fn new(cfg: &NmeaOutput) -> Encoder {
        Encoder {
            period_us: (1e6 / cfg.rate_hz).round().max(1.0) as i64,
            next_due: None,
            declination_known: cfg.declination_known,
        }
    }

    /// The burst for one JSON line, if it is an ATT record and a burst is due.
    pub fn on_line(&mut self, json: &[u8]) -> Option<String> {
        // cheap filter before parsing: only ATT lines matter
        if !json.starts_with(b"{\"class\":\"ATT\"") {
            return None;
        }
        let att: AttView = serde_json::from_slice(json).ok()?;
        self.on_att(&att)
    }

    pub fn on_att(&mut self, a: &AttView) -> Option<String> {
        if a.class != "ATT" {
            return None;
        }
        let t = Timestamp::parse_iso(&a.time)?.0;
        let (p, tol) = (self.period_us, self.period_us / 10);
        match self.next_due {
            Some(d) if t < d - p => {}              // went backwards: restart
            Some(d) if t <= d - tol => return None, // not due yet
            _ => {}
        }
        self.next_due = Some(match self.next_due {
            Some(d) if t >= d - p && t < d + p => d + p, // on the schedule
            _ => t + p,                                  // first, after a gap, or restarted
        });
        let mut burst = String::with_capacity(200);
        let mut add = |s: Option<String>| {
            if let Some(s) = s {
                burst.push_str(&s);
            }
        };
        if a.mag_st.as_deref() == Some("N") {
            if let (Some(h), true) = (a.heading, self.declination_known) {
                add(hdt(TALKER, h));
            }
            if let Some(m) = a.mheading {
                add(hdm(TALKER, m));
                let var = a
                    .heading
                    .filter(|_| self.declination_known)
                    .map(|h| crate::eval::angle_diff_deg(h, m));
                add(hdg(TALKER, m, var));
            }
        }
        if let Some(w) = v3(a.gyro_x, a.gyro_y, a.gyro_z) {
            let acc = v3(a.acc_x, a.acc_y, a.acc_z);
            add(rot::rot(TALKER, rot::rate_of_turn_dpm(&w, acc.as_ref())));
        }
        if let (Some(p), Some(r)) = (a.pitch, a.roll) {
            add(xdr(XDR_TALKER, p, r));
        }
        (!burst.is_empty()).then_some(burst)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg(rate_hz: f64, declination_known: bool) -> NmeaOutput {
        NmeaOutput {
            addr: "127.0.0.1:0".parse().unwrap(),
            rate_hz,
            declination_known,
        }
    }

    fn att(t_ms: i64, mag_st: &str) -> AttView {
        AttView {
            class: "ATT".into(),
            time: Timestamp(1_767_225_600_000_000 + t_ms * 1000).to_string(),
            heading: Some(274.07),
            mheading: Some(285.24),
            mag_st: Some(mag_st.into()),
            pitch: Some(5.21),
            roll: Some(-3.12),
            acc_x: Some(0.0),
            acc_y: Some(0.0),
            acc_z: Some(9.8),
            gyro_x: Some(0.0),
            gyro_y: Some(0.0),
            gyro_z: Some(2.0),
        }
    }

    #[test]
    fn a_calibrated_burst_says_everything_in_order() {
        let mut e = Encoder::new(&cfg(10.0, true));
        let b = e.on_att(&att(0, "N")).unwrap();
        assert_eq!(
            b,
            "$HCHDT,274.1,T*29\r\n$HCHDM,285.2,M*24\r\n$HCHDG,285.2,,,11.2,W*04\r\n$HCROT,-120.0,A*03\r\n$IIXDR,A,5.2,D,PTCH,A,-3.1,D,ROLL*74\r\n"
        );
    }

    #[test]
    fn nothing_like_a_heading_while_calibrating_or_without_declination() {
        let mut e = Encoder::new(&cfg(10.0, true));
        let b = e.on_att(&att(0, "C")).unwrap();
        assert!(
            !b.contains("HDT") && !b.contains("HDM") && !b.contains("HDG"),
            "{b}"
        );
        assert!(b.contains("ROT") && b.contains("XDR"));
        let mut e = Encoder::new(&cfg(10.0, false));
        let b = e.on_att(&att(0, "N")).unwrap();
        assert!(!b.contains("HDT"), "{b}");
        assert!(b.contains("$HCHDG,285.2,,,,*4F\r\n"), "{b}");
        // a record with no heading, no rates and no tilt says nothing
        let mut bare = att(1000, "N");
        bare.heading = None;
        bare.mheading = None;
        bare.gyro_z = None;
        bare.pitch = None;
        assert_eq!(e.on_att(&bare), None);
    }

    #[test]
    fn rate_limited_by_sample_time() {
        // 100 Hz samples, 10 Hz sentences: every tenth
        let mut e = Encoder::new(&cfg(10.0, true));
        let sent: Vec<i64> = (0..100)
            .map(|k| k * 10)
            .filter(|&t| e.on_att(&att(t, "N")).is_some())
            .collect();
        assert_eq!(sent, (0..10).map(|k| k * 100).collect::<Vec<_>>());
        // jittered 10 Hz samples at a 10 Hz limit: none lost
        let mut e = Encoder::new(&cfg(10.0, true));
        let n = (0..100)
            .map(|k| k * 100 + if k % 2 == 0 { 3 } else { -3 })
            .filter(|&t| e.on_att(&att(t, "N")).is_some())
            .count();
        assert_eq!(n, 100);
        // time going backwards restarts the schedule instead of going quiet
        assert!(e.on_att(&att(-50_000, "N")).is_some());
    }

    #[test]
    fn lines_from_the_json_stream() {
        let mut e = Encoder::new(&cfg(10.0, true));
        let line = br#"{"class":"ATT","device":"d","time":"2026-01-01T00:00:00.000Z","heading":1.0,"mag_st":"N","mheading":2.0}"#;
        assert_eq!(
            e.on_line(line).unwrap(),
            "$HCHDT,1.0,T*28\r\n$HCHDM,2.0,M*2B\r\n$HCHDG,2.0,,,1.0,W*38\r\n"
        );
        assert_eq!(e.on_line(br#"{"class":"CAL","time":"x"}"#), None);
        assert_eq!(e.on_line(b"garbage"), None);
    }
}
