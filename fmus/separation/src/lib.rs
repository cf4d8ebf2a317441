//! The `UuvTmvSeparation` FMU: the `uuv-tmv` plant adapted to the `fmi-export`
//! layer. This file is the only place where the plant meets FMI: it maps the plant's
//! parameter and input records, its report and its trim onto FMU variables with
//! stable value references, and its life cycle onto the layer's [`Model`] hooks.
//!
//! Value references are part of the public interface — system structures (SSP, OSP)
//! and masters' scripts refer to them — so each is written here next to its name and
//! never renumbered; new variables get new numbers. The pinned copy in
//! `tests/pinned_value_references.txt` holds them.

use std::cell::OnceCell;
use std::path::Path;

use fmi_export::{
    record_variables, Causality, DefaultExperiment, Experiment, InstantiateContext, Logger, Model,
    ModelError, ModelInfo, StepEnd, StepError, UnitDef, VarType, Variability, Variable,
};
use serde::{Deserialize, Serialize};
use uuv_tmv::hydro_db::{self, HydroDatabase};
use uuv_tmv::physics::trim::{full_trim, trim_at};
use uuv_tmv::physics::validity;
use uuv_tmv::physics::{Event, EventKind, Inputs, Params, Plant, PlantError, Report};

/// File in `resources/` that holds the default parameters (a JSON object of
/// [`Params`] fields; absent fields take the built-in defaults).
pub const PARAMETER_FILE: &str = "parameters.json";

/// The log category of phase changes.
pub const LOG_EVENTS: &str = "logEvents";

/// Value references of the parameters, by field name.
pub const PARAMETER_VRS: &[(u32, &str)] = &[
    (0, "m_u"),
    (1, "m_t"),
    (2, "J_u"),
    (3, "J_t"),
    (4, "sigma"),
    (5, "x_sp"),
    (6, "y_sp"),
    (7, "s0"),
    (8, "tube_length"),
    (9, "tmv_length"),
    (10, "tmv_cg"),
    (11, "tmv_diameter"),
    (12, "S_ref"),
    (13, "l_ref"),
    (14, "V_u"),
    (15, "C_Q0"),
    (16, "C_Qa"),
    (17, "C_Qa2"),
    (18, "C_Ya"),
    (19, "C_Ya2"),
    (20, "C_Ya3"),
    (21, "C_M0"),
    (22, "C_Ma"),
    (23, "X_udot"),
    (24, "Z_wdot"),
    (25, "M_qdot"),
    (26, "C_Dt"),
    (27, "C_Nt"),
    (28, "water_pressure_model"),
    (29, "rho"),
    (30, "g"),
    (31, "depth0"),
    (32, "x0"),
    (33, "vx0"),
    (34, "vy0"),
    (35, "eta0"),
    (36, "etad0"),
    (37, "hydrodynamics_enabled"),
    (38, "hydrostatics_enabled"),
    (39, "rtol"),
    (40, "atol"),
    (85, "max_rhs_per_advance"),
    (86, "tank_x"),
    (87, "tank_y"),
    (88, "tank_capacity"),
    (89, "tank_m0"),
    (90, "q_max"),
    (94, "validity_action"),
    (95, "alpha_fit_max"),
    (110, "Z_qdot"),
    (111, "tmv_added_mass"),
    (112, "tmv_Ca"),
    (113, "tmv_k1"),
    (114, "hull_length"),
    (115, "hull_diameter"),
    (116, "alpha_blend"),
    (117, "C_dc"),
    (118, "alpha_crossflow"),
    (119, "munk_in_fit"),
];

/// Value references of the inputs, by field name.
pub const INPUT_VRS: &[(u32, &str)] = &[
    (41, "f_sep"),
    (42, "M_elev"),
    (43, "T_thrust"),
    (44, "current_x"),
    (45, "current_y"),
    (91, "q_ballast"),
];

/// Units of the plant's variables beyond the layer's SI table.
const UNITS: &[UnitDef] = &[
    UnitDef {
        name: "kg.m",
        base: r#"kg="1" m="1""#,
        display: &[],
    },
    UnitDef {
        name: "N.m.s",
        base: r#"kg="1" m="2" s="-1""#,
        display: &[],
    },
    UnitDef {
        name: "J",
        base: r#"kg="1" m="2" s="-2""#,
        display: &[],
    },
];

