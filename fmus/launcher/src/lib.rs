//! The launch tube's separation force f_sep(t), exported as the `Launcher` FMU.
//!
//! One pulse of peak force F and duration T starting at t_s (τ = t − t_s):
//!
//! ```text
//! rectangular (shape 0):  f = F                                   0 ≤ τ < T
//! half-sine   (shape 1):  f = F sin(π τ / T)                      0 ≤ τ < T
//! trapezoid   (shape 2):  f = F τ/r, F, F (T − τ)/r               ramps of rise time r
//! table       (shape 3):  f = the piecewise-linear interpolation of resources/pulse_table.csv
//! ```
//!
//! and f = 0 outside. The delivered impulse is the exact integral of the shape, so for the
//! whole pulse it is F T, 2 F T / π, F (T − r), and the trapezoid sum of the table (exact
//! for a piecewise-linear force). The table ([`Table`]) is read from the FMU's resources
//! at instantiation; its times are τ in s, its forces N (`pulse_force`,
//! `pulse_duration` and `rise_time` do not apply: the duration is its last time).
//!
//! The pulse fires at `fire_time`, or at the communication point where the Boolean input
//! `fire` rises, whichever comes first; it fires once. `f_sep` is the force at the end of the step (right-continuous: F at the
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
    /// The piecewise-linear [`Table`] shipped in the resources.
    Table,
}

impl Shape {
    /// The shape of an Integer parameter value (0, 1, 2, 3).
    pub fn from_index(i: i64) -> Option<Shape> {
        match i {
            0 => Some(Shape::Rectangular),
            1 => Some(Shape::HalfSine),
            2 => Some(Shape::Trapezoid),
            3 => Some(Shape::Table),
            _ => None,
        }
    }
}

/// The file in the FMU's `resources/` that holds the table of shape 3.
pub const TABLE_FILE: &str = "pulse_table.csv";

/// A force table f(τ): points (τ_i, f_i) with τ_0 ≥ 0, non-decreasing times (a time
/// given twice is a jump, the second value holding from it on), forces ≥ 0;
/// piecewise-linear between the points and 0 before τ_0 and from the last time on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Table {
    /// The points (τ in s, f in N).
    pub points: Vec<(f64, f64)>,
}

impl Table {
    /// Parse CSV text: two comma-separated columns, time [s] and force [N]; blank lines
    /// and lines starting with `#` are skipped, and so is a first line that is not
    /// numeric (a header). The error names the line.
    pub fn parse(text: &str) -> Result<Table, String> {
        let mut points = Vec::new();
        let mut seen_data = false;
        for (i, raw) in text.trim_start_matches('\u{feff}').lines().enumerate() {
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let cols: Vec<&str> = line.split(',').map(str::trim).collect();
            let nums: Vec<Option<f64>> = cols.iter().map(|c| c.parse::<f64>().ok()).collect();
            if !seen_data && nums.iter().all(Option::is_none) {
                seen_data = true; // the header
                continue;
            }
            seen_data = true;
            match (cols.len(), nums.as_slice()) {
                (2, [Some(t), Some(f)]) => points.push((*t, *f)),
                _ => {
                    return Err(format!(
                        "line {}: expected two numbers `time, force`, found `{line}`",
                        i + 1
                    ))
                }
            }
        }
        let table = Table { points };
        table.validate()?;
        Ok(table)
    }

