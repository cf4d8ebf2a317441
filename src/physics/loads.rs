//! External loads (the paper's §3).
//!
//! Every force is returned in A components and applies at the named body's CoM;
//! every moment is about that CoM, positive nose up (b3 out of the page).

use super::frames::{cross, dot, omega_cross, unrotate, wrap_angle, Vec2};
use super::params::{Params, WaterPressureModel};
use crate::physics::math;
use records::Range;

records::record! {
    /// The inputs of the plant, piecewise constant over a communication step.
    #[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
    pub struct Inputs {
        /// Separation force f on the TMV along the tube axis (reaction on the UUV); the
        /// latch releases when it first turns positive.
        f_sep: f64 = 0.0, unit "N", range Range::closed(-1e8, 1e8);
        /// Elevator pitch moment M_δe on the UUV (nose up positive).
        M_elev: f64 = 0.0, unit "N.m", range Range::closed(-1e8, 1e8);
        /// Thrust T along the UUV x_B axis through its CoM.
        T_thrust: f64 = 0.0, unit "N", range Range::closed(-1e7, 1e7);
        /// Water current velocity x in A (hydrodynamic loads use velocities relative to it).
        current_x: f64 = 0.0, unit "m/s", range Range::closed(-20.0, 20.0);
        /// Water current velocity y in A.
        current_y: f64 = 0.0, unit "m/s", range Range::closed(-20.0, 20.0);
        /// Compensating-tank flow q (+ floods, − blows); the plant clips it to ±q_max
        /// and to zero at empty (q < 0) and full (q > 0).
        q_ballast: f64 = 0.0, unit "kg/s", range Range::closed(-1e6, 1e6);
    }
}

impl Inputs {
    /// The water current in A, m/s.
    pub fn current(&self) -> Vec2 {
        [self.current_x, self.current_y]
    }
}

/// UUV hydrodynamic state and load (paper Eqs. 58–65, 69–73).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UuvHydro {
    /// Trajectory angle θ = atan2(v_rel,y, v_rel,x), rad.
    pub theta: f64,
    /// Angle of attack α = wrap(η − θ), rad.
    pub alpha: f64,
    /// Drag Q = q S C_Q(α), N, along −x_D (against the water-relative velocity).
    pub drag: f64,
    /// Lift Y = q S C_Y(α), N, along +y_D.
    pub lift: f64,
    /// Hydrodynamic force in A, N.
    pub force_a: Vec2,
    /// Hydrodynamic pitch moment q S l C_M(α), N m.
    pub moment: f64,
}

/// The UUV's hydrodynamic load at pitch `eta`, pitch rate `omega` and water-relative
/// velocity `v_rel` (A), at any angle of attack.
///
/// Inside the fitted range |α| ≤ `alpha_fit_max`, the paper's polynomials:
/// Q = q S C_Q(α), Y = q S C_Y(α), M = q S l C_M(α), q = ½ρ|v_rel|²; the force in D is
/// (−Q, Y), rotated to A by θ (so in B it is (−Q cos α + Y sin α, Q sin α + Y cos α)).
/// cos θ and sin θ are v_rel/|v_rel|: no trigonometry beyond the one atan2 for α.
///
/// Beyond it, with `alpha_crossflow` (off by default: the paper's polynomials extrapolated,
/// which the reference separation needs for Table 5 — its |α| reaches 85° in the pulse),
/// the polynomials blend into the slender-body cross-flow model
/// ([`crossflow_hull_load`]) over |α| ∈ [α_fit, α_fit + `alpha_blend`] with the weight
/// w = 3t² − 2t³, t = (|α| − α_fit)/alpha_blend: the load (1 − w) P + w C is continuous in
/// value and slope (w′ = 0 at both ends), the cross-flow model alone beyond the band, to
/// ±180°. Drag and lift are then the blended force's components against and across the
/// velocity.
pub fn uuv_hydrodynamics(p: &Params, eta: f64, omega: f64, v_rel: Vec2) -> UuvHydro {
    let v2 = dot(v_rel, v_rel);
    let theta = if v2 > 0.0 {
        math::atan2(v_rel[1], v_rel[0])
    } else {
        eta
    };
    let alpha = wrap_angle(eta - theta);
    let mut out = UuvHydro {
        theta,
        alpha,
        ..UuvHydro::default()
    };
    if !p.hydrodynamics_enabled || v2 == 0.0 {
        return out;
    }
    let v = v2.sqrt();
    let (ct, st) = (v_rel[0] / v, v_rel[1] / v);
    let over = alpha.abs() - p.alpha_fit_max;
    let weight = if over <= 0.0 || !p.alpha_crossflow {
        0.0
    } else {
        let t = (over / p.alpha_blend).min(1.0);
        t * t * (3.0 - 2.0 * t)
    };
    if weight < 1.0 {
        let q_s = 0.5 * p.rho * v2 * p.S_ref;
        let c_q = p.C_Q0 + alpha * (p.C_Qa + alpha * p.C_Qa2);
        let c_y = alpha * (p.C_Ya + alpha * (p.C_Ya2 + alpha * p.C_Ya3));
        let c_m = p.C_M0 + p.C_Ma * alpha;
        out.drag = q_s * c_q;
        out.lift = q_s * c_y;
        out.moment = q_s * p.l_ref * c_m;
        // R(θ)(−Q, Y)
        out.force_a = [
            -out.drag * ct - out.lift * st,
            -out.drag * st + out.lift * ct,
        ];
        if weight == 0.0 {
            return out;
        }
    }
    let cf = crossflow_hull_load(p, math::sin_cos(eta), omega, v_rel);
    let k = 1.0 - weight;
    out.force_a = [
        k * out.force_a[0] + weight * cf.force[0],
        k * out.force_a[1] + weight * cf.force[1],
    ];
    out.moment = k * out.moment + weight * cf.moment;
    out.drag = -(out.force_a[0] * ct + out.force_a[1] * st);
    out.lift = -out.force_a[0] * st + out.force_a[1] * ct;
    out
}