/// The trim of the stowed plant at the initial pitch and speed (calculated parameters).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Calculated {
    /// Trim thrust, N.
    pub thrust: f64,
    /// Trim elevator moment, N m.
    pub elevator_moment: f64,
    /// Vertical force left over at the trim at eta0, N.
    pub vertical_residual: f64,
    /// Pitch of the full trim, rad.
    pub eta_full: f64,
}

impl Calculated {
    fn of(p: &Params) -> Self {
        match trim_at(p, p.eta0) {
            Ok(t) => Self {
                thrust: t.thrust,
                elevator_moment: t.elevator_moment,
                vertical_residual: t.vertical_residual,
                eta_full: full_trim(p, p.eta0).map(|t| t.eta).unwrap_or(f64::NAN),
            },
            Err(_) => Self {
                thrust: f64::NAN,
                elevator_moment: f64::NAN,
                vertical_residual: f64::NAN,
                eta_full: f64::NAN,
            },
        }
    }
}

/// Where the instance is in its life: configured by the master, or running a plant.
/// This is also the FMU state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Stage {
    /// Parameters and inputs being set; `experiment` is set in initialization mode
    /// when the parameters could not (yet) build a plant.
    Configuring {
        /// Parameters as set.
        params: Box<Params>,
        /// Inputs as set.
        inputs: Inputs,
        /// The experiment, once initialization mode was entered.
        experiment: Option<Experiment>,
    },
    /// A plant built from valid parameters (initialization mode and after).
    Running {
        /// The plant (parameters, inputs, state).
        plant: Box<Plant>,
        /// Its trim.
        trim: Calculated,
    },
}

/// Room for the events of one DoStep kept by the model, so that DoStep allocates nothing
/// (a 1-ms step holds one or two; a longer one with more grows the buffer once).
const EVENT_CAPACITY: usize = 16;

/// The FMU's model: the resource defaults (what Reset returns to) and the stage.
pub struct Separation {
    defaults: Params,
    stage: Stage,
    report: OnceCell<Report>,
    /// The last DoStep's events (a buffer reused from step to step).
    events: Vec<uuv_tmv::physics::Event>,
}

fn build(params: &Params, inputs: &Inputs, exp: &Experiment) -> Result<Stage, String> {
    let mut p = params.clone();
    if let Some(tol) = exp.tolerance {
        p.rtol = tol;
    }
    let trim = Calculated::of(&p);
    let mut plant = Plant::new(p).map_err(|e| e.to_string())?;
    plant.set_time(exp.start_time);
    plant.set_inputs(*inputs).map_err(|e| e.to_string())?;
    Ok(Stage::Running {
        plant: Box::new(plant),
        trim,
    })
}

impl Separation {
    /// The parameters in effect (after initialization: with the experiment's tolerance).
    pub fn params(&self) -> &Params {
        match &self.stage {
            Stage::Configuring { params, .. } => params,
            Stage::Running { plant, .. } => plant.params(),
        }
    }

    /// The inputs in effect.
    pub fn inputs(&self) -> &Inputs {
        match &self.stage {
            Stage::Configuring { inputs, .. } => inputs,
            Stage::Running { plant, .. } => plant.inputs(),
        }
    }

    /// The plant, once built.
    pub fn plant(&self) -> Option<&Plant> {
        match &self.stage {
            Stage::Running { plant, .. } => Some(plant),
            Stage::Configuring { .. } => None,
        }
    }

    fn report(&self) -> Option<&Report> {
        let plant = self.plant()?;
        Some(self.report.get_or_init(|| plant.report()))
    }

    fn trim(&self) -> Option<&Calculated> {
        match &self.stage {
            Stage::Running { trim, .. } => Some(trim),
            Stage::Configuring { .. } => None,
        }
    }

