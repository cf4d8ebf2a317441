//! Linear least squares by singular value decomposition (nalgebra), with the statistics a
//! hydrodynamicist reads a fit by.
//!
//! For the model b ≈ A x (n rows, p unknowns), with the columns of A scaled to unit norm
//! (A = Â D) before the decomposition Â = U Σ Vᵀ:
//!
//! ```text
//! x     = D⁻¹ V Σ⁺ Uᵀ b
//! s²    = ‖b − A x‖² / (n − p)                        residual variance
//! cov x = s² D⁻¹ V Σ⁻² Vᵀ D⁻¹,   se_i = √cov_ii      standard errors
//! R²    = 1 − RSS/TSS   (TSS about the mean when the model has an intercept, else about 0)
//! κ     = σ_max / σ_min of Â                          condition number (collinearity)
//! ```

use nalgebra::linalg::SVD;
use nalgebra::{DMatrix, DVector};

/// Condition numbers above this are reported as ill-conditioned.
pub const ILL_CONDITIONED: f64 = 1e8;

/// The least-squares solution of b ≈ A x and the statistics of the fit (see the module
/// documentation for the formulas).
#[derive(Debug, Clone)]
pub struct LsqFit {
    /// The estimates x_i, one per column of A, in the units of b per unit of column i.
    pub coef: Vec<f64>,
    /// Standard errors se_i = √(s² (AᵀA)⁻¹_ii) of the estimates (NaN when n ≤ p).
    pub std_err: Vec<f64>,
    /// Coefficient of determination R² = 1 − RSS/TSS (NaN when TSS = 0).
    pub r2: f64,
    /// Root-mean-square residual √(RSS / n), in the units of b.
    pub rms: f64,
    /// Condition number κ = σ_max / σ_min of the column-scaled A (∞ when σ_min = 0).
    pub condition_number: f64,
    /// Residual degrees of freedom n − p (0 when n ≤ p).
    pub dof: usize,
    /// The residuals b − A x, one per row.
    pub residuals: Vec<f64>,
}

/// Why a least-squares problem could not be solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LsqError {
    /// A regressor or a response is infinite or NaN, e.g. a power of a huge input value
    /// overflowed (row and column from 1; column 0 is the response).
    #[error("row {row}: regressor column {column} or the response is not a finite number (an input value too large for its power in the model?)")]
    NotFinite {
        /// Row, from 1.
        row: usize,
        /// Column of the design matrix, from 1 (0: the response).
        column: usize,
    },
    /// The entries of a column are finite but its norm overflows.
    #[error("regressor column {column}: the values are too large to scale (their norm overflows)")]
    NormOverflow {
        /// Column of the design matrix, from 1.
        column: usize,
    },
    /// The singular value decomposition did not converge within its iteration bound.
    #[error("the singular value decomposition did not converge")]
    NoConvergence,
}

/// Iteration bound of the SVD (nalgebra's own default is unbounded): far more than a
/// finite, well-scaled matrix of this size needs.
const SVD_MAX_ITERATIONS: usize = 100_000;

