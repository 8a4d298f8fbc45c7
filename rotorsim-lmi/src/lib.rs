//! LMI-based H-infinity synthesis, LTI and gain-scheduled (LPV), on the semidefinite solver
//! Clarabel (SPEC.md section 8, thesis 3.5-3.6, Apkarian, Gahinet and Becker 1995).
//!
//! Design time only: this crate links BLAS/LAPACK and is never a dependency of an FMU; the
//! controller FMU interpolates the vertex controllers it writes.

pub mod cqlf;
pub mod lpv;
pub mod sdp;
