//! One FMU instance: the FMI 2.0 Co-Simulation state machine around a [`Model`], in safe Rust.
//!
//! Which call is legal in which state is one table ([`mask`]), checked in one place
//! ([`Instance::enter`]); a call out of order is refused with `fmi2Error` and a log message and
//! changes nothing. Rejected values (wrong type, out of range, not finite, not settable now)
//! change nothing either: a set call is checked completely before any value is written.

use crate::descfile::DescriptionFile;
use crate::description::{self, ModelInfo, LOG_CATEGORIES};
use crate::snapshot::Snapshot;
use crate::variables::{Kind, Value, VariableTable};
use crate::{Model, StepError, Values};
use std::ffi::{c_char, c_int, c_void, CString};

/// `fmi2Status`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

/// States of the FMI 2.0 Co-Simulation state machine (FMI 2.0, 4.2.4). This FMU never runs
/// asynchronously, so StepInProgress and StepCanceled cannot occur.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u32)]
pub enum MachineState {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepComplete = 1 << 2,
    StepFailed = 1 << 3,
    Terminated = 1 << 4,
    Error = 1 << 5,
}

impl MachineState {
    pub fn from_bits(bits: u32) -> Option<Self> {
        use MachineState::*;
        [Instantiated, InitializationMode, StepComplete, StepFailed, Terminated, Error]
            .into_iter()
            .find(|s| *s as u32 == bits)
    }
}

/// The fmi2 functions that act on an instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    Get,
    Set,
    FmuState,
    GetDirectionalDerivative,
    SetRealInputDerivatives,
    GetRealOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
}

/// States in which each call is legal (after the Reference-FMUs' masks and FMI 2.0, 4.2.4).
pub fn mask(call: Call) -> u32 {
    use MachineState::*;
    let any = Instantiated as u32 | InitializationMode as u32 | StepComplete as u32 | StepFailed as u32 | Terminated as u32 | Error as u32;
    match call {
        Call::SetDebugLogging | Call::Reset | Call::FmuState => any,
        Call::SetupExperiment | Call::EnterInitializationMode => Instantiated as u32,
        Call::ExitInitializationMode => InitializationMode as u32,
        Call::Terminate => StepComplete as u32 | StepFailed as u32,
        Call::Get | Call::GetDirectionalDerivative => {
            InitializationMode as u32 | StepComplete as u32 | StepFailed as u32 | Terminated as u32 | Error as u32
        }
        Call::Set | Call::SetRealInputDerivatives => Instantiated as u32 | InitializationMode as u32 | StepComplete as u32,
        Call::GetRealOutputDerivatives => StepComplete as u32 | StepFailed as u32 | Terminated as u32 | Error as u32,
        Call::DoStep => StepComplete as u32,
        // Steps are synchronous: there is never a step in progress to cancel.
        Call::CancelStep => 0,
        Call::GetStatus => StepComplete as u32 | StepFailed as u32 | Terminated as u32,
    }
}

/// The logger function pointer of `fmi2CallbackFunctions` (C variadic).
pub type LoggerFn = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

/// Where log messages go: the master's logger and its environment pointer, passed back
/// unchanged. A NULL logger is never called.
pub struct Logger {
    pub(crate) function: Option<LoggerFn>,
    pub(crate) environment: *mut c_void,
    instance_name: CString,
    logging_on: bool,
    enabled: [bool; LOG_CATEGORIES.len()],
    /// The last error, fatal or discard message, for a model that runs other models' instances
    /// in process (the system FMU), which has no C logger to give them but must say why a part
    /// failed.
    last_error: std::cell::RefCell<Option<String>>,
}

// The environment pointer is the master's; FMI lets an instance move between threads as long
// as the master does not call it concurrently, which is the master's contract.
unsafe impl Send for Logger {}

const CATEGORY_CALLS: usize = 4;

impl Logger {
    pub fn new(function: Option<LoggerFn>, environment: *mut c_void, instance_name: &str, logging_on: bool) -> Self {
        let mut logger = Logger {
            function,
            environment,
            instance_name: CString::new(instance_name.replace('\0', " ")).unwrap_or_default(),
            logging_on,
            enabled: [true; LOG_CATEGORIES.len()],
            last_error: std::cell::RefCell::new(None),
        };
        logger.reset();
        logger
    }

