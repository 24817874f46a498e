//! Timestamps that travel with samples.
//!
//! Time is read once, where bytes enter (or taken from the module's own time
//! packets), and carried as a [`Timestamp`]: microseconds since the Unix epoch,
//! UTC. Nothing in the pure core reads a clock. This file also holds the civil
//! calendar conversions used to decode module time and to print ISO 8601.

use std::fmt;

/// Microseconds since 1970-01-01T00:00:00Z.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Timestamp(pub i64);

impl Timestamp {
    /// The timestamp `s` seconds after the epoch (rounded to the microsecond).
    pub fn from_secs_f64(s: f64) -> Timestamp {
        Timestamp((s * 1e6).round() as i64)
    }

    /// Seconds since the epoch.
    pub fn as_secs_f64(self) -> f64 {
        self.0 as f64 * 1e-6
    }

    /// Seconds from `earlier` to `self`.
    pub fn secs_since(self, earlier: Timestamp) -> f64 {
        (self.0 - earlier.0) as f64 * 1e-6
    }

    /// The timestamp `s` seconds later.
    pub fn add_secs(self, s: f64) -> Timestamp {
        Timestamp(self.0 + (s * 1e6).round() as i64)
    }

    /// Builds a timestamp from a civil UTC date and time; `None` if a field is
    /// out of range (month 13, hour 24, ...).
    pub fn from_civil(
        year: i32,
        month: u32,
        day: u32,
        hour: u32,
        minute: u32,
        second: u32,
        millis: u32,
    ) -> Option<Timestamp> {
        if !(1..=12).contains(&month)
            || day < 1
            || day > days_in_month(year, month)
            || hour > 23
            || minute > 59
            || second > 60
            || millis > 999
        {
            return None;
        }
        let days = days_from_civil(year, month, day);
        let secs =
            days * 86_400 + i64::from(hour) * 3600 + i64::from(minute) * 60 + i64::from(second);
        Some(Timestamp(secs * 1_000_000 + i64::from(millis) * 1000))
    }

    /// Parses what [`Display`](fmt::Display) prints (`2026-01-01T00:00:00.100Z`;
    /// the fraction may have 0 to 6 digits). `None` for anything else.
    pub fn parse_iso(s: &str) -> Option<Timestamp> {
        let s = s.strip_suffix('Z')?;
        let (date, time) = s.split_once('T')?;
        let mut d = date.split('-');
        let (y, mo, da) = (
            d.next()?.parse().ok()?,
            d.next()?.parse().ok()?,
            d.next()?.parse().ok()?,
        );
        let (hms, frac) = time.split_once('.').unwrap_or((time, ""));
        let mut t = hms.split(':');
        let (h, mi, se) = (
            t.next()?.parse().ok()?,
            t.next()?.parse().ok()?,
            t.next()?.parse().ok()?,
        );
        if d.next().is_some()
            || t.next().is_some()
            || frac.len() > 6
            || !frac.bytes().all(|b| b.is_ascii_digit())
        {
            return None;
        }
        let micros: i64 = format!("{frac:0<6}").parse().ok()?;
        Timestamp::from_civil(y, mo, da, h, mi, se, 0).map(|t| Timestamp(t.0 + micros))
    }

    /// The civil UTC fields: (year, month, day, hour, minute, second, microsecond).
    pub fn to_civil(self) -> (i32, u32, u32, u32, u32, u32, u32) {
        let secs = self.0.div_euclid(1_000_000);
        let micros = self.0.rem_euclid(1_000_000) as u32;
        let days = secs.div_euclid(86_400);
        let sod = secs.rem_euclid(86_400) as u32;
        let (y, m, d) = civil_from_days(days);
        (y, m, d, sod / 3600, (sod / 60) % 60, sod % 60, micros)
    }
}

/// ISO 8601 UTC with milliseconds, as gpsd prints it: `2026-01-01T00:00:00.100Z`.
impl fmt::Display for Timestamp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Round to the millisecond first so 59.9996 s never prints as 59.1000.
        let ms = Timestamp((self.0 as f64 / 1000.0).round() as i64 * 1000);
        let (y, mo, d, h, mi, s, us) = ms.to_civil();
        write!(
            f,
            "{y:04}-{mo:02}-{d:02}T{h:02}:{mi:02}:{s:02}.{:03}Z",
            us / 1000
        )
    }
}