/// The slender-body cross-flow load on the UUV's hull, valid at any angle of attack (the
/// model marine manoeuvring simulators use for large sway and heave): with (u, w) the
/// water-relative velocity in B and ω the pitch rate, axial drag −½ρ S C_Q0 |u| u along
/// x_B and, along the hull (x from −L/2 to L/2 about the CoM, L = `hull_length`,
/// D = `hull_diameter`), the cross-flow drag of each strip on its normal velocity
/// w + ω x:
///
/// ```text
/// F_yB = −½ρ C_dc D ∫ (w + ωx)|w + ωx| dx,   M = −½ρ C_dc D ∫ x (w + ωx)|w + ωx| dx
/// ```
///
/// (exact piecewise-polynomial integrals, [`crossflow_integrals`]). Force in A, moment
/// about the CoM; `(se, ce)` = (sin η, cos η).
pub fn crossflow_hull_load(p: &Params, (se, ce): (f64, f64), omega: f64, v_rel: Vec2) -> Wrench {
    let u = ce * v_rel[0] + se * v_rel[1];
    let w = -se * v_rel[0] + ce * v_rel[1];
    let fx = -0.5 * p.rho * p.S_ref * p.C_Q0 * u.abs() * u;
    let half = 0.5 * p.hull_length;
    let (i_f, i_m) = crossflow_integrals(w, omega, -half, half);
    let k = -0.5 * p.rho * p.C_dc * p.hull_diameter;
    let fy = k * i_f;
    Wrench {
        force: [ce * fx - se * fy, se * fx + ce * fy],
        moment: k * i_m,
    }
}

/// A force in A and a moment about the CoM of the body it acts on.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wrench {
    /// Force, A components, N.
    pub force: Vec2,
    /// Moment about the body's CoM, positive nose up (b3), N m.
    pub moment: f64,
}

impl std::ops::Add for Wrench {
    type Output = Wrench;
    #[inline]
    fn add(self, o: Wrench) -> Wrench {
        Wrench {
            force: [self.force[0] + o.force[0], self.force[1] + o.force[1]],
            moment: self.moment + o.moment,
        }
    }
}

impl Wrench {
    /// A force `f` (A components) applied at `r` from the CoM.
    #[inline]
    pub fn at(r: Vec2, f: Vec2) -> Wrench {
        Wrench {
            force: f,
            moment: cross(r, f),
        }
    }
}

/// Geometry of the TMV's part outside the tube mouth at slide coordinate s (lengths
/// along the tube axis e).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExitedPart {
    /// Exited length ℓ = max(s + b − tube_length, 0), m (≤ L_t in every committed state).
    pub length: f64,
    /// Exited volume V2 = S_t ℓ, m³.
    pub volume: f64,
    /// Exited centroid from the TMV CoM along e, δ_V = b − ℓ/2, m.
    pub centroid: f64,
    /// Tube mouth from the TMV CoM along e, δ_m = tube_length − s, m.
    pub mouth: f64,
}

impl ExitedPart {
    /// The exited part at slide coordinate `s` (m), with b the TMV nose ahead of its CoM:
    /// ℓ = max(s + b − tube_length, 0), V2 = S_t ℓ, δ_V = b − ℓ/2, δ_m = tube_length − s.
    pub fn new(p: &Params, s: f64) -> Self {
        let b = p.tmv_nose();
        // Past the exit (ℓ > L_t) the formula goes on smoothly instead of clipping: the
        // in-tube phase never commits such a state (the exit event switches the phase at
        // ℓ = L_t), but a step that crosses the exit evaluates stages beyond it, and a
        // kink there would cost a cascade of rejected steps.
        let length = (s + b - p.tube_length).max(0.0);
        Self {
            length,
            volume: p.tmv_area() * length,
            centroid: b - 0.5 * length,
            mouth: p.tube_length - s,
        }
    }
}

