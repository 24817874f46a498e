//! The hand-made writers held to serde_json's bytes: numbers, times and
//! whole `ATT` lines, fresh and through a writer kept from line to line.

use super::*;
use crate::rng::Rng;
use crate::time::Timestamp;

fn serde_f64(v: f64) -> String {
    serde_json::to_string(&v).unwrap()
}

fn fast_f64(v: f64) -> String {
    let mut out = Vec::new();
    write_f64(&mut out, v);
    String::from_utf8(out).unwrap()
}

#[test]
fn numbers_are_printed_exactly_as_serde_json_prints_them() {
    for v in [
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.1,
        0.5,
        9.8041,
        140.064,
        359.999,
        1e-7,
        123456.789,
        -0.0001,
        999_999_999.0,
        1e9,
        1e16,
        0.125393,
        1.0 / 3.0,
        f64::MIN_POSITIVE,
    ] {
        assert_eq!(fast_f64(v), serde_f64(v), "{v:e}");
    }
    let mut rng = Rng::new(9);
    for i in 0..200_000 {
        let x = (rng.uniform() - 0.5) * 10f64.powi((i % 12) - 3);
        let d = i % 7;
        let r = crate::report::round(x, d);
        assert_eq!(fast_f64(r), serde_f64(r), "{r:e} ({x:e} to {d} places)");
        assert_eq!(fast_f64(x), serde_f64(x), "{x:e}");
    }
}

/// The next double up in magnitude (`f64::next_up` for positives).
fn next_out(v: f64) -> f64 {
    f64::from_bits(v.to_bits() + 1)
}

/// The next double down in magnitude.
fn next_in(v: f64) -> f64 {
    f64::from_bits(v.to_bits() - 1)
}

#[test]
fn fast_path_edges_are_serde_jsons() {
    let mut vals = vec![
        1e-5,
        0.00001,
        0.000011,
        9.99999e-6,
        1e9,
        999_999_999.0,
        999_999_999.5,
        999_999_999.999999,
        999_999_999.999_99,
        123_456_789.123456,
        1_000_000.0,
        999_999.999999,
        999.999999,
        1000.000001,
        0.000999,
        0.001,
        f64::MAX,
        f64::MIN_POSITIVE,
        5e-324,
        f64::INFINITY,
        f64::NAN,
    ];
    for edge in [1e-5, 1e9, 1e3, 1e6, 1.0] {
        vals.extend([next_in(edge), next_out(edge)]);
    }
    for v in vals.clone() {
        vals.push(-v);
    }
    for v in vals {
        assert_eq!(fast_f64(v), serde_f64(v), "{v:e}");
    }
    assert_eq!(fast_f64(-0.0), "-0.0");
    assert_eq!(fast_f64(0.0), "0.0");
    assert_eq!(fast_f64(f64::NAN), "null");
}

#[test]
fn short_decimals_take_the_fast_path_and_print_as_serde_json() {
    let mut rng = Rng::new(21);
    for i in 0..300_000u64 {
        // 0 to 6 decimals, integer parts of 1 to 9 digits
        let places = (i % 7) as i32;
        let int_digits = (i / 7 % 9) as i32 + 1;
        let scale = 10f64.powi(places);
        let n = rng.next_u64() % (10u64.pow((int_digits + places) as u32));
        let mut v = n as f64 / scale;
        if rng.next_u64() % 2 == 0 {
            v = -v;
        }
        if v.abs() >= 1e-5 || v == 0.0 {
            assert!(micros(v).is_some(), "{v:e} not on the fast path");
        }
        assert_eq!(fast_f64(v), serde_f64(v), "{v:e}");
    }
}

#[test]
fn integers_print_as_serde_json() {
    let mut rng = Rng::new(22);
    for i in 0..100_000u64 {
        let n = rng.next_u64() >> (i % 64);
        for v in [n as f64, -(n as f64), (i as f64)] {
            assert_eq!(fast_f64(v), serde_f64(v), "{v:e}");
        }
    }
}

#[test]
fn random_doubles_print_as_serde_json() {
    let mut rng = Rng::new(23);
    for _ in 0..200_000 {
        // any bit pattern (mostly the general path) ...
        let bits = f64::from_bits(rng.next_u64());
        // ... and any magnitude from 1e-8 to 1e11, both signs
        let wide = 10f64.powf(rng.uniform() * 19.0 - 8.0)
            * if rng.next_u64() % 2 == 0 { 1.0 } else { -1.0 };
        for v in [bits, wide] {
            assert_eq!(fast_f64(v), serde_f64(v), "{v:e}");
        }
    }
}

