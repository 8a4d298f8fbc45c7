//! `rotorfmu simulate SYSTEM.ssp`: the project's own co-simulation master. It loads each FMU of
//! an SSP 1.0 archive through its real C ABI and steps them with a fixed-step Jacobi scheme, the
//! same as libcosim's FixedStepAlgorithm (docs/SYSTEMS.md, "rotorfmu simulate"): every
//! instance steps from the same inputs, then every connection's output is copied to its input.

mod fmu;
mod record;
mod ssd;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use crate::verify::model::VarType;
use fmu::{Instance, Library};
use record::{ColumnKind, Recorder};
use ssd::Value;

pub const USAGE: &str = "\
  rotorfmu simulate <system.ssp> [--stop T] [--step H] [--out result.csv] [--record NAME,...]
           [--set comp.var=VALUE ...] [--change T:comp.var=VALUE ...] [--timing]
      Runs an SSP 1.0 system with a fixed-step Jacobi master through the FMUs' C ABI (as
      libcosim's fixed-step algorithm). Stop time and step default to the SSD's
      DefaultExperiment and OSP step annotation. Writes a CSV (time and the recorded
      variables, default every connected output; row 0 after initialization, row k after step
      k). --set gives start values before initialization; --change sets an input or tunable
      parameter before the step that starts at T. --timing prints where the time went.
";

/// One `--change`: the value applies from the step that starts at `step_index`.
#[derive(Debug, Clone)]
struct ScheduledChange {
    step_index: u64,
    target: VariableRef,
    value: Value,
    label: String,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct VariableRef {
    instance: usize,
    vr: u32,
    var_type: VarType,
}

#[derive(Debug, Default)]
struct Options {
    ssp: PathBuf,
    stop: Option<f64>,
    step: Option<f64>,
    out: Option<PathBuf>,
    record: Option<Vec<String>>,
    sets: Vec<String>,
    changes: Vec<String>,
    timing: bool,
}

fn parse_options(args: &[String]) -> Result<Options, String> {
    let mut o = Options::default();
    let mut ssp = None;
    let mut it = args.iter();
    let number = |flag: &str, v: Option<&String>| -> Result<f64, String> {
        let v = v.ok_or_else(|| format!("{flag} needs a value"))?;
        v.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| format!("{flag} {v}: not a finite number"))
    };
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--stop" => o.stop = Some(number("--stop", it.next())?),
            "--step" => o.step = Some(number("--step", it.next())?),
            "--out" | "-o" => o.out = Some(PathBuf::from(it.next().ok_or("--out needs a file name")?)),
            "--record" => o.record = Some(it.next().ok_or("--record needs NAME,...")?.split(',').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect()),
            "--set" => o.sets.push(it.next().ok_or("--set needs comp.var=VALUE")?.clone()),
            "--change" => o.changes.push(it.next().ok_or("--change needs T:comp.var=VALUE")?.clone()),
            "--timing" => o.timing = true,
            "-h" | "--help" => return Err(format!("usage:\n{USAGE}")),
            s if s.starts_with('-') => return Err(format!("simulate: unknown option '{s}'\nusage:\n{USAGE}")),
            s if ssp.is_none() => ssp = Some(PathBuf::from(s)),
            s => return Err(format!("simulate: unexpected argument '{s}'")),
        }
    }
    o.ssp = ssp.ok_or_else(|| format!("simulate: missing the SSP file\nusage:\n{USAGE}"))?;
    Ok(o)
}

/// A folder removed when dropped (the unpacked archive and FMUs).
struct TempDir(PathBuf);

