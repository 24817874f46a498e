//! What `watch` and `status` show a person, from the records any client
//! receives. Pure: records in, text out, so it is tested without a daemon.

use serde_json::Value;

fn s<'a>(v: &'a Value, k: &str) -> Option<&'a str> {
    v.get(k).and_then(Value::as_str)
}

fn f(v: &Value, k: &str) -> Option<f64> {
    v.get(k).and_then(Value::as_f64)
}

fn deg(x: Option<f64>, w: usize) -> String {
    x.map_or_else(|| format!("{:>w$}", "-"), |x| format!("{x:>w$.1}"))
}

/// The latest of each record class, as they stream by.
#[derive(Clone, Debug, Default)]
pub struct View {
    pub version: Option<Value>,
    pub status: Option<Value>,
    pub att: Option<Value>,
    pub cal: Option<Value>,
    /// ATT records seen, and the sample times of the first and last.
    pub n_att: u64,
    pub first_time: Option<String>,
}

impl View {
    pub fn update(&mut self, v: &Value) {
        match s(v, "class") {
            Some("VERSION") => self.version = Some(v.clone()),
            Some("STATUS") => self.status = Some(v.clone()),
            Some("CAL") => self.cal = Some(v.clone()),
            Some("ATT") => {
                self.n_att += 1;
                if self.first_time.is_none() {
                    self.first_time = s(v, "time").map(str::to_string);
                }
                self.att = Some(v.clone());
            }
            _ => {}
        }
    }

    /// Calibration progress in a few words: state, coverage, residual, change.
    pub fn calibration(&self) -> String {
        let Some(c) = &self.cal else {
            return "no CAL record yet".into();
        };
        let pct = |k: &str, scale: f64, dec: usize| {
            f(c, k).map_or("-".to_string(), |x| format!("{:.dec$}", x * scale))
        };
        let mut t = format!(
            "{} ({}): coverage {}%, residual {}%, change {}°",
            s(c, "state").unwrap_or("?"),
            s(c, "estimator").unwrap_or("?"),
            pct("coverage", 100.0, 0),
            pct("residual_pct", 1.0, 2),
            pct("change_deg", 1.0, 2),
        );
        // the estimator's own error bound and a disturbance, when it says so
        if let Some(sig) = f(c, "heading_sigma_deg") {
            t.push_str(&format!(", heading σ {sig:.2}°"));
        }
        if let Some(d) = s(c, "disturbance").filter(|d| *d != "none") {
            t.push_str(&format!(", disturbance {d}"));
        }
        t
    }

    /// The compact live line of `watch`: at most 80 columns, the
    /// calibration's coverage and what else fits (the full report is
    /// `headingd status`).
    pub fn live_line(&self) -> Option<String> {
        let a = self.att.as_ref()?;
        let time = s(a, "time").unwrap_or("");
        let clock = time.split('T').nth(1).unwrap_or(time).trim_end_matches('Z');
        let mut line = format!(
            "{clock} heading {}°T {}°M pitch {} roll {} [{}]",
            deg(f(a, "heading"), 5),
            deg(f(a, "mheading"), 5),
            deg(f(a, "pitch"), 5),
            deg(f(a, "roll"), 6),
            s(a, "mag_st").unwrap_or("-"),
        );
        if let Some(c) = &self.cal {
            // calibration progress first, then what fits of the rest
            let mut parts = vec![format!(
                "coverage {}%",
                f(c, "coverage").map_or("-".to_string(), |x| format!("{:.0}", x * 100.0))
            )];
            if let Some(sig) = f(c, "heading_sigma_deg") {
                parts.push(format!("σ{sig:.1}°"));
            }
            if let Some(d) = s(c, "disturbance").filter(|d| *d != "none") {
                parts.push(d.to_string());
            }
            for p in parts {
                if line.chars().count() + 1 + p.chars().count() <= 80 {
                    line.push(' ');
                    line.push_str(&p);
                }
            }
        }
        Some(line.chars().take(80).collect())
    }

    /// The `status` report, for a person. `window_s`: how long it listened.
    pub fn report(&self, socket: &str, window_s: f64) -> String {
        let mut out = String::new();
        let mut line = |k: &str, v: String| out.push_str(&format!("{k:<13}{v}\n"));
        let version = self.version.as_ref().map_or("?".to_string(), |v| {
            format!(
                "{} {}",
                s(v, "daemon").unwrap_or("gpsd-compatible daemon"),
                s(v, "release").unwrap_or("?")
            )
        });
        line("daemon", format!("{version} at {socket}"));
        let device = self
            .att
            .as_ref()
            .or(self.status.as_ref())
            .or(self.cal.as_ref())
            .and_then(|v| s(v, "device"))
            .unwrap_or("?")
            .to_string();
        let state = match &self.status {
            Some(st) => {
                let mut t = s(st, "state").unwrap_or("?").to_string();
                if let Some(e) = s(st, "error") {
                    t.push_str(&format!(" ({e})"));
                }
                t
            }
            None if self.n_att > 0 => "streaming".into(),
            None => format!("no samples in {window_s:.0} s"),
        };
        line("device", format!("{device}: {state}"));
        if self.n_att > 0 {
            line(
                "samples",
                format!(
                    "{} in {window_s:.1} s; latest {}",
                    self.n_att,
                    self.att.as_ref().and_then(|a| s(a, "time")).unwrap_or("?")
                ),
            );
        }
        if let Some(a) = &self.att {
            line(
                "heading",
                format!(
                    "{}° true, {}° magnetic, mag_st {}; pitch {}°, roll {}°",
                    deg(f(a, "heading"), 0),
                    deg(f(a, "mheading"), 0),
                    s(a, "mag_st").unwrap_or("-"),
                    deg(f(a, "pitch"), 0),
                    deg(f(a, "roll"), 0)
                ),
            );
        }
        line("calibration", self.calibration());
        if let Some(c) = &self.cal {
            let n = |k: &str| c.get(k).and_then(Value::as_u64).unwrap_or(0);
            line(
                "calib counts",
                format!(
                    "learned {}, rejected {}, unusable fits {}",
                    n("learned"),
                    n("rejected_invalid"),
                    n("unusable_fits")
                ),
            );
        }
        // whatever counters the daemon's STATUS carries (clients, opens, ...)
        if let Some(obj) = self.status.as_ref().and_then(Value::as_object) {
            let counters: Vec<String> = obj
                .iter()
                .filter(|(_, v)| v.is_u64())
                .map(|(k, v)| format!("{k} {v}"))
                .collect();
            if !counters.is_empty() {
                line("counters", counters.join(", "));
            }
        }
        if let Some(d) = self.status.as_ref().and_then(dropped_line) {
            line("dropped", d);
        }
        out
    }
}

