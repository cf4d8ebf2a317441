//! FMI 3.0 co-simulation from the same [`Model`](crate::Model) as FMI 2.0: its C types
//! ([`types`]), its functions over the shared [`Instance`](crate::Instance)
//! ([`ffi`]), its `modelDescription.xml` ([`model_description`]) and the `fmi3*` half
//! of [`export_fmu!`](crate::export_fmu) (`export.rs`).

mod export;
pub mod ffi;
pub mod model_description;
pub mod types;
