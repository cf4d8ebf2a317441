//! The launch tube's separation force f_sep(t), exported as the `Launcher` FMU.
//!
//! One pulse of peak force F and duration T starting at t_s (τ = t − t_s):
//!
//! ```text
//! rectangular (shape 0):  f = F                                   0 ≤ τ < T
//! half-sine   (shape 1):  f = F sin(π τ / T)                      0 ≤ τ < T
//! trapezoid   (shape 2):  f = F τ/r, F, F (T − τ)/r               ramps of rise time r
//! ```
//!
//! and f = 0 outside. The delivered impulse is the exact integral of the shape, so for the
//! whole pulse it is F T, 2 F T / π and F (T − r). The pulse fires at `fire_time`, or at
//! the communication point where the Boolean input `fire` rises, whichever comes first;
//! it fires once. `f_sep` is the force at the end of the step (right-continuous: F at the
//! rising edge, 0 at the falling edge of the rectangle), i.e. the value a master holds
//! over the next step; a master that lands its communication points on the pulse edges
//! (`pulse_start_time`, `pulse_end_time`) hands a piecewise-constant plant input the exact
//! rectangular pulse. The Real input `f_ext` is added to `f_sep` (and its integral, exact
//! for a piecewise-constant input, to `impulse`); it defaults to 0.
//!
//! The pulse arithmetic is the plain [`Pulse`]; [`Launcher`] adapts it to the layer.

use fmi2_export::{
    Causality, DefaultExperiment, Experiment, InstantiateContext, Logger, Model, ModelError,
    ModelInfo, StepError, VarType, Variable,
};
use serde::{Deserialize, Serialize};

/// The pulse shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Shape {
    /// The paper's rectangular pulse.
    Rectangular,
    /// F sin(π τ / T).
    HalfSine,
    /// Linear ramps of `rise_time` at both ends.
    Trapezoid,
}

impl Shape {
    /// The shape of an Integer parameter value (0, 1, 2).
    pub fn from_index(i: i64) -> Option<Shape> {
        match i {
            0 => Some(Shape::Rectangular),
            1 => Some(Shape::HalfSine),
            2 => Some(Shape::Trapezoid),
            _ => None,
        }
    }
}

/// One pulse: shape, peak force F, duration T, ramp time r (trapezoid only).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pulse {
    /// Shape.
    pub shape: Shape,
    /// Peak force F, N.
    pub force: f64,
    /// Duration T, s.
    pub duration: f64,
    /// Rise (and fall) time r of the trapezoid, s.
    pub rise_time: f64,
}

