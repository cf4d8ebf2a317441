//! A sampled pitch/depth autopilot with a position- and rate-limited elevator, exported
//! as the `Autopilot` FMU.
//!
//! At each sample t_k = t0 + k T (inputs held since the last communication point):
//!
//! ```text
//! depth error  e_d = depth_cmd − depth,   depth = −y_u,   ė_d = vy_u
//! depth loop   θ_c = eta_cmd + clamp(−kp_depth e_d − kd_depth ė_d, ±pitch_cmd_max)
//!              (θ_c = eta_cmd when depth_loop_enabled is false)
//! pitch PID    e = θ_c − η
//!              q_f ← q_f + T/(td_filter + T) (η̇ − q_f)        (derivative on measurement)
//!              δ_c = kp e + ki I − kd q_f + δ_ff
//! feedforward  δ_ff = −ff_moment_arm f_sep / k_δ,   k_δ = ½ ρ U² S_ref l_ref C_Ldelta
//! actuator     δ = clamp(clamp(δ_c, δ_prev ± delta_rate_max T), ±delta_max)
//! anti-windup  I ← I + e T unless saturated and e pushes further into the limit
//! moment       M_elev = M_trim + k_δ δ,   U² = vx_u² + vy_u²
//! tank loop    m_c = m_b0 + m_ff + kp_tank e_d + ki_tank I_d + kd_tank ė_d   (water wanted, kg)
//!              m_b0 = m_ballast at the loop's first sample (bumpless start)
//!              m_ff = tank_ff_mass from the first sample with f_sep > 0 (0 before)
//!              q = clamp((m_c − m_ballast) / tank_time_constant, ±q_max)
//! ```
//!
//! The gains kp, ki, kd are `*_pre` while `phase` is 0 or 1 and `*_post` when it is 2.
//! The tank loop runs only with `tank_loop_enabled` (else q = 0).
//! The controller is the plain [`Controller`]; [`Autopilot`] adapts it to the layer.

use fmi2_export::{
    Causality, DefaultExperiment, Experiment, InstantiateContext, Logger, Model, ModelError,
    ModelInfo, StepError, UnitDef, VarType, Variable,
};
use serde::{Deserialize, Serialize};

const DEG: f64 = std::f64::consts::PI / 180.0;

/// Pitch PID gains.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gains {
    /// Proportional gain, rad of deflection per rad of pitch error.
    pub kp: f64,
    /// Integral gain, rad per (rad s).
    pub ki: f64,
    /// Derivative gain, rad per (rad/s).
    pub kd: f64,
}

/// Controller and actuator parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Params {
    /// Sample period T, s.
    pub sample_period: f64,
    /// Gains before separation (phase 0, 1).
    pub pre: Gains,
    /// Gains after separation (phase 2).
    pub post: Gains,
    /// Derivative filter time constant, s.
    pub td_filter: f64,
    /// Depth loop gain, rad of pitch command per m of depth error.
    pub kp_depth: f64,
    /// Pitch command limit, rad.
    pub pitch_cmd_max: f64,
    /// Whether the depth loop adds its correction to the pitch command `eta_cmd`.
    pub depth_loop_enabled: bool,
    /// Deflection limit, rad.
    pub delta_max: f64,
    /// Deflection rate limit, rad/s.
    pub delta_rate_max: f64,
    /// Water density, kg/m³.
    pub rho: f64,
    /// Reference area, m².
    pub s_ref: f64,
    /// Reference length, m.
    pub l_ref: f64,
    /// Elevator moment coefficient per rad of deflection.
    pub c_ldelta: f64,
    /// Ejection feedforward: the moment the separation force exerts on the UUV per N of
    /// `f_sep`, m (nose-up positive; 0 turns the feedforward off).
    pub ff_moment_arm: f64,
    /// Depth loop derivative gain, rad of pitch command per m/s of depth rate.
    pub kd_depth: f64,
    /// Whether the tank loop commands `q_ballast` (else it stays 0).
    pub tank_loop_enabled: bool,
    /// Tank loop proportional gain, kg of water per m of depth error.
    pub kp_tank: f64,
    /// Tank loop integral gain, kg per (m s).
    pub ki_tank: f64,
    /// Tank loop derivative gain, kg per m/s.
    pub kd_tank: f64,
    /// Time constant of the inner loop from the water wanted to the flow, s.
    pub tank_time_constant: f64,
    /// Largest tank flow the loop commands, kg/s.
    pub q_max: f64,
    /// Tank feedforward: water added to the wanted mass once the launcher fires
    /// (`f_sep` > 0 at a sample), kg; 0 turns it off.
    pub tank_ff_mass: f64,
}

