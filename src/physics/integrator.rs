//! Error-controlled explicit Runge–Kutta integration: Dormand–Prince 8(5,3) with its
//! 7th-order dense output (Hairer, Nørsett & Wanner, *Solving Ordinary Differential
//! Equations I*, §II.10; the algorithm of Hairer's `dop853`).
//!
//! One accepted step from (t, y) with f0 = f(t, y):
//!
//! ```text
//! k_0 = f0,  k_i = f(t + c_i h, y + h Σ_{j<i} a_ij k_j)  (i = 1..11)
//! y_new = y + h Σ_{j<12} b_j k_j,                 k_12 = f(t + h, y_new)  (FSAL)
//! err = |h| ‖e5·k/sc‖² / sqrt(N (‖e5·k/sc‖² + 0.01 ‖e3·k/sc‖²)),  sc_i = atol + rtol max(|y_i|, |y_new,i|)
//! ```
//!
//! accepted when err ≤ 1; the next step is h·clamp(0.9 err^(−1/8), 0.2, 10).
//! A step attempt costs 11 evaluations (k_1 … k_11; the error estimate needs no more).
//! The last one, k_12 = f(t + h, y_new), is the next step's f0 only when nothing changes
//! at t + h; it is evaluated when first asked for ([`Step::f1`]), so a step that ends
//! where the inputs change (a controller's communication point) does not pay for it.
//! The dense output costs three more evaluations (and k_12) and is built only when asked
//! for (the event locator needs it only in steps where an event function changes sign).

#[allow(clippy::excessive_precision, clippy::unreadable_literal)]
#[path = "dop853_tableau.rs"]
mod tableau;
use tableau::{A, C, D, E3_B0, E3_B11, E3_B8, E5};

use serde::{Deserialize, Serialize};
use thiserror::Error;

const SAFETY: f64 = 0.9;
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 10.0;
/// Rejected-step limit before giving up on one step.
const MAX_REJECTIONS: u32 = 60;

/// Why a step could not be taken.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum IntegrationError {
    /// The step size fell below 10⁻¹⁴ max(|t|, 1) s, or more than 60 rejections in a row
    /// were needed: the equations are too stiff or singular at t.
    #[error("step size underflow at t = {t} s (h = {h} s): the equations are too stiff or singular here")]
    StepSizeUnderflow {
        /// Time of the step's start, s.
        t: f64,
        /// The last step size tried or proposed, s.
        h: f64,
    },
    /// The error estimate stays NaN or infinite as the step shrinks: the right-hand side
    /// or the new state is not finite.
    #[error("the right-hand side is not finite at t = {t} s")]
    NotFinite {
        /// Time of the step's start, s.
        t: f64,
    },
    /// One more attempt (11 evaluations) would take the controller's count of
    /// right-hand-side evaluations past the caller's bound.
    #[error("the bound of {limit} right-hand-side evaluations is reached at t = {t} s")]
    WorkLimit {
        /// Time of the step's start, s.
        t: f64,
        /// The bound on [`Controller::n_rhs`].
        limit: u64,
    },
}

/// Step-size controller state; carried across calls so that the way a caller chops
/// time does not change the step sequence more than necessary.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Controller {
    /// Relative tolerance in the error scale sc_i = atol + rtol max(|y_i|, |y_new,i|).
    pub rtol: f64,
    /// Absolute tolerance in the error scale, in the units of each state component.
    pub atol: f64,
    /// Proposed size of the next step, s (0: choose one from the derivatives).
    pub h_next: f64,
    /// Largest step allowed, s.
    pub h_max: f64,
    /// Right-hand-side evaluations so far (a step attempt costs 11, its end derivative
    /// [`Step::f1`] 1, a dense output 3).
    pub n_rhs: u64,
    /// Accepted steps so far.
    pub n_accepted: u64,
    /// Rejected step attempts so far (error above tolerance, or a non-finite result).
    pub n_rejected: u64,
}

