//! Plant parameters: masses, geometry, hydrodynamic coefficients, environment,
//! initial conditions and solver settings, all SI (angles in rad).
//!
//! Defaults are the k_m = 5, 10 m case of Chen et al. (2024), see `docs/physics.md`
//! and `shared/design.md` §5 for the provenance of every number: published in the
//! paper's Tables 2–4, or assumed and calibrated to its Table 5.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Which model of the hydrostatic load on the exited part of the TMV is used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum WaterPressureModel {
    /// The paper's Eqs. 74–82: one vertical force ρ g (V2 − h2 S2), S2 = S_t sin(σ+η).
    #[default]
    Paper,
    /// Buoyancy ρ g V2 of the exited part plus the mouth pressure ρ g h2 S_t along −e.
    Exact,
}

impl WaterPressureModel {
    /// The integer code used by the FMU parameter `water_pressure_model`.
    pub fn code(self) -> i32 {
        match self {
            Self::Paper => 0,
            Self::Exact => 1,
        }
    }
    /// Inverse of [`code`](Self::code).
    pub fn from_code(code: i32) -> Option<Self> {
        match code {
            0 => Some(Self::Paper),
            1 => Some(Self::Exact),
            _ => None,
        }
    }
}

/// All parameters of the coupled plant. Field names are the FMU's parameter names.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Params {
    /// UUV mass, kg.
    pub m_u: f64,
    /// TMV mass, kg.
    pub m_t: f64,
    /// UUV pitch moment of inertia about its CoM, kg m².
    pub J_u: f64,
    /// TMV pitch moment of inertia about its CoM, kg m².
    pub J_t: f64,
    /// Tube mounting angle σ between x_B and the tube axis e, rad.
    pub sigma: f64,
    /// Tube bottom o_C in the B frame, x component, m.
    pub x_sp: f64,
    /// Tube bottom o_C in the B frame, y component, m.
    pub y_sp: f64,
    /// Stowed slide coordinate s0 (TMV CoM from o_C along e), m.
    pub s0: f64,
    /// Tube length from bottom to mouth, m.
    pub tube_length: f64,
    /// TMV length, m.
    pub tmv_length: f64,
    /// TMV CoM measured from its tail along its axis, m.
    pub tmv_cg: f64,
    /// TMV diameter, m.
    pub tmv_diameter: f64,
    /// UUV hydrodynamic reference area S, m².
    pub S_ref: f64,
    /// UUV hydrodynamic reference length l, m.
    pub l_ref: f64,
    /// UUV displaced volume V_u, m³.
    pub V_u: f64,
    /// Drag coefficient C_Q(α) = C_Q0 + C_Qa α + C_Qa2 α².
    pub C_Q0: f64,
    pub C_Qa: f64,
    pub C_Qa2: f64,
    /// Lift coefficient C_Y(α) = C_Ya α + C_Ya2 α² + C_Ya3 α³.
    pub C_Ya: f64,
    pub C_Ya2: f64,
    pub C_Ya3: f64,
    /// Pitch-moment coefficient C_M(α) = C_M0 + C_Ma α (positive nose up).
    pub C_M0: f64,
    pub C_Ma: f64,
    /// UUV added-mass derivatives (SNAME, dimensional): surge X_u̇ [kg], heave Z_ẇ [kg]
    /// (along y_B), pitch M_q̇ [kg m²]; ≤ 0. Zero by default: the paper has no added mass.
    pub X_udot: f64,
    pub Z_wdot: f64,
    pub M_qdot: f64,
    /// TMV axial drag coefficient on its cross-section S_t.
    pub C_Dt: f64,
    /// TMV cross-flow drag coefficient per unit length on its diameter d_t.
    pub C_Nt: f64,
    /// Model of the hydrostatic load on the exited part of the TMV.
    pub water_pressure_model: WaterPressureModel,
    /// Water density, kg/m³.
    pub rho: f64,
    /// Gravitational acceleration, m/s².
    pub g: f64,
    /// Initial depth of the UUV CoM below the free surface, m (y0 = −depth0).
    pub depth0: f64,
    /// Initial UUV CoM x in A, m.
    pub x0: f64,
    /// Initial UUV velocity in A, m/s.
    pub vx0: f64,
    pub vy0: f64,
    /// Initial pitch angle η0, rad, and pitch rate, rad/s.
    pub eta0: f64,
    pub etad0: f64,
    /// Switch for hydrodynamic loads (UUV polynomials, TMV drag).
    pub hydrodynamics_enabled: bool,
    /// Switch for hydrostatic loads (gravity, buoyancy, water pressure).
    pub hydrostatics_enabled: bool,
    /// Integrator relative and absolute tolerances.
    pub rtol: f64,
    pub atol: f64,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            m_u: 5975.0,
            m_t: 1195.0,
            J_u: 9497.4,
            J_t: 2050.0,
            sigma: 60f64.to_radians(),
            x_sp: -0.38078,
            y_sp: -0.681,
            s0: 0.8866,
            tube_length: 1.6131,
            tmv_length: 1.453,
            tmv_cg: 0.7265,
            tmv_diameter: 0.1131,
            S_ref: 1.7671,
            l_ref: 5.0,
            V_u: 7.169,
            C_Q0: 0.07,
            C_Qa: 0.0,
            C_Qa2: 0.42627,
            C_Ya: 0.015561,
            C_Ya2: 0.0,
            C_Ya3: 0.0,
            C_M0: -0.0025174,
            C_Ma: 0.0462,
            X_udot: 0.0,
            Z_wdot: 0.0,
            M_qdot: 0.0,
            C_Dt: 0.3,
            C_Nt: 1.2,
            water_pressure_model: WaterPressureModel::Paper,
            rho: 1000.0,
            g: 9.81,
            depth0: 10.0,
            x0: 0.0,
            vx0: 0.8,
            vy0: 0.0,
            eta0: 10f64.to_radians(),
            etad0: 0.0,
            hydrodynamics_enabled: true,
            hydrostatics_enabled: true,
            rtol: 1e-9,
            atol: 1e-12,
        }
    }
}

