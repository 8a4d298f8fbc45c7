//! The `system` FMU: a whole system of the project's FMU models and their connections as one
//! FMI 2.0 Co-Simulation FMU, for masters without SSP support (docs/SYSTEMS.md, "The system as
//! one FMU").
//!
//! The parts run in process, each an [`fmi2_export::instance::Instance`] of its model, the same
//! state machine the parts' own binaries run behind their C ABI, and they are stepped with the
//! fixed-step Jacobi scheme of `rotorfmu simulate`: every part steps from the same inputs, then
//! every connection's output is copied to its input (all reads before any write). Times are
//! counted in whole nanoseconds as there (and in libcosim), so a run of the system FMU at the
//! system's step equals `rotorfmu simulate` of the same SSP bit for bit.
//!
//! Variables, each prefixed with its part's name (`rotor.Omega`, `amb_de.i_g`): every parameter
//! and every unconnected input of the parts, with the system's start values, and the parts'
//! outputs (all, or the `outputs` the description lists). A communication step of the master
//! must be a whole number of system steps; the system FMU takes that many inside one
//! `fmi2DoStep`.

use fmi2_export::description::ModelInfo;
use fmi2_export::descfile::DescriptionFile;
use fmi2_export::instance::{define, Instance, Logger, MachineState, Status};
use fmi2_export::snapshot::Snapshot;
use fmi2_export::variables::{Causality, Kind, Value, Variable};
use fmi2_export::{Decl, Model, StepError, TableBuilder, Values, VariableTable};
use fmu_models::{amb::AmbFmu, contact::ContactFmu, controller::ControllerFmu, rotor::RotorFmu};
use serde::Deserialize;

