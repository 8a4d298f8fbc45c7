//! `rotorfmu system DESCRIPTION.toml -o OUT.ssp`: a system of FMUs (components, connections,
//! start values, default experiment) written as an SSP 1.0 archive, after checking every
//! connection against the FMUs' own modelDescription.xml (docs/SYSTEMS.md).
//!
//! The SSD is written for the two masters the project supports, which read SSP 1.0 differently
//! (SPEC 13): libcosim matches the literal prefixes `ssd:`, `ssc:`, `ssv:`, `osp:` and takes the
//! step size only from its `com.opensimulationplatform` annotation; fmpy validates against the
//! SSP 1.0 schema and expects every input connector listed on a component to be connected. So:
//! one closed System, connectors only for the wired ports and the bound parameters, and the
//! step size both as the OSP annotation and in our own annotation.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use crate::verify::model::{self, ModelDescription, VarType, Variable};
use fmi2_export::descfile::RESOURCE_FILE;

pub const USAGE: &str = "\
  rotorfmu system <system.toml> [-o <out.ssp>] [--fmu <out.fmu> [--binary <libfmu_system.so>]]
      Checks a system description (FMUs, connections, start values, default experiment;
      docs/SYSTEMS.md) against the FMUs' modelDescription.xml and writes an SSP 1.0 archive:
      SystemStructure.ssd and each FMU once under resources/. With --fmu, writes the whole
      system as one FMU instead (or as well, with -o): the parts stepped in process at the
      system's step, its parameters, unconnected inputs and outputs prefixed by part.
";

/// The namespace of the step-size annotation libcosim reads (ssp_parser.cpp).
const OSP_NAMESPACE: &str = "http://opensimulationplatform.com/SSP/OSPAnnotations";
/// The name of every component's `ssv:ParameterSet`. One name for all components, because Ecos
/// collects the sets of all components by name and applies only the one its caller names
/// (`init(parameter_set=...)`, `ecos simulate --parameterSet`): with one name, one option applies
/// the system's start values to every component. libcosim applies each component's first set
/// without options; fmpy applies none (docs/SYSTEMS.md). "initialValues" is the name Ecos's own
/// SSP examples use.
const START_VALUES_SET: &str = "initialValues";

#[derive(Debug, Clone)]
pub struct Experiment {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
}

#[derive(Debug, Clone)]
pub struct ComponentSpec {
    pub name: String,
    /// As written in the description, for messages.
    pub fmu_as_written: String,
    /// Resolved against the description file's folder.
    pub fmu: PathBuf,
    /// Start values by variable name, in the description's order.
    pub start: Vec<(String, toml::Value)>,
}

#[derive(Debug, Clone)]
pub struct ConnectionSpec {
    pub from: String,
    pub to: String,
    pub allow_axis_change: bool,
}

impl ConnectionSpec {
    fn label(&self) -> String {
        format!("connection \"{}\" -> \"{}\"", self.from, self.to)
    }
}

#[derive(Debug, Clone)]
pub struct SystemDescription {
    pub name: String,
    pub description: Option<String>,
    pub components: Vec<ComponentSpec>,
    pub connections: Vec<ConnectionSpec>,
    pub experiment: Experiment,
}

