//! The hybrid model of the separation: discrete modes, their event functions and
//! reset maps, over the continuous equations of motion (`equations`).
//!
//! Phases: 0 stowed (locked 3-DOF, tube closed) → 1 in tube (4-DOF, tube open; the
//! latch releases the first time f_sep > 0 at the start of an advance) → 2 separated
//! (the TMV tail passes the mouth, s = tube_length + tmv_cg; the UUV alone, the TMV a
//! free body until its CoM reaches the free surface). In phase 1 a bottom stop keeps
//! s ≥ tmv_cg: the TMV lands on it with a plastic impact and leaves it when the
//! reaction λ turns negative. In every phase the compensating tank's flow stops at
//! empty (m_b falls to 0) and full (m_b rises to tank_capacity): the mode's tank flags
//! clip the flow, so the right-hand side is smooth between events. The driver that
//! integrates between events and locates them is [`super::plant`].

use crate::physics::math;
use nalgebra::Vector4;
use serde::{Deserialize, Serialize};

use super::equations::{
    coupled_accelerations, coupled_rhs, ix, separated_rhs, uuv_alone_accelerations, Coupled, Slide,
    State, Tank, TubeKinematics, N_STATE,
};
use super::frames::{dot, omega_cross, rotate};
use super::loads::{AddedMass, Inputs};
use super::params::Params;
use super::validity::ValidityLog;

pub use super::metrics::Metrics;

/// The plant's phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    /// The TMV latched in the closed tube.
    Stowed = 0,
    /// The TMV sliding in the open tube.
    InTube = 1,
    /// The TMV has left the tube.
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
    /// The compensating tank ran empty while blowing (m_b = 0).
    TankEmpty,
    /// The compensating tank filled up while flooding (m_b = tank_capacity).
    TankFull,
}

/// An event and its time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// What happened.
    pub kind: EventKind,
    /// When, s.
    pub t: f64,
}

/// Discrete mode of the hybrid system.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Mode {
    /// The phase.
    pub phase: Phase,
    /// Phase 1 only: the TMV tail rests on the tube bottom.
    pub on_stop: bool,
    /// Phase 2 only: the TMV is still below the surface and integrated.
    pub tmv_free: bool,
    /// The compensating tank is empty: a blowing flow (q < 0) is stopped.
    pub tank_empty: bool,
    /// The compensating tank is full: a flooding flow (q > 0) is stopped.
    pub tank_full: bool,
}

impl Mode {
    /// The stowed mode.
    pub const STOWED: Mode = Mode {
        phase: Phase::Stowed,
        on_stop: false,
        tmv_free: false,
        tank_empty: false,
        tank_full: false,
    };

    /// The effective tank flow, kg/s: `u.q_ballast` clipped to ±q_max, and to zero when
    /// blowing an empty or flooding a full tank.
    pub fn ballast_flow(&self, p: &Params, u: &Inputs) -> f64 {
        let q = u.q_ballast.clamp(-p.q_max, p.q_max);
        if (q < 0.0 && self.tank_empty) || (q > 0.0 && self.tank_full) {
            0.0
        } else {
            q
        }
    }

    /// Set the tank flags from the water mass `m_b` (kg): empty at ≤ 0, full at ≥ the
    /// capacity.
    pub fn set_tank(&mut self, p: &Params, m_b: f64) {
        self.tank_empty = m_b <= 0.0;
        self.tank_full = m_b >= p.tank_capacity;
    }

    fn slide(&self) -> Slide {
        match (self.phase, self.on_stop) {
            (Phase::Stowed, _) => Slide::Locked { tube_open: false },
            (_, true) => Slide::Locked { tube_open: true },
            _ => Slide::Free,
        }
    }
}

/// Time derivative of the state in the given mode; returns the locked reaction λ. The
/// equations receive the effective tank flow ([`Mode::ballast_flow`]) as `q_ballast`.
pub fn rhs(p: &Params, mode: &Mode, u: &Inputs, y: &State, dy: &mut State) -> f64 {
    let eff = Inputs {
        q_ballast: mode.ballast_flow(p, u),
        ..*u
    };
    let u = &eff;
    match mode.phase {
        Phase::Separated => {
            separated_rhs(p, y, u, mode.tmv_free, dy);
            0.0
        }
        _ => coupled_rhs(p, y, mode.slide(), u, dy),
    }
}

