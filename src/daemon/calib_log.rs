//! One INFO log line per change of the calibration's state, from the `CAL`
//! records the core emits (it emits one at every change).

use headingd_core::report::Record;

#[derive(Debug, Default)]
pub struct CalLog {
    last: Option<&'static str>,
}

impl CalLog {
    /// Looks at one record; logs when a `CAL` carries a new `mag_st`.
    /// Returns whether it did.
    pub fn observe(&mut self, r: &Record) -> bool {
        let Record::Cal(c) = r else { return false };
        if self.last == Some(c.mag_st) {
            return false;
        }
        self.last = Some(c.mag_st);
        tracing::info!(
            device = %c.device,
            state = c.state,
            mag_st = c.mag_st,
            stage = c.stage.unwrap_or(""),
            learned = c.counters.learned,
            heading_sigma_deg = ?c.heading_sigma_deg,
            "calibration state"
        );
        true
    }
}