fn number(value: &toml::Value) -> Option<f64> {
    match value {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// `start = { nde.Fz = 1 }` is a nested table in TOML; the variable name is the dotted path.
fn flatten_start(prefix: &str, table: &toml::Table, out: &mut Vec<(String, toml::Value)>) {
    for (key, value) in table {
        let name = if prefix.is_empty() { key.clone() } else { format!("{prefix}.{key}") };
        match value {
            toml::Value::Table(inner) => flatten_start(&name, inner, out),
            other => out.push((name, other.clone())),
        }
    }
}

fn known_keys(table: &toml::Table, allowed: &[&str], context: &str) -> Result<(), String> {
    for key in table.keys() {
        if !allowed.contains(&key.as_str()) {
            return Err(format!("{context}: unknown key '{key}' (expected one of: {})", allowed.join(", ")));
        }
    }
    Ok(())
}

impl SystemDescription {
    /// Reads the TOML; `base` is the folder FMU paths are relative to. Errors name the field.
    pub fn parse(text: &str, base: &Path, default_name: &str) -> Result<Self, String> {
        let root: toml::Table = toml::from_str(text).map_err(|e| e.to_string().trim_end().to_string())?;
        known_keys(&root, &["name", "description", "experiment", "components", "connections"], "top level")?;
        let name = match root.get("name") {
            None => default_name.to_string(),
            Some(toml::Value::String(s)) if !s.is_empty() => s.clone(),
            Some(other) => return Err(format!("name = {other}: expected a non-empty string")),
        };
        let description = match root.get("description") {
            None => None,
            Some(toml::Value::String(s)) => Some(s.clone()),
            Some(other) => return Err(format!("description = {other}: expected a string")),
        };

        let experiment_table = match root.get("experiment") {
            Some(toml::Value::Table(t)) => t.clone(),
            Some(_) => return Err("[experiment]: expected a table with start, stop, step".into()),
            None => return Err("[experiment] is missing: give start, stop and step [s]".into()),
        };
        known_keys(&experiment_table, &["start", "stop", "step"], "[experiment]")?;
        let time = |key: &str, default: Option<f64>| -> Result<f64, String> {
            match experiment_table.get(key) {
                None => default.ok_or_else(|| format!("experiment.{key} is missing [s]")),
                Some(v) => number(v).filter(|x| x.is_finite()).ok_or_else(|| format!("experiment.{key} = {v}: expected a finite number [s]")),
            }
        };
        let experiment = Experiment { start: time("start", Some(0.0))?, stop: time("stop", None)?, step: time("step", None)? };
        if experiment.stop <= experiment.start {
            return Err(format!("experiment.stop = {} must be after experiment.start = {}", experiment.stop, experiment.start));
        }
        if experiment.step <= 0.0 {
            return Err(format!("experiment.step = {}: must be > 0 [s]", experiment.step));
        }

        let mut components = Vec::new();
        let list = match root.get("components") {
            Some(toml::Value::Array(a)) if !a.is_empty() => a,
            _ => return Err("[[components]] is missing: each needs name and fmu".into()),
        };
        for (i, entry) in list.iter().enumerate() {
            let context = format!("components[{i}]");
            let toml::Value::Table(t) = entry else { return Err(format!("{context}: expected a table with name and fmu")) };
            known_keys(t, &["name", "fmu", "start"], &context)?;
            let name = match t.get("name") {
                Some(toml::Value::String(s)) => s.clone(),
                _ => return Err(format!("{context}: name is missing (a string)")),
            };
            // The first dot of an endpoint ends the instance name (docs/SYSTEMS.md), so an
            // instance name carries none; the characters are those every master accepts.
            if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') || name.starts_with(|c: char| c.is_ascii_digit()) {
                return Err(format!("{context}: name = \"{name}\": use letters, digits and '_' (no dots), not starting with a digit"));
            }
            let context = format!("component '{name}'");
            if components.iter().any(|c: &ComponentSpec| c.name == name) {
                return Err(format!("{context}: a second component of that name"));
            }
            let fmu_as_written = match t.get("fmu") {
                Some(toml::Value::String(s)) if !s.is_empty() => s.clone(),
                _ => return Err(format!("{context}: fmu is missing (the FMU's path, relative to the description file)")),
            };
            let mut start = Vec::new();
            match t.get("start") {
                None => {}
                Some(toml::Value::Table(s)) => flatten_start("", s, &mut start),
                Some(other) => return Err(format!("{context}: start = {other}: expected a table of variable = value")),
            }
            components.push(ComponentSpec { name, fmu: base.join(&fmu_as_written), fmu_as_written, start });
        }

        let mut connections = Vec::new();
        if let Some(value) = root.get("connections") {
            let toml::Value::Array(list) = value else { return Err("connections: expected an array".into()) };
            for (i, entry) in list.iter().enumerate() {
                let context = format!("connections[{i}]");
                let spec = match entry {
                    toml::Value::String(s) => {
                        let (from, to) = s.split_once("->").ok_or_else(|| format!("{context} = \"{s}\": expected \"instance.output -> instance.input\""))?;
                        ConnectionSpec { from: from.trim().to_string(), to: to.trim().to_string(), allow_axis_change: false }
                    }
                    toml::Value::Table(t) => {
                        known_keys(t, &["from", "to", "allow_axis_change"], &context)?;
                        let end = |key: &str| match t.get(key) {
                            Some(toml::Value::String(s)) => Ok(s.trim().to_string()),
                            _ => Err(format!("{context}: {key} is missing (\"instance.variable\")")),
                        };
                        let allow_axis_change = match t.get("allow_axis_change") {
                            None => false,
                            Some(toml::Value::Boolean(b)) => *b,
                            Some(other) => return Err(format!("{context}: allow_axis_change = {other}: expected true or false")),
                        };
                        ConnectionSpec { from: end("from")?, to: end("to")?, allow_axis_change }
                    }
                    other => return Err(format!("{context} = {other}: expected \"a.out -> b.in\" or {{ from, to, allow_axis_change }}")),
                };
                connections.push(spec);
            }
        }
        Ok(SystemDescription { name, description, components, connections, experiment })
    }
}

/// One FMU as read from its archive.
struct LoadedFmu {
    model: ModelDescription,
    by_name: HashMap<String, usize>,
}

impl LoadedFmu {
    fn variable(&self, name: &str) -> Option<&Variable> {
        self.by_name.get(name).map(|&i| &self.model.variables[i])
    }

    /// The unit as written on the variable, or that of its declared type.
    fn unit_of(&self, v: &Variable) -> Option<String> {
        v.unit.clone().or_else(|| {
            let declared = v.declared_type.as_deref()?;
            self.model.types.iter().find(|t| t.name == declared).and_then(|t| t.unit.clone())
        })
    }
}

fn read_model_description(path: &Path) -> Result<LoadedFmu, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("cannot open {}: {e}", path.display()))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| format!("{} is not a ZIP archive (FMU): {e}", path.display()))?;
    let mut xml = String::new();
    zip.by_name("modelDescription.xml")
        .map_err(|e| format!("{}: no modelDescription.xml: {e}", path.display()))?
        .read_to_string(&mut xml)
        .map_err(|e| format!("{}: modelDescription.xml unreadable: {e}", path.display()))?;
    let (model, findings) = model::parse(&xml);
    if let Some(f) = findings.first() {
        return Err(format!("{}: modelDescription.xml: {}: {}", path.display(), f.location, f.message));
    }
    if model.co_simulation.is_none() {
        return Err(format!("{}: not a Co-Simulation FMU (no <CoSimulation> element)", path.display()));
    }
    let by_name = model.variables.iter().enumerate().map(|(i, v)| (v.name.clone(), i)).collect();
    Ok(LoadedFmu { model, by_name })
}

