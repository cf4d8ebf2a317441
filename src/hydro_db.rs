//! The hydrodynamic coefficient database: written by `hydro-fit`, packed into the FMU
//! as `resources/hydro.json` by `fmu-build --hydro`, read by the FMU at instantiation.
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
//! Coefficient = { "name": "Z_w", "value": -41.2, "std_error": 0.3, "unit": "N s/m",
//!                 "prime_name": "Zp_w", "prime": -0.0439, "prime_std_error": 0.0003,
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

pub const SCHEMA: &str = "uuv-tmv/hydro-db";
pub const VERSION: u32 = 1;
/// File name inside the FMU's `resources/`.
pub const FILE: &str = "hydro.json";

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Coefficient {
    pub name: String,
    pub value: f64,
    pub std_error: f64,
    pub unit: String,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub prime_name: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub prime: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub prime_std_error: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub normalisation: Option<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Quality {
    pub response: String,
    pub r2: f64,
    pub rms: f64,
    pub condition_number: f64,
    pub dof: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fit {
    pub kind: String,
    pub source: String,
    pub n_points: usize,
    pub conditions: BTreeMap<String, f64>,
    pub coefficients: Vec<Coefficient>,
    pub quality: Vec<Quality>,
    pub warnings: Vec<String>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HydroDatabase {
    pub schema: String,
    pub version: u32,
    pub fits: Vec<Fit>,
    pub fmu_parameters: BTreeMap<String, f64>,
}

impl HydroDatabase {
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
        let db: HydroDatabase =
            serde_json::from_str(text).map_err(|e| format!("not a hydro database: {e}"))?;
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
