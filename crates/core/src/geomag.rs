//! True north: magnetic declination (and the local field) from the World
//! Magnetic Model, WMM2025 (WMM2020 before 2025), through the
//! `world_magnetic_model` crate.
//!
//! Pure: the date is the sample's (module time when sent, else the host time
//! of the read, which travels with the sample); nothing here reads a clock.
//! [`Declination`] recomputes only when the UTC day changes — the field
//! drifts by hundredths of a degree a month — so the per-sample cost is a
//! comparison. Outside the model's years (2020-2029) there is no value: a
//! true heading is then absent, not guessed.

use crate::time::Timestamp;
use world_magnetic_model::time::{Date, Month};
use world_magnetic_model::uom::si::angle::degree;
use world_magnetic_model::uom::si::f32::{Angle, Length};
use world_magnetic_model::uom::si::length::meter;
use world_magnetic_model::uom::si::magnetic_flux_density::nanotesla;
use world_magnetic_model::GeomagneticField;

/// A place on the WGS 84 ellipsoid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Location {
    /// Degrees, north positive.
    pub lat_deg: f64,
    /// Degrees, east positive.
    pub lon_deg: f64,
    /// Height above the ellipsoid, metres.
    pub alt_m: f64,
}

/// The model's field at a place and date.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Field {
    /// Degrees east of true north.
    pub declination_deg: f64,
    /// Degrees below the horizontal.
    pub inclination_deg: f64,
    /// Total intensity, nT.
    pub total_nt: f64,
}

/// The UTC date of a timestamp in the model's calendar type.
fn date_of(t: Timestamp) -> Option<Date> {
    let (y, m, d, ..) = t.to_civil();
    let month = Month::try_from(u8::try_from(m).ok()?).ok()?;
    Date::from_calendar_date(y, month, u8::try_from(d).ok()?).ok()
}

/// The field at `loc` on the date of `t`; `None` outside the model's years,
/// height range (−1 km to 850 km) or for an invalid place.
pub fn field_at(loc: &Location, t: Timestamp) -> Option<Field> {
    let f = GeomagneticField::new(
        Length::new::<meter>(loc.alt_m as f32),
        Angle::new::<degree>(loc.lat_deg as f32),
        Angle::new::<degree>(loc.lon_deg as f32),
        date_of(t)?,
    )
    .ok()?;
    Some(Field {
        declination_deg: f64::from(f.declination().get::<degree>()),
        inclination_deg: f64::from(f.inclination().get::<degree>()),
        total_nt: f64::from(f.f().get::<nanotesla>()),
    })
}

/// Checks a configured place against the model's ranges, for validation.
pub fn check_location(loc: &Location) -> Result<(), String> {
    if !(-90.0..=90.0).contains(&loc.lat_deg) {
        return Err(format!("lat: must be within ±90 (got {})", loc.lat_deg));
    }
    if !(-180.0..=180.0).contains(&loc.lon_deg) {
        return Err(format!("lon: must be within ±180 (got {})", loc.lon_deg));
    }
    if !(-1000.0..=850_000.0).contains(&loc.alt_m) {
        return Err(format!(
            "alt_m: must be between -1000 and 850000 (got {})",
            loc.alt_m
        ));
    }
    Ok(())
}

/// Where the declination comes from, with a one-day cache for the model.
#[derive(Clone, Debug, PartialEq)]
pub enum Declination {
    /// A configured value, degrees east.
    Fixed(f64),
    /// Neither configured nor a place to model it at: no true heading.
    Unknown,
    /// The model at a place; cache of (UTC day number, value).
    Model {
        /// The place the model is evaluated at.
        at: Location,
        /// The last (UTC day number, declination) computed, reused within the day.
        cache: Option<(i64, Option<f64>)>,
    },
}

const DAY_US: i64 = 86_400_000_000;

impl Declination {
    /// The model at `at`, computed when first asked for a date.
    pub fn model(at: Location) -> Declination {
        Declination::Model { at, cache: None }
    }