    /// Check the points; the error names the offending row (1-based among the points).
    pub fn validate(&self) -> Result<(), String> {
        let p = &self.points;
        if p.len() < 2 {
            return Err(format!("needs at least 2 points, has {}", p.len()));
        }
        for (k, &(t, f)) in p.iter().enumerate() {
            if !(t.is_finite() && f.is_finite()) {
                return Err(format!("point {}: ({t}, {f}) must be finite", k + 1));
            }
            if t < 0.0 {
                return Err(format!("point {}: time {t} must be >= 0", k + 1));
            }
            if f < 0.0 {
                return Err(format!("point {}: force {f} must be >= 0", k + 1));
            }
            if k > 0 && t < p[k - 1].0 {
                return Err(format!(
                    "point {}: time {t} is before the previous {}",
                    k + 1,
                    p[k - 1].0
                ));
            }
            if k > 1 && t == p[k - 2].0 {
                return Err(format!(
                    "point {}: time {t} is given more than twice",
                    k + 1
                ));
            }
        }
        if p[p.len() - 1].0 <= p[0].0 {
            return Err("the times must span a positive duration".into());
        }
        Ok(())
    }

    /// The last time: the pulse's duration, s.
    pub fn duration(&self) -> f64 {
        self.points[self.points.len() - 1].0
    }

    /// τ snapped onto a point's time when within `tol` (so a master's communication
    /// point on a knot sees the knot's right-hand value).
    fn snap(&self, tau: f64, tol: f64) -> f64 {
        let i = self.points.partition_point(|&(t, _)| t < tau);
        for j in [i.wrapping_sub(1), i] {
            if let Some(&(t, _)) = self.points.get(j) {
                if (tau - t).abs() <= tol {
                    return t;
                }
            }
        }
        tau
    }

    /// The segment [τ_i, τ_i+1) holding τ (τ_0 ≤ τ < last time) and the force there.
    fn segment(&self, tau: f64) -> Option<(usize, f64)> {
        let p = &self.points;
        if !(tau >= p[0].0 && tau < self.duration()) {
            return None;
        }
        let i = p.partition_point(|&(t, _)| t <= tau) - 1; // the last point at or before τ
        let ((t0, f0), (t1, f1)) = (p[i], p[i + 1]);
        Some((i, f0 + (f1 - f0) * (tau - t0) / (t1 - t0)))
    }

    /// The force τ after the start (right-continuous), N.
    pub fn force_at(&self, tau: f64, tol: f64) -> f64 {
        self.segment(self.snap(tau, tol)).map_or(0.0, |(_, f)| f)
    }

    /// ∫₀^τ f, exact for the piecewise-linear force (the trapezoid rule per segment), N s.
    pub fn impulse_at(&self, tau: f64, tol: f64) -> f64 {
        let tau = self.snap(tau, tol);
        let p = &self.points;
        let whole = |n: usize| -> f64 {
            p.windows(2)
                .take(n)
                .map(|w| (w[1].0 - w[0].0) * (w[0].1 + w[1].1) / 2.0)
                .sum()
        };
        match self.segment(tau) {
            None if tau < p[0].0 => 0.0,
            None => whole(p.len() - 1),
            Some((i, f)) => whole(i) + (tau - p[i].0) * (p[i].1 + f) / 2.0,
        }
    }
}

/// One pulse: shape, peak force F, duration T, ramp time r (trapezoid only), and the
/// table (shape 3 only; then T is the table's last time).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pulse<'a> {
    /// Shape.
    pub shape: Shape,
    /// Peak force F, N.
    pub force: f64,
    /// Duration T, s.
    pub duration: f64,
    /// Rise (and fall) time r of the trapezoid, s.
    pub rise_time: f64,
    /// The table of shape 3.
    pub table: Option<&'a Table>,
}

impl Pulse<'_> {
    /// Check the parameters; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        if self.shape == Shape::Table {
            return match self.table {
                Some(t) => t.validate().map_err(|e| format!("resources/{TABLE_FILE}: {e}")),
                None => Err(format!(
                    "shape = 3 (table) needs resources/{TABLE_FILE}, which was not found at instantiation"
                )),
            };
        }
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
        if let (Shape::Table, Some(table)) = (self.shape, self.table) {
            return table.force_at(tau, tol);
        }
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
            Shape::Table => 0.0, // no table: refused at initialization
        }
    }

    /// The impulse delivered from the start up to τ: ∫₀^τ f, exact, N s.
    pub fn impulse_at(&self, tau: f64, tol: f64) -> f64 {
        if let (Shape::Table, Some(table)) = (self.shape, self.table) {
            return table.impulse_at(tau, tol);
        }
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
            Shape::Table => 0.0,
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
    /// The table of shape 3, from resources/pulse_table.csv at instantiation.
    pub table: Option<Table>,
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
            table: None,
        }
    }
}

