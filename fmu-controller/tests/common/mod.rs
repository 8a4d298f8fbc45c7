//! The preamble shared by the controller FMU's C-ABI tests (c_abi.rs, recovery.rs): the FMU
//! loader and the allocation counter of the other FMU crates, a description from configs/, and
//! the same description as an FMU instance and as the library controller it maps.

// Each test executable compiles this module and uses only part of it.
#![allow(dead_code)]

#[path = "../../../fmi2-export/tests/common/fmu_loader.rs"]
pub mod fmu_loader;
#[path = "../../../fmu-amb/tests/common/alloc_counter.rs"]
pub mod alloc_counter;

pub use fmu_loader::FmuInstance;
use fmu_loader::library_path;
use rotorsim::controller::{Controller, ControllerConfig};

/// The text of a controller description under the repository's configs/, e.g.
/// `config("rig-pd-controller.toml")`.
pub fn config(name: &str) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs").join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The library controller (rotorsim::controller) of a description's `[model]` table.
pub fn library(text: &str) -> Controller {
    let table: toml::Table = toml::from_str(text).unwrap();
    Controller::new(&table["model"].clone().try_into::<ControllerConfig>().unwrap()).unwrap()
}

/// An instance of the controller FMU built from the same description (CONTROLLER_FMU_SO, else
/// the workspace's libfmu_controller.so).
pub fn fmu(text: &str) -> FmuInstance {
    FmuInstance::instantiate(&library_path("CONTROLLER_FMU_SO", "libfmu_controller.so"), Some(text))
}