/// The `[model]` section of a system FMU's description (written by `rotorfmu system --fmu`).
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemConfig {
    /// The system's fixed communication step between its parts [s].
    #[serde(default)]
    pub step: f64,
    /// Default stop time offered to masters [s].
    #[serde(default)]
    pub stop: f64,
    #[serde(default)]
    pub components: Vec<ComponentConfig>,
    /// `"part.output -> part.input"`.
    #[serde(default)]
    pub connections: Vec<String>,
    /// `"part.output"` exposed as outputs of the system; empty: every output of every part.
    #[serde(default)]
    pub outputs: Vec<String>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComponentConfig {
    pub name: String,
    /// The part's own description file (the `resources/description.toml` of its FMU).
    pub description: String,
    /// The system's start values of the part's parameters and unconnected inputs.
    #[serde(default)]
    pub start: toml::Table,
}

/// What the system needs of a part's instance, for any of the models.
trait Part: Send {
    fn table(&self) -> &VariableTable;
    fn logger(&self) -> &Logger;
    fn reset(&mut self) -> Status;
    fn setup_experiment(&mut self, start: f64) -> Status;
    fn enter_initialization_mode(&mut self) -> Status;
    fn exit_initialization_mode(&mut self) -> Status;
    /// Brings the outputs up to date after sets (what every fmi2Get* does first).
    fn refresh(&mut self) -> Status;
    fn values(&self) -> &Values;
    fn set(&mut self, vr: u32, value: Value) -> Status;
    fn do_step(&mut self, current: f64, step: f64) -> Status;
    fn set_time(&mut self, time: f64);
    fn snapshot(&self) -> Snapshot;
    fn restore(&mut self, snapshot: &Snapshot) -> Status;
}

impl<M: Model> Part for Instance<M> {
    fn table(&self) -> &VariableTable {
        &self.definition.table
    }
    fn logger(&self) -> &Logger {
        &self.logger
    }
    fn reset(&mut self) -> Status {
        Instance::reset(self)
    }
    fn setup_experiment(&mut self, start: f64) -> Status {
        Instance::setup_experiment(self, start, None)
    }
    fn enter_initialization_mode(&mut self) -> Status {
        Instance::enter_initialization_mode(self)
    }
    fn exit_initialization_mode(&mut self) -> Status {
        Instance::exit_initialization_mode(self)
    }
    fn refresh(&mut self) -> Status {
        Instance::get(self, "fmi2Get", Kind::Real, &[], &mut |_, _| {})
    }
    fn values(&self) -> &Values {
        &self.values
    }
    fn set(&mut self, vr: u32, value: Value) -> Status {
        Instance::set(self, "fmi2Set", &[vr], &|_| value)
    }
    fn do_step(&mut self, current: f64, step: f64) -> Status {
        Instance::do_step(self, current, step)
    }
    fn set_time(&mut self, time: f64) {
        self.time = time;
    }
    fn snapshot(&self) -> Snapshot {
        Instance::snapshot(self)
    }
    fn restore(&mut self, snapshot: &Snapshot) -> Status {
        Instance::restore(self, "fmi2SetFMUstate", snapshot)
    }
}

fn instantiate<M: Model>(name: &str, description: &str) -> Result<Box<dyn Part>, String> {
    let (definition, model) = define::<M>(Some(description))?;
    Ok(Box::new(Instance::new(Logger::new(None, std::ptr::null_mut(), name, false), definition, model)))
}

/// A part of the system, by its description's `fmu` kind.
fn part(name: &str, description: &str) -> Result<Box<dyn Part>, String> {
    let kind = DescriptionFile::parse(description)?.fmu;
    let made = match kind.as_str() {
        "amb" => instantiate::<AmbFmu>(name, description),
        "contact" => instantiate::<ContactFmu>(name, description),
        "controller" => instantiate::<ControllerFmu>(name, description),
        "rotor" => instantiate::<RotorFmu>(name, description),
        other => return Err(format!("component '{name}': fmu = \"{other}\" is not a model the system FMU can run (amb, contact, controller, rotor)")),
    };
    made.map_err(|e| format!("component '{name}': {e}"))
}

/// A variable of the system and the part variable behind it.
#[derive(Clone, Debug)]
struct Exposed {
    /// Index of the system variable in the system's table.
    system: usize,
    part: usize,
    vr: u32,
    kind: Kind,
}

#[derive(Clone, Copy, Debug)]
struct Link {
    from_part: usize,
    from_vr: u32,
    to_part: usize,
    to_vr: u32,
}

pub struct SystemFmu {
    names: Vec<String>,
    parts: Vec<Box<dyn Part>>,
    /// Parameters and unconnected inputs: system value -> part, when it changed.
    settable: Vec<Exposed>,
    /// The value last given to each settable variable's part (bits), to set only what changed.
    given: Vec<Option<Value>>,
    outputs: Vec<Exposed>,
    links: Vec<Link>,
    /// Link values and output values read in an exchange, before any is written.
    link_values: Vec<Value>,
    output_values: Vec<Value>,
    step_ns: i64,
    /// Whether the parts' clocks were set to the master's start time (at the first step).
    started: bool,
    /// The system's variables (a copy of the table the export layer holds).
    variables: Vec<Variable>,
    /// Each part's variables by value reference, to read its values in place.
    part_variables: Vec<Vec<Variable>>,
}

impl std::fmt::Debug for SystemFmu {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SystemFmu").field("parts", &self.names).finish()
    }
}

fn split_variable(text: &str) -> Result<(&str, &str), String> {
    text.trim().split_once('.').ok_or_else(|| format!("'{text}': expected part.variable"))
}

fn toml_value(value: &toml::Value, var: &Variable, label: &str) -> Result<Value, String> {
    let v = match (var.kind, value) {
        (Kind::Real, toml::Value::Float(x)) => Value::Real(*x),
        (Kind::Real, toml::Value::Integer(i)) => Value::Real(*i as f64),
        (Kind::Integer, toml::Value::Integer(i)) => Value::Integer(i32::try_from(*i).map_err(|_| format!("{label} = {i}: out of the Integer range"))?),
        (Kind::Boolean, toml::Value::Boolean(b)) => Value::Boolean(*b),
        _ => return Err(format!("{label} = {value}: not a {} value", var.kind.as_str())),
    };
    var.check(v).map_err(|e| format!("{label}: {e}"))?;
    Ok(v)
}

impl SystemFmu {
    fn part_message(&self, part: usize, what: &str) -> String {
        let why = self.parts[part].logger().take_last_error().unwrap_or_else(|| "no message".into());
        format!("part '{}': {what}: {why}", self.names[part])
    }

    /// Sets the settable variables whose system value differs from what the part last got.
    fn give(&mut self, values: &Values) -> Result<(), String> {
        for (i, e) in self.settable.iter().enumerate() {
            let value = values.get(&self.variables[e.system]);
            if self.given[i].map(bits) != Some(bits(value)) {
                if self.parts[e.part].set(e.vr, value) != Status::Ok {
                    return Err(self.part_message(e.part, &format!("setting {}", self.variables[e.system].name)));
                }
                self.given[i] = Some(value);
            }
        }
        Ok(())
    }

