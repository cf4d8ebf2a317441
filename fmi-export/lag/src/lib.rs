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

use fmi_export::records::{self, Range};
use fmi_export::{
    record_variables, Causality, DefaultExperiment, Experiment, InstantiateContext, Logger, Model,
    ModelError, ModelInfo, StepError, VarType, Variable,
};
use serde::{Deserialize, Serialize};

records::record! {
    /// The lag's parameters.
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct Params {
        /// Time constant τ.
        tau: f64 = 0.5, unit "s", range Range::open_closed(0.0, 1e6);
        /// Static gain k.
        k: f64 = 2.0, unit "1", range Range::closed(-1e6, 1e6);
        /// Initial output y0.
        y0: f64 = 0.0, range Range::closed(-1e12, 1e12);
    }
}

records::record! {
    /// The lag's input.
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct Inputs {
        /// Input u.
        u: f64 = 0.0, range Range::closed(-1e6, 1e6);
    }
}

/// Value references of the parameters, by name.
pub const PARAMETER_VRS: &[(u32, &str)] = &[(0, "tau"), (1, "k"), (2, "y0")];
/// Value references of the inputs, by name.
pub const INPUT_VRS: &[(u32, &str)] = &[(3, "u")];

/// Parameters, input and state of the lag.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Lag {
    /// Parameters.
    pub params: Params,
    /// Input.
    pub inputs: Inputs,
    /// Output y.
    pub y: f64,
}

fn edit_params(m: &mut Lag, f: &dyn Fn(&mut Params)) {
    f(&mut m.params)
}

fn edit_inputs(m: &mut Lag, f: &dyn Fn(&mut Inputs)) {
    f(&mut m.inputs)
}

impl Model for Lag {
    type State = Lag;
    // 2: parameters and input as declared records.
    const STATE_VERSION: u32 = 2;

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
        let mut v = record_variables(
            PARAMETER_VRS,
            Causality::Parameter,
            |m: &Lag| &m.params,
            edit_params,
        );
        v.extend(record_variables(
            INPUT_VRS,
            Causality::Input,
            |m: &Lag| &m.inputs,
            edit_inputs,
        ));
        v.push(
            Variable::new(4, "y", VarType::Real, Causality::Output, |m: &Lag| m.y)
                .describe("Output")
                .depends_on(&[]),
        );
        v
    }

    fn instantiate(_ctx: &InstantiateContext<'_>, _log: &Logger<'_>) -> Result<Self, ModelError> {
        Ok(Lag::default())
    }

    fn enter_initialization_mode(
        &mut self,
        _experiment: &Experiment,
        _log: &Logger<'_>,
    ) -> Result<(), ModelError> {
        self.y = self.params.y0;
        Ok(())
    }

    fn after_set(&mut self) {}

    fn exit_initialization_mode(
        &mut self,
        _experiment: &Experiment,
        _log: &Logger<'_>,
    ) -> Result<(), ModelError> {
        self.y = self.params.y0;
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64, _log: &Logger<'_>) -> Result<(), StepError> {
        let target = self.params.k * self.inputs.u;
        self.y = target + (self.y - target) * (-h / self.params.tau).exp();
        Ok(())
    }

    fn reset(&mut self) {
        *self = Lag::default();
    }

    fn save_state(&self) -> Lag {
        *self
    }

    fn validate_state(s: &Lag) -> Result<(), String> {
        s.params
            .check_fields()
            .map_err(|(name, v, why)| format!("parameter `{name}` = {v} {why}"))?;
        s.inputs
            .check_fields()
            .map_err(|(name, v, why)| format!("input `{name}` = {v} {why}"))?;
        if s.y.is_finite() {
            Ok(())
        } else {
            Err(format!("y = {} must be finite", s.y))
        }
    }

    fn restore_state(&mut self, s: &Lag) {
        *self = *s;
    }
}

fmi_export::export_fmu!(Lag);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_declared_field_has_one_value_reference() {
        fmi_export::check_record_map::<Params>(PARAMETER_VRS).unwrap();
        fmi_export::check_record_map::<Inputs>(INPUT_VRS).unwrap();
    }
}
