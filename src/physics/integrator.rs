//! Error-controlled explicit Runge–Kutta integration: Dormand–Prince 8(5,3) with its
//! 7th-order dense output for the natural steps (Hairer, Nørsett & Wanner, *Solving
//! Ordinary Differential Equations I*, §II.10; the algorithm of Hairer's `dop853`), and
//! two cheap low-order pairs for steps clipped far below their natural size (a
//! controller's communication points): Bogacki–Shampine 3(2) and Dormand–Prince 5(4).
//!
//! Throughout, t and h are in s, y_i in the unit of state component i and f_i in that
//! unit per second; N is the number of components and the error is measured in the scale
//!
//! ```text
//! sc_i = atol + rtol max(|y_i|, |y_new,i|)      (unit of component i)
//! ```
//!
//! so that err (dimensionless) ≤ 1 accepts a step.
//!
//! # Natural steps: Dormand–Prince 8(5,3)
//!
//! One accepted step from (t, y) with f0 = f(t, y):
//!
//! ```text
//! k_0 = f0,  k_i = f(t + c_i h, y + h Σ_{j<i} a_ij k_j)  (i = 1..11)
//! y_new = y + h Σ_{j<12} b_j k_j,                 k_12 = f(t + h, y_new)  (FSAL)
//! err = |h| ‖e5·k/sc‖² / sqrt(N (‖e5·k/sc‖² + 0.01 ‖e3·k/sc‖²))
//! ```
//!
//! accepted when err ≤ 1; the next step is h·clamp(0.9 err^(−1/8), 0.2, 10).
//! A step attempt costs 11 evaluations (k_1 … k_11; the error estimate needs no more).
//! The last one, k_12 = f(t + h, y_new), is the next step's f0 only when nothing changes
//! at t + h; it is evaluated when first asked for ([`Step::f1`]), so a step that ends
//! where the inputs change (a controller's communication point) does not pay for it.
//! The dense output costs three more evaluations (and k_12) and is built only when asked
//! for (the event locator needs it only in steps where an event function changes sign).
//!
//! # Short clipped steps: Bogacki–Shampine 3(2), then Dormand–Prince 5(4)
//!
//! A step that must land on the caller's `t_end` with a span s = t_end − t of at most
//! [`LOW_ORDER_FRACTION`] = 1/4 of the 8th-order proposal h_prop is first tried over the
//! whole span with a low-order pair; each has the first-same-as-last property, so its
//! end derivative f(t + s, y_new) is its last stage and comes free. Bogacki–Shampine
//! 3(2) (Bogacki & Shampine 1989), 3 evaluations:
//!
//! ```text
//! k_1 = f0,  k_2 = f(t + s/2, y + (s/2) k_1),  k_3 = f(t + 3s/4, y + (3s/4) k_2)
//! y_new = y + s (2/9 k_1 + 1/3 k_2 + 4/9 k_3)                    (3rd order)
//! k_4 = f(t + s, y_new)
//! δ = s (−5/72 k_1 + 1/12 k_2 + 1/9 k_3 − 1/8 k_4)   (y_new less the 2nd-order ŷ)
//! err = sqrt((1/N) Σ_i (δ_i / sc_i)²)
//! ```
//!
//! Its dense output is the cubic Hermite interpolant on (y, f0) and (y_new, k_4), θ =
//! (t' − t)/s:
//!
//! ```text
//! y(t + θs) = (2θ³ − 3θ² + 1) y + (θ³ − 2θ² + θ) s f0 + (3θ² − 2θ³) y_new + (θ³ − θ²) s k_4
//! ```
//!
//! Dormand–Prince 5(4) (Dormand & Prince 1980; Hairer's `dopri5`), 6 evaluations:
//! k_1 = f0, k_i = f(t + c_i s, y + s Σ_{j<i} a_ij k_j) (i = 2..6), y_new = y + s Σ b_j k_j
//! (5th order), k_7 = f(t + s, y_new), δ = s Σ_{j≤7} e_j k_j (the 5th-order solution less
//! the 4th-order one), err as above. Its dense output is Shampine's 4th-order continuous
//! extension, the same Hermite cubic plus θ²(1 − θ)² s Σ_j d_j k_j.
//!
//! The first pair whose err ≤ 1 gives the step; if both are rejected, the Dormand–Prince
//! 8(5,3) attempt follows exactly as for any other step, so every accepted step meets the
//! user's tolerance in the same scale. A low-order step leaves the 8th-order controller's
//! proposal h_next alone: it says nothing about the natural step size, and a later
//! unclipped step is taken as if the low-order steps had been Dormand–Prince 8(5,3) ones.
//!
//! Why 1/4: at 1/4 of the natural Dormand–Prince 8(5,3) step, Dormand–Prince 5(4) was
//! accepted at every step of the reference scenario at rtol = 1e-9 (at 1/2 only in 10 of
//! 16), and a rejected attempt costs 3 or 6 evaluations against the 11 of the attempt
//! that follows. Bogacki–Shampine 3(2)'s error grows as s³, so its acceptance depends on
//! the span itself more than on the ratio: at 1 ms and rtol = 1e-9 it passes before the
//! release and after the exit (err ≈ 0.0002–0.04) and fails while the TMV slides out of
//! the tube (err up to ≈ 200). After a rejection it is therefore skipped for the next 1,
//! 2, 4, 8, then 16 short steps (doubling while it keeps failing, back to trying every
//! step once it is accepted: [`Controller::bs3_skip`]).
//!
//! Cost of a short step, the fresh derivative at new inputs not counted: 3 evaluations
//! (Bogacki–Shampine accepted), 6 (skipped, Dormand–Prince 5(4) accepted), 9 (both
//! tried), 20 (both rejected, then 11 for Dormand–Prince 8(5,3)); f(t1, y1) is included
//! in each low-order step and its dense output costs nothing more.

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