impl Default for Params {
    fn default() -> Self {
        let g = Gains {
            kp: 2.0,
            ki: 0.5,
            kd: 1.0,
        };
        Self {
            sample_period: 0.01,
            pre: g,
            post: g,
            td_filter: 0.05,
            kp_depth: 0.1,
            pitch_cmd_max: 20.0 * DEG,
            depth_loop_enabled: false,
            delta_max: 25.0 * DEG,
            delta_rate_max: 10.0 * DEG,
            rho: 1000.0,
            s_ref: 1.7671,
            l_ref: 5.0,
            c_ldelta: 0.5,
            ff_moment_arm: 0.0,
            kd_depth: 0.0,
            tank_loop_enabled: false,
            kp_tank: 0.0,
            ki_tank: 0.0,
            kd_tank: 0.0,
            tank_time_constant: 0.5,
            q_max: 200.0,
            tank_ff_mass: 0.0,
        }
    }
}

impl Params {
    /// Check the parameters; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        let pos = [
            ("sample_period", self.sample_period),
            ("delta_max", self.delta_max),
            ("delta_rate_max", self.delta_rate_max),
            ("tank_time_constant", self.tank_time_constant),
        ];
        for (n, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{n} = {v} must be finite and > 0"));
            }
        }
        let nonneg = [
            ("td_filter", self.td_filter),
            ("pitch_cmd_max", self.pitch_cmd_max),
            ("rho", self.rho),
            ("S_ref", self.s_ref),
            ("l_ref", self.l_ref),
            ("q_max", self.q_max),
            ("tank_ff_mass", self.tank_ff_mass),
        ];
        for (n, v) in nonneg {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{n} = {v} must be finite and >= 0"));
            }
        }
        if self.tank_time_constant < self.sample_period {
            return Err(format!(
                "tank_time_constant = {} s must be >= sample_period = {} s (the sampled inner loop m += T/tau (m_c - m) oscillates for a shorter one)",
                self.tank_time_constant, self.sample_period
            ));
        }
        let finite = [
            ("ff_moment_arm", self.ff_moment_arm),
            ("kd_depth", self.kd_depth),
            ("kp_tank", self.kp_tank),
            ("ki_tank", self.ki_tank),
            ("kd_tank", self.kd_tank),
            ("C_Ldelta", self.c_ldelta),
            ("kp_depth", self.kp_depth),
        ];
        for (n, v) in finite {
            if !v.is_finite() {
                return Err(format!("{n} = {v} must be finite"));
            }
        }
        Ok(())
    }

    /// The moment per rad of deflection at speed² `u2`, N m/rad.
    pub fn moment_per_rad(&self, u2: f64) -> f64 {
        0.5 * self.rho * u2 * self.s_ref * self.l_ref * self.c_ldelta
    }
}

/// What the controller reads at a sample.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Inputs {
    /// Depth command, m.
    pub depth_cmd: f64,
    /// Pitch command, rad; with the depth loop on, the pitch its correction is added to.
    pub eta_cmd: f64,
    /// Pitch, rad.
    pub eta: f64,
    /// Pitch rate, rad/s.
    pub etad: f64,
    /// Vertical position in A (depth = −y_u), m.
    pub y_u: f64,
    /// Horizontal velocity in A, m/s.
    pub vx_u: f64,
    /// Vertical velocity in A (up positive; the depth rate is −vy_u), m/s.
    pub vy_u: f64,
    /// Separation force from the launcher, N (feedforwards only).
    pub f_sep: f64,
    /// Water in the plant's compensating tank, kg (tank loop).
    pub m_ballast: f64,
    /// Phase: 0, 1 before separation, 2 after.
    pub phase: i64,
}

impl Inputs {
    /// Depth error e_d = depth_cmd − depth, m (positive: too shallow, flood or nose down).
    pub fn depth_error(&self) -> f64 {
        self.depth_cmd + self.y_u
    }

    /// Speed squared U² = vx_u² + vy_u², m²/s².
    pub fn speed2(&self) -> f64 {
        self.vx_u * self.vx_u + self.vy_u * self.vy_u
    }
}

/// What the controller gives at a sample.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Outputs {
    /// Deflection, rad.
    pub delta: f64,
    /// The deflection the control law asked for, before the rate and position limits, rad.
    pub delta_cmd: f64,
    /// Whether the deflection or rate limit is active.
    pub saturated: bool,
    /// Pitch command in effect, rad.
    pub eta_cmd: f64,
    /// Commanded tank flow, kg/s (+ floods).
    pub q_ballast: f64,
    /// Whether the tank command is at ±q_max with the loop asking for more.
    pub tank_saturated: bool,
}

/// The sampled controller and actuator, free of FFI.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Controller {
    /// Parameters.
    pub params: Params,
    /// Integral of the pitch error, rad s.
    pub integral: f64,
    /// Filtered pitch rate, rad/s.
    pub rate_filtered: f64,
    /// Integral of the depth error (tank loop), m s.
    pub depth_integral: f64,
    /// Whether the launcher has fired (`f_sep` > 0 seen at a sample).
    pub fired: bool,
    /// Water in the tank at the tank loop's first sample, kg: the loop's zero (NaN before).
    pub m_ballast0: f64,
    /// Outputs of the last sample.
    pub out: Outputs,
}

