//! The validity envelope: flags raised when the state leaves the region the model's
//! equations describe (the free surface is not modelled for the UUV, the hydrodynamic
//! polynomials are fitted over a range of α, the TMV is not modelled out of the water).
//!
//! Each flag is one bit of the `validity` bitmask ([`flags`]); the plant keeps the
//! sticky OR of every state it passed through and the time each flag was first raised
//! ([`ValidityLog`]). The plant samples the flags at every accepted integration step,
//! every event and every communication point. With `validity_action` = stop the
//! advance that raises a flag fails ([`super::PlantError::Validity`]). See the
//! "Validity envelope" section of `docs/physics.md`.

use crate::physics::math;
use serde::{Deserialize, Serialize};

use super::equations::{ix, State};
use super::frames::wrap_angle;
use super::loads::Inputs;
use super::metrics::Metrics;
use super::params::Params;

/// Bit 0 (1): the UUV's hull top is less than one hull diameter below the free surface.
pub const SURFACE_PROXIMITY: u32 = 1 << 0;
/// Bit 1 (2): the UUV's CoM is above the free surface y = 0.
pub const SURFACE_BREACH: u32 = 1 << 1;
/// Bit 2 (4): the UUV's |α| exceeds `alpha_fit_max` (hydrodynamics on): beyond the fitted
/// data: its loads extrapolated, or with `alpha_crossflow` from the cross-flow model.
pub const ALPHA_OUT_OF_RANGE: u32 = 1 << 2;
/// Bit 3 (8): the free TMV has broached (its CoM reached y = 0).
pub const TMV_BROACHED: u32 = 1 << 3;

/// Number of flags.
pub const N_FLAGS: usize = 4;
/// Every flag's bit.
pub const ALL: u32 = (1 << N_FLAGS) - 1;
/// The flags' names (the FMU's Boolean outputs), by bit.
pub const NAMES: [&str; N_FLAGS] = [
    "surface_proximity",
    "surface_breach",
    "alpha_out_of_range",
    "tmv_broached",
];

/// The name of the lowest set bit of `bits` (bits must not be 0).
pub fn first_name(bits: u32) -> &'static str {
    NAMES[(bits.trailing_zeros() as usize).min(N_FLAGS - 1)]
}

/// Height of the UUV's hull top above the free surface (negative: below), m: the
/// highest point of the hull envelope (|x_B| ≤ hull_length/2, |y_B| ≤ D/2,
/// D = hull_diameter) at pitch η.
pub fn hull_top(p: &Params, y: &State) -> f64 {
    let (se, ce) = math::sin_cos(y[ix::ETA]);
    y[ix::Y] + p.hull_half_length() * se.abs() + 0.5 * p.hull_diameter * ce.abs()
}

/// The UUV's angle of attack α from the state and the current, rad (0 at rest).
pub fn alpha(y: &State, u: &Inputs) -> f64 {
    let v = [y[ix::VX] - u.current_x, y[ix::VY] - u.current_y];
    if v[0] == 0.0 && v[1] == 0.0 {
        0.0
    } else {
        wrap_angle(y[ix::ETA] - math::atan2(v[1], v[0]))
    }
}

/// Relative margin of the cheap bounds in [`flags`] over the rounding of the exact tests.
const BOUND_MARGIN: f64 = 1e-9;

/// The flags of one state (bits of [`SURFACE_PROXIMITY`] …).
pub fn flags(p: &Params, metrics: &Metrics, y: &State, u: &Inputs) -> u32 {
    flags_among(ALL, p, metrics, y, u)
}

/// The flags of one state among the bits of `wanted` (the others are not tested and
/// come out 0): the plant, which keeps only the flags not raised before, asks for those.
///
/// The plant samples them at every step and communication point, so the two that need
/// trigonometry are first tried on bounds that need none, and computed exactly only
/// where the bound cannot rule the flag out (the result is the exact test's):
/// hull_top ≤ y_u + √((l_ref/2)² + (D/2)²) (Cauchy–Schwarz on l_ref/2 |sin η| + D/2 |cos η|),
/// and, for a forward relative velocity (v_x > 0), |α| ≤ |η| + |v_y|/v_x
/// (|atan z| ≤ |z|, and no wrap below π).
#[inline]
pub fn flags_among(wanted: u32, p: &Params, metrics: &Metrics, y: &State, u: &Inputs) -> u32 {
    let mut f = 0;
    let d = p.hull_diameter;
    let y_u = y[ix::Y];
    if wanted & SURFACE_PROXIMITY != 0 {
        let half = p.hull_half_length();
        let reach = (half * half + 0.25 * d * d).sqrt();
        let far_below = y_u + reach + BOUND_MARGIN * (1.0 + y_u.abs() + reach) < -d;
        if !far_below && hull_top(p, y) > -d {
            f |= SURFACE_PROXIMITY;
        }
    }
    if y_u > 0.0 {
        f |= SURFACE_BREACH;
    }
    if p.hydrodynamics_enabled && wanted & ALPHA_OUT_OF_RANGE != 0 {
        let (vx, vy) = (y[ix::VX] - u.current_x, y[ix::VY] - u.current_y);
        let bound = y[ix::ETA].abs() + vy.abs() / vx;
        let inside = vx > 0.0
            && bound < std::f64::consts::FRAC_PI_2
            && bound * (1.0 + BOUND_MARGIN) + BOUND_MARGIN < p.alpha_fit_max;
        if !inside && alpha(y, u).abs() > p.alpha_fit_max {
            f |= ALPHA_OUT_OF_RANGE;
        }
    }
    if metrics.t_broach.is_finite() {
        f |= TMV_BROACHED;
    }
    f & wanted
}