/// A step clipped to land on `t_end` with a span of at most this fraction of the
/// 8th-order controller's proposal is first tried with the low-order pairs (see the
/// module's documentation for the choice).
pub const LOW_ORDER_FRACTION: f64 = 0.25;

/// After its n-th rejection in a row (n = 1, 2, …) Bogacki–Shampine 3(2) is skipped for
/// the next 2^min(n − 1, 4) short steps: at most 16.
pub const BS3_MAX_BACKOFF: u32 = 4;

/// An explicit embedded pair with the first-same-as-last property: stages k_0 = f0, …,
/// k_{s−1} (s = `stages`), the solution y_new = y + h Σ_j a[s]_j k_j, and its end
/// derivative k_fsal = f(t + h, y_new), kept in the step's k_12, which enters the error
/// estimate. The tables are padded to the width of the step's stage array.
struct Pair {
    /// The stages before the end derivative, k_0 = f0 included: the evaluations of an
    /// attempt, the end derivative included, number the same.
    stages: usize,
    /// Nodes c_i of the stages (entry 0 for k_0).
    c: [f64; 6],
    /// Rows 1 … s − 1: the stages' coefficients a_ij; row s: the solution's weights b_j.
    a: [[f64; 16]; 7],
    /// Error weights e_j = b_j − b̂_j (the solution's weights less the embedded lower
    /// order's), entry 12 for k_fsal.
    e: [f64; 16],
}

/// A table row from its first six entries.
const fn row(v: [f64; 6]) -> [f64; 16] {
    let mut r = [0.0; 16];
    let mut i = 0;
    while i < 6 {
        r[i] = v[i];
        i += 1;
    }
    r
}

/// `row(v)` with entry 12 (k_fsal) set.
const fn row_fsal(v: [f64; 6], fsal: f64) -> [f64; 16] {
    let mut r = row(v);
    r[12] = fsal;
    r
}

/// Bogacki–Shampine 3(2) (P. Bogacki, L. F. Shampine, *Appl. Math. Lett.* 2 (1989) 321).
const BS3: Pair = Pair {
    stages: 3,
    c: [0.0, 0.5, 0.75, 0.0, 0.0, 0.0],
    a: [
        [0.0; 16],
        row([0.5, 0.0, 0.0, 0.0, 0.0, 0.0]),
        row([0.0, 0.75, 0.0, 0.0, 0.0, 0.0]),
        row([2.0 / 9.0, 1.0 / 3.0, 4.0 / 9.0, 0.0, 0.0, 0.0]),
        [0.0; 16],
        [0.0; 16],
        [0.0; 16],
    ],
    // b̂ = 7/24, 1/4, 1/3, 1/8
    e: row_fsal(
        [-5.0 / 72.0, 1.0 / 12.0, 1.0 / 9.0, 0.0, 0.0, 0.0],
        -1.0 / 8.0,
    ),
};

/// Dormand–Prince 5(4) (J. R. Dormand, P. J. Prince, *J. Comput. Appl. Math.* 6 (1980)
/// 19; the coefficients of Hairer's `dopri5`).
const DP5: Pair = Pair {
    stages: 6,
    c: [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0],
    a: [
        [0.0; 16],
        row([0.2, 0.0, 0.0, 0.0, 0.0, 0.0]),
        row([3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0]),
        row([44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0]),
        row([
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
            0.0,
            0.0,
        ]),
        row([
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
            0.0,
        ]),
        row([
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ]),
    ],
    e: row_fsal(
        [
            71.0 / 57600.0,
            0.0,
            -71.0 / 16695.0,
            71.0 / 1920.0,
            -17253.0 / 339200.0,
            22.0 / 525.0,
        ],
        -1.0 / 40.0,
    ),
};

/// Dormand–Prince 5(4)'s continuous extension (Shampine; Hairer's `dopri5`): the
/// weights d_j of its θ²(1 − θ)² term, entry 12 for k_fsal.
const DP5_D: [f64; 16] = row_fsal(
    [
        -12715105075.0 / 11282082432.0,
        0.0,
        87487479700.0 / 32700410799.0,
        -10690763975.0 / 1880347072.0,
        701980252875.0 / 199316789632.0,
        -1453857185.0 / 822651844.0,
    ],
    69997945.0 / 29380423.0,
);

