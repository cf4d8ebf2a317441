//! What a model implements: [`Model`], and the plain data the layer hands it.

use std::fmt;
use std::path::PathBuf;

use serde::{de::DeserializeOwned, Deserialize, Serialize};

use crate::logging::Logger;
use crate::variable::{UnitDef, Variable};

/// What the modelDescription says of the model as a whole.
#[derive(Debug, Clone)]
pub struct ModelInfo {
    /// `modelName`.
    pub model_name: &'static str,
    /// `modelIdentifier`: the binary's file name and the prefix of nothing (the layer
    /// exports the plain `fmi2*` names of a binary FMU).
    pub model_identifier: &'static str,
    /// `description`.
    pub description: &'static str,
    /// `generationTool`, e.g. `"my-crate 0.1.0"`.
    pub generation_tool: String,
    /// `version` of the model, written to the modelDescription.
    pub version: &'static str,
    /// `author`, empty for none.
    pub author: &'static str,
    /// `license`, empty for none.
    pub license: &'static str,
    /// `<DefaultExperiment>`.
    pub default_experiment: Option<DefaultExperiment>,
    /// Log categories of the model's own, beside the layer's `logStatusWarning`,
    /// `logStatusError` and `logAll`: (name, description).
    pub log_categories: &'static [(&'static str, &'static str)],
    /// Units beside [`crate::SI_UNITS`].
    pub units: &'static [UnitDef],
    /// `canGetAndSetFMUstate` and `canSerializeFMUstate`.
    pub can_get_and_set_state: bool,
    /// FMI 3.0 only: `mightReturnEarlyFromDoStep`, true when
    /// [`Model::do_step_until_event`] may stop a step at an internal event.
    pub might_return_early: bool,
}

impl ModelInfo {
    /// A model named by its identifier, with no default experiment, no categories or
    /// units of its own, and FMU states supported; change fields with struct update
    /// syntax: `ModelInfo { default_experiment: Some(…), ..ModelInfo::new(…) }`.
    pub fn new(
        model_identifier: &'static str,
        description: &'static str,
        generation_tool: String,
    ) -> Self {
        Self {
            model_name: model_identifier,
            model_identifier,
            description,
            generation_tool,
            version: "",
            author: "",
            license: "",
            default_experiment: None,
            log_categories: &[],
            units: &[],
            can_get_and_set_state: true,
            might_return_early: false,
        }
    }
}

/// `<DefaultExperiment>` attributes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    /// `startTime`, s.
    pub start_time: f64,
    /// `stopTime`, s.
    pub stop_time: f64,
    /// `stepSize`, s.
    pub step_size: f64,
}

/// The experiment the master set up (fmi2SetupExperiment).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Experiment {
    /// Relative tolerance the master asks for, if any.
    pub tolerance: Option<f64>,
    /// Start time, s.
    pub start_time: f64,
    /// Stop time, s, if defined.
    pub stop_time: Option<f64>,
}

/// What a model is given when it is instantiated.
#[derive(Debug, Clone)]
pub struct InstantiateContext<'a> {
    /// The instance name.
    pub instance_name: &'a str,
    /// The FMU's `resources` directory, when the master passed a file URI.
    pub resource_dir: Option<PathBuf>,
    /// Whether the master asked for logging.
    pub logging_on: bool,
}

/// An error a model reports; the layer logs it with the function's name and returns
/// fmi2Error.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ModelError(pub String);

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ModelError {}

impl From<String> for ModelError {
    fn from(s: String) -> Self {
        Self(s)
    }
}

impl From<&str> for ModelError {
    fn from(s: &str) -> Self {
        Self(s.to_string())
    }
}

/// How a communication step ended when it did not end well.
#[derive(Debug, Clone, PartialEq)]
pub enum StepError {
    /// The step could not be completed; the model stopped at `reached` (s), a valid
    /// state from which the master may rewind (fmi2Discard, fmi2LastSuccessfulTime).
    Discard {
        /// Time of the last valid state, s.
        reached: f64,
        /// Why.
        message: String,
    },
    /// The model cannot go on; Reset or free it (fmi2Error).
    Error(String),
}

/// How an FMI 3.0 step that may return early ended ([`Model::do_step_until_event`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepEnd {
    /// The step reached `t + h`.
    Complete,
    /// The model stopped at an internal event at `time` (s, `t < time <= t + h`),
    /// with the event already handled: the values it reports are the post-event ones.
    Event {
        /// The event's time, s.
        time: f64,
    },
}

