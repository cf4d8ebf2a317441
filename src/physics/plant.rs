//! The stepping driver of the plant: integrates the [hybrid model](super::hybrid)
//! between events with Dormand–Prince 8(5,3) (and, for steps clipped far below their
//! natural size in a closed loop, a low-order pair: [`super::integrator`]), locates
//! every event inside the integrator's step on the dense output (Illinois regula falsi),
//! switches the mode there and restarts, so results do not depend on how a caller chops
//! time. A step that runs past the requested time is kept (the look-ahead) and later
//! requests with the same inputs and mode are answered from its dense output.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::equations::{ix, State, Tank, N_STATE};
use super::extrema::StepEnds;
use super::hybrid::{
    moment_response, rhs, Event, EventKind, Hybrid, Metrics, Mode, Phase, MAX_WATCH,
};
use super::integrator::{step_into, Controller, Dense, IntegrationError, Step};
use super::loads::Inputs;
use super::params::{ParamError, Params, ValidityAction};
use super::validity::{self, ValidityLog};

/// Why the plant cannot be built or advanced.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlantError {
    /// Invalid parameters.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// The integrator failed for a reason other than a collapsing step (the right-hand
    /// side is not finite); the plant is left where it was.
    #[error(transparent)]
    Integration(#[from] IntegrationError),
    /// The step size collapsed (the integrator's step size underflow): the equations
    /// are too stiff or singular there for an explicit method; the plant is left where
    /// it was (the FMU returns fmi2Discard).
    #[error("step size collapse (stiff or singular): {source}; the step from t = {now} s to {target} s is abandoned and the plant stays at t = {now} s")]
    StepSizeCollapse {
        /// The plant's time, s (unchanged).
        now: f64,
        /// The requested time, s.
        target: f64,
        /// The integrator's error.
        source: IntegrationError,
    },
    /// `validity_action` = stop and the state left the validity envelope: the advance
    /// is abandoned and the plant left where it was.
    #[error("validity envelope left at t = {t} s: `{flag}` raised ({detail}); validity_action = 1 (stop) ends the simulation here")]
    Validity {
        /// The flag's name (the lowest bit raised).
        flag: &'static str,
        /// Time of the first sampled state with the flag, s.
        t: f64,
        /// Its measured value.
        detail: String,
    },
    /// An input is NaN or infinite.
    #[error("input `{0}` is not a finite number")]
    BadInput(&'static str),
    /// The advance needed more right-hand-side evaluations than its work bound
    /// (`max_rhs_per_advance`); the plant is left where it was.
    #[error("the step from t = {now} s to {target} s needs more than {limit} right-hand-side evaluations (max_rhs_per_advance); the plant stays at t = {now} s: try a shorter step")]
    WorkLimit {
        /// The plant's time, s (unchanged).
        now: f64,
        /// The requested time, s.
        target: f64,
        /// The bound.
        limit: u32,
    },
    /// A target time before the plant's time, or not finite.
    #[error("cannot advance to t = {target} s from t = {now} s")]
    BadTarget {
        /// The plant's time, s.
        now: f64,
        /// The requested time, s.
        target: f64,
    },
}

/// Bound on the magnitude of every state value of a plausible plant (m, m/s, rad,
/// N s): restored states beyond it are refused.
pub const PLAUSIBLE: f64 = 1e12;

/// Largest integration step, s: bounds how far a look-ahead step may run past the
/// communication point, and how long an event function is trusted between samples.
pub const MAX_STEP: f64 = 0.1;

/// An accepted step that runs past the last communication point. Later advances with
/// the same inputs and mode are answered from its dense output; any change drops it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct Lookahead {
    dense: Dense<N_STATE>,
    /// The step is valid up to here: its end, or the event inside it.
    t_valid: f64,
    y_valid: State,
    /// f(t_valid, y_valid) when no event ends the step.
    f_valid: State,
    event: Option<EventKind>,
    inputs: Inputs,
    mode: Mode,
    /// The step's ends, for the extrema inside it.
    ends: StepEnds,
}

/// f(t, y) at the plant's present time and state with the inputs and mode it was
/// evaluated at: the end derivative of the last advance's last step, which a low-order
/// step has evaluated anyway ([`Step::f1_if_known`]). When the next advance brings inputs
/// that differ from these in the elevator moment alone (a pitch controller in the loop),
/// its first derivative is this one plus the moment's response
/// ([`moment_response`]: the moment enters the right-hand side linearly), and the restart
/// evaluates no loads.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct EndDerivative {
    t: f64,
    mode: Mode,
    inputs: Inputs,
    f: State,
}

impl EndDerivative {
    /// f(t, y) with the inputs `u` into `f`, if this derivative serves it (same time and
    /// mode, inputs that differ at most in the elevator moment); whether it did.
    fn serve(&self, p: &Params, t: f64, mode: &Mode, y: &State, u: &Inputs, f: &mut State) -> bool {
        let same_but_moment = Inputs {
            M_elev: u.M_elev,
            ..self.inputs
        } == *u;
        if self.t != t || self.mode != *mode || !same_but_moment {
            return false;
        }
        *f = self.f;
        let dm = u.M_elev - self.inputs.M_elev;
        if dm != 0.0 {
            let d = moment_response(p, mode, u, y, dm);
            for (i, di) in [ix::VX, ix::VY, ix::ETAD, ix::SD].into_iter().zip(d) {
                f[i] += di;
            }
        }
        true
    }
}