/// Water-relative velocity of a point of a body: v_cm + ω × r − current.
#[inline]
fn point_velocity(v_cm: Vec2, omega: f64, r: Vec2, current: Vec2) -> Vec2 {
    let w = omega_cross(omega, r);
    [v_cm[0] + w[0] - current[0], v_cm[1] + w[1] - current[1]]
}

/// Load on the TMV while it is in the opened tube (phase 1), about the TMV CoM.
///
/// * `e` = (cos φ, sin φ) the tube axis in A, φ = η + σ, `omega = η̇`;
/// * `v_t` the TMV CoM velocity in A; `h2` the depth of the mouth centre, m.
///
/// Hydrostatics (water pressure on the exited part):
/// * paper: vertical ρ g (V2 − h2 S2), S2 = S_t sin φ; moment ρ g cos φ (V2 δ_V − h2 S2 δ_m);
/// * exact: ρ g V2 up at δ_V, and ρ g h2 S_t along −e on the axis.
///
/// Hydrodynamics of the exited part, at its centroid δ_V: axial −½ρ C_Dt S_t |u_a| u_a e,
/// cross-flow −½ρ C_Nt d_t ℓ |u_n| u_n n (n = b3 × e).
pub fn tmv_in_tube_water_load(
    p: &Params,
    part: &ExitedPart,
    e: Vec2,
    omega: f64,
    v_t: Vec2,
    h2: f64,
    current: Vec2,
) -> Wrench {
    let (cphi, sphi) = (e[0], e[1]);
    let n = [-sphi, cphi];
    let mut w = Wrench::default();
    if p.hydrostatics_enabled {
        let rho_g = p.rho * p.g;
        let h2 = h2.max(0.0); // gauge pressure vanishes above the free surface
        match p.water_pressure_model {
            WaterPressureModel::Paper => {
                let s2 = p.tmv_area() * sphi;
                let fy = rho_g * (part.volume - h2 * s2);
                let m = rho_g * cphi * (part.volume * part.centroid - h2 * s2 * part.mouth);
                w = w + Wrench {
                    force: [0.0, fy],
                    moment: m,
                };
            }
            WaterPressureModel::Exact => {
                let fb = rho_g * part.volume;
                let fp = rho_g * h2 * p.tmv_area();
                w = w + Wrench::at([part.centroid * cphi, part.centroid * sphi], [0.0, fb]);
                w = w + Wrench {
                    force: [-fp * cphi, -fp * sphi],
                    moment: 0.0,
                };
            }
        }
    }
    if p.hydrodynamics_enabled && part.length > 0.0 {
        let r = [part.centroid * e[0], part.centroid * e[1]];
        let u = point_velocity(v_t, omega, r, current);
        let u_a = dot(u, e);
        let u_n = dot(u, n);
        let f_a = -0.5 * p.rho * p.C_Dt * p.tmv_area() * u_a.abs() * u_a;
        let f_n = -0.5 * p.rho * p.C_Nt * p.tmv_diameter * part.length * u_n.abs() * u_n;
        w = w + Wrench {
            force: [f_a * e[0] + f_n * n[0], f_a * e[1] + f_n * n[1]],
            moment: part.centroid * f_n,
        };
    }
    w
}

/// ∫_{ξ1}^{ξ2} |u| u dξ and ∫ ξ |u| u dξ for u(ξ) = a + b ξ, exactly: the interval is
/// split where u changes sign and each piece is a polynomial.
pub fn crossflow_integrals(a: f64, b: f64, xi1: f64, xi2: f64) -> (f64, f64) {
    fn piece(a: f64, b: f64, x1: f64, x2: f64) -> (f64, f64) {
        if x2 <= x1 {
            return (0.0, 0.0);
        }
        let mid = a + b * 0.5 * (x1 + x2);
        let sgn = if mid >= 0.0 { 1.0 } else { -1.0 };
        let i0 = x2 - x1;
        let i1 = (x2 * x2 - x1 * x1) / 2.0;
        let i2 = (x2.powi(3) - x1.powi(3)) / 3.0;
        let i3 = (x2.powi(4) - x1.powi(4)) / 4.0;
        (
            sgn * (a * a * i0 + 2.0 * a * b * i1 + b * b * i2),
            sgn * (a * a * i1 + 2.0 * a * b * i2 + b * b * i3),
        )
    }
    if b != 0.0 {
        let xi0 = -a / b;
        if xi0 > xi1 && xi0 < xi2 {
            let (f1, m1) = piece(a, b, xi1, xi0);
            let (f2, m2) = piece(a, b, xi0, xi2);
            return (f1 + f2, m1 + m2);
        }
    }
    piece(a, b, xi1, xi2)
}

