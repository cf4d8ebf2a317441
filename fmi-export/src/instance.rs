//! One FMU instance: the co-simulation state machine of FMI 2.0 (§4.2.4) and of FMI 3.0
//! (§4.2, with Event Mode) over a [`Model`], value access through its variable table,
//! DoStep, FMU states and logging. One machine serves both ABIs: FMI 3.0's Step Mode is
//! FMI 2.0's StepComplete, its StepDiscarded is StepFailed, and
//! [`ModelState::EventMode`] exists only for an instance made by
//! `fmi3InstantiateCoSimulation`, so an FMI 2.0 instance never sees it.
//!
//! Safe Rust throughout except the FMU-state registry: the states handed to the
//! master are boxes whose addresses the instance records, and a pointer coming back is
//! dereferenced only after it has been found in that registry.

use std::collections::HashSet;

use serde::{Deserialize, Serialize};

use crate::logging::{
    LogFilter, LogSink, Logger, Status, LOG_STATUS_DISCARD, LOG_STATUS_ERROR, LOG_STATUS_WARNING,
};
use crate::model::{Experiment, Model, StepEnd, StepError};
use crate::state_blob;
use crate::variable::{Causality, VarType, Variable};

/// States of the co-simulation state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ModelState {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode,
    /// Ready for fmi2DoStep.
    StepComplete,
    /// fmi2DoStep returned fmi2Discard.
    StepFailed,
    /// After fmi2Terminate.
    Terminated,
    /// A call returned fmi2Error: only Reset, FreeInstance, state and get calls remain.
    Error,
    /// FMI 3.0 only: Event Mode (after fmi3ExitInitializationMode with `eventModeUsed`,
    /// or fmi3EnterEventMode), until fmi3EnterStepMode.
    EventMode,
}

use ModelState as S;

/// Which states a function may be called in (after the Reference FMUs' masks).
pub mod allowed {
    use super::ModelState::{self, *};
    /// Any state.
    pub const ANY: &[ModelState] = &[
        Instantiated,
        InitializationMode,
        StepComplete,
        StepFailed,
        Terminated,
        Error,
        EventMode,
    ];
    /// fmi2SetupExperiment.
    pub const SETUP: &[ModelState] = &[Instantiated];
    /// fmi2EnterInitializationMode.
    pub const ENTER_INIT: &[ModelState] = &[Instantiated];
    /// fmi2ExitInitializationMode.
    pub const EXIT_INIT: &[ModelState] = &[InitializationMode];
    /// fmi2Terminate, fmi3Terminate.
    pub const TERMINATE: &[ModelState] = &[StepComplete, StepFailed, EventMode];
    /// fmi2Get*, fmi3Get*.
    pub const GET: &[ModelState] = &[
        InitializationMode,
        StepComplete,
        StepFailed,
        Terminated,
        Error,
        EventMode,
    ];
    /// fmi2Set*, fmi3Set*.
    pub const SET: &[ModelState] = &[Instantiated, InitializationMode, StepComplete, EventMode];
    /// fmi3EnterEventMode.
    pub const ENTER_EVENT_MODE: &[ModelState] = &[StepComplete];
    /// fmi3EnterStepMode.
    pub const ENTER_STEP_MODE: &[ModelState] = &[EventMode];
    /// fmi3UpdateDiscreteStates.
    pub const UPDATE_DISCRETE_STATES: &[ModelState] = &[EventMode];
    /// fmi2DoStep.
    pub const DO_STEP: &[ModelState] = &[StepComplete];
    /// fmi2Get*Status.
    pub const STATUS: &[ModelState] = &[StepComplete, StepFailed, Terminated];
}

/// Result of a call: `Err` carries the status to return (the message is logged).
pub type Res<T> = Result<T, Status>;

/// What an FMU state holds: the layer's part and the model's.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Snapshot<S> {
    machine: ModelState,
    time: f64,
    experiment: Experiment,
    model: S,
}

/// How an FMI 3.0 instance was instantiated (fmi3InstantiateCoSimulation).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Fmi3Options {
    /// `eventModeUsed`: fmi3ExitInitializationMode enters Event Mode, and the master
    /// handles the events fmi3DoStep reports.
    pub event_mode_used: bool,
    /// `earlyReturnAllowed`: fmi3DoStep may stop before the end of the step.
    pub early_return_allowed: bool,
}