    /// Categories as after `fmi2Instantiate`: warnings and discards on, call tracing only with
    /// loggingOn.
    pub fn reset(&mut self) {
        self.enabled = [true; LOG_CATEGORIES.len()];
        self.enabled[CATEGORY_CALLS] = self.logging_on;
    }

    fn category_of(status: Status) -> usize {
        match status {
            Status::Ok => CATEGORY_CALLS,
            Status::Warning => 0,
            Status::Discard => 1,
            Status::Error => 2,
            Status::Fatal => 3,
        }
    }

    pub fn calls_enabled(&self) -> bool {
        self.function.is_some() && self.enabled[CATEGORY_CALLS]
    }

    /// The last error, fatal or discard message logged, taken out.
    pub fn take_last_error(&self) -> Option<String> {
        self.last_error.borrow_mut().take()
    }

    pub fn log(&self, status: Status, message: &str) {
        let category = Self::category_of(status);
        if matches!(status, Status::Error | Status::Fatal | Status::Discard) {
            *self.last_error.borrow_mut() = Some(message.to_string());
        }
        let Some(function) = self.function else { return };
        // Errors and fatal messages explain an fmi2Error / fmi2Fatal return: always reported.
        let always = matches!(status, Status::Error | Status::Fatal);
        if !always && !self.enabled[category] {
            return;
        }
        // Masters pass the message through printf (fmpy, libcosim): escape '%'.
        let text = CString::new(message.replace('\0', " ").replace('%', "%%")).unwrap_or_default();
        let category_name = CString::new(LOG_CATEGORIES[category].0).unwrap_or_default();
        // SAFETY: the master gave us this function and promised it stays valid while the
        // instance lives; all strings are NUL-terminated and outlive the call.
        unsafe {
            function(self.environment, self.instance_name.as_ptr(), status as c_int, category_name.as_ptr(), text.as_ptr());
        }
    }

    /// `fmi2SetDebugLogging`: no categories means all of them.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Result<(), String> {
        if categories.is_empty() {
            self.enabled = [on; LOG_CATEGORIES.len()];
            return Ok(());
        }
        for name in categories {
            if !LOG_CATEGORIES.iter().any(|(c, _)| c == name) {
                return Err(format!("unknown log category '{name}'"));
            }
        }
        for name in categories {
            let i = LOG_CATEGORIES.iter().position(|(c, _)| c == name).unwrap();
            self.enabled[i] = on;
        }
        Ok(())
    }
}

/// Everything fixed by the description an instance was created from.
#[derive(Debug)]
pub struct Definition<M: Model> {
    pub info: ModelInfo,
    pub table: VariableTable,
    pub config: M::Config,
    pub xml: String,
    pub guid: String,
}

/// Builds the definition (and a fresh model) from a description file's text, or from the
/// built-in default when there is none. Checks the parameters by initializing once, so a bad
/// description is refused here, with the field and value, not later inside a master.
pub fn define<M: Model>(description_text: Option<&str>) -> Result<(Definition<M>, M), String> {
    let file = match description_text {
        Some(text) => DescriptionFile::parse(text)?,
        None => DescriptionFile { fmu: M::MODEL_IDENTIFIER.to_string(), ..Default::default() },
    };
    if file.fmu != M::MODEL_IDENTIFIER {
        return Err(format!("fmu = \"{}\": this binary implements the '{}' FMU", file.fmu, M::MODEL_IDENTIFIER));
    }
    let config: M::Config = file.model_config()?;
    let (mut table, mut model) = M::declare(&config)?;
    file.apply_parameters(&mut table)?;
    let mut info = M::info(&config);
    if let Some(name) = &file.model_name {
        info.model_name = name.clone();
    }
    if let Some(description) = &file.description {
        info.description = description.clone();
    }
    info.description_digest = description_text.map(description::sha256_hex);
    let mut values = table.start_values();
    model.initialize(&mut values).map_err(|e| format!("[parameters]: {e}"))?;
    let xml = description::model_description_xml(&info, &table);
    let guid = description::guid_in(&xml).expect("generated XML has a GUID").to_string();
    // The checked model was initialized: start instances from a fresh one.
    let (_, model) = M::declare(&config)?;
    Ok((Definition { info, table, config, xml, guid }, model))
}

