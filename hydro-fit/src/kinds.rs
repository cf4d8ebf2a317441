//! The identification runs (Chen et al. 2024 §3.2 Eqs. 65–68; Hua et al. §4 Eqs. 8–20) and their
//! SNAME/ITTC prime non-dimensionalisation.
//!
//! | kind | columns | model (dimensional) |
//! |---|---|---|
//! | `alpha` | alpha_deg, drag_N, lift_N, moment_Nm | Q = Q_0 + Q_a α + Q_a2 α², Y = Y_a α + Y_a2 α² + Y_a3 α³, M = M_0 + M_a α |
//! | `straight` | u_mps, X_N | X = X_u u + X_uu u\|u\| (or, `--model linear`, X = X_0 + X_u u) |
//! | `vertical` | w_mps, Z_N [, X_N, M_Nm] | Z = Z_0 + Z_w w + Z_ww w\|w\|, X = X_0 + X_ww w², M = M_0 + M_w w + M_ww w\|w\| |
//! | `drift` | beta_deg, X_N, Y_N [, K_Nm, N_Nm] | v = U sin β; Y = Y_0 + Y_v v, K = K_0 + K_v v, N = N_0 + N_v v, X = X_0 + X_vv v² |
//! | `pmm-heave` | t_s, Z_N, M_Nm | z = a sin ωt: Z = Z_0 + Z_wdot ẇ + Z_w w (first harmonic over whole cycles) |
//! | `pmm-pitch` | t_s, Z_N, M_Nm | θ = θ0 sin ωt, w = 0: Z = Z_0 + Z_qdot q̇ + Z_q q |
//!
//! Prime values divide by ½ρ L^k U^n (α-sweep: by ½ρU²S and ½ρU²S l, which are the
//! FMU's C coefficients):
//!
//! | quantity | force | moment |
//! |---|---|---|
//! | constant (X_0, Z_0, …) | ½ρL²U² | ½ρL³U² |
//! | velocity (X_u, Z_w, Y_v, …) | ½ρL²U | ½ρL³U |
//! | velocity² (X_uu, Z_ww, X_vv, …) | ½ρL² | ½ρL³ |
//! | acceleration ẇ | ½ρL³ | ½ρL⁴ |
//! | pitch rate q | ½ρL³U | ½ρL⁴U |
//! | pitch acceleration q̇ | ½ρL⁴ | ½ρL⁵ |

use std::collections::BTreeMap;
use std::f64::consts::PI;

use uuv_tmv::hydro_db::{Coefficient, Fit, Quality};

use crate::lsq::{fit, LsqError, LsqFit, ILL_CONDITIONED};
use crate::table::{Table, TableError};

/// Test conditions and reference quantities, SI (frequency in Hz, θ0 in deg).
#[derive(Debug, Clone, Default)]
pub struct Conditions {
    /// Water density ρ, kg/m³.
    pub rho: f64,
    /// Reference length L of the primes, m (α sweep: the moment reference length l of
    /// C_M = M / (½ρU²S l)).
    pub length: f64,
    /// Reference (carriage, forward) speed U, m/s; every kind requires it.
    pub speed: Option<f64>,
    /// Reference area S of the α-sweep coefficients C = F / (½ρU²S), m².
    pub area: Option<f64>,
    /// PMM heave amplitude a of z = a sin ωt, m.
    pub amplitude: Option<f64>,
    /// PMM pitch amplitude θ0 of θ = θ0 sin ωt, deg.
    pub theta0_deg: Option<f64>,
    /// PMM oscillation frequency f, Hz (ω = 2πf).
    pub frequency_hz: Option<f64>,
    /// `straight` only: "quadratic" (default) or "linear".
    pub model: Option<String>,
    /// PMM only: put the acceleration derivatives (Z_wdot from heave; M_qdot and the
    /// coupling Z_qdot, sign turned to the plant's y_B up, from pitch; dimensional) into
    /// the database's `fmu_parameters`, for the plant's added mass.
    pub apply: bool,
}