/// What an advance may change, kept to put the plant back when it fails: all of it but
/// the parameters and the inputs, which an advance does not change.
struct Undo {
    t: f64,
    y: State,
    mode: Mode,
    metrics: Metrics,
    validity: ValidityLog,
    ctl: Controller,
    lookahead: Option<Lookahead>,
    last_inputs: Option<Inputs>,
    input_change_streak: u32,
}

impl Undo {
    fn restore(self, plant: &mut Plant) {
        plant.h.t = self.t;
        plant.h.y = self.y;
        plant.h.mode = self.mode;
        plant.h.metrics = self.metrics;
        plant.h.validity = self.validity;
        plant.ctl = self.ctl;
        plant.lookahead = self.lookahead;
        plant.last_inputs = self.last_inputs;
        plant.input_change_streak = self.input_change_streak;
    }
}

/// The coupled plant: the hybrid state, its inputs and the solver state. `Clone` is a
/// complete snapshot; serde gives its serialized form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plant {
    h: Hybrid,
    inputs: Inputs,
    ctl: Controller,
    lookahead: Option<Lookahead>,
    /// The inputs of the last advance (None before the first).
    last_inputs: Option<Inputs>,
    /// How many advances in a row began with inputs that differ from the last advance's.
    input_change_streak: u32,
    /// f(t, y) at the present (t, y), when the last advance's last step left it.
    end_derivative: Option<EndDerivative>,
    /// Storage for the integrator's step, reused by every advance: not part of the
    /// plant's state (not compared, copied or serialized).
    #[serde(skip)]
    step_buf: StepBuf,
}

/// [`Plant::step_buf`]: a clone is fresh storage, and any two are equal.
struct StepBuf(Step<N_STATE>);

impl Default for StepBuf {
    fn default() -> Self {
        Self(Step::empty())
    }
}

impl Clone for StepBuf {
    fn clone(&self) -> Self {
        Self::default()
    }
}

impl PartialEq for StepBuf {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl std::fmt::Debug for StepBuf {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("StepBuf")
    }
}

/// From this many advances in a row with new inputs on (a controller in the loop), steps
/// stop at the communication point instead of running past it: the look-ahead step and
/// its dense output would be thrown away at the next change. Such a step is far shorter
/// than the natural one and is taken by a low-order pair where its error allows
/// ([`super::integrator`]): 3 evaluations for Bogacki–Shampine 3(2), 6 for
/// Dormand–Prince 5(4), or 11 for Dormand–Prince 8(5,3), whose end derivative is then
/// left unevaluated (see [`Step::f1`]), after the derivative at the new inputs: the last
/// step's end derivative plus the moment's response when only M_elev changed
/// ([`EndDerivative`]), else one evaluation. One change (a pulse edge)
/// or two in a row (both edges of a pulse shorter than a communication interval) keep
/// the natural steps.
pub const CLOSED_LOOP_STREAK: u32 = 3;

impl Plant {
    /// A plant at rest in its initial condition (see [`Hybrid::initial`]).
    pub fn new(params: Params) -> Result<Self, PlantError> {
        params.validate()?;
        let mut ctl = Controller::new(params.rtol, params.atol);
        ctl.h_max = MAX_STEP;
        let mut plant = Self {
            h: Hybrid::initial(params),
            inputs: Inputs::default(),
            ctl,
            lookahead: None,
            last_inputs: None,
            input_change_streak: 0,
            end_derivative: None,
            step_buf: StepBuf::default(),
        };
        plant.observe_start();
        Ok(plant)
    }

    /// Start the plant at time `t0` (the FMU's startTime) instead of 0.
    pub fn set_time(&mut self, t0: f64) {
        self.h.t = t0;
        self.lookahead = None;
        self.end_derivative = None;
        self.observe_start();
    }

    /// The validity flags of the initial state, recorded whatever `validity_action`
    /// (with stop, the first advance then fails).
    fn observe_start(&mut self) {
        self.h.validity = ValidityLog::default();
        let f = validity::flags(&self.h.params, &self.h.metrics, &self.h.y, &self.inputs);
        self.h.validity.raise(f, self.h.t);
    }

    /// Sample the validity flags of the present state: record the new ones, or with
    /// `validity_action` = stop refuse them (the state is not recorded).
    fn observe(&mut self) -> Result<(), PlantError> {
        Self::observe_in(&mut self.h, &self.inputs)
    }

    /// [`Self::observe`] on the hybrid state alone (the plant's other fields stay free).
    fn observe_in(h: &mut Hybrid, u: &Inputs) -> Result<(), PlantError> {
        let (p, y) = (&h.params, &h.y);
        // The log is sticky: a flag raised before need not be tested again.
        let new = validity::flags_among(!h.validity.ever & validity::ALL, p, &h.metrics, y, u);
        if new == 0 {
            return Ok(());
        }
        if p.validity_action == ValidityAction::Stop {
            return Err(Self::validity_stop(h, new, h.t, u));
        }
        h.validity.raise(new, h.t);
        Ok(())
    }

