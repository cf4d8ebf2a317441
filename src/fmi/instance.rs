//! One FMU instance: the FMI 2.0 co-simulation state machine (FMI 2.0 §4.2.4), value
//! access through the variable table, DoStep over the plant, FMU state and logging.
//! No raw pointers here: the C ABI lives in `exports`, the physics in `crate::physics`.

use std::collections::HashSet;

use serde::{Deserialize, Serialize};

use super::state_blob;
use super::variables::{by_vr, Access, Calculated, Causality, VarType, Variable};
use crate::physics::trim::{full_trim, trim_at};
use crate::physics::{EventKind, Inputs, Outputs, Params, Plant};

/// Status codes, mapped one to one onto fmi2Status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

/// States of the co-simulation state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum ModelState {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}

use ModelState as S;

/// Which states a function may be called in (after the Reference FMUs' masks).
pub mod allowed {
    use super::ModelState::{self, *};
    pub const ANY: &[ModelState] = &[
        Instantiated,
        InitializationMode,
        StepComplete,
        StepFailed,
        Terminated,
        Error,
    ];
    pub const SETUP: &[ModelState] = &[Instantiated];
    pub const ENTER_INIT: &[ModelState] = &[Instantiated];
    pub const EXIT_INIT: &[ModelState] = &[InitializationMode];
    pub const TERMINATE: &[ModelState] = &[StepComplete, StepFailed];
    pub const GET: &[ModelState] = &[
        InitializationMode,
        StepComplete,
        StepFailed,
        Terminated,
        Error,
    ];
    pub const SET: &[ModelState] = &[Instantiated, InitializationMode, StepComplete];
    pub const DO_STEP: &[ModelState] = &[StepComplete];
    pub const STATUS: &[ModelState] = &[StepComplete, StepFailed, Terminated];
    pub const NONE: &[ModelState] = &[];
}

/// Log categories a message can belong to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    Events,
    StatusWarning,
    StatusError,
}

impl Category {
    pub fn name(self) -> &'static str {
        match self {
            Self::Events => "logEvents",
            Self::StatusWarning => "logStatusWarning",
            Self::StatusError => "logStatusError",
        }
    }
}

/// Where log messages go (the master's logger callback, wrapped by `exports`).
pub type LogSink = Box<dyn Fn(Status, &str, &str) + Send>;

#[derive(Debug, Clone, Copy)]
struct LogFilter {
    events: bool,
    warning: bool,
    error: bool,
}

impl LogFilter {
    /// loggingOn = true enables every category; off, errors are still reported.
    fn new(on: bool) -> Self {
        Self {
            events: on,
            warning: on,
            error: true,
        }
    }
    fn enabled(&self, c: Category) -> bool {
        match c {
            Category::Events => self.events,
            Category::StatusWarning => self.warning,
            Category::StatusError => self.error,
        }
    }
}

/// Everything an FMU state snapshot holds.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct InstanceData {
    state: ModelState,
    /// Parameters as loaded from the resources (what Reset returns to).
    base_params: Params,
    /// Parameters as set by the master.
    params: Params,
    inputs: Inputs,
    start_time: f64,
    stop_time: Option<f64>,
    tolerance: Option<f64>,
    /// The plant, from EnterInitializationMode on.
    plant: Option<Plant>,
    calculated: Option<Calculated>,
}

pub struct Instance {
    pub name: String,
    log: LogSink,
    filter: LogFilter,
    data: InstanceData,
    /// FMU states handed out by this instance and not yet freed.
    snapshots: HashSet<usize>,
}

/// Result of a call that also reports a status.
pub type Res<T> = Result<T, Status>;

fn nan_calculated() -> Calculated {
    Calculated {
        T_trim: f64::NAN,
        M_elev_trim: f64::NAN,
        trim_residual: f64::NAN,
        eta_trim: f64::NAN,
    }
}

