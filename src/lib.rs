//! Coupled planar dynamics of an unmanned underwater vehicle (UUV) ejecting a
//! trans-medium vehicle (TMV) through a launch tube (Chen et al., Drones 2024, 8, 533):
//! the plant ([`physics`]) and the hydrodynamic coefficient database it reads
//! ([`hydro_db`]). Free of FFI: the FMU is the crate `uuv-tmv-fmu` (`fmus/separation`)
//! on the export layer `fmi-export`.
#![allow(non_snake_case)]

pub mod hydro_db;
pub mod physics;