    /// The error of a validity stop: the first of the flags `raised`, at time `t`, with
    /// its measured value in the present state. Out of the step's way (`cold`): the
    /// answer of a DoStep stays a few cache lines of code.
    #[cold]
    #[inline(never)]
    fn validity_stop(h: &Hybrid, raised: u32, t: f64, u: &Inputs) -> PlantError {
        let bit: u32 = 1 << raised.trailing_zeros();
        PlantError::Validity {
            flag: validity::first_name(raised),
            t,
            detail: validity::measure(bit, &h.params, &h.metrics, &h.y, u),
        }
    }

    /// Update the least pitch rate and the deepest sinking since the release with the
    /// present state and, for the part (ta, tb) of a step, with the extrema inside it:
    /// `inside` are the step's stationary times there ([`StepEnds::stationary`]) with
    /// its dense output to evaluate them on ([`super::extrema`]).
    #[inline]
    fn track(h: &mut Hybrid, inside: Option<([Option<f64>; 4], &Dense<N_STATE>)>) {
        let m = &mut h.metrics;
        if !m.t_release.is_finite() {
            return;
        }
        let y = &h.y;
        let (mut etad_min, mut y_min) = (m.etad_min.min(y[ix::ETAD]), y[ix::Y]);
        if let Some((times, dense)) = inside {
            for (k, t) in times.iter().enumerate() {
                if let Some(t) = t {
                    let v = dense.eval(*t);
                    if k < 2 {
                        etad_min = etad_min.min(v[ix::ETAD]);
                    } else {
                        y_min = y_min.min(v[ix::Y]);
                    }
                }
            }
        }
        m.etad_min = etad_min;
        m.sink_max = m.sink_max.max(m.y_release - y_min);
    }

    /// The stationary times of the tracked quantities in (ta, tb) of a step, or None when
    /// there are none or nothing is tracked yet (before the release).
    fn stationary(h: &Hybrid, ends: &StepEnds, ta: f64, tb: f64) -> Option<[Option<f64>; 4]> {
        if !h.metrics.t_release.is_finite() {
            return None;
        }
        let times = ends.stationary(ta, tb);
        times.iter().any(Option::is_some).then_some(times)
    }

    /// The validity flags of the present state (bits of [`validity`]).
    pub fn validity_now(&self) -> u32 {
        validity::flags(&self.h.params, &self.h.metrics, &self.h.y, &self.inputs)
    }

    /// The validity flags raised so far (sticky) and when each was first raised.
    pub fn validity_log(&self) -> &ValidityLog {
        &self.h.validity
    }

    /// The parameters.
    pub fn params(&self) -> &Params {
        &self.h.params
    }
    /// Time, s.
    pub fn time(&self) -> f64 {
        self.h.t
    }
    /// The continuous state (indices in [`ix`]).
    pub fn state(&self) -> &State {
        &self.h.y
    }
    /// The discrete mode.
    pub fn mode(&self) -> Mode {
        self.h.mode
    }
    /// The phase.
    pub fn phase(&self) -> Phase {
        self.h.mode.phase
    }
    /// The inputs in effect.
    pub fn inputs(&self) -> &Inputs {
        &self.inputs
    }
    /// The separation metrics latched so far.
    pub fn metrics(&self) -> &Metrics {
        &self.h.metrics
    }
    /// The hybrid state.
    pub fn hybrid(&self) -> &Hybrid {
        &self.h
    }
    /// The step-size controller (its counters: steps, rejections, RHS evaluations).
    pub fn controller(&self) -> &Controller {
        &self.ctl
    }

    /// Set the piecewise-constant inputs for the coming advance.
    pub fn set_inputs(&mut self, u: Inputs) -> Result<(), PlantError> {
        if let Some(name) = u.first_non_finite() {
            return Err(PlantError::BadInput(name));
        }
        self.inputs = u;
        Ok(())
    }

    /// Integrate to `t_end` with the current inputs, locating and handling events.
    /// Returns the events in time order. Lands exactly on `t_end`.
    pub fn advance(&mut self, t_end: f64) -> Result<Vec<Event>, PlantError> {
        let mut events = Vec::new();
        self.advance_into(t_end, &mut events)?;
        Ok(events)
    }

    /// [`Plant::advance`] with the events appended to `events` (emptied first), so that a
    /// caller that keeps one buffer allocates nothing while the events fit its capacity.
    /// On an error `events` is left empty.
    pub fn advance_into(&mut self, t_end: f64, events: &mut Vec<Event>) -> Result<(), PlantError> {
        self.advance_into_with(t_end, events, false).map(|_| ())
    }

    /// Like [`advance`](Self::advance), but stop at the first event located inside the
    /// advance (bottom stop, nose at the mouth, exit, broach, tank empty or full), once
    /// it is handled: the plant's time is then that event's time. The release and
    /// leaving the stop, which happen at the start of an advance, do not stop it.
    /// Returns the events and whether it stopped at one (FMI 3.0's early return).
    pub fn advance_to_event(&mut self, t_end: f64) -> Result<(Vec<Event>, bool), PlantError> {
        let mut events = Vec::new();
        let stopped = self.advance_into_with(t_end, &mut events, true)?;
        Ok((events, stopped))
    }

