//! What the plant reports at an instant, in the paper's frames: both bodies' states,
//! the UUV's flow angles, the slide coordinate, the hydraulic loads (B UUV body, C
//! tube), the phase, the separation metrics and the validity flags.

use serde::Serialize;

use super::equations::{coupled_loads, ix, separated_loads, Coupled, Slide};
use super::frames::{unrotate, Vec2};
use super::hybrid::{Metrics, Phase};
use super::loads::{uuv_hydraulic_b, Inputs};
use super::plant::Plant;
use super::validity::ValidityLog;

/// Planar rigid-body state in A.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BodyState {
    /// CoM position, m (y up: depth = −y).
    pub position: Vec2,
    /// Pitch angle, rad.
    pub pitch: f64,
    /// CoM velocity, m/s.
    pub velocity: Vec2,
    /// Pitch rate, rad/s.
    pub pitch_rate: f64,
}

/// The plant at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Report {
    /// Time, s.
    pub time: f64,
    /// Phase.
    pub phase: Phase,
    /// The UUV.
    pub uuv: BodyState,
    /// The TMV (riding the tube before separation).
    pub tmv: BodyState,
    /// UUV angle of attack α (frame D against B), rad.
    pub alpha: f64,
    /// UUV trajectory angle θ (frame D against A), rad.
    pub theta: f64,
    /// TMV CoM distance from the tube bottom along the tube axis, m, and its rate, m/s.
    pub slide: (f64, f64),
    /// UUV hydraulic force (hydrodynamics + buoyancy) in B, N (paper Eq. 72).
    pub uuv_force_b: Vec2,
    /// UUV hydrodynamic moment about its CoM, N m (paper Eq. 73).
    pub uuv_moment: f64,
    /// TMV hydraulic force (water pressure + hydrodynamics) in B, N.
    pub tmv_force_b: Vec2,
    /// The same force in C (x_C along the tube axis), N.
    pub tmv_force_c: Vec2,
    /// TMV hydraulic moment about its CoM, N m.
    pub tmv_moment: f64,
    /// ∫ f dt since release while the TMV is in the tube, N s.
    pub impulse: f64,
    /// Water in the compensating tank, kg.
    pub ballast_mass: f64,
    /// Effective compensating-tank flow (clipped), kg/s.
    pub ballast_flow: f64,
    /// Total linear impulse (P_x, P_y) of the bodies, the tank's water and the fluid's
    /// added mass, A, N s ([`super::equations::Impulse`]).
    pub linear_impulse: Vec2,
    /// Total angular impulse L_z about the inertial origin (bodies, water, added mass),
    /// N m s.
    pub angular_impulse: f64,
    /// Total kinetic energy E_kin (bodies, water, added mass), J.
    pub kinetic_energy: f64,
    /// The inputs in effect.
    pub inputs: Inputs,
    /// Metrics latched so far.
    pub metrics: Metrics,
    /// Validity flags of this state, bits of [`super::validity`] (1 surface_proximity,
    /// 2 surface_breach, 4 alpha_out_of_range, 8 tmv_broached).
    pub validity: u32,
    /// The flags raised at any sampled state so far (sticky OR), and when first.
    pub validity_log: ValidityLog,
}

impl Plant {
    /// Evaluate the report at the current instant.
    pub fn report(&self) -> Report {
        let p = self.params();
        let y = self.state();
        let u = self.inputs();
        let mode = self.mode();
        let (hydro, tmv_water, c_angle) = match mode.phase {
            Phase::Separated => {
                let l = separated_loads(p, y, u);
                let w = if mode.tmv_free {
                    l.tmv_water
                } else {
                    Default::default()
                };
                (l.hydro, w, y[ix::PITCH_T])
            }
            phase => {
                let kin = Coupled::new(p, y);
                let slide = match (phase, mode.on_stop) {
                    (Phase::Stowed, _) => Slide::Locked { tube_open: false },
                    (_, true) => Slide::Locked { tube_open: true },
                    _ => Slide::Free,
                };
                let l = coupled_loads(p, y, &kin, slide, u);
                (l.hydro, l.tmv_water, kin.phi)
            }
        };
        let totals = self.impulse();
        Report {
            time: self.time(),
            phase: mode.phase,
            uuv: BodyState {
                position: [y[ix::X], y[ix::Y]],
                pitch: y[ix::ETA],
                velocity: [y[ix::VX], y[ix::VY]],
                pitch_rate: y[ix::ETAD],
            },
            tmv: BodyState {
                position: [y[ix::XT], y[ix::YT]],
                pitch: y[ix::PITCH_T],
                velocity: [y[ix::VXT], y[ix::VYT]],
                pitch_rate: y[ix::QT],
            },
            alpha: hydro.alpha,
            theta: hydro.theta,
            slide: self.slide_coordinate(),
            uuv_force_b: uuv_hydraulic_b(p, y[ix::ETA], &hydro),
            uuv_moment: hydro.moment,
            tmv_force_b: unrotate(y[ix::ETA], tmv_water.force),
            tmv_force_c: unrotate(c_angle, tmv_water.force),
            tmv_moment: tmv_water.moment,
            impulse: y[ix::IMPULSE],
            ballast_mass: y[ix::MB],
            ballast_flow: self.ballast_flow(),
            linear_impulse: totals.linear,
            angular_impulse: totals.angular,
            kinetic_energy: totals.energy,
            inputs: *u,
            metrics: *self.metrics(),
            validity: self.validity_now(),
            validity_log: *self.validity_log(),
        }
    }
}
