//! The thesis rig and its PD controller as the rotorsim integration tests load them.
#![allow(dead_code)] // each test file uses what it needs

use rotorsim::control::StateSpace;
use rotorsim::rotor::{RotorConfig, RotorModel};

/// The free rig rotor of `configs/rig.toml`.
pub fn rig() -> RotorModel {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/rig.toml")).unwrap();
    RotorModel::assemble(&RotorConfig::from_toml(&text).unwrap()).unwrap()
}

/// The continuous law of `configs/rig-pd-controller.toml` (the rig's decentralised PD).
pub fn pd() -> StateSpace {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/rig-pd-controller.toml")).unwrap();
    let table: toml::Table = toml::from_str(&text).unwrap();
    let config: rotorsim::controller::ControllerConfig = table["model"].clone().try_into().unwrap();
    let law = rotorsim::controller::Controller::continuous_law(&config).unwrap();
    StateSpace::new(law.a, law.b, law.c, law.d).unwrap()
}
