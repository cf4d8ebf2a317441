//! Equations of motion (the paper's Eqs. 54–57 with their lost signs restored,
//! re-derived by Lagrange).
//!
//! Generalised coordinates q = (x, y, η, s). With ρ = R(η)(x_sp + s cos σ, y_sp + s sin σ)
//! the TMV CoM relative to the UUV CoM (A components), e = (cos(η+σ), sin(η+σ)) the tube
//! axis, k = x_sp sin σ − y_sp cos σ, c = s + x_sp cos σ + y_sp sin σ, m = m_u + m_t:
//!
//! ```text
//! [ m        0        −m_t ρ_y               m_t e_x ] [ẍ]   [F_x + m_t η̇² ρ_x + 2 m_t η̇ ṡ e_y    ]
//! [ 0        m         m_t ρ_x               m_t e_y ] [ÿ] = [F_y + m_t η̇² ρ_y − 2 m_t η̇ ṡ e_x    ]
//! [−m_t ρ_y  m_t ρ_x   J_u+J_t+m_t|ρ|²       m_t k   ] [η̈]   [ρ×F_t + M_u + M_t − 2 m_t η̇ ṡ c     ]
//! [ m_t e_x  m_t e_y   m_t k                 m_t     ] [s̈]   [F_t·e + m_t η̇² c + f                ]
//! ```
//!
//! The separation force f is an internal pair: it does virtual work through δs only.
//! Locked (stowed, or tail on the bottom stop): s̈ = 0 and row 4 gives the reaction λ
//! that the latch or stop exerts on the TMV along +e.
//!
//! Compensating tank: water of mass m_b (a state, ṁ_b = q) carried rigidly at
//! r_b = R(η)(x_b, y_b) from the UUV CoM, velocity v_b = ṙ_u + η̇ b3 × r_b. Its kinetic
//! energy T_b = ½ m_b |ṙ_u + η̇ b3 × r_b|² adds to the (x, y, η) block
//!
//! ```text
//! [ m_b         0          −m_b r_b,y ]
//! [ 0           m_b         m_b r_b,x ]
//! [−m_b r_b,y   m_b r_b,x   m_b |r_b|² ]
//! ```
//!
//! and its velocity terms m_b η̇² r_b to rows x, y (|r_b| is constant: none in row η).
//! Water enters (or leaves) at the ambient water's velocity v_c (the current), so the
//! water's momentum balance d/dt(m_b v_b) = F_b + q v_c gives m_b v̇_b = F_b + q (v_c − v_b):
//! besides its weight (0, −m_b g) the tank carries the reaction q (v_c − v_b) at r_b.
//! Hence d/dt(total momentum) = F_ext + q v_c. The same block and loads join the UUV's
//! 3-DOF equations after separation.

use crate::physics::math;
use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};

use super::frames::{cross, dot, omega_cross, Vec2};
use super::loads::{
    free_tmv_water_load, tmv_in_tube_water_load, uuv_hydrodynamics, uuv_load, AddedMass,
    ExitedPart, Inputs, StripAddedMass, UuvHydro, Wrench,
};
use super::params::Params;

/// Length of the state vector shared by all phases.
pub const N_STATE: usize = 16;

/// Indices into the state vector. Coupled phases integrate 0..8 and 14; the separated
/// phase integrates 0..3, 4..7 (UUV) and 8..14 (free TMV); s and ṡ then hold their exit
/// values in the state (the outputs report the TMV's coordinate along the tube axis).
pub mod ix {
    /// UUV CoM position x in A, m.
    pub const X: usize = 0;
    /// UUV CoM position y in A (up; −depth), m.
    pub const Y: usize = 1;
    /// UUV pitch angle η, x_B against x_A (nose up positive), rad.
    pub const ETA: usize = 2;
    /// Slide coordinate s, the TMV CoM distance from the tube bottom o_C along the tube
    /// axis e, m.
    pub const S: usize = 3;
    /// UUV CoM velocity ẋ in A, m/s.
    pub const VX: usize = 4;
    /// UUV CoM velocity ẏ in A, m/s.
    pub const VY: usize = 5;
    /// UUV pitch rate η̇, rad/s.
    pub const ETAD: usize = 6;
    /// Slide rate ṡ, the TMV velocity relative to the tube along e, m/s.
    pub const SD: usize = 7;
    /// Free TMV CoM position x in A (separated phase), m.
    pub const XT: usize = 8;
    /// Free TMV CoM position y in A (separated phase), m.
    pub const YT: usize = 9;
    /// Free TMV pitch angle φ_t, its axis against x_A (φ = η + σ at the exit), rad.
    pub const PITCH_T: usize = 10;
    /// Free TMV CoM velocity ẋ_t in A, m/s.
    pub const VXT: usize = 11;
    /// Free TMV CoM velocity ẏ_t in A, m/s.
    pub const VYT: usize = 12;
    /// Free TMV pitch rate φ̇_t, rad/s.
    pub const QT: usize = 13;
    /// ∫ f dt while the TMV is in the tube (the separation impulse), N s.
    pub const IMPULSE: usize = 14;
    /// Water in the compensating tank m_b, kg (all phases).
    pub const MB: usize = 15;
}

