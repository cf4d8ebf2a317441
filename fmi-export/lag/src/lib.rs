//! A deliberately tiny model on the `fmi-export` layer, the layer's own test model:
//! the first-order lag
//!
//! ```text
//! τ ẏ = k u − y,   y(t0) = y0
//! ```
//!
//! stepped exactly for a piecewise-constant input: y(t + h) = k u + (y − k u) e^(−h/τ).
//! It is exported as the `FirstOrderLag` FMU and driven through FMPy by the same
//! bad-call table and random call sequence as the plant, which shows that the layer
//! is generic.

use fmi_export::{
    Causality, DefaultExperiment, Experiment, InstantiateContext, Logger, Model, ModelError,
    ModelInfo, StepError, VarType, Variable,
};
use serde::{Deserialize, Serialize};

/// Parameters, input and state of the lag.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Lag {
    /// Time constant τ, s.
    pub tau: f64,
    /// Static gain k.
    pub k: f64,
    /// Initial output y0.
    pub y0: f64,
    /// Input u.
    pub u: f64,
    /// Output y.
    pub y: f64,
}

impl Default for Lag {
    fn default() -> Self {
        Self {
            tau: 0.5,
            k: 2.0,
            y0: 0.0,
            u: 0.0,
            y: 0.0,
        }
    }
}

impl Model for Lag {
    type State = Lag;
    const STATE_VERSION: u32 = 1;

    fn info() -> ModelInfo {
        ModelInfo {
            version: env!("CARGO_PKG_VERSION"),
            license: "MIT OR Apache-2.0",
            default_experiment: Some(DefaultExperiment {
                start_time: 0.0,
                stop_time: 2.0,
                step_size: 0.01,
            }),
            ..ModelInfo::new(
                "FirstOrderLag",
                "First-order lag tau*dy/dt = k*u - y (the fmi-export layer's test model)",
                format!("fmi-export-lag {}", env!("CARGO_PKG_VERSION")),
            )
        }
    }

    fn variables() -> Vec<Variable<Self>> {
        let d = Lag::default();
        vec![
            Variable::new(0, "tau", VarType::Real, Causality::Parameter, |m: &Lag| {
                m.tau
            })
            .unit("s", "")
            .describe("Time constant (> 0)")
            .range(Some(0.0), None)
            .check(|v| {
                if v > 0.0 {
                    Ok(())
                } else {
                    Err("must be > 0".into())
                }
            })
            .start(d.tau)
            .setter(|m, v| m.tau = v),
            Variable::new(1, "k", VarType::Real, Causality::Parameter, |m: &Lag| m.k)
                .unit("1", "")
                .describe("Static gain")
                .start(d.k)
                .setter(|m, v| m.k = v),
            Variable::new(2, "y0", VarType::Real, Causality::Parameter, |m: &Lag| m.y0)
                .describe("Initial output")
                .start(d.y0)
                .setter(|m, v| m.y0 = v),
            Variable::new(3, "u", VarType::Real, Causality::Input, |m: &Lag| m.u)
                .describe("Input (|u| <= 1e6)")
                .range(Some(-1e6), Some(1e6))
                .start(d.u)
                .setter(|m, v| m.u = v),
            Variable::new(4, "y", VarType::Real, Causality::Output, |m: &Lag| m.y)
                .describe("Output"),
        ]
    }

    fn instantiate(_ctx: &InstantiateContext<'_>, _log: &Logger<'_>) -> Result<Self, ModelError> {
        Ok(Lag::default())
    }

    fn enter_initialization_mode(
        &mut self,
        _experiment: &Experiment,
        _log: &Logger<'_>,
    ) -> Result<(), ModelError> {
        self.y = self.y0;
        Ok(())
    }

    fn after_set(&mut self) {}

    fn exit_initialization_mode(
        &mut self,
        _experiment: &Experiment,
        _log: &Logger<'_>,
    ) -> Result<(), ModelError> {
        self.y = self.y0;
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64, _log: &Logger<'_>) -> Result<(), StepError> {
        let target = self.k * self.u;
        self.y = target + (self.y - target) * (-h / self.tau).exp();
        Ok(())
    }

    fn reset(&mut self) {
        *self = Lag::default();
    }

    fn save_state(&self) -> Lag {
        *self
    }

    fn validate_state(s: &Lag) -> Result<(), String> {
        if [s.tau, s.k, s.y0, s.u, s.y].iter().all(|v| v.is_finite()) && s.tau > 0.0 {
            Ok(())
        } else {
            Err("values must be finite and tau > 0".into())
        }
    }

    fn restore_state(&mut self, s: &Lag) {
        *self = *s;
    }
}

fmi_export::export_fmu!(Lag);