impl Controller {
    /// A fresh controller with the given tolerances: no step proposed yet (the first step
    /// size is chosen from the derivatives), no step limit, zero counters.
    pub fn new(rtol: f64, atol: f64) -> Self {
        Self {
            rtol,
            atol,
            h_next: 0.0,
            h_max: f64::INFINITY,
            n_rhs: 0,
            n_accepted: 0,
            n_rejected: 0,
        }
    }
}

/// One accepted step, with what the dense output needs.
#[derive(Debug, Clone)]
pub struct Step<const N: usize> {
    /// Start time of the step, s.
    pub t0: f64,
    /// Step size, s (the step ends at t0 + h, up to rounding: see [`Step::t1`]).
    pub h: f64,
    /// End time: exactly the `t_end` asked for when the step was clipped to land on it
    /// (t0 + (t_end − t0) need not round back to t_end), else t0 + h.
    end: f64,
    /// State at t0.
    pub y0: [f64; N],
    /// 8th-order state at t0 + h.
    pub y1: [f64; N],
    /// The stages k_0 … k_15; k_12 = f(t0 + h, y1) once `has_f1`, k_13 … k_15 are the
    /// dense output's and stay in [`Step::dense`]'s copy.
    k: [[f64; N]; 16],
    /// Whether k_12 = f(t0 + h, y1) has been evaluated.
    has_f1: bool,
}

/// The 7th-order interpolant over one step: y(t0 + θh) = y0 + Σ rows (Horner in θ, 1−θ).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(into = "DenseRepr", try_from = "DenseRepr")]
pub struct Dense<const N: usize> {
    t0: f64,
    h: f64,
    y0: [f64; N],
    rows: [[f64; N]; 7],
}

impl<const N: usize> Dense<N> {
    /// Start and end of the interval it covers, s.
    pub fn interval(&self) -> (f64, f64) {
        (self.t0, self.t0 + self.h)
    }

    /// Whether every coefficient is finite and at most `bound` in magnitude, and the
    /// interval is a forward one (a check for data from outside, e.g. a restored state).
    pub fn is_plausible(&self, bound: f64) -> bool {
        let ok = |v: &f64| v.is_finite() && v.abs() <= bound;
        self.t0.is_finite()
            && self.h > 0.0
            && self.h.is_finite()
            && self.y0.iter().all(ok)
            && self.rows.iter().flatten().all(ok)
    }
}

/// Serialized form of [`Dense`]: the arrays flattened.
#[derive(Serialize, Deserialize)]
struct DenseRepr {
    t0: f64,
    h: f64,
    y0: Vec<f64>,
    rows: Vec<f64>,
}

impl<const N: usize> From<Dense<N>> for DenseRepr {
    fn from(d: Dense<N>) -> Self {
        Self {
            t0: d.t0,
            h: d.h,
            y0: d.y0.to_vec(),
            rows: d.rows.iter().flatten().copied().collect(),
        }
    }
}

impl<const N: usize> TryFrom<DenseRepr> for Dense<N> {
    type Error = String;
    fn try_from(r: DenseRepr) -> Result<Self, String> {
        if r.y0.len() != N || r.rows.len() != 7 * N {
            return Err(format!("dense output of the wrong size for {N} states"));
        }
        let mut y0 = [0.0; N];
        y0.copy_from_slice(&r.y0);
        let mut rows = [[0.0; N]; 7];
        for (row, chunk) in rows.iter_mut().zip(r.rows.chunks_exact(N)) {
            row.copy_from_slice(chunk);
        }
        Ok(Self {
            t0: r.t0,
            h: r.h,
            y0,
            rows,
        })
    }
}

impl<const N: usize> Dense<N> {
    /// The interpolant at time `t` (s), θ = (t − t0)/h:
    /// y = y0 + θ(r0 + (1−θ)(r1 + θ(r2 + (1−θ)(r3 + θ(r4 + (1−θ)(r5 + θ r6)))))).
    /// Accurate to 7th order for t in [t0, t0 + h].
    pub fn eval(&self, t: f64) -> [f64; N] {
        let x = (t - self.t0) / self.h;
        let mut y = [0.0; N];
        for (i, row) in self.rows.iter().rev().enumerate() {
            let w = if i % 2 == 0 { x } else { 1.0 - x };
            for (yi, ri) in y.iter_mut().zip(row) {
                *yi = (*yi + ri) * w;
            }
        }
        for (yi, y0) in y.iter_mut().zip(&self.y0) {
            *yi += y0;
        }
        y
    }
}