/// One instance of an FMU.
pub struct Instance<M: Model> {
    pub logger: Logger,
    pub definition: Definition<M>,
    pub state: MachineState,
    pub values: Values,
    pub model: M,
    /// Current communication point.
    pub time: f64,
    pub stop_time: Option<f64>,
    /// A set made outputs (or, in Initialization Mode, calculated parameters) stale; they are
    /// recomputed before the next get.
    stale: bool,
    /// Addresses of the FMU states this instance handed out and has not freed (`ffi::StateBox`):
    /// a pointer is only dereferenced if it is one of them, and `fmi2FreeInstance` frees the rest.
    pub live_states: Vec<usize>,
}

impl<M: Model> Instance<M> {
    pub fn new(logger: Logger, definition: Definition<M>, model: M) -> Self {
        let values = definition.table.start_values();
        Instance {
            logger,
            definition,
            state: MachineState::Instantiated,
            values,
            model,
            time: 0.0,
            stop_time: None,
            stale: true,
            live_states: Vec::new(),
        }
    }

    /// Checks that `call` is legal now; logs and refuses otherwise.
    pub fn enter(&self, call: Call, function: &str) -> Result<(), Status> {
        if mask(call) & self.state as u32 == 0 {
            self.logger.log(Status::Error, &format!("{function}: illegal call in state {:?}", self.state));
            return Err(Status::Error);
        }
        Ok(())
    }

    pub fn error(&self, function: &str, message: &str) -> Status {
        self.logger.log(Status::Error, &format!("{function}: {message}"));
        Status::Error
    }

    pub fn setup_experiment(&mut self, start_time: f64, stop_time: Option<f64>) -> Status {
        if !start_time.is_finite() {
            return self.error("fmi2SetupExperiment", &format!("startTime = {start_time} is not finite"));
        }
        if let Some(stop) = stop_time {
            if !(stop.is_finite() && stop >= start_time) {
                return self.error("fmi2SetupExperiment", &format!("stopTime = {stop} is not a finite time after startTime = {start_time}"));
            }
        }
        self.time = start_time;
        self.stop_time = stop_time;
        Status::Ok
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        self.state = MachineState::InitializationMode;
        self.stale = true;
        Status::Ok
    }

    /// Brings outputs up to date after sets: in Initialization Mode by initializing again, while
    /// stepping through the model's feedthrough update (a set input is visible at once in the
    /// outputs that depend on it, as the ModelStructure promises).
    fn refresh(&mut self, function: &str) -> Result<(), Status> {
        if !self.stale {
            return Ok(());
        }
        let result = match self.state {
            MachineState::InitializationMode => self.model.initialize(&mut self.values),
            MachineState::StepComplete => self.model.update_outputs(&mut self.values),
            _ => return Ok(()),
        };
        if let Err(message) = result {
            return Err(self.error(function, &message));
        }
        // Finite inputs can still overflow (a displacement of 1e308 m times a gain): such
        // outputs are refused, not returned with fmi2OK; they stay stale until the inputs change.
        if let Some(name) = self.first_non_finite() {
            return Err(self.error(function, &format!("'{name}' is not finite for the present inputs and parameters")));
        }
        self.stale = false;
        Ok(())
    }

    /// The name of a Real variable that is NaN or infinite, if any. No such value may reach the
    /// master with fmi2OK (docs/FMI.md, "Misuse suite"). Does not allocate.
    fn first_non_finite(&self) -> Option<&str> {
        // Exponent bits all set is NaN or infinity. An OR over the whole slice, not an `all`
        // with early exit, so that the check (run after every step) vectorises.
        const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
        if self.values.reals.iter().fold(0u64, |any, x| any | ((x.to_bits() & EXPONENT == EXPONENT) as u64)) == 0 {
            return None;
        }
        let table = self.definition.table.variables();
        table.iter().find(|v| v.kind == Kind::Real && !self.values.reals[v.slot].is_finite()).map(|v| v.name.as_str())
    }