/// Water load on the free TMV after it has left the tube (phase 2), about its CoM
/// (its weight is added by the equations of motion): buoyancy ρ g V_t at the geometric centre, axial drag at the CoM and
/// cross-flow drag −½ρ C_Nt d_t ∫ |u_n(ξ)| u_n(ξ) dξ over the whole length,
/// u_n(ξ) = u_n(0) + ξ ω (ξ from the CoM along the axis, tail −cg to nose b).
/// `pitch_sc` is (sin φ, cos φ) of the TMV's pitch φ.
pub fn free_tmv_water_load(
    p: &Params,
    pitch_sc: (f64, f64),
    omega: f64,
    v_t: Vec2,
    current: Vec2,
) -> Wrench {
    let (sphi, cphi) = pitch_sc;
    let e = [cphi, sphi];
    let n = [-sphi, cphi];
    let mut w = Wrench::default();
    if p.hydrostatics_enabled {
        let centre = 0.5 * p.tmv_length - p.tmv_cg;
        w = w + Wrench::at(
            [centre * cphi, centre * sphi],
            [0.0, p.rho * p.g * p.tmv_volume()],
        );
    }
    if p.hydrodynamics_enabled {
        let u = [v_t[0] - current[0], v_t[1] - current[1]];
        let u_a = dot(u, e);
        let u_n = dot(u, n);
        let f_a = -0.5 * p.rho * p.C_Dt * p.tmv_area() * u_a.abs() * u_a;
        let k = -0.5 * p.rho * p.C_Nt * p.tmv_diameter;
        let (i_f, i_m) = crossflow_integrals(u_n, omega, -p.tmv_cg, p.tmv_nose());
        w = w + Wrench {
            force: [f_a * e[0] + k * i_f * n[0], f_a * e[1] + k * i_f * n[1]],
            moment: k * i_m,
        };
    }
    w
}

/// A body's planar added mass (potential flow) in its body axes (x along the body, y
/// normal to it, pitch about b3 at the body's CoM): the fluid's kinetic energy is
/// T_A = ½ (a11 u² + a22 w² + 2 a23 w ω + a33 ω²), with (u, w) the water-relative
/// velocity of the CoM in body axes and ω the pitch rate. For the UUV (a11, a22, a23, a33)
/// = −(X_u̇, Z_ẇ, Z_q̇, M_q̇), Z_q̇ = M_ẇ (symmetric in potential flow); for the free TMV
/// [`AddedMass::tmv`].
///
/// Kirchhoff's equations give the fluid's reaction on the body, with the fluid impulse
/// p = (a11 u, a22 w + a23 ω), h = a23 w + a33 ω, and a_B the CoM's acceleration in B
/// (u̇ = a_x + ω w, ẇ = a_y − ω u):
///
/// ```text
/// F_B = −(ṗ + ω b3 × p) = −(a11 a_x, a22 a_y + a23 ω̇) + ((a22 − a11) ω w + a23 ω², (a22 − a11) ω u)
/// M   = −(ḣ + v × p)    = −(a23 a_y + a33 ω̇) − (a22 − a11) u w        (the Munk moment)
/// ```
///
/// The acceleration part joins the mass matrix ([`AddedMass::matrix_a`]); the velocity
/// part is a load ([`AddedMass::velocity_wrench`]). Rigid-body plus added kinetic energy
/// is conserved in an ideal fluid (tested).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AddedMass {
    /// Surge (axial) added mass a11 along the body x axis, kg.
    pub a11: f64,
    /// Heave (cross-flow) added mass a22 along the body y axis, kg.
    pub a22: f64,
    /// Heave–pitch coupling a23 (force along y per unit ω̇), kg m.
    pub a23: f64,
    /// Pitch added inertia a33 about the CoM, kg m².
    pub a33: f64,
    /// Whether the velocity wrench carries the Munk moment −(a22 − a11) u w (false: the
    /// body's fitted steady moment already holds it, `munk_in_fit`).
    pub munk: bool,
}

impl AddedMass {
    /// The UUV's added mass from the parameters' derivatives:
    /// (a11, a22, a23, a33) = −(X_u̇, Z_ẇ, Z_q̇, M_q̇).
    pub fn of(p: &Params) -> Self {
        Self {
            a11: -p.X_udot,
            a22: -p.Z_wdot,
            a23: -p.Z_qdot,
            a33: -p.M_qdot,
            munk: !(p.munk_in_fit && p.hydrodynamics_enabled),
        }
    }