impl TempDir {
    fn new() -> Result<TempDir, String> {
        let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.subsec_nanos()).unwrap_or(0);
        let dir = std::env::temp_dir().join(format!("rotorfmu-simulate-{}-{nanos}", std::process::id()));
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        Ok(TempDir(dir))
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Extracts a ZIP archive into `dir`; entry names that would leave `dir` are refused.
fn unzip(archive: &Path, dir: &Path) -> Result<(), String> {
    let file = std::fs::File::open(archive).map_err(|e| format!("{}: {e}", archive.display()))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| format!("{}: not a ZIP archive: {e}", archive.display()))?;
    for i in 0..zip.len() {
        let mut entry = zip.by_index(i).map_err(|e| format!("{}: {e}", archive.display()))?;
        let entry_name = entry.name().map(|n| n.into_owned()).unwrap_or_else(|_| format!("entry {i}"));
        let Some(relative) = entry.enclosed_name() else {
            return Err(format!("{}: entry '{}' points outside the archive", archive.display(), entry_name));
        };
        let target = dir.join(relative);
        if entry.is_dir() {
            std::fs::create_dir_all(&target).map_err(|e| format!("{}: {e}", target.display()))?;
            continue;
        }
        if let Some(parent) = target.parent() {
            std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
        }
        let mut out = std::fs::File::create(&target).map_err(|e| format!("{}: {e}", target.display()))?;
        std::io::copy(&mut entry, &mut out).map_err(|e| format!("{}: {entry_name}: {e}", archive.display()))?;
    }
    Ok(())
}

/// `comp.var=VALUE` split at the first '.' (instance names carry no dots) and the last '='.
fn split_assignment(text: &str) -> Option<(&str, &str, &str)> {
    let (name, value) = text.rsplit_once('=')?;
    let (instance, variable) = name.trim().split_once('.')?;
    Some((instance, variable, value.trim()))
}

fn parse_value(text: &str, var_type: VarType) -> Option<Value> {
    match var_type {
        VarType::Real => text.parse::<f64>().ok().filter(|x| x.is_finite()).map(Value::Real),
        VarType::Integer => text.parse::<i32>().ok().map(Value::Integer),
        VarType::Boolean => match text {
            "true" | "1" => Some(Value::Boolean(true)),
            "false" | "0" => Some(Value::Boolean(false)),
            _ => None,
        },
        _ => None,
    }
}

/// One typed connection: the source's slot in its instance's read buffer, the target's slot
/// in its instance's write buffer.
#[derive(Clone, Copy)]
struct Link {
    from_instance: usize,
    from_slot: usize,
    to_instance: usize,
    to_slot: usize,
}

/// Value references read after every step (connected outputs and recorded variables) and the
/// connected inputs written before every step, per type, with their value buffers.
#[derive(Default)]
struct Exchange {
    read_real: Vec<u32>,
    read_real_values: Vec<f64>,
    read_integer: Vec<u32>,
    read_integer_values: Vec<i32>,
    read_boolean: Vec<u32>,
    read_boolean_values: Vec<i32>,
    write_real: Vec<u32>,
    write_real_values: Vec<f64>,
    write_integer: Vec<u32>,
    write_integer_values: Vec<i32>,
    write_boolean: Vec<u32>,
    write_boolean_values: Vec<i32>,
}

impl Exchange {
    /// The slot of `vr` in the read list of its type (added once, however often it is used).
    fn read_slot(&mut self, vr: u32, t: VarType) -> usize {
        let list = match t {
            VarType::Real => &mut self.read_real,
            VarType::Integer => &mut self.read_integer,
            _ => &mut self.read_boolean,
        };
        let slot = match list.iter().position(|&v| v == vr) {
            Some(i) => i,
            None => {
                list.push(vr);
                list.len() - 1
            }
        };
        self.read_real_values.resize(self.read_real.len(), 0.0);
        self.read_integer_values.resize(self.read_integer.len(), 0);
        self.read_boolean_values.resize(self.read_boolean.len(), 0);
        slot
    }

    fn write_slot(&mut self, vr: u32, t: VarType) -> usize {
        let list = match t {
            VarType::Real => &mut self.write_real,
            VarType::Integer => &mut self.write_integer,
            _ => &mut self.write_boolean,
        };
        list.push(vr);
        let slot = list.len() - 1;
        self.write_real_values.resize(self.write_real.len(), 0.0);
        self.write_integer_values.resize(self.write_integer.len(), 0);
        self.write_boolean_values.resize(self.write_boolean.len(), 0);
        slot
    }
}

/// The loaded system: instances in SSD order, their exchange buffers and the links.
struct System {
    instances: Vec<Instance>,
    exchange: Vec<Exchange>,
    real_links: Vec<Link>,
    integer_links: Vec<Link>,
    boolean_links: Vec<Link>,
}