    /// [`advance_into`](Self::advance_into), stopping at the first event inside the
    /// advance with `stop_at_event` ([`advance_to_event`](Self::advance_to_event));
    /// returns whether it stopped at one.
    pub fn advance_into_with(
        &mut self,
        t_end: f64,
        events: &mut Vec<Event>,
        stop_at_event: bool,
    ) -> Result<bool, PlantError> {
        events.clear();
        let r = self.advance_events(t_end, events, stop_at_event);
        if r.is_err() {
            events.clear();
        }
        r
    }

    fn advance_events(
        &mut self,
        t_end: f64,
        events: &mut Vec<Event>,
        stop_at_event: bool,
    ) -> Result<bool, PlantError> {
        if !t_end.is_finite() || t_end < self.h.t {
            return Err(Self::bad_target(self.h.t, t_end));
        }
        if self.h.params.validity_action == ValidityAction::Stop && self.h.validity.ever != 0 {
            let ever = self.h.validity.ever;
            let first = self.h.validity.first[ever.trailing_zeros() as usize];
            return Err(Self::validity_stop(&self.h, ever, first, &self.inputs));
        }
        // Fast path: the look-ahead step covers t_end and nothing has changed since.
        let releasing = self.h.mode.phase == Phase::Stowed && self.inputs.f_sep > 0.0;
        let mut tank_mode = self.h.mode;
        tank_mode.set_tank(&self.h.params, self.h.y[ix::MB]);
        if let Some(la) = &self.lookahead {
            if !releasing
                && tank_mode == self.h.mode
                && t_end < la.t_valid
                && la.inputs == self.inputs
                && la.mode == self.h.mode
            {
                let t0 = self.h.t;
                // only a validity stop fails here: the state to go back to, for it alone
                let saved = if self.h.params.validity_action == ValidityAction::Stop {
                    Some((self.h.y, self.h.metrics))
                } else {
                    None
                };
                if self.h.mode.phase == Phase::Separated {
                    self.h.y = la.dense.eval(t_end);
                } else {
                    // the TMV's body states follow the tube (sync_tmv_body): the others only
                    const _: () = assert!(ix::QT == ix::XT + 5, "the TMV's body states in a row");
                    la.dense
                        .eval_span_into::<0, { ix::XT }>(t_end, &mut self.h.y);
                    la.dense
                        .eval_span_into::<{ ix::QT + 1 }, N_STATE>(t_end, &mut self.h.y);
                }
                self.h.t = t_end;
                self.h.sync_tmv_body();
                let times = Self::stationary(&self.h, &la.ends, t0, t_end);
                Self::track(&mut self.h, times.map(|t| (t, &la.dense)));
                if let Err(e) = self.observe() {
                    if let Some((y0, metrics)) = saved {
                        (self.h.t, self.h.y, self.h.metrics) = (t0, y0, metrics);
                    }
                    return Err(e);
                }
                self.last_inputs = Some(self.inputs);
                self.input_change_streak = 0;
                self.end_derivative = None;
                return Ok(false);
            }
        }
        self.advance_undoable(t_end, releasing, events, stop_at_event)
    }

    /// The error of an advance to `target` from `now` (before it, or not finite).
    #[cold]
    #[inline(never)]
    fn bad_target(now: f64, target: f64) -> PlantError {
        PlantError::BadTarget { now, target }
    }

    /// [`Self::advance_work`] with the plant put back as it was if it fails. Out of line
    /// (`inline(never)`), so that the look-ahead's answer above, the path of most DoSteps,
    /// is a few cache lines of code: with a Python master between the calls, each line
    /// of it comes from L2 at every step.
    #[inline(never)]
    fn advance_undoable(
        &mut self,
        t_end: f64,
        releasing: bool,
        events: &mut Vec<Event>,
        stop_at_event: bool,
    ) -> Result<bool, PlantError> {
        let changed = self.last_inputs.is_some_and(|u| u != self.inputs);
        // Work in place, keeping what the advance may change (not the parameters nor the
        // inputs) so that a failed advance leaves the plant as it was; a look-ahead made
        // with other inputs or in another mode is of no use to the advance, and is only
        // kept to be put back.
        let stale = self
            .lookahead
            .as_ref()
            .is_some_and(|la| la.inputs != self.inputs || la.mode != self.h.mode);
        let undo = Undo {
            t: self.h.t,
            y: self.h.y,
            mode: self.h.mode,
            metrics: self.h.metrics,
            validity: self.h.validity,
            ctl: self.ctl,
            lookahead: if stale {
                self.lookahead.take()
            } else {
                self.lookahead.clone()
            },
            last_inputs: self.last_inputs,
            input_change_streak: self.input_change_streak,
        };
        self.last_inputs = Some(self.inputs);
        self.input_change_streak = if changed {
            self.input_change_streak.saturating_add(1)
        } else {
            0
        };
        let r = self.advance_work(t_end, releasing, events, stop_at_event);
        if r.is_err() {
            undo.restore(self);
        }
        r
    }

