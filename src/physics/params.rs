//! Plant parameters: masses, geometry, hydrodynamic coefficients, environment,
//! initial conditions and solver settings, all SI (angles in rad).
//!
//! Defaults are the k_m = 5, 10 m case of Chen et al. (2024); the bracket after each
//! field's description gives its provenance (published in the paper's Tables 2–4, or
//! assumed and calibrated to its Table 5), and `docs/physics.md` explains them.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use thiserror::Error;

use super::record::{FieldKind, FieldValue, Range};

/// An enum parameter chosen by name in JSON ("paper") or by position as the FMU's
/// Integer (0): its `NAMES` in option order, `name`/`from_name`, the record's
/// [`FieldKind::Choice`], and serde by name in human-readable formats (accepting the
/// position too) and by position in binary ones. The messages name the `field`.
macro_rules! choice_enum {
    ($ty:ident, $field:literal, [$($variant:ident = $name:literal),+ $(,)?]) => {
        impl $ty {
            /// Names, in option order.
            pub const NAMES: &'static [&'static str] = &[$($name),+];
            const VARIANTS: &'static [$ty] = &[$($ty::$variant),+];

            /// The option's name.
            pub fn name(self) -> &'static str {
                Self::NAMES[self as usize]
            }

            /// The option of a name.
            pub fn from_name(name: &str) -> Option<Self> {
                Self::NAMES.iter().position(|n| *n == name).map(|i| Self::VARIANTS[i])
            }

            /// `"a" or "b" (or 0 or 1)`, for the messages.
            fn expected() -> String {
                let names: Vec<String> = Self::NAMES.iter().map(|n| format!("\"{n}\"")).collect();
                let codes: Vec<String> = (0..Self::NAMES.len()).map(|i| i.to_string()).collect();
                format!("{} (or {})", names.join(" or "), codes.join(" or "))
            }
        }

        impl FieldValue for $ty {
            const KIND: FieldKind = FieldKind::Choice(Self::NAMES);
            fn to_f64(self) -> f64 {
                self as usize as f64
            }
            fn from_f64(v: f64) -> Option<Self> {
                let ok = v >= 0.0 && v.fract() == 0.0 && v < Self::VARIANTS.len() as f64;
                ok.then(|| Self::VARIANTS[v as usize])
            }
        }

        /// By name in human-readable formats (JSON), by position in binary ones.
        impl Serialize for $ty {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                if s.is_human_readable() {
                    s.serialize_str(self.name())
                } else {
                    s.serialize_u8(*self as u8)
                }
            }
        }

        /// Accepts the name or the option's position (the FMU's integer) in JSON.
        impl<'de> Deserialize<'de> for $ty {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                use serde::de::Error;
                if d.is_human_readable() {
                    #[derive(Deserialize)]
                    #[serde(untagged)]
                    enum Repr {
                        Name(String),
                        Index(f64),
                    }
                    match Repr::deserialize(d)? {
                        Repr::Name(n) => Self::from_name(&n).ok_or_else(|| {
                            D::Error::custom(format!(
                                "unknown {} `{n}`: expected {}",
                                $field,
                                Self::expected()
                            ))
                        }),
                        Repr::Index(i) => Self::from_f64(i).ok_or_else(|| {
                            D::Error::custom(format!("{} = {i}: expected {}", $field, Self::expected()))
                        }),
                    }
                } else {
                    let i = u8::deserialize(d)?;
                    Self::from_f64(f64::from(i))
                        .ok_or_else(|| D::Error::custom(format!("{} code {i}", $field)))
                }
            }
        }
    };
}

/// Which model of the hydrostatic load on the exited part of the TMV is used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WaterPressureModel {
    /// The paper's Eqs. 74–82: one vertical force ρ g (V2 − h2 S2), S2 = S_t sin(σ+η).
    #[default]
    Paper,
    /// Buoyancy ρ g V2 of the exited part plus the mouth pressure ρ g h2 S_t along −e.
    Exact,
}

choice_enum!(
    WaterPressureModel,
    "water_pressure_model",
    [Paper = "paper", Exact = "exact"]
);

/// What the plant does when its state leaves the validity envelope
/// ([`super::validity`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ValidityAction {
    /// Record the flag (and the FMU logs one warning per flag) and go on.
    #[default]
    Warn,
    /// End the advance that raises a flag with an error naming the flag and the time.
    Stop,
}

choice_enum!(
    ValidityAction,
    "validity_action",
    [Warn = "warn", Stop = "stop"]
);