/// Solve min ‖A x − b‖ for the design matrix given as rows. Fails, in bounded time, on a
/// non-finite entry (an infinite column norm would otherwise feed NaN to an SVD that
/// never converges).
pub fn fit(rows: &[Vec<f64>], b: &[f64], intercept: bool) -> Result<LsqFit, LsqError> {
    let n = rows.len();
    let p = rows.first().map(|r| r.len()).unwrap_or(0);
    for (i, (row, bi)) in rows.iter().zip(b).enumerate() {
        if !bi.is_finite() {
            return Err(LsqError::NotFinite {
                row: i + 1,
                column: 0,
            });
        }
        if let Some(j) = row.iter().position(|v| !v.is_finite()) {
            return Err(LsqError::NotFinite {
                row: i + 1,
                column: j + 1,
            });
        }
    }
    let mut a = DMatrix::from_fn(n, p, |i, j| rows[i][j]);
    let scale: Vec<f64> = (0..p)
        .map(|j| {
            let s = a.column(j).norm();
            if s > 0.0 {
                s
            } else {
                1.0
            }
        })
        .collect();
    for (j, s) in scale.iter().enumerate() {
        a.column_mut(j).scale_mut(1.0 / s);
    }
    if let Some(j) = scale.iter().position(|s| !s.is_finite()) {
        // finite entries whose column norm overflows
        return Err(LsqError::NormOverflow { column: j + 1 });
    }
    let bv = DVector::from_column_slice(b);
    let svd = SVD::try_new(a.clone(), true, true, f64::EPSILON, SVD_MAX_ITERATIONS)
        .ok_or(LsqError::NoConvergence)?;
    let sv = &svd.singular_values;
    let s_max = sv.max();
    let s_min = sv.min();
    let condition_number = if s_min > 0.0 {
        s_max / s_min
    } else {
        f64::INFINITY
    };
    let tol = s_max * f64::EPSILON * (n.max(p) as f64);
    let xs = svd
        .solve(&bv, tol)
        .unwrap_or_else(|_| DVector::repeat(p, f64::NAN));
    let resid = &bv - &a * &xs;
    let rss = resid.norm_squared();
    let dof = n.saturating_sub(p);
    let s2 = if dof > 0 { rss / dof as f64 } else { f64::NAN };
    // cov of the scaled unknowns: s² V Σ⁻² Vᵀ
    let v_t = svd.v_t.as_ref().expect("V requested");
    let mut cov_s = DMatrix::zeros(p, p);
    for k in 0..sv.len() {
        if sv[k] > tol {
            let vk = v_t.row(k).transpose();
            cov_s += (&vk * vk.transpose()) / (sv[k] * sv[k]);
        }
    }
    let coef: Vec<f64> = (0..p).map(|j| xs[j] / scale[j]).collect();
    let std_err: Vec<f64> = (0..p)
        .map(|j| (s2 * cov_s[(j, j)]).sqrt() / scale[j])
        .collect();
    let tss = if intercept {
        let mean = b.iter().sum::<f64>() / n.max(1) as f64;
        b.iter().map(|v| (v - mean).powi(2)).sum::<f64>()
    } else {
        b.iter().map(|v| v * v).sum::<f64>()
    };
    let r2 = if tss > 0.0 { 1.0 - rss / tss } else { f64::NAN };
    Ok(LsqFit {
        coef,
        std_err,
        r2,
        rms: (rss / n.max(1) as f64).sqrt(),
        condition_number,
        dof,
        residuals: resid.iter().copied().collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_and_overflowing_designs_are_refused_in_bounded_time() {
        // α = 7e125 deg: α³ overflows; before, the SVD of the NaN-scaled matrix never ended
        let alpha = 7e125_f64.to_radians();
        let rows: Vec<Vec<f64>> = [-8.0, 4.0, alpha, 8.0]
            .iter()
            .map(|&a| vec![1.0, a, a * a, a * a * a])
            .collect();
        let b = [79.2, 64.8, 70.8, 79.2];
        assert_eq!(
            fit(&rows, &b, true).unwrap_err(),
            LsqError::NotFinite { row: 3, column: 4 }
        );
        // finite entries whose column norm overflows
        let rows = vec![vec![1.0, 1e200], vec![1.0, 1e200]];
        assert_eq!(
            fit(&rows, &[1.0, 2.0], true).unwrap_err(),
            LsqError::NormOverflow { column: 2 }
        );
        assert_eq!(
            fit(&[vec![1.0]], &[f64::NAN], true).unwrap_err(),
            LsqError::NotFinite { row: 1, column: 0 }
        );
    }

    #[test]
    fn exact_polynomial_is_recovered() {
        let xs: Vec<f64> = (0..11).map(|i| -0.25 + 0.05 * i as f64).collect();
        let rows: Vec<Vec<f64>> = xs.iter().map(|&x| vec![1.0, x, x * x]).collect();
        let b: Vec<f64> = xs
            .iter()
            .map(|&x| 0.07 - 0.01 * x + 0.42627 * x * x)
            .collect();
        let f = fit(&rows, &b, true).unwrap();
        for (c, want) in f.coef.iter().zip([0.07, -0.01, 0.42627]) {
            assert!((c - want).abs() < 1e-13, "{c} vs {want}");
        }
        assert!(f.r2 > 1.0 - 1e-12);
        assert!(f.condition_number < 100.0);
    }
}