fn fast_time(t: Timestamp) -> String {
    let mut out = Vec::new();
    write_time(&mut out, t);
    String::from_utf8(out).unwrap()
}

#[test]
fn times_from_1970_to_2255_are_printed_as_display_prints_them() {
    let mut rng = Rng::new(12);
    for i in 0..300_000u64 {
        // up to a little past 2⁵³ µs (mid-2255), where the general path
        // takes over; every third one on a half millisecond or next to it
        let mut us = rng.next_u64() % (EXACT_US + EXACT_US / 64);
        if i % 3 == 0 {
            us = us / 1000 * 1000 + 499 + i / 3 % 3;
        }
        let t = Timestamp(us as i64);
        assert_eq!(fast_time(t), t.to_string(), "{us}");
    }
}

#[test]
fn times_rounding_across_second_day_and_year_are_displays() {
    let at = |y, mo, d, h, mi, s, ms| Timestamp::from_civil(y, mo, d, h, mi, s, ms).unwrap().0;
    let cases = [
        (0, "1970-01-01T00:00:00.000Z"),
        (499, "1970-01-01T00:00:00.000Z"),
        (500, "1970-01-01T00:00:00.001Z"),
        (999_499, "1970-01-01T00:00:00.999Z"),
        (999_500, "1970-01-01T00:00:01.000Z"),
        (
            at(1970, 1, 1, 23, 59, 59, 999) + 500,
            "1970-01-02T00:00:00.000Z",
        ),
        (
            at(1999, 12, 31, 23, 59, 59, 999) + 500,
            "2000-01-01T00:00:00.000Z",
        ),
        (
            at(1999, 12, 31, 23, 59, 59, 999) + 499,
            "1999-12-31T23:59:59.999Z",
        ),
        (
            at(2000, 2, 28, 23, 59, 59, 999) + 600,
            "2000-02-29T00:00:00.000Z",
        ),
        (
            at(2100, 2, 28, 23, 59, 59, 999) + 600,
            "2100-03-01T00:00:00.000Z",
        ),
        (
            at(2026, 12, 31, 23, 59, 59, 999) + 999,
            "2027-01-01T00:00:00.000Z",
        ),
        (at(2255, 6, 5, 0, 0, 0, 0), "2255-06-05T00:00:00.000Z"),
    ];
    for (us, want) in cases {
        let t = Timestamp(us);
        assert_eq!(t.to_string(), want, "{us}");
        assert_eq!(fast_time(t), want, "{us}");
    }
    // either side of where the integer path ends, before the epoch, and
    // past the four-digit years
    let exact = EXACT_US as i64;
    for us in [
        exact - 1_000_000,
        exact - 501,
        exact - 500,
        exact - 1,
        exact,
        exact + 1,
        exact + 499,
        -1,
        -499,
        -500,
        -501,
        -1_000_000,
        -86_400_000_000,
        at(9999, 12, 31, 23, 59, 59, 999) + 500,
        at(1, 1, 1, 0, 0, 0, 0),
    ] {
        let t = Timestamp(us);
        assert_eq!(fast_time(t), t.to_string(), "{us}");
    }
}

#[test]
fn every_midnight_from_1970_to_2255_is_displays_on_the_integer_path() {
    // iso_time itself (not `time`, which could fall back to Display):
    // each day's first instant and the half milliseconds either side of
    // it, so every month, year and leap day boundary is crossed
    // one date kept throughout, as a writer keeps it, and a fresh one
    let mut date = Date::NONE;
    let mut iso = |us: u64| {
        let mut w = [0u8; WINDOW];
        iso_time(&mut w, us, &mut date);
        let (mut fresh, mut none) = ([0u8; WINDOW], Date::NONE);
        iso_time(&mut fresh, us, &mut none);
        assert_eq!(w, fresh, "{us}");
        String::from_utf8(w[..26].to_vec()).unwrap()
    };
    let last_day = (EXACT_US - 1) / 86_400_000_000;
    let mut years = std::collections::BTreeSet::new();
    for day in 0..=last_day {
        let midnight = day * 86_400_000_000;
        for us in [
            midnight,
            midnight + 499,
            midnight + 43_200_000_000 + 123_456,
            midnight.saturating_sub(500),
            midnight.saturating_sub(501),
        ] {
            let want = format!("\"{}\"", Timestamp(us as i64));
            assert_eq!(iso(us), want, "{us}");
        }
        years.insert(iso(midnight)[1..5].to_string());
    }
    assert_eq!(years.len(), 2255 - 1970 + 1);
    // the last microsecond on the integer path
    let us = EXACT_US - 1;
    assert_eq!(iso(us), format!("\"{}\"", Timestamp(us as i64)));
}