    /// The free TMV's added mass about its CoM: axial a11 = k₁ ρ ∇_t (`tmv_k1`), and
    /// strip theory over its length (tail ξ = −cg to nose ξ = b) with the cross-flow
    /// added mass a = C_a ρ π d_t²/4 per metre ([`tmv_strip_added_mass`]):
    /// a22 = a L_t, a23 = a L_t δ, a33 = a (L_t³/12 + L_t δ²), δ = L_t/2 − cg the
    /// mid-length ahead of the CoM.
    pub fn tmv(p: &Params) -> Self {
        if !p.tmv_added_mass {
            return Self::of_zero();
        }
        let a = tmv_strip_added_mass(p);
        let l = p.tmv_length;
        let d = 0.5 * l - p.tmv_cg;
        Self {
            a11: p.tmv_k1 * p.rho * p.tmv_volume(),
            a22: a * l,
            a23: a * l * d,
            a33: a * (l * l * l / 12.0 + l * d * d),
            munk: true,
        }
    }

    /// No added mass.
    pub fn of_zero() -> Self {
        Self {
            a11: 0.0,
            a22: 0.0,
            a23: 0.0,
            a33: 0.0,
            munk: true,
        }
    }

    /// Whether all four terms vanish (the paper's model, no added mass).
    pub fn is_zero(&self) -> bool {
        self.a11 == 0.0 && self.a22 == 0.0 && self.a23 == 0.0 && self.a33 == 0.0
    }

    /// The block added to the (x, y, pitch) rows of the mass matrix in A, `(se, ce)` the
    /// sine and cosine of the body's pitch: [R diag(a11, a22) Rᵀ, a23 R e_y; a23 (R e_y)ᵀ,
    /// a33], R e_y = (−sin, cos).
    pub fn matrix_a(&self, (se, ce): (f64, f64)) -> [[f64; 3]; 3] {
        let xy = (self.a11 - self.a22) * ce * se;
        let (cx, cy) = (-self.a23 * se, self.a23 * ce);
        [
            [self.a11 * ce * ce + self.a22 * se * se, xy, cx],
            [xy, self.a11 * se * se + self.a22 * ce * ce, cy],
            [cx, cy, self.a33],
        ]
    }

    /// The velocity part of the reaction, force in A and moment: F_B =
    /// ((a22 − a11) ω w + a23 ω², (a22 − a11) ω u), M = −(a22 − a11) u w (0 without
    /// [`AddedMass::munk`]: the steady moment is then the fitted C_M's alone).
    pub fn velocity_wrench(&self, (se, ce): (f64, f64), v_rel: Vec2, omega: f64) -> Wrench {
        if self.is_zero() {
            return Wrench::default();
        }
        let u = ce * v_rel[0] + se * v_rel[1];
        let w = -se * v_rel[0] + ce * v_rel[1];
        let d = self.a22 - self.a11;
        let (fx, fy) = (d * omega * w + self.a23 * omega * omega, d * omega * u);
        Wrench {
            force: [ce * fx - se * fy, se * fx + ce * fy],
            moment: if self.munk { -d * u * w } else { 0.0 },
        }
    }

    /// ½ (a11 u² + a22 w² + 2 a23 w ω + a33 ω²), J.
    pub fn kinetic_energy(&self, (se, ce): (f64, f64), v_rel: Vec2, omega: f64) -> f64 {
        let u = ce * v_rel[0] + se * v_rel[1];
        let w = -se * v_rel[0] + ce * v_rel[1];
        0.5 * (self.a11 * u * u
            + self.a22 * w * w
            + 2.0 * self.a23 * w * omega
            + self.a33 * omega * omega)
    }

    /// The fluid's impulse: linear R (a11 u, a22 w + a23 ω) in A, N s, and angular
    /// h = a23 w + a33 ω about the body's CoM, N m s (the generalised momentum
    /// ∂T_A/∂(ẋ, ẏ, ω)).
    pub fn impulse(&self, (se, ce): (f64, f64), v_rel: Vec2, omega: f64) -> (Vec2, f64) {
        let u = ce * v_rel[0] + se * v_rel[1];
        let w = -se * v_rel[0] + ce * v_rel[1];
        let (pu, pw) = (self.a11 * u, self.a22 * w + self.a23 * omega);
        (
            [ce * pu - se * pw, se * pu + ce * pw],
            self.a23 * w + self.a33 * omega,
        )
    }
}

/// Lamb's axial added-mass coefficient k₁ of a prolate spheroid of length/diameter
/// `ratio` > 1: with e = √(1 − 1/ratio²), α₀ = 2(1 − e²)/e³ (½ ln((1 + e)/(1 − e)) − e)
/// and k₁ = α₀/(2 − α₀) (Lamb, Hydrodynamics, §373).
pub fn lamb_k1(ratio: f64) -> f64 {
    let e = (1.0 - 1.0 / (ratio * ratio)).sqrt();
    let a0 = 2.0 * (1.0 - e * e) / e.powi(3) * (0.5 * math::ln((1.0 + e) / (1.0 - e)) - e);
    a0 / (2.0 - a0)
}