/// The method that took a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Dormand–Prince 8(5,3): every natural step, and a short clipped step that neither
    /// low-order pair could take.
    Dop853,
    /// Bogacki–Shampine 3(2), a short clipped step.
    Bs3,
    /// Dormand–Prince 5(4), a short clipped step.
    Dp5,
}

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
    /// One more Dormand–Prince 8(5,3) attempt (11 evaluations) would take the
    /// controller's count of right-hand-side evaluations past the caller's bound (a
    /// low-order attempt starts only when the 8th-order attempt that may follow it fits
    /// too).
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
    /// Right-hand-side evaluations so far, every attempt of every method counted (a
    /// Dormand–Prince 8(5,3) attempt costs 11, its end derivative [`Step::f1`] 1 and its
    /// dense output 3 more; a Bogacki–Shampine 3(2) attempt 3, a Dormand–Prince 5(4) one
    /// 6, their end derivatives and dense outputs included), and the initial step-size
    /// estimate's one.
    pub n_rhs: u64,
    /// Accepted steps so far, of any method.
    pub n_accepted: u64,
    /// Rejected Dormand–Prince 8(5,3) attempts so far (error above tolerance, or a
    /// non-finite result). Rejected low-order attempts are counted apart.
    pub n_rejected: u64,
    /// Of the accepted steps, those taken by Bogacki–Shampine 3(2).
    pub n_bs3: u64,
    /// Bogacki–Shampine 3(2) attempts rejected (error above tolerance, or not finite);
    /// each was followed by a Dormand–Prince 5(4) attempt of the same step.
    pub n_bs3_rejected: u64,
    /// Of the accepted steps, those taken by Dormand–Prince 5(4).
    pub n_dp5: u64,
    /// Dormand–Prince 5(4) attempts rejected; each was followed by a Dormand–Prince
    /// 8(5,3) attempt of the same step.
    pub n_dp5_rejected: u64,
    /// Short steps for which Bogacki–Shampine 3(2) is still skipped after its last
    /// rejection (at most 2^[`BS3_MAX_BACKOFF`]).
    pub bs3_skip: u32,
    /// Bogacki–Shampine 3(2)'s rejections in a row, at most [`BS3_MAX_BACKOFF`] + 1
    /// (0 once it is accepted): the next rejection skips it for 2^min(this, 4) steps.
    pub bs3_failures: u32,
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
            n_bs3: 0,
            n_bs3_rejected: 0,
            n_dp5: 0,
            n_dp5_rejected: 0,
            bs3_skip: 0,
            bs3_failures: 0,
        }
    }

    /// Whether Bogacki–Shampine 3(2)'s skipping state is one this controller can reach
    /// (a check for data from outside, e.g. a restored state).
    pub fn backoff_is_plausible(&self) -> bool {
        self.bs3_failures <= BS3_MAX_BACKOFF + 1 && self.bs3_skip <= 1 << BS3_MAX_BACKOFF
    }
}

/// One accepted step, with what the dense output needs: of Dormand–Prince 8(5,3), or of a
/// low-order pair ([`Step::method`]).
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
    /// State at t0 + h, of the method's order (8, 3 or 5).
    pub y1: [f64; N],
    /// The stages k_0 … k_15; k_12 = f(t0 + h, y1) once `has_f1`, k_13 … k_15 are the
    /// dense output's and stay in [`Step::dense`]'s copy. A low-order step keeps its
    /// stages in k_0 … k_{s−1} and its end derivative in k_12.
    k: [[f64; N]; 16],
    /// Whether k_12 = f(t0 + h, y1) has been evaluated (always, for a low-order step).
    has_f1: bool,
    /// The method that took the step.
    method: Method,
}

/// The interpolant over one step: y(t0 + θh) = y0 + Σ rows (Horner in θ, 1−θ); of 7th
/// order for a Dormand–Prince 8(5,3) step. A low-order step's has the same form with
/// rows 4 … 6 zero (Dormand–Prince 5(4), 4th order) or rows 3 … 6 zero (Bogacki–Shampine
/// 3(2): the cubic Hermite interpolant), so the serialized form is the same for all.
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
    /// Accurate to 7th order for t in [t0, t0 + h] (4th or 3rd for a low-order step).
    pub fn eval(&self, t: f64) -> [f64; N] {
        let mut y = [0.0; N];
        self.eval_span_into::<0, N>(t, &mut y);
        y
    }

    /// [`Self::eval`]'s components A..B only, written into `y[A..B]` (the same bits; the
    /// other components of `y` are left as they are).
    #[inline]
    pub fn eval_span_into<const A: usize, const B: usize>(&self, t: f64, y: &mut [f64; N]) {
        let x = (t - self.t0) / self.h;
        let y = &mut y[A..B];
        y.fill(0.0);
        for (i, row) in self.rows.iter().rev().enumerate() {
            let w = if i % 2 == 0 { x } else { 1.0 - x };
            for (yi, ri) in y.iter_mut().zip(&row[A..B]) {
                *yi = (*yi + ri) * w;
            }
        }
        for (yi, y0) in y.iter_mut().zip(&self.y0[A..B]) {
            *yi += y0;
        }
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
/// lands exactly on `t_end` when it reaches it. A step clipped to at most
/// [`LOW_ORDER_FRACTION`] of the proposed size is first tried with the low-order pairs
/// (module documentation). No attempt starts that would take `ctl.n_rhs` past
/// `rhs_limit` ([`IntegrationError::WorkLimit`]), and a low-order attempt only when the
/// Dormand–Prince 8(5,3) attempt after it would fit too: rejected attempts count, so the
/// caller's bound holds whatever the step does.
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
    let mut st = Step::empty();
    step_into(ctl, f, t, y, f0, t_end, rhs_limit, &mut st)?;
    Ok(st)
}

