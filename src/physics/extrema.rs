//! Extrema of the trajectory between samples: the least pitch rate and the deepest
//! sinking since the release, wherever they fall inside an integration step.
//!
//! The plant samples the state at every accepted step, event and communication point;
//! an extremum inside a step is found on the cubic Hermite interpolant of that step,
//!
//! ```text
//! q(t0 + θh) = h00(θ) q0 + h10(θ) h q̇0 + h01(θ) q1 + h11(θ) h q̇1,
//! h00 = 2θ³ − 3θ² + 1, h10 = θ³ − 2θ² + θ, h01 = −2θ³ + 3θ², h11 = θ³ − θ²,
//! ```
//!
//! from the values and slopes at the step's two ends (the integrator has both: q̇ is the
//! right-hand side): its stationary points q̇(θ) = 0 (a quadratic in θ) place the
//! extremum to third order, and the plant evaluates the step's 7th-order dense output
//! there. At an extremum an error δ in the time costs only O(δ²) in the value, so the
//! value is as good as the dense output, and it does not depend on where the
//! communication points fall.

use serde::{Deserialize, Serialize};

use super::equations::{ix, State};

/// The tracked quantities at both ends of one integration step [t0, t0 + h]: the pitch
/// rate η̇ (slope η̈) and the height y_u (slope vy_u), with the stationary times of
/// their interpolants inside the step, found once when the ends are known (a look-ahead
/// step answers many communication points, [`StepEnds::stationary`] only filters them).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(from = "EndValues", into = "EndValues")]
pub struct StepEnds {
    /// Start of the step, s.
    pub t0: f64,
    /// Length of the step, s.
    pub h: f64,
    /// (value, slope) of η̇ at t0 and at t0 + h: rad/s, rad/s².
    pub etad: [[f64; 2]; 2],
    /// (value, slope) of y_u at t0 and at t0 + h: m, m/s.
    pub y: [[f64; 2]; 2],
    /// The stationary times inside (t0, t0 + h) of η̇ (two) and of y_u (two), s.
    times: [Option<f64>; 4],
}

/// What [`StepEnds`] is made of, and is serialized as (the times follow from it).
#[derive(Clone, Copy, Serialize, Deserialize)]
struct EndValues {
    t0: f64,
    h: f64,
    etad: [[f64; 2]; 2],
    y: [[f64; 2]; 2],
}

impl From<EndValues> for StepEnds {
    fn from(v: EndValues) -> Self {
        let all = |ends| stationary_times(v.t0, v.h, ends, f64::NEG_INFINITY, f64::INFINITY);
        let ([a, b], [c, d]) = (all(v.etad), all(v.y));
        Self {
            t0: v.t0,
            h: v.h,
            etad: v.etad,
            y: v.y,
            times: [a, b, c, d],
        }
    }
}

impl From<StepEnds> for EndValues {
    fn from(e: StepEnds) -> Self {
        Self {
            t0: e.t0,
            h: e.h,
            etad: e.etad,
            y: e.y,
        }
    }
}

impl StepEnds {
    /// From a step's states and derivatives at its two ends.
    pub fn new(t0: f64, h: f64, y0: &State, f0: &State, y1: &State, f1: &State) -> Self {
        let pair = |i: usize, v: usize| [[y0[i], f0[v]], [y1[i], f1[v]]];
        EndValues {
            t0,
            h,
            etad: pair(ix::ETAD, ix::ETAD),
            y: pair(ix::Y, ix::Y),
        }
        .into()
    }
}

/// The cubic Hermite interpolant of `ends` over a step of length `h` in powers of θ:
/// [q0, m0, c2, c3] with q(θ) = q0 + m0 θ + c2 θ² + c3 θ³ (the module's h00 … h11 expanded).
fn cubic(h: f64, ends: [[f64; 2]; 2]) -> [f64; 4] {
    let [[q0, d0], [q1, d1]] = ends;
    let (m0, m1) = (h * d0, h * d1);
    [
        q0,
        m0,
        3.0 * (q1 - q0) - 2.0 * m0 - m1,
        2.0 * (q0 - q1) + m0 + m1,
    ]
}