    /// Degrees east at sample time `t`; `None` if the model has no value.
    pub fn at(&mut self, t: Timestamp) -> Option<f64> {
        match self {
            Declination::Fixed(d) => Some(*d),
            Declination::Unknown => None,
            Declination::Model { at, cache } => {
                let day = t.0.div_euclid(DAY_US);
                match cache {
                    Some((d, v)) if *d == day => *v,
                    _ => {
                        let v = field_at(at, t).map(|f| f.declination_deg);
                        *cache = Some((day, v));
                        v
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A decimal year as a timestamp (the test tables' dates).
    fn year(y: f64) -> Timestamp {
        let y0 = y.floor() as i32;
        let start = Timestamp::from_civil(y0, 1, 1, 0, 0, 0, 0).unwrap();
        let next = Timestamp::from_civil(y0 + 1, 1, 1, 0, 0, 0, 0).unwrap();
        Timestamp(start.0 + ((next.0 - start.0) as f64 * (y - f64::from(y0))) as i64)
    }

    fn decl(lat: f64, lon: f64, alt_m: f64, t: Timestamp) -> f64 {
        let loc = Location {
            lat_deg: lat,
            lon_deg: lon,
            alt_m,
        };
        field_at(&loc, t).unwrap().declination_deg
    }

    #[test]
    fn matches_noaa_wmm2025_test_values() {
        // NOAA/BGS WMM2025 test values (WMM2025_TestValues.txt): decimal
        // year, height km, lat, lon, declination to 0.01°.
        for (y, h_km, lat, lon, want) in [
            (2025.0, 0.0, 80.0, 0.0, 1.28),
            (2025.0, 0.0, 0.0, 120.0, -0.16),
            (2025.0, 0.0, -80.0, -120.0, 68.78),
            (2027.5, 0.0, 80.0, 0.0, 2.59),
            (2027.5, 100.0, -80.0, -120.0, 67.93),
            (2025.5, 6.0, -36.0, -137.0, 20.28),
        ] {
            let got = decl(lat, lon, h_km * 1000.0, year(y));
            assert!(
                (got - want).abs() <= 0.015,
                "{y} {lat} {lon}: {got:.3} vs {want}"
            );
        }
    }

    #[test]
    fn matches_noaas_calculator_on_a_date() {
        // NOAA's online calculator (WMM), 2026-07-04, sea level.
        let t = Timestamp::from_civil(2026, 7, 4, 0, 0, 0, 0).unwrap();
        for (lat, lon, want) in [
            (51.5074, -0.1278, 1.16280),    // London
            (-33.8688, 151.2093, 12.82083), // Sydney
        ] {
            let got = decl(lat, lon, 0.0, t);
            assert!((got - want).abs() < 0.01, "{lat} {lon}: {got:.4} vs {want}");
        }
    }

    #[test]
    fn harbin_in_2026_and_the_field_there() {
        // The paper's site: about 11.4° west in 2026 (NOAA's calculator).
        let t = Timestamp::from_civil(2026, 7, 1, 0, 0, 0, 0).unwrap();
        let loc = Location {
            lat_deg: 45.75,
            lon_deg: 126.63,
            alt_m: 150.0,
        };
        let f = field_at(&loc, t).unwrap();
        assert!(
            (f.declination_deg + 11.4).abs() < 0.3,
            "{}",
            f.declination_deg
        );
        // the paper's IGRF field: |H| = 557.3 mGs = 55.7 µT, dip 63.7°
        assert!((f.total_nt - 55_730.0).abs() < 700.0, "{}", f.total_nt);
        assert!(
            (f.inclination_deg - 63.7).abs() < 1.0,
            "{}",
            f.inclination_deg
        );
    }

    #[test]
    fn outside_the_model_years_there_is_no_value() {
        let loc = Location {
            lat_deg: 45.75,
            lon_deg: 126.63,
            alt_m: 0.0,
        };
        assert_eq!(field_at(&loc, Timestamp(0)), None); // 1970
        let mut d = Declination::model(loc);
        assert_eq!(d.at(Timestamp(0)), None);
        assert_eq!(Declination::Fixed(-3.5).at(Timestamp(0)), Some(-3.5));
    }

    #[test]
    fn the_daily_cache_follows_the_date() {
        let loc = Location {
            lat_deg: 51.5,
            lon_deg: -0.13,
            alt_m: 0.0,
        };
        let mut d = Declination::model(loc);
        let t1 = Timestamp::from_civil(2025, 1, 1, 12, 0, 0, 0).unwrap();
        let t2 = Timestamp::from_civil(2029, 12, 31, 12, 0, 0, 0).unwrap();
        let a = d.at(t1).unwrap();
        assert_eq!(d.at(t1.add_secs(3600.0)), Some(a));
        let b = d.at(t2).unwrap();
        // London's declination moves east by about 0.1-0.2°/year
        assert!(b - a > 0.3 && b - a < 1.2, "{a} → {b}");
        assert_eq!(b, decl(51.5, -0.13, 0.0, t2));
    }
}