/// The state vector y of the hybrid plant, indexed by [`ix`]: UUV (x, y, η, s, ẋ, ẏ, η̇, ṡ),
/// free TMV (x_t, y_t, φ_t, ẋ_t, ẏ_t, φ̇_t), the separation impulse and the tank's
/// water m_b; SI units,
/// positions and velocities in A.
pub type State = [f64; N_STATE];

/// How the slide degree of freedom is constrained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slide {
    /// Held by the latch (stowed, tube closed) or by the bottom stop: s̈ = 0.
    Locked {
        /// The tube is open, so the exited part of the TMV carries water loads (false
        /// only when stowed).
        tube_open: bool,
    },
    /// Free to slide (tube open).
    Free,
}

/// The compensating tank's water at the state `y`: its mass m_b, its position
/// r_b = R(η)(x_b, y_b) from the UUV CoM (A components) and its velocity
/// v_b = ṙ_u + η̇ b3 × r_b in A.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tank {
    /// Water mass m_b, kg.
    pub m_b: f64,
    /// Water CoM from the UUV CoM, A components, m.
    pub r_b: Vec2,
    /// Water CoM velocity in A, m/s.
    pub v_b: Vec2,
}

impl Tank {
    /// The tank at the state `y`.
    pub fn new(p: &Params, y: &State) -> Self {
        Self::at_pitch(p, y, math::sin_cos(y[ix::ETA]))
    }

    /// The tank at the state `y` whose pitch's (sin η, cos η) is `eta_sc`.
    pub fn at_pitch(p: &Params, y: &State, eta_sc: (f64, f64)) -> Self {
        let (se, ce) = eta_sc;
        let r_b = [ce * p.tank_x - se * p.tank_y, se * p.tank_x + ce * p.tank_y];
        let w = omega_cross(y[ix::ETAD], r_b);
        Self {
            m_b: y[ix::MB],
            r_b,
            v_b: [y[ix::VX] + w[0], y[ix::VY] + w[1]],
        }
    }

    /// Whether the tank takes part: water in it or a flow `q` (kg/s). With neither, the
    /// equations are evaluated exactly as without a tank.
    pub fn active(&self, q: f64) -> bool {
        self.m_b != 0.0 || q != 0.0
    }

    /// Add the water's block to the (x, y, η) rows and columns of a mass matrix.
    pub fn add_mass<const N: usize>(&self, mm: &mut nalgebra::SMatrix<f64, N, N>) {
        let (mb, r) = (self.m_b, self.r_b);
        mm[(0, 0)] += mb;
        mm[(1, 1)] += mb;
        mm[(0, 2)] -= mb * r[1];
        mm[(2, 0)] -= mb * r[1];
        mm[(1, 2)] += mb * r[0];
        mm[(2, 1)] += mb * r[0];
        mm[(2, 2)] += mb * dot(r, r);
    }

    /// The water's load, A, about the UUV CoM: weight (0, −m_b g) (with the hydrostatics)
    /// and the intake reaction q (v_c − v_b), both at r_b; `q` the effective flow, kg/s.
    pub fn load(&self, p: &Params, q: f64, current: Vec2) -> Wrench {
        let weight = if p.hydrostatics_enabled {
            -self.m_b * p.g
        } else {
            0.0
        };
        let f = [
            q * (current[0] - self.v_b[0]),
            weight + q * (current[1] - self.v_b[1]),
        ];
        Wrench::at(self.r_b, f)
    }