/// How dy/dt at the state `y` changes when only the elevator moment changes, by `dm`
/// (N m): (Δẍ, Δÿ, Δη̈, Δs̈) in m/s², m/s², rad/s², m/s², the other components unchanged.
/// The moment is a generalised force on η alone and nothing else in the right-hand side
/// depends on it, so Δq̈ = M(q)⁻¹ (0, 0, ΔM, 0) with the mode's mass matrix: the coupled
/// M(q) (locked: rows x, y, η, s̈ = 0; [`coupled_accelerations`]), or the separated UUV's
/// own with its added mass and tank ([`uuv_alone_accelerations`]). So
/// `rhs(u with M_elev + dm) = rhs(u) + this` up to rounding.
pub fn moment_response(p: &Params, mode: &Mode, u: &Inputs, y: &State, dm: f64) -> [f64; 4] {
    match mode.phase {
        Phase::Separated => {
            let eta_sc = math::sin_cos(y[ix::ETA]);
            let tank = Tank::at_pitch(p, y, eta_sc);
            let with = tank.active(mode.ballast_flow(p, u)).then_some(&tank);
            let [a, b, c] =
                uuv_alone_accelerations(p, &AddedMass::of(p), eta_sc, with, [0.0, 0.0, dm]);
            [a, b, c, 0.0]
        }
        _ => {
            let kin = Coupled::new(p, y);
            let dq = Vector4::new(0.0, 0.0, dm, 0.0);
            coupled_accelerations(p, &kin, &dq, mode.slide()).qdd
        }
    }
}

/// An event function active in a mode; a sign change across a step is an event.
#[derive(Debug, Clone, Copy)]
pub struct Watch {
    /// The event it detects.
    pub kind: EventKind,
    /// +1: only rising crossings count, −1 only falling, 0 both.
    pub direction: i8,
}

/// Most event functions active at once.
pub const MAX_WATCH: usize = 6;

/// The hybrid system's state: time, continuous state, mode and latched metrics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Hybrid {
    /// Parameters (validated).
    pub params: Params,
    /// Time, s.
    pub t: f64,
    /// Continuous state.
    pub y: State,
    /// Discrete mode.
    pub mode: Mode,
    /// Metrics latched at the events.
    pub metrics: Metrics,
    /// The validity flags raised so far (sticky), and when.
    pub validity: ValidityLog,
}

impl Hybrid {
    /// The initial condition: stowed, at (x0, −depth0), velocity (vx0, vy0), pitch
    /// eta0, rate etad0, TMV at s0. `params` must be valid.
    pub fn initial(params: Params) -> Self {
        let mut y = [0.0; N_STATE];
        y[ix::X] = params.x0;
        y[ix::Y] = -params.depth0;
        y[ix::ETA] = params.eta0;
        y[ix::S] = params.s0;
        y[ix::VX] = params.vx0;
        y[ix::VY] = params.vy0;
        y[ix::ETAD] = params.etad0;
        y[ix::MB] = params.tank_m0;
        let mut mode = Mode::STOWED;
        mode.set_tank(&params, params.tank_m0);
        let mut h = Self {
            params,
            t: 0.0,
            y,
            mode,
            metrics: Metrics::default(),
            validity: ValidityLog::default(),
        };
        h.sync_tmv_body();
        h
    }

    /// Keep the TMV body states equal to the coupled kinematics while it rides the tube.
    #[inline]
    pub fn sync_tmv_body(&mut self) {
        if self.mode.phase == Phase::Separated {
            return;
        }
        let kin = TubeKinematics::new(&self.params, &self.y);
        self.y[ix::XT] = self.y[ix::X] + kin.rho[0];
        self.y[ix::YT] = self.y[ix::Y] + kin.rho[1];
        self.y[ix::PITCH_T] = self.y[ix::ETA] + self.params.sigma;
        self.y[ix::VXT] = kin.v_t[0];
        self.y[ix::VYT] = kin.v_t[1];
        self.y[ix::QT] = self.y[ix::ETAD];
    }

    /// The event functions of the current mode.
    pub fn watches(&self) -> ([Watch; MAX_WATCH], usize) {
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
        if !self.mode.tank_empty {
            push(EventKind::TankEmpty, -1);
        }
        if !self.mode.tank_full {
            push(EventKind::TankFull, 1);
        }
        (w, n)
    }

    /// Value of an event function at state `y` in the current mode with inputs `u`.
    pub fn event_value(&self, kind: EventKind, u: &Inputs, y: &State) -> f64 {
        let p = &self.params;
        match kind {
            EventKind::Exit => y[ix::S] - p.s_exit(),
            EventKind::BottomStop => y[ix::S] - p.s_stop(),
            EventKind::NoseAtMouth => y[ix::S] + p.tmv_nose() - p.tube_length,
            EventKind::LeaveStop => {
                let mut dy = [0.0; N_STATE];
                rhs(p, &self.mode, u, y, &mut dy)
            }
            EventKind::Broach => y[ix::YT],
            EventKind::TankEmpty => y[ix::MB],
            EventKind::TankFull => y[ix::MB] - p.tank_capacity,
            EventKind::Release => 0.0,
        }
    }