    /// The advance proper, on the plant itself ([`Self::advance_undoable`] puts it back
    /// when this fails); whether it stopped at an event inside the advance.
    fn advance_work(
        &mut self,
        t_end: f64,
        releasing: bool,
        events: &mut Vec<Event>,
        stop_at_event: bool,
    ) -> Result<bool, PlantError> {
        if releasing {
            self.h.release();
            events.push(Event {
                kind: EventKind::Release,
                t: self.h.t,
            });
        }
        // The tank flags follow the water at the start of every advance (the flow may have
        // reversed); a change drops the look-ahead below.
        let m_b = self.h.y[ix::MB];
        self.h.mode.set_tank(&self.h.params, m_b);
        if self.h.mode.on_stop
            && self
                .h
                .event_value(EventKind::LeaveStop, &self.inputs, &self.h.y)
                < 0.0
        {
            self.h.mode.on_stop = false;
            events.push(Event {
                kind: EventKind::LeaveStop,
                t: self.h.t,
            });
        }
        let budget = self.ctl.n_rhs + u64::from(self.h.params.max_rhs_per_advance);
        let at_start = events.len();
        self.advance_inner(t_end, budget, events, stop_at_event)?;
        Ok(stop_at_event && events.len() > at_start)
    }

    /// With `stop_at_event`, the loop ends after the first event it handles.
    fn advance_inner(
        &mut self,
        t_end: f64,
        budget: u64,
        events: &mut Vec<Event>,
        stop_at_event: bool,
    ) -> Result<(), PlantError> {
        let at_start = events.len();
        let now = self.h.t;
        if let Some(la) = &self.lookahead {
            if la.inputs != self.inputs || la.mode != self.h.mode {
                self.lookahead = None;
            }
        }
        let mut f0 = [0.0; N_STATE];
        let mut fresh = true;
        // The end derivative this advance leaves (set only by a step that ends it).
        let mut end: Option<State> = None;
        // The step's storage, kept in the plant (a `Step` is about 2 KB).
        let st = &mut self.step_buf.0;
        while self.h.t < t_end && !(stop_at_event && events.len() > at_start) {
            if let Some(la) = self.lookahead.take() {
                let ta = self.h.t;
                if t_end < la.t_valid {
                    // Answer from the step already taken.
                    self.h.t = t_end;
                    self.h.y = la.dense.eval(t_end);
                    let times = Self::stationary(&self.h, &la.ends, ta, t_end);
                    Self::track(&mut self.h, times.map(|t| (t, &la.dense)));
                    self.lookahead = Some(la);
                } else {
                    self.h.t = la.t_valid;
                    self.h.y = la.y_valid;
                    let times = Self::stationary(&self.h, &la.ends, ta, la.t_valid);
                    Self::track(&mut self.h, times.map(|t| (t, &la.dense)));
                    match la.event {
                        Some(kind) => {
                            self.h.handle(kind, &self.inputs);
                            Self::track(&mut self.h, None);
                            events.push(Event {
                                kind,
                                t: la.t_valid,
                            });
                            fresh = true;
                        }
                        None => {
                            f0 = la.f_valid;
                            fresh = false;
                        }
                    }
                }
                self.h.sync_tmv_body();
                Self::observe_in(&mut self.h, &self.inputs)?;
                continue;
            }
            if self.ctl.n_rhs > budget {
                return Err(PlantError::WorkLimit {
                    now,
                    target: t_end,
                    limit: self.h.params.max_rhs_per_advance,
                });
            }
            if fresh {
                // The last advance's end derivative, where it serves (at the advance's
                // start, new elevator moment only); else an evaluation.
                let (p, mode, y, u) = (&self.h.params, &self.h.mode, &self.h.y, &self.inputs);
                let served = self
                    .end_derivative
                    .as_ref()
                    .is_some_and(|d| d.serve(p, self.h.t, mode, y, u, &mut f0));
                if !served {
                    rhs(p, mode, u, y, &mut f0);
                    self.ctl.n_rhs += 1;
                }
                fresh = false;
            }
            // The right-hand side borrows the parameters in place (a fresh closure at each
            // use, so that the plant's other fields stay free).
            let (mode, u) = (self.h.mode, self.inputs);
            macro_rules! f {
                () => {
                    &mut |_t: f64, y: &State, dy: &mut State| {
                        rhs(&self.h.params, &mode, &u, y, dy);
                    }
                };
            }
            // Natural steps, not cut at t_end: a step that runs past it is kept; but in a
            // closed loop (inputs new at every advance) the steps stop at t_end.
            let limit = if self.input_change_streak >= CLOSED_LOOP_STREAK {
                t_end
            } else {
                f64::INFINITY
            };
            let max_rhs = self.h.params.max_rhs_per_advance;
            step_into(
                &mut self.ctl,
                f!(),
                self.h.t,
                &self.h.y,
                &f0,
                limit,
                budget,
                st,
            )
            .map_err(|e| match e {
                IntegrationError::StepSizeUnderflow { .. } => PlantError::StepSizeCollapse {
                    now,
                    target: t_end,
                    source: e,
                },
                IntegrationError::WorkLimit { .. } => PlantError::WorkLimit {
                    now,
                    target: t_end,
                    limit: max_rhs,
                },
                e => PlantError::Integration(e),
            })?;
            let mut dense = None;
            let (t_valid, y_valid, event) =
                match Self::locate_event(&self.h, u, &mut self.ctl, st, &mut dense, f!()) {
                    Some((kind, t_ev, y_ev)) => (t_ev, y_ev, Some(kind)),
                    None => (st.t1(), st.y1, None),
                };
            if t_valid <= t_end {
                // Extrema inside the step need its end derivative and its dense output:
                // evaluate them only then. A step that ends the advance leaves its end
                // derivative f(t1, y1) unevaluated (the next advance starts afresh, with
                // the inputs it brings): whether the step may hold an extremum is first
                // decided on its last stage, which approximates it. A low-order step has
                // f(t1, y1) and its dense output (the interpolant of what it computed)
                // for nothing.
                let ta = self.h.t;
                let released = self.h.metrics.t_release.is_finite();
                let candidate = match st.f1_if_known() {
                    Some(f1) => Some(*f1),
                    None if event.is_none() && t_valid == t_end => None,
                    None => Some(st.f1(&mut self.ctl, f!())),
                };
                // (Extrema are tracked from the release on: before it, no ends are built.)
                let times = match candidate {
                    _ if !released => None,
                    Some(f1) => {
                        let ends = StepEnds::new(st.t0, st.h, &st.y0, &f0, &st.y1, &f1);
                        Self::stationary(&self.h, &ends, ta, t_valid)
                    }
                    None => {
                        let near = StepEnds::new(st.t0, st.h, &st.y0, &f0, &st.y1, st.last_stage());
                        if Self::stationary(&self.h, &near, ta, t_valid).is_some() {
                            let f1 = st.f1(&mut self.ctl, f!());
                            let ends = StepEnds::new(st.t0, st.h, &st.y0, &f0, &st.y1, &f1);
                            Self::stationary(&self.h, &ends, ta, t_valid)
                        } else {
                            None
                        }
                    }
                };
                if let Some(times) = times {
                    let d = match dense.take() {
                        Some(d) => d,
                        None => st.dense(&mut self.ctl, f!()),
                    };
                    self.h.t = t_valid;
                    self.h.y = y_valid;
                    Self::track(&mut self.h, Some((times, &d)));
                } else {
                    self.h.t = t_valid;
                    self.h.y = y_valid;
                    Self::track(&mut self.h, None);
                }
                match event {
                    Some(kind) => {
                        self.h.handle(kind, &self.inputs);
                        Self::track(&mut self.h, None);
                        events.push(Event { kind, t: t_valid });
                        fresh = true;
                    }
                    None if t_valid < t_end => f0 = st.f1(&mut self.ctl, f!()),
                    None => {
                        // The advance ends here: keep the end derivative if the step
                        // has it, for the next advance.
                        end = st.f1_if_known().copied();
                    }
                }
                self.h.sync_tmv_body();
                Self::observe_in(&mut self.h, &self.inputs)?;
            } else {
                let dense = match dense {
                    Some(d) => d,
                    None => st.dense(&mut self.ctl, f!()),
                };
                let f1 = st.f1(&mut self.ctl, f!());
                let ends = StepEnds::new(st.t0, st.h, &st.y0, &f0, &st.y1, &f1);
                self.lookahead = Some(Lookahead {
                    dense,
                    t_valid,
                    y_valid,
                    f_valid: f1,
                    event,
                    inputs: self.inputs,
                    mode: self.h.mode,
                    ends,
                });
            }
        }
        // Only a successful advance gets here: a failed one leaves the kept derivative as
        // it was, valid for the state the plant is put back to.
        self.end_derivative = end.map(|f| EndDerivative {
            t: self.h.t,
            mode: self.h.mode,
            inputs: self.inputs,
            f,
        });
        Ok(())
    }