/// The slender-body added mass of the plant's hull and TMV (the preset of
/// `resources/added_mass_slender_body.json`): the parameters `p` with the UUV's
/// X_u̇ = −k₁ ρ V_u (Lamb's k₁ of the hull's `hull_length`/`hull_diameter`),
/// Z_ẇ = −ρ π D²/4 L and M_q̇ = −ρ π D²/4 L³/12 (strip theory, C_a = 1, over a cylinder of
/// the hull's length L and diameter D centred on the CoM, so Z_q̇ = 0), and the TMV's
/// added mass on.
pub fn slender_body_added_mass(p: &Params) -> Params {
    let (l, d) = (p.hull_length, p.hull_diameter);
    let a = p.rho * std::f64::consts::PI * d * d / 4.0;
    Params {
        X_udot: -lamb_k1(l / d) * p.rho * p.V_u,
        Z_wdot: -a * l,
        Z_qdot: 0.0,
        M_qdot: -a * l.powi(3) / 12.0,
        tmv_added_mass: true,
        ..p.clone()
    }
}

/// The TMV's cross-flow added mass per metre a = C_a ρ π d_t²/4 (`tmv_Ca`), kg/m; 0 unless
/// `tmv_added_mass`.
pub fn tmv_strip_added_mass(p: &Params) -> f64 {
    if p.tmv_added_mass {
        p.tmv_Ca * p.rho * p.tmv_area()
    } else {
        0.0
    }
}

/// The cross-flow added mass of the TMV's exited part while it leaves the tube (strip
/// theory): a = C_a ρ π d_t²/4 per metre on the exited length ℓ ([`ExitedPart`]), each
/// strip moving with the normal velocity v⊥(ξ) = A + η̇ ξ of the TMV's axis at ξ beyond the
/// mouth, A = n·(ṙ_u − v_c) + η̇ c_m, n = b3 × e, c_m = x_sp cos σ + y_sp sin σ + tube_length
/// (the mouth's distance along e from the UUV CoM's foot). The fluid's kinetic energy
///
/// ```text
/// T_s = ½ a ∫₀^ℓ v⊥(ξ)² dξ = ½ q̇ᵀ B q̇,   B = a [I0 n nᵀ, I1 n; I1 nᵀ, I2]   over (x, y, η)
/// I0 = ℓ,  I1 = ℓ c_m + ℓ²/2,  I2 = ((c_m + ℓ)³ − c_m³)/3
/// ```
///
/// (q̇ with the water-relative velocity; no ṡ: the slide moves the TMV along its own
/// axis) joins the coupled mass matrix, and Lagrange's velocity terms
/// Q = −Ḃ q̇ + ½ q̇ᵀ ∂B/∂q q̇ the generalised forces: ∂B/∂η from ∂n/∂η = −e, and
/// ∂B/∂s = a ℓ′ m mᵀ, m = (n, c_m + ℓ), so the slide row gets ∂T_s/∂s = ½ a ℓ′ v⊥(ℓ)²,
/// the force of the growing added mass (ℓ′ = 1 once the nose is out).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StripAddedMass {
    /// The block B over (x, y, η), A components.
    pub b: [[f64; 3]; 3],
    /// The generalised forces of the velocity terms, rows (x, y, η, s).
    pub q: [f64; 4],
}

