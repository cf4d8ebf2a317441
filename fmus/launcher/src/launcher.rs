//! The launcher's state: its declared parameters and inputs, when it fired, and the
//! force and impulse it delivers. Free of FFI; this is also the FMU state.
//!
//! The pulse fires at `fire_time`, or at the communication point where the Boolean input
//! `fire` rises, whichever comes first; it fires once. `f_sep` is the force at the end of
//! the step (right-continuous: F at the rising edge, 0 at the falling edge of the
//! rectangle), i.e. the value a master holds over the next step; a master that lands its
//! communication points on the pulse edges (`pulse_start_time`, `pulse_end_time`) hands
//! a piecewise-constant plant input the exact rectangular pulse. The input `f_ext` is
//! added to `f_sep` (and its integral, exact for a piecewise-constant input, to
//! `impulse`).

use records::Range;
use serde::{Deserialize, Serialize};

use crate::pulse::{edge_tol, Pulse, Shape, Table, TABLE_FILE};

records::record! {
    /// The pulse's parameters.
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct Params {
        /// Pulse shape: rectangular (the paper's), half-sine, trapezoid, or the table
        /// resources/pulse_table.csv (time [s] since the start, force [N];
        /// piecewise-linear).
        shape: Shape = Shape::Rectangular;
        /// Peak force F, at most the plant's f_sep bound [paper Table 3: the k_m = 5
        /// pulse, 145600 N].
        pulse_force: f64 = 145_600.0, unit "N", range Range::closed(0.0, 1e8);
        /// Pulse duration T (shape 3: the table's last time instead) [paper Table 3: 0.06 s].
        pulse_duration: f64 = 0.06, unit "s", range Range::open_closed(0.0, 1e3);
        /// Ramp time r of the trapezoid (2 r <= T) [assumed].
        rise_time: f64 = 0.005, unit "s", range Range::closed(0.0, 1e3);
        /// The pulse fires at this time; a time before the start time disables the
        /// timer [paper §4.1: after 0.3 s of steady cruise]; within ±1e6 s (11 days).
        fire_time: f64 = 0.3, unit "s", range Range::closed(-1e6, 1e6);
    }
}

records::record! {
    /// The launcher's inputs.
    #[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
    pub struct Inputs {
        /// A rising edge at a communication point fires the pulse there (if not yet fired).
        fire: bool = false;
        /// Additional force summed into f_sep (within the plant's f_sep range).
        f_ext: f64 = 0.0, unit "N", range Range::closed(-1e8, 1e8);
    }
}

/// The launcher: parameters, inputs, pulse state.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Launcher {
    /// Parameters.
    pub params: Params,
    /// Inputs.
    pub inputs: Inputs,
    /// `fire` at the previous communication point.
    pub fire_prev: bool,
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

impl Launcher {
    /// The pulse of the current parameters. For the table, T is its last time.
    pub fn pulse(&self) -> Pulse<'_> {
        let p = &self.params;
        let table = self.table.as_ref().filter(|_| p.shape == Shape::Table);
        Pulse {
            shape: p.shape,
            force: p.pulse_force,
            duration: table.map_or(p.pulse_duration, Table::duration),
            rise_time: p.rise_time,
            table,
        }
    }

    /// The pulse's start: the firing instant, or the scheduled `fire_time` before it fires.
    pub fn pulse_start_time(&self) -> f64 {
        self.t_fired.unwrap_or(self.params.fire_time)
    }

    /// The pulse's end, `pulse_start_time` + its duration, s.
    pub fn pulse_end_time(&self) -> f64 {
        self.pulse_start_time() + self.pulse().duration
    }

    /// Output `f_sep` at the current time, N.
    pub fn f_sep(&self) -> f64 {
        let pulse = match self.t_fired {
            Some(ts) => self.pulse().force_at(self.time - ts, edge_tol(self.time)),
            None => 0.0,
        };
        pulse + self.inputs.f_ext
    }

    /// Output `impulse` at the current time, N s.
    pub fn impulse(&self) -> f64 {
        let pulse = match self.t_fired {
            Some(ts) => self.pulse().impulse_at(self.time - ts, edge_tol(self.time)),
            None => 0.0,
        };
        pulse + self.ext_impulse
    }

    /// The pulse's next edge after `t` (its start, then its end; beyond the edge
    /// tolerance), s, or None when the pulse is over or will not fire on the timer: the
    /// time event announced to an FMI 3.0 master (`nextEventTime`).
    pub fn next_edge_after(&self, t: f64) -> Option<f64> {
        if self.t_fired.is_none() && !self.timer_armed() {
            return None;
        }
        [self.pulse_start_time(), self.pulse_end_time()]
            .into_iter()
            .find(|&e| e > t + edge_tol(t))
    }

    fn timer_armed(&self) -> bool {
        self.params.fire_time >= self.start_time - edge_tol(self.start_time)
    }

    /// Advance from `t` to `t + h`: fire on a rising edge of `fire` at `t` or when the
    /// timer falls in [t, t + h], then integrate `f_ext` over the step.
    pub fn step(&mut self, t: f64, h: f64) {
        let t_end = t + h;
        let fire = self.inputs.fire;
        if self.t_fired.is_none() {
            if fire && !self.fire_prev {
                self.t_fired = Some(t);
            } else if self.timer_armed() && self.params.fire_time <= t_end + edge_tol(t_end) {
                self.t_fired = Some(self.params.fire_time.max(t));
            }
        }
        self.fire_prev = fire;
        self.ext_impulse += self.inputs.f_ext * h;
        self.time = t_end;
    }

    /// Start at `t0`: the timer fires now when `fire_time` is `t0`.
    pub fn start(&mut self, t0: f64) {
        self.start_time = t0;
        self.time = t0;
        self.t_fired = None;
        self.fire_prev = false;
        self.ext_impulse = 0.0;
        if (self.params.fire_time - t0).abs() <= edge_tol(t0) {
            self.t_fired = Some(t0);
        }
    }

    /// Check the parameters against their declaration and the pulse's relations; the
    /// error names the field (or the table file).
    pub fn validate(&self) -> Result<(), String> {
        self.params
            .check_fields()
            .map_err(|(name, v, why)| format!("{name} = {v} {why}"))?;
        if let Some(t) = &self.table {
            t.validate()
                .map_err(|e| format!("resources/{TABLE_FILE}: {e}"))?;
        }
        self.pulse().validate()
    }

    /// Check a restored launcher: [`validate`](Self::validate), the inputs against
    /// their declaration, finite times and impulse.
    pub fn validate_state(&self) -> Result<(), String> {
        self.validate()?;
        self.inputs
            .check_fields()
            .map_err(|(name, v, why)| format!("input `{name}` = {v} {why}"))?;
        let finite = [self.start_time, self.time, self.ext_impulse]
            .iter()
            .chain(self.t_fired.iter())
            .all(|v| v.is_finite());
        if !finite {
            return Err("start_time, time, t_fired and the impulse must be finite".into());
        }
        Ok(())
    }
}