/// Time spent in the FMUs' doStep (per instance) and in the master's own work.
#[derive(Default)]
struct Timing {
    do_step: Vec<f64>,
    exchange: f64,
    record: f64,
}

impl System {
    /// Reads every instance's outputs, then writes every connected input (Jacobi: all reads
    /// before any write, so no instance sees another's value of this exchange early).
    fn exchange(&mut self, time: f64) -> Result<(), String> {
        for (instance, ex) in self.instances.iter().zip(self.exchange.iter_mut()) {
            instance.get_real(&ex.read_real, &mut ex.read_real_values, time)?;
            instance.get_integer(&ex.read_integer, &mut ex.read_integer_values, time)?;
            instance.get_boolean(&ex.read_boolean, &mut ex.read_boolean_values, time)?;
        }
        for link in &self.real_links {
            let v = self.exchange[link.from_instance].read_real_values[link.from_slot];
            self.exchange[link.to_instance].write_real_values[link.to_slot] = v;
        }
        for link in &self.integer_links {
            let v = self.exchange[link.from_instance].read_integer_values[link.from_slot];
            self.exchange[link.to_instance].write_integer_values[link.to_slot] = v;
        }
        for link in &self.boolean_links {
            let v = self.exchange[link.from_instance].read_boolean_values[link.from_slot];
            self.exchange[link.to_instance].write_boolean_values[link.to_slot] = v;
        }
        for (instance, ex) in self.instances.iter().zip(self.exchange.iter()) {
            instance.set_real(&ex.write_real, &ex.write_real_values, time)?;
            instance.set_integer(&ex.write_integer, &ex.write_integer_values, time)?;
            instance.set_boolean(&ex.write_boolean, &ex.write_boolean_values, time)?;
        }
        Ok(())
    }
}

fn set_value(instance: &Instance, target: VariableRef, value: &Value, time: f64) -> Result<(), String> {
    match value {
        Value::Real(x) => instance.set_real(&[target.vr], &[*x], time),
        Value::Integer(i) => instance.set_integer(&[target.vr], &[*i], time),
        Value::Boolean(b) => instance.set_boolean(&[target.vr], &[*b as i32], time),
    }
}

/// A recorded column: where its value is in the read buffers after an exchange.
struct Column {
    name: String,
    instance: usize,
    slot: usize,
    var_type: VarType,
}

/// The recorded columns' values after an exchange (Integers and Booleans exactly as doubles).
fn row_values<'a>(columns: &'a [Column], exchange: &'a [Exchange]) -> impl Iterator<Item = f64> + 'a {
    columns.iter().map(move |c| {
        let ex = &exchange[c.instance];
        match c.var_type {
            VarType::Real => ex.read_real_values[c.slot],
            VarType::Integer => f64::from(ex.read_integer_values[c.slot]),
            _ => f64::from(ex.read_boolean_values[c.slot]),
        }
    })
}

pub fn main(args: &[String]) -> ExitCode {
    match parse_options(args).and_then(|o| run(&o)) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("rotorfmu: {message}");
            ExitCode::FAILURE
        }
    }
}