    fn edit_params(&mut self, f: impl FnOnce(&mut Params)) {
        self.report = OnceCell::new();
        if let Stage::Running { plant, .. } = &self.stage {
            // Initialization mode: rebuilt from the new parameters in `after_set`.
            let start_time = plant.time();
            self.stage = Stage::Configuring {
                params: Box::new(plant.params().clone()),
                inputs: *plant.inputs(),
                experiment: Some(Experiment {
                    tolerance: None,
                    start_time,
                    stop_time: None,
                }),
            };
        }
        if let Stage::Configuring { params, .. } = &mut self.stage {
            f(params);
        }
    }

    /// Drop the cached report, which a new input or a step makes stale; nothing to do
    /// when no output has been read since it was last dropped (a closed loop that sets
    /// an input and steps reads none in between).
    fn forget_report(&mut self) {
        if self.report.get().is_some() {
            self.report = OnceCell::new();
        }
    }

    fn edit_inputs(&mut self, f: impl FnOnce(&mut Inputs)) {
        self.forget_report();
        match &mut self.stage {
            Stage::Configuring { inputs, .. } => f(inputs),
            Stage::Running { plant, .. } => {
                let mut u = *plant.inputs();
                f(&mut u);
                // The layer has checked that every value is finite.
                let _ = plant.set_inputs(u);
            }
        }
    }
}

/// Read `parameters.json` (and `hydro.json` over it, when the FMU carries one) from
/// the resource directory.
pub fn load_parameters(dir: &Path) -> Result<Params, String> {
    let file = dir.join(PARAMETER_FILE);
    let text = std::fs::read_to_string(&file)
        .map_err(|e| format!("cannot read the parameter file {}: {e}", file.display()))?;
    let mut params =
        Params::from_json(&text).map_err(|e| format!("parameter file {}: {e}", file.display()))?;
    let hydro = dir.join(hydro_db::FILE);
    if hydro.exists() {
        let text = std::fs::read_to_string(&hydro)
            .map_err(|e| format!("cannot read {}: {e}", hydro.display()))?;
        let db =
            HydroDatabase::from_json(&text).map_err(|e| format!("{}: {e}", hydro.display()))?;
        db.apply_to(&mut params)
            .map_err(|e| format!("{}: {e}", hydro.display()))?;
    }
    Ok(params)
}

/// An output read from the plant's report (NaN before the plant exists).
fn output(
    vr: u32,
    name: &'static str,
    unit: &'static str,
    display: &'static str,
    description: &'static str,
    get: fn(&Report) -> f64,
) -> Variable<Separation> {
    Variable::new(
        vr,
        name,
        VarType::Real,
        Causality::Output,
        move |m: &Separation| m.report().map(get).unwrap_or(f64::NAN),
    )
    .unit(unit, display)
    .describe(description)
}

/// A separation metric: an output that changes only at events.
fn metric(
    vr: u32,
    name: &'static str,
    unit: &'static str,
    display: &'static str,
    description: &'static str,
    get: fn(&Report) -> f64,
) -> Variable<Separation> {
    output(vr, name, unit, display, description, get).variability(Variability::Discrete)
}

/// A validity flag of the report: a Boolean output (false before the plant exists).
fn flag(vr: u32, bit: u32, description: &'static str) -> Variable<Separation> {
    let name = validity::NAMES[bit.trailing_zeros() as usize];
    Variable::new(
        vr,
        name,
        VarType::Boolean,
        Causality::Output,
        move |m: &Separation| {
            m.report()
                .map(|r| f64::from(u8::from(r.validity & bit != 0)))
                .unwrap_or(0.0)
        },
    )
    .describe(description)
}

fn calculated(
    vr: u32,
    name: &'static str,
    unit: &'static str,
    display: &'static str,
    description: &'static str,
    get: fn(&Calculated) -> f64,
) -> Variable<Separation> {
    Variable::new(
        vr,
        name,
        VarType::Real,
        Causality::CalculatedParameter,
        move |m: &Separation| m.trim().map(get).unwrap_or(f64::NAN),
    )
    .unit(unit, display)
    .describe(description)
}

fn edit_params(m: &mut Separation, f: &dyn Fn(&mut Params)) {
    m.edit_params(f)
}

fn edit_inputs(m: &mut Separation, f: &dyn Fn(&mut Inputs)) {
    m.edit_inputs(f)
}