    /// The water's velocity terms m_b η̇² r_b of rows x and y.
    pub fn velocity_terms(&self, etad: f64) -> Vec2 {
        let k = self.m_b * etad * etad;
        [k * self.r_b[0], k * self.r_b[1]]
    }
}

/// The tube's kinematics at (q, q̇): what the TMV's body states follow while it rides
/// the tube ([`super::hybrid::Hybrid::sync_tmv_body`]) and [`Coupled`] starts from.
#[derive(Debug, Clone, Copy)]
pub struct TubeKinematics {
    /// (sin η, cos η).
    pub eta_sc: (f64, f64),
    /// ρ, TMV CoM relative to UUV CoM, A components, m.
    pub rho: Vec2,
    /// Tube axis e = (cos(η+σ), sin(η+σ)) in A.
    pub e: Vec2,
    /// TMV CoM velocity in A, m/s.
    pub v_t: Vec2,
}

impl TubeKinematics {
    /// ρ = R(η)(x_sp + s cos σ, y_sp + s sin σ), e = R(η)(cos σ, sin σ) and
    /// v_t = ṙ_u + η̇ b3 × ρ + ṡ e at the state `y`.
    pub fn new(p: &Params, y: &State) -> Self {
        Self::with_sigma(p, y, p.sigma_sin_cos())
    }

    /// [`Self::new`] with (sin σ, cos σ) = `sigma_sc` given.
    fn with_sigma(p: &Params, y: &State, (ss, cs): (f64, f64)) -> Self {
        let (eta, s) = (y[ix::ETA], y[ix::S]);
        let (se, ce) = math::sin_cos(eta);
        let rot = |v: Vec2| [ce * v[0] - se * v[1], se * v[0] + ce * v[1]];
        let rho = rot([p.x_sp + s * cs, p.y_sp + s * ss]);
        let e = rot([cs, ss]);
        let w = omega_cross(y[ix::ETAD], rho);
        let sd = y[ix::SD];
        Self {
            eta_sc: (se, ce),
            rho,
            e,
            v_t: [y[ix::VX] + w[0] + sd * e[0], y[ix::VY] + w[1] + sd * e[1]],
        }
    }
}

/// Kinematic quantities of the coupled configuration at (q, q̇).
#[derive(Debug, Clone, Copy)]
pub struct Coupled {
    /// (sin η, cos η).
    pub eta_sc: (f64, f64),
    /// ρ, TMV CoM relative to UUV CoM, A components, m.
    pub rho: Vec2,
    /// Tube axis e = (cos(η+σ), sin(η+σ)) in A.
    pub e: Vec2,
    /// Tube angle η + σ, rad.
    pub phi: f64,
    /// k = x_sp sin σ − y_sp cos σ, m (= ρ × e).
    pub k: f64,
    /// c = s + x_sp cos σ + y_sp sin σ, m (= ρ · e).
    pub c: f64,
    /// TMV CoM velocity in A, m/s.
    pub v_t: Vec2,
    /// The compensating tank's water.
    pub tank: Tank,
    /// Exited length ℓ of the TMV ([`ExitedPart`]), m, and ℓ′ = dℓ/ds (0 or 1).
    pub exited: (f64, f64),
}

impl Coupled {
    /// Evaluate the kinematics at the state `y`: ρ = R(η)(x_sp + s cos σ, y_sp + s sin σ),
    /// e = R(η)(cos σ, sin σ), and the TMV CoM velocity v_t = ṙ_u + η̇ b3 × ρ + ṡ e.
    pub fn new(p: &Params, y: &State) -> Self {
        let s = y[ix::S];
        let (ss, cs) = p.sigma_sin_cos();
        let TubeKinematics {
            eta_sc,
            rho,
            e,
            v_t,
        } = TubeKinematics::with_sigma(p, y, (ss, cs));
        Self {
            eta_sc,
            rho,
            e,
            phi: y[ix::ETA] + p.sigma,
            k: p.x_sp * ss - p.y_sp * cs,
            c: s + p.x_sp * cs + p.y_sp * ss,
            v_t,
            tank: Tank::at_pitch(p, y, eta_sc),
            exited: {
                let ell = ExitedPart::new(p, s).length;
                let out = s + p.tmv_nose() - p.tube_length > 0.0;
                (ell, if out { 1.0 } else { 0.0 })
            },
        }
    }