#[inline]
fn combine<const N: usize>(
    y: &[f64; N],
    h: f64,
    k: &[[f64; N]; 16],
    a: &[f64; 16],
    n: usize,
) -> [f64; N] {
    let mut out = *y;
    for (j, kj) in k.iter().enumerate().take(n) {
        let c = h * a[j];
        if c != 0.0 {
            for (o, kv) in out.iter_mut().zip(kj) {
                *o += c * kv;
            }
        }
    }
    out
}

/// Hairer's starting-step heuristic (`hinit` of dop853), order 8.
fn initial_step<const N: usize, F>(
    ctl: &mut Controller,
    f: &mut F,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    h_max: f64,
) -> f64
where
    F: FnMut(f64, &[f64; N], &mut [f64; N]),
{
    let sc = |i: usize| ctl.atol + ctl.rtol * y[i].abs();
    let (mut d0, mut d1) = (0.0, 0.0);
    for i in 0..N {
        d0 += (y[i] / sc(i)).powi(2);
        d1 += (f0[i] / sc(i)).powi(2);
    }
    let (d0, d1) = ((d0 / N as f64).sqrt(), (d1 / N as f64).sqrt());
    let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h0 = h0.min(h_max);
    let mut y1 = *y;
    for i in 0..N {
        y1[i] += h0 * f0[i];
    }
    let mut f1 = [0.0; N];
    f(t + h0, &y1, &mut f1);
    ctl.n_rhs += 1;
    let mut d2 = 0.0;
    for i in 0..N {
        d2 += ((f1[i] - f0[i]) / sc(i)).powi(2);
    }
    let d2 = (d2 / N as f64).sqrt() / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(1.0 / 8.0)
    };
    (100.0 * h0).min(h1).min(h_max)
}

/// Take one accepted step from (t, y), f0 = f(t, y), no further than `t_end`; the step
/// lands exactly on `t_end` when it reaches it. No attempt starts that would take
/// `ctl.n_rhs` past `rhs_limit` ([`IntegrationError::WorkLimit`]): rejected attempts
/// count too, so the caller's bound holds whatever the step does.
pub fn step<const N: usize, F>(
    ctl: &mut Controller,
    f: &mut F,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    t_end: f64,
    rhs_limit: u64,
) -> Result<Step<N>, IntegrationError>
where
    F: FnMut(f64, &[f64; N], &mut [f64; N]),
{
    let span = t_end - t;
    if ctl.h_next <= 0.0 || !ctl.h_next.is_finite() {
        ctl.h_next = initial_step(ctl, f, t, y, f0, span);
    }
    let mut h_prop = ctl.h_next.min(ctl.h_max);
    let mut rejected = 0;
    loop {
        // Land on t_end, and do not leave a sliver shorter than 1% of a step behind.
        let clipped = h_prop >= span * 0.99;
        let h = if clipped { span } else { h_prop };
        let t1 = if clipped { t_end } else { t + h };
        if h <= 1e-14 * t.abs().max(1.0) {
            return Err(IntegrationError::StepSizeUnderflow { t, h });
        }
        if ctl.n_rhs + 11 > rhs_limit {
            return Err(IntegrationError::WorkLimit {
                t,
                limit: rhs_limit,
            });
        }
        let mut k = [[0.0; N]; 16];
        k[0] = *f0;
        for i in 1..12 {
            let yi = combine(y, h, &k, &A[i], i);
            f(t + C[i] * h, &yi, &mut k[i]);
        }
        let y1 = combine(y, h, &k, &A[12], 12);
        ctl.n_rhs += 11;

        let (mut e5, mut e3) = (0.0, 0.0);
        for i in 0..N {
            let sc = ctl.atol + ctl.rtol * y[i].abs().max(y1[i].abs());
            let mut s5 = 0.0;
            let mut s3 = 0.0;
            for j in 0..12 {
                s5 += E5[j] * k[j][i];
                s3 += A[12][j] * k[j][i];
            }
            s3 -= E3_B0 * k[0][i] + E3_B8 * k[8][i] + E3_B11 * k[11][i];
            e5 += (s5 / sc).powi(2);
            e3 += (s3 / sc).powi(2);
        }
        if !e5.is_finite() || !e3.is_finite() {
            if y1.iter().any(|v| !v.is_finite()) && h_prop < 1e-10 {
                return Err(IntegrationError::NotFinite { t });
            }
            h_prop *= MIN_FACTOR;
            rejected += 1;
            ctl.n_rejected += 1;
            if rejected > MAX_REJECTIONS {
                return Err(IntegrationError::NotFinite { t });
            }
            continue;
        }
        let err = if e5 == 0.0 && e3 == 0.0 {
            0.0
        } else {
            h.abs() * e5 / ((e5 + 0.01 * e3) * N as f64).sqrt()
        };
        if err <= 1.0 {
            let mut fac = if err == 0.0 {
                MAX_FACTOR
            } else {
                (SAFETY * err.powf(-1.0 / 8.0)).clamp(MIN_FACTOR, MAX_FACTOR)
            };
            if rejected > 0 {
                fac = fac.min(1.0);
            }
            let h_new = h * fac;
            // A step shortened to land on t_end says little about the right size.
            ctl.h_next = if clipped { h_new.max(h_prop) } else { h_new };
            ctl.n_accepted += 1;
            return Ok(Step {
                t0: t,
                h,
                end: t1,
                y0: *y,
                y1,
                k,
                has_f1: false,
            });
        }
        h_prop = h * (SAFETY * err.powf(-1.0 / 8.0)).max(MIN_FACTOR);
        rejected += 1;
        ctl.n_rejected += 1;
        if rejected > MAX_REJECTIONS {
            return Err(IntegrationError::StepSizeUnderflow { t, h: h_prop });
        }
    }
}

