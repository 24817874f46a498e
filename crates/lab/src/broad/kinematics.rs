//! What a trial's own rows say of its magnetometer, independently of the
//! field's magnitude: how late it reads behind the gyro, and the hard iron
//! left in it, both from how the field turns against the body.
//!
//! A field fixed in the world turns in body axes as `ḃ = −ω × b`. With a
//! hard iron `h0` fixed to the body the reading is `h = b + h0`, so
//! `ḣ + ω × h = ω × h0`: a linear least-squares problem in `h0`, solved
//! over the movement phase. A reading that lags the gyro by `s` rows breaks
//! the relation; the lag is the shift of the magnetometer's rows against
//! the gyro's that leaves the smallest residual. Room gradients crossed by
//! a moving module and the gyro's scale error add to the residual too, so
//! the figures are the recording's account of itself, not a truth.

use super::data::Trial;
use nalgebra::{Matrix3, Vector3};

/// What [`gyro_seen`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct GyroSeen {
    /// Rows the magnetometer reads behind the gyro (refined between the
    /// whole shifts tried).
    pub lag_rows: f64,
    /// The hard iron at the whole shift nearest `lag_rows`, µT (the
    /// trial's units).
    pub h0_ut: Vector3<f64>,
    /// RMS distance of the estimates over consecutive windows from
    /// `h0_ut`, µT: how steady the hard iron is through the trial (`None`
    /// with fewer than two windows that turn enough).
    pub window_scatter_ut: Option<f64>,
    /// Movement rows used.
    pub rows: usize,
    /// Each window's estimate at that shift: its first and last row's
    /// time, s, and the hard iron if the window turns enough.
    pub windows: Vec<Window>,
}

/// One window's hard iron, [`GyroSeen::windows`].
#[derive(Clone, Debug, PartialEq)]
pub struct Window {
    /// The window's first and last row.
    pub first_row: usize,
    pub last_row: usize,
    /// Its hard iron, µT, if it turns about every axis enough.
    pub h0_ut: Option<Vector3<f64>>,
}

/// Whole shifts of the magnetometer tried, rows.
const MAX_LAG_ROWS: usize = 10;
/// The smallest mean of the normal matrix's least eigenvalue per row, rad²/s²,
/// for a window's estimate to count: turning about every axis.
const WINDOW_MIN_TURN: f64 = 0.05;

/// Share of the movement rows whose magnetometer reading repeats the row
/// before's (a magnetometer read slower than the rows come, held in
/// between).
pub fn held_share(trial: &Trial) -> f64 {
    let (mut held, mut moving) = (0usize, 0usize);
    for k in 1..trial.len() {
        if trial.movement[k] {
            moving += 1;
            held += usize::from(trial.mag_ut[k] == trial.mag_ut[k - 1]);
        }
    }
    if moving == 0 {
        0.0
    } else {
        held as f64 / moving as f64
    }
}

/// The mean gyro over the rows before the movement phase (its bias at
/// rest), zero if the trial starts moving.
fn rest_gyro(trial: &Trial) -> Vector3<f64> {
    let rest: Vec<Vector3<f64>> = trial
        .gyr_rad_s
        .iter()
        .zip(&trial.movement)
        .take_while(|(_, m)| !**m)
        .map(|(g, _)| Vector3::from(*g))
        .collect();
    if rest.is_empty() {
        return Vector3::zeros();
    }
    rest.iter().sum::<Vector3<f64>>() / rest.len() as f64
}

/// Running sums of a column of vectors, for means over spans in O(1).
fn prefix(v: impl Iterator<Item = Vector3<f64>>) -> Vec<Vector3<f64>> {
    let mut out = vec![Vector3::zeros()];
    for x in v {
        let last = out[out.len() - 1];
        out.push(last + x);
    }
    out
}

fn skew(w: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0)
}

/// Normal equations of `ḣ + ω × h = ω × h0`, and the residual's sum.
#[derive(Clone, Copy)]
struct Normal {
    ata: Matrix3<f64>,
    atb: Vector3<f64>,
    yy: f64,
    rows: usize,
}

impl Normal {
    fn new() -> Normal {
        Normal {
            ata: Matrix3::zeros(),
            atb: Vector3::zeros(),
            yy: 0.0,
            rows: 0,
        }
    }

