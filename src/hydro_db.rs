//! The hydrodynamic coefficient database: written by `hydro-fit`, packed into the FMU
//! as `resources/hydro.json` by `fmu-build --resource hydro.json=FILE`, read by the FMU at instantiation.
//!
//! Schema (version 1), JSON:
//!
//! ```text
//! {
//!   "schema": "uuv-tmv/hydro-db", "version": 1,
//!   "fits": [ Fit, ... ],              // every identification run, with its quality
//!   "fmu_parameters": { "C_Q0": 0.07, ... }   // what the FMU applies (α-sweep results)
//! }
//! Fit = { "kind": "alpha" | "straight" | "vertical" | "drift" | "pmm-heave" | "pmm-pitch",
//!         "source": "file.csv", "n_points": 17, "conditions": { "speed_mps": 1.0, ... },
//!         "coefficients": [ Coefficient, ... ], "quality": [ Quality, ... ], "warnings": [ "..." ] }
//! Coefficient = { "name": "Z_w", "value": -41.2, "std_error": 0.3, "unit": "N.s/m",
//!                 "prime_name": "Z_w'", "prime": -0.0439, "prime_std_error": 0.0003,
//!                 "normalisation": "1/2 rho L^2 U" }
//! Quality = { "response": "Z_N", "r2": 0.999, "rms": 0.01, "condition_number": 3.2,
//!             "dof": 14 }
//! ```
//!
//! Only `fmu_parameters` changes the plant (the α-sweep polynomials, and the added-mass
//! derivatives `X_udot`, `Z_wdot`, `M_qdot` that `hydro-fit --apply` writes there); the
//! other manoeuvring derivatives of the fits are carried for the record.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::physics::Params;

/// Schema name every database carries in its `schema` field.
pub const SCHEMA: &str = "uuv-tmv/hydro-db";
/// Schema version this build writes and reads.
pub const VERSION: u32 = 1;
/// File name inside the FMU's `resources/`.
pub const FILE: &str = "hydro.json";

/// One identified coefficient (a hydrodynamic derivative or a polynomial term),
/// dimensional, with its standard error and, where defined, its non-dimensional form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Coefficient {
    /// Name in SNAME notation, e.g. `Z_w`, `M_qdot`, or `Q_a` for an α-sweep term.
    pub name: String,
    /// Dimensional value, in `unit`.
    pub value: f64,
    /// Standard error of `value` from the least-squares covariance, in `unit`.
    pub std_error: f64,
    /// SI unit of `value`, e.g. `N.s/m`.
    pub unit: String,
    /// Name of the non-dimensional form: the SNAME prime `<name>'`, or the force
    /// coefficient (`C_Qa`, ...) of an α sweep.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub prime_name: Option<String>,
    /// Non-dimensional value: `value` divided by the normalisation (e.g. ½ρ L³ U).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub prime: Option<f64>,
    /// Standard error of `prime`.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub prime_std_error: Option<f64>,
    /// The normalisation as text, e.g. `1/2 rho L^3 U` or `1/2 rho U^2 S`.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub normalisation: Option<String>,
}

/// Goodness of one least-squares regression b ≈ A x (n rows, p unknowns).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Quality {
    /// The fitted response column, e.g. `Z_N` or `drag_N`.
    pub response: String,
    /// Coefficient of determination R² = 1 − RSS/TSS (TSS about the mean when the model
    /// has an intercept, else about 0).
    pub r2: f64,
    /// Root-mean-square residual √(RSS/n), in the response's unit.
    pub rms: f64,
    /// Condition number κ = σ_max/σ_min of the column-scaled design matrix (collinearity
    /// of the regressors; ∞ when rank-deficient).
    pub condition_number: f64,
    /// Residual degrees of freedom n − p.
    pub dof: usize,
}

/// One identification run: its kind, data, test conditions, coefficients and quality.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fit {
    /// The run: `alpha`, `straight`, `vertical`, `drift`, `pmm-heave` or `pmm-pitch`.
    pub kind: String,
    /// File name of the input table.
    pub source: String,
    /// Number of data rows in the table.
    pub n_points: usize,
    /// Test conditions and reference quantities, keyed with their unit (`rho_kgpm3`,
    /// `length_m`, `speed_mps`, ...).
    pub conditions: BTreeMap<String, f64>,
    /// The identified coefficients.
    pub coefficients: Vec<Coefficient>,
    /// The quality of each regression of the run.
    pub quality: Vec<Quality>,
    /// Warnings raised by the run (ill-conditioning, poor R², ...).
    pub warnings: Vec<String>,
}