impl<const N: usize> Step<N> {
    /// End time of the step, s: t0 + h, or exactly the `t_end` it was clipped to.
    pub fn t1(&self) -> f64 {
        self.end
    }

    /// f(t1, y1), the derivative at the step's end: the next step's f0 when nothing
    /// switches in between (first same as last). Evaluated on the first call (one
    /// evaluation of `f`), then kept.
    pub fn f1<F>(&mut self, ctl: &mut Controller, f: &mut F) -> [f64; N]
    where
        F: FnMut(f64, &[f64; N], &mut [f64; N]),
    {
        if !self.has_f1 {
            let (t1, y1) = (self.end, self.y1);
            f(t1, &y1, &mut self.k[12]);
            ctl.n_rhs += 1;
            self.has_f1 = true;
        }
        self.k[12]
    }

    /// f(t1, y1) if it has been evaluated ([`Step::f1`]).
    pub fn f1_if_known(&self) -> Option<&[f64; N]> {
        self.has_f1.then_some(&self.k[12])
    }

    /// The step's last stage k_11 = f(t0 + h, ŷ), ŷ = y0 + h Σ a_11,j k_j (c_11 = 1): the
    /// derivative at the step's end on a lower-order estimate of y1, already computed.
    /// It differs from f(t1, y1) by about the local error of ŷ times the Jacobian; good
    /// enough to decide whether the step may hold a stationary point
    /// ([`super::extrema`]), not to place it.
    pub fn last_stage(&self) -> &[f64; N] {
        &self.k[11]
    }