    /// The exited part's strip added mass ([`StripAddedMass`]) at the water-relative
    /// generalised velocity `qd`; `None` without TMV added mass or exited length.
    pub fn strip(&self, p: &Params, qd: [f64; 4]) -> Option<StripAddedMass> {
        StripAddedMass::new(p, self.e, self.exited.0, self.exited.1, qd)
    }

    /// TMV CoM position in A, m.
    pub fn r_t(&self, y: &State) -> Vec2 {
        [y[ix::X] + self.rho[0], y[ix::Y] + self.rho[1]]
    }

    /// Depth of the tube-mouth centre o_C + tube_length·e, m.
    pub fn mouth_depth(&self, p: &Params, y: &State) -> f64 {
        let (se, ce) = self.eta_sc;
        let o_c_y = se * p.x_sp + ce * p.y_sp;
        -(y[ix::Y] + o_c_y + p.tube_length * self.e[1])
    }

    /// The generalised mass matrix M(q), with the tank's water (m_b ≠ 0).
    pub fn mass_matrix(&self, p: &Params) -> Matrix4<f64> {
        let m = p.m_u + p.m_t;
        let mt = p.m_t;
        let (r, e) = (self.rho, self.e);
        let j = p.J_u + p.J_t + mt * dot(r, r);
        let mut mm = Matrix4::new(
            m,
            0.0,
            -mt * r[1],
            mt * e[0],
            0.0,
            m,
            mt * r[0],
            mt * e[1],
            -mt * r[1],
            mt * r[0],
            j,
            mt * self.k,
            mt * e[0],
            mt * e[1],
            mt * self.k,
            mt,
        );
        let added = AddedMass::of(p);
        if !added.is_zero() {
            let a = added.matrix_a(self.eta_sc);
            for (i, row) in a.iter().enumerate() {
                for (j, v) in row.iter().enumerate() {
                    mm[(i, j)] += v;
                }
            }
        }
        if let Some(strip) = self.strip(p, [0.0; 4]) {
            for (i, row) in strip.b.iter().enumerate() {
                for (j, v) in row.iter().enumerate() {
                    mm[(i, j)] += v;
                }
            }
        }
        if self.tank.m_b != 0.0 {
            self.tank.add_mass(&mut mm);
        }
        mm
    }
}

/// All loads of the coupled phases, kept for the outputs.
#[derive(Debug, Clone, Copy)]
pub struct CoupledLoads {
    /// UUV hydrodynamic state and load (θ, α, drag, lift, moment).
    pub hydro: UuvHydro,
    /// UUV external load (hydro, buoyancy, weight, thrust, elevator, added-mass velocity
    /// wrench), A, about the UUV CoM.
    pub uuv: Wrench,
    /// TMV water load (pressure + exited-part hydrodynamics), A, about the TMV CoM.
    pub tmv_water: Wrench,
    /// Tank water load (weight and intake reaction), A, about the UUV CoM.
    pub tank: Wrench,
    /// Effective tank flow q the loads were evaluated with, kg/s.
    pub q: f64,
    /// Velocity terms of the exited TMV part's strip added mass, rows (x, y, η, s)
    /// ([`StripAddedMass`]; zero without it).
    pub strip: [f64; 4],
}

/// The external loads of a coupled phase at the state `y`: the UUV's hydrodynamics
/// (velocity relative to the current), hydrostatics, thrust and elevator, plus the
/// added-mass velocity wrench, and, once the tube is open, the water load on the TMV's
/// exited part ([`tmv_in_tube_water_load`]); zero TMV water load while stowed. The tank's
/// load ([`Tank::load`]) uses `u.q_ballast` as the effective (already clipped) flow.
pub fn coupled_loads(
    p: &Params,
    y: &State,
    kin: &Coupled,
    slide: Slide,
    u: &Inputs,
) -> CoupledLoads {
    let cur = u.current();
    let hydro = uuv_hydrodynamics(
        p,
        y[ix::ETA],
        y[ix::ETAD],
        [y[ix::VX] - cur[0], y[ix::VY] - cur[1]],
    );
    let v_rel = [y[ix::VX] - cur[0], y[ix::VY] - cur[1]];
    let uuv = uuv_load(p, kin.eta_sc, &hydro, u)
        + AddedMass::of(p).velocity_wrench(kin.eta_sc, v_rel, y[ix::ETAD]);
    let open = !matches!(slide, Slide::Locked { tube_open: false });
    let tmv_water = if open {
        let part = ExitedPart::new(p, y[ix::S]);
        tmv_in_tube_water_load(
            p,
            &part,
            kin.e,
            y[ix::ETAD],
            kin.v_t,
            kin.mouth_depth(p, y),
            cur,
        )
    } else {
        Wrench::default()
    };
    let strip = kin
        .strip(p, [v_rel[0], v_rel[1], y[ix::ETAD], y[ix::SD]])
        .map_or([0.0; 4], |s| s.q);
    let q = u.q_ballast;
    let tank = if kin.tank.active(q) {
        kin.tank.load(p, q, cur)
    } else {
        Wrench::default()
    };
    CoupledLoads {
        hydro,
        uuv,
        tmv_water,
        tank,
        q,
        strip,
    }
}

