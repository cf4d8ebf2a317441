//! The physics of the coupled UUV–TMV plant, free of any FFI and of FMU concepts.
//!
//! * [`frames`]: the paper's frames A, B, C, D and planar vector helpers;
//! * [`params`]: the parameter set, defaults, provenance and validation;
//! * [`paper`]: the paper's published numbers (`data/paper.json`);
//! * [`loads`]: hydrodynamic, hydrostatic and control loads; the plant's inputs;
//! * [`equations`]: mass matrix and generalised forces (paper Eqs. 54–57);
//! * [`integrator`]: Dormand–Prince 8(5,3) with dense output;
//! * [`hybrid`]: phases, event functions and reset maps; [`metrics`]: what they latch;
//! * [`extrema`]: the least pitch rate and deepest sinking inside a step;
//! * [`plant`]: the stepping driver (look-ahead, event location);
//! * [`report`]: what the plant reports at an instant;
//! * [`trim`]: the constant-velocity cruise trim; [`scenario`]: the paper's study;
//! * [`validity`]: the validity envelope (flags where the model stops describing the vehicle).

/// Records whose fields carry unit, range and meaning (the `records` crate).
pub use records as record;

pub mod equations;
pub mod extrema;
pub mod frames;
pub mod hybrid;
pub mod integrator;
pub mod loads;
pub mod math;
pub mod metrics;
pub mod paper;
pub mod params;
pub mod plant;
pub mod report;
pub mod scenario;
pub mod trim;
pub mod validity;

pub use hybrid::{Event, EventKind, Metrics, Mode, Phase};
pub use loads::Inputs;
pub use params::{MassRatioCase, ParamError, Params, ValidityAction, WaterPressureModel};
pub use plant::{Plant, PlantError};
pub use report::{BodyState, Report};
pub use validity::ValidityLog;