/// Conditional-integration anti-windup: whether to hold the integral of the error `e`
/// because the limited output `out` differs from the command `cmd` and the error,
/// through the integral gain `ki`, would push the command further past it.
fn winds_up(cmd: f64, out: f64, ki: f64, e: f64) -> bool {
    out != cmd && (cmd - out) * ki * e > 0.0
}

impl Controller {
    /// A controller at rest (δ = 0, no flow).
    pub fn new(params: Params) -> Self {
        Self {
            params,
            integral: 0.0,
            rate_filtered: 0.0,
            depth_integral: 0.0,
            fired: false,
            m_ballast0: f64::NAN,
            out: Outputs::default(),
        }
    }

    /// One sample: depth loop → pitch PID (+ ejection feedforward) → actuator; tank loop.
    pub fn sample(&mut self, i: &Inputs) -> Outputs {
        let p = self.params;
        let t = p.sample_period;
        let g = if i.phase == 2 { p.post } else { p.pre };
        let e_d = i.depth_error();
        // The depth loop adds its correction to the pitch command (e.g. the trim pitch);
        // ė_d = −d(depth)/dt = vy_u for a constant depth command.
        let eta_cmd = if p.depth_loop_enabled {
            i.eta_cmd
                + (-p.kp_depth * e_d - p.kd_depth * i.vy_u).clamp(-p.pitch_cmd_max, p.pitch_cmd_max)
        } else {
            i.eta_cmd
        };
        let e = eta_cmd - i.eta;
        self.rate_filtered += t / (p.td_filter + t) * (i.etad - self.rate_filtered);
        // Ejection feedforward: the deflection whose moment cancels ff_moment_arm · f_sep.
        let k_delta = p.moment_per_rad(i.speed2());
        let delta_ff = if p.ff_moment_arm != 0.0 && k_delta != 0.0 {
            -p.ff_moment_arm * i.f_sep / k_delta
        } else {
            0.0
        };
        let cmd = g.kp * e + g.ki * self.integral - g.kd * self.rate_filtered + delta_ff;
        let prev = self.out.delta;
        let step = p.delta_rate_max * t;
        // The position clamp after the rate clamp keeps both: prev is inside ±delta_max.
        let rate_limited = cmd.clamp(prev - step, prev + step);
        let delta = rate_limited.clamp(-p.delta_max, p.delta_max);
        let saturated = delta != cmd;
        if !winds_up(cmd, delta, g.ki, e) {
            self.integral += e * t;
        }
        let (q_ballast, tank_saturated) = self.tank(i, e_d);
        self.out = Outputs {
            delta,
            delta_cmd: cmd,
            saturated,
            eta_cmd,
            q_ballast,
            tank_saturated,
        };
        self.out
    }

    /// The tank loop, a cascade: the water wanted
    /// m_c = m_b0 + m_ff + kp_tank e_d + ki_tank ∫e_d + kd_tank ė_d (m_b0 the water at the
    /// loop's first sample, m_ff = `tank_ff_mass` once fired), then the flow that brings
    /// the tank there, q = clamp((m_c − m_ballast)/τ, ±q_max). Commanding the water mass, the
    /// vertical force, rather than the flow keeps depth a double integrator of the command
    /// (a flow command would make it a triple one, which PD cannot stabilise).
    fn tank(&mut self, i: &Inputs, e_d: f64) -> (f64, bool) {
        let p = self.params;
        if !p.tank_loop_enabled {
            return (0.0, false);
        }
        let t = p.sample_period;
        self.fired |= i.f_sep > 0.0;
        if self.m_ballast0.is_nan() {
            self.m_ballast0 = i.m_ballast;
        }
        let m_ff = if self.fired { p.tank_ff_mass } else { 0.0 };
        let m_c = self.m_ballast0
            + m_ff
            + p.kp_tank * e_d
            + p.ki_tank * self.depth_integral
            + p.kd_tank * i.vy_u;
        let cmd = (m_c - i.m_ballast) / p.tank_time_constant;
        let q = cmd.clamp(-p.q_max, p.q_max);
        if !winds_up(cmd, q, p.ki_tank, e_d) {
            self.depth_integral += e_d * t;
        }
        (q, q != cmd)
    }
}

/// The Autopilot FMU.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Autopilot {
    /// Controller (with its parameters).
    pub ctl: Controller,
    /// Controller inputs.
    pub inputs: Inputs,
    /// Trim moment, N m.
    pub m_trim: f64,
    /// Start time, s.
    pub start_time: f64,
    /// Index of the next sample.
    pub next_sample: u64,
}

impl Default for Autopilot {
    fn default() -> Self {
        Self {
            ctl: Controller::new(Params::default()),
            inputs: Inputs::default(),
            m_trim: 0.0,
            start_time: 0.0,
            next_sample: 0,
        }
    }
}

/// At most this many samples per communication step (a step that would need more is
/// discarded, the state untouched).
pub const MAX_SAMPLES_PER_STEP: u64 = 1_000_000;

impl Autopilot {
    /// Output `M_elev`, N m.
    pub fn m_elev(&self) -> f64 {
        self.m_trim + self.ctl.params.moment_per_rad(self.inputs.speed2()) * self.ctl.out.delta
    }