impl Pulse {
    /// Check the parameters; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        if !(self.force.is_finite() && self.force >= 0.0) {
            return Err(format!(
                "pulse_force = {} must be finite and >= 0",
                self.force
            ));
        }
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return Err(format!(
                "pulse_duration = {} must be finite and > 0",
                self.duration
            ));
        }
        if !(self.rise_time.is_finite() && self.rise_time >= 0.0) {
            return Err(format!(
                "rise_time = {} must be finite and >= 0",
                self.rise_time
            ));
        }
        if self.shape == Shape::Trapezoid && 2.0 * self.rise_time > self.duration {
            return Err(format!(
                "rise_time = {} must satisfy 2 rise_time <= pulse_duration = {} for the trapezoid",
                self.rise_time, self.duration
            ));
        }
        Ok(())
    }

    /// τ snapped onto the edges 0 and T when within `tol`.
    fn snap(&self, tau: f64, tol: f64) -> f64 {
        if tau.abs() <= tol {
            0.0
        } else if (tau - self.duration).abs() <= tol {
            self.duration
        } else {
            tau
        }
    }

    /// The force τ after the start (right-continuous at both edges), N.
    pub fn force_at(&self, tau: f64, tol: f64) -> f64 {
        let tau = self.snap(tau, tol);
        let (f, t, r) = (self.force, self.duration, self.rise_time);
        if !(0.0..t).contains(&tau) {
            return 0.0;
        }
        match self.shape {
            Shape::Rectangular => f,
            Shape::HalfSine => f * (std::f64::consts::PI * tau / t).sin(),
            Shape::Trapezoid if r == 0.0 => f,
            Shape::Trapezoid if tau < r => f * tau / r,
            Shape::Trapezoid if tau <= t - r => f,
            Shape::Trapezoid => f * (t - tau) / r,
        }
    }

    /// The impulse delivered from the start up to τ: ∫₀^τ f, exact, N s.
    pub fn impulse_at(&self, tau: f64, tol: f64) -> f64 {
        let (f, t, r) = (self.force, self.duration, self.rise_time);
        let tau = self.snap(tau, tol).clamp(0.0, t);
        match self.shape {
            Shape::Rectangular => f * tau,
            Shape::HalfSine => {
                f * t / std::f64::consts::PI * (1.0 - (std::f64::consts::PI * tau / t).cos())
            }
            Shape::Trapezoid if r == 0.0 => f * tau,
            Shape::Trapezoid if tau <= r => f * tau * tau / (2.0 * r),
            Shape::Trapezoid if tau <= t - r => f * (tau - r / 2.0),
            Shape::Trapezoid => f * (t - r) - f * (t - tau) * (t - tau) / (2.0 * r),
        }
    }

    /// The whole pulse's impulse, N s.
    pub fn total_impulse(&self) -> f64 {
        self.impulse_at(self.duration, 0.0)
    }
}

/// Tolerance for "this time is on that edge": a few ulps of the times involved.
fn edge_tol(t: f64) -> f64 {
    1e-12 * t.abs().max(1.0)
}

/// The Launcher FMU: parameters, input, pulse state and outputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Launcher {
    /// Shape index (0, 1, 2), as set.
    pub shape: i64,
    /// Peak force, N.
    pub pulse_force: f64,
    /// Duration, s.
    pub pulse_duration: f64,
    /// Trapezoid ramp time, s.
    pub rise_time: f64,
    /// Timed firing instant, s (before the start time: the timer never fires).
    pub fire_time: f64,
    /// Input: a rising edge fires now.
    pub fire: bool,
    /// `fire` at the previous communication point.
    pub fire_prev: bool,
    /// Input: an additional force summed into `f_sep`, N.
    pub f_ext: f64,
    /// Start time of the experiment, s.
    pub start_time: f64,
    /// Current time, s.
    pub time: f64,
    /// Start of the pulse once fired, s.
    pub t_fired: Option<f64>,
    /// ∫ f_ext dt so far, N s.
    pub ext_impulse: f64,
}

impl Default for Launcher {
    fn default() -> Self {
        Self {
            shape: 0,
            pulse_force: 145_600.0,
            pulse_duration: 0.06,
            rise_time: 0.005,
            fire_time: 0.3,
            fire: false,
            fire_prev: false,
            f_ext: 0.0,
            start_time: 0.0,
            time: 0.0,
            t_fired: None,
            ext_impulse: 0.0,
        }
    }
}

impl Launcher {
    /// The pulse of the current parameters (an invalid shape index reads as rectangular;
    /// the layer's range check keeps it in 0..=2).
    pub fn pulse(&self) -> Pulse {
        Pulse {
            shape: Shape::from_index(self.shape).unwrap_or(Shape::Rectangular),
            force: self.pulse_force,
            duration: self.pulse_duration,
            rise_time: self.rise_time,
        }
    }

    /// The pulse's start: the firing instant, or the scheduled `fire_time` before it fires.
    pub fn pulse_start_time(&self) -> f64 {
        self.t_fired.unwrap_or(self.fire_time)
    }

    /// Output `f_sep` at the current time, N.
    pub fn f_sep(&self) -> f64 {
        let pulse = match self.t_fired {
            Some(ts) => self.pulse().force_at(self.time - ts, edge_tol(self.time)),
            None => 0.0,
        };
        pulse + self.f_ext
    }

