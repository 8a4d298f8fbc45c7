//! Physics and control of flexible rotors in active magnetic bearings.
//!
//! This crate holds the models only: no FFI, no FMI. The FMU crates map their variables onto
//! the types here, and analysis and design tools call the same functions, so each physical law
//! exists exactly once (SPEC.md, "one way to do each thing").
//!
//! Conventions (SPEC.md section 2): SI units; every force is the force **acting on the rotor**
//! in the positive coordinate direction.

pub mod amb;
pub mod contact;
pub mod contact_modes;
pub mod control;
pub mod controller;
pub mod filter;
pub mod linalg;
pub mod recovery;
pub mod rotor;
pub mod unbalance;