crate::record! {
    /// All parameters of the coupled plant, SI (angles in rad). Field names are the
    /// serde keys of `resources/parameters.json` and the FMU's parameter names; each
    /// field's unit, range and meaning are declared here once ([`Params::FIELDS`]).
    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    pub struct Params {
        /// UUV mass m_u [paper Table 2].
        m_u: f64 = 5975.0, unit "kg", range Range::open_closed(0.0, 1e8);
        /// TMV mass m_t [paper Table 2].
        m_t: f64 = 1195.0, unit "kg", range Range::open_closed(0.0, 1e8);
        /// UUV pitch moment of inertia J_u about its CoM [paper Table 2].
        J_u: f64 = 9497.4, unit "kg.m2", range Range::open_closed(0.0, 1e10);
        /// TMV pitch moment of inertia J_t about its CoM [paper Table 2].
        J_t: f64 = 2050.0, unit "kg.m2", range Range::open_closed(0.0, 1e10);
        /// Tube mounting angle σ between x_B and the tube axis e; in (0, π): the tube
        /// points out of the upper hull [paper Table 4].
        sigma: f64 = 60f64.to_radians(), unit "rad", display "deg", range Range::open(0.0, std::f64::consts::PI);
        /// Tube bottom o_C in the UUV body frame B, x [assumed, calibrated to Table 5].
        x_sp: f64 = -0.38078, unit "m", range Range::closed(-1e3, 1e3);
        /// Tube bottom o_C in the UUV body frame B, y [assumed, calibrated to Table 5].
        y_sp: f64 = -0.681, unit "m", range Range::closed(-1e3, 1e3);
        /// Stowed TMV CoM distance s0 from the tube bottom along the tube axis [paper Table 4].
        s0: f64 = 0.8866, unit "m", range Range::POSITIVE;
        /// Tube length, bottom to mouth [assumed: nose flush with the mouth at s0].
        tube_length: f64 = 1.6131, unit "m", range Range::open_closed(0.0, 1e3);
        /// TMV length L_t [assumed].
        tmv_length: f64 = 1.453, unit "m", range Range::open_closed(0.0, 1e3);
        /// TMV CoM measured from its tail along its axis [assumed: mid-length].
        tmv_cg: f64 = 0.7265, unit "m", range Range::POSITIVE;
        /// TMV diameter d_t [assumed].
        tmv_diameter: f64 = 0.1131, unit "m", range Range::open_closed(0.0, 1e2);
        /// UUV hydrodynamic reference area S [paper Table 4].
        S_ref: f64 = 1.7671, unit "m2", range Range::POSITIVE;
        /// UUV hydrodynamic reference length l [paper Table 4].
        l_ref: f64 = 5.0, unit "m", range Range::POSITIVE;
        /// UUV displaced volume V_u [paper Table 4].
        V_u: f64 = 7.169, unit "m3", range Range::NON_NEGATIVE;
        /// UUV drag coefficient C_Q0 of C_Q(α) = C_Q0 + C_Qa α + C_Qa2 α²; drag opposes
        /// the motion, so ≥ 0 [calibrated].
        C_Q0: f64 = 0.07, unit "1", range Range::NON_NEGATIVE;
        /// UUV drag coefficient C_Qa (per rad) [calibrated].
        C_Qa: f64 = 0.0, unit "1/rad", range Range::closed(-1e3, 1e3);
        /// UUV drag coefficient C_Qa2 (per rad²) [calibrated].
        C_Qa2: f64 = 0.42627, unit "1/rad2", range Range::closed(-1e3, 1e3);
        /// UUV lift coefficient C_Ya of C_Y(α) = C_Ya α + C_Ya2 α² + C_Ya3 α³ [calibrated].
        C_Ya: f64 = 0.015561, unit "1/rad", range Range::closed(-1e3, 1e3);
        /// UUV lift coefficient C_Ya2 [calibrated].
        C_Ya2: f64 = 0.0, unit "1/rad2", range Range::closed(-1e3, 1e3);
        /// UUV lift coefficient C_Ya3 [calibrated].
        C_Ya3: f64 = 0.0, unit "1/rad3", range Range::closed(-1e3, 1e3);
        /// UUV pitch-moment coefficient C_M0 of C_M(α) = C_M0 + C_Ma α, nose up
        /// positive [calibrated].
        C_M0: f64 = -0.0025174, unit "1", range Range::closed(-1e3, 1e3);
        /// UUV pitch-moment coefficient C_Ma (per rad) [calibrated].
        C_Ma: f64 = 0.0462, unit "1/rad", range Range::closed(-1e3, 1e3);
        /// UUV surge added-mass derivative X_udot (SNAME, ≤ 0; 0: none, as in the paper).
        X_udot: f64 = 0.0, unit "kg", range Range::closed(-1e8, 0.0);
        /// UUV heave added-mass derivative Z_wdot, along y_B (≤ 0).
        Z_wdot: f64 = 0.0, unit "kg", range Range::closed(-1e8, 0.0);
        /// UUV pitch added-mass derivative M_qdot (≤ 0).
        M_qdot: f64 = 0.0, unit "kg.m2", range Range::closed(-1e10, 0.0);
        /// UUV heave–pitch added-mass coupling Z_qdot = M_wdot (force along y_B per unit
        /// pitch acceleration; symmetric in potential flow; 0: none, as in the paper;
        /// `hydro-fit --apply` fills it from a PMM test).
        Z_qdot: f64 = 0.0, unit "kg.m", range Range::closed(-1e9, 1e9);
        /// TMV added mass on: cross-flow strip theory on its exited length while it leaves
        /// the tube, and its free-body added mass after the exit (off: none, as in the paper).
        tmv_added_mass: bool = false;
        /// TMV cross-flow added-mass coefficient C_a of a = C_a ρ π d_t²/4 per metre
        /// [slender-body theory: 1 for a circular section; used when `tmv_added_mass`].
        tmv_Ca: f64 = 1.0, unit "1", range Range::closed(0.0, 10.0);
        /// TMV axial added-mass coefficient k₁ of ρ ∇_t [Lamb's k₁ of a prolate spheroid of
        /// the default TMV's slenderness L_t/d_t = 12.85; used when `tmv_added_mass`].
        tmv_k1: f64 = 0.013935, unit "1", range Range::closed(0.0, 1.0);
        /// TMV axial drag coefficient on its cross-section [assumed].
        C_Dt: f64 = 0.3, unit "1", range Range::closed(0.0, 1e2);
        /// TMV cross-flow drag coefficient per unit length on its diameter [assumed].
        C_Nt: f64 = 1.2, unit "1", range Range::closed(0.0, 1e2);
        /// Hydrostatic load on the exited TMV part: paper (Eqs. 74-82) or exact.
        water_pressure_model: WaterPressureModel = WaterPressureModel::Paper;
        /// Water density ρ [our analysis: ρ V_u equals the system mass at 1000].
        rho: f64 = 1000.0, unit "kg/m3", range Range::closed(0.0, 2e4);
        /// Gravitational acceleration g.
        g: f64 = 9.81, unit "m/s2", range Range::closed(0.0, 1e2);
        /// Initial depth of the UUV CoM below the free surface (y0 = −depth0) [paper §4.1].
        depth0: f64 = 10.0, unit "m", range Range::open_closed(0.0, 1.2e4);
        /// Initial UUV CoM x in the inertial frame A.
        x0: f64 = 0.0, unit "m", range Range::closed(-1e7, 1e7);
        /// Initial UUV CoM velocity x in A [paper Table 3].
        vx0: f64 = 0.8, unit "m/s", range Range::closed(-1e2, 1e2);
        /// Initial UUV CoM velocity y in A.
        vy0: f64 = 0.0, unit "m/s", range Range::closed(-1e2, 1e2);
        /// Initial UUV pitch angle η0 [paper Table 3].
        eta0: f64 = 10f64.to_radians(), unit "rad", display "deg", range Range::open(-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2);
        /// Initial UUV pitch rate.
        etad0: f64 = 0.0, unit "rad/s", display "deg/s", range Range::closed(-1e2, 1e2);
        /// Compensating tank: water CoM x_b in the UUV body frame B [assumed: at the
        /// tube bottom o_C, so the water taken in replaces the ejected TMV's weight close
        /// to where it was carried and the trim moment stays small].
        tank_x: f64 = -0.38078, unit "m", range Range::closed(-1e3, 1e3);
        /// Compensating tank: water CoM y_b in B [assumed: at the tube bottom o_C].
        tank_y: f64 = -0.681, unit "m", range Range::closed(-1e3, 1e3);
        /// Compensating tank capacity [assumed: more than the k_m = 5 TMV's 1195 kg].
        tank_capacity: f64 = 1500.0, unit "kg", range Range::closed(0.0, 1e8);
        /// Water in the compensating tank at t = 0 [assumed: empty, so the paper's
        /// Table 5 is unchanged].
        tank_m0: f64 = 0.0, unit "kg", range Range::closed(0.0, 1e8);
        /// Largest flooding or blowing rate of the compensating tank [assumed].
        q_max: f64 = 200.0, unit "kg/s", range Range::closed(0.0, 1e6);
        /// Hydrodynamic loads on (UUV polynomials, TMV drag).
        hydrodynamics_enabled: bool = true;
        /// Hydrostatic loads on (gravity, buoyancy, water pressure).
        hydrostatics_enabled: bool = true;
        /// Integrator relative tolerance (a master's fmi2SetupExperiment tolerance
        /// replaces it).
        rtol: f64 = 1e-9, unit "1", range Range::open(0.0, 0.1);
        /// Integrator absolute tolerance.
        atol: f64 = 1e-12, unit "1", range Range::closed(0.0, 1.0);
        /// Work bound of one advance (one FMU DoStep): the most right-hand-side
        /// evaluations it may take before it gives up and leaves the plant where it was
        /// (the FMU returns fmi2Discard). A bound on work, not on the clock; the whole
        /// reference scenario takes about 400.
        max_rhs_per_advance: u32 = 1_000_000, range Range::closed(100.0, 1e9);
        /// Largest |α| of the UUV's hydrodynamic polynomials: beyond it the CFD fit is
        /// extrapolated and the flag `alpha_out_of_range` is raised [paper: the CFD
        /// α-sweep that C_Q, C_Y, C_M were fitted to spans ±15°; docs/physics.md].
        alpha_fit_max: f64 = 15f64.to_radians(), unit "rad", display "deg", range Range::open_closed(0.0, std::f64::consts::PI);
        /// What the plant does when a validity flag is first raised: warn (record it,
        /// log one warning, go on) or stop (the step ends with an error naming the flag).
        validity_action: ValidityAction = ValidityAction::Warn;
    }
}