    /// Output `impulse` at the current time, N s.
    pub fn impulse(&self) -> f64 {
        let pulse = match self.t_fired {
            Some(ts) => self.pulse().impulse_at(self.time - ts, edge_tol(self.time)),
            None => 0.0,
        };
        pulse + self.ext_impulse
    }

    fn timer_armed(&self) -> bool {
        self.fire_time >= self.start_time - edge_tol(self.start_time)
    }

    /// Advance from `t` to `t + h`: fire on a rising edge of `fire` at `t` or when the
    /// timer falls in [t, t + h], then integrate `f_ext` over the step.
    pub fn step(&mut self, t: f64, h: f64) {
        let t_end = t + h;
        if self.t_fired.is_none() {
            if self.fire && !self.fire_prev {
                self.t_fired = Some(t);
            } else if self.timer_armed() && self.fire_time <= t_end + edge_tol(t_end) {
                self.t_fired = Some(self.fire_time.max(t));
            }
        }
        self.fire_prev = self.fire;
        self.ext_impulse += self.f_ext * h;
        self.time = t_end;
    }

    /// Start at `t0`: the timer fires now when `fire_time` is `t0`.
    pub fn start(&mut self, t0: f64) {
        self.start_time = t0;
        self.time = t0;
        self.t_fired = None;
        self.fire_prev = false;
        self.ext_impulse = 0.0;
        if (self.fire_time - t0).abs() <= edge_tol(t0) {
            self.t_fired = Some(t0);
        }
    }
}

fn positive(v: f64) -> Result<(), String> {
    if v > 0.0 {
        Ok(())
    } else {
        Err("must be > 0".into())
    }
}

impl Model for Launcher {
    type State = Launcher;
    const STATE_VERSION: u32 = 1;

    fn info() -> ModelInfo {
        ModelInfo {
            version: env!("CARGO_PKG_VERSION"),
            license: "MIT OR Apache-2.0",
            default_experiment: Some(DefaultExperiment {
                start_time: 0.0,
                stop_time: 1.0,
                step_size: 0.001,
            }),
            ..ModelInfo::new(
                "Launcher",
                "Separation force f_sep(t) of the launch tube: one rectangular, half-sine or trapezoid pulse",
                format!("fmu-launcher {}", env!("CARGO_PKG_VERSION")),
            )
        }
    }