/// The variable table. Parameters and inputs come from the plant's records (their
/// units, ranges and descriptions are declared there); outputs and calculated
/// parameters are declared here.
pub fn variables() -> Vec<Variable<Separation>> {
    let mut v = record_variables(
        PARAMETER_VRS,
        Causality::Parameter,
        Separation::params,
        edit_params,
    );
    v.extend(record_variables(
        INPUT_VRS,
        Causality::Input,
        Separation::inputs,
        edit_inputs,
    ));
    v.extend([
        output(46, "x_u", "m", "", "UUV CoM x in A", |r| r.uuv.position[0]),
        output(
            47,
            "y_u",
            "m",
            "",
            "UUV CoM y in A (up positive; depth = -y_u)",
            |r| r.uuv.position[1],
        ),
        output(48, "eta", "rad", "deg", "UUV pitch angle", |r| r.uuv.pitch),
        output(49, "vx_u", "m/s", "", "UUV CoM velocity x in A", |r| {
            r.uuv.velocity[0]
        }),
        output(50, "vy_u", "m/s", "", "UUV CoM velocity y in A", |r| {
            r.uuv.velocity[1]
        }),
        output(51, "etad", "rad/s", "deg/s", "UUV pitch rate", |r| {
            r.uuv.pitch_rate
        }),
        output(52, "alpha", "rad", "deg", "UUV angle of attack", |r| {
            r.alpha
        }),
        output(53, "theta", "rad", "deg", "UUV trajectory angle", |r| {
            r.theta
        }),
        output(
            54,
            "s",
            "m",
            "",
            "TMV CoM distance from the tube bottom along the tube axis",
            |r| r.slide.0,
        ),
        output(55, "sd", "m/s", "", "Rate of s", |r| r.slide.1),
        output(56, "x_t", "m", "", "TMV CoM x in A", |r| r.tmv.position[0]),
        output(57, "y_t", "m", "", "TMV CoM y in A", |r| r.tmv.position[1]),
        output(58, "vx_t", "m/s", "", "TMV CoM velocity x in A", |r| {
            r.tmv.velocity[0]
        }),
        output(59, "vy_t", "m/s", "", "TMV CoM velocity y in A", |r| {
            r.tmv.velocity[1]
        }),
        output(60, "eta_t", "rad", "deg", "TMV axis angle in A", |r| {
            r.tmv.pitch
        }),
        output(61, "etad_t", "rad/s", "deg/s", "TMV pitch rate", |r| {
            r.tmv.pitch_rate
        }),
        output(
            62,
            "Fu_xB",
            "N",
            "",
            "UUV hydraulic force (hydrodynamics + buoyancy), x_B",
            |r| r.uuv_force_b[0],
        ),
        output(
            63,
            "Fu_yB",
            "N",
            "",
            "UUV hydraulic force (hydrodynamics + buoyancy), y_B",
            |r| r.uuv_force_b[1],
        ),
        output(
            64,
            "Mu",
            "N.m",
            "",
            "UUV hydrodynamic pitch moment about its CoM",
            |r| r.uuv_moment,
        ),
        output(
            65,
            "Ft_xB",
            "N",
            "",
            "TMV hydraulic force (water pressure + hydrodynamics), x_B",
            |r| r.tmv_force_b[0],
        ),
        output(66, "Ft_yB", "N", "", "TMV hydraulic force, y_B", |r| {
            r.tmv_force_b[1]
        }),
        output(
            67,
            "Ft_xC",
            "N",
            "",
            "TMV hydraulic force, x_C (along the tube axis)",
            |r| r.tmv_force_c[0],
        ),
        output(68, "Ft_yC", "N", "", "TMV hydraulic force, y_C", |r| {
            r.tmv_force_c[1]
        }),
        output(
            69,
            "Mt",
            "N.m",
            "",
            "TMV hydraulic moment about its CoM",
            |r| r.tmv_moment,
        ),
        Variable::new(
            70,
            "phase",
            VarType::Integer,
            Causality::Output,
            |m: &Separation| m.report().map(|r| r.phase as i32 as f64).unwrap_or(0.0),
        )
        .describe("0 stowed, 1 in tube, 2 separated"),
        metric(
            71,
            "t_release",
            "s",
            "",
            "Time the latch released (NaN before)",
            |r| r.metrics.t_release,
        ),
        metric(
            72,
            "t_exit",
            "s",
            "",
            "Time the TMV tail passed the mouth (NaN before)",
            |r| r.metrics.t_exit,
        ),
        metric(
            73,
            "t_L",
            "s",
            "",
            "Separation duration t_exit - t_release",
            |r| r.metrics.t_L,
        ),
        metric(
            74,
            "d_eta",
            "rad",
            "deg",
            "UUV pitch change from release to exit",
            |r| r.metrics.d_eta,
        ),
        metric(
            75,
            "v_s",
            "m/s",
            "",
            "Slide rate s-dot at exit (the paper's v_s)",
            |r| r.metrics.v_s,
        ),
        metric(
            76,
            "v_t_exit",
            "m/s",
            "",
            "TMV absolute speed |v_t| at exit (renamed from v_s_abs)",
            |r| r.metrics.tmv_speed_exit,
        ),
        metric(
            77,
            "impulse_sep",
            "N.s",
            "",
            "Separation impulse: integral of f_sep while the TMV is in the tube (renamed from J_h)",
            |r| r.impulse,
        ),
        metric(
            78,
            "t_broach",
            "s",
            "",
            "Time the free TMV CoM reached the surface (NaN before)",
            |r| r.metrics.t_broach,
        ),
        metric(
            79,
            "vx_t_broach",
            "m/s",
            "",
            "TMV velocity x at broach",
            |r| r.metrics.tmv_velocity_broach[0],
        ),
        metric(
            80,
            "vy_t_broach",
            "m/s",
            "",
            "TMV velocity y at broach",
            |r| r.metrics.tmv_velocity_broach[1],
        ),
        calculated(
            81,
            "T_trim",
            "N",
            "",
            "Trim thrust at eta0, vx0 with the TMV stowed",
            |c| c.thrust,
        ),
        calculated(
            82,
            "M_elev_trim",
            "N.m",
            "",
            "Trim elevator moment at eta0, vx0 with the TMV stowed",
            |c| c.elevator_moment,
        ),
        calculated(
            83,
            "trim_residual",
            "N",
            "",
            "Vertical force left over at the trim at eta0",
            |c| c.vertical_residual,
        ),
        calculated(
            84,
            "eta_trim",
            "rad",
            "deg",
            "Pitch angle of the full trim (vertical residual zero)",
            |c| c.eta_full,
        ),
        output(
            92,
            "m_ballast",
            "kg",
            "",
            "Water in the compensating tank",
            |r| r.ballast_mass,
        ),
        output(
            93,
            "q_ballast_eff",
            "kg/s",
            "",
            "Effective compensating-tank flow (q_ballast clipped to q_max, zero at empty or full)",
            |r| r.ballast_flow,
        ),
        flag(
            96,
            validity::SURFACE_PROXIMITY,
            "Validity: the UUV hull top (|x_B| <= hull_length/2, |y_B| <= D/2, D = hull_diameter) is less than one hull diameter D below the free surface (validity bit 0)",
        ),
        flag(
            97,
            validity::SURFACE_BREACH,
            "Validity: the UUV CoM is above the free surface, y_u > 0; the model has no free surface for the UUV (validity bit 1)",
        ),
        flag(
            98,
            validity::ALPHA_OUT_OF_RANGE,
            "Validity: |alpha| of the UUV exceeds alpha_fit_max, the fitted range of the hydrodynamic polynomials (hydrodynamics on; validity bit 2)",
        ),
        flag(
            99,
            validity::TMV_BROACHED,
            "Validity: the TMV has broached; its outputs stay frozen at the broach (validity bit 3)",
        ),
        Variable::new(
            100,
            "validity",
            VarType::Integer,
            Causality::Output,
            |m: &Separation| m.report().map(|r| f64::from(r.validity)).unwrap_or(0.0),
        )
        .describe("Validity flags of the present state, a bitmask: 1 surface_proximity, 2 surface_breach, 4 alpha_out_of_range, 8 tmv_broached (0: inside the envelope)"),
        Variable::new(
            101,
            "validity_ever",
            VarType::Integer,
            Causality::Output,
            |m: &Separation| {
                m.report()
                    .map(|r| f64::from(r.validity_log.ever))
                    .unwrap_or(0.0)
            },
        )
        .describe("Validity flags raised at any state sampled so far (sticky OR of validity, same bits): read it at the end of a run"),
        output(
            102,
            "etad_min",
            "rad/s",
            "deg/s",
            "Least UUV pitch rate since the release, wherever it falls inside a step (NaN before the release)",
            |r| r.metrics.etad_min,
        ),
        output(
            103,
            "sink_max",
            "m",
            "",
            "Deepest sinking of the UUV below its height at the release, max(y_release - y_u) >= 0 (NaN before)",
            |r| r.metrics.sink_max,
        ),
        output(
            120,
            "P_x",
            "N.s",
            "",
            "Total linear impulse x in A: bodies, the tank's water and the fluid's added mass (water-relative velocities); conserved in an ideal fluid with the ejection force internal",
            |r| r.linear_impulse[0],
        ),
        output(
            121,
            "P_y",
            "N.s",
            "",
            "Total linear impulse y in A: bodies, the tank's water and the fluid's added mass",
            |r| r.linear_impulse[1],
        ),
        output(
            122,
            "L_z",
            "N.m.s",
            "",
            "Total angular impulse about the inertial origin (positive nose up): bodies, the tank's water and the fluid's added mass",
            |r| r.angular_impulse,
        ),
        output(
            123,
            "E_kin",
            "J",
            "",
            "Total kinetic energy: bodies, the tank's water and the fluid's added mass; in an ideal fluid it changes by the ejection work",
            |r| r.kinetic_energy,
        ),
    ]);
    for x in v.iter_mut().filter(|x| x.causality == Causality::Output) {
        x.depends_on = Some(direct_feedthrough(x.name));
    }
    v
}