/// Right-hand side vector of the coupled equations (see the module docs).
pub fn coupled_generalised_forces(
    p: &Params,
    y: &State,
    kin: &Coupled,
    loads: &CoupledLoads,
    f_sep: f64,
) -> Vector4<f64> {
    let mt = p.m_t;
    let weight_t = if p.hydrostatics_enabled {
        -mt * p.g
    } else {
        0.0
    };
    let f_t = [
        loads.tmv_water.force[0],
        loads.tmv_water.force[1] + weight_t,
    ];
    let f = [loads.uuv.force[0] + f_t[0], loads.uuv.force[1] + f_t[1]];
    let (w, sd) = (y[ix::ETAD], y[ix::SD]);
    let (r, e) = (kin.rho, kin.e);
    let mut qf = Vector4::new(
        f[0] + mt * w * w * r[0] + 2.0 * mt * w * sd * e[1],
        f[1] + mt * w * w * r[1] - 2.0 * mt * w * sd * e[0],
        cross(r, f_t) + loads.uuv.moment + loads.tmv_water.moment - 2.0 * mt * w * sd * kin.c,
        dot(f_t, e) + mt * w * w * kin.c + f_sep,
    );
    if kin.tank.active(loads.q) {
        let vt = kin.tank.velocity_terms(w);
        qf[0] += loads.tank.force[0] + vt[0];
        qf[1] += loads.tank.force[1] + vt[1];
        qf[2] += loads.tank.moment;
    }
    if loads.strip != [0.0; 4] {
        qf += Vector4::from(loads.strip);
    }
    qf
}

/// Generalised accelerations of the coupled plant and, when locked, the reaction λ
/// (N, on the TMV along +e).
#[derive(Debug, Clone, Copy)]
pub struct CoupledAccel {
    /// q̈ = (ẍ, ÿ, η̈, s̈): m/s², m/s², rad/s², m/s² (s̈ = 0 when locked).
    pub qdd: [f64; 4],
    /// Reaction λ of the latch or bottom stop on the TMV along +e, N (0 when sliding).
    pub reaction: f64,
}

/// Solve M(q) q̈ = Q for the generalised accelerations. Free slide: the full 4×4
/// system. Locked: s̈ = 0, the (x, y, η) rows M₃ q̈₃ = Q₃ are solved and row 4 gives
/// the reaction λ = Σ_j M_4j q̈_j − Q_4. A singular M yields NaN.
pub fn coupled_accelerations(
    p: &Params,
    kin: &Coupled,
    q_force: &Vector4<f64>,
    slide: Slide,
) -> CoupledAccel {
    let mm = kin.mass_matrix(p);
    match slide {
        Slide::Free => {
            // nalgebra inverts 4×4 and 3×3 matrices by closed-form cofactors: cheaper here
            // than a factorisation, and M is symmetric positive definite and well scaled.
            let sol = mm
                .try_inverse()
                .map(|inv| inv * q_force)
                .unwrap_or_else(|| Vector4::repeat(f64::NAN));
            CoupledAccel {
                qdd: [sol[0], sol[1], sol[2], sol[3]],
                reaction: 0.0,
            }
        }
        Slide::Locked { .. } => {
            let m3: Matrix3<f64> = mm.fixed_view::<3, 3>(0, 0).into_owned();
            let rhs = Vector3::new(q_force[0], q_force[1], q_force[2]);
            let sol = m3
                .try_inverse()
                .map(|inv| inv * rhs)
                .unwrap_or_else(|| Vector3::repeat(f64::NAN));
            let lhs4 = mm[(3, 0)] * sol[0] + mm[(3, 1)] * sol[1] + mm[(3, 2)] * sol[2];
            CoupledAccel {
                qdd: [sol[0], sol[1], sol[2], 0.0],
                reaction: lhs4 - q_force[3],
            }
        }
    }
}

