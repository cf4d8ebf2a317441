//! The FMI 2.0 co-simulation layer over the physics: no physics here.
//!
//! * [`variables`]: the variable table (value references, causality, units, access);
//! * [`model_description`]: `modelDescription.xml` and the GUID, generated from the table;
//! * [`instance`]: the state machine, get/set, DoStep, FMU state, logging;
//! * [`state_blob`]: the serialized FMU-state format;
//! * [`resources`]: resource-location URIs and the shipped parameter file;
//! * [`uri`]: the `file:` URI parser (POSIX, drive-letter and UNC forms), platform-independent;
//! * `exports`: the 34 `extern "C"` functions.

mod exports;
pub mod instance;
pub mod model_description;
pub mod resources;
pub mod state_blob;
pub mod uri;
pub mod variables;