    /// The exchange of `rotorfmu simulate`: reads every linked output and every exposed output,
    /// then writes every linked input; the exposed outputs go into `values`.
    fn exchange(&mut self, values: &mut Values) -> Result<(), String> {
        self.read_outputs()?;
        for (i, link) in self.links.iter().enumerate() {
            self.link_values[i] = self.parts[link.from_part].values().get(&self.part_variables[link.from_part][link.from_vr as usize]);
        }
        for (i, link) in self.links.iter().enumerate() {
            if self.parts[link.to_part].set(link.to_vr, self.link_values[i]) != Status::Ok {
                return Err(self.part_message(link.to_part, "setting a connected input"));
            }
        }
        for (e, &v) in self.outputs.iter().zip(&self.output_values) {
            values.set(&self.variables[e.system], v);
        }
        Ok(())
    }

    /// What an fmi2Get* of every part would return now: each part refreshed once (outputs
    /// recomputed after sets, as fmi2Get* does), then its values read in place, which is what
    /// fmi2Get* copies out. The exposed outputs go to `output_values`.
    fn read_outputs(&mut self) -> Result<(), String> {
        for p in 0..self.parts.len() {
            if self.parts[p].refresh() != Status::Ok {
                return Err(self.part_message(p, "reading the outputs"));
            }
        }
        for (i, e) in self.outputs.iter().enumerate() {
            self.output_values[i] = self.parts[e.part].values().get(&self.part_variables[e.part][e.vr as usize]);
        }
        Ok(())
    }

    fn check(&self, status: Status, part: usize, what: &str) -> Result<(), String> {
        if status == Status::Ok {
            Ok(())
        } else {
            Err(self.part_message(part, what))
        }
    }
}

fn bits(value: Value) -> u64 {
    match value {
        Value::Real(x) => x.to_bits(),
        Value::Integer(i) => i as u32 as u64 | 1 << 40,
        Value::Boolean(b) => b as u64 | 1 << 41,
    }
}

/// Doubles of a part's snapshot in the system state: time, stale, machine state, the values,
/// the model state.
fn snapshot_len(part: &dyn Part) -> usize {
    let s = part.snapshot();
    3 + s.values.f64_len() + s.model_state.len()
}

impl Model for SystemFmu {
    type Config = SystemConfig;
    const MODEL_IDENTIFIER: &'static str = "system";

    fn info(config: &SystemConfig) -> ModelInfo {
        ModelInfo {
            model_name: "system".into(),
            model_identifier: Self::MODEL_IDENTIFIER,
            description: format!("{} parts in one FMU, stepped at {} s", config.components.len(), config.step),
            version: env!("CARGO_PKG_VERSION"),
            default_step: config.step,
            default_stop: config.stop.max(config.step),
            description_digest: None,
        }
    }