/// The inputs an output depends on directly, at the communication point itself (FMI 3.0
/// `ModelStructure` `dependencies`): the flow angles, the hydraulic loads, the impulse
/// and energy totals (their added-mass part) and the α flag use the velocities relative
/// to the current; the effective tank flow clips the commanded one. Every other output
/// is the state or a value latched by the steps (the forces, moment and thrust act on
/// the motion, not on any output at the same instant).
fn direct_feedthrough(output: &str) -> &'static [&'static str] {
    const CURRENT: &[&str] = &["current_x", "current_y"];
    match output {
        "alpha" | "theta" | "Fu_xB" | "Fu_yB" | "Mu" | "Ft_xB" | "Ft_yB" | "Ft_xC" | "Ft_yC"
        | "Mt" | "P_x" | "P_y" | "L_z" | "E_kin" | "alpha_out_of_range" | "validity" => CURRENT,
        "q_ballast_eff" => &["q_ballast"],
        _ => &[],
    }
}

/// One warning per validity flag raised for the first time (the bits of `new`).
fn warn_validity(plant: &Plant, new: u32, log: &Logger<'_>) {
    for i in 0..validity::N_FLAGS {
        let bit = 1u32 << i;
        if new & bit != 0 {
            log.warning(&format!(
                "t = {:.9} s: validity flag `{}` raised: {} (validity_action = 0: warned once, the simulation goes on)",
                plant.validity_log().first[i],
                validity::NAMES[i],
                validity::explain(bit, plant.params())
            ));
        }
    }
}

