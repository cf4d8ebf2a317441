//! The `Autopilot` FMU: the sampled pitch/depth autopilot of [`controller`] on the
//! clock of [`sampled`], adapted to the `fmi-export` layer. This file is the only one
//! that knows FMI: it maps the declared parameters, inputs and outputs onto value
//! references (pinned: never renumbered, new variables get new numbers) and the life
//! cycle onto the layer's [`Model`] hooks.

pub mod controller;
pub mod sampled;

use fmi_export::{
    record_variables, Causality, DefaultExperiment, DiscreteStates, Experiment, InstantiateContext,
    Logger, Model, ModelError, ModelInfo, StepError, UnitDef, VarType, Variable,
};

pub use controller::{Controller, Gains, Inputs, Outputs, Params};
pub use sampled::{Autopilot, MAX_SAMPLES_PER_STEP};

/// Value references of the parameters ([`Params`] fields), by name.
pub const PARAMETER_VRS: &[(u32, &str)] = &[
    (0, "sample_period"),
    (1, "kp_pitch_pre"),
    (2, "ki_pitch_pre"),
    (3, "kd_pitch_pre"),
    (4, "kp_pitch_post"),
    (5, "ki_pitch_post"),
    (6, "kd_pitch_post"),
    (7, "td_filter"),
    (8, "kp_depth"),
    (9, "pitch_cmd_max"),
    (10, "depth_loop_enabled"),
    (11, "delta_max"),
    (12, "delta_rate_max"),
    (13, "rho"),
    (14, "S_ref"),
    (15, "l_ref"),
    (16, "C_Mdelta"),
    (31, "ff_moment_arm"),
    (32, "kd_depth"),
    (33, "tank_loop_enabled"),
    (34, "kp_tank"),
    (35, "ki_tank"),
    (36, "kd_tank"),
    (37, "q_max"),
    (38, "tank_ff_mass"),
    (42, "tank_time_constant"),
];

/// Value references of the inputs ([`Inputs`] fields), by name.
pub const INPUT_VRS: &[(u32, &str)] = &[
    (17, "depth_cmd"),
    (18, "eta_cmd"),
    (19, "eta"),
    (20, "etad"),
    (21, "y_u"),
    (22, "vx_u"),
    (23, "vy_u"),
    (24, "M_trim"),
    (25, "phase"),
    (30, "f_sep"),
    (41, "m_ballast"),
];

/// Value references of the outputs held by the controller ([`Outputs`] fields).
pub const OUTPUT_VRS: &[(u32, &str)] = &[
    (27, "delta"),
    (28, "saturated"),
    (29, "eta_cmd_out"),
    (39, "q_ballast"),
    (40, "tank_saturated"),
    (44, "delta_cmd"),
];

/// Units of the depth and tank gains, beyond the layer's SI table.
const TANK_AND_DEPTH_UNITS: &[UnitDef] = &[
    UnitDef {
        name: "s.rad/m",
        base: r#"s="1" rad="1" m="-1""#,
        display: &[],
    },
    UnitDef {
        name: "kg/m",
        base: r#"kg="1" m="-1""#,
        display: &[],
    },
    UnitDef {
        name: "kg/(m.s)",
        base: r#"kg="1" m="-1" s="-1""#,
        display: &[],
    },
    UnitDef {
        name: "kg.s/m",
        base: r#"kg="1" m="-1" s="1""#,
        display: &[],
    },
];

fn edit_params(m: &mut Autopilot, f: &dyn Fn(&mut Params)) {
    f(&mut m.ctl.params)
}

fn edit_inputs(m: &mut Autopilot, f: &dyn Fn(&mut Inputs)) {
    f(&mut m.inputs)
}

fn no_edit(_: &mut Autopilot, _: &dyn Fn(&mut Outputs)) {}