/// dy/dt in a coupled phase; returns the reaction λ (0 when sliding).
pub fn coupled_rhs(p: &Params, y: &State, slide: Slide, u: &Inputs, dy: &mut State) -> f64 {
    let kin = Coupled::new(p, y);
    let loads = coupled_loads(p, y, &kin, slide, u);
    let qf = coupled_generalised_forces(p, y, &kin, &loads, u.f_sep);
    let acc = coupled_accelerations(p, &kin, &qf, slide);
    *dy = [0.0; N_STATE];
    dy[ix::X] = y[ix::VX];
    dy[ix::Y] = y[ix::VY];
    dy[ix::ETA] = y[ix::ETAD];
    dy[ix::S] = y[ix::SD];
    dy[ix::VX] = acc.qdd[0];
    dy[ix::VY] = acc.qdd[1];
    dy[ix::ETAD] = acc.qdd[2];
    dy[ix::SD] = acc.qdd[3];
    if !matches!(slide, Slide::Locked { tube_open: false }) {
        dy[ix::IMPULSE] = u.f_sep;
    }
    dy[ix::MB] = u.q_ballast;
    acc.reaction
}

/// Loads of the separated phase: the UUV alone and the free TMV.
#[derive(Debug, Clone, Copy)]
pub struct SeparatedLoads {
    /// UUV hydrodynamic state and load (θ, α, drag, lift, moment).
    pub hydro: UuvHydro,
    /// UUV external load (hydro, buoyancy, weight, thrust, elevator, added-mass velocity
    /// wrench), A, about the UUV CoM.
    pub uuv: Wrench,
    /// Free-TMV water load (buoyancy and drag; weight excluded), A, about the TMV CoM.
    pub tmv_water: Wrench,
    /// (sin η, cos η) of the UUV's pitch and (sin φ, cos φ) of the TMV's, as evaluated.
    pub pitch_sc: [(f64, f64); 2],
}

/// The loads of the separated phase at the state `y`: the UUV's as in the coupled
/// phases (without the tube), and the free TMV's water load ([`free_tmv_water_load`])
/// from its pitch, pitch rate and CoM velocity.
pub fn separated_loads(p: &Params, y: &State, u: &Inputs) -> SeparatedLoads {
    let cur = u.current();
    let hydro = uuv_hydrodynamics(
        p,
        y[ix::ETA],
        y[ix::ETAD],
        [y[ix::VX] - cur[0], y[ix::VY] - cur[1]],
    );
    let eta_sc = math::sin_cos(y[ix::ETA]);
    let v_rel = [y[ix::VX] - cur[0], y[ix::VY] - cur[1]];
    let uuv = uuv_load(p, eta_sc, &hydro, u)
        + AddedMass::of(p).velocity_wrench(eta_sc, v_rel, y[ix::ETAD]);
    let tmv_sc = math::sin_cos(y[ix::PITCH_T]);
    let tmv_water = free_tmv_water_load(p, tmv_sc, y[ix::QT], [y[ix::VXT], y[ix::VYT]], cur);
    SeparatedLoads {
        hydro,
        uuv,
        tmv_water,
        pitch_sc: [eta_sc, tmv_sc],
    }
}

