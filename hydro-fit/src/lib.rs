//! Hydrodynamic coefficient identification: from CFD or tow-tank tables to the
//! coefficient database the UuvTmvSeparation FMU loads.
//!
//! * [`table`]: CSV input with file/line/column errors;
//! * [`lsq`]: least squares by SVD with standard errors, R², RMS and condition number;
//! * [`kinds`]: the identification runs and their prime non-dimensionalisation;
//! * [`report`]: text report and SVG plot.
//!
//! The database schema is `uuv_tmv::hydro_db` (shared with the FMU that reads it).

pub mod kinds;
pub mod lsq;
pub mod report;
pub mod table;

pub use kinds::{run, Conditions, Outcome};
pub use table::Table;
pub use uuv_tmv::hydro_db::HydroDatabase;

/// A database holding one fit's outcome.
pub fn database(outcome: &Outcome) -> HydroDatabase {
    let mut db = HydroDatabase::new();
    db.fits.push(outcome.fit.clone());
    db.fmu_parameters = outcome.fmu_parameters.clone();
    db
}
