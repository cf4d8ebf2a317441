//! The physics of the coupled UUV–TMV plant, free of any FFI.
//!
//! * [`frames`]: the paper's frames A, B, C, D and planar vector helpers;
//! * [`params`]: the parameter set, defaults and validation;
//! * [`loads`]: hydrodynamic, hydrostatic and control loads;
//! * [`equations`]: mass matrix and generalised forces (paper Eqs. 54–57);
//! * [`integrator`]: Dormand–Prince 8(5,3) with dense output;
//! * [`plant`]: phases, events and metrics; [`outputs`]: what the plant reports;
//! * [`trim`]: the constant-velocity cruise trim; [`scenario`]: the paper's study.

pub mod equations;
pub mod frames;
pub mod integrator;
pub mod loads;
pub mod outputs;
pub mod params;
pub mod plant;
pub mod scenario;
pub mod trim;

pub use loads::Inputs;
pub use outputs::Outputs;
pub use params::{MassRatioCase, ParamError, Params, WaterPressureModel};
pub use plant::{Event, EventKind, Metrics, Phase, Plant, PlantError};
