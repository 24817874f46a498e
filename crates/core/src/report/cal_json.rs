//! The `CAL` line written by hand, with the same fixed-buffer writer as
//! `ATT`: byte for byte what serde_json writes for [`Cal`] (the tests
//! compare the two on many random records). A field added to [`Cal`] or to
//! [`CalCounters`] does not compile here until it is written.

use super::cal::Cal;
use super::fast_json::{tail_str, Tail, TailBuf};
use crate::calib::disturbance::Disturbance;
use crate::calib::CalCounters;

/// What a writer of many `CAL` lines keeps from one to the next: the
/// buffer they are gathered in (zeroed once), and the bytes of the last `M`
/// and `H0` written with the bit patterns of their numbers. Those numbers
/// mostly take serde_json's general path (seven significant digits) and
/// mostly repeat from one CAL to the next, so their bytes are made once and
/// given again while they are the same.
#[derive(Clone, Debug, Default)]
pub struct CalJsonMemo {
    buf: TailBuf,
    last: Option<([u64; 12], Vec<u8>)>,
}

/// Appends `c` as one JSON object (no newline), byte for byte what
/// `serde_json::to_writer(out, c)` writes; `memo` keeps its calibration's
/// bytes for the next one.
pub fn write_cal(c: &Cal, out: &mut Vec<u8>, memo: &mut CalJsonMemo) {
    let Cal {
        class,
        device,
        time,
        estimator,
        state,
        mag_st,
        stage,
        counters,
        scale_counts,
        field_strength,
        m,
        h0,
        coverage,
        residual,
        residual_pct,
        heading_sigma_deg,
        n_bound_deg,
        model_misfit_pct,
        determined,
        noise_counts,
        change_deg,
        disturbance,
        provisional_s,
        heading_note,
    } = c;
    let CalCounters {
        learned,
        rejected_invalid,
        rejected_magnitude,
        rejected_duplicate,
        rejected_disturbance,
        unusable_fits,
        relearned,
        stale_restarts,
    } = counters;
    out.reserve(1024 + device.len());
    let CalJsonMemo { buf, last } = memo;
    let mut t = Tail::new(buf);
    t.put(b"{\"class\":");
    tail_str(&mut t, out, class);
    t.put(b",\"device\":");
    tail_str(&mut t, out, device);
    t.put(b",\"time\":");
    t.time(*time);
    t.put(b",\"estimator\":");
    tail_str(&mut t, out, estimator);
    t.put(b",\"state\":");
    tail_str(&mut t, out, state);
    t.put(b",\"mag_st\":");
    tail_str(&mut t, out, mag_st);
    if let Some(s) = stage {
        t.put(b",\"stage\":");
        tail_str(&mut t, out, s);
    }
    // flattened into the record, in their declared order
    for (key, n) in [
        (&b",\"learned\":"[..], learned),
        (b",\"rejected_invalid\":", rejected_invalid),
        (b",\"rejected_magnitude\":", rejected_magnitude),
        (b",\"rejected_duplicate\":", rejected_duplicate),
        (b",\"rejected_disturbance\":", rejected_disturbance),
        (b",\"unusable_fits\":", unusable_fits),
        (b",\"relearned\":", relearned),
        (b",\"stale_restarts\":", stale_restarts),
    ] {
        t.put(key);
        t.uint(*n);
    }
    t.flush(out);
    t.field(b",\"scale_counts\":", *scale_counts);
    t.put(b",\"field_strength\":");
    t.num(*field_strength);
    calibration(&mut t, m, h0, last);
    t.flush(out);
    t.put(b",\"coverage\":");
    t.num(*coverage);
    t.field(b",\"residual\":", *residual);
    t.field(b",\"residual_pct\":", *residual_pct);
    t.field(b",\"heading_sigma_deg\":", *heading_sigma_deg);
    t.put(b",\"n_bound_deg\":");
    t.num(*n_bound_deg);
    t.field(b",\"model_misfit_pct\":", *model_misfit_pct);
    t.put(if *determined {
        b",\"determined\":true"
    } else {
        b",\"determined\":false"
    });
    if let Some(n) = noise_counts {
        t.put(b",\"noise_counts\":");
        t.array3(n);
    }
    t.field(b",\"change_deg\":", *change_deg);
    t.put(match disturbance {
        Disturbance::None => b",\"disturbance\":\"none\"",
        Disturbance::Low => b",\"disturbance\":\"low\"",
        Disturbance::High => b",\"disturbance\":\"high\"",
    });
    t.field(b",\"provisional_s\":", *provisional_s);
    if let Some(note) = heading_note {
        t.put(b",\"heading_note\":");
        tail_str(&mut t, out, note);
    }
    t.put(b"}");
    t.flush(out);
}