impl Launcher {
    /// The pulse of the current parameters (an invalid shape index reads as rectangular;
    /// the layer's range check keeps it in 0..=3). For the table, T is its last time.
    pub fn pulse(&self) -> Pulse<'_> {
        let shape = Shape::from_index(self.shape).unwrap_or(Shape::Rectangular);
        let table = self.table.as_ref().filter(|_| shape == Shape::Table);
        Pulse {
            shape,
            force: self.pulse_force,
            duration: table.map_or(self.pulse_duration, Table::duration),
            rise_time: self.rise_time,
            table,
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
    // 2: the table of shape 3 is part of the state.
    const STATE_VERSION: u32 = 2;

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
                "Separation force f_sep(t) of the launch tube: one rectangular, half-sine, trapezoid or tabulated pulse",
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
            .describe("Pulse shape: 0 rectangular (the paper's), 1 half-sine, 2 trapezoid, 3 table (resources/pulse_table.csv: time [s] since the start, force [N]; piecewise-linear)")
            .range(Some(0.0), Some(3.0))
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
            .describe("Pulse duration T (> 0; shape 3: the table's last time instead)")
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
                m.pulse_start_time() + m.pulse().duration
            })
            .unit("s", "")
            .variability(fmi2_export::Variability::Discrete)
            .describe("End of the pulse (pulse_start_time + its duration); land a communication point here"),
        ]
    }

    fn instantiate(ctx: &InstantiateContext<'_>, _log: &Logger<'_>) -> Result<Self, ModelError> {
        let table = match &ctx.resource_dir {
            Some(dir) => load_table(&dir.join(TABLE_FILE))?,
            None => None,
        };
        Ok(Launcher {
            table,
            ..Launcher::default()
        })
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
        // The table stays: it was read at instantiation.
        let table = self.table.take();
        *self = Launcher {
            table,
            ..Launcher::default()
        };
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
            return Err(format!("shape = {} is not 0, 1, 2 or 3", s.shape));
        }
        if let Some(t) = &s.table {
            t.validate()?;
        }
        s.pulse().validate()
    }

    fn restore_state(&mut self, s: &Launcher) {
        *self = s.clone();
    }
}

/// The table in `path`, None if there is no such file; an unreadable or invalid file
/// is an error naming it (the FMU was shipped broken).
fn load_table(path: &std::path::Path) -> Result<Option<Table>, ModelError> {
    match std::fs::read_to_string(path) {
        Ok(text) => Table::parse(&text)
            .map(Some)
            .map_err(|e| ModelError(format!("{}: {e}", path.display()))),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(ModelError(format!("cannot read {}: {e}", path.display()))),
    }
}

fmi2_export::export_fmu!(Launcher);

#[cfg(test)]
mod tests {
    use super::*;