/// The whole database: every fit, and the plant parameters the FMU applies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HydroDatabase {
    /// Schema name, [`SCHEMA`].
    pub schema: String,
    /// Schema version, [`VERSION`].
    pub version: u32,
    /// Every identification run, for the record.
    pub fits: Vec<Fit>,
    /// Plant parameters by name (`C_Q0`, `Z_wdot`, ...), in the plant's SI units, set on
    /// [`Params`] by [`HydroDatabase::apply_to`].
    pub fmu_parameters: BTreeMap<String, f64>,
}

impl HydroDatabase {
    /// An empty database of the current schema and version.
    pub fn new() -> Self {
        Self {
            schema: SCHEMA.into(),
            version: VERSION,
            fits: Vec::new(),
            fmu_parameters: BTreeMap::new(),
        }
    }

    /// Parse and check the schema name, version and that every FMU value is finite.
    pub fn from_json(text: &str) -> Result<Self, String> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| format!("not a hydro database: {e}"))?;
        if !value.is_object() {
            return Err("not a hydro database: expected a JSON object with `schema`, `version`, `fits` and `fmu_parameters`".into());
        }
        let db: HydroDatabase =
            serde_json::from_value(value).map_err(|e| format!("not a hydro database: {e}"))?;
        if db.schema != SCHEMA {
            return Err(format!("schema is `{}`, expected `{SCHEMA}`", db.schema));
        }
        if db.version != VERSION {
            return Err(format!(
                "database version {} is not supported (this build reads {VERSION})",
                db.version
            ));
        }
        if let Some((k, v)) = db.fmu_parameters.iter().find(|(_, v)| !v.is_finite()) {
            return Err(format!("fmu_parameters.{k} = {v} is not finite"));
        }
        Ok(db)
    }

    /// Set the database's `fmu_parameters` on `params` by name; every name must be a
    /// parameter of the plant and every value inside its range. The result is
    /// validated as a whole.
    pub fn apply_to(&self, params: &mut Params) -> Result<(), String> {
        for (name, &value) in &self.fmu_parameters {
            let Some(f) = Params::field(name) else {
                return Err(format!(
                    "fmu_parameters names `{name}`, which is not a parameter of the plant"
                ));
            };
            f.check(value)
                .map_err(|why| format!("fmu_parameters.{name} = {value} {why}"))?;
            if !(f.set)(params, value) {
                return Err(format!(
                    "fmu_parameters.{name} = {value} is not a value of `{name}`"
                ));
            }
        }
        params.validate().map_err(|e| e.to_string())
    }

    /// Merge another database in: fits are appended; FMU parameters of `other` win.
    pub fn merge(&mut self, other: HydroDatabase) {
        self.fits.extend(other.fits);
        self.fmu_parameters.extend(other.fmu_parameters);
    }
}

impl Default for HydroDatabase {
    fn default() -> Self {
        Self::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_an_object_with_known_keys_is_a_database() {
        let err = |t: &str| HydroDatabase::from_json(t).unwrap_err();
        assert!(err(r#"["uuv-tmv/hydro-db", 1, [], {}]"#).contains("expected a JSON object"));
        assert!(err(r#"{"schema": "uuv-tmv/hydro-db", "version": 1, "fits": [], "fmu_parameters": {}, "x": 1}"#)
            .contains("unknown field `x`"));
        let ok = "\u{feff}{\"schema\": \"uuv-tmv/hydro-db\", \"version\": 1, \"fits\": [], \"fmu_parameters\": {\"C_Q0\": 0.08}}";
        let db = HydroDatabase::from_json(ok).unwrap();
        let mut p = Params::default();
        db.apply_to(&mut p).unwrap();
        assert_eq!(p.C_Q0, 0.08);
        let neg = r#"{"schema": "uuv-tmv/hydro-db", "version": 1, "fits": [], "fmu_parameters": {"C_Q0": -1}}"#;
        let e = HydroDatabase::from_json(neg)
            .unwrap()
            .apply_to(&mut p)
            .unwrap_err();
        assert!(e.contains("C_Q0") && e.contains("must be in [0, "), "{e}");
    }
}
