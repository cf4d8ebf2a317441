//! The controller on its sample clock: samples t_k = t0 + k T taken inside each
//! communication step with the inputs of its start, and the elevator moment from the
//! held deflection. Free of FFI; this is also the FMU state.

use serde::{Deserialize, Serialize};

use crate::controller::{Controller, Inputs, Params};

/// At most this many samples per communication step (a step that would need more is
/// refused, the state untouched).
pub const MAX_SAMPLES_PER_STEP: u64 = 1_000_000;

/// The sampled autopilot: controller, held inputs and its sample clock.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Autopilot {
    /// Controller (with its parameters).
    pub ctl: Controller,
    /// Controller inputs.
    pub inputs: Inputs,
    /// Start time t0, s.
    pub start_time: f64,
    /// Index of the next sample.
    pub next_sample: u64,
}

impl Default for Autopilot {
    fn default() -> Self {
        Self {
            ctl: Controller::new(Params::default()),
            inputs: Inputs::default(),
            start_time: 0.0,
            next_sample: 0,
        }
    }
}

impl Autopilot {
    /// The elevator moment M_elev = M_trim + k_δ(U²) δ, N m, at the current inputs'
    /// speed.
    pub fn m_elev(&self) -> f64 {
        self.inputs.M_trim + self.k_delta() * self.ctl.out.delta
    }

    /// The elevator authority k_δ = ½ ρ U² S_ref l_ref C_Mdelta at the current inputs'
    /// speed, N m/rad.
    pub fn k_delta(&self) -> f64 {
        self.ctl.params.moment_per_rad(self.inputs.speed2())
    }

    fn sample_time(&self, k: u64) -> f64 {
        self.start_time + k as f64 * self.ctl.params.sample_period
    }

    /// Take every sample t_k with t ≤ t_k < t + h (within a tolerance; a sample on
    /// t + h is taken by the next step, with the inputs of that communication point).
    /// More than [`MAX_SAMPLES_PER_STEP`] samples is refused with the state unchanged.
    pub fn step(&mut self, t: f64, h: f64) -> Result<(), String> {
        let t_end = t + h;
        let tol = (1e-9 * self.ctl.params.sample_period).max(4.0 * f64::EPSILON * t_end.abs());
        let mut k = self.next_sample;
        while self.sample_time(k) < t_end - tol {
            k += 1;
            if k - self.next_sample > MAX_SAMPLES_PER_STEP {
                return Err(format!(
                    "the step would take more than {MAX_SAMPLES_PER_STEP} samples; take shorter steps"
                ));
            }
        }
        for _ in self.next_sample..k {
            self.ctl.sample(&self.inputs);
        }
        self.next_sample = k;
        Ok(())
    }

    /// Check a restored autopilot: the controller, the inputs against their
    /// declaration, a finite start time.
    pub fn validate(&self) -> Result<(), String> {
        self.ctl.validate()?;
        self.inputs
            .check_fields()
            .map_err(|(name, v, why)| format!("input `{name}` = {v} {why}"))?;
        if !self.start_time.is_finite() {
            return Err(format!("start_time = {} must be finite", self.start_time));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_land_on_multiples_of_the_period() {
        let mut a = Autopilot::default();
        a.inputs.eta_cmd = 1.0;
        a.step(0.0, 0.025).unwrap(); // samples at 0, 0.01, 0.02
        assert_eq!(a.next_sample, 3);
        a.step(0.025, 0.005).unwrap(); // 0.03 is on the end: next step
        assert_eq!(a.next_sample, 3);
        a.step(0.03, 0.01).unwrap();
        assert_eq!(a.next_sample, 4);
    }
}