/// The times inside (ta, tb) where the cubic Hermite interpolant of `ends` ((value,
/// slope) at both ends of the step of length `h` from `t0`) is stationary: at most two.
pub fn stationary_times(
    t0: f64,
    h: f64,
    ends: [[f64; 2]; 2],
    ta: f64,
    tb: f64,
) -> [Option<f64>; 2] {
    let mut out = [None; 2];
    if !(h > 0.0 && tb > ta) {
        return out;
    }
    // q'(θ) = m0 + 2 c2 θ + 3 c3 θ²
    let [_, m0, c2, c3] = cubic(h, ends);
    let (a, b, c) = (3.0 * c3, 2.0 * c2, m0);
    let mut roots = [f64::NAN; 2];
    if a.abs() <= 1e-300 {
        if b != 0.0 {
            roots[0] = -c / b;
        }
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc >= 0.0 {
            // the numerically stable pair
            let k = -0.5 * (b + b.signum() * disc.sqrt());
            roots = [k / a, if k != 0.0 { c / k } else { f64::NAN }];
        }
    }
    for (o, x) in out.iter_mut().zip(roots) {
        let t = t0 + x * h;
        if x.is_finite() && t > ta && t < tb {
            *o = Some(t);
        }
    }
    out
}

impl StepEnds {
    /// The stationary times inside (ta, tb) of η̇ and of y_u, in that order: those of
    /// [`stationary_times`] for each.
    pub fn stationary(&self, ta: f64, tb: f64) -> [Option<f64>; 4] {
        self.times.map(|t| t.filter(|t| *t > ta && *t < tb))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cubic Hermite interpolant of `ends` at time `t`.
    fn hermite(t0: f64, h: f64, ends: [[f64; 2]; 2], t: f64) -> f64 {
        let [q0, m0, c2, c3] = cubic(h, ends);
        let x = (t - t0) / h;
        q0 + x * (m0 + x * (c2 + x * c3))
    }

    #[test]
    fn finds_the_minimum_of_a_cubic_exactly() {
        // q = (t − 0.3)² − 1 on [0, 1]: a cubic's interpolant reproduces it.
        let q = |t: f64| (t - 0.3) * (t - 0.3) - 1.0;
        let d = |t: f64| 2.0 * (t - 0.3);
        let ends = [[q(0.0), d(0.0)], [q(1.0), d(1.0)]];
        let [t, none] = stationary_times(0.0, 1.0, ends, 0.0, 1.0);
        assert!((t.unwrap() - 0.3).abs() < 1e-15 && none.is_none());
        assert!((hermite(0.0, 1.0, ends, 0.3) + 1.0).abs() < 1e-15);
        // outside the part asked for: none
        assert_eq!(stationary_times(0.0, 1.0, ends, 0.5, 1.0), [None, None]);
        // a monotone step: none
        let monotone = [[0.0, 1.0], [1.0, 1.0]];
        assert_eq!(stationary_times(0.0, 1.0, monotone, 0.0, 1.0), [None, None]);
    }

    /// The times kept with the ends, filtered, are [`stationary_times`]' for any part of
    /// the step, and survive serialization.
    #[test]
    fn kept_times_filtered_equal_the_direct_search() {
        let (t0, h) = (0.25, 0.5);
        let mut y0 = [0.0; crate::physics::equations::N_STATE];
        let (mut f0, mut y1, mut f1) = (y0, y0, y0);
        (y0[ix::ETAD], f0[ix::ETAD], y1[ix::ETAD], f1[ix::ETAD]) = (0.1, -2.0, 0.05, 1.5);
        (y0[ix::Y], f0[ix::Y], y1[ix::Y], f1[ix::Y]) = (-10.0, 0.3, -9.9, -0.4);
        let ends = StepEnds::new(t0, h, &y0, &f0, &y1, &f1);
        let mut found = 0;
        for i in 0..=20 {
            for j in 0..=20 {
                let (ta, tb) = (
                    t0 + h * (i as f64 - 2.0) / 16.0,
                    t0 + h * (j as f64 - 2.0) / 16.0,
                );
                let [a, b] = stationary_times(t0, h, ends.etad, ta, tb);
                let [c, d] = stationary_times(t0, h, ends.y, ta, tb);
                assert_eq!(ends.stationary(ta, tb), [a, b, c, d], "{ta} {tb}");
                found += [a, b, c, d].iter().flatten().count();
            }
        }
        assert!(found > 0);
        let back: StepEnds = serde_json::from_str(&serde_json::to_string(&ends).unwrap()).unwrap();
        assert_eq!(back, ends);
    }

    #[test]
    fn places_a_sine_minimum_within_the_step() {
        // sin over a step of 0.2 around its minimum at 3π/2.
        let (t0, h) = (1.5 * std::f64::consts::PI - 0.07, 0.2);
        let ends = [[t0.sin(), t0.cos()], [(t0 + h).sin(), (t0 + h).cos()]];
        let inside = stationary_times(t0, h, ends, t0, t0 + h);
        let t = *inside
            .iter()
            .flatten()
            .next()
            .expect("a stationary time inside");
        assert!((t - 1.5 * std::f64::consts::PI).abs() < 1e-4, "{t}");
        // at a minimum a time error δ costs only δ²/2 in the value
        assert!((t.sin() + 1.0).abs() < 1e-8);
    }
}