    fn variables() -> Vec<Variable<Self>> {
        let d = Launcher::default();
        vec![
            Variable::new(0, "shape", VarType::Integer, Causality::Parameter, |m: &Launcher| {
                m.shape as f64
            })
            .describe("Pulse shape: 0 rectangular (the paper's), 1 half-sine, 2 trapezoid")
            .range(Some(0.0), Some(2.0))
            .start(0.0)
            .setter(|m, v| m.shape = v as i64),
            Variable::new(1, "pulse_force", VarType::Real, Causality::Parameter, |m: &Launcher| {
                m.pulse_force
            })
            .unit("N", "")
            .describe("Peak force F (>= 0; 145600 N is the paper's k_m = 5 pulse)")
            .range(Some(0.0), Some(1e9))
            .start(d.pulse_force)
            .setter(|m, v| m.pulse_force = v),
            Variable::new(2, "pulse_duration", VarType::Real, Causality::Parameter, |m: &Launcher| {
                m.pulse_duration
            })
            .unit("s", "")
            .describe("Pulse duration T (> 0)")
            .range(Some(0.0), Some(1e3))
            .check(positive)
            .start(d.pulse_duration)
            .setter(|m, v| m.pulse_duration = v),
            Variable::new(3, "rise_time", VarType::Real, Causality::Parameter, |m: &Launcher| {
                m.rise_time
            })
            .unit("s", "")
            .describe("Ramp time r of the trapezoid (2 r <= T)")
            .range(Some(0.0), Some(1e3))
            .start(d.rise_time)
            .setter(|m, v| m.rise_time = v),
            Variable::new(4, "fire_time", VarType::Real, Causality::Parameter, |m: &Launcher| {
                m.fire_time
            })
            .unit("s", "")
            .describe("The pulse fires at this time (a time before the start time disables the timer)")
            .range(Some(-1e9), Some(1e9))
            .start(d.fire_time)
            .setter(|m, v| m.fire_time = v),
            Variable::new(5, "fire", VarType::Boolean, Causality::Input, |m: &Launcher| {
                f64::from(u8::from(m.fire))
            })
            .describe("A rising edge at a communication point fires the pulse there (if not yet fired)")
            .start(0.0)
            .setter(|m, v| m.fire = v != 0.0),
            Variable::new(6, "f_ext", VarType::Real, Causality::Input, |m: &Launcher| m.f_ext)
                .unit("N", "")
                .describe("Additional force summed into f_sep (default 0)")
                .range(Some(-1e9), Some(1e9))
                .start(0.0)
                .setter(|m, v| m.f_ext = v),
            Variable::new(7, "f_sep", VarType::Real, Causality::Output, |m: &Launcher| m.f_sep())
                .unit("N", "")
                .describe("Separation force at the end of the step (right-continuous at the pulse edges)"),
            Variable::new(8, "impulse", VarType::Real, Causality::Output, |m: &Launcher| {
                m.impulse()
            })
            .unit("N.s", "")
            .describe("Impulse delivered so far: the exact integral of f_sep"),
            Variable::new(9, "fired", VarType::Boolean, Causality::Output, |m: &Launcher| {
                f64::from(u8::from(m.t_fired.is_some()))
            })
            .describe("Whether the pulse has fired"),
            Variable::new(10, "pulse_start_time", VarType::Real, Causality::Output, |m: &Launcher| {
                m.pulse_start_time()
            })
            .unit("s", "")
            .variability(fmi2_export::Variability::Discrete)
            .describe("Start of the pulse (fire_time until it fires); land a communication point here"),
            Variable::new(11, "pulse_end_time", VarType::Real, Causality::Output, |m: &Launcher| {
                m.pulse_start_time() + m.pulse_duration
            })
            .unit("s", "")
            .variability(fmi2_export::Variability::Discrete)
            .describe("End of the pulse (pulse_start_time + pulse_duration); land a communication point here"),
        ]
    }

    fn instantiate(_ctx: &InstantiateContext<'_>, _log: &Logger<'_>) -> Result<Self, ModelError> {
        Ok(Launcher::default())
    }

    fn enter_initialization_mode(
        &mut self,
        experiment: &Experiment,
        _log: &Logger<'_>,
    ) -> Result<(), ModelError> {
        self.pulse().validate()?;
        self.start(experiment.start_time);
        Ok(())
    }

    fn exit_initialization_mode(
        &mut self,
        experiment: &Experiment,
        _log: &Logger<'_>,
    ) -> Result<(), ModelError> {
        self.pulse().validate()?;
        self.start(experiment.start_time);
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, _log: &Logger<'_>) -> Result<(), StepError> {
        self.step(t, h);
        Ok(())
    }

    fn reset(&mut self) {
        *self = Launcher::default();
    }

    fn save_state(&self) -> Launcher {
        self.clone()
    }

    fn validate_state(s: &Launcher) -> Result<(), String> {
        let finite = [
            s.pulse_force,
            s.pulse_duration,
            s.rise_time,
            s.fire_time,
            s.f_ext,
        ]
        .iter()
        .chain([s.start_time, s.time, s.ext_impulse].iter())
        .chain(s.t_fired.iter())
        .all(|v| v.is_finite());
        if !finite {
            return Err("values must be finite".into());
        }
        if Shape::from_index(s.shape).is_none() {
            return Err(format!("shape = {} is not 0, 1 or 2", s.shape));
        }
        s.pulse().validate()
    }