impl StripAddedMass {
    /// B and the velocity terms at tube angle φ = η + σ (`e` = (cos φ, sin φ)), exited
    /// length `ell` with ℓ′ = `d_ell` (0 or 1), and the water-relative generalised velocity
    /// `qd` = (ẋ − v_cx, ẏ − v_cy, η̇, ṡ). `None` when a = 0 or ℓ = 0 and ℓ′ = 0.
    pub fn new(p: &Params, e: Vec2, ell: f64, d_ell: f64, qd: [f64; 4]) -> Option<Self> {
        let a = tmv_strip_added_mass(p);
        if a == 0.0 || (ell == 0.0 && d_ell == 0.0) {
            return None;
        }
        let (ss, cs) = p.sigma_sin_cos();
        let cm = p.x_sp * cs + p.y_sp * ss + p.tube_length;
        let n = [-e[1], e[0]];
        let i0 = ell;
        let i1 = ell * cm + 0.5 * ell * ell;
        let i2 = ((cm + ell).powi(3) - cm.powi(3)) / 3.0;
        let blk = |i0: f64, i1: f64, i2: f64, n: Vec2| {
            [
                [a * i0 * n[0] * n[0], a * i0 * n[0] * n[1], a * i1 * n[0]],
                [a * i0 * n[1] * n[0], a * i0 * n[1] * n[1], a * i1 * n[1]],
                [a * i1 * n[0], a * i1 * n[1], a * i2],
            ]
        };
        let b = blk(i0, i1, i2, n);
        // ∂B/∂η: n nᵀ → −(e nᵀ + n eᵀ), n → −e.
        let db_eta = [
            [
                -a * i0 * 2.0 * e[0] * n[0],
                -a * i0 * (e[0] * n[1] + n[0] * e[1]),
                -a * i1 * e[0],
            ],
            [
                -a * i0 * (e[1] * n[0] + n[1] * e[0]),
                -a * i0 * 2.0 * e[1] * n[1],
                -a * i1 * e[1],
            ],
            [-a * i1 * e[0], -a * i1 * e[1], 0.0],
        ];
        // ∂B/∂s = a ℓ′ m mᵀ.
        let m = [n[0], n[1], cm + ell];
        let v = [qd[0], qd[1], qd[2]];
        let v_tip = m[0] * v[0] + m[1] * v[1] + m[2] * v[2];
        let (etad, sd) = (qd[2], qd[3]);
        let mut q = [0.0; 4];
        for i in 0..3 {
            let mut bdot_v = 0.0;
            for j in 0..3 {
                bdot_v += db_eta[i][j] * etad * v[j];
            }
            bdot_v += a * d_ell * m[i] * v_tip * sd;
            q[i] = -bdot_v;
        }
        let mut vt_db_v = 0.0;
        for i in 0..3 {
            for j in 0..3 {
                vt_db_v += v[i] * db_eta[i][j] * v[j];
            }
        }
        q[2] += 0.5 * vt_db_v;
        q[3] = 0.5 * a * d_ell * v_tip * v_tip;
        Some(Self { b, q })
    }

    /// ½ q̇ᵀ B q̇ (J) and the impulse B q̇ over (x, y, η): linear in A (N s) and angular
    /// about the UUV CoM (N m s), for `qd` as in [`StripAddedMass::new`].
    pub fn energy_and_impulse(&self, qd: [f64; 4]) -> (f64, [f64; 3]) {
        let mut bq = [0.0; 3];
        for (i, row) in self.b.iter().enumerate() {
            bq[i] = row[0] * qd[0] + row[1] * qd[1] + row[2] * qd[2];
        }
        (0.5 * (bq[0] * qd[0] + bq[1] * qd[1] + bq[2] * qd[2]), bq)
    }
}

/// The UUV's own external load: hydrodynamics (`hydro`), buoyancy ρ g V_u and weight
/// at the CoM, thrust T along x_B, elevator moment M_δe. `(se, ce)` = (sin η, cos η).
pub fn uuv_load(p: &Params, (se, ce): (f64, f64), hydro: &UuvHydro, inputs: &Inputs) -> Wrench {
    let mut fy = hydro.force_a[1];
    if p.hydrostatics_enabled {
        fy += p.rho * p.g * p.V_u - p.m_u * p.g;
    }
    Wrench {
        force: [
            hydro.force_a[0] + inputs.T_thrust * ce,
            fy + inputs.T_thrust * se,
        ],
        moment: hydro.moment + inputs.M_elev,
    }
}

/// The UUV's hydraulic load of the paper's Eq. 72 (hydrodynamics + buoyancy), B frame.
pub fn uuv_hydraulic_b(p: &Params, eta: f64, hydro: &UuvHydro) -> Vec2 {
    let buoy = if p.hydrostatics_enabled {
        p.rho * p.g * p.V_u
    } else {
        0.0
    };
    unrotate(eta, [hydro.force_a[0], hydro.force_a[1] + buoy])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossflow_integrals_match_quadrature() {
        for &(a, b) in &[
            (0.7, 0.0),
            (0.7, 2.0),
            (-0.3, 1.1),
            (0.0, -2.0),
            (1e-9, 5.0),
        ] {
            let (x1, x2) = (-0.7265, 0.7265);
            let n = 200_000;
            let (mut f, mut m) = (0.0, 0.0);
            let dx = (x2 - x1) / n as f64;
            for i in 0..n {
                let x = x1 + (i as f64 + 0.5) * dx;
                let u: f64 = a + b * x;
                f += u.abs() * u * dx;
                m += x * u.abs() * u * dx;
            }
            let (fi, mi) = crossflow_integrals(a, b, x1, x2);
            assert!((fi - f).abs() < 1e-8, "{a} {b}: {fi} vs {f}");
            assert!((mi - m).abs() < 1e-8, "{a} {b}: {mi} vs {m}");
        }
    }

    #[test]
    fn uuv_hydraulic_force_matches_paper_eq72() {
        let p = Params::default();
        let eta = 0.2;
        let v = [0.8, -0.1];
        let h = uuv_hydrodynamics(&p, eta, 0.0, v);
        let f_b = uuv_hydraulic_b(&p, eta, &h);
        let b = p.rho * p.g * p.V_u;
        let (sa, ca) = h.alpha.sin_cos();
        let fx = -h.drag * ca + h.lift * sa + b * eta.sin();
        let fy = h.drag * sa + h.lift * ca + b * eta.cos();
        assert!((f_b[0] - fx).abs() < 1e-9 && (f_b[1] - fy).abs() < 1e-9);
    }
}