/// Why an identification run failed.
#[derive(Debug, thiserror::Error)]
pub enum FitError {
    /// The input table is unusable: unreadable, a column missing, a bad cell, too few rows.
    #[error(transparent)]
    Table(#[from] TableError),
    /// A test condition is missing or not a finite positive number, an option is unknown
    /// (`--model`), or the kind is unknown; the message names it.
    #[error("{0}")]
    Flag(String),
    /// The least-squares problem cannot be solved (a non-finite regressor, e.g. a power
    /// of a huge input value).
    #[error("{0}")]
    Lsq(#[from] LsqError),
}

/// One drawn panel of the plot: data points and the fitted curve.
#[derive(Debug, Clone)]
pub struct Panel {
    /// Panel title: the response column (PMM: with the number of samples fitted).
    pub title: String,
    /// Label of the x axis, with its unit (e.g. `beta [deg]`, `t [s]`).
    pub x_label: String,
    /// Label of the y axis: the response column, whose name carries the unit (`Z_N`, `M_Nm`).
    pub y_label: String,
    /// The measured points (x, y), x in the plotted unit (α and β in deg).
    pub points: Vec<(f64, f64)>,
    /// The fitted model sampled at evenly spaced x over the range of the points.
    pub curve: Vec<(f64, f64)>,
}

/// The result of one identification run.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// The database entry: coefficients (dimensional, SI, with standard errors and primes),
    /// the fit quality of each response, test conditions and warnings.
    pub fit: Fit,
    /// FMU parameters the run sets: the α sweep's C_Q0 … C_Ma; with
    /// [`Conditions::apply`], the PMM's Z_wdot, or M_qdot and Z_qdot (dimensional). Empty
    /// otherwise.
    pub fmu_parameters: BTreeMap<String, f64>,
    /// One plot panel per fitted response.
    pub panels: Vec<Panel>,
}

fn need(v: Option<f64>, flag: &str, kind: &str) -> Result<f64, FitError> {
    match v {
        Some(x) if x.is_finite() && x > 0.0 => Ok(x),
        Some(x) => Err(FitError::Flag(format!(
            "{kind}: --{flag} = {x} must be a finite number > 0"
        ))),
        None => Err(FitError::Flag(format!("{kind}: --{flag} is required"))),
    }
}

/// A prime normalisation: ½ρ L^k U^n, with its label.
#[derive(Clone, Copy)]
struct Norm {
    l_pow: i32,
    u_pow: i32,
}

impl Norm {
    const fn new(l_pow: i32, u_pow: i32) -> Self {
        Self { l_pow, u_pow }
    }
    fn factor(&self, c: &Conditions) -> f64 {
        0.5 * c.rho * c.length.powi(self.l_pow) * c.speed.unwrap_or(f64::NAN).powi(self.u_pow)
    }
    fn label(&self) -> String {
        let mut s = format!("1/2 rho L^{}", self.l_pow);
        match self.u_pow {
            0 => {}
            1 => s.push_str(" U"),
            n => s.push_str(&format!(" U^{n}")),
        }
        s
    }
}

/// What a coefficient is called, its unit, and its prime (name, divisor, label).
struct Spec {
    name: String,
    unit: String,
    prime: Option<(String, f64, String)>,
}

fn coefficient(spec: Spec, value: f64, se: f64) -> Coefficient {
    let (prime_name, prime, prime_se, normalisation) = match spec.prime {
        Some((n, f, l)) => (Some(n), Some(value / f), Some(se / f), Some(l)),
        None => (None, None, None, None),
    };
    Coefficient {
        name: spec.name,
        value,
        std_error: se,
        unit: spec.unit,
        prime_name,
        prime,
        prime_std_error: prime_se,
        normalisation,
    }
}

/// A coefficient with an SNAME prime named `<name>'`.
fn sname(name: &str, unit: &str, norm: Norm, c: &Conditions) -> Spec {
    Spec {
        name: name.into(),
        unit: unit.into(),
        prime: Some((format!("{name}'"), norm.factor(c), norm.label())),
    }
}

fn quality(response: &str, f: &LsqFit) -> Quality {
    Quality {
        response: response.into(),
        r2: f.r2,
        rms: f.rms,
        condition_number: f.condition_number,
        dof: f.dof,
    }
}

fn check_quality(warnings: &mut Vec<String>, response: &str, f: &LsqFit) {
    if f.condition_number.is_nan() || f.condition_number >= ILL_CONDITIONED {
        warnings.push(format!(
            "{response}: ill-conditioned fit (condition number {:.3e}): the regressors are nearly collinear over this range; widen the sweep",
            f.condition_number
        ));
    }
    if f.r2 < 0.95 {
        warnings.push(format!("{response}: poor fit, R² = {:.4}", f.r2));
    }
}

fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
        .collect()
}