/// The axis a project variable name carries: `rz`, `Fy`, `vz`, `i_z` end in the axis letter.
/// Names of another shape (`Omega`, `disk1.eps`) carry none and are never compared.
pub fn axis_letter(variable: &str) -> Option<char> {
    let last = variable.rsplit('.').next().unwrap_or(variable);
    let axis = last.chars().last().filter(|c| matches!(c, 'y' | 'z'))?;
    let stem = &last[..last.len() - 1];
    let short_signal = !stem.is_empty() && stem.len() <= 2 && stem.chars().all(|c| c.is_ascii_alphabetic());
    (short_signal || stem.ends_with('_')).then_some(axis)
}

/// A checked system, ready to be written.
pub struct CheckedSystem {
    pub description: SystemDescription,
    fmus: Vec<LoadedFmu>,
    /// Per connection: (start component, start variable, end component, end variable).
    resolved: Vec<(usize, String, usize, String)>,
    /// Component index -> resource file name inside the SSP.
    resource_names: Vec<String>,
    pub warnings: Vec<String>,
}

/// Splits "instance.variable.with.dots" at the first dot, the end of the instance name.
fn resolve_endpoint<'a>(endpoint: &'a str, components: &[ComponentSpec]) -> Result<(usize, &'a str), String> {
    let Some((instance, variable)) = endpoint.split_once('.') else {
        return Err(format!("\"{endpoint}\" is not \"instance.variable\""));
    };
    match components.iter().position(|c| c.name == instance) {
        Some(i) if !variable.is_empty() => Ok((i, variable)),
        Some(_) => Err(format!("\"{endpoint}\" names no variable after the instance")),
        None => Err(format!(
            "unknown instance '{instance}' (the components are: {})",
            components.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", ")
        )),
    }
}

/// The name every FMU of the project gives its rotor-speed input (SPEC 2).
const SPEED_INPUT: &str = "Omega";