/// A parameter set that cannot describe a physical plant.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamError {
    /// A field outside its declared range.
    #[error("parameter `{field}` = {value} {requirement}")]
    OutOfRange {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        requirement: String,
    },
    /// Fields that contradict each other.
    #[error("inconsistent parameters: {0}")]
    Inconsistent(String),
    /// A parameter file that cannot be read.
    #[error("cannot read parameters: {0}")]
    Parse(String),
}

impl Params {
    /// Defaults with the masses of one of the paper's mass-ratio cases.
    pub fn for_mass_ratio(case: MassRatioCase) -> Self {
        let c = case.data();
        Self {
            m_u: c.m_u,
            m_t: c.m_t,
            J_u: c.J_u,
            J_t: c.J_t,
            ..Self::default()
        }
    }

    /// Parse a JSON object of parameters (a UTF-8 byte-order mark is skipped): absent
    /// fields take their defaults, an unknown key or a value of the wrong kind is an
    /// error naming the key, and the result is validated.
    pub fn from_json(text: &str) -> Result<Self, ParamError> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| ParamError::Parse(e.to_string()))?;
        let serde_json::Value::Object(map) = value else {
            return Err(ParamError::Parse(format!(
                "expected a JSON object of parameters by name, found {}",
                json_kind(&value)
            )));
        };
        let mut p = Self::default();
        for (key, v) in &map {
            let Some(f) = Self::field(key) else {
                return Err(ParamError::Parse(format!(
                    "unknown parameter `{key}` (known: {})",
                    Self::FIELDS
                        .iter()
                        .map(|f| f.name)
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            };
            let x = match (f.kind, v) {
                (FieldKind::Real, serde_json::Value::Number(n)) => n.as_f64(),
                (FieldKind::Switch, serde_json::Value::Bool(b)) => Some(b.to_f64()),
                (FieldKind::Choice(_) | FieldKind::Count, serde_json::Value::Number(n)) => {
                    n.as_f64()
                }
                (FieldKind::Choice(opts), serde_json::Value::String(s)) => {
                    opts.iter().position(|o| o == s).map(|i| i as f64)
                }
                _ => None,
            };
            let expected = match f.kind {
                FieldKind::Real => "a number".to_string(),
                FieldKind::Count => "a whole number".to_string(),
                FieldKind::Switch => "true or false".to_string(),
                FieldKind::Choice(opts) => format!(
                    "one of {}",
                    opts.iter()
                        .enumerate()
                        .map(|(i, o)| format!("\"{o}\" ({i})"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            };
            let Some(x) = x.filter(|x| (f.set)(&mut p, *x)) else {
                return Err(ParamError::Parse(format!(
                    "parameter `{key}`: expected {expected}, found {v}"
                )));
            };
            let _ = x;
        }
        p.validate()?;
        Ok(p)
    }

    /// The parameters as the JSON of `resources/parameters.json` (every field, in
    /// declaration order).
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).unwrap_or_default();
        s.push('\n');
        s
    }

    /// TMV cross-section area S_t = π d_t² / 4, m².
    pub fn tmv_area(&self) -> f64 {
        std::f64::consts::PI * self.tmv_diameter * self.tmv_diameter / 4.0
    }
    /// TMV volume V_t = S_t L_t (a cylinder), m³.
    pub fn tmv_volume(&self) -> f64 {
        self.tmv_area() * self.tmv_length
    }
    /// Distance b from the TMV CoM to its nose, m.
    pub fn tmv_nose(&self) -> f64 {
        self.tmv_length - self.tmv_cg
    }
    /// Slide coordinate at which the TMV tail passes the mouth (separation), m.
    pub fn s_exit(&self) -> f64 {
        self.tube_length + self.tmv_cg
    }
    /// Slide coordinate with the TMV tail on the tube bottom (the bottom stop), m.
    pub fn s_stop(&self) -> f64 {
        self.tmv_cg
    }

    /// UUV hull diameter D = 2 √(S_ref / π), m: the reference area S_ref is the hull's
    /// frontal area π D² / 4 (paper Table 4: 1.7671 m², D = 1.5 m).
    pub fn hull_diameter(&self) -> f64 {
        2.0 * (self.S_ref / std::f64::consts::PI).sqrt()
    }

    /// UUV hull half-length l_ref / 2, m: the reference length is the hull length
    /// (paper Table 4: 5 m).
    pub fn hull_half_length(&self) -> f64 {
        0.5 * self.l_ref
    }

    /// Whether the point (x, y) of the UUV body frame B lies inside the hull envelope,
    /// the rectangle |x| ≤ l_ref / 2, |y| ≤ D / 2 about the UUV CoM (the side view of a
    /// cylinder of length l_ref and diameter D centred on the CoM).
    pub fn inside_hull(&self, x: f64, y: f64) -> bool {
        let slack = 1e-9 * self.l_ref.max(1.0);
        x.abs() <= self.hull_half_length() + slack && y.abs() <= 0.5 * self.hull_diameter() + slack
    }

    /// The tube mouth o_C + tube_length (cos σ, sin σ) in B, m.
    pub fn tube_mouth(&self) -> [f64; 2] {
        let (ss, cs) = self.sigma.sin_cos();
        [
            self.x_sp + self.tube_length * cs,
            self.y_sp + self.tube_length * ss,
        ]
    }

    /// The hull envelope as text, for messages.
    fn hull_text(&self) -> String {
        format!(
            "the hull envelope |x_B| <= l_ref/2 = {:.4} m, |y_B| <= D/2 = {:.4} m (D = 2 sqrt(S_ref/pi) from `S_ref`, length `l_ref`)",
            self.hull_half_length(),
            0.5 * self.hull_diameter()
        )
    }

    /// Check every field against its declared range, then the fields against each
    /// other; the error names the offending field or relation and the reason.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.check_fields()
            .map_err(|(field, value, requirement)| ParamError::OutOfRange {
                field,
                value,
                requirement,
            })?;
        if self.tmv_cg >= self.tmv_length {
            return Err(ParamError::Inconsistent(format!(
                "`tmv_cg` = {} m must lie inside the TMV (< `tmv_length` = {} m)",
                self.tmv_cg, self.tmv_length
            )));
        }
        if self.tank_m0 > self.tank_capacity {
            return Err(ParamError::Inconsistent(format!(
                "`tank_m0` = {} kg exceeds `tank_capacity` = {} kg",
                self.tank_m0, self.tank_capacity
            )));
        }
        if self.tube_length < self.tmv_length {
            return Err(ParamError::Inconsistent(format!(
                "`tube_length` = {} m is shorter than `tmv_length` = {} m: the TMV cannot be stowed",
                self.tube_length, self.tmv_length
            )));
        }
        let (lo, hi) = (self.s_stop(), self.tube_length - self.tmv_nose());
        if self.s0 < lo - 1e-12 || self.s0 > hi + 1e-12 {
            return Err(ParamError::Inconsistent(format!(
                "`s0` = {} m puts the stowed TMV outside the tube (allowed {lo} ..= {hi} m: tail above the bottom, nose inside the mouth)",
                self.s0
            )));
        }
        // The stowed TMV's nose, in A at the initial pose: it must start under water.
        let nose = self.s0 + self.tmv_nose();
        let (se, ce) = self.eta0.sin_cos();
        let (ss, cs) = self.sigma.sin_cos();
        let (bx, by) = (self.x_sp + nose * cs, self.y_sp + nose * ss);
        let nose_y = -self.depth0 + se * bx + ce * by;
        if nose_y >= 0.0 {
            return Err(ParamError::Inconsistent(format!(
                "`depth0` = {} m puts the stowed TMV's nose {nose_y:.3} m above the free surface at the start: the plant has no free surface for the stowed vehicle",
                self.depth0
            )));
        }
        self.check_hull()?;
        self.check_masses()
    }

    /// The tube (bottom and mouth) and the tank inside the hull envelope.
    fn check_hull(&self) -> Result<(), ParamError> {
        if !self.inside_hull(self.x_sp, self.y_sp) {
            return Err(ParamError::Inconsistent(format!(
                "the tube bottom (`x_sp`, `y_sp`) = ({}, {}) m lies outside {}: the tube must be inside the UUV",
                self.x_sp,
                self.y_sp,
                self.hull_text()
            )));
        }
        let [mx, my] = self.tube_mouth();
        if !self.inside_hull(mx, my) {
            return Err(ParamError::Inconsistent(format!(
                "the tube mouth o_C + `tube_length` (cos `sigma`, sin `sigma`) = ({mx:.4}, {my:.4}) m lies outside {}: the tube must be inside the UUV, its mouth at most on the hull",
                self.hull_text()
            )));
        }
        if !self.inside_hull(self.tank_x, self.tank_y) {
            return Err(ParamError::Inconsistent(format!(
                "the compensating tank (`tank_x`, `tank_y`) = ({}, {}) m lies outside {}: the tank's water is carried inside the UUV",
                self.tank_x,
                self.tank_y,
                self.hull_text()
            )));
        }
        Ok(())
    }

    /// Masses and inertias plausible relative to each other and to the displacement.
    fn check_masses(&self) -> Result<(), ParamError> {
        if self.m_t >= self.m_u {
            return Err(ParamError::Inconsistent(format!(
                "`m_t` = {} kg is not less than `m_u` = {} kg: the TMV is a payload carried in a tube inside the UUV (the paper's k_m = m_u/m_t is 5 to 300)",
                self.m_t, self.m_u
            )));
        }
        // J = k m L²: k = 1/12 for a uniform rod, 1/4 with all the mass at its ends.
        let (lo, hi) = (INERTIA_RATIO_MIN, INERTIA_RATIO_MAX);
        for (name, j, m, l, what) in [
            ("J_u", self.J_u, self.m_u, self.l_ref, "m_u l_ref²"),
            (
                "J_t",
                self.J_t,
                self.m_t,
                self.tmv_length,
                "m_t tmv_length²",
            ),
        ] {
            let k = j / (m * l * l);
            if !(lo..=hi).contains(&k) {
                return Err(ParamError::Inconsistent(format!(
                    "`{name}` = {j} kg.m2 is {k:.3e} {what}, outside {lo:e} ..= {hi} {what}: a body's pitch inertia about its CoM is about 1/12 of m L² (a uniform rod) and at most 1/4 (all the mass at its ends); the bounds are wide, for a length that is only a reference"
                )));
            }
        }
        if self.hydrostatics_enabled && self.rho * self.g > 0.0 {
            let mass = self.m_u + self.m_t + self.tank_m0;
            let ratio = self.rho * self.V_u / mass;
            let (lo, hi) = (BUOYANCY_RATIO_MIN, BUOYANCY_RATIO_MAX);
            if !(lo..=hi).contains(&ratio) {
                return Err(ParamError::Inconsistent(format!(
                    "`V_u` = {} m3 displaces rho V_u = {:.1} kg of water against the system mass m_u + m_t + tank_m0 = {mass:.1} kg: the ratio {ratio:.3} is outside {lo} ..= {hi}; a UUV is built close to neutral buoyancy (the paper's 7169 kg against 7170 kg); with hydrostatics_enabled = false the check is skipped",
                    self.V_u,
                    self.rho * self.V_u
                )));
            }
        }
        Ok(())
    }
}

/// Bounds of J / (m L²) that [`Params::validate`] accepts for both bodies (L = l_ref for
/// the UUV, tmv_length for the TMV). Physical values lie between about 1/12 (a uniform
/// rod) and 1/4 (all the mass at the ends); the bounds are wider because the lengths
/// are reference values. The paper's cases: UUV 0.064, TMV 0.70–1.00 for the assumed
/// tmv_length (docs/physics.md).
pub const INERTIA_RATIO_MIN: f64 = 1e-3;
/// Upper bound of J / (m L²); see [`INERTIA_RATIO_MIN`].
pub const INERTIA_RATIO_MAX: f64 = 10.0;
/// Bounds of ρ V_u / (m_u + m_t + tank_m0), buoyancy over weight, that
/// [`Params::validate`] accepts with hydrostatics on: a UUV floats or sinks only a
/// little (the paper: 7169 / 7170).
pub const BUOYANCY_RATIO_MIN: f64 = 0.5;
/// Upper bound of the buoyancy ratio; see [`BUOYANCY_RATIO_MIN`].
pub const BUOYANCY_RATIO_MAX: f64 = 2.0;

fn json_kind(v: &serde_json::Value) -> &'static str {
    match v {
        serde_json::Value::Null => "null",
        serde_json::Value::Bool(_) => "a boolean",
        serde_json::Value::Number(_) => "a number",
        serde_json::Value::String(_) => "a string",
        serde_json::Value::Array(_) => "an array",
        serde_json::Value::Object(_) => "an object",
    }
}