fn range(x: &[f64]) -> (f64, f64) {
    x.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        })
}

fn conditions_map(c: &Conditions) -> BTreeMap<String, f64> {
    let mut m = BTreeMap::new();
    m.insert("rho_kgpm3".into(), c.rho);
    m.insert("length_m".into(), c.length);
    for (k, v) in [
        ("speed_mps", c.speed),
        ("area_m2", c.area),
        ("amplitude_m", c.amplitude),
        ("theta0_deg", c.theta0_deg),
        ("frequency_hz", c.frequency_hz),
    ] {
        if let Some(v) = v {
            m.insert(k.into(), v);
        }
    }
    m
}

/// A regression on basis functions of one regressor.
struct Regression {
    basis: Vec<fn(f64) -> f64>,
    intercept: bool,
}

fn regress(x: &[f64], y: &[f64], r: &Regression) -> Result<LsqFit, LsqError> {
    let rows: Vec<Vec<f64>> = x
        .iter()
        .map(|&xi| r.basis.iter().map(|f| f(xi)).collect())
        .collect();
    fit(&rows, y, r.intercept)
}

fn panel(
    title: &str,
    x_label: &str,
    y_label: &str,
    xs_plot: &[f64],
    y: &[f64],
    eval: impl Fn(f64) -> f64,
    x_to_plot: impl Fn(f64) -> f64,
) -> Panel {
    let (lo, hi) = range(xs_plot);
    Panel {
        title: title.into(),
        x_label: x_label.into(),
        y_label: y_label.into(),
        points: xs_plot.iter().copied().zip(y.iter().copied()).collect(),
        curve: linspace(lo, hi, 200)
            .into_iter()
            .map(|xp| (xp, eval(x_to_plot(xp))))
            .collect(),
    }
}

fn ev(f: &LsqFit, basis: &[fn(f64) -> f64], x: f64) -> f64 {
    f.coef.iter().zip(basis).map(|(c, b)| c * b(x)).sum()
}

// --- α sweep (Chen et al. Eqs. 65–68) --------------------------------------------------