/// [`step`], writing the accepted step into `out` (its storage reused: a `Step` is
/// about 2 KB, too large to move around at every step); `out` is unspecified on an
/// error.
#[allow(clippy::too_many_arguments)]
pub fn step_into<const N: usize, F>(
    ctl: &mut Controller,
    f: &mut F,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    t_end: f64,
    rhs_limit: u64,
    out: &mut Step<N>,
) -> Result<(), IntegrationError>
where
    F: FnMut(f64, &[f64; N], &mut [f64; N]),
{
    let span = t_end - t;
    if ctl.h_next <= 0.0 || !ctl.h_next.is_finite() {
        ctl.h_next = initial_step(ctl, f, t, y, f0, span);
    }
    let h_prop = ctl.h_next.min(ctl.h_max);
    if span <= LOW_ORDER_FRACTION * h_prop
        && span > 1e-14 * t.abs().max(1.0)
        && short_step(ctl, f, t, y, f0, t_end, rhs_limit, out)
    {
        return Ok(());
    }
    dop853_into(ctl, f, t, y, f0, t_end, rhs_limit, out)
}

/// [`dop853_into`] into a new step (the tests' reference).
#[cfg(test)]
fn dop853<const N: usize, F>(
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
    let mut st = Step::empty();
    dop853_into(ctl, f, t, y, f0, t_end, rhs_limit, &mut st)?;
    Ok(st)
}

/// The Dormand–Prince 8(5,3) step of [`step`], with its step-size control; `ctl.h_next`
/// is set (no initial estimate here); the accepted step goes into `out`.
#[allow(clippy::too_many_arguments)]
fn dop853_into<const N: usize, F>(
    ctl: &mut Controller,
    f: &mut F,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    t_end: f64,
    rhs_limit: u64,
    out: &mut Step<N>,
) -> Result<(), IntegrationError>
where
    F: FnMut(f64, &[f64; N], &mut [f64; N]),
{
    let span = t_end - t;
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
        out.k = [[0.0; N]; 16];
        let k = &mut out.k;
        k[0] = *f0;
        for i in 1..12 {
            let yi = combine(y, h, k, &A[i], i);
            f(t + C[i] * h, &yi, &mut k[i]);
        }
        let y1 = combine(y, h, k, &A[12], 12);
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
            out.t0 = t;
            out.h = h;
            out.end = t1;
            out.y0 = *y;
            out.y1 = y1;
            out.has_f1 = false;
            out.method = Method::Dop853;
            return Ok(());
        }
        h_prop = h * (SAFETY * err.powf(-1.0 / 8.0)).max(MIN_FACTOR);
        rejected += 1;
        ctl.n_rejected += 1;
        if rejected > MAX_REJECTIONS {
            return Err(IntegrationError::StepSizeUnderflow { t, h: h_prop });
        }
    }
}

/// The low-order attempts at a short clipped step over the whole span from (t, y) to
/// `t_end`: Bogacki–Shampine 3(2) unless it is being skipped after a rejection, then
/// Dormand–Prince 5(4); each only if the Dormand–Prince 8(5,3) attempt that may follow
/// still fits in `rhs_limit`. Whether one gave the step (then in `out`).
#[allow(clippy::too_many_arguments)]
fn short_step<const N: usize, F>(
    ctl: &mut Controller,
    f: &mut F,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    t_end: f64,
    rhs_limit: u64,
    out: &mut Step<N>,
) -> bool
where
    F: FnMut(f64, &[f64; N], &mut [f64; N]),
{
    let fits = |ctl: &Controller, pair: &Pair| ctl.n_rhs + pair.stages as u64 + 11 <= rhs_limit;
    if ctl.bs3_skip > 0 {
        ctl.bs3_skip -= 1;
    } else if fits(ctl, &BS3) {
        if pair_step::<N, 3, F>(ctl, f, t, y, f0, t_end, Method::Bs3, &BS3, out) {
            ctl.n_bs3 += 1;
            ctl.bs3_failures = 0;
            return true;
        }
        ctl.n_bs3_rejected += 1;
        ctl.bs3_skip = 1 << ctl.bs3_failures.min(BS3_MAX_BACKOFF);
        ctl.bs3_failures = (ctl.bs3_failures + 1).min(BS3_MAX_BACKOFF + 1);
    }
    if fits(ctl, &DP5) {
        if pair_step::<N, 6, F>(ctl, f, t, y, f0, t_end, Method::Dp5, &DP5, out) {
            ctl.n_dp5 += 1;
            return true;
        }
        ctl.n_dp5_rejected += 1;
    }
    false
}

