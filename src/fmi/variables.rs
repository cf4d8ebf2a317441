//! The variable table: the one source of truth for every FMU variable. The FMI layer
//! reads and writes through it, and `modelDescription.xml` is generated from it.
//!
//! The value reference of a variable is its index in [`VARIABLES`].

use crate::physics::{Inputs, Outputs, Params, WaterPressureModel};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Discrete,
    Continuous,
}

/// The trim of the stowed plant, computed from the parameters (calculated parameters).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Calculated {
    pub T_trim: f64,
    pub M_elev_trim: f64,
    pub trim_residual: f64,
    pub eta_trim: f64,
}

/// How a variable is read and written. Integer and Boolean values travel as f64.
#[derive(Clone, Copy)]
pub enum Access {
    Param {
        get: fn(&Params) -> f64,
        set: fn(&mut Params, f64) -> Result<(), &'static str>,
    },
    Input {
        get: fn(&Inputs) -> f64,
        set: fn(&mut Inputs, f64),
    },
    Output(fn(&Outputs) -> f64),
    Calculated(fn(&Calculated) -> f64),
}

#[derive(Clone, Copy)]
pub struct Variable {
    pub name: &'static str,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub unit: &'static str,
    pub display_unit: &'static str,
    pub description: &'static str,
    pub access: Access,
}

impl Variable {
    /// Start value written to the model description (parameters and inputs only).
    pub fn start(&self) -> Option<f64> {
        match self.access {
            Access::Param { get, .. } => Some(get(&Params::default())),
            Access::Input { get, .. } => Some(get(&Inputs::default())),
            _ => None,
        }
    }
}

macro_rules! real_param {
    ($name:ident, $unit:expr, $disp:expr, $desc:expr) => {
        Variable {
            name: stringify!($name),
            ty: VarType::Real,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            unit: $unit,
            display_unit: $disp,
            description: $desc,
            access: Access::Param {
                get: |p| p.$name,
                set: |p, v| {
                    p.$name = v;
                    Ok(())
                },
            },
        }
    };
}

macro_rules! bool_param {
    ($name:ident, $desc:expr) => {
        Variable {
            name: stringify!($name),
            ty: VarType::Boolean,
            causality: Causality::Parameter,
            variability: Variability::Fixed,
            unit: "",
            display_unit: "",
            description: $desc,
            access: Access::Param {
                get: |p| if p.$name { 1.0 } else { 0.0 },
                set: |p, v| {
                    p.$name = v != 0.0;
                    Ok(())
                },
            },
        }
    };
}

macro_rules! input {
    ($name:ident, $unit:expr, $desc:expr) => {
        Variable {
            name: stringify!($name),
            ty: VarType::Real,
            causality: Causality::Input,
            variability: Variability::Continuous,
            unit: $unit,
            display_unit: "",
            description: $desc,
            access: Access::Input {
                get: |u| u.$name,
                set: |u, v| u.$name = v,
            },
        }
    };
}

macro_rules! output {
    ($name:ident, $ty:expr, $var:expr, $unit:expr, $disp:expr, $desc:expr) => {
        Variable {
            name: stringify!($name),
            ty: $ty,
            causality: Causality::Output,
            variability: $var,
            unit: $unit,
            display_unit: $disp,
            description: $desc,
            access: Access::Output(|o| o.$name as f64),
        }
    };
    ($name:ident, $unit:expr, $disp:expr, $desc:expr) => {
        output!(
            $name,
            VarType::Real,
            Variability::Continuous,
            $unit,
            $disp,
            $desc
        )
    };
}

macro_rules! metric {
    ($name:ident, $unit:expr, $disp:expr, $desc:expr) => {
        output!(
            $name,
            VarType::Real,
            Variability::Discrete,
            $unit,
            $disp,
            $desc
        )
    };
}

macro_rules! calculated {
    ($name:ident, $unit:expr, $disp:expr, $desc:expr) => {
        Variable {
            name: stringify!($name),
            ty: VarType::Real,
            causality: Causality::CalculatedParameter,
            variability: Variability::Fixed,
            unit: $unit,
            display_unit: $disp,
            description: $desc,
            access: Access::Calculated(|c| c.$name),
        }
    };
}