/// α sweep at fixed speed U (Chen et al. Eqs. 65–68): drag, lift and pitching moment
/// against the angle of attack α (read in deg, fitted in rad) by multiple linear regression,
///
/// ```text
/// Q(α) = Q_0 + Q_a α + Q_a2 α²           (drag_N)
/// Y(α) = Y_a α + Y_a2 α² + Y_a3 α³       (lift_N, no intercept)
/// M(α) = M_0 + M_a α                     (moment_Nm)
/// ```
///
/// with the non-dimensional coefficients C_Qi = Q_i / (½ρU²S), C_Yi = Y_i / (½ρU²S) and
/// C_Mi = M_i / (½ρU²S l), which are the FMU's and go into [`Outcome::fmu_parameters`].
/// Requires ρ, l, U and S > 0 and at least four rows.
pub fn alpha(t: &Table, c: &Conditions) -> Result<Outcome, FitError> {
    let u = need(c.speed, "speed", "alpha")?;
    let s = need(c.area, "area", "alpha")?;
    need(Some(c.rho), "rho", "alpha")?;
    need(Some(c.length), "length", "alpha")?;
    t.require_rows(3)?;
    let deg = t.col("alpha_deg").unwrap_or_default();
    let a: Vec<f64> = deg.iter().map(|d| d.to_radians()).collect();
    let qs = 0.5 * c.rho * u * u * s;
    let qsl = qs * c.length;
    let regs = [
        (
            "drag_N",
            Regression {
                basis: vec![|_| 1.0, |x| x, |x| x * x],
                intercept: true,
            },
            qs,
        ),
        (
            "lift_N",
            Regression {
                basis: vec![|x| x, |x| x * x, |x| x * x * x],
                intercept: false,
            },
            qs,
        ),
        (
            "moment_Nm",
            Regression {
                basis: vec![|_| 1.0, |x| x],
                intercept: true,
            },
            qsl,
        ),
    ];
    let names = [
        vec![
            ("Q_0", "N", "C_Q0"),
            ("Q_a", "N/rad", "C_Qa"),
            ("Q_a2", "N/rad2", "C_Qa2"),
        ],
        vec![
            ("Y_a", "N/rad", "C_Ya"),
            ("Y_a2", "N/rad2", "C_Ya2"),
            ("Y_a3", "N/rad3", "C_Ya3"),
        ],
        vec![("M_0", "N.m", "C_M0"), ("M_a", "N.m/rad", "C_Ma")],
    ];
    let labels = ["1/2 rho U^2 S", "1/2 rho U^2 S", "1/2 rho U^2 S l"];
    let mut coefficients = Vec::new();
    let mut quality_v = Vec::new();
    let mut warnings = Vec::new();
    let mut fmu = BTreeMap::new();
    let mut panels = Vec::new();
    for (k, (col, reg, norm)) in regs.iter().enumerate() {
        let y = t.col(col).unwrap_or_default();
        let f = regress(&a, y, reg)?;
        for ((name, unit, cname), (v, se)) in names[k].iter().zip(f.coef.iter().zip(&f.std_err)) {
            let spec = Spec {
                name: name.to_string(),
                unit: unit.to_string(),
                prime: Some((cname.to_string(), *norm, labels[k].into())),
            };
            coefficients.push(coefficient(spec, *v, *se));
            fmu.insert(cname.to_string(), v / norm);
        }
        quality_v.push(quality(col, &f));
        check_quality(&mut warnings, col, &f);
        let basis = reg.basis.clone();
        panels.push(panel(
            col,
            "alpha [deg]",
            col,
            deg,
            y,
            |x| ev(&f, &basis, x),
            |d| d.to_radians(),
        ));
    }
    Ok(Outcome {
        fit: Fit {
            kind: "alpha".into(),
            source: t.file.clone(),
            n_points: t.len(),
            conditions: conditions_map(c),
            coefficients,
            quality: quality_v,
            warnings,
        },
        fmu_parameters: fmu,
        panels,
    })
}

// --- generic single-regressor regressions ---------------------------------------------

/// One response regressed on basis functions of x; coefficient names, units and prime
/// normalisations per basis function.
struct Response<'a> {
    column: &'a str,
    reg: Regression,
    coefs: Vec<(&'a str, &'a str, Norm)>,
}

impl<'a> Response<'a> {
    fn new(
        column: &'a str,
        basis: Vec<fn(f64) -> f64>,
        intercept: bool,
        coefs: Vec<(&'a str, &'a str, Norm)>,
    ) -> Self {
        Self {
            column,
            reg: Regression { basis, intercept },
            coefs,
        }
    }
}

/// The regressor of a sweep: its values, the values plotted on the x axis (e.g. β in deg
/// for v = U sin β), their label, and the map from plotted to regressor values.
struct Regressor<'a> {
    values: &'a [f64],
    plotted: &'a [f64],
    label: &'a str,
    from_plotted: fn(f64, &Conditions) -> f64,
}