impl Instance {
    pub fn new(name: String, params: Params, logging_on: bool, log: LogSink) -> Self {
        Self {
            name,
            log,
            filter: LogFilter::new(logging_on),
            data: InstanceData {
                state: S::Instantiated,
                base_params: params.clone(),
                params,
                inputs: Inputs::default(),
                start_time: 0.0,
                stop_time: None,
                tolerance: None,
                plant: None,
                calculated: None,
            },
            snapshots: HashSet::new(),
        }
    }

    pub fn state(&self) -> ModelState {
        self.data.state
    }

    /// Force the error state (after a caught panic).
    pub fn fail(&mut self, msg: &str) {
        self.data.state = S::Error;
        self.log(Status::Error, Category::StatusError, msg);
    }

    pub fn log(&self, status: Status, category: Category, msg: &str) {
        if self.filter.enabled(category) {
            (self.log)(status, category.name(), msg);
        }
    }

    pub fn error(&self, msg: impl AsRef<str>) -> Status {
        self.log(Status::Error, Category::StatusError, msg.as_ref());
        Status::Error
    }

    /// Check the call against the state machine; illegal calls change nothing.
    pub fn check(&self, func: &str, allowed: &[ModelState]) -> Res<()> {
        if allowed.contains(&self.data.state) {
            Ok(())
        } else {
            Err(self.error(format!(
                "{func}: illegal call sequence: not allowed in state {:?}",
                self.data.state
            )))
        }
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Res<()> {
        if categories.is_empty() {
            self.filter = LogFilter {
                events: on,
                warning: on,
                error: on,
            };
            return Ok(());
        }
        let mut f = self.filter;
        for c in categories {
            match c.as_str() {
                "logEvents" => f.events = on,
                "logStatusWarning" => f.warning = on,
                "logStatusError" => f.error = on,
                "logAll" => {
                    f = LogFilter {
                        events: on,
                        warning: on,
                        error: on,
                    }
                }
                other => {
                    return Err(self.error(format!(
                        "fmi2SetDebugLogging: unknown log category `{other}` (known: logEvents, logStatusWarning, logStatusError, logAll)"
                    )))
                }
            }
        }
        self.filter = f;
        Ok(())
    }

    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Res<()> {
        self.check("fmi2SetupExperiment", allowed::SETUP)?;
        if !start.is_finite() {
            return Err(self.error(format!(
                "fmi2SetupExperiment: startTime = {start} is not finite"
            )));
        }
        if let Some(t) = stop {
            if !(t.is_finite() && t >= start) {
                return Err(self.error(format!("fmi2SetupExperiment: stopTime = {t} is not a finite time after startTime = {start}")));
            }
        }
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0 && tol < 0.1) {
                return Err(self.error(format!(
                    "fmi2SetupExperiment: tolerance = {tol} must be in (0, 0.1)"
                )));
            }
        }
        self.data.start_time = start;
        self.data.stop_time = stop;
        self.data.tolerance = tolerance;
        Ok(())
    }

    /// Parameters in effect: the master's, with a tolerance from SetupExperiment.
    fn effective_params(&self) -> Params {
        let mut p = self.data.params.clone();
        if let Some(tol) = self.data.tolerance {
            p.rtol = tol;
        }
        p
    }

    /// Build the plant from the current parameters (InitializationMode).
    fn rebuild_plant(&mut self, func: &str) -> Res<()> {
        let p = self.effective_params();
        match Plant::new(p) {
            Ok(mut plant) => {
                plant.set_time(self.data.start_time);
                self.data.plant = Some(plant);
                self.data.calculated = None;
                Ok(())
            }
            Err(e) => {
                self.data.plant = None;
                Err(self.error(format!("{func}: {e}")))
            }
        }
    }

    pub fn enter_initialization_mode(&mut self) -> Res<()> {
        self.check("fmi2EnterInitializationMode", allowed::ENTER_INIT)?;
        self.rebuild_plant("fmi2EnterInitializationMode")?;
        self.data.state = S::InitializationMode;
        Ok(())
    }

    pub fn exit_initialization_mode(&mut self) -> Res<()> {
        self.check("fmi2ExitInitializationMode", allowed::EXIT_INIT)?;
        if self.data.plant.is_none() {
            self.rebuild_plant("fmi2ExitInitializationMode")?;
        }
        self.data.state = S::StepComplete;
        Ok(())
    }

    pub fn terminate(&mut self) -> Res<()> {
        self.check("fmi2Terminate", allowed::TERMINATE)?;
        self.data.state = S::Terminated;
        Ok(())
    }

    /// Back to Instantiated with the start values (those of the resource file).
    pub fn reset(&mut self) -> Res<()> {
        self.check("fmi2Reset", allowed::ANY)?;
        let base = self.data.base_params.clone();
        self.data = InstanceData {
            state: S::Instantiated,
            base_params: base.clone(),
            params: base,
            inputs: Inputs::default(),
            start_time: 0.0,
            stop_time: None,
            tolerance: None,
            plant: None,
            calculated: None,
        };
        Ok(())
    }

    fn calculated(&mut self) -> Calculated {
        if let Some(c) = self.data.calculated {
            return c;
        }
        let p = self.effective_params();
        let c = match trim_at(&p, p.eta0) {
            Ok(t) => Calculated {
                T_trim: t.thrust,
                M_elev_trim: t.elevator_moment,
                trim_residual: t.vertical_residual,
                eta_trim: full_trim(&p, p.eta0).map(|t| t.eta).unwrap_or(f64::NAN),
            },
            Err(_) => nan_calculated(),
        };
        self.data.calculated = Some(c);
        c
    }

    fn outputs(&self) -> Option<Outputs> {
        self.data.plant.as_ref().map(|p| p.outputs())
    }

    fn variable(&self, func: &str, vr: u32, ty: VarType) -> Res<&'static Variable> {
        match by_vr(vr) {
            Some(v) if v.ty == ty => Ok(v),
            Some(v) => Err(self.error(format!(
                "{func}: value reference {vr} (`{}`) is of type {:?}, not {ty:?}",
                v.name, v.ty
            ))),
            None => Err(self.error(format!("{func}: unknown value reference {vr}"))),
        }
    }

    /// Read values (any type, as f64). Fails as a whole on the first bad reference.
    pub fn get(&mut self, func: &str, ty: VarType, vrs: &[u32], out: &mut [f64]) -> Res<()> {
        self.check(func, allowed::GET)?;
        let vars: Vec<&Variable> = vrs
            .iter()
            .map(|&vr| self.variable(func, vr, ty))
            .collect::<Res<_>>()?;
        let needs_outputs = vars.iter().any(|v| matches!(v.access, Access::Output(_)));
        let outputs = if needs_outputs { self.outputs() } else { None };
        let needs_calc = vars
            .iter()
            .any(|v| matches!(v.access, Access::Calculated(_)));
        let calc = if needs_calc {
            Some(self.calculated())
        } else {
            None
        };
        for (slot, v) in out.iter_mut().zip(&vars) {
            *slot = match v.access {
                Access::Param { get, .. } => get(&self.data.params),
                Access::Input { get, .. } => get(&self.data.inputs),
                Access::Output(get) => match &outputs {
                    Some(o) => get(o),
                    None => {
                        return Err(self.error(format!(
                            "{func}: `{}` is not available before initialization",
                            v.name
                        )))
                    }
                },
                Access::Calculated(get) => calc.map(|c| get(&c)).unwrap_or(f64::NAN),
            };
        }
        Ok(())
    }

    /// Write values. All are checked before any is applied, so a bad call changes nothing.
    pub fn set(&mut self, func: &str, ty: VarType, vrs: &[u32], values: &[f64]) -> Res<()> {
        self.check(func, allowed::SET)?;
        let state = self.data.state;
        let mut params = self.data.params.clone();
        let mut inputs = self.data.inputs;
        let mut params_changed = false;
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = self.variable(func, vr, ty)?;
            if !value.is_finite() {
                return Err(self.error(format!(
                    "{func}: `{}` = {value} is not a finite number; nothing was set",
                    v.name
                )));
            }
            match v.access {
                Access::Param { set, .. } => {
                    if !matches!(state, S::Instantiated | S::InitializationMode) {
                        return Err(self.error(format!(
                            "{func}: `{}` is a fixed parameter and cannot be set after initialization; nothing was set",
                            v.name
                        )));
                    }
                    if let Err(why) = set(&mut params, value) {
                        return Err(self.error(format!(
                            "{func}: `{}` = {value}: {why}; nothing was set",
                            v.name
                        )));
                    }
                    params_changed = true;
                }
                Access::Input { set, .. } => set(&mut inputs, value),
                Access::Output(_) | Access::Calculated(_) => {
                    let what = if v.causality == Causality::Output {
                        "an output"
                    } else {
                        "a calculated parameter"
                    };
                    return Err(self.error(format!(
                        "{func}: `{}` is {what} and cannot be set; nothing was set",
                        v.name
                    )));
                }
            }
        }
        self.data.inputs = inputs;
        if params_changed {
            self.data.params = params;
            self.data.calculated = None;
            if state == S::InitializationMode {
                // The plant follows the parameters; an invalid set is reported at exit.
                let p = self.effective_params();
                self.data.plant = Plant::new(p).ok().map(|mut pl| {
                    pl.set_time(self.data.start_time);
                    pl
                });
            }
        }
        if let Some(plant) = self.data.plant.as_mut() {
            // Inputs are finite (checked above), so this cannot fail.
            let _ = plant.set_inputs(inputs);
        }
        Ok(())
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> Res<()> {
        self.check("fmi2DoStep", allowed::DO_STEP)?;
        let plant_time = match &self.data.plant {
            Some(p) => p.time(),
            None => return Err(self.error("fmi2DoStep: no plant (initialization failed)")),
        };
        if !(h > 0.0 && h.is_finite()) {
            return Err(self.error(format!(
                "fmi2DoStep: communicationStepSize = {h} must be a finite number > 0"
            )));
        }
        let tol = 1e-9 * plant_time.abs().max(1.0);
        if !t.is_finite() || (t - plant_time).abs() > tol {
            return Err(self.error(format!(
                "fmi2DoStep: currentCommunicationPoint = {t} s does not match the FMU time {plant_time} s"
            )));
        }
        let t_end = t + h;
        if let Some(stop) = self.data.stop_time {
            if t_end > stop + 1e-9 * stop.abs().max(1.0) {
                return Err(self.error(format!(
                    "fmi2DoStep: step to {t_end} s passes stopTime = {stop} s"
                )));
            }
        }
        let inputs = self.data.inputs;
        let Some(plant) = self.data.plant.as_mut() else {
            return Err(Status::Error);
        };
        let result = plant.set_inputs(inputs).and_then(|_| plant.advance(t_end));
        let metrics = *plant.metrics();
        match result {
            Ok(events) => {
                for e in events {
                    let msg = match e.kind {
                        EventKind::Release => format!(
                            "t = {:.9} s: latch released (f_sep = {} N)",
                            e.t, inputs.f_sep
                        ),
                        EventKind::BottomStop => {
                            format!("t = {:.9} s: TMV landed on the tube bottom", e.t)
                        }
                        EventKind::LeaveStop => {
                            format!("t = {:.9} s: TMV left the tube bottom", e.t)
                        }
                        EventKind::NoseAtMouth => {
                            format!("t = {:.9} s: TMV nose at the tube mouth", e.t)
                        }
                        EventKind::Exit => {
                            let m = metrics;
                            format!(
                                "t = {:.9} s: TMV left the tube (separation): t_L = {:.6} s, d_eta = {:.6} deg, v_s = {:.6} m/s",
                                e.t,
                                m.t_L,
                                m.d_eta.to_degrees(),
                                m.v_s
                            )
                        }
                        EventKind::Broach => {
                            format!("t = {:.9} s: TMV reached the free surface", e.t)
                        }
                    };
                    self.log(Status::Ok, Category::Events, &msg);
                }
                Ok(())
            }
            Err(e) => {
                self.data.state = S::Error;
                Err(self.error(format!(
                    "fmi2DoStep: step from {t} s to {t_end} s failed: {e}"
                )))
            }
        }
    }

    pub fn last_successful_time(&self) -> f64 {
        self.data
            .plant
            .as_ref()
            .map(|p| p.time())
            .unwrap_or(self.data.start_time)
    }

    // FMU state -------------------------------------------------------------
    //
    // Snapshot pointers come from the master. Each is dereferenced only after it has
    // been found in this instance's registry of live boxes, hence the allowances.

    /// Copy the state into a new snapshot (or over `into`, one of ours).
    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn get_fmu_state(&mut self, into: Option<*mut InstanceData>) -> Res<*mut InstanceData> {
        self.check("fmi2GetFMUstate", allowed::ANY)?;
        match into {
            Some(ptr) if !ptr.is_null() => {
                if !self.snapshots.contains(&(ptr as usize)) {
                    return Err(
                        self.error("fmi2GetFMUstate: FMUstate was not created by this instance")
                    );
                }
                // SAFETY: the pointer is one of our live boxes (checked above).
                unsafe { *ptr = self.data.clone() };
                Ok(ptr)
            }
            _ => Ok(self.register(Box::new(self.data.clone()))),
        }
    }

    fn register(&mut self, b: Box<InstanceData>) -> *mut InstanceData {
        let ptr = Box::into_raw(b);
        self.snapshots.insert(ptr as usize);
        ptr
    }

    fn snapshot(&self, func: &str, ptr: *mut InstanceData) -> Res<&InstanceData> {
        if ptr.is_null() || !self.snapshots.contains(&(ptr as usize)) {
            return Err(self.error(format!(
                "{func}: FMUstate is NULL or was not created by this instance"
            )));
        }
        // SAFETY: registered pointers are live boxes owned by this instance.
        Ok(unsafe { &*ptr })
    }

    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn set_fmu_state(&mut self, ptr: *mut InstanceData) -> Res<()> {
        self.check("fmi2SetFMUstate", allowed::ANY)?;
        let snap = self.snapshot("fmi2SetFMUstate", ptr)?.clone();
        self.data = snap;
        Ok(())
    }

    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn free_fmu_state(&mut self, ptr: *mut InstanceData) -> Res<()> {
        self.check("fmi2FreeFMUstate", allowed::ANY)?;
        if ptr.is_null() {
            return Ok(());
        }
        if !self.snapshots.remove(&(ptr as usize)) {
            return Err(self.error("fmi2FreeFMUstate: FMUstate was not created by this instance"));
        }
        // SAFETY: the pointer came from Box::into_raw in `register` and is removed now.
        drop(unsafe { Box::from_raw(ptr) });
        Ok(())
    }

    #[allow(clippy::not_unsafe_ptr_arg_deref)]
    pub fn serialize_fmu_state(&self, func: &str, ptr: *mut InstanceData) -> Res<Vec<u8>> {
        self.check(func, allowed::ANY)?;
        let snap = self.snapshot(func, ptr)?;
        state_blob::encode(snap).map_err(|e| self.error(format!("{func}: {e}")))
    }

    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> Res<*mut InstanceData> {
        self.check("fmi2DeSerializeFMUstate", allowed::ANY)?;
        let data: InstanceData = state_blob::decode(bytes)
            .map_err(|e| self.error(format!("fmi2DeSerializeFMUstate: {e}")))?;
        Ok(self.register(Box::new(data)))
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        for ptr in self.snapshots.drain() {
            // SAFETY: every registered pointer is a live box owned by this instance.
            drop(unsafe { Box::from_raw(ptr as *mut InstanceData) });
        }
    }
}