/// One attempt of `pair` over the whole span from (t, y), f0 = f(t, y), to `t_end`:
/// true with the accepted step in `out` (counted in `n_accepted`), false when its error
/// is above tolerance or not finite (`out` then unspecified). Counts its evaluations in `ctl.n_rhs`; `h_next` is left
/// alone.
/// `S` is `pair.stages`, a constant so that the stage loops unroll.
#[allow(clippy::too_many_arguments)]
fn pair_step<const N: usize, const S: usize, F>(
    ctl: &mut Controller,
    f: &mut F,
    t: f64,
    y: &[f64; N],
    f0: &[f64; N],
    t_end: f64,
    method: Method,
    pair: &Pair,
    out: &mut Step<N>,
) -> bool
where
    F: FnMut(f64, &[f64; N], &mut [f64; N]),
{
    debug_assert_eq!(pair.stages, S);
    let h = t_end - t;
    let s = S;
    // Only k_0 … k_{s−1} and k_12 are written and read (the rest of `out.k` is stale).
    let k = &mut out.k;
    k[0] = *f0;
    for i in 1..s {
        let yi = combine(y, h, k, &pair.a[i], i);
        f(t + pair.c[i] * h, &yi, &mut k[i]);
    }
    let y1 = combine(y, h, k, &pair.a[s], s);
    f(t_end, &y1, &mut k[12]);
    ctl.n_rhs += s as u64;
    let mut e2 = 0.0;
    for i in 0..N {
        let sc = ctl.atol + ctl.rtol * y[i].abs().max(y1[i].abs());
        let mut d = pair.e[12] * k[12][i];
        for (e, kj) in pair.e.iter().zip(k.iter()).take(s) {
            d += e * kj[i];
        }
        e2 += (h * d / sc).powi(2);
    }
    let err = (e2 / N as f64).sqrt();
    // a NaN error is a rejection too
    if err.is_nan() || err > 1.0 {
        return false;
    }
    ctl.n_accepted += 1;
    out.t0 = t;
    out.h = h;
    out.end = t_end;
    out.y0 = *y;
    out.y1 = y1;
    out.has_f1 = true;
    out.method = method;
    true
}

impl<const N: usize> Step<N> {
    /// Storage for [`step_into`]: a step of zero length at t = 0 from the zero state.
    pub fn empty() -> Self {
        Self {
            t0: 0.0,
            h: 0.0,
            end: 0.0,
            y0: [0.0; N],
            y1: [0.0; N],
            k: [[0.0; N]; 16],
            has_f1: false,
            method: Method::Dop853,
        }
    }

    /// End time of the step, s: t0 + h, or exactly the `t_end` it was clipped to.
    pub fn t1(&self) -> f64 {
        self.end
    }

    /// f(t1, y1), the derivative at the step's end: the next step's f0 when nothing
    /// switches in between (first same as last). Evaluated on the first call (one
    /// evaluation of `f`), then kept; a low-order step has it already.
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
    /// ([`super::extrema`]), not to place it. For a low-order step, f(t1, y1) itself.
    pub fn last_stage(&self) -> &[f64; N] {
        match self.method {
            Method::Dop853 => &self.k[11],
            Method::Bs3 | Method::Dp5 => &self.k[12],
        }
    }