fn regressions(
    kind: &str,
    t: &Table,
    c: &Conditions,
    x: Regressor,
    responses: Vec<Response>,
) -> Result<Outcome, FitError> {
    let Regressor {
        values: x,
        plotted: x_plot,
        label: x_label,
        from_plotted: x_of_plot,
    } = x;
    let mut coefficients = Vec::new();
    let mut quality_v = Vec::new();
    let mut warnings = Vec::new();
    let mut panels = Vec::new();
    for r in responses {
        let Some(y) = t.col(r.column) else { continue };
        t.require_rows(r.reg.basis.len())?;
        let f = regress(x, y, &r.reg)?;
        for ((name, unit, norm), (v, se)) in r.coefs.iter().zip(f.coef.iter().zip(&f.std_err)) {
            coefficients.push(coefficient(sname(name, unit, *norm, c), *v, *se));
        }
        quality_v.push(quality(r.column, &f));
        check_quality(&mut warnings, r.column, &f);
        let basis = r.reg.basis.clone();
        panels.push(panel(
            r.column,
            x_label,
            r.column,
            x_plot,
            y,
            |xx| ev(&f, &basis, xx),
            |xp| x_of_plot(xp, c),
        ));
    }
    Ok(Outcome {
        fit: Fit {
            kind: kind.into(),
            source: t.file.clone(),
            n_points: t.len(),
            conditions: conditions_map(c),
            coefficients,
            quality: quality_v,
            warnings,
        },
        fmu_parameters: BTreeMap::new(),
        panels,
    })
}

const F0: Norm = Norm::new(2, 2);
const F1: Norm = Norm::new(2, 1);
const F2: Norm = Norm::new(2, 0);
const M0: Norm = Norm::new(3, 2);
const M1: Norm = Norm::new(3, 1);
const M2: Norm = Norm::new(3, 0);

/// Straight-line tow, a speed sweep of the axial force X against the surge speed u:
/// `X = X_u u + X_uu u|u|` (default, no intercept) or, with `model` = `"linear"`,
/// `X = X_0 + X_u u`. Primes X'_0 = X_0 / (½ρL²U²), X'_u = X_u / (½ρL²U),
/// X'_uu = X_uu / (½ρL²). Requires U > 0.
pub fn straight(t: &Table, c: &Conditions) -> Result<Outcome, FitError> {
    need(c.speed, "speed", "straight")?;
    let u = t.col("u_mps").unwrap_or_default().to_vec();
    let linear = match c.model.as_deref() {
        None | Some("quadratic") => false,
        Some("linear") => true,
        Some(m) => {
            return Err(FitError::Flag(format!(
                "straight: --model {m}: use quadratic or linear"
            )))
        }
    };
    let resp = if linear {
        Response::new(
            "X_N",
            vec![|_| 1.0, |u| u],
            true,
            vec![("X_0", "N", F0), ("X_u", "N.s/m", F1)],
        )
    } else {
        Response::new(
            "X_N",
            vec![|u| u, |u| u * u.abs()],
            false,
            vec![("X_u", "N.s/m", F1), ("X_uu", "N.s2/m2", F2)],
        )
    };
    let x = Regressor {
        values: &u,
        plotted: &u,
        label: "u [m/s]",
        from_plotted: |x, _| x,
    };
    regressions("straight", t, c, x, vec![resp])
}

/// Vertical-flow sweep against the heave velocity w at forward speed U:
///
/// ```text
/// Z = Z_0 + Z_w w + Z_ww w|w|            (Z_N)
/// X = X_0 + X_ww w²                      (X_N, if present)
/// M = M_0 + M_w w + M_ww w|w|            (M_Nm, if present)
/// ```
///
/// Force primes divide by ½ρL²U², ½ρL²U, ½ρL² (e.g. Z'_w = Z_w / (½ρL²U)), moment
/// primes by ½ρL³U², ½ρL³U, ½ρL³. Requires U > 0.
pub fn vertical(t: &Table, c: &Conditions) -> Result<Outcome, FitError> {
    need(c.speed, "speed", "vertical")?;
    let w = t.col("w_mps").unwrap_or_default().to_vec();
    let quad: Vec<fn(f64) -> f64> = vec![|_| 1.0, |w| w, |w| w * w.abs()];
    let responses = vec![
        Response::new(
            "Z_N",
            quad.clone(),
            true,
            vec![
                ("Z_0", "N", F0),
                ("Z_w", "N.s/m", F1),
                ("Z_ww", "N.s2/m2", F2),
            ],
        ),
        Response::new(
            "X_N",
            vec![|_| 1.0, |w| w * w],
            true,
            vec![("X_0", "N", F0), ("X_ww", "N.s2/m2", F2)],
        ),
        Response::new(
            "M_Nm",
            quad,
            true,
            vec![
                ("M_0", "N.m", M0),
                ("M_w", "N.s", M1),
                ("M_ww", "N.s2/m", M2),
            ],
        ),
    ];
    let x = Regressor {
        values: &w,
        plotted: &w,
        label: "w [m/s]",
        from_plotted: |x, _| x,
    };
    regressions("vertical", t, c, x, responses)
}