/// Every variable of the FMU, in value-reference order.
pub static VARIABLES: &[Variable] = &[
    // Parameters (design.md §5–§6).
    real_param!(m_u, "kg", "", "UUV mass"),
    real_param!(m_t, "kg", "", "TMV mass"),
    real_param!(J_u, "kg.m2", "", "UUV pitch moment of inertia about its CoM"),
    real_param!(J_t, "kg.m2", "", "TMV pitch moment of inertia about its CoM"),
    real_param!(sigma, "rad", "deg", "Tube mounting angle between x_B and the tube axis"),
    real_param!(x_sp, "m", "", "Tube bottom o_C in the UUV body frame B, x"),
    real_param!(y_sp, "m", "", "Tube bottom o_C in the UUV body frame B, y"),
    real_param!(s0, "m", "", "Stowed TMV CoM distance from the tube bottom along the axis"),
    real_param!(tube_length, "m", "", "Tube length, bottom to mouth"),
    real_param!(tmv_length, "m", "", "TMV length"),
    real_param!(tmv_cg, "m", "", "TMV CoM measured from its tail"),
    real_param!(tmv_diameter, "m", "", "TMV diameter"),
    real_param!(S_ref, "m2", "", "UUV hydrodynamic reference area S"),
    real_param!(l_ref, "m", "", "UUV hydrodynamic reference length l"),
    real_param!(V_u, "m3", "", "UUV displaced volume"),
    real_param!(C_Q0, "1", "", "UUV drag coefficient C_Q0"),
    real_param!(C_Qa, "1/rad", "", "UUV drag coefficient C_Qalpha"),
    real_param!(C_Qa2, "1/rad2", "", "UUV drag coefficient C_Qalpha2"),
    real_param!(C_Ya, "1/rad", "", "UUV lift coefficient C_Yalpha"),
    real_param!(C_Ya2, "1/rad2", "", "UUV lift coefficient C_Yalpha2"),
    real_param!(C_Ya3, "1/rad3", "", "UUV lift coefficient C_Yalpha3"),
    real_param!(C_M0, "1", "", "UUV pitch-moment coefficient C_M0 (nose up positive)"),
    real_param!(C_Ma, "1/rad", "", "UUV pitch-moment coefficient C_Malpha"),
    real_param!(X_udot, "kg", "", "UUV surge added-mass derivative X_udot (<= 0; 0: none, as in the paper)"),
    real_param!(Z_wdot, "kg", "", "UUV heave added-mass derivative Z_wdot, along y_B (<= 0)"),
    real_param!(M_qdot, "kg.m2", "", "UUV pitch added-mass derivative M_qdot (<= 0)"),
    real_param!(C_Dt, "1", "", "TMV axial drag coefficient on its cross-section"),
    real_param!(C_Nt, "1", "", "TMV cross-flow drag coefficient per unit length on its diameter"),
    Variable {
        name: "water_pressure_model",
        ty: VarType::Integer,
        causality: Causality::Parameter,
        variability: Variability::Fixed,
        unit: "",
        display_unit: "",
        description: "Hydrostatic load on the exited TMV part: 0 paper (Eqs. 74-82), 1 exact",
        access: Access::Param {
            get: |p| p.water_pressure_model.code() as f64,
            set: |p, v| match WaterPressureModel::from_code(v as i32) {
                Some(m) if v == (v as i32) as f64 => {
                    p.water_pressure_model = m;
                    Ok(())
                }
                _ => Err("must be 0 (paper) or 1 (exact)"),
            },
        },
    },
    real_param!(rho, "kg/m3", "", "Water density"),
    real_param!(g, "m/s2", "", "Gravitational acceleration"),
    real_param!(depth0, "m", "", "Initial depth of the UUV CoM"),
    real_param!(x0, "m", "", "Initial UUV CoM x in the inertial frame A"),
    real_param!(vx0, "m/s", "", "Initial UUV velocity x in A"),
    real_param!(vy0, "m/s", "", "Initial UUV velocity y in A"),
    real_param!(eta0, "rad", "deg", "Initial UUV pitch angle"),
    real_param!(etad0, "rad/s", "deg/s", "Initial UUV pitch rate"),
    bool_param!(hydrodynamics_enabled, "Hydrodynamic loads on (UUV polynomials, TMV drag)"),
    bool_param!(hydrostatics_enabled, "Hydrostatic loads on (gravity, buoyancy, water pressure)"),
    real_param!(rtol, "1", "", "Integrator relative tolerance"),
    real_param!(atol, "1", "", "Integrator absolute tolerance"),
    // Inputs.
    input!(f_sep, "N", "Separation force on the TMV along the tube axis (reaction on the UUV); the latch releases when it first turns positive"),
    input!(M_elev, "N.m", "Elevator pitch moment on the UUV (nose up positive)"),
    input!(T_thrust, "N", "Thrust along the UUV x_B axis through its CoM"),
    input!(current_x, "m/s", "Water current velocity x in A"),
    input!(current_y, "m/s", "Water current velocity y in A"),
    // Outputs: states.
    output!(x_u, "m", "", "UUV CoM x in A"),
    output!(y_u, "m", "", "UUV CoM y in A (up positive; depth = -y_u)"),
    output!(eta, "rad", "deg", "UUV pitch angle"),
    output!(vx_u, "m/s", "", "UUV CoM velocity x in A"),
    output!(vy_u, "m/s", "", "UUV CoM velocity y in A"),
    output!(etad, "rad/s", "deg/s", "UUV pitch rate"),
    output!(alpha, "rad", "deg", "UUV angle of attack"),
    output!(theta, "rad", "deg", "UUV trajectory angle"),
    output!(s, "m", "", "TMV CoM distance from the tube bottom along the tube axis"),
    output!(sd, "m/s", "", "Rate of s"),
    output!(x_t, "m", "", "TMV CoM x in A"),
    output!(y_t, "m", "", "TMV CoM y in A"),
    output!(vx_t, "m/s", "", "TMV CoM velocity x in A"),
    output!(vy_t, "m/s", "", "TMV CoM velocity y in A"),
    output!(pitch_t, "rad", "deg", "TMV axis angle in A"),
    output!(pitchd_t, "rad/s", "deg/s", "TMV pitch rate"),
    // Outputs: hydraulic loads.
    output!(Fu_xB, "N", "", "UUV hydraulic force (hydrodynamics + buoyancy), x_B"),
    output!(Fu_yB, "N", "", "UUV hydraulic force (hydrodynamics + buoyancy), y_B"),
    output!(Mu, "N.m", "", "UUV hydrodynamic pitch moment about its CoM"),
    output!(Ft_xB, "N", "", "TMV hydraulic force (water pressure + hydrodynamics), x_B"),
    output!(Ft_yB, "N", "", "TMV hydraulic force, y_B"),
    output!(Ft_xC, "N", "", "TMV hydraulic force, x_C (along the tube axis)"),
    output!(Ft_yC, "N", "", "TMV hydraulic force, y_C"),
    output!(Mt, "N.m", "", "TMV hydraulic moment about its CoM"),
    // Outputs: phase and separation metrics.
    output!(phase, VarType::Integer, Variability::Discrete, "", "", "0 stowed, 1 in tube, 2 separated"),
    metric!(t_release, "s", "", "Time the latch released (NaN before)"),
    metric!(t_exit, "s", "", "Time the TMV tail passed the mouth (NaN before)"),
    metric!(t_L, "s", "", "Separation duration t_exit - t_release"),
    metric!(d_eta, "rad", "deg", "UUV pitch change from release to exit"),
    metric!(v_s, "m/s", "", "Slide rate s-dot at exit (the paper's v_s)"),
    metric!(v_s_abs, "m/s", "", "TMV absolute speed at exit"),
    metric!(J_h, "N.s", "", "Separation impulse: integral of f_sep while the TMV is in the tube"),
    metric!(t_broach, "s", "", "Time the free TMV CoM reached the surface (NaN before)"),
    metric!(vx_t_broach, "m/s", "", "TMV velocity x at broach"),
    metric!(vy_t_broach, "m/s", "", "TMV velocity y at broach"),
    // Calculated parameters.
    calculated!(T_trim, "N", "", "Trim thrust at eta0, vx0 with the TMV stowed"),
    calculated!(M_elev_trim, "N.m", "", "Trim elevator moment at eta0, vx0 with the TMV stowed"),
    calculated!(trim_residual, "N", "", "Vertical force left over at the trim at eta0"),
    calculated!(eta_trim, "rad", "deg", "Pitch angle of the full trim (vertical residual zero)"),
];

