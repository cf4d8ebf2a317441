//! The pulse arithmetic: force and exact impulse of one pulse of each shape, and the
//! table of shape 3. Free of FFI.
//!
//! ```text
//! rectangular (shape 0):  f = F                                   0 ≤ τ < T
//! half-sine   (shape 1):  f = F sin(π τ / T)                      0 ≤ τ < T
//! trapezoid   (shape 2):  f = F τ/r, F, F (T − τ)/r               ramps of rise time r
//! table       (shape 3):  f = the piecewise-linear interpolation of resources/pulse_table.csv
//! ```
//!
//! and f = 0 outside; the delivered impulse is the exact integral of the shape.

use serde::{Deserialize, Serialize};

/// The pulse shapes, chosen by name in JSON or by position as the FMU's Integer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Shape {
    /// The paper's rectangular pulse.
    #[default]
    Rectangular,
    /// F sin(π τ / T).
    HalfSine,
    /// Linear ramps of `rise_time` at both ends.
    Trapezoid,
    /// The piecewise-linear [`Table`] shipped in the resources.
    Table,
}

records::choice_enum!(
    Shape,
    "shape",
    [
        Rectangular = "rectangular",
        HalfSine = "half_sine",
        Trapezoid = "trapezoid",
        Table = "table"
    ]
);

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
    /// Check the relations between the pulse's values (each value's own range is its
    /// declaration's, [`crate::launcher::Params`]): a trapezoid's ramps fit in its
    /// duration, a table pulse has a valid table. The error names the field.
    pub fn validate(&self) -> Result<(), String> {
        if self.shape == Shape::Table {
            return match self.table {
                Some(t) => t.validate().map_err(|e| format!("resources/{TABLE_FILE}: {e}")),
                None => Err(format!(
                    "shape = 3 (table) needs resources/{TABLE_FILE}, which was not found at instantiation"
                )),
            };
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
pub fn edge_tol(t: f64) -> f64 {
    1e-12 * t.abs().max(1.0)
}