/// Oblique tow (drift sweep) at speed U: the drift angle β (deg) gives the sway velocity
/// v = U sin β, and
///
/// ```text
/// X = X_0 + X_vv v²                      (X_N)
/// Y = Y_0 + Y_v v                        (Y_N)
/// K = K_0 + K_v v                        (K_Nm, if present)
/// N = N_0 + N_v v                        (N_Nm, if present)
/// ```
///
/// Primes Y'_v = Y_v / (½ρL²U), X'_vv = X_vv / (½ρL²), N'_v = N_v / (½ρL³U), …;
/// the panels are plotted against β. Requires U > 0.
pub fn drift(t: &Table, c: &Conditions) -> Result<Outcome, FitError> {
    let u = need(c.speed, "speed", "drift")?;
    let beta = t.col("beta_deg").unwrap_or_default().to_vec();
    let v: Vec<f64> = beta.iter().map(|b| u * b.to_radians().sin()).collect();
    let lin: Vec<fn(f64) -> f64> = vec![|_| 1.0, |v| v];
    let responses = vec![
        Response::new(
            "X_N",
            vec![|_| 1.0, |v| v * v],
            true,
            vec![("X_0", "N", F0), ("X_vv", "N.s2/m2", F2)],
        ),
        Response::new(
            "Y_N",
            lin.clone(),
            true,
            vec![("Y_0", "N", F0), ("Y_v", "N.s/m", F1)],
        ),
        Response::new(
            "K_Nm",
            lin.clone(),
            true,
            vec![("K_0", "N.m", M0), ("K_v", "N.s", M1)],
        ),
        Response::new(
            "N_Nm",
            lin,
            true,
            vec![("N_0", "N.m", M0), ("N_v", "N.s", M1)],
        ),
    ];
    let x = Regressor {
        values: &v,
        plotted: &beta,
        label: "beta [deg]",
        from_plotted: |b, c| c.speed.unwrap_or(0.0) * b.to_radians().sin(),
    };
    regressions("drift", t, c, x, responses)
}

// --- planar motion mechanism (Hua et al. Eqs. 12–20) -----------------------------------

/// How many leading samples span the largest whole number of periods, [t0, t0 + nT).
/// A record of n samples at spacing Δt covers t_last − t0 + Δt. Warns when it holds
/// less than one period (then all samples are used).
fn whole_cycles(t: &[f64], period: f64, warnings: &mut Vec<String>) -> usize {
    let (t0, t1) = (t[0], t[t.len() - 1]);
    let dt = (t1 - t0) / (t.len() - 1) as f64;
    let span = (t1 - t0 + dt) / period;
    let cycles = (span + 1e-9).floor();
    if cycles < 1.0 {
        warnings.push(format!(
            "PMM record spans {span:.3} periods, less than one cycle: the first-harmonic fit is not orthogonal and may be biased"
        ));
        return t.len();
    }
    let t_end = t0 + cycles * period - 1e-9 * period;
    t.iter().take_while(|&&ti| ti < t_end).count()
}

