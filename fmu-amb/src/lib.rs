//! The `amb` FMU: one radial active magnetic bearing (SPEC.md section 4, thesis 2.2).
//!
//! A thin mapping of FMU variables onto [`rotorsim::amb`]; all physics lives there.
//! Inputs `i_z`, `i_y` (control currents of bearing axes 1 and 2), `rz`, `ry` (rotor displacement
//! at the bearing, station frame, relative to the housing); outputs `Fz`, `Fy`, the force on the
//! rotor. The outputs are the low-pass state, so they have no direct feedthrough.
//!
//! The model (`AmbFmu`) lives in [`fmu_models::amb`], so that the system FMU can run it in
//! process; this crate exports it through the C ABI.

pub use fmu_models::amb::AmbFmu;

fmi2_export::export_fmu!(crate::AmbFmu);

/// The reviewed golden modelDescription of the default FMU (`modelDescription/amb.xml`, the
/// crate's entry in the catalogue `configs/fmus.toml`).
/// Any change to the interface shows up as a diff to review; after reviewing, regenerate with
/// `scripts/update-golden`.
#[cfg(test)]
mod golden {
    use super::AmbFmu;
    use fmi2_export::catalogue::assert_golden_files_of_crate;
    use fmi2_export::instance::define;
    use std::path::Path;

    #[test]
    fn model_description_equals_the_golden_file() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        assert_golden_files_of_crate::<AmbFmu>(&root, env!("CARGO_PKG_NAME"));
        let golden = std::fs::read_to_string(root.join("modelDescription/amb.xml")).unwrap();
        // The default binary with no resources has the same variables; only the digest of the
        // description (and so the GUID) differs.
        let (default, _) = define::<AmbFmu>(None).unwrap();
        assert!(!default.xml.contains("VendorAnnotations") && golden.contains("VendorAnnotations"));
        let variables = |xml: &str| xml[xml.find("<ModelVariables>").unwrap()..].to_string();
        assert_eq!(variables(&default.xml), variables(&golden));
    }
}