    fn sample_time(&self, k: u64) -> f64 {
        self.start_time + k as f64 * self.ctl.params.sample_period
    }

    /// Take every sample t_k with t ≤ t_k < t + h (within a tolerance; a sample on
    /// t + h is taken by the next step, with the inputs of that communication point).
    pub fn step(&mut self, t: f64, h: f64) -> Result<(), StepError> {
        let t_end = t + h;
        let tol = (1e-9 * self.ctl.params.sample_period).max(4.0 * f64::EPSILON * t_end.abs());
        let mut k = self.next_sample;
        while self.sample_time(k) < t_end - tol {
            k += 1;
            if k - self.next_sample > MAX_SAMPLES_PER_STEP {
                return Err(StepError::Discard {
                    reached: t,
                    message: format!(
                        "the step would take more than {MAX_SAMPLES_PER_STEP} samples; take shorter steps"
                    ),
                });
            }
        }
        for _ in self.next_sample..k {
            self.ctl.sample(&self.inputs);
        }
        self.next_sample = k;
        Ok(())
    }
}

/// Units of the depth and tank gains, beyond the layer's SI table.
const TANK_AND_DEPTH_UNITS: &[UnitDef] = &[
    UnitDef {
        name: "s.rad/m",
        base: r#"s="1" rad="1" m="-1""#,
        display: &[],
    },
    UnitDef {
        name: "kg/m",
        base: r#"kg="1" m="-1""#,
        display: &[],
    },
    UnitDef {
        name: "kg/(m.s)",
        base: r#"kg="1" m="-1" s="-1""#,
        display: &[],
    },
    UnitDef {
        name: "kg.s/m",
        base: r#"kg="1" m="-1" s="1""#,
        display: &[],
    },
];

type Get = fn(&Autopilot) -> f64;
type Set = fn(&mut Autopilot, f64);

fn real_param(
    vr: u32,
    name: &'static str,
    unit: &'static str,
    desc: &str,
    start: f64,
    get: Get,
    set: Set,
) -> Variable<Autopilot> {
    Variable::new(vr, name, VarType::Real, Causality::Parameter, get)
        .unit(unit, "")
        .describe(desc)
        .range(Some(-1e9), Some(1e9))
        .start(start)
        .setter(set)
}

fn real_input(
    vr: u32,
    name: &'static str,
    unit: &'static str,
    desc: &str,
    bound: f64,
    get: Get,
    set: Set,
) -> Variable<Autopilot> {
    Variable::new(vr, name, VarType::Real, Causality::Input, get)
        .unit(unit, "")
        .describe(desc)
        .range(Some(-bound), Some(bound))
        .start(0.0)
        .setter(set)
}

impl Model for Autopilot {
    type State = Autopilot;
    const STATE_VERSION: u32 = 3;

    fn info() -> ModelInfo {
        ModelInfo {
            version: env!("CARGO_PKG_VERSION"),
            license: "MIT OR Apache-2.0",
            units: TANK_AND_DEPTH_UNITS,
            default_experiment: Some(DefaultExperiment {
                start_time: 0.0,
                stop_time: 10.0,
                step_size: 0.01,
            }),
            ..ModelInfo::new(
                "Autopilot",
                "Sampled pitch/depth autopilot (PID with anti-windup) with a rate- and position-limited elevator",
                format!("fmu-autopilot {}", env!("CARGO_PKG_VERSION")),
            )
        }
    }

