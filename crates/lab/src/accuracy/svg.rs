//! A small SVG line chart: heading error against time, one line per series.
//! Written by hand: a polyline per series and a few axis labels are all the
//! chart needs, not a plotting library.

use std::fmt::Write;

pub struct Series<'a> {
    pub label: &'a str,
    pub colour: &'a str,
    /// `(t_s, |error| degrees)`; `None` where there was no heading.
    pub points: &'a [(f64, Option<f64>)],
}

/// `y_max` clips the vertical axis (degrees); `marks` draws horizontal
/// reference lines (targets).
pub fn chart(
    title: &str,
    t_max: f64,
    y_max: f64,
    marks: &[(f64, &str)],
    series: &[Series],
) -> String {
    let (w, h, left, right, top, bottom) = (900.0, 420.0, 60.0, 20.0, 40.0, 50.0);
    let x = |t: f64| left + t / t_max * (w - left - right);
    let y = |e: f64| top + (1.0 - e.min(y_max) / y_max) * (h - top - bottom);
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        s,
        r#"<text x="{}" y="22" font-size="15">{title}</text>"#,
        left
    );
    // axes and grid
    for k in 0..=5 {
        let e = y_max * f64::from(k) / 5.0;
        let _ = writeln!(
            s,
            r##"<line x1="{left}" x2="{}" y1="{:.1}" y2="{:.1}" stroke="#ddd"/><text x="{}" y="{:.1}" text-anchor="end">{e:.0}°</text>"##,
            w - right,
            y(e),
            y(e),
            left - 6.0,
            y(e) + 4.0
        );
    }
    let step = if t_max > 100.0 { 20.0 } else { 10.0 };
    let mut t = 0.0;
    while t <= t_max + 1e-9 {
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{}" text-anchor="middle">{t:.0}</text>"#,
            x(t),
            h - bottom + 18.0
        );
        t += step;
    }
    let _ = writeln!(
        s,
        r#"<text x="{}" y="{}" text-anchor="middle">time, s</text>"#,
        (left + w - right) / 2.0,
        h - 8.0
    );
    for (e, label) in marks {
        let _ = writeln!(
            s,
            r##"<line x1="{left}" x2="{}" y1="{:.1}" y2="{:.1}" stroke="#888" stroke-dasharray="5,4"/><text x="{}" y="{:.1}" text-anchor="end" fill="#555">{label}</text>"##,
            w - right,
            y(*e),
            y(*e),
            w - right - 4.0,
            y(*e) - 4.0
        );
    }
    for (i, se) in series.iter().enumerate() {
        // one polyline per run of samples that have a heading
        let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        // at most ~3000 points a series: a chart, not a data file
        let step = se.points.len().div_ceil(3000).max(1);
        for (t, e) in se.points.iter().step_by(step) {
            match e {
                Some(e) => runs.last_mut().map(|r| r.push((*t, e.abs()))).unwrap_or(()),
                None if runs.last().is_some_and(|r| !r.is_empty()) => runs.push(Vec::new()),
                None => {}
            }
        }
        for r in runs.iter().filter(|r| r.len() > 1) {
            let pts: Vec<String> = r
                .iter()
                .map(|(t, e)| format!("{:.1},{:.1}", x(*t), y(*e)))
                .collect();
            let _ = writeln!(
                s,
                r#"<polyline fill="none" stroke="{}" stroke-width="1.2" points="{}"/>"#,
                se.colour,
                pts.join(" ")
            );
        }
        let ly = top + 16.0 * i as f64 + 10.0;
        let _ = writeln!(
            s,
            r#"<line x1="{}" x2="{}" y1="{ly}" y2="{ly}" stroke="{}" stroke-width="3"/><text x="{}" y="{}">{}</text>"#,
            w - right - 240.0,
            w - right - 215.0,
            se.colour,
            w - right - 210.0,
            ly + 4.0,
            se.label
        );
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_one_polyline_per_unbroken_run() {
        let pts = [
            (0.0, None),
            (1.0, Some(1.0)),
            (2.0, Some(-2.0)),
            (3.0, None),
            (4.0, Some(0.5)),
            (5.0, Some(0.4)),
        ];
        let svg = chart(
            "t",
            5.0,
            10.0,
            &[(1.5, "1.5°")],
            &[Series {
                label: "a",
                colour: "red",
                points: &pts,
            }],
        );
        assert_eq!(svg.matches("<polyline").count(), 2);
        assert!(svg.starts_with("<svg") && svg.ends_with("</svg>\n"));
    }
}