fn run(o: &Options) -> Result<(), String> {
    let at = o.ssp.display().to_string();
    let temp = TempDir::new()?;
    let root = temp.0.join("ssp");
    unzip(&o.ssp, &root)?;
    let ssd_text = std::fs::read_to_string(root.join("SystemStructure.ssd")).map_err(|e| format!("{at}: SystemStructure.ssd: {e}"))?;
    let ssd = ssd::parse(&ssd_text, &root).map_err(|e| format!("{at}: {e}"))?;
    if ssd.components.is_empty() {
        return Err(format!("{at}: the system has no components"));
    }

    let start = ssd.start_time.unwrap_or(0.0);
    let stop = o.stop.or(ssd.stop_time).ok_or_else(|| format!("{at}: no stopTime in the DefaultExperiment: pass --stop"))?;
    let step = o.step.or(ssd.base_step_size).ok_or_else(|| format!("{at}: no osp:FixedStepAlgorithm baseStepSize: pass --step"))?;
    if !(step > 0.0) || !(stop > start) {
        return Err(format!("{at}: need step > 0 and stop > start (start {start}, stop {stop}, step {step})"));
    }
    // Time is counted in whole nanoseconds and converted as libcosim does (count / 1e9; a step
    // is the difference of its two ends as doubles), so the communication points and step
    // sizes handed to the FMUs are the same doubles in both masters.
    let step_ns = (step * 1e9).round() as i64;
    let start_ns = (start * 1e9).round() as i64;
    if step_ns < 1 {
        return Err(format!("step {step} s is below the 1 ns time resolution"));
    }
    let steps = (((stop - start) * 1e9).round() as i64 / step_ns).max(0) as u64;
    let time_of = |k: u64| (start_ns + k as i64 * step_ns) as f64 / 1e9;
    let step_size = step_ns as f64 / 1e9;

    // Each FMU file is unpacked and loaded once, however many instances use it.
    let mut libraries: Vec<std::rc::Rc<Library>> = Vec::new();
    let mut library_of_source: HashMap<String, usize> = HashMap::new();
    let mut instances = Vec::new();
    for (index, c) in ssd.components.iter().enumerate() {
        if ssd.components[..index].iter().any(|p| p.name == c.name) {
            return Err(format!("{at}: two components named '{}'", c.name));
        }
        let library = match library_of_source.get(&c.source) {
            Some(&i) => i,
            None => {
                let fmu_dir = temp.0.join(format!("fmu{}", libraries.len()));
                let path = root.join(&c.source);
                unzip(&path, &fmu_dir).map_err(|e| format!("{at}: component '{}': {e}", c.name))?;
                let library = Library::load(&fmu_dir).map_err(|e| format!("{at}: component '{}' ({}): {e}", c.name, c.source))?;
                libraries.push(std::rc::Rc::new(library));
                library_of_source.insert(c.source.clone(), libraries.len() - 1);
                libraries.len() - 1
            }
        };
        instances.push(Instance::instantiate(libraries[library].clone(), &c.name)?);
    }
    let index_of = |name: &str| ssd.components.iter().position(|c| c.name == name);
    let variable = |instance: usize, name: &str| instances[instance].library.variable(name);
    let describe = |instance: usize| format!("{} ({})", ssd.components[instance].name, ssd.components[instance].source);

    // Connections: typed, outputs to inputs, one driver per input.
    let mut exchange: Vec<Exchange> = (0..instances.len()).map(|_| Exchange::default()).collect();
    let (mut real_links, mut integer_links, mut boolean_links) = (Vec::new(), Vec::new(), Vec::new());
    let mut connected_inputs: Vec<(usize, u32)> = Vec::new();
    let mut default_columns: Vec<(usize, String)> = Vec::new();
    for c in &ssd.connections {
        let label = format!("{at}: connection {}.{} -> {}.{}", c.start_element, c.start_connector, c.end_element, c.end_connector);
        let from = index_of(&c.start_element).ok_or_else(|| format!("{label}: no component '{}'", c.start_element))?;
        let to = index_of(&c.end_element).ok_or_else(|| format!("{label}: no component '{}'", c.end_element))?;
        let out = variable(from, &c.start_connector).ok_or_else(|| format!("{label}: {} has no variable '{}'", describe(from), c.start_connector))?;
        let inp = variable(to, &c.end_connector).ok_or_else(|| format!("{label}: {} has no variable '{}'", describe(to), c.end_connector))?;
        if inp.causality != "input" && inp.causality != "parameter" {
            return Err(format!("{label}: '{}' is not an input (causality {})", c.end_connector, inp.causality));
        }
        if out.var_type != inp.var_type {
            return Err(format!("{label}: the two ends have different types"));
        }
        if connected_inputs.contains(&(to, inp.vr)) {
            return Err(format!("{label}: the input is already connected"));
        }
        connected_inputs.push((to, inp.vr));
        let t = out.var_type;
        let link = Link { from_instance: from, from_slot: exchange[from].read_slot(out.vr, t), to_instance: to, to_slot: exchange[to].write_slot(inp.vr, t) };
        match t {
            VarType::Real => real_links.push(link),
            VarType::Integer => integer_links.push(link),
            VarType::Boolean => boolean_links.push(link),
            other => return Err(format!("{label}: {} connections are not supported (Real, Integer, Boolean)", other.name())),
        }
        let column = (from, c.start_connector.clone());
        if !default_columns.contains(&column) {
            default_columns.push(column);
        }
    }

    // Recorded columns: `instance.variable`, any variable of a supported type.
    let wanted: Vec<(usize, String)> = match &o.record {
        None => default_columns,
        Some(names) => names
            .iter()
            .map(|n| -> Result<(usize, String), String> {
                let (i, v) = n.split_once('.').ok_or_else(|| format!("--record {n}: expected instance.variable"))?;
                let instance = index_of(i).ok_or_else(|| format!("--record {n}: no component '{i}' (components: {})", component_list(&ssd)))?;
                Ok((instance, v.to_string()))
            })
            .collect::<Result<_, String>>()?,
    };
    let mut columns = Vec::new();
    for (instance, name) in wanted {
        let v = variable(instance, &name).ok_or_else(|| format!("--record {}.{name}: {} has no variable '{name}'", ssd.components[instance].name, describe(instance)))?;
        if !matches!(v.var_type, VarType::Real | VarType::Integer | VarType::Boolean) {
            return Err(format!("--record {}.{name}: only Real, Integer and Boolean variables are recorded", ssd.components[instance].name));
        }
        let slot = exchange[instance].read_slot(v.vr, v.var_type);
        columns.push(Column { name: format!("{}.{name}", ssd.components[instance].name), instance, slot, var_type: v.var_type });
    }

    // Start values: the SSD's bindings, then --set (which override them).
    let resolve_assignment = |text: &str, flag: &str| -> Result<(VariableRef, Value, String), String> {
        let (i, name, value) = split_assignment(text).ok_or_else(|| format!("{flag} {text}: expected instance.variable=VALUE"))?;
        let instance = index_of(i).ok_or_else(|| format!("{flag} {text}: no component '{i}' (components: {})", component_list(&ssd)))?;
        let v = variable(instance, name).ok_or_else(|| format!("{flag} {text}: {} has no variable '{name}'", describe(instance)))?;
        if v.causality != "input" && v.causality != "parameter" {
            return Err(format!("{flag} {text}: '{name}' has causality {}; only inputs and parameters are set", v.causality));
        }
        if connected_inputs.contains(&(instance, v.vr)) {
            return Err(format!("{flag} {text}: '{i}.{name}' is driven by a connection, which would override the value"));
        }
        let parsed = parse_value(value, v.var_type).ok_or_else(|| format!("{flag} {text}: \"{value}\" is not a {} value", v.var_type.name()))?;
        Ok((VariableRef { instance, vr: v.vr, var_type: v.var_type }, parsed, format!("{i}.{name}")))
    };
    let mut start_values: Vec<(VariableRef, Value, String)> = Vec::new();
    for (instance, c) in ssd.components.iter().enumerate() {
        for (name, value) in &c.parameters {
            let v = variable(instance, name).ok_or_else(|| format!("{at}: component '{}': parameter binding '{name}': {} has no such variable", c.name, describe(instance)))?;
            let value = match (v.var_type, value) {
                (VarType::Real, Value::Integer(i)) => Value::Real(*i as f64),
                (VarType::Real, Value::Real(_)) | (VarType::Integer, Value::Integer(_)) | (VarType::Boolean, Value::Boolean(_)) => value.clone(),
                _ => return Err(format!("{at}: component '{}': parameter binding '{name}': the value does not fit the variable's type {}", c.name, v.var_type.name())),
            };
            start_values.push((VariableRef { instance, vr: v.vr, var_type: v.var_type }, value, format!("{}.{name}", c.name)));
        }
    }
    for text in &o.sets {
        start_values.push(resolve_assignment(text, "--set")?);
    }
    let mut changes = Vec::new();
    for text in &o.changes {
        let (t, assignment) = text.split_once(':').ok_or_else(|| format!("--change {text}: expected T:instance.variable=VALUE"))?;
        let t: f64 = t.trim().parse().ok().filter(|x: &f64| x.is_finite()).ok_or_else(|| format!("--change {text}: '{t}' is not a time [s]"))?;
        let (target, value, label) = resolve_assignment(assignment, "--change")?;
        let v = variable(target.instance, label.split_once('.').map_or("", |p| p.1)).expect("resolved");
        if v.causality == "parameter" && v.variability != "tunable" {
            return Err(format!("--change {text}: '{label}' is a {} parameter; only inputs and tunable parameters change during a run", v.variability));
        }
        // The first step whose start time is at or after t (to within a thousandth of a step).
        let step_index = ((t - start) / step_size - 1e-3).ceil().max(0.0) as u64;
        if step_index >= steps {
            return Err(format!("--change {text}: {t} s is not before the stop time {stop} s; the change would never apply"));
        }
        changes.push(ScheduledChange { step_index, target, value, label: format!("--change {text}") });
    }
    changes.sort_by_key(|c| c.step_index);

    let mut system = System { instances, exchange, real_links, integer_links, boolean_links };
    let started = Instant::now();

    // Initialization as libcosim's: start values in the instantiated state, setup, then in
    // initialization mode one exchange per instance (to carry initial outputs through chains
    // of connections), exit, and one exchange more so the first step sees the initial outputs.
    for (target, value, label) in &start_values {
        set_value(&system.instances[target.instance], *target, value, start).map_err(|e| format!("{e} (start value {label})"))?;
    }
    for instance in &system.instances {
        instance.setup_experiment(start)?;
        instance.enter_initialization_mode(start)?;
    }
    for _ in 0..system.instances.len() {
        system.exchange(start)?;
    }
    for instance in &system.instances {
        instance.exit_initialization_mode(start)?;
    }
    system.exchange(start)?;

    let out_path = o.out.clone().unwrap_or_else(|| PathBuf::from("result.csv"));
    let names: Vec<String> = columns.iter().map(|c| c.name.clone()).collect();
    let kinds = columns.iter().map(|c| if c.var_type == VarType::Real { ColumnKind::Real } else { ColumnKind::Integer }).collect();
    let mut csv = Recorder::create(&out_path, &names, kinds)?;
    csv.push(time_of(0), row_values(&columns, &system.exchange))?;

    let mut timing = Timing { do_step: vec![0.0; system.instances.len()], ..Timing::default() };
    let mut next_change = 0;
    for k in 0..steps {
        let t = time_of(k);
        while next_change < changes.len() && changes[next_change].step_index <= k {
            let c = &changes[next_change];
            set_value(&system.instances[c.target.instance], c.target, &c.value, t).map_err(|e| format!("{e} ({})", c.label))?;
            next_change += 1;
        }
        for (i, instance) in system.instances.iter().enumerate() {
            let before = o.timing.then(Instant::now);
            instance.do_step(t, time_of(k + 1) - t)?;
            if let Some(before) = before {
                timing.do_step[i] += before.elapsed().as_secs_f64();
            }
        }
        let before = o.timing.then(Instant::now);
        system.exchange(time_of(k + 1))?;
        if let Some(before) = before {
            timing.exchange += before.elapsed().as_secs_f64();
        }
        let before = o.timing.then(Instant::now);
        csv.push(time_of(k + 1), row_values(&columns, &system.exchange))?;
        if let Some(before) = before {
            timing.record += before.elapsed().as_secs_f64();
        }
    }
    csv.finish()?;
    let wall = started.elapsed().as_secs_f64();
    let end_time = time_of(steps);
    for instance in &system.instances {
        instance.terminate(end_time)?;
    }
    let simulated = end_time - start;
    eprintln!(
        "simulated {simulated} s in {steps} steps of {step_size} s in {wall:.3} s wall clock ({:.1}x real time); wrote {} ({} columns)",
        simulated / wall,
        out_path.display(),
        columns.len() + 1
    );
    if o.timing {
        for (i, c) in ssd.components.iter().enumerate() {
            eprintln!("  fmi2DoStep {:<12} {:8.3} s  {:7.3} us/step", c.name, timing.do_step[i], timing.do_step[i] / steps.max(1) as f64 * 1e6);
        }
        eprintln!("  exchange (get/set) {:8.3} s  {:7.3} us/step", timing.exchange, timing.exchange / steps.max(1) as f64 * 1e6);
        eprintln!("  CSV rows (to writer) {:6.3} s  {:7.3} us/step", timing.record, timing.record / steps.max(1) as f64 * 1e6);
    }
    Ok(())
}

fn component_list(ssd: &ssd::Ssd) -> String {
    ssd.components.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", ")
}
