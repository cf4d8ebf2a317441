//! A sampled pitch/depth autopilot with a position- and rate-limited elevator, exported
//! as the `Autopilot` FMU.
//!
//! At each sample t_k = t0 + k T (inputs held since the last communication point):
//!
//! ```text
//! depth loop   θ_c = clamp(−kp_depth (depth_cmd − depth), ±pitch_cmd_max),  depth = −y_u
//!              (θ_c = eta_cmd when depth_loop_enabled is false)
//! pitch PID    e = θ_c − η
//!              q_f ← q_f + T/(td_filter + T) (η̇ − q_f)        (derivative on measurement)
//!              δ_c = kp e + ki I − kd q_f
//! actuator     δ = clamp(clamp(δ_c, δ_prev ± delta_rate_max T), ±delta_max)
//! anti-windup  I ← I + e T unless saturated and e pushes further into the limit
//! moment       M_elev = M_trim + ½ ρ U² S_ref l_ref C_Ldelta δ,   U² = vx_u² + vy_u²
//! ```
//!
//! The gains kp, ki, kd are `*_pre` while `phase` is 0 or 1 and `*_post` when it is 2.
//! The controller is the plain [`Controller`]; [`Autopilot`] adapts it to the layer.

use fmi2_export::{
    Causality, DefaultExperiment, Experiment, InstantiateContext, Logger, Model, ModelError,
    ModelInfo, StepError, VarType, Variable,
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
    /// Whether the depth loop sets the pitch command (else `eta_cmd`).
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
        ];
        for (n, v) in nonneg {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{n} = {v} must be finite and >= 0"));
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
    /// Pitch command when the depth loop is off, rad.
    pub eta_cmd: f64,
    /// Pitch, rad.
    pub eta: f64,
    /// Pitch rate, rad/s.
    pub etad: f64,
    /// Vertical position (depth = −y_u), m.
    pub y_u: f64,
    /// Phase: 0, 1 before separation, 2 after.
    pub phase: i64,
}

/// What the controller gives at a sample.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Outputs {
    /// Deflection, rad.
    pub delta: f64,
    /// Whether the deflection or rate limit is active.
    pub saturated: bool,
    /// Pitch command in effect, rad.
    pub eta_cmd: f64,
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
    /// Outputs of the last sample.
    pub out: Outputs,
}

impl Controller {
    /// A controller at rest (δ = 0).
    pub fn new(params: Params) -> Self {
        Self {
            params,
            integral: 0.0,
            rate_filtered: 0.0,
            out: Outputs::default(),
        }
    }

    /// One sample.
    pub fn sample(&mut self, i: &Inputs) -> Outputs {
        let p = &self.params;
        let t = p.sample_period;
        let g = if i.phase == 2 { p.post } else { p.pre };
        let eta_cmd = if p.depth_loop_enabled {
            let depth = -i.y_u;
            (-p.kp_depth * (i.depth_cmd - depth)).clamp(-p.pitch_cmd_max, p.pitch_cmd_max)
        } else {
            i.eta_cmd
        };
        let e = eta_cmd - i.eta;
        self.rate_filtered += t / (p.td_filter + t) * (i.etad - self.rate_filtered);
        let cmd = g.kp * e + g.ki * self.integral - g.kd * self.rate_filtered;
        let prev = self.out.delta;
        let step = p.delta_rate_max * t;
        let delta = cmd
            .clamp(prev - step, prev + step)
            .clamp(-p.delta_max, p.delta_max);
        let saturated = delta != cmd;
        // Conditional integration: hold the integral while saturated unless the error
        // drives the command back towards the achievable deflection.
        let pushes_out = (cmd - delta) * g.ki * e > 0.0;
        if !(saturated && pushes_out) {
            self.integral += e * t;
        }
        self.out = Outputs {
            delta,
            saturated,
            eta_cmd,
        };
        self.out
    }
}

/// The Autopilot FMU.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Autopilot {
    /// Controller (with its parameters).
    pub ctl: Controller,
    /// Controller inputs.
    pub inputs: Inputs,
    /// Horizontal speed, m/s.
    pub vx_u: f64,
    /// Vertical speed, m/s.
    pub vy_u: f64,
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
            vx_u: 0.0,
            vy_u: 0.0,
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
        let u2 = self.vx_u * self.vx_u + self.vy_u * self.vy_u;
        self.m_trim + self.ctl.params.moment_per_rad(u2) * self.ctl.out.delta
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
    const STATE_VERSION: u32 = 1;

    fn info() -> ModelInfo {
        ModelInfo {
            version: env!("CARGO_PKG_VERSION"),
            license: "MIT OR Apache-2.0",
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
            .describe("Depth loop sets the pitch command (false: the input eta_cmd does)")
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
                "Pitch command (when depth_loop_enabled is false)",
                10.0,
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
                |m| m.vx_u,
                |m, v| m.vx_u = v,
            ),
            real_input(
                23,
                "vy_u",
                "m/s",
                "Vertical speed",
                1e3,
                |m| m.vy_u,
                |m, v| m.vy_u = v,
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
            s.vx_u,
            s.vy_u,
            s.m_trim,
        ]
        .iter()
        .chain([s.start_time, s.inputs.eta, s.inputs.etad, s.inputs.y_u].iter())
        .all(|v| v.is_finite());
        if !finite || c.out.delta.abs() > c.params.delta_max || !(0..=2).contains(&s.inputs.phase) {
            return Err("values must be finite, |delta| <= delta_max and phase in 0..=2".into());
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
    fn variables_have_distinct_references_from_zero() {
        for (i, v) in Autopilot::variables().iter().enumerate() {
            assert_eq!(v.value_reference as usize, i, "{}", v.name);
        }
    }
}