    fn restore_state(&mut self, s: &Launcher) {
        *self = s.clone();
    }
}

fmi2_export::export_fmu!(Launcher);

#[cfg(test)]
mod tests {
    use super::*;

    fn pulse(shape: Shape) -> Pulse {
        Pulse {
            shape,
            force: 145_600.0,
            duration: 0.06,
            rise_time: 0.005,
        }
    }

    #[test]
    fn total_impulses_are_exact() {
        let (f, t) = (145_600.0, 0.06);
        assert_eq!(pulse(Shape::Rectangular).total_impulse(), f * t);
        let hs = pulse(Shape::HalfSine).total_impulse();
        assert!((hs - 2.0 / std::f64::consts::PI * f * t).abs() <= 1e-12 * hs);
        let tr = pulse(Shape::Trapezoid).total_impulse();
        assert!((tr - f * (t - 0.005)).abs() <= 1e-12 * tr);
    }

    #[test]
    fn impulse_is_the_integral_of_the_force() {
        for shape in [Shape::Rectangular, Shape::HalfSine, Shape::Trapezoid] {
            let p = pulse(shape);
            let n = 60_000;
            let dt = 0.08 / n as f64;
            let mut sum = 0.0;
            for k in 0..n {
                let tau = (k as f64 + 0.5) * dt - 0.01;
                sum += p.force_at(tau, 0.0) * dt;
                let exact = p.impulse_at(tau + dt / 2.0, 0.0);
                assert!(
                    (sum - exact).abs() <= 1e-3 * p.total_impulse() + 1e-9,
                    "{shape:?} {tau}"
                );
            }
        }
    }

    #[test]
    fn edges_are_right_continuous() {
        let p = pulse(Shape::Rectangular);
        assert_eq!(p.force_at(0.0, 0.0), 145_600.0);
        assert_eq!(p.force_at(0.06, 0.0), 0.0);
        assert_eq!(p.force_at(-1e-18, 1e-12), 145_600.0);
        assert_eq!(p.force_at(0.06 - 1e-17, 1e-12), 0.0);
    }

    #[test]
    fn validation_names_the_field() {
        let mut p = pulse(Shape::Trapezoid);
        p.rise_time = 0.031;
        assert!(p.validate().unwrap_err().contains("rise_time"));
        p.shape = Shape::Rectangular;
        assert!(p.validate().is_ok());
        p.duration = 0.0;
        assert!(p.validate().unwrap_err().contains("pulse_duration"));
        p.duration = 0.06;
        p.force = -1.0;
        assert!(p.validate().unwrap_err().contains("pulse_force"));
    }

    #[test]
    fn fires_once_on_the_timer_or_a_rising_edge() {
        let mut l = Launcher::default();
        l.start(0.0);
        let h = 1e-3;
        let mut fired_at = None;
        for k in 0..400 {
            l.step(k as f64 * h, h);
            if fired_at.is_none() && l.t_fired.is_some() {
                fired_at = Some(k);
            }
        }
        assert_eq!(l.t_fired, Some(0.3));
        assert_eq!(l.impulse(), 145_600.0 * 0.06);
        // A rising edge before the timer fires at that communication point, once.
        let mut l = Launcher::default();
        l.start(0.0);
        l.step(0.0, 0.1);
        l.fire = true;
        l.step(0.1, 0.1);
        assert_eq!(l.t_fired, Some(0.1));
        l.fire = false;
        l.step(0.2, 0.1);
        l.fire = true;
        l.step(0.3, 0.1);
        assert_eq!(l.t_fired, Some(0.1));
        assert_eq!(l.f_sep(), 0.0);
    }

    #[test]
    fn variables_have_distinct_references_from_zero() {
        let vars = Launcher::variables();
        for (i, v) in vars.iter().enumerate() {
            assert_eq!(v.value_reference as usize, i, "{}", v.name);
        }
    }
}