    /// The method that took the step.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Build the dense output: for a Dormand–Prince 8(5,3) step three more evaluations of
    /// `f`, and [`Step::f1`] if it has not been evaluated yet; for a low-order step none
    /// (its interpolant is made of what the step computed).
    pub fn dense<F>(&mut self, ctl: &mut Controller, f: &mut F) -> Dense<N>
    where
        F: FnMut(f64, &[f64; N], &mut [f64; N]),
    {
        if self.method != Method::Dop853 {
            return self.low_order_dense();
        }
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

    /// A low-order step's interpolant: the cubic Hermite on (y0, f0), (y1, f1) in rows
    /// 0 … 2 (as Dormand–Prince 8(5,3)'s first three rows), and for Dormand–Prince 5(4)
    /// its θ²(1 − θ)² term in row 3.
    fn low_order_dense(&self) -> Dense<N> {
        let h = self.h;
        let mut rows = [[0.0; N]; 7];
        for i in 0..N {
            let dy = self.y1[i] - self.y0[i];
            let bspl = h * self.k[0][i] - dy;
            rows[0][i] = dy;
            rows[1][i] = bspl;
            rows[2][i] = dy - h * self.k[12][i] - bspl;
            if self.method == Method::Dp5 {
                let mut acc = DP5_D[12] * self.k[12][i];
                for (d, kj) in DP5_D.iter().zip(&self.k).take(DP5.stages) {
                    acc += d * kj[i];
                }
                rows[3][i] = h * acc;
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

    /// The harmonic oscillator ẍ = −x as y = (x, ẋ).
    fn oscillator(_t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        dy[0] = y[1];
        dy[1] = -y[0];
    }

    /// The oscillator's exact flow over h from y.
    fn flow(y: &[f64; 2], h: f64) -> [f64; 2] {
        let (s, c) = h.sin_cos();
        [y[0] * c + y[1] * s, -y[0] * s + y[1] * c]
    }

    /// The error of `y` against `exact` in the controller's scale (RMS of the
    /// components over sc_i = atol + rtol max(|y_i|, |exact_i|)).
    fn scaled_error(ctl: &Controller, y: &[f64; 2], exact: &[f64; 2]) -> f64 {
        let mut e2 = 0.0;
        for i in 0..2 {
            let sc = ctl.atol + ctl.rtol * y[i].abs().max(exact[i].abs());
            e2 += ((y[i] - exact[i]) / sc).powi(2);
        }
        (e2 / 2.0).sqrt()
    }

    /// The dense output's value and derivative in t at `t` (forward-mode
    /// differentiation of its Horner form).
    fn dense_with_slope<const N: usize>(d: &Dense<N>, t: f64) -> ([f64; N], [f64; N]) {
        let x = (t - d.t0) / d.h;
        let (mut v, mut dv) = ([0.0; N], [0.0; N]);
        for (i, row) in d.rows.iter().rev().enumerate() {
            let (w, dw) = if i % 2 == 0 {
                (x, 1.0)
            } else {
                (1.0 - x, -1.0)
            };
            for j in 0..N {
                let a = v[j] + row[j];
                dv[j] = dv[j] * w + a * dw;
                v[j] = a * w;
            }
        }
        for j in 0..N {
            v[j] += d.y0[j];
            dv[j] /= d.h;
        }
        (v, dv)
    }

    /// A controller whose proposal (1 s) is far above the short spans of these tests.
    fn proposing(rtol: f64, atol: f64, h_next: f64) -> Controller {
        let mut ctl = Controller::new(rtol, atol);
        ctl.h_next = h_next;
        ctl
    }

    /// 10⁴ clipped steps of 1 ms (rtol = atol = 1e-9, proposal 0.1 s) are all taken by
    /// Bogacki–Shampine 3(2) at 3 evaluations each, every local error within the
    /// tolerance, the proposal untouched; the local error is of 4th order in the span.
    #[test]
    fn bs3_takes_short_clipped_steps_within_tolerance_to_third_order() {
        let mut f = oscillator;
        let mut ctl = proposing(1e-9, 1e-9, 0.1);
        let (mut t, mut y) = (0.0, [1.0, 0.0]);
        let mut f0 = [0.0, -1.0];
        f(t, &y, &mut f0);
        let mut worst: f64 = 0.0;
        let n: u32 = 10_000;
        for k in 1..=n {
            let t_end = f64::from(k) * 1e-3;
            let mut st = step(&mut ctl, &mut f, t, &y, &f0, t_end, u64::MAX).unwrap();
            assert_eq!(st.method(), Method::Bs3, "step {k}");
            assert_eq!(st.t1(), t_end);
            worst = worst.max(scaled_error(&ctl, &st.y1, &flow(&y, st.h)));
            t = st.t1();
            y = st.y1;
            f0 = st.f1(&mut ctl, &mut f);
        }
        assert!(worst <= 1.0, "worst local error {worst} of the tolerance");
        assert_eq!(ctl.n_rhs, 3 * u64::from(n));
        assert_eq!(
            (ctl.n_accepted, ctl.n_bs3, ctl.n_rejected),
            (10_000, 10_000, 0)
        );
        assert_eq!((ctl.n_bs3_rejected, ctl.n_dp5), (0, 0));
        assert_eq!(ctl.h_next, 0.1);
        // The local errors (≈ 2e-5 of the tolerance: the estimate is the 2nd-order
        // solution's) add up over the 10⁴ steps to a global one still inside it (≈ 0.17).
        let global = scaled_error(&ctl, &y, &[t.cos(), -t.sin()]);
        assert!(global <= 1.0, "{global}");
        assert!((y[0] - t.cos()).abs() < 1e-9, "{}", y[0] - t.cos());

        // Order: halving the span divides the local error by about 2⁴ = 16.
        let y0 = [0.6, 0.8];
        let local = |h: f64| {
            let mut ctl = proposing(1e-3, 1e-3, 1.0);
            let mut f0 = [0.0; 2];
            oscillator(0.0, &y0, &mut f0);
            let st = step(&mut ctl, &mut oscillator, 0.0, &y0, &f0, h, u64::MAX).unwrap();
            assert_eq!(st.method(), Method::Bs3);
            let exact = flow(&y0, h);
            ((st.y1[0] - exact[0]).powi(2) + (st.y1[1] - exact[1]).powi(2)).sqrt()
        };
        let (e1, e2, e3) = (local(0.04), local(0.02), local(0.01));
        for ratio in [e1 / e2, e2 / e3] {
            assert!(
                (14.0..18.0).contains(&ratio),
                "{e1} {e2} {e3}: ratio {ratio}"
            );
        }
    }

    /// A Bogacki–Shampine 3(2) step costs 3 evaluations; its end derivative is one of
    /// them (no further evaluation, equal to a direct one), and so is its last stage;
    /// its dense output costs nothing and is the cubic Hermite interpolant on
    /// (y0, f0), (y1, f1): it matches the values and slopes at both ends.
    #[test]
    fn a_bs3_step_costs_three_evaluations_and_interpolates_its_ends() {
        let mut f = oscillator;
        let mut ctl = proposing(1e-6, 1e-6, 1.0);
        let y = [0.6, 0.8];
        let mut f0 = [0.0; 2];
        f(0.3, &y, &mut f0);
        let mut st = step(&mut ctl, &mut f, 0.3, &y, &f0, 0.31, u64::MAX).unwrap();
        assert_eq!(st.method(), Method::Bs3);
        assert_eq!(ctl.n_rhs, 3);
        let mut direct = [0.0; 2];
        f(st.t1(), &st.y1, &mut direct);
        assert_eq!(st.f1_if_known(), Some(&direct));
        assert_eq!(st.f1(&mut ctl, &mut f), direct);
        assert_eq!(st.last_stage(), &direct);
        let d = st.dense(&mut ctl, &mut f);
        assert_eq!(ctl.n_rhs, 3);
        assert_eq!(d.interval(), (0.3, 0.3 + st.h));
        assert!(d.rows[3..].iter().flatten().all(|r| *r == 0.0));
        // values and slopes at both ends
        let (v0, s0) = dense_with_slope(&d, st.t0);
        let (v1, s1) = dense_with_slope(&d, st.t0 + st.h);
        for i in 0..2 {
            assert_eq!(v0[i], y[i]);
            assert!((v1[i] - st.y1[i]).abs() <= 2.0 * f64::EPSILON, "{i}");
            assert!(
                (s0[i] - f0[i]).abs() <= 1e-13,
                "{i}: {} vs {}",
                s0[i],
                f0[i]
            );
            assert!(
                (s1[i] - direct[i]).abs() <= 1e-13,
                "{i}: {} vs {}",
                s1[i],
                direct[i]
            );
        }
        // the Hermite basis inside
        for j in 1..10 {
            let th = f64::from(j) / 10.0;
            let v = d.eval(st.t0 + th * st.h);
            let (h00, h10) = (
                2.0 * th.powi(3) - 3.0 * th * th + 1.0,
                th.powi(3) - 2.0 * th * th + th,
            );
            let (h01, h11) = (3.0 * th * th - 2.0 * th.powi(3), th.powi(3) - th * th);
            for i in 0..2 {
                let hermite =
                    h00 * y[i] + h10 * st.h * f0[i] + h01 * st.y1[i] + h11 * st.h * direct[i];
                assert!((v[i] - hermite).abs() <= 1e-15, "θ = {th}");
                // and it is within the step's tolerance of the solution
                let exact = flow(&y, th * st.h);
                assert!((v[i] - exact[i]).abs() <= 1e-6, "θ = {th}");
            }
        }
        // the same serialized form as a Dormand–Prince 8(5,3) step's
        assert!(d.is_plausible(1e12));
        let back: Dense<2> = bincode::deserialize(&bincode::serialize(&d).unwrap()).unwrap();
        assert_eq!(back, d);
    }

    /// A span too long for Bogacki–Shampine 3(2) at the tolerance goes to Dormand–Prince
    /// 5(4) (3 + 6 evaluations), whose dense output (4th order) also matches both ends;
    /// one too long for both, to Dormand–Prince 8(5,3) (3 + 6 + 11), bit for bit the
    /// step it takes alone, proposal included; a stiff one (λh = −100) to the 8th-order
    /// controller, which shortens the step as before.
    #[test]
    fn short_steps_too_long_for_the_low_order_pairs_fall_back() {
        let mut f = oscillator;
        let y = [0.6, 0.8];
        let mut f0 = [0.0; 2];
        f(0.0, &y, &mut f0);

        // Bogacki–Shampine rejected, Dormand–Prince 5(4) accepted
        let mut ctl = proposing(1e-9, 1e-12, 1.0);
        let mut st = step(&mut ctl, &mut f, 0.0, &y, &f0, 0.01, u64::MAX).unwrap();
        assert_eq!(st.method(), Method::Dp5);
        assert_eq!(ctl.n_rhs, 9);
        assert_eq!((ctl.n_bs3_rejected, ctl.n_dp5, ctl.n_accepted), (1, 1, 1));
        assert_eq!(ctl.h_next, 1.0);
        assert!(scaled_error(&ctl, &st.y1, &flow(&y, 0.01)) <= 1.0);
        let f1 = st.f1(&mut ctl, &mut f);
        assert_eq!(st.last_stage(), &f1);
        let d = st.dense(&mut ctl, &mut f);
        assert_eq!(ctl.n_rhs, 9);
        assert!(d.rows[4..].iter().flatten().all(|r| *r == 0.0));
        let (v0, s0) = dense_with_slope(&d, 0.0);
        let (v1, s1) = dense_with_slope(&d, 0.01);
        for i in 0..2 {
            assert_eq!(v0[i], y[i]);
            assert!((v1[i] - st.y1[i]).abs() <= 2.0 * f64::EPSILON);
            assert!((s0[i] - f0[i]).abs() <= 1e-13 && (s1[i] - f1[i]).abs() <= 1e-13);
        }
        for j in 1..10 {
            let tm = 0.001 * f64::from(j);
            let exact = flow(&y, tm);
            assert!(scaled_error(&ctl, &d.eval(tm), &exact) <= 1.0, "t = {tm}");
        }

        // both rejected: the Dormand–Prince 8(5,3) step, as it is taken alone
        let mut ctl = proposing(1e-12, 1e-12, 1.0);
        let mut alone = ctl;
        let st = step(&mut ctl, &mut f, 0.0, &y, &f0, 0.1, u64::MAX).unwrap();
        let reference = dop853(&mut alone, &mut f, 0.0, &y, &f0, 0.1, u64::MAX).unwrap();
        assert_eq!(st.method(), Method::Dop853);
        assert_eq!((ctl.n_bs3_rejected, ctl.n_dp5_rejected), (1, 1));
        assert_eq!(
            (st.h, st.t1(), st.y1),
            (reference.h, reference.t1(), reference.y1)
        );
        assert_eq!(st.last_stage(), reference.last_stage());
        assert_eq!(ctl.h_next, alone.h_next);
        assert_eq!(ctl.n_rhs, alone.n_rhs + 3 + 6);
        assert_eq!(
            (ctl.n_accepted, ctl.n_rejected),
            (alone.n_accepted, alone.n_rejected)
        );

        // stiff: y' = −10⁵ (y − cos t), a 1-ms span
        let mut stiff = |t: f64, y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = -1e5 * (y[0] - t.cos());
        let mut ctl = proposing(1e-9, 1e-12, 0.1);
        let mut alone = ctl;
        let y = [2.0];
        let mut f0 = [0.0];
        stiff(0.0, &y, &mut f0);
        let st = step(&mut ctl, &mut stiff, 0.0, &y, &f0, 1e-3, u64::MAX).unwrap();
        let reference = dop853(&mut alone, &mut stiff, 0.0, &y, &f0, 1e-3, u64::MAX).unwrap();
        assert_eq!(st.method(), Method::Dop853);
        assert!(st.t1() < 1e-3 && ctl.n_rejected > 0);
        assert_eq!((st.h, st.y1), (reference.h, reference.y1));
        assert_eq!(ctl.h_next, alone.h_next);
        assert_eq!(ctl.n_rhs, alone.n_rhs + 3 + 6);
    }

    /// After a rejection Bogacki–Shampine 3(2) is skipped for 1, 2, 4, 8, then 16 short
    /// steps while it keeps failing (here at 10 ms, where Dormand–Prince 5(4) takes the
    /// steps), and tried on every step again once it is accepted (at 1 ms).
    #[test]
    fn bs3_is_skipped_after_rejections_and_comes_back() {
        let mut f = oscillator;
        let mut ctl = proposing(1e-9, 1e-12, 1.0);
        let (mut t, mut y) = (0.0, [0.6, 0.8]);
        let mut f0 = [0.0; 2];
        f(t, &y, &mut f0);
        let mut tried = Vec::new();
        for k in 0..40 {
            let before = ctl.n_bs3_rejected;
            let mut st = step(&mut ctl, &mut f, t, &y, &f0, t + 0.01, u64::MAX).unwrap();
            assert_eq!(st.method(), Method::Dp5);
            if ctl.n_bs3_rejected > before {
                tried.push(k);
            }
            (t, y, f0) = (st.t1(), st.y1, st.f1(&mut ctl, &mut f));
        }
        assert_eq!(tried, [0, 2, 5, 10, 19, 36]);
        assert_eq!(ctl.n_rhs, 40 * 6 + 6 * 3);
        assert_eq!((ctl.bs3_skip, ctl.bs3_failures), (13, 5));
        assert!(ctl.backoff_is_plausible());
        let mut methods = Vec::new();
        for _ in 0..20 {
            let mut st = step(&mut ctl, &mut f, t, &y, &f0, t + 1e-3, u64::MAX).unwrap();
            methods.push(st.method());
            (t, y, f0) = (st.t1(), st.y1, st.f1(&mut ctl, &mut f));
        }
        assert!(methods[..13].iter().all(|m| *m == Method::Dp5));
        assert!(methods[13..].iter().all(|m| *m == Method::Bs3));
        assert_eq!((ctl.bs3_skip, ctl.bs3_failures), (0, 0));
    }

    /// A step that is not clipped, or clipped to more than a quarter of the proposal, is
    /// the Dormand–Prince 8(5,3) step bit for bit (11 evaluations), and leaves the
    /// low-order counters alone; so does a short one when the bound leaves no room for a
    /// low-order attempt and the 8th-order one after it.
    #[test]
    fn other_steps_are_the_dop853_steps_bit_for_bit() {
        let mut f = oscillator;
        let y = [0.6, 0.8];
        let mut f0 = [0.0; 2];
        f(0.0, &y, &mut f0);
        for (t_end, limit) in [
            (f64::INFINITY, u64::MAX),
            (10.0, u64::MAX),
            (0.05, u64::MAX),
            (0.026, u64::MAX),
            (0.01, 13),
        ] {
            let mut ctl = proposing(1e-10, 1e-12, 0.1);
            let mut alone = ctl;
            let st = step(&mut ctl, &mut f, 0.0, &y, &f0, t_end, limit).unwrap();
            let reference = dop853(&mut alone, &mut f, 0.0, &y, &f0, t_end, limit).unwrap();
            assert_eq!(st.method(), Method::Dop853, "t_end {t_end}");
            assert_eq!(
                (st.h, st.t1(), st.y1),
                (reference.h, reference.t1(), reference.y1)
            );
            assert_eq!(st.k, reference.k);
            assert_eq!(ctl, alone, "t_end {t_end}");
            assert_eq!(ctl.n_rhs, 11);
            assert_eq!(
                (ctl.n_bs3, ctl.n_bs3_rejected, ctl.n_dp5, ctl.n_dp5_rejected),
                (0, 0, 0, 0)
            );
        }
        // with room for both attempts, the short step is a low-order one
        let mut ctl = proposing(1e-10, 1e-12, 0.1);
        let st = step(&mut ctl, &mut f, 0.0, &y, &f0, 0.001, 14).unwrap();
        assert_eq!((st.method(), ctl.n_rhs), (Method::Bs3, 3));
    }
}