    /// The earliest event inside the step, located on the dense output.
    fn locate_event<F>(
        h: &Hybrid,
        u: Inputs,
        ctl: &mut Controller,
        st: &mut Step<N_STATE>,
        dense_out: &mut Option<Dense<N_STATE>>,
        f: &mut F,
    ) -> Option<(EventKind, f64, State)>
    where
        F: FnMut(f64, &State, &mut State),
    {
        let (watches, n) = h.watches();
        let mut crossing = [false; MAX_WATCH];
        let mut any = false;
        let mut g0 = [0.0; MAX_WATCH];
        for (i, w) in watches.iter().take(n).enumerate() {
            let a = h.event_value(w.kind, &u, &st.y0);
            let b = h.event_value(w.kind, &u, &st.y1);
            g0[i] = a;
            let rising = a < 0.0 && b >= 0.0;
            let falling = a > 0.0 && b <= 0.0;
            crossing[i] = match w.direction {
                1 => rising,
                -1 => falling,
                _ => rising || falling,
            };
            any |= crossing[i];
        }
        if !any {
            return None;
        }
        let dense = dense_out.insert(st.dense(ctl, f));
        let mut best: Option<(EventKind, f64)> = None;
        for i in 0..n {
            if !crossing[i] {
                continue;
            }
            let kind = watches[i].kind;
            let g = |t: f64| h.event_value(kind, &u, &dense.eval(t));
            let t_root = illinois(g, st.t0, st.t1(), g0[i]);
            if best.is_none_or(|(_, tb)| t_root < tb) {
                best = Some((kind, t_root));
            }
        }
        let (kind, t_root) = best?;
        let mut y = dense.eval(t_root);
        h.project_onto_surface(kind, &mut y);
        Some((kind, t_root, y))
    }

