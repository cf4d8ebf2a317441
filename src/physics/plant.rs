//! The plant: phases, events and separation metrics over the equations of motion
//! (design.md §4).
//!
//! Phases: 0 stowed (locked 3-DOF, tube closed) → 1 in tube (4-DOF, tube open; latch
//! released the first time f_sep > 0 at the start of an advance) → 2 separated (the TMV
//! tail passes the mouth, s = tube_length + tmv_cg; UUV alone, TMV a free body until
//! its CoM reaches the free surface). In phase 1 a bottom stop keeps s ≥ tmv_cg: the
//! TMV lands on it with a plastic impact and leaves it when the reaction λ turns
//! negative. Every event is located inside the integrator's step on the dense output
//! (Illinois regula falsi), the equations switch there, and integration restarts, so
//! results do not depend on how a caller chops time.

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::equations::{coupled_rhs, ix, separated_rhs, Coupled, Slide, State, N_STATE};
use super::frames::{dot, omega_cross, rotate};
use super::integrator::{step, Controller, Dense, IntegrationError, Step};
use super::loads::Inputs;
use super::params::{ParamError, Params};

/// The plant's phase; the integer is the FMU's `phase` output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    Stowed = 0,
    InTube = 1,
    Separated = 2,
}

/// What happened inside an advance, in time order.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum EventKind {
    /// The latch released (f_sep > 0 for the first time).
    Release,
    /// The TMV tail landed on the tube bottom (plastic impact).
    BottomStop,
    /// The TMV left the bottom stop.
    LeaveStop,
    /// The TMV nose crossed the tube mouth (the exited length changes law).
    NoseAtMouth,
    /// The TMV tail passed the mouth: separation.
    Exit,
    /// The free TMV's CoM reached the free surface.
    Broach,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Event {
    pub kind: EventKind,
    pub t: f64,
}

/// Separation metrics, NaN until latched (the paper's Table 5 quantities).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// Release time, s.
    pub t_release: f64,
    /// Exit time, s.
    pub t_exit: f64,
    /// Separation duration t_exit − t_release, s.
    pub t_L: f64,
    /// Pitch change η_exit − η_release, rad.
    pub d_eta: f64,
    /// ṡ at exit (the paper's v_s), m/s.
    pub v_s: f64,
    /// |v_t| of the TMV CoM at exit, m/s.
    pub v_s_abs: f64,
    /// ∫ f dt while the TMV was in the tube, N s.
    pub J_h: f64,
    /// Time the free TMV's CoM reached the surface, s.
    pub t_broach: f64,
    /// TMV CoM velocity in A at broach, m/s.
    pub vx_t_broach: f64,
    pub vy_t_broach: f64,
    /// Pitch angle of the UUV at release, rad (for d_eta).
    pub eta_release: f64,
}

