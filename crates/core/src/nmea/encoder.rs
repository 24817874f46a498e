//! From ATT records to NMEA bursts: what may be said, and how often.
//!
//! Takes the same [`Att`] values the JSON line is written from (already
//! rounded), so NMEA says exactly what the JSON stream says, and per burst,
//! in this order: `HDT` (true heading: `mag_st` "N" and the declination
//! known), `THS` (whenever there is a heading, with its mode: see
//! [`super::ths`]), `HDM` and `HDG` (`mag_st` "N"), `ROT` (the record's `rot`, the
//! attitude filter's rate of turn), `XDR` (pitch and roll). Rate-limited by
//! *sample* time, so a replayed or fast-fed stream gives the same sentences:
//! bursts keep a schedule of one per `1 / rate_hz`; a sample up to a tenth
//! of a period early or up to a period late takes its slot (host-time jitter
//! loses nothing), so the average never exceeds the rate. A gap, or time
//! that goes backwards (a new module clock), restarts the schedule.

use super::{hdg::hdg, hdm::hdm, hdt::hdt, rot, ths, xdr::xdr, Talker, TALKER, XDR_TALKER};
use crate::report::Att;

/// What the encoder needs to know: how often, whether `heading` is true,
/// and which talker ID to send.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EncoderConfig {
    /// Most bursts per second of sample time.
    pub rate_hz: f64,
    /// Whether `heading` is true heading (a location or declination is set).
    pub declination_known: bool,
    /// One talker for every sentence; `None` = `HC` for the heading
    /// sentences and `II` for `XDR`.
    pub talker: Option<Talker>,
}

impl Default for EncoderConfig {
    fn default() -> EncoderConfig {
        EncoderConfig {
            rate_hz: 10.0,
            declination_known: false,
            talker: None,
        }
    }
}

/// The burst schedule and what may be said; one per output stream.
#[derive(Clone, Debug)]
pub struct Encoder {
    period_us: i64,
    next_due: Option<i64>,
    declination_known: bool,
    talker: Option<Talker>,
    /// A trusted calibration (`N`) has been seen since the last `C`: only
    /// then is a heading through a disturbance the gyro holding a good one.
    trusted: bool,
}

impl Encoder {
    /// An encoder with no burst sent yet.
    pub fn new(cfg: &EncoderConfig) -> Encoder {
        Encoder {
            period_us: (1e6 / cfg.rate_hz).round().max(1.0) as i64,
            next_due: None,
            declination_known: cfg.declination_known,
            talker: cfg.talker,
            trusted: false,
        }
    }

    /// The burst for one ATT record, if one is due and there is anything to say.
    pub fn on_att(&mut self, a: &Att) -> Option<String> {
        let t = a.time.0;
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
        let talker = self.talker.as_ref().map_or(TALKER, Talker::as_str);
        let xdr_talker = self.talker.as_ref().map_or(XDR_TALKER, Talker::as_str);
        let true_heading = a.heading.filter(|_| self.declination_known);
        if let (Some(h), "N") = (true_heading, a.mag_st) {
            add(hdt(talker, h));
        }
        match a.mag_st {
            "N" => self.trusted = true,
            "L" | "P" => {}
            _ => self.trusted = false,
        }
        if a.mheading.is_some() {
            let mode = match ths::Mode::of(a.mag_st, true_heading.is_some()) {
                // flagged before any calibration was trusted: nothing held
                ths::Mode::Estimated if !self.trusted => ths::Mode::NotValid,
                m => m,
            };
            add(ths::ths(talker, true_heading, mode));
        }
        if a.mag_st == "N" {
            if let Some(m) = a.mheading {
                add(hdm(talker, m));
                let var = a
                    .heading
                    .filter(|_| self.declination_known)
                    .map(|h| crate::geometry::angle_diff_deg(h, m));
                add(hdg(talker, m, var));
            }
        }
        if let Some(r) = a.rot {
            add(rot::rot(talker, r));
        }
        if let (Some(p), Some(r)) = (a.pitch, a.roll) {
            add(xdr(xdr_talker, p, r));
        }
        (!burst.is_empty()).then_some(burst)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::time::Timestamp;

    fn cfg(rate_hz: f64, declination_known: bool) -> EncoderConfig {
        EncoderConfig {
            rate_hz,
            declination_known,
            talker: None,
        }
    }

    fn att(t_ms: i64, mag_st: &'static str) -> Att {
        let t = Timestamp(1_767_225_600_000_000 + t_ms * 1000);
        let mut a = Att::new("d".into(), t, mag_st);
        a.set_angles(Some(274.07), Some(285.24), 5.21, -3.12, None);
        a.rot = Some(-120.0);
        a
    }

    #[test]
    fn a_calibrated_burst_says_everything_in_order() {
        let mut e = Encoder::new(&cfg(10.0, true));
        let b = e.on_att(&att(0, "N")).unwrap();
        assert_eq!(
            b,
            "$HCHDT,274.1,T*29\r\n$HCTHS,274.1,A*2B\r\n$HCHDM,285.2,M*24\r\n$HCHDG,285.2,,,11.2,W*04\r\n$HCROT,-120.0,A*03\r\n$IIXDR,A,5.2,D,PTCH,A,-3.1,D,ROLL*74\r\n"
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
        assert!(b.contains("$HCTHS,,V*12\r\n"), "{b}");
        assert!(b.contains("$HCHDG,285.2,,,,*4F\r\n"), "{b}");
        // a record with no heading, no rates and no tilt says nothing
        let mut bare = att(1000, "N");
        bare.heading = None;
        bare.mheading = None;
        bare.rot = None;
        bare.pitch = None;
        assert_eq!(e.on_att(&bare), None);
    }

    #[test]
    fn a_disturbance_is_estimated_and_calibrating_is_not_valid() {
        let mut e = Encoder::new(&cfg(10.0, true));
        // flagged before any trusted calibration: not valid
        let b = e.on_att(&att(0, "P")).unwrap();
        assert!(b.contains("$HCTHS,,V*12\r\n"), "{b}");
        e.on_att(&att(100, "N")).unwrap();
        let b = e.on_att(&att(200, "P")).unwrap();
        assert!(b.contains("$HCTHS,274.1,E*2F\r\n"), "{b}");
        assert!(!b.contains("HDT"), "{b}");
        let b = e.on_att(&att(300, "C")).unwrap();
        assert!(b.contains("$HCTHS,,V*12\r\n"), "{b}");
    }

    #[test]
    fn a_configured_talker_is_used_for_every_sentence() {
        let mut e = Encoder::new(&EncoderConfig {
            talker: Talker::parse("HE"),
            ..cfg(10.0, true)
        });
        let b = e.on_att(&att(0, "N")).unwrap();
        for line in b.lines() {
            assert!(line.starts_with("$HE"), "{line}");
            let (body, sum) = line[1..].split_once('*').unwrap();
            let want = body.bytes().fold(0u8, |x, c| x ^ c);
            assert_eq!(u8::from_str_radix(sum, 16).unwrap(), want, "{line}");
        }
        assert_eq!(b.lines().count(), 6, "{b}");
        for bad in ["", "H", "he", "HEX", "H$"] {
            assert_eq!(Talker::parse(bad), None, "{bad}");
        }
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
}