    /// Check a plant that comes from outside (a restored FMU state): valid parameters;
    /// finite time and state bounded by [`PLAUSIBLE`] in magnitude (a bound no physical
    /// position, velocity or impulse of this plant reaches); a mode that agrees with the
    /// metrics; sane solver state; a look-ahead step that covers the present with the
    /// present inputs and mode. The error says what is wrong.
    pub fn check_restored(&self) -> Result<(), String> {
        self.h.params.validate().map_err(|e| e.to_string())?;
        let ok = |v: f64| v.is_finite() && v.abs() <= PLAUSIBLE;
        if !ok(self.h.t) {
            return Err(format!("time {} s is not plausible", self.h.t));
        }
        if let Some(i) = self.h.y.iter().position(|v| !ok(*v)) {
            return Err(format!(
                "state component {i} = {} is not plausible",
                self.h.y[i]
            ));
        }
        Inputs::FIELDS.iter().try_for_each(|f| {
            f.check((f.get)(&self.inputs))
                .map_err(|e| format!("input `{}` {e}", f.name))
        })?;
        let m = &self.h.metrics;
        match self.h.mode.phase {
            Phase::Stowed if m.t_release.is_finite() => {
                return Err("a stowed plant cannot have released".into())
            }
            Phase::InTube | Phase::Separated if !m.t_release.is_finite() => {
                return Err("a released plant has no release time".into())
            }
            Phase::Separated if !m.t_exit.is_finite() => {
                return Err("a separated plant has no exit time".into())
            }
            _ => {}
        }
        if self.h.mode.on_stop && self.h.mode.phase != Phase::InTube {
            return Err("only a TMV in the tube can rest on the bottom stop".into());
        }
        if self.h.mode.tmv_free && self.h.mode.phase != Phase::Separated {
            return Err("only a separated TMV can be free".into());
        }
        if !self.h.validity.is_consistent(self.h.t) {
            return Err("the validity record is not consistent (unknown bits, or times missing or after the present)".into());
        }
        let m_b = self.h.y[ix::MB];
        if !(0.0..=self.h.params.tank_capacity).contains(&m_b) {
            return Err(format!(
                "tank water {m_b} kg is outside 0 ..= tank_capacity"
            ));
        }
        let c = &self.ctl;
        let tolerances = c.rtol > 0.0 && c.rtol < 0.1 && c.atol >= 0.0 && c.atol.is_finite();
        let steps = c.h_next >= 0.0
            && c.h_next <= MAX_STEP
            && c.h_max == MAX_STEP
            && c.backoff_is_plausible();
        if !(tolerances && steps) {
            return Err("the integrator's controller state is not plausible".into());
        }
        if let Some(la) = &self.lookahead {
            let (a, b) = la.dense.interval();
            let fine = la.dense.is_plausible(PLAUSIBLE)
                && a <= self.h.t
                && self.h.t <= la.t_valid
                && la.t_valid <= b + 1e-9 * b.abs().max(1.0)
                && la.y_valid.iter().chain(la.f_valid.iter()).all(|v| ok(*v))
                && la.inputs == self.inputs
                && la.mode == self.h.mode;
            if !fine {
                return Err("the look-ahead step is not consistent with the state".into());
            }
        }
        if let Some(d) = &self.end_derivative {
            let inputs_ok = Inputs::FIELDS
                .iter()
                .all(|f| f.check((f.get)(&d.inputs)).is_ok());
            if !(d.t == self.h.t
                && d.mode == self.h.mode
                && inputs_ok
                && d.f.iter().all(|v| ok(*v)))
            {
                return Err("the kept end derivative is not consistent with the state".into());
            }
        }
        Ok(())
    }

    /// The TMV CoM coordinate along the tube axis and its rate (see
    /// [`Hybrid::slide_coordinate`]).
    pub fn slide_coordinate(&self) -> (f64, f64) {
        self.h.slide_coordinate()
    }

    /// Water in the compensating tank m_b, kg.
    pub fn ballast_mass(&self) -> f64 {
        self.h.y[ix::MB]
    }

    /// The effective tank flow with the present inputs and mode, kg/s (as the next
    /// advance starts it: the tank flags follow the water).
    pub fn ballast_flow(&self) -> f64 {
        let mut mode = self.h.mode;
        mode.set_tank(&self.h.params, self.h.y[ix::MB]);
        mode.ballast_flow(&self.h.params, &self.inputs)
    }

    /// Total linear momentum in A, kg m/s (the tank's water included).
    pub fn linear_momentum(&self) -> [f64; 2] {
        let (p, y) = (&self.h.params, &self.h.y);
        let tank = Tank::new(p, y);
        [
            p.m_u * y[ix::VX] + p.m_t * y[ix::VXT] + tank.m_b * tank.v_b[0],
            p.m_u * y[ix::VY] + p.m_t * y[ix::VYT] + tank.m_b * tank.v_b[1],
        ]
    }

