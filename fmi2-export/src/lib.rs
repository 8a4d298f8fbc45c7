//! FMI 2.0 Co-Simulation export layer, written once for every FMU of the project.
//!
//! An FMU crate implements [`Model`] (declare variables, initialize, step, save/restore state)
//! and calls [`export_fmu!`]; this crate provides the 34 `fmi2*` C functions, the state machine
//! of the standard, logging, value checks, FMU state and its serialization, and the
//! modelDescription.xml / documentation generated from the one variable table.
//!
//! The model code never sees a raw pointer, and a panic never crosses the C boundary.

#[cfg(feature = "catalogue")]
pub mod catalogue;
pub mod descfile;
pub mod description;
pub mod ffi;
pub mod instance;
pub mod master;
pub mod resource;
pub mod snapshot;
pub mod units;
pub mod variables;

pub use description::ModelInfo;
pub use variables::{BooleanVar, Decl, IntegerVar, RealVar, TableBuilder, Values, VariableTable};

use serde::de::DeserializeOwned;

/// Why a step could not be completed. The model must leave its state unchanged.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// The step is impossible with these inputs (`fmi2Discard`); the master may retry.
    Discard(String),
    /// The model cannot go on (`fmi2Error`).
    Error(String),
}

/// One FMU model: a thin mapping between the variable table and the physics library.
pub trait Model: Sized + Send + 'static {
    /// Model-specific part of the description file (`[model]`), e.g. the rotor's stations.
    type Config: DeserializeOwned + Default + Clone + Send;

    /// The `modelIdentifier`: the binary is `binaries/linux64/<MODEL_IDENTIFIER>.so`, and the
    /// description file's `fmu` field must name it.
    const MODEL_IDENTIFIER: &'static str;

    /// Default name, description and experiment of the FMU for this configuration.
    fn info(config: &Self::Config) -> ModelInfo;

    /// Declares every variable (with default start values) and returns the table together with
    /// the model holding its typed handles.
    fn declare(config: &Self::Config) -> Result<(VariableTable, Self), String>;

    /// Called in Initialization Mode (after `fmi2Set*` and at `fmi2ExitInitializationMode`):
    /// validate parameters, compute calculated parameters, set the initial state from the
    /// inputs and write the outputs. On error, say why; the values must stay usable.
    fn initialize(&mut self, values: &mut Values) -> Result<(), String>;

    /// Called after `fmi2Set*` changed inputs or tunable parameters while stepping, before the
    /// next `fmi2Get*`: recompute the outputs with direct feedthrough (and calculated parameters
    /// of tunable parameters) from the current state, which must not change. Must not allocate.
    fn update_outputs(&mut self, values: &mut Values) -> Result<(), String>;

    /// Advances from `time` to `time + step` with the inputs in `values` held constant and
    /// writes the outputs. Must not allocate. On error the state must be unchanged.
    fn do_step(&mut self, values: &mut Values, time: f64, step: f64) -> Result<(), StepError>;

    /// Number of reals in the internal (non-variable) state.
    fn state_len(&self) -> usize;

    /// Writes the internal state into `out` (`out.len() == state_len()`).
    fn save_state(&self, out: &mut [f64]);

    /// Restores the internal state, with `values` already holding the restored variables
    /// (parameters included); refuses values that cannot be a state of this model.
    fn restore_state(&mut self, values: &Values, state: &[f64]) -> Result<(), String>;
}