impl Default for Metrics {
    fn default() -> Self {
        Self {
            t_release: f64::NAN,
            t_exit: f64::NAN,
            t_L: f64::NAN,
            d_eta: f64::NAN,
            v_s: f64::NAN,
            v_s_abs: f64::NAN,
            J_h: f64::NAN,
            t_broach: f64::NAN,
            vx_t_broach: f64::NAN,
            vy_t_broach: f64::NAN,
            eta_release: f64::NAN,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlantError {
    #[error(transparent)]
    Params(#[from] ParamError),
    #[error(transparent)]
    Integration(#[from] IntegrationError),
    #[error("input `{0}` is not a finite number")]
    BadInput(&'static str),
    #[error("cannot advance to t = {target} s from t = {now} s")]
    BadTarget { now: f64, target: f64 },
}

/// Discrete mode of the hybrid system.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Mode {
    pub phase: Phase,
    /// Phase 1 only: the TMV tail rests on the tube bottom.
    pub on_stop: bool,
    /// Phase 2 only: the TMV is still below the surface and integrated.
    pub tmv_free: bool,
}

impl Mode {
    fn slide(&self) -> Slide {
        match (self.phase, self.on_stop) {
            (Phase::Stowed, _) => Slide::Locked { tube_open: false },
            (_, true) => Slide::Locked { tube_open: true },
            _ => Slide::Free,
        }
    }
}

/// Time derivative of the state in the given mode; returns the locked reaction λ.
pub fn rhs(p: &Params, mode: &Mode, u: &Inputs, y: &State, dy: &mut State) -> f64 {
    match mode.phase {
        Phase::Separated => {
            separated_rhs(p, y, u, mode.tmv_free, dy);
            0.0
        }
        _ => coupled_rhs(p, y, mode.slide(), u, dy),
    }
}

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
}

/// The coupled plant: parameters, hybrid state, inputs, metrics and solver state.
/// `Clone` is the FMU state; serde gives its serialized form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plant {
    params: Params,
    t: f64,
    y: State,
    mode: Mode,
    inputs: Inputs,
    metrics: Metrics,
    ctl: Controller,
    lookahead: Option<Lookahead>,
}

/// Event functions active in a mode; a sign change across a step is an event.
#[derive(Debug, Clone, Copy)]
struct Watch {
    kind: EventKind,
    /// +1: only rising crossings count, −1 only falling, 0 both.
    direction: i8,
}

const MAX_WATCH: usize = 4;

impl Plant {
    /// A plant at rest in its initial condition: stowed, at (x0, −depth0), velocity
    /// (vx0, vy0), pitch eta0, rate etad0, TMV at s0.
    pub fn new(params: Params) -> Result<Self, PlantError> {
        params.validate()?;
        let mut y = [0.0; N_STATE];
        y[ix::X] = params.x0;
        y[ix::Y] = -params.depth0;
        y[ix::ETA] = params.eta0;
        y[ix::S] = params.s0;
        y[ix::VX] = params.vx0;
        y[ix::VY] = params.vy0;
        y[ix::ETAD] = params.etad0;
        let mut ctl = Controller::new(params.rtol, params.atol);
        ctl.h_max = MAX_STEP;
        let mut plant = Self {
            params,
            t: 0.0,
            y,
            mode: Mode {
                phase: Phase::Stowed,
                on_stop: false,
                tmv_free: false,
            },
            inputs: Inputs::default(),
            metrics: Metrics::default(),
            ctl,
            lookahead: None,
        };
        plant.sync_tmv_body();
        Ok(plant)
    }

    /// Start the plant at time `t0` (the FMU's startTime) instead of 0.
    pub fn set_time(&mut self, t0: f64) {
        self.t = t0;
    }

    pub fn params(&self) -> &Params {
        &self.params
    }
    pub fn time(&self) -> f64 {
        self.t
    }
    pub fn state(&self) -> &State {
        &self.y
    }
    pub fn mode(&self) -> Mode {
        self.mode
    }
    pub fn phase(&self) -> Phase {
        self.mode.phase
    }
    pub fn inputs(&self) -> &Inputs {
        &self.inputs
    }
    pub fn metrics(&self) -> &Metrics {
        &self.metrics
    }
    pub fn controller(&self) -> &Controller {
        &self.ctl
    }

    /// Set the piecewise-constant inputs for the coming advance.
    pub fn set_inputs(&mut self, u: Inputs) -> Result<(), PlantError> {
        for (name, v) in [
            ("f_sep", u.f_sep),
            ("M_elev", u.M_elev),
            ("T_thrust", u.T_thrust),
            ("current_x", u.current_x),
            ("current_y", u.current_y),
        ] {
            if !v.is_finite() {
                return Err(PlantError::BadInput(name));
            }
        }
        self.inputs = u;
        Ok(())
    }

    /// Keep the TMV body states equal to the coupled kinematics while it rides the tube.
    fn sync_tmv_body(&mut self) {
        if self.mode.phase == Phase::Separated {
            return;
        }
        let p = &self.params;
        let kin = Coupled::new(p, &self.y);
        let r_t = kin.r_t(&self.y);
        self.y[ix::XT] = r_t[0];
        self.y[ix::YT] = r_t[1];
        self.y[ix::PITCH_T] = kin.phi;
        self.y[ix::VXT] = kin.v_t[0];
        self.y[ix::VYT] = kin.v_t[1];
        self.y[ix::QT] = self.y[ix::ETAD];
    }

    fn watches(&self) -> ([Watch; MAX_WATCH], usize) {
        let mut w = [Watch {
            kind: EventKind::Exit,
            direction: 0,
        }; MAX_WATCH];
        let mut n = 0;
        let mut push = |kind, direction| {
            w[n] = Watch { kind, direction };
            n += 1;
        };
        match self.mode.phase {
            Phase::Stowed => {}
            Phase::InTube if self.mode.on_stop => push(EventKind::LeaveStop, -1),
            Phase::InTube => {
                push(EventKind::Exit, 1);
                push(EventKind::BottomStop, -1);
                push(EventKind::NoseAtMouth, 0);
            }
            Phase::Separated if self.mode.tmv_free => push(EventKind::Broach, 1),
            Phase::Separated => {}
        }
        (w, n)
    }

    /// Value of an event function at (t, y) in the current mode.
    fn event_value(&self, kind: EventKind, y: &State) -> f64 {
        let p = &self.params;
        match kind {
            EventKind::Exit => y[ix::S] - p.s_exit(),
            EventKind::BottomStop => y[ix::S] - p.s_stop(),
            EventKind::NoseAtMouth => y[ix::S] + p.tmv_nose() - p.tube_length,
            EventKind::LeaveStop => {
                let mut dy = [0.0; N_STATE];
                rhs(p, &self.mode, &self.inputs, y, &mut dy)
            }
            EventKind::Broach => y[ix::YT],
            EventKind::Release => 0.0,
        }
    }

    /// Integrate to `t_end` with the current inputs, locating and handling events.
    /// Returns the events in time order. Lands exactly on `t_end`.
    pub fn advance(&mut self, t_end: f64) -> Result<Vec<Event>, PlantError> {
        if !t_end.is_finite() || t_end < self.t {
            return Err(PlantError::BadTarget {
                now: self.t,
                target: t_end,
            });
        }
        // Fast path: the look-ahead step covers t_end and nothing has changed since.
        let releasing = self.mode.phase == Phase::Stowed && self.inputs.f_sep > 0.0;
        if let Some(la) = &self.lookahead {
            if !releasing && t_end < la.t_valid && la.inputs == self.inputs && la.mode == self.mode
            {
                self.y = la.dense.eval(t_end);
                self.t = t_end;
                self.sync_tmv_body();
                return Ok(Vec::new());
            }
        }
        // Work on a copy so that a failed advance leaves the plant as it was.
        let mut work = self.clone();
        let mut events = Vec::new();
        if work.mode.phase == Phase::Stowed && work.inputs.f_sep > 0.0 {
            work.release();
            events.push(Event {
                kind: EventKind::Release,
                t: work.t,
            });
        }
        if work.mode.on_stop && work.event_value(EventKind::LeaveStop, &work.y) < 0.0 {
            work.mode.on_stop = false;
            events.push(Event {
                kind: EventKind::LeaveStop,
                t: work.t,
            });
        }
        work.advance_inner(t_end, &mut events)?;
        *self = work;
        Ok(events)
    }

    fn advance_inner(&mut self, t_end: f64, events: &mut Vec<Event>) -> Result<(), PlantError> {
        if let Some(la) = &self.lookahead {
            if la.inputs != self.inputs || la.mode != self.mode {
                self.lookahead = None;
            }
        }
        let mut f0 = [0.0; N_STATE];
        let mut fresh = true;
        while self.t < t_end {
            if let Some(la) = self.lookahead.take() {
                if t_end < la.t_valid {
                    // Answer from the step already taken.
                    self.t = t_end;
                    self.y = la.dense.eval(t_end);
                    self.lookahead = Some(la);
                } else {
                    self.t = la.t_valid;
                    self.y = la.y_valid;
                    match la.event {
                        Some(kind) => {
                            self.handle(kind);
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
                self.sync_tmv_body();
                continue;
            }
            if fresh {
                rhs(&self.params, &self.mode, &self.inputs, &self.y, &mut f0);
                self.ctl.n_rhs += 1;
                fresh = false;
            }
            let (p, mode, u) = (self.params.clone(), self.mode, self.inputs);
            let mut f = |_t: f64, y: &State, dy: &mut State| {
                rhs(&p, &mode, &u, y, dy);
            };
            // Natural steps, not cut at t_end: a step that runs past it is kept.
            let st = step(&mut self.ctl, &mut f, self.t, &self.y, &f0, f64::INFINITY)?;
            let mut dense = None;
            let (t_valid, y_valid, event) = match self.locate_event(&st, &mut dense, &mut f) {
                Some((kind, t_ev, y_ev)) => (t_ev, y_ev, Some(kind)),
                None => (st.t1(), st.y1, None),
            };
            if t_valid <= t_end {
                self.t = t_valid;
                self.y = y_valid;
                match event {
                    Some(kind) => {
                        self.handle(kind);
                        events.push(Event { kind, t: t_valid });
                        fresh = true;
                    }
                    None => f0 = st.f1,
                }
                self.sync_tmv_body();
            } else {
                let dense = match dense {
                    Some(d) => d,
                    None => st.dense(&mut self.ctl, &mut f),
                };
                self.lookahead = Some(Lookahead {
                    dense,
                    t_valid,
                    y_valid,
                    f_valid: st.f1,
                    event,
                    inputs: self.inputs,
                    mode: self.mode,
                });
            }
        }
        Ok(())
    }

    /// The earliest event inside the step, located on the dense output.
    fn locate_event<F>(
        &mut self,
        st: &Step<N_STATE>,
        dense_out: &mut Option<Dense<N_STATE>>,
        f: &mut F,
    ) -> Option<(EventKind, f64, State)>
    where
        F: FnMut(f64, &State, &mut State),
    {
        let (watches, n) = self.watches();
        let mut crossing = [false; MAX_WATCH];
        let mut any = false;
        let mut g0 = [0.0; MAX_WATCH];
        for (i, w) in watches.iter().take(n).enumerate() {
            let a = self.event_value(w.kind, &st.y0);
            let b = self.event_value(w.kind, &st.y1);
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
        let dense = dense_out.insert(st.dense(&mut self.ctl, f));
        let mut best: Option<(EventKind, f64)> = None;
        for i in 0..n {
            if !crossing[i] {
                continue;
            }
            let kind = watches[i].kind;
            let g = |t: f64| self.event_value(kind, &dense.eval(t));
            let t_root = illinois(g, st.t0, st.t1(), g0[i]);
            if best.is_none_or(|(_, tb)| t_root < tb) {
                best = Some((kind, t_root));
            }
        }
        let (kind, t_root) = best?;
        let mut y = dense.eval(t_root);
        // Put the state exactly on the switching surface.
        let p = &self.params;
        match kind {
            EventKind::Exit => y[ix::S] = p.s_exit(),
            EventKind::BottomStop => y[ix::S] = p.s_stop(),
            EventKind::NoseAtMouth => y[ix::S] = p.tube_length - p.tmv_nose(),
            EventKind::Broach => y[ix::YT] = 0.0,
            _ => {}
        }
        Some((kind, t_root, y))
    }

    fn release(&mut self) {
        self.mode.phase = Phase::InTube;
        self.metrics.t_release = self.t;
        self.metrics.eta_release = self.y[ix::ETA];
        self.y[ix::JH] = 0.0;
        // The TMV may be stowed with its tail on the bottom.
        if self.y[ix::S] <= self.params.s_stop() {
            self.mode.on_stop = true;
        }
    }

    fn handle(&mut self, kind: EventKind) {
        let p = self.params.clone();
        match kind {
            EventKind::Exit => {
                self.sync_tmv_body();
                let m = &mut self.metrics;
                m.t_exit = self.t;
                m.t_L = self.t - m.t_release;
                m.d_eta = self.y[ix::ETA] - m.eta_release;
                m.v_s = self.y[ix::SD];
                m.v_s_abs = self.y[ix::VXT].hypot(self.y[ix::VYT]);
                m.J_h = self.y[ix::JH];
                self.mode = Mode {
                    phase: Phase::Separated,
                    on_stop: false,
                    tmv_free: self.y[ix::YT] < 0.0,
                };
                if !self.mode.tmv_free {
                    self.latch_broach();
                }
            }
            EventKind::BottomStop => {
                // Plastic impact: the stop's impulse Λ acts along δs only, M Δq̇ = e4 Λ,
                // with Δṡ = −ṡ. Total momentum and angular momentum are conserved.
                let kin = Coupled::new(&p, &self.y);
                let mm = kin.mass_matrix(&p);
                let e4 = nalgebra::Vector4::new(0.0, 0.0, 0.0, 1.0);
                if let Some(z) = mm.lu().solve(&e4) {
                    let scale = -self.y[ix::SD] / z[3];
                    self.y[ix::VX] += scale * z[0];
                    self.y[ix::VY] += scale * z[1];
                    self.y[ix::ETAD] += scale * z[2];
                }
                self.y[ix::SD] = 0.0;
                self.mode.on_stop = true;
            }
            EventKind::LeaveStop => self.mode.on_stop = false,
            EventKind::Broach => self.latch_broach(),
            EventKind::NoseAtMouth | EventKind::Release => {}
        }
    }

    fn latch_broach(&mut self) {
        self.mode.tmv_free = false;
        self.metrics.t_broach = self.t;
        self.metrics.vx_t_broach = self.y[ix::VXT];
        self.metrics.vy_t_broach = self.y[ix::VYT];
    }

    /// The TMV CoM coordinate along the tube axis from o_C, and its rate, in any phase
    /// (after separation: the projection of the TMV CoM on the moving tube axis).
    pub fn slide_coordinate(&self) -> (f64, f64) {
        if self.mode.phase != Phase::Separated {
            return (self.y[ix::S], self.y[ix::SD]);
        }
        let p = &self.params;
        let y = &self.y;
        let eta = y[ix::ETA];
        let w = y[ix::ETAD];
        let o_c = rotate(eta, [p.x_sp, p.y_sp]);
        let e = rotate(eta + p.sigma, [1.0, 0.0]);
        let d = [y[ix::XT] - y[ix::X] - o_c[0], y[ix::YT] - y[ix::Y] - o_c[1]];
        let o_c_dot = omega_cross(w, o_c);
        let d_dot = [
            y[ix::VXT] - y[ix::VX] - o_c_dot[0],
            y[ix::VYT] - y[ix::VY] - o_c_dot[1],
        ];
        let e_dot = omega_cross(w, e);
        (dot(d, e), dot(d_dot, e) + dot(d, e_dot))
    }

    /// Total linear momentum in A, kg m/s.
    pub fn linear_momentum(&self) -> [f64; 2] {
        let (p, y) = (&self.params, &self.y);
        [
            p.m_u * y[ix::VX] + p.m_t * y[ix::VXT],
            p.m_u * y[ix::VY] + p.m_t * y[ix::VYT],
        ]
    }

    /// Total angular momentum about the inertial origin, kg m²/s:
    /// H = m_u r_u × ṙ_u + J_u η̇ + m_t r_t × ṙ_t + J_t ω_t.
    pub fn angular_momentum(&self) -> f64 {
        let (p, y) = (&self.params, &self.y);
        let cr = |a: [f64; 2], b: [f64; 2]| a[0] * b[1] - a[1] * b[0];
        p.m_u * cr([y[ix::X], y[ix::Y]], [y[ix::VX], y[ix::VY]])
            + p.J_u * y[ix::ETAD]
            + p.m_t * cr([y[ix::XT], y[ix::YT]], [y[ix::VXT], y[ix::VYT]])
            + p.J_t * y[ix::QT]
    }

    /// Total kinetic energy, J.
    pub fn kinetic_energy(&self) -> f64 {
        let (p, y) = (&self.params, &self.y);
        0.5 * p.m_u * (y[ix::VX].powi(2) + y[ix::VY].powi(2))
            + 0.5 * p.J_u * y[ix::ETAD].powi(2)
            + 0.5 * p.m_t * (y[ix::VXT].powi(2) + y[ix::VYT].powi(2))
            + 0.5 * p.J_t * y[ix::QT].powi(2)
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
