//! The `controller` FMU: a rotor-bearing controller from a controller description (SPEC.md
//! sections 2, 5, 7, 8). A thin mapping of ports onto [`rotorsim::controller::Controller`],
//! where the laws, the sampling and the limits live.
//!
//! Ports: inputs `<sensor>.rz`, `<sensor>.ry` [m] for every configured sensor, `Omega` [rad/s]
//! for a scheduled (LPV) controller, `integrator_on` (Boolean) when a PD law has an integrator;
//! outputs `<actuator>.i_z`, `<actuator>.i_y` [A], the control currents of bearing axes 1 and 2
//! (the AMB FMU's inputs). A sampled controller's outputs are held samples: no direct
//! feedthrough. A continuous one with a direct term `D` declares exactly the sensors each
//! output depends on.
//!
//! With `[model.recovery]` (docs/RECOVERY.md) the FMU also takes the rotor angle `phi` [rad]
//! and outputs the recovery logic's status (Real, discrete, whole numbers for the first two): `recovery.state` (0 idle, 1 detecting,
//! 2 estimating, 3 recovering, 4 recovered, 5 failed), `recovery.attempts`, `recovery.force`
//! [N], `recovery.force_phase` and `recovery.contact_phase` [rad] (rotating frame) and
//! `recovery.sigma` [rad]; without it the FMU is unchanged.
//!
//! The model (`ControllerFmu`) lives in [`fmu_models::controller`], so that the system FMU can run it in
//! process; this crate exports it through the C ABI.

pub use fmu_models::controller::ControllerFmu;

fmi2_export::export_fmu!(crate::ControllerFmu);

#[cfg(test)]
mod golden {
    use super::ControllerFmu;
    use fmi2_export::catalogue::assert_golden_files_of_crate;
    use std::path::Path;

    /// The reviewed golden modelDescription of the default controller FMUs (the crate's entries
    /// with a golden file in the catalogue `configs/fmus.toml`); regenerate with
    /// `scripts/update-golden` after reviewing the diff.
    #[test]
    fn model_descriptions_equal_the_golden_files() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        assert_golden_files_of_crate::<ControllerFmu>(&root, env!("CARGO_PKG_NAME"));
    }
}