/// What fmi3DoStep reports besides its status.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepReport {
    /// `eventHandlingNeeded`.
    pub event_handling_needed: bool,
    /// `terminateSimulation`.
    pub terminate_simulation: bool,
    /// `earlyReturn`.
    pub early_return: bool,
    /// `lastSuccessfulTime`, s.
    pub last_successful_time: f64,
}

/// An FMU instance of model `M`.
pub struct Instance<M: Model> {
    name: String,
    guid: String,
    sink: LogSink,
    filter: LogFilter,
    machine: ModelState,
    /// The current communication point, s.
    time: f64,
    experiment: Experiment,
    vars: Vec<Variable<M>>,
    /// Value reference → index in `vars` (u32::MAX: none).
    by_vr: Vec<u32>,
    model: M,
    /// FMU states handed out by this instance and not yet freed.
    snapshots: HashSet<usize>,
    /// `Some` for an FMI 3.0 instance.
    fmi3: Option<Fmi3Options>,
}

/// Largest value reference the layer indexes directly: every model variable's is below.
pub const MAX_VALUE_REFERENCE: u32 = 1 << 20;

/// FMI 3.0: the value reference of the `independent` variable `time`. It is
/// [`MAX_VALUE_REFERENCE`], which no model variable may have
/// ([`check_table`](crate::variable::check_table) enforces it), so it collides with none.
pub const TIME_VALUE_REFERENCE: u32 = MAX_VALUE_REFERENCE;

/// FMI 3.0: the name of the `independent` variable, reserved in every table.
pub const TIME_NAME: &str = "time";

fn index_table<M>(vars: &[Variable<M>]) -> Result<Vec<u32>, String> {
    let max = vars.iter().map(|v| v.value_reference).max().unwrap_or(0);
    if max >= MAX_VALUE_REFERENCE {
        return Err(format!(
            "value reference {max} is above the layer's limit {MAX_VALUE_REFERENCE}"
        ));
    }
    let mut t = vec![u32::MAX; max as usize + 1];
    for (i, v) in vars.iter().enumerate() {
        t[v.value_reference as usize] = i as u32;
    }
    Ok(t)
}

impl<M: Model> Instance<M> {
    /// A new instance around a model (fmi2Instantiate after the model was built).
    /// `vars` is `M::variables()`, built by the caller to check the GUID.
    pub fn new(
        name: String,
        guid: String,
        vars: Vec<Variable<M>>,
        model: M,
        logging_on: bool,
        sink: LogSink,
    ) -> Result<Self, String> {
        let by_vr = index_table(&vars)?;
        Ok(Self {
            name,
            guid,
            sink,
            filter: LogFilter::new(M::info().log_categories, logging_on),
            machine: S::Instantiated,
            time: 0.0,
            experiment: Experiment::default(),
            vars,
            by_vr,
            model,
            snapshots: HashSet::new(),
            fmi3: None,
        })
    }

    /// Make this an FMI 3.0 instance (fmi3InstantiateCoSimulation); `guid` given to
    /// [`new`](Self::new) is then the instantiationToken.
    pub fn with_fmi3(mut self, options: Fmi3Options) -> Self {
        self.fmi3 = Some(options);
        self
    }

    /// The FMI 3.0 options, `None` for an FMI 2.0 instance.
    pub fn fmi3_options(&self) -> Option<Fmi3Options> {
        self.fmi3
    }