    /// Put a located state exactly on the event's switching surface.
    pub fn project_onto_surface(&self, kind: EventKind, y: &mut State) {
        let p = &self.params;
        match kind {
            EventKind::Exit => y[ix::S] = p.s_exit(),
            EventKind::BottomStop => y[ix::S] = p.s_stop(),
            EventKind::NoseAtMouth => y[ix::S] = p.tube_length - p.tmv_nose(),
            EventKind::Broach => y[ix::YT] = 0.0,
            EventKind::TankEmpty => y[ix::MB] = 0.0,
            EventKind::TankFull => y[ix::MB] = p.tank_capacity,
            _ => {}
        }
    }

    /// Reset map of the release: the latch opens, the impulse integral restarts.
    pub fn release(&mut self) {
        self.mode.phase = Phase::InTube;
        self.metrics.t_release = self.t;
        self.metrics.eta_release = self.y[ix::ETA];
        self.metrics.y_release = self.y[ix::Y];
        self.metrics.etad_min = self.y[ix::ETAD];
        self.metrics.sink_max = 0.0;
        self.y[ix::IMPULSE] = 0.0;
        // The TMV may be stowed with its tail on the bottom.
        if self.y[ix::S] <= self.params.s_stop() {
            self.mode.on_stop = true;
        }
    }

    /// Reset map of an event located at the current time and state, `u` the inputs in
    /// effect (the exit's reset needs the current).
    ///
    /// Exit: the TMV's body state is taken from the coupled kinematics; with the TMV's
    /// added mass, the axial added mass a11 = k₁ ρ ∇_t (carried by no term while it was in
    /// the tube) appears, and the total impulse along the TMV's axis is kept:
    /// m_t u_a = (m_t + a11) u_a′ + a11·0 with u_a the water-relative axial velocity, i.e.
    /// v_t′ = v_t − a11 u_a /(m_t + a11) e. The cross-flow strip's impulse is continuous
    /// (the exited part's strip theory at ℓ = L_t is the free TMV's), so the generalised
    /// momenta — linear and angular, bodies plus fluid — are continuous; the kinetic
    /// energy drops (without a current) by ½ m_t a11/(m_t + a11) u_a², the water set in
    /// axial motion.
    pub fn handle(&mut self, kind: EventKind, u: &Inputs) {
        match kind {
            EventKind::Exit => {
                self.sync_tmv_body();
                let a11 = AddedMass::tmv(&self.params).a11;
                if a11 != 0.0 {
                    let (sp, cp) = math::sin_cos(self.y[ix::PITCH_T]);
                    let cur = u.current();
                    let u_a = (self.y[ix::VXT] - cur[0]) * cp + (self.y[ix::VYT] - cur[1]) * sp;
                    let dv = -a11 * u_a / (self.params.m_t + a11);
                    self.y[ix::VXT] += dv * cp;
                    self.y[ix::VYT] += dv * sp;
                }
                let y = &self.y;
                let m = &mut self.metrics;
                m.t_exit = self.t;
                m.t_L = self.t - m.t_release;
                m.d_eta = y[ix::ETA] - m.eta_release;
                m.v_s = y[ix::SD];
                m.tmv_speed_exit = math::hypot(y[ix::VXT], y[ix::VYT]);
                m.impulse = y[ix::IMPULSE];
                self.mode = Mode {
                    phase: Phase::Separated,
                    on_stop: false,
                    tmv_free: self.y[ix::YT] < 0.0,
                    ..self.mode
                };
                if !self.mode.tmv_free {
                    self.latch_broach();
                }
            }
            EventKind::BottomStop => {
                // Plastic impact: the stop's impulse Λ acts along δs only, M Δq̇ = e4 Λ,
                // with Δṡ = −ṡ. Total momentum and angular momentum are conserved.
                let kin = Coupled::new(&self.params, &self.y);
                let mm = kin.mass_matrix(&self.params);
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
            EventKind::TankEmpty => self.mode.tank_empty = true,
            EventKind::TankFull => self.mode.tank_full = true,
            EventKind::NoseAtMouth | EventKind::Release => {}
        }
    }

    fn latch_broach(&mut self) {
        self.mode.tmv_free = false;
        self.metrics.t_broach = self.t;
        self.metrics.tmv_velocity_broach = [self.y[ix::VXT], self.y[ix::VYT]];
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
}