/// The variable table, in value-reference order: the declared records, and the two
/// outputs computed from them.
pub fn variables() -> Vec<Variable<Autopilot>> {
    let mut v = record_variables(
        PARAMETER_VRS,
        Causality::Parameter,
        |m: &Autopilot| &m.ctl.params,
        edit_params,
    );
    v.extend(record_variables(
        INPUT_VRS,
        Causality::Input,
        |m: &Autopilot| &m.inputs,
        edit_inputs,
    ));
    // The controller's outputs are held from the last sample: no input enters them
    // between samples.
    v.extend(
        record_variables(
            OUTPUT_VRS,
            Causality::Output,
            |m: &Autopilot| &m.ctl.out,
            no_edit,
        )
        .into_iter()
        .map(|x| x.depends_on(&[])),
    );
    v.push(
        Variable::new(
            26,
            "M_elev",
            VarType::Real,
            Causality::Output,
            Autopilot::m_elev,
        )
        .unit("N.m", "")
        .describe("Elevator moment M_trim + 0.5 rho U^2 S_ref l_ref C_Mdelta delta")
        .depends_on(&["M_trim", "vx_u", "vy_u"]),
    );
    v.push(
        Variable::new(
            43,
            "k_delta",
            VarType::Real,
            Causality::Output,
            Autopilot::k_delta,
        )
        .unit("N.m/rad", "")
        .describe("Elevator authority: moment per rad of deflection at the current inputs' speed")
        .depends_on(&["vx_u", "vy_u"]),
    );
    v.sort_by_key(|x| x.value_reference);
    v
}

impl Model for Autopilot {
    type State = Autopilot;
    const STATE_VERSION: u32 = 5;

    fn info() -> ModelInfo {
        ModelInfo {
            version: env!("CARGO_PKG_VERSION"),
            license: "MIT OR Apache-2.0",
            units: TANK_AND_DEPTH_UNITS,
            default_experiment: Some(DefaultExperiment {
                start_time: 0.0,
                stop_time: 10.0,
                step_size: 0.01,
            }),
            ..ModelInfo::new(
                "Autopilot",
                "Sampled pitch/depth autopilot (PID with anti-windup) with a rate- and position-limited elevator",
                format!("fmu-autopilot {}", env!("CARGO_PKG_VERSION")),
            )
        }
    }

    fn variables() -> Vec<Variable<Self>> {
        variables()
    }

    fn instantiate(_ctx: &InstantiateContext<'_>, _log: &Logger<'_>) -> Result<Self, ModelError> {
        Ok(Autopilot::default())
    }

    fn enter_initialization_mode(
        &mut self,
        experiment: &Experiment,
        _log: &Logger<'_>,
    ) -> Result<(), ModelError> {
        self.ctl.params.validate()?;
        self.start_time = experiment.start_time;
        Ok(())
    }

    fn exit_initialization_mode(
        &mut self,
        experiment: &Experiment,
        _log: &Logger<'_>,
    ) -> Result<(), ModelError> {
        self.ctl.params.validate()?;
        self.ctl = Controller::new(self.ctl.params);
        self.start(experiment.start_time);
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, _log: &Logger<'_>) -> Result<(), StepError> {
        self.step(t, h).map_err(|message| StepError::Discard {
            reached: t,
            message,
        })
    }

    /// FMI 3.0 Event Mode: a sample at the event when the phase input switched the gain
    /// set ([`Autopilot::event_sample`]); the next periodic sample is the time event.
    fn update_discrete_states(
        &mut self,
        t: f64,
        _log: &Logger<'_>,
    ) -> Result<DiscreteStates, ModelError> {
        self.event_sample(t);
        Ok(DiscreteStates {
            next_event_time: Some(self.next_sample_time_after(t)),
            ..DiscreteStates::default()
        })
    }

    fn reset(&mut self) {
        *self = Autopilot::default();
    }

    fn save_state(&self) -> Autopilot {
        self.clone()
    }

    fn validate_state(s: &Autopilot) -> Result<(), String> {
        s.validate()
    }

    fn restore_state(&mut self, s: &Autopilot) {
        *self = s.clone();
    }
}

fmi_export::export_fmu!(Autopilot);

#[cfg(test)]
mod tests {
    use super::*;
    use fmi_export::check_record_map;

    /// The reference geometry of the elevator moment is the paper's (data/paper.json).
    #[test]
    fn published_defaults_are_the_papers() {
        let paper: serde_json::Value = serde_json::from_str(include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../data/paper.json"
        )))
        .unwrap();
        let d = Params::default();
        assert_eq!(Some(d.S_ref), paper["table4"]["S_ref_m2"].as_f64());
        assert_eq!(Some(d.l_ref), paper["table4"]["l_ref_m"].as_f64());
    }

    #[test]
    fn every_declared_field_has_one_value_reference() {
        check_record_map::<Params>(PARAMETER_VRS).unwrap();
        check_record_map::<Inputs>(INPUT_VRS).unwrap();
        check_record_map::<Outputs>(OUTPUT_VRS).unwrap();
    }

    #[test]
    fn variables_have_distinct_references_from_zero() {
        for (i, v) in variables().iter().enumerate() {
            assert_eq!(v.value_reference as usize, i, "{}", v.name);
        }
    }
}
