//! The `contact` FMU: one auxiliary bearing (SPEC.md section 6, thesis 2.2.4).
//!
//! A thin mapping of FMU variables onto [`rotorsim::contact`]; all physics lives there.
//! Inputs `rz`, `ry` (journal displacement at the contact station, relative to the housing),
//! `vz`, `vy` (its velocity), `Omega` (spin); outputs `Fz`, `Fy` (force on the rotor), `Fr`
//! (radial contact force) and `in_contact`. The FMU has no state: its outputs are an algebraic
//! map of the current inputs (direct feedthrough, declared in ModelStructure), recomputed
//! whenever an input is set.
//!
//! The model (`ContactFmu`) lives in [`fmu_models::contact`], so that the system FMU can run it in
//! process; this crate exports it through the C ABI.

pub use fmu_models::contact::ContactFmu;

fmi2_export::export_fmu!(crate::ContactFmu);

/// The reviewed golden modelDescription of the default FMU (`modelDescription/contact.xml`, the
/// crate's entry with a golden file in the catalogue `configs/fmus.toml`).
/// Any change to the interface shows up as a diff to review; after reviewing, regenerate with
/// `scripts/update-golden`.
#[cfg(test)]
mod golden {
    use super::ContactFmu;
    use fmi2_export::catalogue::assert_golden_files_of_crate;
    use fmi2_export::instance::define;
    use std::path::Path;

    #[test]
    fn model_description_equals_the_golden_file() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        assert_golden_files_of_crate::<ContactFmu>(&root, env!("CARGO_PKG_NAME"));
        let golden = std::fs::read_to_string(root.join("modelDescription/contact.xml")).unwrap();
        // The default binary with no resources has the same variables; only the digest of the
        // description (and so the GUID) differs.
        let (default, _) = define::<ContactFmu>(None).unwrap();
        assert!(!default.xml.contains("VendorAnnotations") && golden.contains("VendorAnnotations"));
        let variables = |xml: &str| xml[xml.find("<ModelVariables>").unwrap()..].to_string();
        assert_eq!(variables(&default.xml), variables(&golden));
    }
}
