//! The FMU's resources: the resource-location URI handed to fmi2Instantiate and the
//! parameter database shipped in `resources/`.

use std::path::PathBuf;

use super::variables::{by_name, Access};
use crate::hydro_db::{self, HydroDatabase};
use crate::physics::Params;

/// File in `resources/` that holds the default parameters (a JSON object of
/// [`Params`] fields; absent fields take the built-in defaults).
pub const PARAMETER_FILE: &str = "parameters.json";

/// Turn a `file:` URI into a path for `std::fs`: drive letters, UNC hosts, backslashes
/// and percent-encoding as [`super::uri`] parses them; rejects other schemes.
pub fn uri_to_path(uri: &str) -> Result<PathBuf, String> {
    super::uri::file_uri_to_path(uri)
}

/// Read and validate the parameter file from the resource directory, then apply the
/// coefficient database `hydro.json` over it when the FMU carries one.
pub fn load_parameters(resource_uri: &str) -> Result<Params, String> {
    let dir = uri_to_path(resource_uri)?;
    let file = dir.join(PARAMETER_FILE);
    let text = std::fs::read_to_string(&file)
        .map_err(|e| format!("cannot read the parameter file {}: {e}", file.display()))?;
    let mut params =
        Params::from_json(&text).map_err(|e| format!("parameter file {}: {e}", file.display()))?;
    let hydro = dir.join(hydro_db::FILE);
    if hydro.exists() {
        let text = std::fs::read_to_string(&hydro)
            .map_err(|e| format!("cannot read {}: {e}", hydro.display()))?;
        let db =
            HydroDatabase::from_json(&text).map_err(|e| format!("{}: {e}", hydro.display()))?;
        apply_database(&mut params, &db).map_err(|e| format!("{}: {e}", hydro.display()))?;
    }
    Ok(params)
}

/// Set the database's `fmu_parameters` on `params` through the variable table; every
/// name must be a parameter of the FMU. The result is validated.
pub fn apply_database(params: &mut Params, db: &HydroDatabase) -> Result<(), String> {
    for (name, &value) in &db.fmu_parameters {
        match by_name(name).map(|(_, v)| v.access) {
            Some(Access::Param { set, .. }) => {
                set(params, value).map_err(|why| format!("`{name}` = {value}: {why}"))?
            }
            _ => {
                return Err(format!(
                    "fmu_parameters names `{name}`, which is not a parameter of this FMU"
                ))
            }
        }
    }
    params.validate().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uri_forms() {
        for uri in [
            "file:///tmp/a%20b/res",
            "file://localhost/tmp/a%20b/res",
            "file:/tmp/a%20b/res",
        ] {
            assert_eq!(
                uri_to_path(uri).unwrap_or_else(|e| panic!("{e}")),
                PathBuf::from("/tmp/a b/res"),
                "{uri}"
            );
        }
        assert!(uri_to_path("http://x/y").is_err());
        assert!(uri_to_path("file://server/share").is_err());
        assert!(uri_to_path("file:relative").is_err());
    }
}