fn is_leap(y: i32) -> bool {
    (y % 4 == 0 && y % 100 != 0) || y % 400 == 0
}

fn days_in_month(y: i32, m: u32) -> u32 {
    match m {
        1 | 3 | 5 | 7 | 8 | 10 | 12 => 31,
        4 | 6 | 9 | 11 => 30,
        2 if is_leap(y) => 29,
        _ => 28,
    }
}

/// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's algorithm).
fn days_from_civil(y: i32, m: u32, d: u32) -> i64 {
    let y = i64::from(y) - i64::from(m <= 2);
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let m = i64::from(m);
    let doy = (153 * (if m > 2 { m - 3 } else { m + 9 }) + 2) / 5 + i64::from(d) - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

/// The proleptic Gregorian (year, month, day) of a day number since
/// 1970-01-01 (H. Hinnant's algorithm).
pub(crate) fn civil_from_days(z: i64) -> (i32, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let y = yoe + era * 400;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    ((y + i64::from(m <= 2)) as i32, m, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn epoch_and_known_dates() {
        assert_eq!(
            Timestamp::from_civil(1970, 1, 1, 0, 0, 0, 0),
            Some(Timestamp(0))
        );
        // 2026-01-01T00:00:00Z = 1767225600 (date -u -d 2026-01-01 +%s)
        assert_eq!(
            Timestamp::from_civil(2026, 1, 1, 0, 0, 0, 100),
            Some(Timestamp(1_767_225_600_100_000))
        );
        // 2024-02-29T12:34:56.789Z = 1709210096 s
        assert_eq!(
            Timestamp::from_civil(2024, 2, 29, 12, 34, 56, 789),
            Some(Timestamp(1_709_210_096_789_000))
        );
    }

    #[test]
    fn rejects_impossible_fields() {
        assert_eq!(Timestamp::from_civil(2023, 2, 29, 0, 0, 0, 0), None);
        assert_eq!(Timestamp::from_civil(2026, 13, 1, 0, 0, 0, 0), None);
        assert_eq!(Timestamp::from_civil(2026, 1, 1, 24, 0, 0, 0), None);
        assert_eq!(Timestamp::from_civil(2026, 1, 1, 0, 0, 0, 1000), None);
    }

    #[test]
    fn iso_format_with_milliseconds() {
        let t = Timestamp::from_civil(2026, 1, 1, 0, 0, 0, 100).unwrap();
        assert_eq!(t.to_string(), "2026-01-01T00:00:00.100Z");
        // rounding carries into the next second
        assert_eq!(
            Timestamp(t.0 + 899_600).to_string(),
            "2026-01-01T00:00:01.000Z"
        );
    }

    #[test]
    fn iso_parse_inverts_display() {
        let t = Timestamp::from_civil(2026, 12, 14, 16, 5, 9, 250).unwrap();
        assert_eq!(Timestamp::parse_iso(&t.to_string()), Some(t));
        assert_eq!(
            Timestamp::parse_iso("2026-01-01T00:00:00Z"),
            Timestamp::from_civil(2026, 1, 1, 0, 0, 0, 0)
        );
        assert_eq!(
            Timestamp::parse_iso("1970-01-01T00:00:00.000001Z"),
            Some(Timestamp(1))
        );
        for bad in [
            "",
            "2026-01-01T00:00:00",
            "2026-13-01T00:00:00Z",
            "2026-01-01T00:00:00.1234567Z",
            "x",
        ] {
            assert_eq!(Timestamp::parse_iso(bad), None, "{bad}");
        }
    }

    #[test]
    fn civil_round_trip_over_centuries() {
        let mut days = -800_000i64;
        while days < 800_000 {
            let (y, m, d) = civil_from_days(days);
            assert_eq!(days_from_civil(y, m, d), days);
            days += 37;
        }
    }
}