/// dy/dt after separation: (diag(m_u, m_u, J_u) + added mass + tank block) q̈_u =
/// (F_u + F_b + m_b η̇² r_b, M_u + r_b × F_b); the free TMV (diag(m_t, m_t, J_t) + A_t) q̈_t
/// = (F_t + m_t g, M_t) + its added mass's velocity wrench ([`AddedMass::tmv`]; without
/// it m_t r̈_t = F_t + m_t g, J_t θ̈_t = M_t), integrated while `tmv_free`. `u.q_ballast` is the effective flow.
pub fn separated_rhs(p: &Params, y: &State, u: &Inputs, tmv_free: bool, dy: &mut State) {
    let mut l = separated_loads(p, y, u);
    *dy = [0.0; N_STATE];
    dy[ix::X] = y[ix::VX];
    dy[ix::Y] = y[ix::VY];
    dy[ix::ETA] = y[ix::ETAD];
    dy[ix::MB] = u.q_ballast;
    let added = AddedMass::of(p);
    let tank = Tank::at_pitch(p, y, l.pitch_sc[0]);
    let with_tank = tank.active(u.q_ballast);
    if with_tank {
        let vt = tank.velocity_terms(y[ix::ETAD]);
        l.uuv = l.uuv + tank.load(p, u.q_ballast, u.current());
        l.uuv.force[0] += vt[0];
        l.uuv.force[1] += vt[1];
    }
    let with = with_tank.then_some(&tank);
    let load = [l.uuv.force[0], l.uuv.force[1], l.uuv.moment];
    let qdd = uuv_alone_accelerations(p, &added, l.pitch_sc[0], with, load);
    dy[ix::VX] = qdd[0];
    dy[ix::VY] = qdd[1];
    dy[ix::ETAD] = qdd[2];
    if tmv_free {
        let g = if p.hydrostatics_enabled { p.g } else { 0.0 };
        dy[ix::XT] = y[ix::VXT];
        dy[ix::YT] = y[ix::VYT];
        dy[ix::PITCH_T] = y[ix::QT];
        let added_t = AddedMass::tmv(p);
        if added_t.is_zero() {
            dy[ix::VXT] = l.tmv_water.force[0] / p.m_t;
            dy[ix::VYT] = l.tmv_water.force[1] / p.m_t - g;
            dy[ix::QT] = l.tmv_water.moment / p.J_t;
        } else {
            // (diag(m_t, m_t, J_t) + A_t(φ)) q̈_t = F_water + m_t g + Kirchhoff's velocity
            // wrench of the TMV's added mass.
            let sc = l.pitch_sc[1];
            let cur = u.current();
            let v_rel = [y[ix::VXT] - cur[0], y[ix::VYT] - cur[1]];
            let a = added_t.matrix_a(sc);
            let w = added_t.velocity_wrench(sc, v_rel, y[ix::QT]);
            let mm = Matrix3::from_fn(|i, j| {
                a[i][j]
                    + if i == j {
                        [p.m_t, p.m_t, p.J_t][i]
                    } else {
                        0.0
                    }
            });
            let f = Vector3::new(
                l.tmv_water.force[0] + w.force[0],
                l.tmv_water.force[1] - p.m_t * g + w.force[1],
                l.tmv_water.moment + w.moment,
            );
            let qdd = mm
                .try_inverse()
                .map(|inv| inv * f)
                .unwrap_or_else(|| Vector3::repeat(f64::NAN));
            dy[ix::VXT] = qdd[0];
            dy[ix::VYT] = qdd[1];
            dy[ix::QT] = qdd[2];
        }
    }
}

/// The separated UUV's accelerations (ẍ, ÿ, η̈) under the load (F_x, F_y, M) (N, N, N m;
/// A, about its CoM, velocity terms included): (diag(m_u, m_u, J_u) + A(η) + the tank's
/// block) q̈_u = load, with (sin η, cos η) = `eta_sc` and the tank when it takes part
/// (`tank`); without added mass or tank, the diagonal divides. A singular matrix yields NaN.
pub fn uuv_alone_accelerations(
    p: &Params,
    added: &AddedMass,
    eta_sc: (f64, f64),
    tank: Option<&Tank>,
    load: [f64; 3],
) -> [f64; 3] {
    if added.is_zero() && tank.is_none() {
        return [load[0] / p.m_u, load[1] / p.m_u, load[2] / p.J_u];
    }
    let a = added.matrix_a(eta_sc);
    let mut mm = Matrix3::from_fn(|i, j| {
        a[i][j]
            + if i == j {
                [p.m_u, p.m_u, p.J_u][i]
            } else {
                0.0
            }
    });
    if let Some(tank) = tank {
        tank.add_mass(&mut mm);
    }
    let qdd = mm
        .try_inverse()
        .map(|inv| inv * Vector3::from(load))
        .unwrap_or_else(|| Vector3::repeat(f64::NAN));
    [qdd[0], qdd[1], qdd[2]]
}

/// Total kinetic energy of the two bodies and the tank's water in the coupled
/// configuration, J: T = ½ m_u |ṙ_u|² + ½ m_t |ṙ_t|² + ½ (J_u + J_t) η̇² + ½ m_b |v_b|².
pub fn coupled_kinetic_energy(p: &Params, y: &State) -> f64 {
    let kin = Coupled::new(p, y);
    let vu = [y[ix::VX], y[ix::VY]];
    0.5 * p.m_u * dot(vu, vu)
        + 0.5 * p.m_t * dot(kin.v_t, kin.v_t)
        + 0.5 * (p.J_u + p.J_t) * y[ix::ETAD].powi(2)
        + 0.5 * kin.tank.m_b * dot(kin.tank.v_b, kin.tank.v_b)
}