    fn declare(config: &SystemConfig) -> Result<(VariableTable, Self), String> {
        if config.components.is_empty() {
            return Err("[model]: a system needs components (rotorfmu system X.toml --fmu writes them)".into());
        }
        if !(config.step.is_finite() && config.step >= 1e-9) {
            return Err(format!("[model] step = {}: must be at least 1 ns", config.step));
        }
        let mut names: Vec<String> = Vec::new();
        let mut parts = Vec::new();
        for c in &config.components {
            if c.name.is_empty() || c.name.contains('.') || names.contains(&c.name) {
                return Err(format!("component name '{}': must be non-empty, unique and without '.'", c.name));
            }
            names.push(c.name.clone());
            parts.push(part(&c.name, &c.description)?);
        }
        let index_of = |name: &str| names.iter().position(|n| n == name);
        let lookup = |text: &str| -> Result<(usize, u32, Variable), String> {
            let (p, v) = split_variable(text)?;
            let part = index_of(p).ok_or_else(|| format!("'{text}': no component '{p}'"))?;
            let (vr, var) = parts[part].table().by_name(v).ok_or_else(|| format!("'{text}': component '{p}' has no variable '{v}'"))?;
            Ok((part, vr, var.clone()))
        };

        let mut links = Vec::new();
        for text in &config.connections {
            let (from, to) = text.split_once("->").ok_or_else(|| format!("connection '{text}': expected 'a.out -> b.in'"))?;
            let (from_part, from_vr, out) = lookup(from).map_err(|e| format!("connection '{text}': {e}"))?;
            let (to_part, to_vr, inp) = lookup(to).map_err(|e| format!("connection '{text}': {e}"))?;
            if out.causality != Causality::Output || inp.causality != Causality::Input || out.kind != inp.kind {
                return Err(format!("connection '{text}': must join an output to an input of the same type"));
            }
            if links.iter().any(|l: &Link| l.to_part == to_part && l.to_vr == to_vr) {
                return Err(format!("connection '{text}': the input is already connected"));
            }
            links.push(Link { from_part, from_vr, to_part, to_vr });
        }
        let connected = |part: usize, vr: u32| links.iter().any(|l| l.to_part == part && l.to_vr == vr);

        // Start values of the system, checked against the parts' variables.
        let mut starts: Vec<Vec<(String, Value)>> = vec![Vec::new(); parts.len()];
        for (p, c) in config.components.iter().enumerate() {
            for (name, value) in &c.start {
                let label = format!("component '{}': start {name}", c.name);
                let (vr, var) = parts[p].table().by_name(name).ok_or_else(|| format!("{label}: no such variable"))?;
                if !matches!(var.causality, Causality::Parameter | Causality::Input) || connected(p, vr) {
                    return Err(format!("{label}: only parameters and unconnected inputs take start values"));
                }
                starts[p].push((name.clone(), toml_value(value, var, &label)?));
            }
        }
        let wanted: Vec<(usize, u32)> = config.outputs.iter().map(|o| lookup(o).map(|(p, vr, _)| (p, vr))).collect::<Result<_, _>>()?;

        let mut builder = TableBuilder::new();
        let mut declared: Vec<Variable> = Vec::new();
        let (mut settable, mut outputs) = (Vec::new(), Vec::new());
        let push = |builder: &mut TableBuilder, decl: Decl, kind: Kind| match kind {
            Kind::Real => {
                builder.real(decl);
            }
            Kind::Integer => {
                builder.integer(decl);
            }
            Kind::Boolean => {
                builder.boolean(decl);
            }
        };
        for (p, part) in parts.iter().enumerate() {
            let prefix = &names[p];
            let table = part.table();
            let exposed_name = |name: &str| format!("{prefix}.{name}");
            let is_exposed_known = |name: &str| {
                table.by_name(name).is_some_and(|(vr, v)| matches!(v.causality, Causality::Parameter | Causality::Input) && !connected(p, vr))
            };
            for (vr, var) in table.variables().iter().enumerate() {
                let vr = vr as u32;
                let name = exposed_name(&var.name);
                let decl = match var.causality {
                    Causality::Parameter => Decl::like(var, &name),
                    Causality::Input if !connected(p, vr) => Decl::like(var, &name),
                    Causality::Output if config.outputs.is_empty() || wanted.contains(&(p, vr)) => {
                        let step = var.step_dependencies.iter().filter(|d| is_exposed_known(d)).map(|d| exposed_name(d)).collect();
                        let initial = var.initial_dependencies.iter().filter(|d| is_exposed_known(d)).map(|d| exposed_name(d)).collect();
                        Decl::like(var, &name).dependencies(step, initial)
                    }
                    _ => continue,
                };
                let decl = match starts[p].iter().find(|(n, _)| n == &var.name) {
                    Some((_, value)) => decl.with_start(*value),
                    None => decl,
                };
                let system = declared.len();
                let exposed = Exposed { system, part: p, vr, kind: var.kind };
                if var.causality == Causality::Output {
                    outputs.push(exposed);
                } else {
                    settable.push(exposed);
                }
                push(&mut builder, decl, var.kind);
                declared.push(var.clone());
            }
        }
        let table = builder.build();
        let variables = table.variables().to_vec();
        let step_ns = (config.step * 1e9).round() as i64;
        let part_variables = parts.iter().map(|p| p.table().variables().to_vec()).collect();
        let model = SystemFmu {
            part_variables,
            given: vec![None; settable.len()],
            link_values: vec![Value::Real(0.0); links.len()],
            output_values: vec![Value::Real(0.0); outputs.len()],
            names,
            parts,
            settable,
            outputs,
            links,
            step_ns,
            started: false,
            variables,
        };
        Ok((table, model))
    }