    /// Total angular momentum about the inertial origin, kg m²/s:
    /// H = m_u r_u × ṙ_u + J_u η̇ + m_t r_t × ṙ_t + J_t ω_t + m_b (r_u + r_b) × v_b.
    pub fn angular_momentum(&self) -> f64 {
        let (p, y) = (&self.h.params, &self.h.y);
        let tank = Tank::new(p, y);
        let cr = |a: [f64; 2], b: [f64; 2]| a[0] * b[1] - a[1] * b[0];
        let r_b = [y[ix::X] + tank.r_b[0], y[ix::Y] + tank.r_b[1]];
        p.m_u * cr([y[ix::X], y[ix::Y]], [y[ix::VX], y[ix::VY]])
            + p.J_u * y[ix::ETAD]
            + p.m_t * cr([y[ix::XT], y[ix::YT]], [y[ix::VXT], y[ix::VYT]])
            + p.J_t * y[ix::QT]
            + tank.m_b * cr(r_b, tank.v_b)
    }

    /// The checking quantities P_x, P_y, L_z and E_kin of the bodies, the tank's water and
    /// the fluid's added mass ([`super::equations::Impulse`]), with the current inputs'
    /// water current.
    pub fn impulse(&self) -> super::equations::Impulse {
        let separated = self.h.mode.phase == super::hybrid::Phase::Separated;
        super::equations::Impulse::of(&self.h.params, &self.h.y, separated, self.inputs.current())
    }

    /// Total kinetic energy, J (the tank's water included).
    pub fn kinetic_energy(&self) -> f64 {
        let (p, y) = (&self.h.params, &self.h.y);
        let tank = Tank::new(p, y);
        0.5 * p.m_u * (y[ix::VX].powi(2) + y[ix::VY].powi(2))
            + 0.5 * p.J_u * y[ix::ETAD].powi(2)
            + 0.5 * p.m_t * (y[ix::VXT].powi(2) + y[ix::VYT].powi(2))
            + 0.5 * p.J_t * y[ix::QT].powi(2)
            + 0.5 * tank.m_b * (tank.v_b[0].powi(2) + tank.v_b[1].powi(2))
    }
}

/// Illinois regula falsi for a root of g on [a, b] with g(a) = ga of opposite sign to
/// g(b); returns the end of the last bracket on the far side (t with the new sign).
fn illinois<G: Fn(f64) -> f64>(g: G, mut a: f64, mut b: f64, mut ga: f64) -> f64 {
    let mut gb = g(b);
    let mut side = 0i8;
    for _ in 0..100 {
        if (b - a).abs() <= 4.0 * f64::EPSILON * b.abs().max(1.0) {
            break;
        }
        let mut c = (a * gb - b * ga) / (gb - ga);
        if !(c > a && c < b) {
            c = 0.5 * (a + b);
        }
        let gc = g(c);
        if gc == 0.0 {
            return c;
        }
        if (gc > 0.0) == (gb > 0.0) {
            b = c;
            gb = gc;
            if side == 1 {
                ga *= 0.5;
            }
            side = 1;
        } else {
            a = c;
            ga = gc;
            if side == -1 {
                gb *= 0.5;
            }
            side = -1;
        }
    }
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A restored plant with a validity record that cannot be (an unknown bit, a raised
    /// flag without its time, a time after the present, a time without its flag) is refused.
    #[test]
    fn an_inconsistent_validity_record_is_refused_on_restore() {
        let plant = Plant::new(Params::default()).unwrap();
        plant.check_restored().unwrap();
        let mangle = |f: &dyn Fn(&mut ValidityLog)| {
            let mut p = plant.clone();
            f(&mut p.h.validity);
            p.check_restored().unwrap_err()
        };
        let e = mangle(&|v| v.ever = 16);
        assert!(e.contains("validity record"), "{e}");
        mangle(&|v| v.ever = 1);
        mangle(&|v| {
            v.ever = 1;
            v.first[0] = 1.0;
        });
        mangle(&|v| v.first[2] = 0.0);
        let mut fine = plant.clone();
        fine.h.validity.raise(validity::SURFACE_BREACH, 0.0);
        fine.check_restored().unwrap();
    }

    /// A restored controller whose low-order back-off could not have been reached is
    /// refused; the largest reachable one is accepted.
    #[test]
    fn an_unreachable_low_order_backoff_is_refused_on_restore() {
        use crate::physics::integrator::BS3_MAX_BACKOFF;
        let plant = Plant::new(Params::default()).unwrap();
        let mut p = plant.clone();
        p.ctl.bs3_failures = BS3_MAX_BACKOFF + 1;
        p.ctl.bs3_skip = 1 << BS3_MAX_BACKOFF;
        p.check_restored().unwrap();
        p.ctl.bs3_skip += 1;
        let e = p.check_restored().unwrap_err();
        assert!(e.contains("controller"), "{e}");
        let mut p = plant.clone();
        p.ctl.bs3_failures = BS3_MAX_BACKOFF + 2;
        p.check_restored().unwrap_err();
    }
}