/// A parameter set that cannot describe a physical plant.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamError {
    #[error("parameter `{field}` = {value} is not a finite number")]
    NotFinite { field: &'static str, value: f64 },
    #[error("parameter `{field}` = {value} must be {requirement}")]
    OutOfRange {
        field: &'static str,
        value: f64,
        requirement: &'static str,
    },
    #[error("inconsistent geometry: {0}")]
    Geometry(String),
    #[error("cannot read parameters: {0}")]
    Parse(String),
}

/// The three mass-ratio cases of the paper's Table 2 (same geometry, same total mass).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MassRatioCase {
    K300,
    K50,
    K5,
}

impl MassRatioCase {
    pub const ALL: [MassRatioCase; 3] = [Self::K300, Self::K50, Self::K5];
    /// k_m = m_u / m_t as labelled in the paper.
    pub fn label(self) -> u32 {
        match self {
            Self::K300 => 300,
            Self::K50 => 50,
            Self::K5 => 5,
        }
    }
    /// (m_u kg, m_t kg, J_u kg m², J_t kg m²) from Table 2.
    pub fn masses(self) -> (f64, f64, f64, f64) {
        match self {
            Self::K300 => (7146.2, 23.8, 11359.0, 35.07),
            Self::K50 => (7029.0, 140.0, 10174.0, 294.73),
            Self::K5 => (5975.0, 1195.0, 9497.4, 2050.0),
        }
    }
    /// Separation pulse magnitude f, N, for t_h = 0.06 s (Table 3).
    pub fn pulse_force(self) -> f64 {
        match self {
            Self::K300 => 5683.0,
            Self::K50 => 21855.0,
            Self::K5 => 145600.0,
        }
    }
    /// The paper's published trim elevator moment M_δe0, N m (Table 3); not used by the
    /// model, which computes its own trim (the three published values are inconsistent).
    pub fn published_trim_moment(self) -> f64 {
        match self {
            Self::K300 => -37.6007,
            Self::K50 => 84.5602,
            Self::K5 => 525.7601,
        }
    }
}

impl Params {
    /// Defaults with the masses of one of the paper's mass-ratio cases.
    pub fn for_mass_ratio(case: MassRatioCase) -> Self {
        let (m_u, m_t, j_u, j_t) = case.masses();
        Self {
            m_u,
            m_t,
            J_u: j_u,
            J_t: j_t,
            ..Self::default()
        }
    }