/// What a flag means, with its threshold (for the FMU's warning).
pub fn explain(bit: u32, p: &Params) -> String {
    match bit {
        SURFACE_PROXIMITY => format!(
            "the UUV's hull top came within one hull diameter (D = {:.4} m) of the free surface; the model has no free-surface effects",
            p.hull_diameter
        ),
        SURFACE_BREACH => "the UUV's CoM rose above the free surface y = 0; the model has no free surface for the UUV (its buoyancy and hydrodynamics stay those of a submerged body)".into(),
        ALPHA_OUT_OF_RANGE => format!(
            "|alpha| of the UUV exceeded alpha_fit_max = {:.4} deg, the range the hydrodynamic polynomials were fitted over; {}",
            p.alpha_fit_max.to_degrees(),
            if p.alpha_crossflow {
                format!("beyond it the loads blend (over alpha_blend = {:.4} deg) into the slender-body cross-flow model, beyond the fitted data", p.alpha_blend.to_degrees())
            } else {
                "beyond it they are extrapolated (alpha_crossflow = false)".to_string()
            }
        ),
        TMV_BROACHED => "the TMV's CoM reached the free surface; the model has no air phase: the TMV's outputs stay frozen at the broach".into(),
        _ => "unknown flag".into(),
    }
}

/// The flag's measured value in a state (for the stop message).
pub fn measure(bit: u32, p: &Params, metrics: &Metrics, y: &State, u: &Inputs) -> String {
    match bit {
        SURFACE_PROXIMITY => format!(
            "hull top {:.4} m below the surface, less than D = {:.4} m",
            -hull_top(p, y),
            p.hull_diameter
        ),
        SURFACE_BREACH => format!("UUV CoM at y_u = {:.4} m > 0", y[ix::Y]),
        ALPHA_OUT_OF_RANGE => format!(
            "|alpha| = {:.4} deg > alpha_fit_max = {:.4} deg",
            alpha(y, u).abs().to_degrees(),
            p.alpha_fit_max.to_degrees()
        ),
        TMV_BROACHED => format!("t_broach = {} s", metrics.t_broach),
        _ => String::new(),
    }
}

/// The sticky record of the flags: which were ever raised, and when first.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ValidityLog {
    /// OR of the flags of every sampled state.
    pub ever: u32,
    /// Time each flag (by bit) was first raised, s; NaN while it has not been.
    pub first: [f64; N_FLAGS],
}

impl Default for ValidityLog {
    fn default() -> Self {
        Self {
            ever: 0,
            first: [f64::NAN; N_FLAGS],
        }
    }
}

impl ValidityLog {
    /// Record the flags of a state sampled at `t`; returns the ones raised for the first time.
    pub fn raise(&mut self, flags: u32, t: f64) -> u32 {
        let new = flags & !self.ever;
        for (i, first) in self.first.iter_mut().enumerate() {
            if new & (1 << i) != 0 {
                *first = t;
            }
        }
        self.ever |= new;
        new
    }

    /// Whether the record is consistent (for a restored state): known bits only, a
    /// finite time not after `now` exactly for the raised ones.
    pub fn is_consistent(&self, now: f64) -> bool {
        self.ever & !ALL == 0
            && self.first.iter().enumerate().all(|(i, t)| {
                if self.ever & (1 << i) != 0 {
                    t.is_finite() && *t <= now
                } else {
                    t.is_nan()
                }
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::equations::N_STATE;

    /// The flags with the exact tests only (no bounds first).
    fn exact(p: &Params, m: &Metrics, y: &State, u: &Inputs) -> u32 {
        let mut f = 0;
        if hull_top(p, y) > -p.hull_diameter {
            f |= SURFACE_PROXIMITY;
        }
        if y[ix::Y] > 0.0 {
            f |= SURFACE_BREACH;
        }
        if p.hydrodynamics_enabled && alpha(y, u).abs() > p.alpha_fit_max {
            f |= ALPHA_OUT_OF_RANGE;
        }
        if m.t_broach.is_finite() {
            f |= TMV_BROACHED;
        }
        f
    }

    /// The bounds only skip work: on 200 000 states around both thresholds (depths near
    /// one hull diameter, angles of attack near alpha_fit_max, velocities of both signs)
    /// the flags equal the exact tests', and every flag is seen both raised and not;
    /// asked for some flags only, the answer is those bits of all the flags.
    #[test]
    fn the_bounds_never_change_a_flag() {
        let p = Params::default();
        let m = Metrics::default();
        let u = Inputs::default();
        let mut seed = 7_u64;
        let mut rand = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (d, reach) = (
            p.hull_diameter,
            p.hull_half_length().hypot(0.5 * p.hull_diameter),
        );
        let mut seen = [0u32; 2];
        for _ in 0..200_000 {
            let mut y = [0.0; N_STATE];
            y[ix::Y] = -d - reach * 2.0 * rand();
            y[ix::ETA] = (rand() - 0.5) * 4.0 * p.alpha_fit_max;
            y[ix::VX] = (rand() - 0.2) * 10.0;
            y[ix::VY] = (rand() - 0.5) * 4.0 * y[ix::VX].abs() * p.alpha_fit_max;
            let f = flags(&p, &m, &y, &u);
            assert_eq!(f, exact(&p, &m, &y, &u), "{y:?}");
            for wanted in 0..=ALL {
                assert_eq!(flags_among(wanted, &p, &m, &y, &u), f & wanted);
            }
            seen[0] |= f;
            seen[1] |= !f;
        }
        for bit in [SURFACE_PROXIMITY, ALPHA_OUT_OF_RANGE] {
            assert!(seen[0] & bit != 0 && seen[1] & bit != 0, "{bit}");
        }
    }
}