/// The checking quantities of the plant: the total linear impulse, the angular impulse
/// about the inertial origin and the kinetic energy, each of the bodies, the tank's water
/// and the fluid's added mass (potential-flow impulse, velocities relative to the water).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Impulse {
    /// Linear impulse P = Σ m v + Σ P_fluid in A, N s.
    pub linear: Vec2,
    /// Angular impulse about the inertial origin L_z = Σ (r × m v + J ω) + Σ (r × P_fluid
    /// + h_fluid), N m s (positive about b3).
    pub angular: f64,
    /// Kinetic energy of the bodies, the tank's water and the added mass, J.
    pub energy: f64,
}

impl Impulse {
    /// A rigid body of mass `m`, inertia `j` at `r` with velocity `v`, rate `w`.
    fn add_body(&mut self, m: f64, j: f64, r: Vec2, v: Vec2, w: f64) {
        self.linear[0] += m * v[0];
        self.linear[1] += m * v[1];
        self.angular += m * cross(r, v) + j * w;
        self.energy += 0.5 * (m * dot(v, v) + j * w * w);
    }

    /// A fluid impulse (`lin`, A; `ang` about the body point `r`) with energy `e`.
    fn add_fluid(&mut self, r: Vec2, lin: Vec2, ang: f64, e: f64) {
        self.linear[0] += lin[0];
        self.linear[1] += lin[1];
        self.angular += cross(r, lin) + ang;
        self.energy += e;
    }

    /// A body's added mass `am` at `r`, pitch sin/cos `sc`, water-relative velocity
    /// `v_rel` and rate `w` ([`AddedMass::impulse`]).
    fn add_added_mass(&mut self, am: &AddedMass, sc: (f64, f64), r: Vec2, v_rel: Vec2, w: f64) {
        if am.is_zero() {
            return;
        }
        let (lin, ang) = am.impulse(sc, v_rel, w);
        self.add_fluid(r, lin, ang, am.kinetic_energy(sc, v_rel, w));
    }

    /// The quantities at the state `y`, coupled (`separated` false: the TMV rides the
    /// tube, its velocity from the kinematics, the exited part's strip added mass
    /// included) or separated (both bodies free, the free TMV's added mass), with the
    /// water current `current` (m/s, A).
    pub fn of(p: &Params, y: &State, separated: bool, current: Vec2) -> Self {
        let mut out = Self::default();
        let r_u = [y[ix::X], y[ix::Y]];
        let v_u = [y[ix::VX], y[ix::VY]];
        let v_rel = [v_u[0] - current[0], v_u[1] - current[1]];
        let sc = math::sin_cos(y[ix::ETA]);
        let tank = Tank::new(p, y);
        out.add_body(p.m_u, p.J_u, r_u, v_u, y[ix::ETAD]);
        out.add_body(
            tank.m_b,
            0.0,
            [r_u[0] + tank.r_b[0], r_u[1] + tank.r_b[1]],
            tank.v_b,
            0.0,
        );
        out.add_added_mass(&AddedMass::of(p), sc, r_u, v_rel, y[ix::ETAD]);
        if separated {
            let r_t = [y[ix::XT], y[ix::YT]];
            let v_t = [y[ix::VXT], y[ix::VYT]];
            out.add_body(p.m_t, p.J_t, r_t, v_t, y[ix::QT]);
            let v_rel_t = [v_t[0] - current[0], v_t[1] - current[1]];
            let sc_t = math::sin_cos(y[ix::PITCH_T]);
            out.add_added_mass(&AddedMass::tmv(p), sc_t, r_t, v_rel_t, y[ix::QT]);
        } else {
            let kin = Coupled::new(p, y);
            out.add_body(p.m_t, p.J_t, kin.r_t(y), kin.v_t, y[ix::ETAD]);
            let qd = [v_rel[0], v_rel[1], y[ix::ETAD], y[ix::SD]];
            if let Some(strip) = kin.strip(p, qd) {
                let (e, bq) = strip.energy_and_impulse(qd);
                out.add_fluid(r_u, [bq[0], bq[1]], bq[2], e);
            }
        }
        out
    }
}