fn pmm(
    kind: &str,
    t: &Table,
    c: &Conditions,
    motion_amplitude: f64,
    names: [(&str, &str, Norm); 6],
) -> Result<Outcome, FitError> {
    let f_hz = need(c.frequency_hz, "frequency", kind)?;
    need(c.speed, "speed", kind)?;
    t.require_rows(3)?;
    let time = t.col("t_s").unwrap_or_default();
    let omega = 2.0 * PI * f_hz;
    let mut warnings = Vec::new();
    let n = whole_cycles(time, 1.0 / f_hz, &mut warnings);
    let ts = &time[..n];
    let rows: Vec<Vec<f64>> = ts
        .iter()
        .map(|&ti| vec![1.0, (omega * ti).sin(), (omega * ti).cos()])
        .collect();
    let mut coefficients = Vec::new();
    let mut quality_v = Vec::new();
    let mut panels = Vec::new();
    // Z = Z_0 + X_acc·(−A ω² sin ωt) + X_vel·(A ω cos ωt): sin coefficient → acceleration
    // derivative, cos coefficient → velocity derivative.
    let a = motion_amplitude;
    for (k, col) in ["Z_N", "M_Nm"].iter().enumerate() {
        let y = &t.col(col).unwrap_or_default()[..n];
        let f = fit(&rows, y, true)?;
        let (n0, n_acc, n_vel) = (names[3 * k], names[3 * k + 1], names[3 * k + 2]);
        let scale = [1.0, -1.0 / (a * omega * omega), 1.0 / (a * omega)];
        for (j, (name, unit, norm)) in [n0, n_acc, n_vel].iter().enumerate() {
            let v = f.coef[j] * scale[j];
            let se = f.std_err[j] * scale[j].abs();
            coefficients.push(coefficient(sname(name, unit, *norm, c), v, se));
        }
        quality_v.push(quality(col, &f));
        check_quality(&mut warnings, col, &f);
        let coef = f.coef.clone();
        let (lo, hi) = range(ts);
        panels.push(Panel {
            title: format!("{col} (first harmonic over {n} samples)"),
            x_label: "t [s]".into(),
            y_label: col.to_string(),
            points: ts.iter().copied().zip(y.iter().copied()).collect(),
            curve: linspace(lo, hi, 400)
                .into_iter()
                .map(|x| {
                    (
                        x,
                        coef[0] + coef[1] * (omega * x).sin() + coef[2] * (omega * x).cos(),
                    )
                })
                .collect(),
        });
    }
    let mut conds = conditions_map(c);
    conds.insert("omega_radps".into(), omega);
    conds.insert("samples_used".into(), n as f64);
    let mut fmu_parameters = BTreeMap::new();
    if c.apply {
        // Heave gives the FMU's Z_wdot; pitch its M_qdot and the coupling Z_qdot. The PMM's
        // heave axis z points down (SNAME), the plant's y_B up: the diagonal derivatives
        // keep their sign, the coupling Z_qdot (z force per pitch acceleration) changes it.
        let names: &[(&str, f64)] = if kind == "pmm-heave" {
            &[("Z_wdot", 1.0)]
        } else {
            &[("M_qdot", 1.0), ("Z_qdot", -1.0)]
        };
        for &(name, sign) in names {
            if let Some(co) = coefficients.iter().find(|co| co.name == name) {
                fmu_parameters.insert(name.to_string(), sign * co.value);
            }
        }
    }
    Ok(Outcome {
        fit: Fit {
            kind: kind.into(),
            source: t.file.clone(),
            n_points: t.len(),
            conditions: conds,
            coefficients,
            quality: quality_v,
            warnings,
        },
        fmu_parameters,
        panels,
    })
}