/// Look a variable up by value reference.
pub fn by_vr(vr: u32) -> Option<&'static Variable> {
    VARIABLES.get(vr as usize)
}

/// Look a variable up by name.
pub fn by_name(name: &str) -> Option<(u32, &'static Variable)> {
    VARIABLES
        .iter()
        .enumerate()
        .find(|(_, v)| v.name == name)
        .map(|(i, v)| (i as u32, v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_design_names_present() {
        let mut names: Vec<_> = VARIABLES.iter().map(|v| v.name).collect();
        names.sort();
        let n = names.len();
        names.dedup();
        assert_eq!(n, names.len());
        for required in [
            "f_sep",
            "M_elev",
            "T_thrust",
            "current_x",
            "current_y",
            "x_u",
            "eta",
            "s",
            "sd",
            "Fu_xB",
            "Ft_xC",
            "Mt",
            "phase",
            "t_L",
            "d_eta",
            "v_s",
            "v_s_abs",
            "J_h",
            "t_broach",
            "T_trim",
            "M_elev_trim",
            "trim_residual",
            "eta_trim",
            "water_pressure_model",
        ] {
            assert!(by_name(required).is_some(), "{required}");
        }
    }

    #[test]
    fn parameter_setters_round_trip() {
        for v in VARIABLES {
            if let Access::Param { get, set } = v.access {
                let mut p = Params::default();
                let x = get(&p);
                assert_eq!(set(&mut p, x), Ok(()), "{}", v.name);
                assert_eq!(get(&p), x, "{}", v.name);
            }
        }
    }
}