    fn variables() -> Vec<Variable<Self>> {
        let d = Params::default();
        vec![
            real_param(
                0,
                "sample_period",
                "s",
                "Controller sample period (> 0)",
                d.sample_period,
                |m| m.ctl.params.sample_period,
                |m, v| m.ctl.params.sample_period = v,
            ),
            real_param(
                1,
                "kp_pitch_pre",
                "1",
                "Pitch P gain before separation, rad/rad",
                d.pre.kp,
                |m| m.ctl.params.pre.kp,
                |m, v| m.ctl.params.pre.kp = v,
            ),
            real_param(
                2,
                "ki_pitch_pre",
                "1/s",
                "Pitch I gain before separation, rad/(rad s)",
                d.pre.ki,
                |m| m.ctl.params.pre.ki,
                |m, v| m.ctl.params.pre.ki = v,
            ),
            real_param(
                3,
                "kd_pitch_pre",
                "s",
                "Pitch D gain before separation, rad/(rad/s)",
                d.pre.kd,
                |m| m.ctl.params.pre.kd,
                |m, v| m.ctl.params.pre.kd = v,
            ),
            real_param(
                4,
                "kp_pitch_post",
                "1",
                "Pitch P gain after separation (phase 2)",
                d.post.kp,
                |m| m.ctl.params.post.kp,
                |m, v| m.ctl.params.post.kp = v,
            ),
            real_param(
                5,
                "ki_pitch_post",
                "1/s",
                "Pitch I gain after separation (phase 2)",
                d.post.ki,
                |m| m.ctl.params.post.ki,
                |m, v| m.ctl.params.post.ki = v,
            ),
            real_param(
                6,
                "kd_pitch_post",
                "s",
                "Pitch D gain after separation (phase 2)",
                d.post.kd,
                |m| m.ctl.params.post.kd,
                |m, v| m.ctl.params.post.kd = v,
            ),
            real_param(
                7,
                "td_filter",
                "s",
                "Time constant of the pitch-rate filter (>= 0)",
                d.td_filter,
                |m| m.ctl.params.td_filter,
                |m, v| m.ctl.params.td_filter = v,
            ),
            real_param(
                8,
                "kp_depth",
                "rad/m",
                "Pitch command per m of depth error",
                d.kp_depth,
                |m| m.ctl.params.kp_depth,
                |m, v| m.ctl.params.kp_depth = v,
            ),
            real_param(
                9,
                "pitch_cmd_max",
                "rad",
                "Limit of the depth loop's pitch command (>= 0)",
                d.pitch_cmd_max,
                |m| m.ctl.params.pitch_cmd_max,
                |m, v| m.ctl.params.pitch_cmd_max = v,
            ),
            Variable::new(
                10,
                "depth_loop_enabled",
                VarType::Boolean,
                Causality::Parameter,
                |m: &Autopilot| f64::from(u8::from(m.ctl.params.depth_loop_enabled)),
            )
            .describe("Depth loop adds its correction to eta_cmd (false: eta_cmd alone)")
            .start(0.0)
            .setter(|m, v| m.ctl.params.depth_loop_enabled = v != 0.0),
            real_param(
                11,
                "delta_max",
                "rad",
                "Deflection limit (> 0; assumed 25 deg)",
                d.delta_max,
                |m| m.ctl.params.delta_max,
                |m, v| m.ctl.params.delta_max = v,
            ),
            real_param(
                12,
                "delta_rate_max",
                "rad/s",
                "Deflection rate limit (> 0; assumed 10 deg/s)",
                d.delta_rate_max,
                |m| m.ctl.params.delta_rate_max,
                |m, v| m.ctl.params.delta_rate_max = v,
            ),
            real_param(
                13,
                "rho",
                "kg/m3",
                "Water density",
                d.rho,
                |m| m.ctl.params.rho,
                |m, v| m.ctl.params.rho = v,
            ),
            real_param(
                14,
                "S_ref",
                "m2",
                "Reference area",
                d.s_ref,
                |m| m.ctl.params.s_ref,
                |m, v| m.ctl.params.s_ref = v,
            ),
            real_param(
                15,
                "l_ref",
                "m",
                "Reference length",
                d.l_ref,
                |m| m.ctl.params.l_ref,
                |m, v| m.ctl.params.l_ref = v,
            ),
            real_param(
                16,
                "C_Ldelta",
                "1/rad",
                "Elevator moment coefficient per rad (assumed 0.5)",
                d.c_ldelta,
                |m| m.ctl.params.c_ldelta,
                |m, v| m.ctl.params.c_ldelta = v,
            ),
            real_input(
                17,
                "depth_cmd",
                "m",
                "Depth command",
                1e5,
                |m| m.inputs.depth_cmd,
                |m, v| m.inputs.depth_cmd = v,
            ),
            real_input(
                18,
                "eta_cmd",
                "rad",
                "Pitch command; with the depth loop on, the pitch (e.g. the trim) its correction is added to",
                1e3,
                |m| m.inputs.eta_cmd,
                |m, v| m.inputs.eta_cmd = v,
            ),
            real_input(
                19,
                "eta",
                "rad",
                "Pitch",
                1e3,
                |m| m.inputs.eta,
                |m, v| m.inputs.eta = v,
            ),
            real_input(
                20,
                "etad",
                "rad/s",
                "Pitch rate",
                1e3,
                |m| m.inputs.etad,
                |m, v| m.inputs.etad = v,
            ),
            real_input(
                21,
                "y_u",
                "m",
                "Vertical position (depth = -y_u)",
                1e5,
                |m| m.inputs.y_u,
                |m, v| m.inputs.y_u = v,
            ),
            real_input(
                22,
                "vx_u",
                "m/s",
                "Horizontal speed",
                1e3,
                |m| m.inputs.vx_u,
                |m, v| m.inputs.vx_u = v,
            ),
            real_input(
                23,
                "vy_u",
                "m/s",
                "Vertical speed",
                1e3,
                |m| m.inputs.vy_u,
                |m, v| m.inputs.vy_u = v,
            ),
            real_input(
                24,
                "M_trim",
                "N.m",
                "Trim moment feedforward (the plant's M_elev_trim)",
                1e9,
                |m| m.m_trim,
                |m, v| m.m_trim = v,
            ),
            Variable::new(
                25,
                "phase",
                VarType::Integer,
                Causality::Input,
                |m: &Autopilot| m.inputs.phase as f64,
            )
            .describe("Phase: 0, 1 before separation (gains *_pre), 2 after (gains *_post)")
            .range(Some(0.0), Some(2.0))
            .start(0.0)
            .setter(|m, v| m.inputs.phase = v as i64),
            Variable::new(
                26,
                "M_elev",
                VarType::Real,
                Causality::Output,
                |m: &Autopilot| m.m_elev(),
            )
            .unit("N.m", "")
            .describe("M_trim + 0.5 rho U^2 S_ref l_ref C_Ldelta delta"),
            Variable::new(
                27,
                "delta",
                VarType::Real,
                Causality::Output,
                |m: &Autopilot| m.ctl.out.delta,
            )
            .unit("rad", "")
            .describe("Elevator deflection (held between samples)"),
            Variable::new(
                28,
                "saturated",
                VarType::Boolean,
                Causality::Output,
                |m: &Autopilot| f64::from(u8::from(m.ctl.out.saturated)),
            )
            .describe("Deflection or rate limit active at the last sample"),
            Variable::new(
                29,
                "eta_cmd_out",
                VarType::Real,
                Causality::Output,
                |m: &Autopilot| m.ctl.out.eta_cmd,
            )
            .unit("rad", "")
            .describe("Pitch command in effect at the last sample"),
            real_input(
                30,
                "f_sep",
                "N",
                "Separation force from the launcher (ejection and tank feedforwards)",
                1e9,
                |m| m.inputs.f_sep,
                |m, v| m.inputs.f_sep = v,
            ),
            real_param(
                31,
                "ff_moment_arm",
                "m",
                "Ejection feedforward: moment on the UUV per N of f_sep, nose-up + (0: off)",
                d.ff_moment_arm,
                |m| m.ctl.params.ff_moment_arm,
                |m, v| m.ctl.params.ff_moment_arm = v,
            ),
            real_param(
                32,
                "kd_depth",
                "s.rad/m",
                "Pitch command per m/s of depth-error rate",
                d.kd_depth,
                |m| m.ctl.params.kd_depth,
                |m, v| m.ctl.params.kd_depth = v,
            ),
            Variable::new(
                33,
                "tank_loop_enabled",
                VarType::Boolean,
                Causality::Parameter,
                |m: &Autopilot| f64::from(u8::from(m.ctl.params.tank_loop_enabled)),
            )
            .describe("The tank loop commands q_ballast (false: q_ballast = 0)")
            .start(0.0)
            .setter(|m, v| m.ctl.params.tank_loop_enabled = v != 0.0),
            real_param(
                34,
                "kp_tank",
                "kg/m",
                "Water wanted per m of depth error (+ floods when too shallow)",
                d.kp_tank,
                |m| m.ctl.params.kp_tank,
                |m, v| m.ctl.params.kp_tank = v,
            ),
            real_param(
                35,
                "ki_tank",
                "kg/(m.s)",
                "Water wanted per m s of integrated depth error",
                d.ki_tank,
                |m| m.ctl.params.ki_tank,
                |m, v| m.ctl.params.ki_tank = v,
            ),
            real_param(
                36,
                "kd_tank",
                "kg.s/m",
                "Water wanted per m/s of depth-error rate",
                d.kd_tank,
                |m| m.ctl.params.kd_tank,
                |m, v| m.ctl.params.kd_tank = v,
            ),
            real_param(
                37,
                "q_max",
                "kg/s",
                "Largest tank flow commanded (>= 0; set it to the plant's q_max)",
                d.q_max,
                |m| m.ctl.params.q_max,
                |m, v| m.ctl.params.q_max = v,
            ),
            real_param(
                38,
                "tank_ff_mass",
                "kg",
                "Tank feedforward: water wanted once f_sep > 0, e.g. the TMV's mass (>= 0; 0: off)",
                d.tank_ff_mass,
                |m| m.ctl.params.tank_ff_mass,
                |m, v| m.ctl.params.tank_ff_mass = v,
            ),
            Variable::new(
                39,
                "q_ballast",
                VarType::Real,
                Causality::Output,
                |m: &Autopilot| m.ctl.out.q_ballast,
            )
            .unit("kg/s", "")
            .describe("Commanded tank flow, + floods (the plant's q_ballast input)"),
            Variable::new(
                40,
                "tank_saturated",
                VarType::Boolean,
                Causality::Output,
                |m: &Autopilot| f64::from(u8::from(m.ctl.out.tank_saturated)),
            )
            .describe("Tank command at +-q_max at the last sample"),
            real_input(
                41,
                "m_ballast",
                "kg",
                "Water in the plant's compensating tank (the plant's m_ballast)",
                1e9,
                |m| m.inputs.m_ballast,
                |m, v| m.inputs.m_ballast = v,
            ),
            real_param(
                42,
                "tank_time_constant",
                "s",
                "Time constant from the water wanted to the flow (>= sample_period)",
                d.tank_time_constant,
                |m| m.ctl.params.tank_time_constant,
                |m, v| m.ctl.params.tank_time_constant = v,
            ),
            Variable::new(
                43,
                "k_delta",
                VarType::Real,
                Causality::Output,
                |m: &Autopilot| m.ctl.params.moment_per_rad(m.inputs.speed2()),
            )
            .unit("N.m/rad", "")
            .describe("Elevator authority: moment per rad of deflection at the current inputs' speed"),
            Variable::new(
                44,
                "delta_cmd",
                VarType::Real,
                Causality::Output,
                |m: &Autopilot| m.ctl.out.delta_cmd,
            )
            .unit("rad", "")
            .describe("Deflection the control law asked for at the last sample, before the limits"),
        ]
    }

