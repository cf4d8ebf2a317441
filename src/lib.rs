//! Coupled planar dynamics of an unmanned underwater vehicle (UUV) ejecting a
//! trans-medium vehicle (TMV) through a launch tube (Chen et al., Drones 2024, 8, 533),
//! as a Rust library ([`physics`]) and an FMI 2.0 co-simulation FMU ([`fmi`]).
#![allow(non_snake_case)]

pub mod fmi;
pub mod hydro_db;
pub mod physics;