/// What fmi3UpdateDiscreteStates reports (FMI 3.0 §3.2.5).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DiscreteStates {
    /// `discreteStatesNeedUpdate`: call again.
    pub need_update: bool,
    /// `terminateSimulation`.
    pub terminate_simulation: bool,
    /// `valuesOfContinuousStatesChanged`.
    pub continuous_states_changed: bool,
    /// `nextEventTimeDefined` and `nextEventTime`: the model's next time event, s (a
    /// sample instant, a pulse edge), for a master that puts communication points on them.
    pub next_event_time: Option<f64>,
}

/// A model exported as an FMI 2.0 co-simulation FMU by [`export_fmu!`](crate::export_fmu).
///
/// The layer owns every FMI rule — the state machine, value-reference checks,
/// all-or-nothing sets, the communication-point and stop-time checks, logging and
/// its categories, the FMU-state envelope — and calls these hooks only when a call
/// is legal. A model never sees a raw pointer or an FMI state.
pub trait Model: Sized + Send + 'static {
    /// The model's own state, saved by fmi2GetFMUstate and serialized by
    /// fmi2SerializeFMUstate inside the layer's versioned, checksummed envelope.
    type State: Clone + Serialize + DeserializeOwned + Send + 'static;

    /// Version of the [`State`](Self::State) layout: a blob of another version is refused.
    const STATE_VERSION: u32;

    /// The modelDescription's header.
    fn info() -> ModelInfo;

    /// Every variable, each with its stable value reference.
    fn variables() -> Vec<Variable<Self>>;

    /// A new instance in the Instantiated state (fmi2Instantiate), e.g. with start
    /// values read from the resources.
    fn instantiate(ctx: &InstantiateContext<'_>, log: &Logger<'_>) -> Result<Self, ModelError>;

    /// fmi2EnterInitializationMode: parameters are final enough to build the model.
    fn enter_initialization_mode(
        &mut self,
        experiment: &Experiment,
        log: &Logger<'_>,
    ) -> Result<(), ModelError>;

    /// fmi2ExitInitializationMode: check everything; the first step follows.
    fn exit_initialization_mode(
        &mut self,
        experiment: &Experiment,
        log: &Logger<'_>,
    ) -> Result<(), ModelError>;

    /// Called after a fmi2Set* call has written all its values (parameters or inputs),
    /// e.g. to rebuild what depends on the parameters once rather than per value.
    fn after_set(&mut self) {}

    /// fmi2DoStep: advance from `t` (s, the current communication point, checked by
    /// the layer) to exactly `t + h`.
    fn do_step(&mut self, t: f64, h: f64, log: &Logger<'_>) -> Result<(), StepError>;

    /// FMI 3.0 only, fmi3DoStep of an instance made with `eventModeUsed` and
    /// `earlyReturnAllowed`: like [`do_step`](Self::do_step) but the model may stop at
    /// its first internal event inside the step. The default never stops early, so a
    /// model without this hook steps as under FMI 2.
    fn do_step_until_event(
        &mut self,
        t: f64,
        h: f64,
        log: &Logger<'_>,
    ) -> Result<StepEnd, StepError> {
        self.do_step(t, h, log).map(|()| StepEnd::Complete)
    }

    /// FMI 3.0 only, fmi3UpdateDiscreteStates in Event Mode at time `t` (s, the
    /// instance's current time): settle what the event and the inputs set in Event Mode
    /// changed, and announce the next time event. The default has nothing to update and
    /// announces none.
    fn update_discrete_states(
        &mut self,
        t: f64,
        log: &Logger<'_>,
    ) -> Result<DiscreteStates, ModelError> {
        let _ = (t, log);
        Ok(DiscreteStates::default())
    }

    /// fmi2Reset: back to the state right after [`instantiate`](Self::instantiate).
    fn reset(&mut self);

    /// A copy of the model's state (fmi2GetFMUstate).
    fn save_state(&self) -> Self::State;

    /// Check a state's content before it is restored: finite values, consistent
    /// modes, valid parameters. A deserialized blob passes through here.
    fn validate_state(state: &Self::State) -> Result<(), String> {
        let _ = state;
        Ok(())
    }

    /// Restore a state from [`save_state`](Self::save_state) (fmi2SetFMUstate), already validated.
    fn restore_state(&mut self, state: &Self::State);

    /// Resource files the model generates from its own declarations, as (file name in
    /// `resources/`, content): e.g. its default parameters as JSON. The packager checks
    /// each against the committed copy of the same file name (or rewrites it) and ships
    /// it. None by default.
    fn generated_resources() -> Vec<(&'static str, String)> {
        Vec::new()
    }

    /// Check a `resources` directory as [`instantiate`](Self::instantiate) would read it
    /// (e.g. a user's parameter file with a coefficient database over it), so the
    /// packager refuses an FMU that would fail to instantiate. The error names the file.
    fn check_resources(dir: &std::path::Path) -> Result<(), String> {
        let _ = dir;
        Ok(())
    }
}