/// The three mass-ratio cases of the paper's Table 2 (same geometry, same total mass).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MassRatioCase {
    /// k_m = 300.
    K300,
    /// k_m = 50.
    K50,
    /// k_m = 5 (the defaults).
    K5,
}

impl MassRatioCase {
    /// All three, in the paper's order.
    pub const ALL: [MassRatioCase; 3] = [Self::K300, Self::K50, Self::K5];
    /// k_m = m_u / m_t as labelled in the paper.
    pub fn label(self) -> u32 {
        match self {
            Self::K300 => 300,
            Self::K50 => 50,
            Self::K5 => 5,
        }
    }
    /// The case's row of the paper's data (masses, pulse, published trim).
    pub fn data(self) -> super::paper::MassCase {
        super::paper::data()
            .mass_case(self.label())
            .unwrap_or_else(|| unreachable!("data/paper.json holds every case of MassRatioCase"))
    }
    /// (m_u kg, m_t kg, J_u kg m², J_t kg m²) from Table 2.
    pub fn masses(self) -> (f64, f64, f64, f64) {
        let c = self.data();
        (c.m_u, c.m_t, c.J_u, c.J_t)
    }
    /// Separation pulse magnitude f, N, for t_h = 0.06 s (Table 3).
    pub fn pulse_force(self) -> f64 {
        self.data().pulse_force
    }
    /// The paper's published trim elevator moment M_δe0, N m (Table 3); not used by the
    /// model, which computes its own trim (the three published values are inconsistent).
    pub fn published_trim_moment(self) -> f64 {
        self.data().published_trim_moment
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        Params::default().validate().unwrap();
        for c in MassRatioCase::ALL {
            Params::for_mass_ratio(c).validate().unwrap();
        }
    }

