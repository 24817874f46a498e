//! The calibrator's state saved and restored: a snapshot to continue
//! from after a restart, the state of a given calibration, and
//! restoring one.

use super::coverage::Coverage;
use super::model::Calibration;
use super::{state, Calibrator, CalibratorConfig, Engine};
use crate::time::Timestamp;

impl Calibrator {
    /// Everything needed to continue after a restart.
    pub fn snapshot(&self, device: &str, time: Timestamp) -> Option<state::CalState> {
        if let Some(h) = &self.home {
            // a provisional calibration is not saved: the kept one is
            let mut kept = self.clone();
            kept.home = None;
            h.saved().clone().restore(&mut kept);
            return kept.snapshot(device, time);
        }
        // learning started again after the calibration in use stopped
        // explaining the field: what is saved with it is what it was learnt
        // from (the new samples' estimator is rebuilt should the change last)
        let (engine, coverage) = match &self.stale_stash {
            Some(stash) => (&stash.0, &stash.1),
            None => (&self.engine, &self.coverage),
        };
        Some(state::CalState {
            format: state::FORMAT,
            estimator: self.cfg.estimator,
            device: device.to_string(),
            saved: time.to_string(),
            scale_counts: self.scale?,
            field_strength: self.cfg.field_strength,
            counters: self.counters,
            calibration: self.current.as_ref().map(state::SavedCalibration::of),
            stage: self.stage,
            sigma_deg: self.sigma_deg.filter(|s| s.is_finite()),
            sigma_fit_deg: self.sigma_fit_deg.filter(|s| s.is_finite()),
            misfit: self.misfit.filter(|m| m.is_finite()),
            trusted: self.trusted,
            engine: match engine {
                Engine::Rls(r) => state::EngineState::of_rls(r),
                Engine::Als(a) => state::EngineState::Als(a.clone()),
                Engine::Fixed => state::EngineState::Fixed,
            },
            cells: coverage.to_rows(),
            noise: self.noise.clone(),
            detector: self.detector.clone(),
            gyro_bias_dps: None,
            mounting: None,
        })
    }

    /// The state of a calibrator given `cal` (counts in, output units out)
    /// that has seen nothing yet: what `calibration import` saves, so the
    /// daemon starts from it.
    pub fn given_state(
        cfg: CalibratorConfig,
        cal: Calibration,
        device: &str,
        time: Timestamp,
    ) -> Option<state::CalState> {
        let sv = cal.m.singular_values().mean();
        if !cal.is_finite() || !(sv > 0.0) {
            return None;
        }
        let field = cfg.field_strength;
        let mut c = Calibrator::new(CalibratorConfig {
            prior: Some(cal),
            ..cfg
        });
        // counts of the field's radius
        c.scale = Some(field / sv);
        c.current = Some(cal);
        c.snapshot(device, time)
    }

    /// Continues from a saved state. Refused (with the reason) if it was
    /// made by another estimator or format, or is not internally sound;
    /// the calibrator is then unchanged.
    pub fn restore(&mut self, st: &state::CalState) -> Result<(), String> {
        if st.format != state::FORMAT {
            return Err(format!(
                "format {} (this build reads {})",
                st.format,
                state::FORMAT
            ));
        }
        if st.estimator != self.cfg.estimator {
            return Err(format!(
                "made by estimator \"{}\", configured \"{}\"",
                st.estimator.name(),
                self.cfg.estimator.name()
            ));
        }
        if !(st.scale_counts > 0.0) || !st.scale_counts.is_finite() || !(st.field_strength > 0.0) {
            return Err("scale or field strength not positive".into());
        }
        let engine = match &st.engine {
            state::EngineState::Rls {
                settings,
                xi,
                p,
                samples,
            } => Engine::Rls(
                state::EngineState::to_rls(settings, xi, p, *samples)
                    .ok_or("rls arrays of the wrong size")?,
            ),
            state::EngineState::Als(a) if a.moments.is_finite() => Engine::Als(a.clone()),
            state::EngineState::Als(_) => return Err("moments not finite".into()),
            state::EngineState::Fixed => Engine::Fixed,
        };
        // M carries the output unit: rescale if the field strength changed
        let unit = self.cfg.field_strength / st.field_strength;
        let current = st.calibration.as_ref().map(|c| {
            let mut c = c.to_calibration();
            c.m *= unit;
            c
        });
        if current.is_some_and(|c| !c.is_finite()) {
            return Err("calibration not finite".into());
        }
        self.engine = engine;
        self.scale = Some(st.scale_counts);
        self.current = current;
        self.counters = st.counters;
        self.learned_at_tick = st.counters.learned;
        self.stage = st.stage;
        self.sigma_deg = st.sigma_deg;
        self.sigma_fit_deg = st.sigma_fit_deg.or(st.sigma_deg);
        self.misfit = st.misfit;
        self.determined = current.is_some();
        self.stand_in_out_of_play();
        self.forget_stale();
        self.given = current.is_some();
        self.trusted = st.trusted;
        self.coverage = Coverage::from_rows(&st.cells);
        self.noise = st.noise.clone();
        self.detector = st.detector.clone();
        self.history.clear();
        self.last_tick = None;
        Ok(())
    }
}
