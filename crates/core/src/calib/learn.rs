//! Learning from one reading: the normalisation scale settled from the
//! first readings, then each reading gated (refused, learned on the
//! side, or learned) by the estimator.

use super::disturbance::Disturbance;
use super::{relearn, Calibrator, Engine, MIN_POINTS};
use crate::time::Timestamp;
use nalgebra::Vector3;

/// Largest change between two consecutive readings, as a fraction of
/// their magnitude, for the second to confirm the first.
const JUMP_FRACTION: f64 = 0.5;
/// Readings after which, if no two consecutive ones agreed, the scale is
/// their median magnitude.
const SCALE_READINGS: usize = 10;

/// One reading as the calibrator judged it, kept until it is learned from.
#[derive(Clone, Copy, Debug)]
pub(super) struct Seen {
    pub(super) raw: Vector3<f64>,
    /// The judgement served.
    pub(super) dist: Disturbance,
    /// The disturbance test's own (`dist` may hold a change past it).
    pub(super) flagged: Disturbance,
    pub(super) ratio: f64,
    /// Whether a flagged reading is refused (the fit is trusted or given).
    pub(super) gating: bool,
    pub(super) time: Timestamp,
}

/// Whether two consecutive readings could both be the field (before the
/// scale is known, the smaller magnitude is the scale).
fn agree(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
    (a - b).norm() <= JUMP_FRACTION * a.norm().min(b.norm())
}

impl Calibrator {
    /// Decides the normalisation scale from the first readings: the
    /// magnitude of the first one the next reading agrees with (a bad frame
    /// first is neither the scale nor learned from), or, when no two of the
    /// first [`SCALE_READINGS`] agree (readings far apart, as a scattered
    /// cloud gives), their median magnitude, learning those near it.
    pub(super) fn settle_scale(&mut self, seen: Seen) {
        if let Some(last) = self.unconfirmed.last().copied() {
            if agree(&last.raw, &seen.raw) {
                let scale = last.raw.norm();
                self.scale = Some(scale);
                self.reject_unconfirmed(self.unconfirmed.len() as u64 - 1);
                self.learn(&last, scale);
                self.learn(&seen, scale);
                return;
            }
        }
        self.unconfirmed.push(seen);
        if self.unconfirmed.len() < SCALE_READINGS {
            return;
        }
        let mut norms: Vec<f64> = self.unconfirmed.iter().map(|s| s.raw.norm()).collect();
        norms.sort_by(f64::total_cmp);
        let scale = norms[norms.len() / 2];
        self.scale = Some(scale);
        for s in std::mem::take(&mut self.unconfirmed) {
            let n = s.raw.norm();
            if n >= 0.5 * scale && n <= 2.0 * scale {
                self.learn(&s, scale);
            } else {
                self.reject_unconfirmed(1);
            }
        }
    }

    /// Counts readings refused before the scale was known.
    fn reject_unconfirmed(&mut self, n: u64) {
        self.unconfirmed.clear();
        if !self.fixed {
            self.counters.rejected_magnitude += n;
        }
    }

    /// Learns from one reading (already judged by the disturbance test)
    /// at the normalisation `scale`.
    pub(super) fn learn(&mut self, seen: &Seen, scale: f64) {
        let Seen {
            raw,
            dist,
            flagged,
            ratio,
            gating,
            time,
        } = *seen;
        let h = raw / scale;
        let field = self.cfg.field_strength;
        let rest_armed = self.rest.armed();
        // while a large change from the field at rest lasts, what seems
        // calm may be the change passing through the old magnitude
        let refused = dist != Disturbance::None && gating
            || self.rest.large_change(self.challenger.is_some())
            // a calibration that no longer explains the field does not
            // learn what may be passing (a bridge, a tunnel): what lasts
            // is learnt afresh ([`super::stale`])
            || self.stale_now && !self.learning_afresh();
        match &mut self.engine {
            _ if self.fixed => {}
            Engine::Rls(r) => {
                // the paper learns from every sample
                r.update(&h);
                self.counters.learned += 1;
                self.coverage.add(&h);
                if self.coverage.points() >= MIN_POINTS {
                    match r.quadric().to_calibration(scale, field) {
                        Ok(c) => self.current = Some(c),
                        Err(_) => self.counters.unusable_fits += 1,
                    }
                }
            }
            Engine::Als(a) => {
                if dist != Disturbance::None {
                    // a change that lasts is learned on the side
                    self.challenger
                        .get_or_insert_with(|| {
                            if rest_armed {
                                relearn::Challenger::from_rest(a.settings, time)
                            } else {
                                relearn::Challenger::new(a.settings, time)
                            }
                        })
                        .learn(&raw, &h, field, time, flagged);
                } else if self.challenger.as_ref().is_some_and(|c| c.gone(time)) {
                    self.challenger = None;
                }
                if !refused {
                    a.observe(&raw, field);
                }
                if refused {
                    self.counters.rejected_disturbance += 1;
                } else if gating && ((ratio - 1.0) * 100.0).abs() > self.cfg.gate_pct {
                    self.counters.rejected_magnitude += 1;
                } else if self.coverage.count(&h) >= a.settings.duplicate_cap {
                    self.counters.rejected_duplicate += 1;
                } else {
                    a.learn(&h);
                    self.coverage.add(&h);
                    self.counters.learned += 1;
                }
            }
            Engine::Fixed => {}
        }
    }
}