    /// The name of a function in this instance's ABI: `names` is (FMI 2.0, FMI 3.0).
    fn abi_name(&self, names: (&'static str, &'static str)) -> &'static str {
        if self.fmi3.is_some() {
            names.1
        } else {
            names.0
        }
    }

    /// Whether `vr` of type `ty` is FMI 3.0's `time`.
    fn is_time(&self, vr: u32, ty: VarType) -> bool {
        vr == TIME_VALUE_REFERENCE && ty == VarType::Real && self.fmi3.is_some()
    }

    /// The instance name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The state of the state machine.
    pub fn state(&self) -> ModelState {
        self.machine
    }

    /// The model (for tests and adapters; the FMI calls go through the instance).
    pub fn model(&self) -> &M {
        &self.model
    }

    /// The current communication point, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    fn logger(&self) -> Logger<'_> {
        Logger::new(self.sink.as_ref(), &self.filter)
    }

    /// Log a message in a category (if enabled).
    pub fn log(&self, status: Status, category: &str, msg: &str) {
        self.logger().log(category, status, msg);
    }

    /// Log an error and return the status to report.
    #[cold]
    pub fn error(&self, msg: impl AsRef<str>) -> Status {
        self.log(Status::Error, LOG_STATUS_ERROR, msg.as_ref());
        Status::Error
    }

    /// Force the Error state (after a caught panic).
    pub fn fail(&mut self, msg: &str) {
        self.machine = S::Error;
        self.log(Status::Error, LOG_STATUS_ERROR, msg);
    }

    /// Check the call against the state machine; illegal calls change nothing.
    pub fn check(&self, func: &str, allowed: &[ModelState]) -> Res<()> {
        if allowed.contains(&self.machine) {
            Ok(())
        } else {
            Err(self.error(format!(
                "{func}: illegal call sequence: not allowed in state {:?}",
                self.machine
            )))
        }
    }

    /// fmi2SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Res<()> {
        self.filter.set(on, categories).map_err(|e| {
            let f = self.abi_name(("fmi2SetDebugLogging", "fmi3SetDebugLogging"));
            self.error(format!("{f}: {e}"))
        })
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Res<()> {
        const F: &str = "fmi2SetupExperiment";
        self.check(F, allowed::SETUP)?;
        self.set_experiment(F, tolerance, start, stop)
    }

    fn set_experiment(
        &mut self,
        func: &str,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Res<()> {
        let e = Experiment {
            tolerance,
            start_time: start,
            stop_time: stop,
        };
        check_experiment(&e).map_err(|m| self.error(format!("{func}: {m}")))?;
        self.experiment = e;
        self.time = start;
        Ok(())
    }

    /// fmi3EnterInitializationMode: fmi2SetupExperiment and
    /// fmi2EnterInitializationMode in one call; a refused call changes nothing.
    pub fn enter_initialization_mode3(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Res<()> {
        const F: &str = "fmi3EnterInitializationMode";
        self.check(F, allowed::ENTER_INIT)?;
        let (exp, time) = (self.experiment, self.time);
        self.set_experiment(F, tolerance, start, stop)?;
        self.enter_initialization_mode_as(F).inspect_err(|_| {
            (self.experiment, self.time) = (exp, time);
        })
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Res<()> {
        self.enter_initialization_mode_as("fmi2EnterInitializationMode")
    }

    fn enter_initialization_mode_as(&mut self, f: &'static str) -> Res<()> {
        #[allow(non_snake_case)]
        let F = f;
        self.check(F, allowed::ENTER_INIT)?;
        let exp = self.experiment;
        let log = Logger::new(self.sink.as_ref(), &self.filter);
        if let Err(e) = self.model.enter_initialization_mode(&exp, &log) {
            return Err(self.error(format!("{F}: {e}")));
        }
        self.time = exp.start_time;
        self.machine = S::InitializationMode;
        Ok(())
    }

    /// fmi2ExitInitializationMode.
    pub fn exit_initialization_mode(&mut self) -> Res<()> {
        #[allow(non_snake_case)]
        let F = self.abi_name(("fmi2ExitInitializationMode", "fmi3ExitInitializationMode"));
        self.check(F, allowed::EXIT_INIT)?;
        let exp = self.experiment;
        let log = Logger::new(self.sink.as_ref(), &self.filter);
        if let Err(e) = self.model.exit_initialization_mode(&exp, &log) {
            return Err(self.error(format!("{F}: {e}")));
        }
        self.machine = match self.fmi3 {
            Some(o) if o.event_mode_used => S::EventMode,
            _ => S::StepComplete,
        };
        Ok(())
    }

    /// fmi2Terminate, fmi3Terminate.
    pub fn terminate(&mut self) -> Res<()> {
        self.check(
            self.abi_name(("fmi2Terminate", "fmi3Terminate")),
            allowed::TERMINATE,
        )?;
        self.machine = S::Terminated;
        Ok(())
    }

    /// fmi3EnterEventMode: only for an instance with `eventModeUsed`.
    pub fn enter_event_mode(&mut self) -> Res<()> {
        const F: &str = "fmi3EnterEventMode";
        self.check(F, allowed::ENTER_EVENT_MODE)?;
        if !self.fmi3.is_some_and(|o| o.event_mode_used) {
            return Err(self.error(format!(
                "{F}: the instance was instantiated with eventModeUsed = false"
            )));
        }
        self.machine = S::EventMode;
        Ok(())
    }

    /// fmi3EnterStepMode.
    pub fn enter_step_mode(&mut self) -> Res<()> {
        self.check("fmi3EnterStepMode", allowed::ENTER_STEP_MODE)?;
        self.machine = S::StepComplete;
        Ok(())
    }

    /// fmi3UpdateDiscreteStates.
    pub fn update_discrete_states(&mut self) -> Res<crate::model::DiscreteStates> {
        const F: &str = "fmi3UpdateDiscreteStates";
        self.check(F, allowed::UPDATE_DISCRETE_STATES)?;
        let log = Logger::new(self.sink.as_ref(), &self.filter);
        match self.model.update_discrete_states(self.time, &log) {
            Ok(d) => Ok(d),
            Err(e) => {
                self.machine = S::Error;
                Err(self.error(format!("{F}: {e}")))
            }
        }
    }

    /// fmi2Reset, fmi3Reset: back to Instantiated with the model's start values.
    pub fn reset(&mut self) -> Res<()> {
        self.check(self.abi_name(("fmi2Reset", "fmi3Reset")), allowed::ANY)?;
        self.model.reset();
        self.machine = S::Instantiated;
        self.time = 0.0;
        self.experiment = Experiment::default();
        Ok(())
    }

    /// The type under which this instance's standard accesses a variable of type `ty`:
    /// FMI 2.0 accesses an enumeration as an Integer (fmi2GetInteger); FMI 3.0 only as
    /// an Enumeration (fmi3GetInt64), never through fmi3GetInt32.
    #[inline]
    fn accessed_as(&self, ty: VarType) -> VarType {
        if self.fmi3.is_none() && ty == VarType::Enumeration {
            VarType::Integer
        } else {
            ty
        }
    }

    /// The variable of `vr` if a call for values of type `ty` may access it
    /// ([`accessed_as`](Self::accessed_as)).
    fn variable(&self, func: &str, vr: u32, ty: VarType) -> Res<&Variable<M>> {
        let i = self.by_vr.get(vr as usize).copied().unwrap_or(u32::MAX);
        match self.vars.get(i as usize) {
            Some(v) if self.accessed_as(v.ty) == ty => Ok(v),
            found => Err(self.no_such_variable(func, vr, ty, found)),
        }
    }

    /// The error of [`variable`](Self::variable): `found` is the variable of `vr`, of
    /// another type than `ty`, or `None` when `vr` names none.
    #[cold]
    #[inline(never)]
    fn no_such_variable(
        &self,
        func: &str,
        vr: u32,
        ty: VarType,
        found: Option<&Variable<M>>,
    ) -> Status {
        match found {
            Some(v) => {
                let shown = self.accessed_as(v.ty);
                self.error(format!(
                    "{func}: value reference {vr} (`{}`) is of type {shown:?}, not {ty:?}",
                    v.name
                ))
            }
            None => self.error(format!("{func}: unknown value reference {vr}")),
        }
    }

    /// fmi2Get*: read values of type `ty`; `put(i, value)` receives each. Every
    /// reference is checked before any value is written.
    pub fn get(
        &mut self,
        func: &str,
        ty: VarType,
        vrs: &[u32],
        mut put: impl FnMut(usize, f64),
    ) -> Res<()> {
        self.check(func, allowed::GET)?;
        for &vr in vrs {
            if !self.is_time(vr, ty) {
                self.variable(func, vr, ty)?;
            }
        }
        for (i, &vr) in vrs.iter().enumerate() {
            if self.is_time(vr, ty) {
                put(i, self.time);
                continue;
            }
            let k = self.by_vr[vr as usize] as usize;
            put(i, (self.vars[k].get)(&self.model));
        }
        Ok(())
    }

    /// fmi2Set*: all values are checked before any is applied, so a bad call changes
    /// nothing.
    pub fn set(&mut self, func: &str, ty: VarType, vrs: &[u32], values: &[f64]) -> Res<()> {
        self.set_converted(func, ty, vrs, values, |v| v)
    }

    /// [`set`](Self::set) from the master's values of their C type, each converted by
    /// `conv` where it is checked and where it is applied: no buffer, so a closed loop's
    /// setReal allocates and copies nothing.
    pub fn set_converted<T: Copy>(
        &mut self,
        func: &str,
        ty: VarType,
        vrs: &[u32],
        values: &[T],
        conv: fn(T) -> f64,
    ) -> Res<()> {
        self.check(func, allowed::SET)?;
        let before_init = matches!(self.machine, S::Instantiated | S::InitializationMode);
        // The messages are built out of line ([`refuse_set`](Self::refuse_set)): a closed
        // loop sets an input at every communication step, and only the checks are in
        // the path of a good call.
        for (&vr, &raw) in vrs.iter().zip(values) {
            let value = conv(raw);
            if self.is_time(vr, ty) {
                return Err(self.refuse_set(func, SetRefusal::Time));
            }
            let v = self.variable(func, vr, ty)?;
            match v.causality {
                Causality::Parameter if !before_init => {
                    return Err(self.refuse_set(func, SetRefusal::Fixed(v)))
                }
                Causality::Output | Causality::CalculatedParameter => {
                    return Err(self.refuse_set(func, SetRefusal::Computed(v)))
                }
                _ => {}
            }
            if let Err(why) = v.validate(value) {
                return Err(self.refuse_set(func, SetRefusal::Value(v, value, why)));
            }
        }
        for (&vr, &raw) in vrs.iter().zip(values) {
            let k = self.by_vr[vr as usize] as usize;
            if let Some(set) = &self.vars[k].set {
                set(&mut self.model, conv(raw));
            }
        }
        if !vrs.is_empty() {
            self.model.after_set();
        }
        Ok(())
    }

    /// The error of a set call that [`set_converted`](Self::set_converted) refuses, logged;
    /// nothing was set.
    #[cold]
    #[inline(never)]
    fn refuse_set(&self, func: &str, why: SetRefusal<'_, M>) -> Status {
        let msg = match why {
            SetRefusal::Time => {
                format!("`{TIME_NAME}` is the independent variable and cannot be set")
            }
            SetRefusal::Fixed(v) => format!(
                "`{}` is a fixed parameter and cannot be set after initialization",
                v.name
            ),
            SetRefusal::Computed(v) => {
                let what = if v.causality == Causality::Output {
                    "an output"
                } else {
                    "a calculated parameter"
                };
                format!("`{}` is {what} and cannot be set", v.name)
            }
            SetRefusal::Value(v, value, why) => format!("`{}` = {value} {why}", v.name),
        };
        self.error(format!("{func}: {msg}; nothing was set"))
    }

    /// fmi2DoStep from `t` to `t + h`.
    pub fn do_step(&mut self, t: f64, h: f64) -> Res<()> {
        const F: &str = "fmi2DoStep";
        let t_end = self.step_checks(F, t, h)?;
        let log = Logger::new(self.sink.as_ref(), &self.filter);
        match self.model.do_step(t, h, &log) {
            Ok(()) => {
                self.time = t_end;
                Ok(())
            }
            Err(e) => Err(self.step_error(F, t, t_end, e)),
        }
    }

    /// fmi3DoStep from `t` to `t + h`: with `eventModeUsed` and `earlyReturnAllowed`
    /// the model may stop at an internal event, reported as an early return that
    /// needs event handling; otherwise the step runs to its end as under FMI 2.0.
    pub fn do_step3(&mut self, t: f64, h: f64) -> Res<StepReport> {
        const F: &str = "fmi3DoStep";
        let t_end = self.step_checks(F, t, h)?;
        let log = Logger::new(self.sink.as_ref(), &self.filter);
        let early = self
            .fmi3
            .is_some_and(|o| o.event_mode_used && o.early_return_allowed);
        let r = if early {
            self.model.do_step_until_event(t, h, &log)
        } else {
            self.model.do_step(t, h, &log).map(|()| StepEnd::Complete)
        };
        match r {
            Ok(StepEnd::Complete) => {
                self.time = t_end;
                Ok(StepReport {
                    last_successful_time: t_end,
                    ..StepReport::default()
                })
            }
            Ok(StepEnd::Event { time }) => {
                if !(time > t && time <= t_end) {
                    self.machine = S::Error;
                    return Err(self.error(format!(
                        "{F}: the model stopped at {time} s, outside the step ({t} s, {t_end} s]"
                    )));
                }
                self.time = time;
                Ok(StepReport {
                    event_handling_needed: true,
                    terminate_simulation: false,
                    early_return: time < t_end,
                    last_successful_time: time,
                })
            }
            Err(e) => Err(self.step_error(F, t, t_end, e)),
        }
    }

    /// DoStep's checks of the call; the end of the step. A good call's path is the state
    /// and [`step_fits`], comparisons only; the message of the check a call fails comes
    /// from a `cold` function ([`step_failure`]), out of the way: with a master in Python
    /// between the calls, each cache line of the step's code comes from L2 at every step
    /// (docs/performance.md).
    fn step_checks(&self, func: &'static str, t: f64, h: f64) -> Res<f64> {
        if allowed::DO_STEP.contains(&self.machine)
            && step_fits(self.time, self.experiment.stop_time, t, h)
        {
            Ok(t + h)
        } else {
            Err(self.step_checks_explained(func, t, h))
        }
    }

    /// The first of DoStep's checks that a call fails, logged as an error: the state,
    /// then those of [`step_failure`].
    #[cold]
    #[inline(never)]
    fn step_checks_explained(&self, func: &'static str, t: f64, h: f64) -> Status {
        #[allow(non_snake_case)]
        let F = func;
        if let Err(s) = self.check(F, allowed::DO_STEP) {
            return s;
        }
        let now = self.time;
        let t_end = t + h;
        match step_failure(now, self.experiment.stop_time, t, h) {
            Some(StepFailure::StepSize) => self.error(format!(
                "{F}: communicationStepSize = {h} must be a finite number > 0"
            )),
            Some(StepFailure::NotAtTime) => self.error(format!(
                "{F}: currentCommunicationPoint = {t} s does not match the FMU time {now} s"
            )),
            Some(StepFailure::TooSmall) => self.error(format!(
                "{F}: communicationStepSize = {h} s is too small to advance the time {t} s in double precision"
            )),
            Some(StepFailure::PastStop(stop)) => {
                self.error(format!("{F}: step to {t_end} s passes stopTime = {stop} s"))
            }
            None => self.error(format!(
                "{F}: the step from {t} s by {h} s failed a check that none explains"
            )),
        }
    }

    /// A failed step: Discard or Error, logged; the status to return.
    fn step_error(&mut self, func: &'static str, t: f64, t_end: f64, e: StepError) -> Status {
        #[allow(non_snake_case)]
        let F = func;
        let now = self.time;
        match e {
            StepError::Discard { reached, message } => {
                self.time = if reached.is_finite() { reached } else { now };
                self.machine = S::StepFailed;
                self.log(
                    Status::Discard,
                    LOG_STATUS_DISCARD,
                    &format!(
                        "{F}: step from {t} s to {t_end} s discarded at {} s: {message}",
                        self.time
                    ),
                );
                Status::Discard
            }
            StepError::Error(message) => {
                self.machine = S::Error;
                self.error(format!(
                    "{F}: step from {t} s to {t_end} s failed: {message}"
                ))
            }
        }
    }

    /// fmi2LastSuccessfulTime: the end of the last completed step (or where a
    /// discarded one stopped).
    pub fn last_successful_time(&self) -> f64 {
        self.time
    }

    /// Whether the last fmi2DoStep was discarded.
    pub fn step_failed(&self) -> bool {
        self.machine == S::StepFailed
    }

    // FMU state -------------------------------------------------------------

    fn snapshot_now(&self) -> Snapshot<M::State> {
        Snapshot {
            machine: self.machine,
            time: self.time,
            experiment: self.experiment,
            model: self.model.save_state(),
        }
    }

    fn register(&mut self, b: Box<Snapshot<M::State>>) -> *mut Snapshot<M::State> {
        let ptr = Box::into_raw(b);
        self.snapshots.insert(ptr as usize);
        ptr
    }

    fn snapshot(&self, func: &str, ptr: *mut Snapshot<M::State>) -> Res<&Snapshot<M::State>> {
        if ptr.is_null() || !self.snapshots.contains(&(ptr as usize)) {
            return Err(self.error(format!(
                "{func}: FMUstate is NULL or was not created by this instance"
            )));
        }
        // SAFETY: registered pointers are live boxes owned by this instance.
        Ok(unsafe { &*ptr })
    }

    /// fmi2GetFMUstate: a new state, or the current one copied over `into` when that
    /// is one of ours.
    pub fn get_fmu_state(
        &mut self,
        into: Option<*mut Snapshot<M::State>>,
    ) -> Res<*mut Snapshot<M::State>> {
        self.check(
            self.abi_name(("fmi2GetFMUstate", "fmi3GetFMUState")),
            allowed::ANY,
        )?;
        let snap = self.snapshot_now();
        match into {
            Some(ptr) if !ptr.is_null() && self.snapshots.contains(&(ptr as usize)) => {
                // SAFETY: the pointer is one of our live boxes (checked above).
                unsafe { *ptr = snap };
                Ok(ptr)
            }
            _ => Ok(self.register(Box::new(snap))),
        }
    }

    /// fmi2SetFMUstate.
    pub fn set_fmu_state(&mut self, ptr: *mut Snapshot<M::State>) -> Res<()> {
        let f = self.abi_name(("fmi2SetFMUstate", "fmi3SetFMUState"));
        self.check(f, allowed::ANY)?;
        let snap = self.snapshot(f, ptr)?.clone();
        self.machine = snap.machine;
        self.time = snap.time;
        self.experiment = snap.experiment;
        self.model.restore_state(&snap.model);
        Ok(())
    }

    /// fmi2FreeFMUstate (NULL is a no-op).
    // The pointer is dereferenced only once it has been found in the registry.
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn free_fmu_state(&mut self, ptr: *mut Snapshot<M::State>) -> Res<()> {
        let f = self.abi_name(("fmi2FreeFMUstate", "fmi3FreeFMUState"));
        self.check(f, allowed::ANY)?;
        if ptr.is_null() {
            return Ok(());
        }
        if !self.snapshots.remove(&(ptr as usize)) {
            return Err(self.error(format!("{f}: FMUstate was not created by this instance")));
        }
        // SAFETY: the pointer came from Box::into_raw in `register` and is removed now.
        drop(unsafe { Box::from_raw(ptr) });
        Ok(())
    }

    /// The serialized form of one of our states.
    pub fn serialize_fmu_state(&self, func: &str, ptr: *mut Snapshot<M::State>) -> Res<Vec<u8>> {
        self.check(func, allowed::ANY)?;
        let snap = self.snapshot(func, ptr)?;
        state_blob::encode(snap, &self.guid, M::STATE_VERSION)
            .map_err(|e| self.error(format!("{func}: {e}")))
    }

    /// fmi2DeSerializeFMUstate: decode, validate the content, register.
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Res<*mut Snapshot<M::State>> {
        #[allow(non_snake_case)]
        let F = self.abi_name(("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState"));
        self.check(F, allowed::ANY)?;
        let snap: Snapshot<M::State> = state_blob::decode(bytes, &self.guid, M::STATE_VERSION)
            .map_err(|e| self.error(format!("{F}: {e}")))?;
        let event_mode_used = self.fmi3.is_some_and(|o| o.event_mode_used);
        let content = check_experiment(&snap.experiment).and_then(|_| {
            if snap.machine == S::EventMode && !event_mode_used {
                Err("it is in Event Mode, which this instance does not use".into())
            } else if snap.time.is_finite() {
                M::validate_state(&snap.model)
            } else {
                Err(format!("time {} is not finite", snap.time))
            }
        });
        content.map_err(|e| self.error(format!("{F}: the state's content is invalid: {e}")))?;
        Ok(self.register(Box::new(snap)))
    }

    /// A warning in `logStatusWarning` (for the FFI's own notices).
    pub fn warn(&self, msg: &str) {
        self.log(Status::Warning, LOG_STATUS_WARNING, msg);
    }
}

fn check_experiment(e: &Experiment) -> Result<(), String> {
    if !e.start_time.is_finite() {
        return Err(format!("startTime = {} is not finite", e.start_time));
    }
    if let Some(t) = e.stop_time {
        if !(t.is_finite() && t >= e.start_time) {
            return Err(format!(
                "stopTime = {t} is not a finite time after startTime = {}",
                e.start_time
            ));
        }
    }
    if let Some(tol) = e.tolerance {
        if !(tol.is_finite() && tol > 0.0 && tol < 0.1) {
            return Err(format!("tolerance = {tol} must be in (0, 0.1)"));
        }
    }
    Ok(())
}

impl<M: Model> Drop for Instance<M> {
    fn drop(&mut self) {
        for ptr in self.snapshots.drain() {
            // SAFETY: every registered pointer is a live box owned by this instance.
            drop(unsafe { Box::from_raw(ptr as *mut Snapshot<M::State>) });
        }
    }
}

/// Why a DoStep from the FMU time `now` fails, its state aside ([`step_failure`]).
#[derive(Debug, Clone, Copy, PartialEq)]
enum StepFailure {
    /// The step size is not a finite number > 0.
    StepSize,
    /// The communication point is not the FMU time (to 1e-9 relative, at least 1e-9 s).
    NotAtTime,
    /// t + h rounds to t (or to the FMU time).
    TooSmall,
    /// t + h passes the experiment's stop time (to the same tolerance).
    PastStop(f64),
}

/// The first of DoStep's checks of (t, h) that fails, in the order the messages give
/// them: the step size, the communication point, the step's end, the stop time.
fn step_failure(now: f64, stop: Option<f64>, t: f64, h: f64) -> Option<StepFailure> {
    if !(h > 0.0 && h.is_finite()) {
        return Some(StepFailure::StepSize);
    }
    if !t.is_finite() || (t - now).abs() > time_tolerance(now) {
        return Some(StepFailure::NotAtTime);
    }
    let t_end = t + h;
    if t_end <= t || t_end <= now {
        return Some(StepFailure::TooSmall);
    }
    match stop {
        Some(stop) if t_end > stop + time_tolerance(stop) => Some(StepFailure::PastStop(stop)),
        _ => None,
    }
}

/// [`step_failure`] is None: the same checks as one condition of comparisons (a NaN or an
/// infinite `t` or `h` fails them), for the path of a good DoStep.
#[inline]
fn step_fits(now: f64, stop: Option<f64>, t: f64, h: f64) -> bool {
    let t_end = t + h;
    h > 0.0
        && h < f64::INFINITY
        && (t - now).abs() <= time_tolerance(now)
        && t_end > t
        && t_end > now
        && !stop.is_some_and(|stop| t_end > stop + time_tolerance(stop))
}

/// How far a communication point or a step's end may be from a time `x` (s) and still
/// be taken as it: 1e-9 relative, at least 1e-9 s.
#[inline]
fn time_tolerance(x: f64) -> f64 {
    1e-9 * x.abs().max(1.0)
}

/// Why a set call is refused (the first offending value reference decides).
enum SetRefusal<'a, M> {
    /// The FMI 3.0 time variable.
    Time,
    /// A parameter after initialization.
    Fixed(&'a Variable<M>),
    /// An output or a calculated parameter.
    Computed(&'a Variable<M>),
    /// A value the variable refuses: the value and the reason.
    Value(&'a Variable<M>, f64, String),
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fast condition and the explained checks agree on every combination of
    /// ordinary, boundary and non-finite values of the FMU time, the stop time, the
    /// communication point and the step size.
    #[test]
    fn the_step_checks_condition_is_the_explained_checks() {
        // A NaN FMU time cannot arise (a finite start time, finite steps, a state with a
        // finite time): the two forms differ there (the condition rejects it), so it is not
        // among the times.
        let times = [
            0.0,
            -0.0,
            1e-300,
            1e-9,
            0.5,
            1.0,
            1e6,
            1e300,
            -2.0,
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        let nasty = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY];
        let mut cases = 0;
        for &now in &times {
            let mut ts: Vec<f64> = nasty.to_vec();
            for d in [0.0, 5e-10, 9.99e-10, 1e-9, 1.01e-9, 2e-9, -1e-9, 1e-3] {
                ts.push(now + d * now.abs().max(1.0));
            }
            let mut hs: Vec<f64> = nasty.to_vec();
            // 1e-9 from 1 - 1e-9 rounds to the FMU time 1 exactly: too small to advance
            hs.extend([
                0.0,
                -0.0,
                -1e-3,
                1e-320,
                1e-16,
                1e-9,
                1e-3,
                1.0,
                1e300,
                f64::MAX,
            ]);
            let mut stops: Vec<Option<f64>> = vec![None, Some(f64::INFINITY)];
            for d in [0.0, 1e-3, 1.0, -1.0] {
                stops.push(Some(now + d));
            }
            for &t in &ts {
                for &h in &hs {
                    for &stop in &stops {
                        let fits = step_fits(now, stop, t, h);
                        let failure = step_failure(now, stop, t, h);
                        assert_eq!(
                            fits,
                            failure.is_none(),
                            "now {now:e} stop {stop:?} t {t:e} h {h:e}: {failure:?}"
                        );
                        cases += 1;
                    }
                }
            }
        }
        assert!(cases > 5000, "{cases}");
        // each failure is reachable
        assert_eq!(
            step_failure(0.0, None, 0.0, f64::NAN),
            Some(StepFailure::StepSize)
        );
        assert_eq!(
            step_failure(0.0, None, 1.0, 1e-3),
            Some(StepFailure::NotAtTime)
        );
        assert_eq!(
            step_failure(1e300, None, 1e300, 1e-3),
            Some(StepFailure::TooSmall)
        );
        assert_eq!(
            step_failure(1.0, None, 1.0 - 1e-9, 1e-9),
            Some(StepFailure::TooSmall)
        );
        assert_eq!(
            step_failure(0.0, Some(5e-4), 0.0, 1e-3),
            Some(StepFailure::PastStop(5e-4))
        );
        assert_eq!(step_failure(0.0, Some(1e-3), 0.0, 1e-3), None);
    }
}
