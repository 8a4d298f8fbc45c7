//! The FMU models of the project: each a thin mapping of declared variables onto the physics
//! library [`rotorsim`], implementing [`fmi2_export::Model`]. No C ABI here: the FMU crates
//! (`fmu-amb`, `fmu-contact`, `fmu-controller`, `fmu-rotor`) export one model each through
//! `fmi2_export::export_fmu!`, and the system FMU (`fmu-system`) runs several in one process.

pub mod amb;
pub mod contact;
pub mod controller;
pub mod rotor;
