//! Trim of the stowed plant in steady straight flight: the paper's "constant-velocity
//! navigation stage" (its Table 3: T0, M_δe0, η0).
//!
//! With q̈ = 0, η̇ = 0, s = s0 and the velocity (vx0, vy0), the locked equations (paper
//! Eq. 57) reduce to the static balance of the whole system:
//!
//! ```text
//! F_x(T) = F_hx + T cos η                               = 0   → T
//! F_y(T) = F_hy + T sin η + ρ g V_u − (m_u + m_t) g      = r   (the vertical residual)
//! M      = M_h + ρ × (0, −m_t g) + M_δe                  = 0   → M_δe
//! ```
//!
//! Two unknowns cannot satisfy three equations at a given η: the residual r is reported,
//! not hidden. [`full_trim`] also solves for η so that r = 0.

use super::equations::{coupled_rhs, ix, Slide, State, N_STATE};
use super::loads::Inputs;
use super::params::Params;
use crate::physics::math;
use thiserror::Error;

/// A cruise trim of the stowed plant at pitch η: the thrust T and elevator moment M_δe
/// that balance the horizontal force and the pitch moment at the velocity (vx0, vy0), and
/// the vertical force left over.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trim {
    /// Pitch angle of the trim, rad.
    pub eta: f64,
    /// Thrust T, N.
    pub thrust: f64,
    /// Elevator moment M_δe, N m.
    pub elevator_moment: f64,
    /// Vertical force left over, N (0 for a full trim).
    pub vertical_residual: f64,
}

impl Trim {
    /// The inputs that hold the trim: T_thrust = T, M_elev = M_δe, nothing else.
    pub fn inputs(&self) -> Inputs {
        Inputs {
            T_thrust: self.thrust,
            M_elev: self.elevator_moment,
            ..Inputs::default()
        }
    }
}

/// Why no trim was found.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum TrimError {
    /// |cos η| < 10⁻⁹: thrust along x_B has no horizontal component to balance F_hx.
    #[error("no trim: cos η = 0, thrust along x_B cannot balance the horizontal force")]
    VerticalBody,
    /// The full trim's secant iteration on η ended with a vertical residual |r| (N, the
    /// payload) above rounding.
    #[error("the full trim did not converge (last |residual| = {0} N)")]
    NoConvergence(f64),
}

/// Net force and moment on the stowed system with zero thrust and elevator, at pitch η.
fn stowed_balance(p: &Params, eta: f64) -> ([f64; 2], f64) {
    let mut y: State = [0.0; N_STATE];
    y[ix::Y] = -p.depth0;
    y[ix::ETA] = eta;
    y[ix::S] = p.s0;
    y[ix::VX] = p.vx0;
    y[ix::VY] = p.vy0;
    y[ix::MB] = p.tank_m0;
    let kin = super::equations::Coupled::new(p, &y);
    let u = Inputs::default();
    let loads =
        super::equations::coupled_loads(p, &y, &kin, Slide::Locked { tube_open: false }, &u);
    let qf = super::equations::coupled_generalised_forces(p, &y, &kin, &loads, 0.0);
    ([qf[0], qf[1]], qf[2])
}

/// Trim at the given pitch η: T and M_δe from the horizontal and pitch balances.
pub fn trim_at(p: &Params, eta: f64) -> Result<Trim, TrimError> {
    let (se, ce) = math::sin_cos(eta);
    if ce.abs() < 1e-9 {
        return Err(TrimError::VerticalBody);
    }
    let (f, m) = stowed_balance(p, eta);
    let thrust = -f[0] / ce;
    Ok(Trim {
        eta,
        thrust,
        elevator_moment: -m,
        vertical_residual: f[1] + thrust * se,
    })
}

/// Full trim: the pitch η that also zeroes the vertical residual (secant iteration from
/// `eta_guess`), with its T and M_δe.
pub fn full_trim(p: &Params, eta_guess: f64) -> Result<Trim, TrimError> {
    let r = |eta: f64| trim_at(p, eta).map(|t| t.vertical_residual);
    let (mut a, mut b) = (eta_guess, eta_guess + 1e-3);
    let (mut ra, mut rb) = (r(a)?, r(b)?);
    for _ in 0..100 {
        if rb == 0.0 || (b - a).abs() < 1e-15 {
            return trim_at(p, b);
        }
        if rb == ra {
            break;
        }
        let c = b - rb * (b - a) / (rb - ra);
        a = b;
        ra = rb;
        b = c;
        rb = r(b)?;
    }
    // Converged to rounding unless the residual is still large.
    if rb.abs() < 1e-9 * (p.m_u + p.m_t) * p.g.max(1.0) {
        return trim_at(p, b);
    }
    Err(TrimError::NoConvergence(rb.abs()))
}

/// Check that the stowed equations give zero acceleration at the trim (for tests).
pub fn stowed_acceleration(p: &Params, trim: &Trim) -> [f64; 3] {
    let mut y: State = [0.0; N_STATE];
    y[ix::Y] = -p.depth0;
    y[ix::ETA] = trim.eta;
    y[ix::S] = p.s0;
    y[ix::VX] = p.vx0;
    y[ix::VY] = p.vy0;
    y[ix::MB] = p.tank_m0;
    let u = trim.inputs();
    let mut dy = [0.0; N_STATE];
    coupled_rhs(p, &y, Slide::Locked { tube_open: false }, &u, &mut dy);
    [dy[ix::VX], dy[ix::VY], dy[ix::ETAD]]
}