    /// Parse a JSON object; absent fields take their defaults, unknown fields are
    /// rejected, and the result is validated.
    pub fn from_json(text: &str) -> Result<Self, ParamError> {
        let p: Params = serde_json::from_str(text).map_err(|e| ParamError::Parse(e.to_string()))?;
        p.validate()?;
        Ok(p)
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

    /// Check every field; the error names the first offending field.
    pub fn validate(&self) -> Result<(), ParamError> {
        let all: [(&'static str, f64); 40] = [
            ("m_u", self.m_u),
            ("m_t", self.m_t),
            ("J_u", self.J_u),
            ("J_t", self.J_t),
            ("sigma", self.sigma),
            ("x_sp", self.x_sp),
            ("y_sp", self.y_sp),
            ("s0", self.s0),
            ("tube_length", self.tube_length),
            ("tmv_length", self.tmv_length),
            ("tmv_cg", self.tmv_cg),
            ("tmv_diameter", self.tmv_diameter),
            ("S_ref", self.S_ref),
            ("l_ref", self.l_ref),
            ("V_u", self.V_u),
            ("C_Q0", self.C_Q0),
            ("C_Qa", self.C_Qa),
            ("C_Qa2", self.C_Qa2),
            ("C_Ya", self.C_Ya),
            ("C_Ya2", self.C_Ya2),
            ("C_Ya3", self.C_Ya3),
            ("C_M0", self.C_M0),
            ("C_Ma", self.C_Ma),
            ("X_udot", self.X_udot),
            ("Z_wdot", self.Z_wdot),
            ("M_qdot", self.M_qdot),
            ("C_Dt", self.C_Dt),
            ("C_Nt", self.C_Nt),
            ("rho", self.rho),
            ("g", self.g),
            ("depth0", self.depth0),
            ("x0", self.x0),
            ("vx0", self.vx0),
            ("vy0", self.vy0),
            ("eta0", self.eta0),
            ("etad0", self.etad0),
            ("rtol", self.rtol),
            ("atol", self.atol),
            ("tmv_area", self.tmv_area()),
            ("tmv_volume", self.tmv_volume()),
        ];
        for (field, value) in all {
            if !value.is_finite() {
                return Err(ParamError::NotFinite { field, value });
            }
        }
        let positive: [(&'static str, f64); 10] = [
            ("m_u", self.m_u),
            ("m_t", self.m_t),
            ("J_u", self.J_u),
            ("J_t", self.J_t),
            ("tube_length", self.tube_length),
            ("tmv_length", self.tmv_length),
            ("tmv_diameter", self.tmv_diameter),
            ("S_ref", self.S_ref),
            ("l_ref", self.l_ref),
            ("rtol", self.rtol),
        ];
        for (field, value) in positive {
            if value <= 0.0 {
                return Err(ParamError::OutOfRange {
                    field,
                    value,
                    requirement: "> 0",
                });
            }
        }
        let non_negative: [(&'static str, f64); 6] = [
            ("V_u", self.V_u),
            ("C_Dt", self.C_Dt),
            ("C_Nt", self.C_Nt),
            ("rho", self.rho),
            ("g", self.g),
            ("atol", self.atol),
        ];
        for (field, value) in non_negative {
            if value < 0.0 {
                return Err(ParamError::OutOfRange {
                    field,
                    value,
                    requirement: ">= 0",
                });
            }
        }
        for (field, value) in [
            ("X_udot", self.X_udot),
            ("Z_wdot", self.Z_wdot),
            ("M_qdot", self.M_qdot),
        ] {
            if value > 0.0 {
                return Err(ParamError::OutOfRange {
                    field,
                    value,
                    requirement: "<= 0 (a positive derivative is a negative added mass)",
                });
            }
        }
        if !(self.sigma > 0.0 && self.sigma < std::f64::consts::PI) {
            return Err(ParamError::OutOfRange {
                field: "sigma",
                value: self.sigma,
                requirement: "in (0, π) rad: the tube must point out of the upper hull",
            });
        }
        if self.rtol >= 0.1 {
            return Err(ParamError::OutOfRange {
                field: "rtol",
                value: self.rtol,
                requirement: "< 0.1",
            });
        }
        if !(self.tmv_cg > 0.0 && self.tmv_cg < self.tmv_length) {
            return Err(ParamError::OutOfRange {
                field: "tmv_cg",
                value: self.tmv_cg,
                requirement: "strictly between 0 and tmv_length",
            });
        }
        if self.tube_length < self.tmv_length {
            return Err(ParamError::Geometry(format!(
                "`tube_length` = {} m is shorter than `tmv_length` = {} m: the TMV cannot be stowed",
                self.tube_length, self.tmv_length
            )));
        }
        let (lo, hi) = (self.s_stop(), self.tube_length - self.tmv_nose());
        if self.s0 < lo - 1e-12 || self.s0 > hi + 1e-12 {
            return Err(ParamError::Geometry(format!(
                "`s0` = {} m puts the stowed TMV outside the tube (allowed {lo} ..= {hi} m: tail above the bottom, nose inside the mouth)",
                self.s0
            )));
        }
        if self.depth0 <= 0.0 {
            return Err(ParamError::OutOfRange {
                field: "depth0",
                value: self.depth0,
                requirement: "> 0 (the UUV starts below the free surface)",
            });
        }
        Ok(())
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
}
