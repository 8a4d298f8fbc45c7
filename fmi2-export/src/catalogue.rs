//! The catalogue of the project's default FMUs, `configs/fmus.toml`: name, crate and description
//! file of each, and whether it has a reviewed golden `modelDescription/<name>.xml`.
//! `scripts/build-fmus` builds what it lists, `scripts/update-golden` writes the golden files, and
//! each FMU crate's golden test checks its own entries (`assert_golden_files_of_crate`;
//! `tests/test_catalogue.py` checks the catalogue against the files). Behind the feature
//! `catalogue`, which the FMU crates turn on for their tests only.

use crate::instance::assert_golden_model_descriptions;
use crate::Model;
use serde::Deserialize;
use std::path::Path;

/// The catalogue's path relative to the workspace.
pub const CATALOGUE: &str = "configs/fmus.toml";

/// One default FMU: `target/fmu/<name>.fmu`, built from `description` with the binary of `crate`.
#[derive(Clone, Debug, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CatalogueFmu {
    pub name: String,
    #[serde(rename = "crate")]
    pub crate_name: String,
    pub description: String,
    pub golden: bool,
}

impl CatalogueFmu {
    /// Its golden modelDescription, relative to the workspace.
    pub fn golden_file(&self) -> String {
        format!("modelDescription/{}.xml", self.name)
    }
}

#[derive(Deserialize)]
struct Catalogue {
    fmu: Vec<CatalogueFmu>,
    #[allow(dead_code)] // read by scripts/build-fmus
    systems: Vec<String>,
}

/// The default FMUs of the catalogue under `root` (the workspace), in its order.
pub fn default_fmus(root: &Path) -> Result<Vec<CatalogueFmu>, String> {
    let path = root.join(CATALOGUE);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let catalogue: Catalogue = toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(catalogue.fmu)
}

/// The golden test of an FMU crate: every catalogue entry of `crate_name` with `golden = true`
/// (at least one) has the modelDescription of its golden file
/// ([`assert_golden_model_descriptions`]).
pub fn assert_golden_files_of_crate<M: Model>(root: &Path, crate_name: &str) {
    let fmus = default_fmus(root).unwrap_or_else(|e| panic!("{e}"));
    let golden: Vec<(String, String)> = fmus
        .iter()
        .filter(|fmu| fmu.crate_name == crate_name && fmu.golden)
        .map(|fmu| (fmu.description.clone(), fmu.golden_file()))
        .collect();
    assert!(!golden.is_empty(), "{CATALOGUE} lists no FMU of {crate_name} with a golden file");
    let pairs: Vec<(&str, &str)> = golden.iter().map(|(config, file)| (config.as_str(), file.as_str())).collect();
    assert_golden_model_descriptions::<M>(root, &pairs);
}