    /// On invalid parameters, stays in Initialization Mode so the master can correct them.
    pub fn exit_initialization_mode(&mut self) -> Status {
        self.stale = true;
        if let Err(status) = self.refresh("fmi2ExitInitializationMode") {
            return status;
        }
        self.state = MachineState::StepComplete;
        self.stale = false;
        Status::Ok
    }

    pub fn terminate(&mut self) -> Status {
        self.state = MachineState::Terminated;
        Status::Ok
    }

    pub fn reset(&mut self) -> Status {
        match M::declare(&self.definition.config) {
            Ok((_, model)) => {
                self.model = model;
                self.values = self.definition.table.start_values();
                self.state = MachineState::Instantiated;
                self.time = 0.0;
                self.stop_time = None;
                self.stale = true;
                self.logger.reset();
                Status::Ok
            }
            Err(message) => self.error("fmi2Reset", &message),
        }
    }

    /// `fmi2Get*`: all value references are checked before any is written to `out`.
    pub fn get(&mut self, function: &str, kind: Kind, vrs: &[u32], out: &mut dyn FnMut(usize, Value)) -> Status {
        if let Err(status) = self.refresh(function) {
            return status;
        }
        for &vr in vrs {
            match self.definition.table.get(vr) {
                // A value that went non-finite (a step that overflowed left the instance in the
                // Error state, where gets stay legal) is refused, never returned with fmi2OK.
                Some(var) if var.kind == Kind::Real && !self.values.reals[var.slot].is_finite() => {
                    return self.error(function, &format!("'{}' is not finite (the instance is in state {:?})", var.name, self.state))
                }
                Some(var) if var.kind == kind => {}
                Some(var) => return self.error(function, &format!("value reference {vr} ('{}') is a {}", var.name, var.kind.as_str())),
                None => return self.error(function, &format!("unknown value reference {vr}")),
            }
        }
        for (i, &vr) in vrs.iter().enumerate() {
            let var = self.definition.table.get(vr).unwrap();
            out(i, self.values.get(var));
        }
        Status::Ok
    }

    /// `fmi2Set*`: refuses the whole call (changing nothing) if any value is not settable now,
    /// of the wrong type, not finite, or out of its declared range.
    pub fn set(&mut self, function: &str, vrs: &[u32], value_at: &dyn Fn(usize) -> Value) -> Status {
        let before_init = matches!(self.state, MachineState::Instantiated | MachineState::InitializationMode);
        for (i, &vr) in vrs.iter().enumerate() {
            let Some(var) = self.definition.table.get(vr) else {
                return self.error(function, &format!("unknown value reference {vr}"));
            };
            let allowed = if before_init { var.settable_before_init() } else { var.settable_while_stepping() };
            if !allowed {
                return self.error(
                    function,
                    &format!(
                        "'{}' ({} {}) cannot be set in state {:?}",
                        var.name,
                        var.variability.as_str(),
                        var.causality.as_str(),
                        self.state
                    ),
                );
            }
            if let Err(message) = var.check(value_at(i)) {
                return self.error(function, &message);
            }
        }
        for (i, &vr) in vrs.iter().enumerate() {
            let var = self.definition.table.get(vr).unwrap();
            self.values.set(var, value_at(i));
        }
        if !vrs.is_empty() {
            self.stale = true;
        }
        Status::Ok
    }