    fn instantiate(_ctx: &InstantiateContext<'_>, _log: &Logger<'_>) -> Result<Self, ModelError> {
        Ok(Autopilot::default())
    }

    fn enter_initialization_mode(
        &mut self,
        experiment: &Experiment,
        _log: &Logger<'_>,
    ) -> Result<(), ModelError> {
        self.ctl.params.validate()?;
        self.start_time = experiment.start_time;
        Ok(())
    }

    fn exit_initialization_mode(
        &mut self,
        experiment: &Experiment,
        _log: &Logger<'_>,
    ) -> Result<(), ModelError> {
        self.ctl.params.validate()?;
        self.ctl = Controller::new(self.ctl.params);
        self.start_time = experiment.start_time;
        self.next_sample = 0;
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, _log: &Logger<'_>) -> Result<(), StepError> {
        self.step(t, h)
    }

    fn reset(&mut self) {
        *self = Autopilot::default();
    }

    fn save_state(&self) -> Autopilot {
        self.clone()
    }

    fn validate_state(s: &Autopilot) -> Result<(), String> {
        s.ctl.params.validate()?;
        let c = &s.ctl;
        let finite = [
            c.integral,
            c.rate_filtered,
            c.out.delta,
            c.out.eta_cmd,
            c.depth_integral,
            c.out.q_ballast,
            c.out.delta_cmd,
            s.inputs.vx_u,
            s.inputs.vy_u,
            s.inputs.f_sep,
            s.inputs.m_ballast,
            s.m_trim,
        ]
        .iter()
        .chain(
            [
                s.start_time,
                s.inputs.eta,
                s.inputs.etad,
                s.inputs.y_u,
                s.inputs.depth_cmd,
                s.inputs.eta_cmd,
            ]
            .iter(),
        )
        .all(|v| v.is_finite());
        // m_ballast0 is NaN until the tank loop's first sample.
        let m0_ok = c.m_ballast0.is_nan() || c.m_ballast0.is_finite();
        if !finite
            || !m0_ok
            || c.out.delta.abs() > c.params.delta_max
            || c.out.q_ballast.abs() > c.params.q_max
            || !(0..=2).contains(&s.inputs.phase)
        {
            return Err(
                "values must be finite, |delta| <= delta_max, |q_ballast| <= q_max and phase in 0..=2"
                    .into(),
            );
        }
        Ok(())
    }