/// "14 of 500 bytes read: 11 bad checksum, 3 unknown type" from a STATUS
/// carrying the decoder's counters.
fn dropped_line(status: &Value) -> Option<String> {
    let total = status.get("dropped_bytes")?.as_u64()?;
    let read = status
        .get("bytes_read")
        .and_then(Value::as_u64)
        .unwrap_or(0);
    let by = status.get("dropped")?.as_object()?;
    let reasons: Vec<String> = [
        "bad_header",
        "unknown_type",
        "bad_checksum",
        "bad_length",
        "malformed",
    ]
    .iter()
    .filter_map(|k| {
        let n = by.get(*k)?.as_u64()?;
        (n > 0).then(|| format!("{n} {}", k.replace('_', " ")))
    })
    .collect();
    Some(if reasons.is_empty() {
        format!("none of {read} bytes read")
    } else {
        format!("{total} of {read} bytes read: {}", reasons.join(", "))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn view() -> View {
        let mut v = View::default();
        for r in [
            json!({"class":"VERSION","release":"0.1.0","daemon":"headingd"}),
            json!({"class":"STATUS","device":"/dev/imu0","state":"streaming","opens":2,"clients":3}),
            json!({"class":"CAL","device":"/dev/imu0","estimator":"als","state":"calibrated","coverage":0.542,"residual_pct":0.1865,"change_deg":0.0939,"heading_sigma_deg":0.314,"disturbance":"none","learned":399,"rejected_invalid":1,"unusable_fits":0}),
            json!({"class":"ATT","device":"/dev/imu0","time":"2026-01-01T00:00:39.900Z","heading":253.007,"mheading":264.346,"mag_st":"N","pitch":-9.215,"roll":44.218}),
        ] {
            v.update(&r);
        }
        v
    }

    #[test]
    fn live_line_is_compact_and_complete() {
        assert_eq!(
            view().live_line().unwrap(),
            "00:00:39.900 heading 253.0°T 264.3°M pitch  -9.2 roll   44.2 [N] coverage 54%"
        );
        assert!(view().live_line().unwrap().chars().count() <= 80);
        assert_eq!(View::default().live_line(), None);
    }

    #[test]
    fn report_names_device_state_calibration_and_counters() {
        let r = view().report("/run/headingd/headingd.sock", 2.0);
        for want in [
            "daemon       headingd 0.1.0 at /run/headingd/headingd.sock",
            "device       /dev/imu0: streaming",
            "heading      253.0° true, 264.3° magnetic, mag_st N; pitch -9.2°, roll 44.2°",
            "calibration  calibrated (als): coverage 54%, residual 0.19%, change 0.09°, heading σ 0.31°",
            "calib counts learned 399, rejected 1, unusable fits 0",
            "counters     clients 3, opens 2",
        ] {
            assert!(r.contains(want), "missing {want:?} in\n{r}");
        }
        let mut c = View::default();
        c.update(&json!({"class":"STATUS","device":"/dev/imu0","state":"streaming","opens":1,
            "bytes_read":500,"frames":7,"dropped_bytes":14,
            "dropped":{"bad_header":0,"unknown_type":3,"bad_checksum":11,"bad_length":0,"malformed":0}}));
        let r = c.report("s", 1.0);
        assert!(
            r.contains("dropped      14 of 500 bytes read: 3 unknown type, 11 bad checksum"),
            "{r}"
        );
        let mut d = View::default();
        d.update(&json!({"class":"CAL","estimator":"als","state":"calibrated","coverage":0.5,"disturbance":"high"}));
        assert!(
            d.calibration().ends_with(", disturbance high"),
            "{}",
            d.calibration()
        );
        // an absent heading is a dash, never a made-up number
        let mut v = View::default();
        v.update(
            &json!({"class":"ATT","device":"d","time":"t","mag_st":"C","pitch":1.0,"roll":2.0}),
        );
        assert!(v
            .report("s", 1.0)
            .contains("-° true, -° magnetic, mag_st C"));
    }
}
