//! Results never depend on how fast bytes arrive: the same stream fed as fast
//! as the daemon takes it and fed at 50x real time gives identical records.

use crate::common;

use headingd_lab::sim::Scenario;
use serde_json::Value;

/// Records without the `device` field, which names each run's own pty.
fn strip(records: &[Value]) -> Vec<Value> {
    records
        .iter()
        .map(|r| {
            let mut r = r.clone();
            if let Some(o) = r.as_object_mut() {
                o.remove("device");
            }
            r
        })
        .collect()
}

fn assert_same(a: &[Value], b: &[Value], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: counts differ");
    let (a, b) = (strip(a), strip(b));
    if let Some(i) = (0..a.len()).find(|&i| a[i] != b[i]) {
        panic!("{what} {i} differs:\n  {}\n  {}", a[i], b[i]);
    }
}

#[test]
fn same_records_at_any_speed() {
    let sc = Scenario::tumble();
    let fast = common::run(&sc, 5, 0.0);
    let paced = common::run(&sc, 5, 50.0);
    common::assert_complete(&fast);
    common::assert_complete(&paced);
    assert_same(&fast.att_json, &paced.att_json, "ATT");
    assert_same(&fast.cal, &paced.cal, "CAL");
}