    fn pulse(shape: Shape) -> Pulse<'static> {
        Pulse {
            shape,
            force: 145_600.0,
            duration: 0.06,
            rise_time: 0.005,
            table: None,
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

    fn table(text: &str) -> Table {
        Table::parse(text).unwrap()
    }

    #[test]
    fn table_parses_header_comments_and_names_bad_lines() {
        let t = table("# c\n\ntime, force\n0, 0\n0.01, 10\n");
        assert_eq!(t.points, vec![(0.0, 0.0), (0.01, 10.0)]);
        let e = Table::parse("time,force\n0,0\n0.1,x\n").unwrap_err();
        assert!(e.contains("line 3"), "{e}");
        let e = Table::parse("0,0\n0.1,1,2\n").unwrap_err();
        assert!(e.contains("line 2"), "{e}");
        for (bad, what) in [
            ("0,0\n", "at least 2"),
            ("0.2,0\n0.1,1\n", "before the previous"),
            ("-0.1,0\n0.1,1\n", ">= 0"),
            ("0,0\n0.1,-1\n", "force"),
            ("0,0\n0.1,1\n0.1,2\n0.1,3\n", "more than twice"),
            ("0.1,0\n0.1,1\n", "positive duration"),
            ("0,0\n0.1,inf\n", "finite"),
        ] {
            let e = Table::parse(bad).unwrap_err();
            assert!(e.contains(what), "{bad:?}: {e}");
        }
    }

    #[test]
    fn table_is_piecewise_linear_with_jumps_and_its_impulse_exact() {
        // A step up at 0.01 (a time given twice), a ramp down to 0.03, a tail.
        let t = table("0,0\n0.01,100\n0.01,300\n0.03,100\n0.05,100\n");
        assert_eq!(t.duration(), 0.05);
        assert_eq!(t.force_at(-0.001, 0.0), 0.0);
        assert_eq!(t.force_at(0.005, 0.0), 50.0);
        assert_eq!(t.force_at(0.01, 0.0), 300.0); // right-continuous at the jump
        assert_eq!(t.force_at(0.01 - 1e-15, 1e-12), 300.0);
        assert!((t.force_at(0.02, 0.0) - 200.0).abs() < 1e-9);
        assert_eq!(t.force_at(0.05, 0.0), 0.0); // 0 from the last time on
        let total = 0.01 * 100.0 / 2.0 + 0.02 * (300.0 + 100.0) / 2.0 + 0.02 * 100.0;
        assert!((t.impulse_at(1.0, 0.0) - total).abs() <= 1e-12 * total);
        assert!((t.impulse_at(0.02, 0.0) - (0.5 + 0.01 * (300.0 + 200.0) / 2.0)).abs() < 1e-12);
        assert_eq!(t.impulse_at(-1.0, 0.0), 0.0);
        // The integral of the force, by a fine midpoint sum.
        let n = 50_000;
        let dt = 0.06 / n as f64;
        let mut sum = 0.0;
        for k in 0..n {
            sum += t.force_at((k as f64 + 0.5) * dt, 0.0) * dt;
            let exact = t.impulse_at((k + 1) as f64 * dt, 0.0);
            assert!((sum - exact).abs() <= 1e-3 * total, "{k}");
        }
    }

    #[test]
    fn the_shipped_table_is_the_default_trapezoid() {
        let t = table(include_str!("../resources/pulse_table.csv"));
        let l = Launcher {
            shape: 3,
            table: Some(t),
            ..Launcher::default()
        };
        let p = l.pulse();
        assert_eq!(p.duration, 0.06);
        assert!(p.validate().is_ok());
        let trap = pulse(Shape::Trapezoid);
        assert!((p.total_impulse() - trap.total_impulse()).abs() <= 1e-12 * trap.total_impulse());
        for k in 0..=700 {
            let tau = k as f64 * 1e-4 - 0.005;
            assert!(
                (p.force_at(tau, 0.0) - trap.force_at(tau, 0.0)).abs() <= 1e-9,
                "{tau}"
            );
        }
        // Without a table, shape 3 is refused naming the file.
        let l = Launcher {
            shape: 3,
            ..Launcher::default()
        };
        assert!(l.pulse().validate().unwrap_err().contains(TABLE_FILE));
    }

    #[test]
    fn variables_have_distinct_references_from_zero() {
        let vars = Launcher::variables();
        for (i, v) in vars.iter().enumerate() {
            assert_eq!(v.value_reference as usize, i, "{}", v.name);
        }
    }
}