fn value_fits(v: &Variable, value: &toml::Value) -> bool {
    matches!(
        (v.var_type, value),
        (Some(VarType::Real), toml::Value::Float(_) | toml::Value::Integer(_))
            | (Some(VarType::Integer | VarType::Enumeration), toml::Value::Integer(_))
            | (Some(VarType::Boolean), toml::Value::Boolean(_))
            | (Some(VarType::String), toml::Value::String(_))
    )
}

/// Reads every FMU and checks the description; all problems are reported together, each
/// naming the description file, the component or connection and the reason.
pub fn check(description: SystemDescription, file: &Path) -> Result<CheckedSystem, String> {
    let at = file.display().to_string();
    let mut errors = Vec::new();
    let mut warnings = Vec::new();
    let mut fmus = Vec::new();
    for c in &description.components {
        match read_model_description(&c.fmu) {
            Ok(f) => fmus.push(f),
            Err(e) => return Err(format!("{at}: component '{}': fmu = \"{}\": {e}", c.name, c.fmu_as_written)),
        }
    }

    // Each FMU file once under resources/, named by its file name.
    let mut resource_names = Vec::new();
    let mut resource_of_name: HashMap<String, PathBuf> = HashMap::new();
    for c in &description.components {
        let canonical = c.fmu.canonicalize().unwrap_or_else(|_| c.fmu.clone());
        let file_name = canonical.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        match resource_of_name.get(&file_name) {
            Some(other) if *other != canonical => errors.push(format!(
                "{at}: component '{}': fmu = \"{}\": another component uses a different FMU of the same file name {} ({}); rename one",
                c.name,
                c.fmu_as_written,
                file_name,
                other.display()
            )),
            _ => {
                resource_of_name.insert(file_name.clone(), canonical);
            }
        }
        resource_names.push(file_name);
    }

    let mut resolved = Vec::new();
    let mut driver_of_input: HashMap<(usize, String), String> = HashMap::new();
    for conn in &description.connections {
        let label = conn.label();
        let fail = |reason: String| format!("{at}: {label}: {reason}");
        let (start, end) = match (resolve_endpoint(&conn.from, &description.components), resolve_endpoint(&conn.to, &description.components)) {
            (Ok(s), Ok(e)) => (s, e),
            (Err(e), _) | (_, Err(e)) => {
                errors.push(fail(e));
                continue;
            }
        };
        let mut ends = Vec::new();
        for (role, (index, variable), wanted) in [("start", start, "output"), ("end", end, "input")] {
            let component = &description.components[index];
            match fmus[index].variable(variable) {
                None => errors.push(fail(format!("{} ({}) has no variable '{variable}'", component.name, component.fmu_as_written))),
                Some(v) if v.causality != wanted => errors.push(fail(format!(
                    "the {role} '{}.{variable}' has causality {}; the {role} of a connection must be an {wanted}",
                    component.name, v.causality
                ))),
                Some(v) => ends.push(v),
            }
        }
        let [out, inp] = ends[..] else { continue };
        let (out_unit, in_unit) = (fmus[start.0].unit_of(out), fmus[end.0].unit_of(inp));
        if out.var_type != inp.var_type {
            errors.push(fail(format!(
                "type mismatch: {} is {}, {} is {}",
                conn.from,
                out.var_type.map_or("untyped", VarType::name),
                conn.to,
                inp.var_type.map_or("untyped", VarType::name)
            )));
        } else if matches!(out.var_type, Some(VarType::Enumeration)) {
            errors.push(fail("Enumeration connectors are not supported (libcosim's SSP reader refuses them)".into()));
        }
        if out_unit != in_unit {
            let show = |u: &Option<String>| u.as_deref().map_or("no unit".to_string(), |u| format!("unit {u}"));
            errors.push(fail(format!("unit mismatch: {} has {}, {} has {}", conn.from, show(&out_unit), conn.to, show(&in_unit))));
        }
        if let (Some(a), Some(b)) = (axis_letter(&out.name), axis_letter(&inp.name)) {
            if a != b && !conn.allow_axis_change {
                errors.push(fail(format!(
                    "axis {a} is wired to axis {b}: swapped axes? (mark the connection allow_axis_change = true if intended)"
                )));
            }
        }
        let key = (end.0, inp.name.clone());
        if let Some(first) = driver_of_input.get(&key) {
            errors.push(fail(format!("the input {} is already driven by \"{first}\"; an input takes one connection", conn.to)));
        } else {
            driver_of_input.insert(key, conn.from.clone());
        }
        resolved.push((start.0, out.name.clone(), end.0, inp.name.clone()));
    }

    for (index, c) in description.components.iter().enumerate() {
        let fmu = &fmus[index];
        for (name, value) in &c.start {
            let context = format!("{at}: component '{}': start.\"{name}\" = {value}", c.name);
            match fmu.variable(name) {
                None => errors.push(format!("{context}: {} has no variable '{name}'", c.fmu_as_written)),
                Some(v) if v.causality != "parameter" && v.causality != "input" => {
                    errors.push(format!("{context}: '{name}' has causality {}; start values are for parameters and inputs", v.causality))
                }
                Some(v) if v.variability == "constant" => errors.push(format!("{context}: '{name}' is a constant")),
                Some(_) if driver_of_input.contains_key(&(index, name.clone())) => errors.push(format!(
                    "{context}: the input is connected (from \"{}\"), which would override the start value",
                    driver_of_input[&(index, name.clone())]
                )),
                Some(v) if !value_fits(v, value) => errors.push(format!("{context}: '{name}' is {}", v.var_type.map_or("untyped", VarType::name))),
                Some(_) => {}
            }
        }
        // Unconnected inputs: without any start value their value is undefined (error); with only
        // the FMU's own start value they keep it, which is usually meant (a free force input
        // stays 0), so that is a warning that lists them.
        let mut keep_fmu_start = Vec::new();
        for v in fmu.model.variables.iter().filter(|v| v.causality == "input") {
            if driver_of_input.contains_key(&(index, v.name.clone())) || c.start.iter().any(|(n, _)| *n == v.name) {
                continue;
            }
            match &v.start {
                Some(s) => keep_fmu_start.push(format!("{} = {s}", v.name)),
                None => errors.push(format!(
                    "{at}: component '{}': the input '{}' is not connected and has no start value (neither in the FMU nor in start)",
                    c.name, v.name
                )),
            }
        }
        if !keep_fmu_start.is_empty() {
            warnings.push(format!(
                "{at}: component '{}': {} inputs are not connected and keep the FMU's start values: {}",
                c.name,
                keep_fmu_start.len(),
                keep_fmu_start.join(", ")
            ));
        }
    }

    // The rotor speed is one physical quantity. Every unconnected `Omega` input (the rotor's, a
    // contact FMU's, a scheduled controller's) must start at the same value, and the warning
    // names them all: a master that changes one must change every one (docs/SYSTEMS.md).
    let mut speeds = Vec::new();
    for (index, c) in description.components.iter().enumerate() {
        let Some(v) = fmus[index].variable(SPEED_INPUT) else { continue };
        if v.causality != "input" || driver_of_input.contains_key(&(index, SPEED_INPUT.to_string())) {
            continue;
        }
        let given = c.start.iter().find(|(n, _)| n == SPEED_INPUT).and_then(|(_, value)| value.as_float().or(value.as_integer().map(|i| i as f64)));
        let start = given.or_else(|| v.start.as_deref().and_then(|s| s.parse::<f64>().ok()));
        speeds.push((c.name.clone(), start));
    }
    if speeds.len() > 1 {
        let list = speeds.iter().map(|(name, start)| format!("{name}.{SPEED_INPUT} = {}", start.map_or("(no start value)".to_string(), |x| x.to_string()))).collect::<Vec<_>>().join(", ");
        if speeds.windows(2).any(|w| w[0].1 != w[1].1) {
            errors.push(format!("{at}: the rotor speed is set in {} places with different start values ({list}); it is one speed: give them the same value", speeds.len()));
        } else {
            warnings.push(format!("{at}: the rotor speed is set in {} places ({list}): a master that changes it must change every one", speeds.len()));
        }
    }

    if errors.is_empty() {
        Ok(CheckedSystem { description, fmus, resolved, resource_names, warnings })
    } else {
        // One line per problem; main prints the first after "rotorfmu: ", so the rest get it too.
        Err(errors.join("\nrotorfmu: "))
    }
}

fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// Shortest text that reads back as the same double.
fn real(x: f64) -> String {
    format!("{x:?}")
}

fn type_element(prefix: &str, v: &Variable, unit: Option<&str>) -> String {
    let t = v.var_type.map_or("Real", VarType::name);
    match (t, unit) {
        ("Real", Some(u)) => format!("<{prefix}:Real unit=\"{}\"/>", escape(u)),
        (t, _) => format!("<{prefix}:{t}/>"),
    }
}

impl CheckedSystem {
    /// SystemStructure.ssd (SSP 1.0).
    pub fn ssd(&self) -> String {
        let d = &self.description;
        let mut x = String::new();
        let mut used_units = std::collections::BTreeSet::new();
        let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
        let _ = writeln!(
            x,
            r#"<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" xmlns:osp="{OSP_NAMESPACE}" version="1.0" name="{}" generationTool="rotorfmu system {}">"#,
            escape(&d.name),
            env!("CARGO_PKG_VERSION")
        );
        let description_attr = d.description.as_deref().map(|s| format!(" description=\"{}\"", escape(s))).unwrap_or_default();
        let _ = writeln!(x, r#"  <ssd:System name="{}"{description_attr}>"#, escape(&d.name));
        let _ = writeln!(x, "    <ssd:Elements>");
        for (index, c) in d.components.iter().enumerate() {
            let fmu = &self.fmus[index];
            let _ = writeln!(
                x,
                r#"      <ssd:Component name="{}" type="application/x-fmu-sharedlibrary" source="resources/{}">"#,
                escape(&c.name),
                escape(&self.resource_names[index])
            );
            // Connectors: the wired ports (in the order of first use) and the bound parameters.
            // Inputs with a start value get none: fmpy would drive a listed input from an
            // (absent) connection every step.
            let mut connectors: Vec<&str> = Vec::new();
            for (s, out, e, inp) in &self.resolved {
                for (i, name) in [(*s, out), (*e, inp)] {
                    if i == index && !connectors.contains(&name.as_str()) {
                        connectors.push(name);
                    }
                }
            }
            for (name, _) in &c.start {
                if fmu.variable(name).is_some_and(|v| v.causality == "parameter") && !connectors.contains(&name.as_str()) {
                    connectors.push(name);
                }
            }
            if !connectors.is_empty() {
                let _ = writeln!(x, "        <ssd:Connectors>");
                for name in connectors {
                    let v = fmu.variable(name).expect("checked");
                    let unit = fmu.unit_of(v);
                    used_units.extend(unit.clone());
                    let _ = writeln!(
                        x,
                        r#"          <ssd:Connector name="{}" kind="{}">{}</ssd:Connector>"#,
                        escape(name),
                        v.causality,
                        type_element("ssc", v, unit.as_deref())
                    );
                }
                let _ = writeln!(x, "        </ssd:Connectors>");
            }
            if !c.start.is_empty() {
                let _ = writeln!(x, "        <ssd:ParameterBindings>");
                let _ = writeln!(x, "          <ssd:ParameterBinding>");
                let _ = writeln!(x, "            <ssd:ParameterValues>");
                let _ = writeln!(x, r#"              <ssv:ParameterSet version="1.0" name="{START_VALUES_SET}">"#);
                let _ = writeln!(x, "                <ssv:Parameters>");
                for (name, value) in &c.start {
                    let v = fmu.variable(name).expect("checked");
                    let element = match (v.var_type, value) {
                        (Some(VarType::Real), value) => {
                            let unit = fmu.unit_of(v);
                            used_units.extend(unit.clone());
                            let unit = unit.map(|u| format!(" unit=\"{}\"", escape(&u))).unwrap_or_default();
                            format!(r#"<ssv:Real value="{}"{unit}/>"#, real(number(value).expect("checked")))
                        }
                        (_, toml::Value::Integer(i)) => format!(r#"<ssv:Integer value="{i}"/>"#),
                        (_, toml::Value::Boolean(b)) => format!(r#"<ssv:Boolean value="{b}"/>"#),
                        (_, toml::Value::String(s)) => format!(r#"<ssv:String value="{}"/>"#, escape(s)),
                        _ => unreachable!("checked by value_fits"),
                    };
                    let _ = writeln!(x, r#"                  <ssv:Parameter name="{}">{element}</ssv:Parameter>"#, escape(name));
                }
                let _ = writeln!(x, "                </ssv:Parameters>");
                let _ = writeln!(x, "              </ssv:ParameterSet>");
                let _ = writeln!(x, "            </ssd:ParameterValues>");
                let _ = writeln!(x, "          </ssd:ParameterBinding>");
                let _ = writeln!(x, "        </ssd:ParameterBindings>");
            }
            let _ = writeln!(x, "      </ssd:Component>");
        }
        let _ = writeln!(x, "    </ssd:Elements>");
        if !self.resolved.is_empty() {
            let _ = writeln!(x, "    <ssd:Connections>");
            for (s, out, e, inp) in &self.resolved {
                let _ = writeln!(
                    x,
                    r#"      <ssd:Connection startElement="{}" startConnector="{}" endElement="{}" endConnector="{}"/>"#,
                    escape(&d.components[*s].name),
                    escape(out),
                    escape(&d.components[*e].name),
                    escape(inp)
                );
            }
            let _ = writeln!(x, "    </ssd:Connections>");
        }
        let _ = writeln!(x, "  </ssd:System>");

        // The units the connectors and parameter values name, as the FMUs define them.
        if !used_units.is_empty() {
            let _ = writeln!(x, "  <ssd:Units>");
            for name in &used_units {
                let definition = self.fmus.iter().flat_map(|f| f.model.units.iter()).find(|u| u.name == *name);
                let base: String = definition.map(|u| u.base_unit.iter().map(|(k, v)| format!(" {k}=\"{}\"", escape(v))).collect()).unwrap_or_default();
                let _ = writeln!(x, r#"    <ssc:Unit name="{}"><ssc:BaseUnit{base}/></ssc:Unit>"#, escape(name));
            }
            let _ = writeln!(x, "  </ssd:Units>");
        }
        let e = &d.experiment;
        let _ = writeln!(x, r#"  <ssd:DefaultExperiment startTime="{}" stopTime="{}">"#, real(e.start), real(e.stop));
        let _ = writeln!(x, "    <ssd:Annotations>");
        // libcosim takes its fixed step from this annotation (ssp_parser.cpp); fmpy reads no
        // step size from an SSP, its caller passes one (docs/SYSTEMS.md).
        let _ = writeln!(x, r#"      <ssc:Annotation type="com.opensimulationplatform">"#);
        let _ = writeln!(x, r#"        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="{}"/></osp:Algorithm>"#, real(e.step));
        let _ = writeln!(x, "      </ssc:Annotation>");
        let _ = writeln!(x, "    </ssd:Annotations>");
        let _ = writeln!(x, "  </ssd:DefaultExperiment>");
        let _ = writeln!(x, "</ssd:SystemStructureDescription>");
        x
    }

    /// The SSP archive: SystemStructure.ssd, deflated, and each FMU once, stored (an FMU is
    /// compressed already).
    pub fn write(&self, out: &Path) -> Result<(), String> {
        if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        }
        let ssd = self.ssd();
        // Written to a neighbour first, so a failed export leaves no half archive behind.
        let partial = out.with_extension("ssp.partial");
        let result = (|| -> Result<(), String> {
            let file = std::fs::File::create(&partial).map_err(|e| format!("{}: {e}", partial.display()))?;
            let mut zip = zip::ZipWriter::new(file);
            let deflated = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated).unix_permissions(0o644);
            let stored = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored).unix_permissions(0o644);
            let err = |e: &dyn std::fmt::Display| format!("{}: {e}", out.display());
            zip.start_file("SystemStructure.ssd", deflated).map_err(|e| err(&e))?;
            zip.write_all(ssd.as_bytes()).map_err(|e| err(&e))?;
            let mut written: Vec<&str> = Vec::new();
            for (index, c) in self.description.components.iter().enumerate() {
                let name = self.resource_names[index].as_str();
                if written.contains(&name) {
                    continue;
                }
                written.push(name);
                let bytes = std::fs::read(&c.fmu).map_err(|e| format!("{}: {e}", c.fmu.display()))?;
                zip.start_file(format!("resources/{name}"), stored).map_err(|e| err(&e))?;
                zip.write_all(&bytes).map_err(|e| err(&e))?;
            }
            zip.finish().map_err(|e| err(&e))?;
            Ok(())
        })();
        match result {
            Ok(()) => std::fs::rename(&partial, out).map_err(|e| format!("{}: {e}", out.display())),
            Err(e) => {
                let _ = std::fs::remove_file(&partial);
                Err(e)
            }
        }
    }
}

/// The description file of the system FMU (`fmu = "system"`, fmu-system's `SystemConfig` as its
/// `[model]`): each part's own description (its FMU's `resources/description.toml`), the
/// system's start values, connections, step and stop.
pub fn system_fmu_description(checked: &CheckedSystem) -> Result<String, String> {
    let d = &checked.description;
    let mut components = Vec::new();
    for c in &d.components {
        let file = std::fs::File::open(&c.fmu).map_err(|e| format!("{}: {e}", c.fmu.display()))?;
        let mut archive = zip::ZipArchive::new(file).map_err(|e| format!("{}: {e}", c.fmu.display()))?;
        let mut text = String::new();
        archive
            .by_name(&format!("resources/{RESOURCE_FILE}"))
            .map_err(|_| format!("{}: component '{}': the FMU has no resources/{RESOURCE_FILE}, so the system FMU cannot run it", c.fmu.display(), c.name))?
            .read_to_string(&mut text)
            .map_err(|e| format!("{}: {e}", c.fmu.display()))?;
        let mut component = toml::Table::new();
        component.insert("name".into(), c.name.clone().into());
        component.insert("description".into(), text.into());
        let start: toml::Table = c.start.iter().cloned().collect();
        if !start.is_empty() {
            component.insert("start".into(), start.into());
        }
        components.push(toml::Value::Table(component));
    }
    let mut model = toml::Table::new();
    model.insert("step".into(), d.experiment.step.into());
    model.insert("stop".into(), d.experiment.stop.into());
    model.insert("connections".into(), d.connections.iter().map(|c| toml::Value::from(format!("{} -> {}", c.from, c.to))).collect::<Vec<_>>().into());
    model.insert("components".into(), components.into());
    let mut file = toml::Table::new();
    file.insert("fmu".into(), "system".into());
    file.insert("model_name".into(), d.name.clone().into());
    let description = d.description.clone().unwrap_or_else(|| format!("The system {} as one FMU", d.name));
    file.insert("description".into(), format!("{description} (one FMU: the parts stepped in process, rotorfmu system --fmu)").into());
    file.insert("model".into(), model.into());
    toml::to_string(&file).map_err(|e| format!("the system FMU's description: {e}"))
}

/// `rotorfmu system FILE [-o OUT.ssp] [--fmu OUT.fmu]`.
pub fn export(file: &Path, output: Option<&Path>, fmu: Option<&Path>, binary: Option<&Path>, others: &[(crate::platforms::Platform, PathBuf)]) -> Result<(), String> {
    let at = file.display();
    let text = std::fs::read_to_string(file).map_err(|e| format!("{at}: {e}"))?;
    let base = file.parent().unwrap_or(Path::new(""));
    let stem = file.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "system".into());
    let description = SystemDescription::parse(&text, base, &stem).map_err(|e| format!("{at}: {e}"))?;
    let checked = check(description, file)?;
    for w in &checked.warnings {
        eprintln!("rotorfmu: warning: {w}");
    }
    let d = &checked.description;
    if let Some(fmu) = fmu {
        let text = system_fmu_description(&checked).map_err(|e| format!("{at}: {e}"))?;
        crate::export_description(&text, file, fmu, binary, others)?;
        if output.is_none() {
            return Ok(());
        }
    }
    let out = output.map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from(format!("{stem}.ssp")));
    checked.write(&out)?;
    eprintln!("wrote {} ({}: {} components, {} connections, from {at})", out.display(), d.name, d.components.len(), d.connections.len());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::axis_letter;

    #[test]
    fn axis_letters_of_the_project_port_names() {
        for (name, axis) in [("rz", 'z'), ("ry", 'y'), ("amb_de.vz", 'z'), ("Fy", 'y'), ("amb_nde.i_z", 'z'), ("i_y", 'y'), ("base.rz", 'z')] {
            assert_eq!(axis_letter(name), Some(axis), "{name}");
        }
        // No axis: not compared, so a connection between them is never an axis error.
        for name in ["Omega", "disk1.eps", "disk1.eps_phase", "phi", "busy", "energy", "z", "s5.r"] {
            assert_eq!(axis_letter(name), None, "{name}");
        }
    }
}