    /// Initialization as `rotorfmu simulate`'s (and libcosim's): every part from its start,
    /// the system's values set, one exchange per part in Initialization Mode (to carry initial
    /// outputs through chains of connections), exit, and one exchange more.
    fn initialize(&mut self, values: &mut Values) -> Result<(), String> {
        for p in 0..self.parts.len() {
            let status = self.parts[p].reset();
            self.check(status, p, "fmi2Reset")?;
        }
        self.given.iter_mut().for_each(|g| *g = None);
        self.give(values)?;
        for p in 0..self.parts.len() {
            let status = self.parts[p].setup_experiment(0.0);
            self.check(status, p, "fmi2SetupExperiment")?;
            let status = self.parts[p].enter_initialization_mode();
            self.check(status, p, "fmi2EnterInitializationMode")?;
        }
        for _ in 0..self.parts.len() {
            self.exchange(values)?;
        }
        for p in 0..self.parts.len() {
            let status = self.parts[p].exit_initialization_mode();
            self.check(status, p, "fmi2ExitInitializationMode")?;
        }
        self.exchange(values)?;
        self.started = false;
        Ok(())
    }

    fn update_outputs(&mut self, values: &mut Values) -> Result<(), String> {
        self.give(values)?;
        self.read_outputs()?;
        for (e, &v) in self.outputs.iter().zip(&self.output_values) {
            values.set(&self.variables[e.system], v);
        }
        Ok(())
    }

    fn do_step(&mut self, values: &mut Values, time: f64, step: f64) -> Result<(), StepError> {
        // The master's step in whole system steps; its start in whole nanoseconds, as the
        // runner counts time.
        let steps = (step * 1e9 / self.step_ns as f64).round();
        if steps < 1.0 || ((steps * self.step_ns as f64) - step * 1e9).abs() > 1e-3 * self.step_ns as f64 {
            return Err(StepError::Error(format!(
                "communicationStepSize = {step} s is not a whole number of the system's step {} s",
                self.step_ns as f64 / 1e9
            )));
        }
        let start_ns = (time * 1e9).round() as i64;
        if !self.started {
            for part in &mut self.parts {
                part.set_time(start_ns as f64 / 1e9);
            }
            self.started = true;
        }
        self.give(values).map_err(StepError::Error)?;
        let step_ns = self.step_ns;
        let time_of = |k: i64| (start_ns + k * step_ns) as f64 / 1e9;
        for k in 0..steps as i64 {
            let (t, t_next) = (time_of(k), time_of(k + 1));
            for p in 0..self.parts.len() {
                let status = self.parts[p].do_step(t, t_next - t);
                if status != Status::Ok {
                    return Err(StepError::Error(self.part_message(p, &format!("fmi2DoStep at t = {t}"))));
                }
            }
            self.exchange(values).map_err(StepError::Error)?;
        }
        Ok(())
    }

    fn state_len(&self) -> usize {
        1 + self.given.len() * 2 + self.parts.iter().map(|p| snapshot_len(p.as_ref())).sum::<usize>()
    }

    fn save_state(&self, out: &mut [f64]) {
        out[0] = self.started as u8 as f64;
        let mut at = 1;
        for g in &self.given {
            let (known, value) = match g {
                Some(Value::Real(x)) => (1.0, *x),
                Some(Value::Integer(i)) => (1.0, *i as f64),
                Some(Value::Boolean(b)) => (1.0, *b as u8 as f64),
                None => (0.0, 0.0),
            };
            out[at] = known;
            out[at + 1] = value;
            at += 2;
        }
        for part in &self.parts {
            let s = part.snapshot();
            out[at] = s.time;
            out[at + 1] = s.stale as u8 as f64;
            out[at + 2] = s.machine_state as u32 as f64;
            at += 3;
            let n = s.values.f64_len();
            s.values.write_f64(&mut out[at..at + n]);
            at += n;
            out[at..at + s.model_state.len()].copy_from_slice(&s.model_state);
            at += s.model_state.len();
        }
    }