fn event_message(kind: EventKind, t: f64, plant: &Plant) -> String {
    let m = plant.metrics();
    match kind {
        EventKind::Release => format!(
            "t = {t:.9} s: latch released (f_sep = {} N)",
            plant.inputs().f_sep
        ),
        EventKind::BottomStop => format!("t = {t:.9} s: TMV landed on the tube bottom"),
        EventKind::LeaveStop => format!("t = {t:.9} s: TMV left the tube bottom"),
        EventKind::NoseAtMouth => format!("t = {t:.9} s: TMV nose at the tube mouth"),
        EventKind::Exit => format!(
            "t = {t:.9} s: TMV left the tube (separation): t_L = {:.6} s, d_eta = {:.6} deg, v_s = {:.6} m/s",
            m.t_L,
            m.d_eta.to_degrees(),
            m.v_s
        ),
        EventKind::Broach => format!("t = {t:.9} s: TMV reached the free surface"),
        EventKind::TankEmpty => format!("t = {t:.9} s: compensating tank empty"),
        EventKind::TankFull => format!("t = {t:.9} s: compensating tank full"),
    }
}

impl Separation {
    /// fmi2DoStep and fmi3DoStep: advance the plant to `t + h`, or with `stop_at_event`
    /// to its first internal event inside the step.
    fn step(
        &mut self,
        t: f64,
        h: f64,
        stop_at_event: bool,
        log: &Logger<'_>,
    ) -> Result<StepEnd, StepError> {
        self.forget_report();
        let Stage::Running { plant, .. } = &mut self.stage else {
            return Err(StepError::Error("no plant (initialization failed)".into()));
        };
        let before = plant.validity_log().ever;
        // The events go into the buffer the model keeps: a DoStep allocates nothing.
        match plant.advance_into_with(t + h, &mut self.events, stop_at_event) {
            Ok(stopped) => {
                let new = plant.validity_log().ever & !before;
                if new != 0 || !self.events.is_empty() {
                    report_step(plant, new, &self.events, log);
                }
                Ok(if stopped {
                    StepEnd::Event { time: plant.time() }
                } else {
                    StepEnd::Complete
                })
            }
            Err(e) => Err(step_error(e)),
        }
    }
}