    fn add(&mut self, w: &Vector3<f64>, y: &Vector3<f64>) {
        let a = skew(w);
        self.ata += a.transpose() * a;
        self.atb += a.transpose() * y;
        self.yy += y.norm_squared();
        self.rows += 1;
    }

    fn solve(&self) -> Option<Vector3<f64>> {
        self.ata.try_inverse().map(|i| i * self.atb)
    }

    /// Mean squared residual at the solution.
    fn residual(&self) -> Option<f64> {
        let h = self.solve()?;
        let r = self.yy - 2.0 * h.dot(&self.atb) + h.dot(&(self.ata * h));
        (self.rows > 0).then(|| r / self.rows as f64)
    }

    fn turns_enough(&self) -> bool {
        self.rows > 0
            && self.ata.symmetric_eigenvalues().min() / self.rows as f64 >= WINDOW_MIN_TURN
    }
}

/// The magnetometer's lag behind the gyro and the hard iron left in it,
/// from the movement rows of `trial`: derivatives and means over
/// `±half_span_s`, the gyro less its mean at rest, windows of `window_s`
/// for the scatter. `None` if no shift gives a determined solution.
pub fn gyro_seen(trial: &Trial, half_span_s: f64, window_s: f64) -> Option<GyroSeen> {
    let n = trial.len();
    let dt = trial.ts();
    let half = ((half_span_s * trial.rate_hz).round() as usize).max(1);
    let bias = rest_gyro(trial);
    let gyro = prefix(trial.gyr_rad_s.iter().map(|g| Vector3::from(*g) - bias));
    let mag = prefix(trial.mag_ut.iter().map(|m| Vector3::from(*m)));
    let span = (2 * half + 1) as f64;
    let mean = |p: &[Vector3<f64>], k: usize| (p[k + half + 1] - p[k - half]) / span;
    let window_rows = ((window_s * trial.rate_hz) as usize).max(1);
    // row k of the gyro against row k + s of the magnetometer: the normal
    // equations over all the movement and over each window
    let fit = |s: usize| {
        let mut all = Normal::new();
        let mut windows = Vec::new();
        let mut win = Normal::new();
        let mut first = half;
        let end = n.saturating_sub(half + s);
        for k in half..end {
            if k % window_rows == 0 && k > first {
                windows.push((first, k - 1, win));
                win = Normal::new();
                first = k;
            }
            if !trial.movement[k] {
                continue;
            }
            let j = k + s;
            let w = mean(&gyro, k);
            let h = mean(&mag, j);
            let hd = (Vector3::from(trial.mag_ut[j + half])
                - Vector3::from(trial.mag_ut[j - half]))
                / (2.0 * half as f64 * dt);
            let y = hd + w.cross(&h);
            all.add(&w, &y);
            win.add(&w, &y);
        }
        windows.push((first, end.saturating_sub(1).max(first), win));
        (all, windows)
    };
    let fits: Vec<_> = (0..=MAX_LAG_ROWS).map(fit).collect();
    let residuals: Vec<Option<f64>> = fits.iter().map(|(all, _)| all.residual()).collect();
    let (best, r_best) = residuals
        .iter()
        .enumerate()
        .filter_map(|(s, r)| r.map(|r| (s, r)))
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    // a parabola through the best shift and its neighbours
    let lag_rows = match (
        best.checked_sub(1).and_then(|s| residuals[s]),
        residuals.get(best + 1).copied().flatten(),
    ) {
        (Some(lo), Some(hi)) if lo + hi - 2.0 * r_best > 0.0 => {
            best as f64 + 0.5 * (lo - hi) / (lo + hi - 2.0 * r_best)
        }
        _ => best as f64,
    };
    let (all, windows) = &fits[best];
    let h0_ut = all.solve()?;
    let windows: Vec<Window> = windows
        .iter()
        .map(|(first_row, last_row, w)| Window {
            first_row: *first_row,
            last_row: *last_row,
            h0_ut: w.turns_enough().then(|| w.solve()).flatten(),
        })
        .collect();
    let spread: Vec<f64> = windows
        .iter()
        .filter_map(|w| w.h0_ut)
        .map(|h| (h - h0_ut).norm_squared())
        .collect();
    let window_scatter_ut =
        (spread.len() >= 2).then(|| (spread.iter().sum::<f64>() / spread.len() as f64).sqrt());
    Some(GyroSeen {
        lag_rows,
        h0_ut,
        window_scatter_ut,
        rows: all.rows,
        windows,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    /// A module turning about all three axes in a uniform field, with a
    /// hard iron from row `h0_from` on and a magnetometer `lag` rows behind
    /// the gyro, each reading held for `hold_every` rows.
    fn turning(h0: Vector3<f64>, h0_from: usize, lag: usize, hold_every: usize) -> Trial {
        let rate = 100.0;
        let n: usize = 6000;
        let b_enu = Vector3::new(0.0, 16.0, -41.0);
        let mut q = UnitQuaternion::identity();
        let mut t = Trial::empty("synthetic", rate);
        let mut field = Vec::new();
        for k in 0..n {
            let s = k as f64 / rate;
            let rate_at = |s: f64| {
                Vector3::new(
                    0.8 * (0.7 * s).sin(),
                    0.6 * (0.9 * s).cos(),
                    1.2 * (0.5 * s + 1.0).sin(),
                )
            };
            let (w, w_mid) = if k < 200 {
                (Vector3::zeros(), Vector3::zeros())
            } else {
                (rate_at(s), rate_at(s + 0.5 / rate))
            };
            let iron = if k >= h0_from { h0 } else { Vector3::zeros() };
            field.push(q.inverse() * b_enu + iron);
            t.t_s.push(s);
            t.gyr_rad_s.push(w.into());
            t.acc_m_s2.push([0.0, 0.0, 9.8]);
            t.ref_q.push(None);
            t.movement.push(k >= 200);
            // the body turns to the next row at the rate midway
            q *= UnitQuaternion::from_scaled_axis(w_mid / rate);
        }
        for k in 0..n {
            let src = k.saturating_sub(lag);
            let held = src - src % hold_every.max(1);
            t.mag_ut.push(field[held].into());
        }
        t
    }

    #[test]
    fn the_hard_iron_and_the_lag_are_found_from_the_turning_alone() {
        let h0 = Vector3::new(1.5, -0.8, 2.0);
        let t = turning(h0, 0, 3, 1);
        let seen = gyro_seen(&t, 0.04, 10.0).expect("determined");
        assert!((seen.h0_ut - h0).norm() < 0.1, "{}", seen.h0_ut);
        assert!((seen.lag_rows - 3.0).abs() < 0.3, "{}", seen.lag_rows);
        assert!(
            seen.window_scatter_ut.is_some_and(|s| s < 0.1),
            "{:?}",
            seen.window_scatter_ut
        );
        // taken at the gyro's rows, the field's turning is not fitted as well
        let none = gyro_seen(&turning(h0, 0, 0, 1), 0.04, 10.0).expect("determined");
        assert!(none.lag_rows.abs() < 0.3, "{}", none.lag_rows);
    }

    #[test]
    fn readings_held_between_rows_are_counted() {
        let t = turning(Vector3::zeros(), 0, 0, 2);
        let share = held_share(&t);
        assert!((share - 0.5).abs() < 0.01, "{share}");
        let seen = gyro_seen(&t, 0.04, 10.0).expect("determined");
        assert!(seen.h0_ut.norm() < 0.1, "{}", seen.h0_ut);
    }

    #[test]
    fn a_hard_iron_that_comes_is_seen_in_the_windows_after_it() {
        let h0 = Vector3::new(0.5, 1.0, -4.0);
        let t = turning(h0, 2500, 3, 1);
        let seen = gyro_seen(&t, 0.04, 10.0).expect("determined");
        assert_eq!(seen.windows.len(), 6);
        // the window the step falls in (at 25 s) sees it as a turn of the field
        let start_s = |w: &Window| t.t_s[w.first_row];
        let end_s = |w: &Window| t.t_s[w.last_row];
        for w in seen
            .windows
            .iter()
            .filter(|w| end_s(w) < 29.0 || start_s(w) >= 30.0)
        {
            let expected = if start_s(w) >= 30.0 {
                h0
            } else {
                Vector3::zeros()
            };
            let got = w.h0_ut.expect("each window turns");
            assert!((got - expected).norm() < 0.15, "{w:?}");
        }
        assert!(seen.window_scatter_ut.is_some_and(|s| s > 1.0));
    }
}