    fn restore_state(&mut self, s: &Autopilot) {
        *self = s.clone();
    }
}

fmi2_export::export_fmu!(Autopilot);

#[cfg(test)]
mod tests {
    use super::*;

    fn large_error_run(steps: usize) -> (Controller, Vec<Outputs>) {
        let mut c = Controller::new(Params::default());
        let i = Inputs {
            eta_cmd: 1.0,
            eta: -1.0,
            ..Inputs::default()
        };
        let outs = (0..steps).map(|_| c.sample(&i)).collect();
        (c, outs)
    }

    #[test]
    fn deflection_and_rate_limits_hold_at_every_sample() {
        let p = Params::default();
        let (_, outs) = large_error_run(2000);
        let mut prev = 0.0;
        for o in &outs {
            assert!(o.delta.abs() <= p.delta_max);
            assert!((o.delta - prev).abs() <= p.delta_rate_max * p.sample_period * (1.0 + 1e-12));
            prev = o.delta;
        }
        assert_eq!(outs.last().unwrap().delta, p.delta_max);
        assert!(outs.iter().all(|o| o.saturated));
    }

    #[test]
    fn anti_windup_bounds_the_integral() {
        let (c, _) = large_error_run(100_000);
        // Saturated from the first sample: the error never enters the integral.
        assert_eq!(c.integral, 0.0);
    }

    #[test]
    fn pitch_step_on_a_double_integrator_converges() {
        // η̈ = b δ, stepped exactly over each sample (zero-order hold).
        let b = 2.0;
        let mut c = Controller::new(Params::default());
        let t = c.params.sample_period;
        let (mut eta, mut rate) = (0.0, 0.0);
        let mut max_delta: f64 = 0.0;
        for _ in 0..(60.0 / t) as usize {
            let o = c.sample(&Inputs {
                eta_cmd: 0.05,
                eta,
                etad: rate,
                ..Inputs::default()
            });
            max_delta = max_delta.max(o.delta.abs());
            eta += rate * t + 0.5 * b * o.delta * t * t;
            rate += b * o.delta * t;
        }
        assert!((eta - 0.05).abs() < 1e-4, "eta = {eta}");
        assert!(rate.abs() < 1e-4);
        assert!(max_delta <= c.params.delta_max);
    }

