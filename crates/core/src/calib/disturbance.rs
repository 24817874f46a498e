//! Magnetic disturbance detector: the calibrated field's magnitude, or its
//! angle below the horizontal (dip), away from what was learned.
//!
//! Entering needs one sample beyond a margin; leaving needs `hold` samples in
//! a row inside half the margin (hysteresis). The reference dip is learned
//! while undisturbed. The detector only runs once the calibration is trusted:
//! before that the magnitude of the calibrated field says nothing.

/// The field against what was learned.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Disturbance {
    /// As learned.
    None,
    /// Field weaker than learned (or dip off with a weaker field).
    Low,
    /// Field stronger than learned (or dip off with a stronger field).
    High,
}

/// Margins of the disturbance test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DisturbanceConfig {
    /// Magnitude margin, % of the field.
    pub magnitude_pct: f64,
    /// Dip margin, degrees; 0 turns the dip test off.
    pub dip_deg: f64,
    /// Calm samples in a row before a disturbance is over.
    pub hold_samples: u32,
}

impl Default for DisturbanceConfig {
    fn default() -> DisturbanceConfig {
        DisturbanceConfig {
            magnitude_pct: 10.0,
            dip_deg: 10.0,
            hold_samples: 5,
        }
    }
}

/// Weight of a new sample in the reference dip.
const DIP_WEIGHT: f64 = 0.01;
/// Undisturbed samples before the dip test starts.
const DIP_MIN_SAMPLES: u32 = 50;

/// The disturbance test: the field's magnitude and dip against the learned (or configured) ones, with a hold before it clears.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Detector {
    state: Option<Disturbance>,
    calm: u32,
    /// The reference dip, degrees, learned from undisturbed samples or configured.
    pub dip_ref_deg: Option<f64>,
    dip_n: u32,
}

impl Detector {
    /// A detector that already knows the dip to expect (from the World
    /// Magnetic Model); `None` learns it from the data.
    pub fn expecting(dip_deg: Option<f64>) -> Detector {
        Detector {
            dip_ref_deg: dip_deg.filter(|d| d.is_finite()),
            dip_n: if dip_deg.is_some() {
                DIP_MIN_SAMPLES
            } else {
                0
            },
            ..Detector::default()
        }
    }

    /// `ratio` = |calibrated field| / expected; `dip_deg` if attitude is known.
    pub fn update(
        &mut self,
        cfg: &DisturbanceConfig,
        armed: bool,
        ratio: f64,
        dip_deg: Option<f64>,
    ) -> Disturbance {
        if !armed || !ratio.is_finite() {
            self.state = None;
            self.calm = 0;
            return Disturbance::None;
        }
        let dev_pct = (ratio - 1.0) * 100.0;
        let dip_dev = match (dip_deg, self.dip_ref_deg) {
            (Some(d), Some(r)) if cfg.dip_deg > 0.0 && self.dip_n >= DIP_MIN_SAMPLES => {
                (d - r).abs()
            }
            _ => 0.0,
        };
        let side = if dev_pct < 0.0 {
            Disturbance::Low
        } else {
            Disturbance::High
        };
        let beyond =
            dev_pct.abs() > cfg.magnitude_pct || (cfg.dip_deg > 0.0 && dip_dev > cfg.dip_deg);
        let calm = dev_pct.abs() < cfg.magnitude_pct / 2.0
            && (cfg.dip_deg <= 0.0 || dip_dev < cfg.dip_deg / 2.0);
        let disturbed = match self.state {
            Some(_) if calm => {
                self.calm += 1;
                self.calm < cfg.hold_samples
            }
            Some(_) => {
                self.calm = 0;
                true
            }
            None => beyond,
        };
        if disturbed {
            self.state = Some(side);
            side
        } else {
            self.state = None;
            self.calm = 0;
            if let Some(d) = dip_deg {
                let r = self.dip_ref_deg.get_or_insert(d);
                *r += DIP_WEIGHT.max(1.0 / f64::from(self.dip_n + 1)) * (d - *r);
                self.dip_n = self.dip_n.saturating_add(1);
            }
            Disturbance::None
        }
    }

    /// Enters a disturbance on `side` found by another test; it is left
    /// as any other.
    pub fn enter(&mut self, side: Disturbance) -> Disturbance {
        self.state = Some(side);
        self.calm = 0;
        side
    }

    /// The current judgement.
    pub fn state(&self) -> Disturbance {
        self.state.unwrap_or(Disturbance::None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn enters_at_once_and_leaves_after_the_hold() {
        let cfg = DisturbanceConfig::default();
        let mut d = Detector::default();
        for _ in 0..100 {
            assert_eq!(d.update(&cfg, true, 1.01, Some(60.0)), Disturbance::None);
        }
        assert_eq!(d.update(&cfg, true, 1.30, Some(60.0)), Disturbance::High);
        // between half the margin and the margin: still disturbed
        assert_eq!(d.update(&cfg, true, 1.07, Some(60.0)), Disturbance::High);
        for i in 0..cfg.hold_samples {
            let s = d.update(&cfg, true, 1.0, Some(60.0));
            assert_eq!(
                s == Disturbance::None,
                i + 1 == cfg.hold_samples,
                "calm sample {i}"
            );
        }
        assert_eq!(d.update(&cfg, true, 0.8, Some(60.0)), Disturbance::Low);
    }

    #[test]
    fn dip_change_alone_is_a_disturbance() {
        let cfg = DisturbanceConfig::default();
        let mut d = Detector::default();
        for _ in 0..100 {
            d.update(&cfg, true, 1.0, Some(60.0));
        }
        assert!((d.dip_ref_deg.unwrap() - 60.0).abs() < 1e-9);
        assert_eq!(d.update(&cfg, true, 0.99, Some(75.0)), Disturbance::Low);
        // unarmed: nothing is flagged
        assert_eq!(d.update(&cfg, false, 2.0, Some(0.0)), Disturbance::None);
    }
}
