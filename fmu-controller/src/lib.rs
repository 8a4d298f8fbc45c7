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
    use fmi2_export::instance::assert_golden_model_descriptions;
    use std::path::Path;

    /// The reviewed golden modelDescription of the default controller FMUs; regenerate with
    /// `scripts/update-golden` after reviewing the diff.
    #[test]
    fn model_descriptions_equal_the_golden_files() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let pairs = [
            ("configs/rig-pd-controller.toml", "modelDescription/rig_pd.xml"),
            ("configs/rig-hinf-hard.toml", "modelDescription/rig_hinf_hard.xml"),
            ("configs/rig-hinf-soft.toml", "modelDescription/rig_hinf_soft.xml"),
            ("configs/rig-hinf-hard-0.toml", "modelDescription/rig_hinf_hard_0.xml"),
            ("configs/rig-hinf-soft-0.toml", "modelDescription/rig_hinf_soft_0.xml"),
            ("configs/rig-hinf-hard-static.toml", "modelDescription/rig_hinf_hard_static.xml"),
            ("configs/rig-hinf-soft-static.toml", "modelDescription/rig_hinf_soft_static.xml"),
            ("configs/rig-lpv8-hard.toml", "modelDescription/rig_lpv8_hard.xml"),
            ("configs/rig-lpv8-soft.toml", "modelDescription/rig_lpv8_soft.xml"),
            ("configs/rig-lpv-hard.toml", "modelDescription/rig_lpv.xml"),
            ("configs/disk-recovery-controller.toml", "modelDescription/disk_recovery.xml"),
            ("configs/rig-recovery-controller.toml", "modelDescription/rig_recovery.xml"),
        ];
        assert_golden_model_descriptions::<ControllerFmu>(&root, &pairs);
    }
}