/// PMM pure heave (Hua et al. Eqs. 12–20) at speed U: z = a sin ωt, so
/// w = aω cos ωt and ẇ = −aω² sin ωt. Over the whole cycles of the record the forces are
/// fitted by their first harmonic, Z = c_0 + c_s sin ωt + c_c cos ωt, and
///
/// ```text
/// Z_0 = c_0,   Z_wdot = −c_s / (a ω²),   Z_w = c_c / (a ω)
/// ```
///
/// (M_0, M_wdot, M_w likewise from M). Primes Z'_wdot = Z_wdot / (½ρL³),
/// Z'_w = Z_w / (½ρL²U), M'_wdot = M_wdot / (½ρL⁴), M'_w = M_w / (½ρL³U).
/// With [`Conditions::apply`], Z_wdot goes into [`Outcome::fmu_parameters`].
/// Requires a, f and U > 0 and at least four rows.
pub fn pmm_heave(t: &Table, c: &Conditions) -> Result<Outcome, FitError> {
    let a = need(c.amplitude, "amplitude", "pmm-heave")?;
    pmm(
        "pmm-heave",
        t,
        c,
        a,
        [
            ("Z_0", "N", F0),
            ("Z_wdot", "kg", Norm::new(3, 0)),
            ("Z_w", "N.s/m", F1),
            ("M_0", "N.m", M0),
            ("M_wdot", "kg.m", Norm::new(4, 0)),
            ("M_w", "N.s", M1),
        ],
    )
}

/// PMM pure pitch (Hua et al. Eqs. 12–20) at speed U with w = 0: θ = θ0 sin ωt, so
/// q = θ0 ω cos ωt and q̇ = −θ0 ω² sin ωt. Over the whole cycles of the record the forces
/// are fitted by their first harmonic, Z = c_0 + c_s sin ωt + c_c cos ωt, and
///
/// ```text
/// Z_0 = c_0,   Z_qdot = −c_s / (θ0 ω²),   Z_q = c_c / (θ0 ω)     (θ0 in rad)
/// ```
///
/// (M_0, M_qdot, M_q likewise from M). Primes Z'_qdot = Z_qdot / (½ρL⁴),
/// Z'_q = Z_q / (½ρL³U), M'_qdot = M_qdot / (½ρL⁵), M'_q = M_q / (½ρL⁴U).
/// With [`Conditions::apply`], M_qdot and −Z_qdot (the plant's y_B points up, the PMM's
/// z down) go into [`Outcome::fmu_parameters`] as `M_qdot` and `Z_qdot`.
/// Requires θ0, f and U > 0 and at least four rows.
pub fn pmm_pitch(t: &Table, c: &Conditions) -> Result<Outcome, FitError> {
    let th = need(c.theta0_deg, "theta0", "pmm-pitch")?.to_radians();
    pmm(
        "pmm-pitch",
        t,
        c,
        th,
        [
            ("Z_0", "N", F0),
            ("Z_qdot", "kg.m", Norm::new(4, 0)),
            ("Z_q", "N.s", Norm::new(3, 1)),
            ("M_0", "N.m", M0),
            ("M_qdot", "kg.m2", Norm::new(5, 0)),
            ("M_q", "N.m.s", Norm::new(4, 1)),
        ],
    )
}

/// Columns each kind reads: (required, optional).
pub fn columns(kind: &str) -> Option<(&'static [&'static str], &'static [&'static str])> {
    Some(match kind {
        "alpha" => (&["alpha_deg", "drag_N", "lift_N", "moment_Nm"], &[]),
        "straight" => (&["u_mps", "X_N"], &[]),
        "vertical" => (&["w_mps", "Z_N"], &["X_N", "M_Nm"]),
        "drift" => (&["beta_deg", "X_N", "Y_N"], &["K_Nm", "N_Nm"]),
        "pmm-heave" | "pmm-pitch" => (&["t_s", "Z_N", "M_Nm"], &[]),
        _ => return None,
    })
}

/// Run the fit of `kind` on a table.
pub fn run(kind: &str, t: &Table, c: &Conditions) -> Result<Outcome, FitError> {
    match kind {
        "alpha" => alpha(t, c),
        "straight" => straight(t, c),
        "vertical" => vertical(t, c),
        "drift" => drift(t, c),
        "pmm-heave" => pmm_heave(t, c),
        "pmm-pitch" => pmm_pitch(t, c),
        other => Err(FitError::Flag(format!("unknown kind `{other}`"))),
    }
}