#[cfg(test)]
mod water_pressure_tests {
    use super::*;

    fn setup(model: WaterPressureModel) -> (Params, ExitedPart, Vec2, f64) {
        let p = Params {
            water_pressure_model: model,
            hydrodynamics_enabled: false,
            ..Params::default()
        };
        let part = ExitedPart::new(&p, p.s0 + 0.4);
        let phi: f64 = 1.2;
        (p, part, [phi.cos(), phi.sin()], 9.0)
    }

    #[test]
    fn exited_part_geometry() {
        let p = Params::default();
        let flush = ExitedPart::new(&p, p.s0);
        assert!(flush.length.abs() < 1e-12 && flush.volume.abs() < 1e-15);
        let out = ExitedPart::new(&p, p.s_exit());
        assert!((out.length - p.tmv_length).abs() < 1e-12);
        assert!((out.centroid - (p.tmv_nose() - p.tmv_length / 2.0)).abs() < 1e-12);
        let mid = ExitedPart::new(&p, p.s0 + 0.4);
        assert!(
            (mid.length - 0.4).abs() < 1e-12
                && (mid.mouth - (p.tube_length - p.s0 - 0.4)).abs() < 1e-12
        );
    }

    /// Paper (Eqs. 74–82): one vertical force ρg(V2 − h2 S2), S2 = S_t sin φ, moment
    /// ρg cos φ (V2 δ_V − h2 S2 δ_m).
    #[test]
    fn paper_model_is_the_vertical_force_of_eq_74() {
        let (p, part, e, h2) = setup(WaterPressureModel::Paper);
        let w = tmv_in_tube_water_load(&p, &part, e, 0.0, [0.0; 2], h2, [0.0; 2]);
        let rg = p.rho * p.g;
        let s2 = p.tmv_area() * e[1];
        assert_eq!(w.force[0], 0.0);
        assert!((w.force[1] - rg * (part.volume - h2 * s2)).abs() < 1e-9);
        let m = rg * e[0] * (part.volume * part.centroid - h2 * s2 * part.mouth);
        assert!((w.moment - m).abs() < 1e-9);
    }

    /// Exact: buoyancy ρgV2 up at the exited centroid and the mouth pressure ρ g h2 S_t
    /// along −e through the axis.
    #[test]
    fn exact_model_is_buoyancy_plus_mouth_pressure() {
        let (p, part, e, h2) = setup(WaterPressureModel::Exact);
        let w = tmv_in_tube_water_load(&p, &part, e, 0.0, [0.0; 2], h2, [0.0; 2]);
        let rg = p.rho * p.g;
        let fp = rg * h2 * p.tmv_area();
        assert!((w.force[0] + fp * e[0]).abs() < 1e-9);
        assert!((w.force[1] - (rg * part.volume - fp * e[1])).abs() < 1e-9);
        assert!((w.moment - part.centroid * e[0] * rg * part.volume).abs() < 1e-9);
        // Along the tube the exact model resists with the full ρ g h2 S_t; the paper's
        // model only with its sin²φ share.
        let (pp, ..) = setup(WaterPressureModel::Paper);
        let wp = tmv_in_tube_water_load(&pp, &part, e, 0.0, [0.0; 2], h2, [0.0; 2]);
        let axial = |w: &Wrench| w.force[0] * e[0] + w.force[1] * e[1];
        let expect_paper = rg * (part.volume - h2 * p.tmv_area() * e[1]) * e[1];
        assert!((axial(&wp) - expect_paper).abs() < 1e-9);
        assert!((axial(&w) - (rg * part.volume * e[1] - fp)).abs() < 1e-9);
    }

    #[test]
    fn no_water_load_above_the_surface_and_with_hydrostatics_off() {
        let (p, part, e, _) = setup(WaterPressureModel::Exact);
        let above = tmv_in_tube_water_load(&p, &part, e, 0.0, [0.0; 2], -2.0, [0.0; 2]);
        let at_zero = tmv_in_tube_water_load(&p, &part, e, 0.0, [0.0; 2], 0.0, [0.0; 2]);
        assert_eq!(above, at_zero);
        let off = Params {
            hydrostatics_enabled: false,
            ..p
        };
        let w = tmv_in_tube_water_load(&off, &part, e, 0.0, [0.0; 2], 9.0, [0.0; 2]);
        assert_eq!(w, Wrench::default());
    }
}