    /// `fmi2DoStep`. The communication point must equal the current time up to rounding
    /// (fmpy computes points by multiplication, libcosim in integer nanoseconds); the step
    /// then ends exactly at `currentCommunicationPoint + h`, the master's own next point.
    pub fn do_step(&mut self, current: f64, step: f64) -> Status {
        const F: &str = "fmi2DoStep";
        if !(step.is_finite() && step > 0.0) {
            return self.error(F, &format!("communicationStepSize = {step} must be finite and > 0"));
        }
        if !current.is_finite() {
            return self.error(F, &format!("currentCommunicationPoint = {current} is not finite"));
        }
        let tolerance = (1e-6 * step).max(1e-9 * self.time.abs().max(1.0));
        if (current - self.time).abs() > tolerance {
            return self.error(
                F,
                &format!("currentCommunicationPoint = {current} does not match the FMU time {} (tolerance {tolerance:e})", self.time),
            );
        }
        if let Some(stop) = self.stop_time {
            // FMI 2.0, fmi2SetupExperiment: no step beyond a defined stopTime.
            if current + step > stop + tolerance {
                return self.error(F, &format!("the step to {} goes beyond stopTime = {stop}", current + step));
            }
        }
        if self.logger.calls_enabled() {
            self.logger.log(Status::Ok, &format!("{F}(currentCommunicationPoint = {current}, communicationStepSize = {step})"));
        }
        match self.model.do_step(&mut self.values, current, step) {
            Ok(()) if self.first_non_finite().is_some() => {
                // The model advanced but an output overflowed: it cannot go on from here.
                self.state = MachineState::Error;
                let name = self.first_non_finite().unwrap_or_default().to_string();
                self.error(F, &format!("at t = {current}: '{name}' is no longer finite"))
            }
            Ok(()) => {
                self.time = current + step;
                self.stale = false;
                Status::Ok
            }
            Err(StepError::Discard(message)) => {
                self.logger.log(Status::Discard, &format!("{F} at t = {current}, h = {step}: {message}; the last good state is kept"));
                self.state = MachineState::StepFailed;
                Status::Discard
            }
            Err(StepError::Error(message)) => {
                self.state = MachineState::Error;
                self.error(F, &format!("at t = {current}: {message}"))
            }
        }
    }

    pub fn snapshot(&self) -> Snapshot {
        let mut model_state = vec![0.0; self.model.state_len()];
        self.model.save_state(&mut model_state);
        Snapshot {
            guid: self.definition.guid.clone(),
            machine_state: self.state,
            time: self.time,
            stale: self.stale,
            values: self.values.clone(),
            model_state,
        }
    }

    /// Restores a snapshot taken from an instance of the same FMU (same GUID and layout).
    pub fn restore(&mut self, function: &str, snapshot: &Snapshot) -> Status {
        if snapshot.guid != self.definition.guid {
            return self.error(function, &format!("the FMU state belongs to an FMU with GUID {}, not {}", snapshot.guid, self.definition.guid));
        }
        let start = self.definition.table.start_values();
        if snapshot.values.reals.len() != start.reals.len()
            || snapshot.values.integers.len() != start.integers.len()
            || snapshot.values.booleans.len() != start.booleans.len()
            || snapshot.model_state.len() != self.model.state_len()
        {
            return self.error(function, "the FMU state does not match this FMU's variables");
        }
        // The checksum only catches accidents: a master may hand over any bytes.
        if !snapshot.time.is_finite() || !snapshot.values.reals.iter().all(|x| x.is_finite()) {
            return self.error(function, "the FMU state holds a time or a Real value that is not finite");
        }
        if let Err(message) = self.model.restore_state(&snapshot.values, &snapshot.model_state) {
            return self.error(function, &message);
        }
        self.values = snapshot.values.clone();
        self.state = snapshot.machine_state;
        self.time = snapshot.time;
        self.stale = snapshot.stale;
        Status::Ok
    }
}

/// Checks the modelDescription of `M` for each description file against its reviewed golden copy
/// (paths relative to `root`, the workspace). On a difference it writes the fresh XML to
/// `root/target/<golden file>.new` and panics with the `diff` command to review it; the golden
/// files are regenerated by `scripts/update-golden`. For the FMU crates' golden tests.
pub fn assert_golden_model_descriptions<M: Model>(root: &std::path::Path, pairs: &[(&str, &str)]) {
    for (config, golden) in pairs {
        let description = std::fs::read_to_string(root.join(config)).unwrap_or_else(|e| panic!("{config}: {e}"));
        let (definition, _) = define::<M>(Some(&description)).unwrap_or_else(|e| panic!("{config}: {e}"));
        let expected = std::fs::read_to_string(root.join(golden)).unwrap_or_else(|e| panic!("{golden}: {e}"));
        if definition.xml != expected {
            let name = std::path::Path::new(golden).file_name().expect("a file name");
            let fresh = root.join("target").join(format!("{}.new", name.to_string_lossy()));
            std::fs::write(&fresh, &definition.xml).expect("write the fresh XML");
            panic!("{golden} differs from the generated XML; see `diff {golden} {}`", fresh.display());
        }
    }
}