/// The log of a step that raised validity flags (`new`) or met events: out of the way
/// of the plain step (`cold`), whose code stays a few cache lines (a master in Python
/// brings each line of it from L2 at every step).
#[cold]
#[inline(never)]
fn report_step(plant: &Plant, new: u32, events: &[Event], log: &Logger<'_>) {
    if new != 0 && log.enabled(fmi_export::logging::LOG_STATUS_WARNING) {
        warn_validity(plant, new, log);
    }
    if !events.is_empty() && log.enabled(LOG_EVENTS) {
        for e in events {
            log.log(
                LOG_EVENTS,
                fmi_export::Status::Ok,
                &event_message(e.kind, e.t, plant),
            );
        }
    }
}

/// A failed advance as the step's error. The work limit and a collapsed step size leave
/// the plant where it was, a usable state the master may rewind to: Discard.
#[cold]
#[inline(never)]
fn step_error(e: PlantError) -> StepError {
    match e {
        PlantError::WorkLimit { now, .. } | PlantError::StepSizeCollapse { now, .. } => {
            StepError::Discard {
                reached: now,
                message: e.to_string(),
            }
        }
        e => StepError::Error(e.to_string()),
    }
}

impl Model for Separation {
    type State = Stage;
    const STATE_VERSION: u32 = 8;

    fn info() -> ModelInfo {
        ModelInfo {
            version: env!("CARGO_PKG_VERSION"),
            license: "MIT OR Apache-2.0",
            default_experiment: Some(DefaultExperiment {
                start_time: 0.0,
                stop_time: 0.83,
                step_size: 0.001,
            }),
            log_categories: &[(LOG_EVENTS, "Phase changes: release, bottom stop, exit, broach")],
            units: UNITS,
            might_return_early: true,
            ..ModelInfo::new(
                "UuvTmvSeparation",
                "Coupled planar dynamics of a UUV ejecting a trans-medium vehicle through a launch tube (Chen et al., Drones 2024, 8, 533)",
                format!("uuv-tmv-fmu {} on fmi-export", env!("CARGO_PKG_VERSION")),
            )
        }
    }

    fn variables() -> Vec<Variable<Self>> {
        variables()
    }

    fn instantiate(ctx: &InstantiateContext<'_>, log: &Logger<'_>) -> Result<Self, ModelError> {
        let defaults = match &ctx.resource_dir {
            Some(dir) => load_parameters(dir)?,
            None => {
                log.warning("no resources: using the built-in default parameters");
                Params::default()
            }
        };
        Ok(Self {
            stage: Stage::Configuring {
                params: Box::new(defaults.clone()),
                inputs: Inputs::default(),
                experiment: None,
            },
            defaults,
            report: OnceCell::new(),
            events: Vec::with_capacity(EVENT_CAPACITY),
        })
    }