    #[test]
    fn depth_loop_commands_nose_down_to_go_deeper_within_its_limit() {
        let mut c = Controller::new(Params {
            depth_loop_enabled: true,
            ..Params::default()
        });
        let o = c.sample(&Inputs {
            depth_cmd: 100.0,
            y_u: -10.0,
            ..Inputs::default()
        });
        assert_eq!(o.eta_cmd, -c.params.pitch_cmd_max);
    }

    #[test]
    fn samples_land_on_multiples_of_the_period() {
        let mut a = Autopilot::default();
        a.inputs.eta_cmd = 1.0;
        a.step(0.0, 0.025).unwrap(); // samples at 0, 0.01, 0.02
        assert_eq!(a.next_sample, 3);
        a.step(0.025, 0.005).unwrap(); // 0.03 is on the end: next step
        assert_eq!(a.next_sample, 3);
        a.step(0.03, 0.01).unwrap();
        assert_eq!(a.next_sample, 4);
    }

    #[test]
    fn ejection_feedforward_opposes_the_reaction_moment() {
        let p = Params {
            ff_moment_arm: 0.01,
            delta_rate_max: 1e3,
            ..Params::default()
        };
        let mut c = Controller::new(p);
        let i = Inputs {
            vx_u: 0.8,
            f_sep: 1e4,
            ..Inputs::default()
        };
        let o = c.sample(&i);
        // k_δ δ = −arm f: the elevator cancels the reaction moment while within its limit.
        let k = p.moment_per_rad(i.speed2());
        assert!((k * o.delta + 0.01 * 1e4).abs() < 1e-9, "{}", k * o.delta);
        assert!(!o.saturated);
    }

    #[test]
    fn tank_feedforward_floods_its_mass_once_fired_and_flow_stays_within_q_max() {
        let p = Params {
            tank_loop_enabled: true,
            tank_ff_mass: 1195.0,
            q_max: 1000.0,
            kp_tank: 500.0,
            ki_tank: 50.0,
            ..Params::default()
        };
        let mut c = Controller::new(p);
        let mut i = Inputs::default();
        for k in 0..1000 {
            i.f_sep = if (10..16).contains(&k) { 1e5 } else { 0.0 };
            let o = c.sample(&i);
            assert!(o.q_ballast.abs() <= p.q_max);
            if k <= 10 {
                // Nothing before the fire; at q_max from the first sample that sees it.
                assert_eq!(o.q_ballast, if k == 10 { p.q_max } else { 0.0 });
            }
            i.m_ballast += o.q_ballast * p.sample_period; // the tank, ṁ = q
        }
        // On depth (e_d = 0) the tank settles on the feedforward's mass: the flood at q_max
        // ends near 0.8 s, and the remaining 9 s close the gap by e^(−9/0.5).
        assert!((i.m_ballast - 1195.0).abs() < 1e-3, "{}", i.m_ballast);
        // Far too shallow: the loop saturates at +q_max and its integral is held.
        i.y_u = 0.0;
        i.depth_cmd = 100.0;
        let before = c.depth_integral;
        let o = c.sample(&i);
        assert_eq!(o.q_ballast, p.q_max);
        assert!(o.tank_saturated);
        assert_eq!(c.depth_integral, before);
    }

    #[test]
    fn a_tank_that_starts_with_water_keeps_it() {
        // Bumpless start: the loop's zero is the water at its first sample.
        let p = Params {
            tank_loop_enabled: true,
            kp_tank: 500.0,
            ki_tank: 50.0,
            ..Params::default()
        };
        let mut c = Controller::new(p);
        let i = Inputs {
            m_ballast: 300.0,
            ..Inputs::default()
        };
        for _ in 0..100 {
            assert_eq!(c.sample(&i).q_ballast, 0.0);
        }
    }

    #[test]
    fn a_tank_time_constant_below_the_sample_period_is_refused() {
        let p = Params {
            tank_time_constant: 0.005,
            ..Params::default()
        };
        let e = p.validate().unwrap_err();
        assert!(e.contains("tank_time_constant"), "{e}");
    }

    #[test]
    fn depth_loop_adds_to_the_pitch_command() {
        let p = Params {
            depth_loop_enabled: true,
            kp_depth: 0.1,
            kd_depth: 0.2,
            ..Params::default()
        };
        let mut c = Controller::new(p);
        let o = c.sample(&Inputs {
            eta_cmd: 0.1,
            depth_cmd: 10.0,
            y_u: -9.9,
            vy_u: 0.05,
            ..Inputs::default()
        });
        // e_d = 0.1 m, ė_d = 0.05 m/s: θ_c = 0.1 − 0.01 − 0.01.
        assert!((o.eta_cmd - 0.08).abs() < 1e-12, "{}", o.eta_cmd);
    }

    #[test]
    fn variables_have_distinct_references_from_zero() {
        for (i, v) in Autopilot::variables().iter().enumerate() {
            assert_eq!(v.value_reference as usize, i, "{}", v.name);
        }
    }
}