    /// Build the dense output (three more evaluations of `f`, and [`Step::f1`] if it has
    /// not been evaluated yet).
    pub fn dense<F>(&mut self, ctl: &mut Controller, f: &mut F) -> Dense<N>
    where
        F: FnMut(f64, &[f64; N], &mut [f64; N]),
    {
        self.f1(ctl, f);
        let mut k = self.k;
        let h = self.h;
        for s in 13..16 {
            let ys = combine(&self.y0, h, &k, &A[s], s);
            f(self.t0 + C[s] * h, &ys, &mut k[s]);
        }
        ctl.n_rhs += 3;
        let mut rows = [[0.0; N]; 7];
        for i in 0..N {
            let dy = self.y1[i] - self.y0[i];
            let bspl = h * k[0][i] - dy;
            rows[0][i] = dy;
            rows[1][i] = bspl;
            rows[2][i] = dy - h * k[12][i] - bspl;
            for r in 0..4 {
                let mut acc = 0.0;
                for j in 0..16 {
                    acc += D[r][j] * k[j][i];
                }
                rows[3 + r][i] = h * acc;
            }
        }
        Dense {
            t0: self.t0,
            h,
            y0: self.y0,
            rows,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Harmonic oscillator: error at t = 10 well inside tolerance; dense output of
    /// 7th order between steps.
    #[test]
    fn oscillator_accuracy_and_dense_output() {
        let mut f = |_t: f64, y: &[f64; 2], dy: &mut [f64; 2]| {
            dy[0] = y[1];
            dy[1] = -y[0];
        };
        let mut ctl = Controller::new(1e-10, 1e-12);
        let (mut t, mut y) = (0.0, [1.0, 0.0]);
        let mut f0 = [0.0; 2];
        f(t, &y, &mut f0);
        let mut worst_dense: f64 = 0.0;
        while t < 10.0 {
            let mut st = step(&mut ctl, &mut f, t, &y, &f0, 10.0, u64::MAX).unwrap();
            let d = st.dense(&mut ctl, &mut f);
            for j in 1..5 {
                let tm = st.t0 + st.h * j as f64 / 5.0;
                worst_dense = worst_dense.max((d.eval(tm)[0] - tm.cos()).abs());
            }
            t = st.t1();
            y = st.y1;
            f0 = st.f1(&mut ctl, &mut f);
        }
        assert_eq!(t, 10.0);
        assert!((y[0] - 10f64.cos()).abs() < 1e-9, "{}", y[0] - 10f64.cos());
        assert!(worst_dense < 1e-9, "dense error {worst_dense}");
        // An 8th-order method needs few steps for this.
        assert!(ctl.n_accepted < 200, "{} steps", ctl.n_accepted);
    }

    /// A step attempt costs 11 evaluations; f(t1, y1) one more on first demand only,
    /// equal to a direct evaluation; the last stage approximates it; the dense output
    /// three more.
    #[test]
    fn the_end_derivative_is_evaluated_on_demand() {
        let mut f = |_t: f64, y: &[f64; 2], dy: &mut [f64; 2]| {
            dy[0] = y[1];
            dy[1] = -y[0];
        };
        let mut ctl = Controller::new(1e-10, 1e-12);
        ctl.h_next = 0.1;
        let y = [1.0, 0.0];
        let mut f0 = [0.0; 2];
        f(0.0, &y, &mut f0);
        let mut st = step(&mut ctl, &mut f, 0.0, &y, &f0, 0.05, u64::MAX).unwrap();
        assert_eq!(ctl.n_rhs, 11);
        assert!(st.f1_if_known().is_none());
        assert_eq!(st.t1(), 0.05);
        let mut direct = [0.0; 2];
        f(st.t1(), &st.y1, &mut direct);
        let stage = *st.last_stage();
        assert_eq!(st.f1(&mut ctl, &mut f), direct);
        assert_eq!(st.f1(&mut ctl, &mut f), direct);
        assert_eq!(ctl.n_rhs, 12);
        assert_eq!(st.f1_if_known(), Some(&direct));
        assert!((stage[0] - direct[0]).abs() < 1e-9 && (stage[1] - direct[1]).abs() < 1e-9);
        st.dense(&mut ctl, &mut f);
        assert_eq!(ctl.n_rhs, 15);
        // No attempt past the bound: 15 + 11 > 20.
        let e = step(&mut ctl, &mut f, 0.05, &st.y1, &direct, 0.1, 20).unwrap_err();
        assert_eq!(e, IntegrationError::WorkLimit { t: 0.05, limit: 20 });
        assert_eq!(ctl.n_rhs, 15);
    }
}