    fn generated_resources() -> Vec<(&'static str, String)> {
        vec![(PARAMETER_FILE, Params::default().to_json())]
    }

    fn check_resources(dir: &Path) -> Result<(), String> {
        load_parameters(dir).map(|_| ())
    }

    fn enter_initialization_mode(
        &mut self,
        experiment: &Experiment,
        _log: &Logger<'_>,
    ) -> Result<(), ModelError> {
        self.report = OnceCell::new();
        self.stage = build(self.params(), self.inputs(), experiment)?;
        Ok(())
    }

    fn after_set(&mut self) {
        if let Stage::Configuring {
            params,
            inputs,
            experiment: Some(exp),
        } = &self.stage
        {
            // In initialization mode; invalid parameters are reported at exit.
            if let Ok(stage) = build(params, inputs, exp) {
                self.stage = stage;
            }
        }
    }

    fn exit_initialization_mode(
        &mut self,
        experiment: &Experiment,
        log: &Logger<'_>,
    ) -> Result<(), ModelError> {
        if let Stage::Configuring { params, inputs, .. } = &self.stage {
            self.report = OnceCell::new();
            self.stage = build(params, inputs, experiment)?;
        }
        if let Some(plant) = self.plant() {
            let ever = plant.validity_log().ever;
            if ever != 0 && plant.params().validity_action == uuv_tmv::physics::ValidityAction::Warn
            {
                warn_validity(plant, ever, log);
            }
        }
        if let Some(t) = self.trim() {
            if !(t.thrust.is_finite() && t.elevator_moment.is_finite()) {
                return Err(ModelError(format!(
                    "the cruise trim at eta0 = {:.4} deg cannot be computed (cos eta0 = 0: thrust along x_B cannot balance the horizontal force); T_trim and M_elev_trim would be NaN",
                    self.params().eta0.to_degrees()
                )));
            }
            if !t.eta_full.is_finite() {
                log.warning(&format!(
                    "no pitch angle balances the vertical force (trim_residual at eta0 = {:.3} N; check m_u, m_t, V_u, rho): eta_trim is NaN",
                    t.vertical_residual
                ));
            }
        }
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, log: &Logger<'_>) -> Result<(), StepError> {
        self.step(t, h, false, log).map(|_| ())
    }

    /// FMI 3.0 with event mode and early return: the step stops at the plant's first
    /// internal event ([`Plant::advance_to_event`]).
    fn do_step_until_event(
        &mut self,
        t: f64,
        h: f64,
        log: &Logger<'_>,
    ) -> Result<StepEnd, StepError> {
        self.step(t, h, true, log)
    }

    fn reset(&mut self) {
        self.report = OnceCell::new();
        self.stage = Stage::Configuring {
            params: Box::new(self.defaults.clone()),
            inputs: Inputs::default(),
            experiment: None,
        };
    }

    fn save_state(&self) -> Stage {
        self.stage.clone()
    }

    fn validate_state(state: &Stage) -> Result<(), String> {
        match state {
            Stage::Configuring { params, inputs, .. } => {
                params
                    .check_fields()
                    .map_err(|(name, v, why)| format!("parameter `{name}` = {v} {why}"))?;
                inputs
                    .check_fields()
                    .map_err(|(name, v, why)| format!("input `{name}` = {v} {why}"))
            }
            Stage::Running { plant, trim } => {
                plant.check_restored()?;
                let want = Calculated::of(plant.params());
                let same = |a: f64, b: f64| a == b || (a.is_nan() && b.is_nan());
                if !(same(trim.thrust, want.thrust)
                    && same(trim.elevator_moment, want.elevator_moment)
                    && same(trim.vertical_residual, want.vertical_residual)
                    && same(trim.eta_full, want.eta_full))
                {
                    return Err("the trim does not belong to the parameters".into());
                }
                Ok(())
            }
        }
    }

    fn restore_state(&mut self, state: &Stage) {
        self.report = OnceCell::new();
        self.stage = state.clone();
    }
}

fmi_export::export_fmu!(Separation);