    #[test]
    fn stowed_nose_is_flush_with_the_mouth() {
        let p = Params::default();
        assert!((p.s0 + p.tmv_nose() - p.tube_length).abs() < 1e-12);
    }

    #[test]
    fn json_is_an_object_by_name_with_clear_messages() {
        let err = |t: &str| Params::from_json(t).unwrap_err().to_string();
        assert!(
            err("[1, 2, 3]").contains("expected a JSON object"),
            "{}",
            err("[1,2,3]")
        );
        assert!(err(r#"{"m_uu": 1}"#).contains("unknown parameter `m_uu`"));
        assert!(err(r#"{"m_u": "heavy"}"#).contains("parameter `m_u`: expected a number"));
        assert!(err(r#"{"m_u": -1}"#).contains("`m_u` = -1 must be"));
        assert!(err(r#"{"water_pressure_model": 2}"#).contains("water_pressure_model"));
        assert!(err(r#"{"hydrostatics_enabled": 1}"#).contains("true or false"));
        let by_index = Params::from_json(r#"{"water_pressure_model": 1}"#).unwrap();
        let by_name = Params::from_json("\u{feff}{\"water_pressure_model\": \"exact\"}").unwrap();
        assert_eq!(by_index.water_pressure_model, WaterPressureModel::Exact);
        assert_eq!(by_index, by_name);
        let round = Params::from_json(&Params::default().to_json()).unwrap();
        assert_eq!(round, Params::default());
    }

    #[test]
    fn the_stowed_tmv_must_start_under_water() {
        let shallow = Params {
            depth0: 0.05,
            ..Params::default()
        };
        let e = shallow.validate().unwrap_err().to_string();
        assert!(
            e.contains("depth0") && e.contains("above the free surface"),
            "{e}"
        );
        let deep_enough = Params {
            depth0: 2.0,
            ..Params::default()
        };
        deep_enough.validate().unwrap();
    }

    #[test]
    fn binary_round_trip_keeps_every_field() {
        let p = Params {
            water_pressure_model: WaterPressureModel::Exact,
            ..Params::default()
        };
        let b = bincode::serialize(&p).unwrap();
        assert_eq!(bincode::deserialize::<Params>(&b).unwrap(), p);
    }

    #[test]
    fn every_field_has_a_description_and_a_range_holding_its_default() {
        let p = Params::default();
        for f in Params::FIELDS {
            assert!(!f.description.trim().is_empty(), "{}", f.name);
            f.check((f.get)(&p))
                .unwrap_or_else(|e| panic!("{}: {e}", f.name));
        }
    }
    fn rejection(p: Params) -> String {
        p.validate().unwrap_err().to_string()
    }

    #[test]
    fn the_hull_envelope_comes_from_s_ref_and_l_ref() {
        let p = Params::default();
        assert!(
            (p.hull_diameter() - 1.5).abs() < 1e-4,
            "{}",
            p.hull_diameter()
        );
        assert_eq!(p.hull_half_length(), 2.5);
        let [mx, my] = p.tube_mouth();
        assert!(
            (mx - 0.42577).abs() < 1e-4 && (my - 0.71598).abs() < 1e-4,
            "{mx} {my}"
        );
        assert!(p.inside_hull(mx, my) && p.inside_hull(p.x_sp, p.y_sp));
    }

    #[test]
    fn the_tube_bottom_must_be_inside_the_hull() {
        let e = rejection(Params {
            y_sp: -0.9,
            ..Params::default()
        });
        assert!(
            e.contains("tube bottom") && e.contains("y_sp") && e.contains("hull envelope"),
            "{e}"
        );
        let e = rejection(Params {
            x_sp: -2.7,
            ..Params::default()
        });
        assert!(e.contains("tube bottom"), "{e}");
    }

    #[test]
    fn the_tube_mouth_must_be_inside_the_hull() {
        // σ = 80°: the mouth at y_B = −0.681 + 1.6131 sin 80° = 0.908 m > D/2 = 0.75 m.
        let e = rejection(Params {
            sigma: 80f64.to_radians(),
            ..Params::default()
        });
        assert!(e.contains("tube mouth") && e.contains("sigma"), "{e}");
        // A smaller hull (S_ref for D = 1.4 m) no longer holds the default tube.
        let e = rejection(Params {
            S_ref: std::f64::consts::PI * 1.4 * 1.4 / 4.0,
            ..Params::default()
        });
        assert!(e.contains("tube mouth") && e.contains("S_ref"), "{e}");
    }

    #[test]
    fn the_tank_must_be_inside_the_hull() {
        let e = rejection(Params {
            tank_y: 1.0,
            ..Params::default()
        });
        assert!(e.contains("tank_x") && e.contains("hull envelope"), "{e}");
        let e = rejection(Params {
            tank_x: 3.0,
            ..Params::default()
        });
        assert!(e.contains("compensating tank"), "{e}");
    }

    #[test]
    fn the_tmv_must_be_lighter_than_the_uuv() {
        let e = rejection(Params {
            m_t: 6000.0,
            ..Params::default()
        });
        assert!(e.contains("`m_t`") && e.contains("payload"), "{e}");
    }

    #[test]
    fn inertias_must_be_plausible_for_the_masses_and_lengths() {
        for (j_u, j_t, name) in [
            (1e7, 2050.0, "J_u"),
            (100.0, 2050.0, "J_u"),
            (9497.4, 1e6, "J_t"),
            (9497.4, 1.0, "J_t"),
        ] {
            let e = rejection(Params {
                J_u: j_u,
                J_t: j_t,
                ..Params::default()
            });
            assert!(
                e.contains(&format!("`{name}`")) && e.contains("pitch inertia"),
                "{e}"
            );
        }
    }

    #[test]
    fn the_displacement_must_be_close_to_neutral_buoyancy() {
        // Issue #11 case 5: V_u = 0 is an error at initialization naming the cause.
        let e = rejection(Params {
            V_u: 0.0,
            ..Params::default()
        });
        assert!(e.contains("`V_u`") && e.contains("neutral buoyancy"), "{e}");
        let e = rejection(Params {
            V_u: 20.0,
            ..Params::default()
        });
        assert!(e.contains("`V_u`"), "{e}");
        // Without hydrostatics the displacement plays no part.
        Params {
            V_u: 0.0,
            hydrostatics_enabled: false,
            ..Params::default()
        }
        .validate()
        .unwrap();
    }

    /// Every mass case of data/paper.json passes the cross-checks at every depth the
    /// studies in studies/*.toml sample (they vary depth0, eta0, vx0 and the pulse only).
    #[test]
    fn every_paper_case_and_study_range_passes_the_cross_checks() {
        for c in MassRatioCase::ALL {
            for depth0 in [2.0, 5.0, 10.0, 30.0, 40.0, 60.0] {
                for eta0 in [0.05f64, 0.1745, 0.3] {
                    Params {
                        depth0,
                        eta0,
                        ..Params::for_mass_ratio(c)
                    }
                    .validate()
                    .unwrap_or_else(|e| panic!("k_m {} at {depth0} m: {e}", c.label()));
                }
            }
            // With a full compensating tank, too.
            Params {
                tank_m0: 1500.0,
                ..Params::for_mass_ratio(c)
            }
            .validate()
            .unwrap();
        }
    }

    #[test]
    fn validity_action_is_a_choice_by_name_or_index() {
        let by_index = Params::from_json(r#"{"validity_action": 1}"#).unwrap();
        let by_name = Params::from_json(r#"{"validity_action": "stop"}"#).unwrap();
        assert_eq!(by_index.validity_action, ValidityAction::Stop);
        assert_eq!(by_index, by_name);
        let e = Params::from_json(r#"{"validity_action": 2}"#)
            .unwrap_err()
            .to_string();
        assert!(e.contains("validity_action"), "{e}");
        let b = bincode::serialize(&by_name).unwrap();
        assert_eq!(bincode::deserialize::<Params>(&b).unwrap(), by_name);
    }
}