    fn restore_state(&mut self, _values: &Values, state: &[f64]) -> Result<(), String> {
        if state.len() != self.state_len() {
            return Err("the system state does not match this system's parts".into());
        }
        let mut given = self.given.clone();
        let mut at = 1;
        for (i, g) in given.iter_mut().enumerate() {
            let kind = self.settable[i].kind;
            *g = match (state[at], kind) {
                (0.0, _) => None,
                (_, Kind::Real) => Some(Value::Real(state[at + 1])),
                (_, Kind::Integer) => Some(Value::Integer(state[at + 1] as i32)),
                (_, Kind::Boolean) => Some(Value::Boolean(state[at + 1] != 0.0)),
            };
            at += 2;
        }
        let mut snapshots = Vec::with_capacity(self.parts.len());
        for part in &self.parts {
            let mut s = part.snapshot();
            s.time = state[at];
            s.stale = state[at + 1] != 0.0;
            s.machine_state = MachineState::from_bits(state[at + 2] as u32).ok_or("the system state holds an unknown machine state")?;
            at += 3;
            let n = s.values.f64_len();
            s.values.read_f64(&state[at..at + n])?;
            at += n;
            let m = s.model_state.len();
            s.model_state.copy_from_slice(&state[at..at + m]);
            at += m;
            snapshots.push(s);
        }
        for (p, s) in snapshots.iter().enumerate() {
            let status = self.parts[p].restore(s);
            self.check(status, p, "fmi2SetFMUstate")?;
        }
        self.given = given;
        self.started = state[0] != 0.0;
        Ok(())
    }
}

fmi2_export::export_fmu!(crate::SystemFmu);

#[cfg(test)]
mod tests {
    use super::*;

    fn component(name: &str, description: &str) -> ComponentConfig {
        ComponentConfig { name: name.into(), description: description.into(), start: toml::Table::new() }
    }

    fn two_bearings() -> SystemConfig {
        SystemConfig {
            step: 1e-4,
            stop: 0.1,
            components: vec![component("a", "fmu = \"amb\"\n"), component("b", "fmu = \"amb\"\n")],
            connections: vec!["a.Fz -> b.i_z".into()],
            outputs: Vec::new(),
        }
    }

    #[test]
    fn exposes_parameters_free_inputs_and_outputs_prefixed_by_part() {
        let (table, _) = SystemFmu::declare(&two_bearings()).unwrap();
        let names: Vec<&str> = table.variables().iter().map(|v| v.name.as_str()).collect();
        assert!(names.contains(&"a.i_z") && names.contains(&"a.i_g") && names.contains(&"b.Fz"), "{names:?}");
        // The connected input is the system's own business.
        assert!(!names.contains(&"b.i_z"), "{names:?}");
    }

    #[test]
    fn refuses_bad_systems_naming_what_is_wrong() {
        let mut c = two_bearings();
        c.components[1].description = "fmu = \"pump\"\n".into();
        let err = SystemFmu::declare(&c).unwrap_err();
        assert!(err.contains("component 'b'") && err.contains("pump"), "{err}");

        let mut c = two_bearings();
        c.connections = vec!["a.Fz -> b.nothing".into()];
        let err = SystemFmu::declare(&c).unwrap_err();
        assert!(err.contains("b.nothing") && err.contains("no variable 'nothing'"), "{err}");

        let mut c = two_bearings();
        c.connections = vec!["a.i_z -> b.i_z".into()];
        let err = SystemFmu::declare(&c).unwrap_err();
        assert!(err.contains("must join an output to an input"), "{err}");

        let mut c = two_bearings();
        c.components[1].start.insert("i_z".into(), 0.5.into());
        let err = SystemFmu::declare(&c).unwrap_err();
        assert!(err.contains("component 'b': start i_z") && err.contains("unconnected inputs"), "{err}");

        let mut c = two_bearings();
        c.step = 0.0;
        assert!(SystemFmu::declare(&c).unwrap_err().contains("step = 0"));
    }

    #[test]
    fn a_part_that_refuses_its_parameters_is_named() {
        let mut c = two_bearings();
        // In range on its own, outside the amplifier range together with the bias (fmu-amb).
        c.components[0].start.insert("i_g".into(), 6.0.into());
        let (table, mut system) = SystemFmu::declare(&c).unwrap();
        let mut values = table.start_values();
        let err = system.initialize(&mut values).unwrap_err();
        assert!(err.starts_with("part 'a'") && err.contains("i_g"), "{err}");
    }
}