fn random_att(rng: &mut Rng, device: &str) -> Att {
    let mut a = Att::new(device.into(), Timestamp(rng.next_u64() as i64 >> 20), "N");
    let mut f = |d: i32| {
        (rng.next_u64() % 4 != 0).then(|| crate::report::round((rng.uniform() - 0.5) * 700.0, d))
    };
    a.heading = f(3);
    a.mheading = f(3);
    a.heading_unc_deg = f(2);
    a.pitch = f(3);
    a.roll = f(3);
    a.rot = f(1);
    a.dip = f(3);
    a.mag_len = f(6);
    a.mag_x = f(5);
    a.mag_y = f(4);
    a.mag_z = f(9);
    a.acc_len = f(4);
    a.acc_x = f(4);
    a.acc_y = f(4);
    a.acc_z = f(4);
    a.gyro_x = f(3);
    a.gyro_y = f(3);
    a.gyro_z = f(3);
    a.temp = f(2);
    a
}

#[test]
fn times_are_printed_as_display_prints_them() {
    let mut rng = Rng::new(11);
    for i in 0..100_000 {
        // 1970 .. ~2120, and a few far ones
        let us = (rng.next_u64() % (150 * 365 * 86_400 * 1_000_000)) as i64;
        let t = Timestamp(if i % 1000 == 0 { -us * 100 } else { us });
        let mut out = Vec::new();
        write_time(&mut out, t);
        assert_eq!(String::from_utf8(out).unwrap(), t.to_string(), "{}", t.0);
    }
}

#[test]
fn a_writer_kept_across_lines_writes_serde_jsons() {
    // the same devices again and again, the class and the statuses
    // changing under them, so the kept line start is taken, dropped
    // and made again
    let devices: Vec<Arc<str>> = ["/dev/imu0", "/dev/imu0", "a \"q\"", "/dev/serial/by-id/x"]
        .iter()
        .map(|d| Arc::from(*d))
        .collect();
    let mut rng = Rng::new(6);
    let mut w = AttWriter::default();
    let mut fast = Vec::new();
    // the kept fields repeat, change, go missing, and take values off
    // the fast path and signed zeros
    const SLOW: [Option<f64>; 6] = [
        Some(25.0),
        Some(-0.0),
        Some(0.0),
        None,
        Some(1.0 / 3.0),
        Some(0.01),
    ];
    for i in 0..20_000 {
        let mut a = random_att(&mut rng, "");
        if i % 5 != 0 {
            a.temp = SLOW[i / 9 % SLOW.len()];
            a.heading_unc_deg = SLOW[i / 4 % SLOW.len()];
        }
        a.device = devices[(i / 7 + i % 3) % devices.len()].clone();
        const STATUSES: [&str; 5] = ["N", "C", "N", "NC", "\""];
        a.mag_st = STATUSES[i / 5 % STATUSES.len()];
        if i % 11 == 0 {
            a.class = "ATTX";
        }
        fast.clear();
        write_att_with(&a, &mut fast, &mut w);
        let slow = serde_json::to_vec(&a).unwrap();
        assert_eq!(
            String::from_utf8_lossy(&fast),
            String::from_utf8_lossy(&slow),
            "record {i}"
        );
    }
}

#[test]
fn att_lines_are_byte_for_byte_serde_jsons() {
    let mut rng = Rng::new(5);
    for (i, dev) in ["/dev/imu0", "/tmp/a \"quoted\" \\ path", "ünï"]
        .iter()
        .cycle()
        .take(30_000)
        .enumerate()
    {
        let mut a = random_att(&mut rng, dev);
        // the status letters, and strings off the one-letter path
        const STATUSES: [&str; 8] = ["N", "C", "L", "P", "\"", "\\", "NC", ""];
        a.mag_st = STATUSES[i % STATUSES.len()];
        if i % 13 == 0 {
            a.class = if i % 2 == 0 { "AT\"T" } else { "ATTX" };
        }
        let mut fast = Vec::new();
        write_att_with(&a, &mut fast, &mut AttWriter::default());
        let slow = serde_json::to_vec(&a).unwrap();
        assert_eq!(
            String::from_utf8(fast).unwrap(),
            String::from_utf8(slow).unwrap(),
            "record {i}"
        );
    }
}
