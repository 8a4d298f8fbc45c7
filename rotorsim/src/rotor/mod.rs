//! Flexible rotor finite-element model (thesis 2.3, SPEC.md section 3): description, beam
//! elements, assembly, eigenvalues and harmonic responses.

pub mod config;
pub mod contact_stepper;
pub mod element;
pub mod modal;
pub mod reduced;
pub mod model;

pub use config::RotorConfig;
pub use model::RotorModel;
pub use faer::c64;