/// `,"M":[[..],[..],[..]]` and `,"H0":[..]`, each when present; both
/// present, the bytes `last` kept when they are the same numbers.
fn calibration(
    t: &mut Tail<'_>,
    m: &Option<[[f64; 3]; 3]>,
    h0: &Option<[f64; 3]>,
    last: &mut Option<([u64; 12], Vec<u8>)>,
) {
    let (Some(m), Some(h0)) = (m, h0) else {
        write_calibration(t, m, h0);
        return;
    };
    let mut key = [0u64; 12];
    for (k, v) in key.iter_mut().zip(m.iter().flatten().chain(h0.iter())) {
        *k = v.to_bits();
    }
    match last {
        Some((k, bytes)) if *k == key => t.put(bytes),
        _ => {
            let start = t.len();
            write_calibration(t, &Some(*m), &Some(*h0));
            *last = Some((key, t.since(start).to_vec()));
        }
    }
}

/// `,"M":[[..],[..],[..]]` and `,"H0":[..]`, each when present.
fn write_calibration(t: &mut Tail<'_>, m: &Option<[[f64; 3]; 3]>, h0: &Option<[f64; 3]>) {
    if let Some(m) = m {
        t.put(b",\"M\":[");
        for (i, row) in m.iter().enumerate() {
            if i > 0 {
                t.put(b",");
            }
            t.array3(row);
        }
        t.put(b"]");
    }
    if let Some(h) = h0 {
        t.put(b",\"H0\":");
        t.array3(h);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;
    use crate::time::Timestamp;

    fn random_cal(rng: &mut Rng, device: &str) -> Cal {
        let mut pick = |n: u64| rng.next_u64() % n;
        let (e, s, st, d) = (pick(2), pick(3), pick(4), pick(3));
        let counters = CalCounters {
            learned: rng.next_u64() >> (rng.next_u64() % 64),
            rejected_invalid: rng.next_u64() % 1000,
            rejected_magnitude: rng.next_u64() >> 40,
            rejected_duplicate: rng.next_u64(),
            rejected_disturbance: 0,
            unusable_fits: rng.next_u64() % 3,
            relearned: rng.next_u64() % 2,
            stale_restarts: rng.next_u64() % 2,
        };
        let mut num = |d: i32| {
            let x = (rng.uniform() - 0.5) * 10f64.powi((rng.next_u64() % 10) as i32 - 4);
            match rng.next_u64() % 10 {
                0 => f64::NAN,
                1 => 0.0,
                2 => x, // unrounded
                _ => crate::report::round(x, d),
            }
        };
        let mut cal = Cal {
            class: "CAL",
            device: device.into(),
            time: Timestamp(0),
            estimator: ["als", "rls"][e as usize],
            state: ["calibrating", "calibrated", "disturbed"][s as usize],
            mag_st: ["C", "N", "L", "H"][st as usize],
            stage: None,
            counters,
            scale_counts: Some(num(3)),
            field_strength: num(1),
            m: Some([0, 1, 2].map(|_| [num(7), num(6), num(9)])),
            h0: Some([num(2), num(3), num(4)]),
            coverage: num(3),
            residual: Some(num(6)),
            residual_pct: Some(num(4)),
            heading_sigma_deg: Some(num(3)),
            n_bound_deg: num(2),
            model_misfit_pct: Some(num(3)),
            determined: pick_of_bool(e + s + st),
            noise_counts: Some([num(2), num(2), num(2)]),
            change_deg: Some(num(4)),
            disturbance: [Disturbance::None, Disturbance::Low, Disturbance::High][d as usize],
            provisional_s: Some(num(1)),
            heading_note: None,
        };
        cal.time = Timestamp((rng.next_u64() >> 12) as i64);
        // each optional field absent now and then
        let mut absent = || rng.next_u64() % 3 == 0;
        if !absent() {
            cal.stage = Some(["sphere", "diagonal", "full"][(pick_of(&cal) % 3) as usize]);
        }
        if absent() {
            cal.scale_counts = None;
        }
        if absent() {
            cal.m = None;
        }
        if absent() {
            cal.h0 = None;
        }
        if absent() {
            cal.residual = None;
        }
        if absent() {
            cal.residual_pct = None;
        }
        if absent() {
            cal.heading_sigma_deg = None;
        }
        if absent() {
            cal.noise_counts = None;
        }
        if absent() {
            cal.change_deg = None;
        }
        if absent() {
            cal.model_misfit_pct = None;
        }
        if absent() {
            cal.provisional_s = None;
        }
        if !absent() {
            cal.heading_note = Some("no declination: set heading.declination_deg or [location]");
        }
        cal
    }

    fn pick_of_bool(n: u64) -> bool {
        n % 2 == 0
    }

    fn pick_of(c: &Cal) -> u64 {
        c.counters.learned ^ c.counters.rejected_duplicate
    }

    /// `write_cal` writes `c` as serde_json does (with what `memo` kept).
    fn assert_same_as_serde(c: &Cal, memo: &mut CalJsonMemo, what: &str) {
        let mut fast = Vec::new();
        write_cal(c, &mut fast, memo);
        let slow = serde_json::to_vec(c).unwrap();
        assert_eq!(
            String::from_utf8(fast).unwrap(),
            String::from_utf8(slow).unwrap(),
            "{what}"
        );
    }

    #[test]
    fn cal_lines_are_byte_for_byte_serde_jsons() {
        let mut rng = Rng::new(17);
        let mut memo = CalJsonMemo::default();
        for (i, dev) in ["/dev/imu0", "/tmp/a \"quoted\" \\ path", "ünï"]
            .iter()
            .cycle()
            .take(30_000)
            .enumerate()
        {
            let mut c = random_cal(&mut rng, dev);
            assert_same_as_serde(&c, &mut memo, &format!("record {i}"));
            // the same calibration again (the kept bytes), with the
            // numbers before it changed, and with a zero's sign flipped
            c.scale_counts = c.scale_counts.map(|s| s * 10.0);
            c.field_strength = -c.field_strength;
            if i % 3 == 0 {
                if let Some(m) = &mut c.m {
                    m[1][1] = -0.0;
                }
            }
            for _ in 0..2 {
                assert_same_as_serde(&c, &mut memo, &format!("record {i}, again"));
                if let Some(m) = &mut c.m {
                    m[1][1] = 0.0;
                }
            }
        }
    }

    #[test]
    fn cal_of_a_live_calibrator_is_serde_jsons() {
        use crate::calib::{Calibrator, CalibratorConfig};
        let mut cal = Calibrator::new(CalibratorConfig::default());
        let mut memo = super::super::cal::CalMemo::default();
        let mut kept = CalJsonMemo::default();
        let mut rng = Rng::new(3);
        let mut with_m = 0;
        for i in 0..3000 {
            let (a, b) = (
                rng.uniform() * std::f64::consts::TAU,
                (rng.uniform() - 0.5) * 3.1,
            );
            let raw = nalgebra::Vector3::new(
                300.0 * b.cos() * a.cos() + 40.0,
                280.0 * b.cos() * a.sin() - 25.0,
                310.0 * b.sin() + 10.0,
            );
            let t = Timestamp(i * 10_000);
            cal.update(&raw, None, t);
            if i % 250 == 0 {
                let c = Cal::from_calibrator("/dev/imu0".into(), t, &cal, &mut memo);
                let mut fast = Vec::new();
                write_cal(&c, &mut fast, &mut kept);
                assert_eq!(fast, serde_json::to_vec(&c).unwrap(), "sample {i}");
                with_m += usize::from(c.m.is_some());
            }
        }
        assert!(with_m > 0, "no calibration was reached");
    }
}
