//! `rotorfmu._native`: the system FMU's model (crate fmu-system) as a Python class, run in
//! process: no FMU file is unpacked or loaded, and a run of many steps is one Python call. The
//! steps are `rotorfmu simulate`'s (times in whole nanoseconds, the Jacobi exchange of the
//! system FMU), so the results equal it bit for bit. The Python API is `rotorfmu.System`
//! (python/rotorfmu/__init__.py), which builds the system's description from an SSP.

use fmi2_export::instance::{define, Instance, Logger, Status};
use fmi2_export::snapshot::Snapshot;
use fmi2_export::variables::{Causality, Kind, Value};
use fmu_system::SystemFmu;
use pyo3::exceptions::{PyKeyError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

#[pyclass(unsendable, module = "rotorfmu._native")]
struct System {
    instance: Instance<SystemFmu>,
    /// The time of the next step, in whole nanoseconds.
    now_ns: i64,
    step_ns: i64,
}

/// The recorded variables by type: (type, their columns, their value references).
struct Record {
    len: usize,
    groups: Vec<(Kind, Vec<usize>, Vec<u32>)>,
}

#[pyclass(unsendable, module = "rotorfmu._native")]
struct State {
    snapshot: Snapshot,
    now_ns: i64,
}

fn value_of(kind: Kind, x: f64, name: &str) -> PyResult<Value> {
    Ok(match kind {
        Kind::Real => Value::Real(x),
        Kind::Integer if x.fract() == 0.0 && x.abs() <= i32::MAX as f64 => Value::Integer(x as i32),
        Kind::Boolean if x == 0.0 || x == 1.0 => Value::Boolean(x == 1.0),
        _ => return Err(PyValueError::new_err(format!("{name} = {x}: not a {} value", kind.as_str()))),
    })
}

fn as_f64(v: Value) -> f64 {
    match v {
        Value::Real(x) => x,
        Value::Integer(i) => i as f64,
        Value::Boolean(b) => b as u8 as f64,
    }
}

impl System {
    fn vr(&self, name: &str) -> PyResult<(u32, Kind)> {
        self.instance
            .definition
            .table
            .by_name(name)
            .map(|(vr, v)| (vr, v.kind))
            .ok_or_else(|| PyKeyError::new_err(format!("'{name}' is not a variable of this system (System.variables() lists them)")))
    }

    /// The FMU's status as a Python exception carrying its message.
    fn check(&self, status: Status, what: &str) -> PyResult<()> {
        if status == Status::Ok {
            return Ok(());
        }
        let why = self.instance.logger.take_last_error().unwrap_or_else(|| format!("{status:?}"));
        Err(PyRuntimeError::new_err(format!("{what}: {why}")))
    }

    fn set(&mut self, name: &str, x: f64) -> PyResult<()> {
        let (vr, kind) = self.vr(name)?;
        let value = value_of(kind, x, name)?;
        let status = self.instance.set("set", &[vr], &|_| value);
        self.check(status, &format!("setting {name} = {x}"))
    }

    /// Appends time and the recorded values: one get per type, as a master reads a row.
    fn record_row(&mut self, record: &Record, out: &mut Vec<f64>) -> PyResult<()> {
        out.push(self.now_ns as f64 / 1e9);
        let row = out.len();
        out.resize(row + record.len, 0.0);
        for (kind, positions, vrs) in &record.groups {
            let status = self.instance.get("get", *kind, vrs, &mut |i, v| out[row + positions[i]] = as_f64(v));
            self.check(status, "reading the recorded variables")?;
        }
        Ok(())
    }

    fn record(&self, names: &[String]) -> PyResult<Record> {
        let mut groups: Vec<(Kind, Vec<usize>, Vec<u32>)> = Vec::new();
        for (position, name) in names.iter().enumerate() {
            let (vr, kind) = self.vr(name)?;
            match groups.iter_mut().find(|g| g.0 == kind) {
                Some(g) => {
                    g.1.push(position);
                    g.2.push(vr);
                }
                None => groups.push((kind, vec![position], vec![vr])),
            }
        }
        Ok(Record { len: names.len(), groups })
    }

    /// `steps` steps from now with `changes` (step index relative to now, variable, value) set
    /// before their step, recording `record` after each; rows of time and the record.
    fn stepping(&mut self, steps: u64, changes: &[(u64, String, f64)], record: &Record, out: &mut Vec<f64>) -> PyResult<()> {
        let mut next = 0;
        for k in 0..steps {
            while next < changes.len() && changes[next].0 <= k {
                let (_, name, x) = &changes[next];
                self.set(name, *x)?;
                next += 1;
            }
            let (t, t_next) = (self.now_ns as f64 / 1e9, (self.now_ns + self.step_ns) as f64 / 1e9);
            let status = self.instance.do_step(t, t_next - t);
            self.check(status, &format!("step at t = {t}"))?;
            self.now_ns += self.step_ns;
            self.record_row(record, out)?;
        }
        Ok(())
    }
}

#[pymethods]
impl System {
    /// A system from the text of a system FMU's description (`fmu = "system"`).
    #[new]
    fn new(description: &str) -> PyResult<Self> {
        let (definition, model) = define::<SystemFmu>(Some(description)).map_err(PyValueError::new_err)?;
        let step_ns = (definition.config.step * 1e9).round() as i64;
        let instance = Instance::new(Logger::new(None, std::ptr::null_mut(), "system", false), definition, model);
        Ok(System { instance, now_ns: 0, step_ns })
    }

    /// (name, causality, type, start or None) of every variable.
    fn variables(&self) -> Vec<(String, String, String, Option<f64>)> {
        self.instance
            .definition
            .table
            .variables()
            .iter()
            .map(|v| (v.name.clone(), v.causality.as_str().to_string(), v.kind.as_str().to_string(), v.start.map(as_f64)))
            .collect()
    }

    /// The system's step [s].
    #[getter]
    fn step(&self) -> f64 {
        self.step_ns as f64 / 1e9
    }

    /// Time of the current state [s].
    #[getter]
    fn time(&self) -> f64 {
        self.now_ns as f64 / 1e9
    }

    /// From the start: fresh parts, `start_values` set before initialization, then `steps`
    /// steps. Returns the rows (time, recorded...) as little-endian doubles, row 0 after
    /// initialization, row k after step k (`rotorfmu simulate`'s CSV).
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        steps: u64,
        start_values: Vec<(String, f64)>,
        changes: Vec<(u64, String, f64)>,
        record: Vec<String>,
    ) -> PyResult<Bound<'py, PyBytes>> {
        let record = self.record(&record)?;
        for (name, _) in &start_values {
            let (vr, _) = self.vr(name)?;
            let v = self.instance.definition.table.get(vr).expect("listed");
            if !matches!(v.causality, Causality::Parameter | Causality::Input) {
                return Err(PyValueError::new_err(format!("'{name}' is a {}; only parameters and inputs are set", v.causality.as_str())));
            }
        }
        let status = self.instance.reset();
        self.check(status, "reset")?;
        self.now_ns = 0;
        let status = self.instance.setup_experiment(0.0, None);
        self.check(status, "setup")?;
        for (name, x) in &start_values {
            self.set(name, *x)?;
        }
        let status = self.instance.enter_initialization_mode();
        self.check(status, "initialization")?;
        let status = self.instance.exit_initialization_mode();
        self.check(status, "initialization")?;
        let mut out = Vec::with_capacity((steps as usize + 1) * (record.len + 1));
        self.record_row(&record, &mut out)?;
        let mut changes = changes;
        changes.sort_by_key(|c| c.0);
        self.stepping(steps, &changes, &record, &mut out)?;
        let bytes: Vec<u8> = out.iter().flat_map(|x| x.to_le_bytes()).collect();
        Ok(PyBytes::new(py, &bytes))
    }

    /// Goes on from the current state (after `run` or `set_state`) for `steps` steps; rows after
    /// each step.
    fn resume<'py>(&mut self, py: Python<'py>, steps: u64, changes: Vec<(u64, String, f64)>, record: Vec<String>) -> PyResult<Bound<'py, PyBytes>> {
        let record = self.record(&record)?;
        let mut out = Vec::with_capacity(steps as usize * (record.len + 1));
        let mut changes = changes;
        changes.sort_by_key(|c| c.0);
        self.stepping(steps, &changes, &record, &mut out)?;
        let bytes: Vec<u8> = out.iter().flat_map(|x| x.to_le_bytes()).collect();
        Ok(PyBytes::new(py, &bytes))
    }

    fn get_state(&self) -> State {
        State { snapshot: self.instance.snapshot(), now_ns: self.now_ns }
    }

    fn set_state(&mut self, state: &State) -> PyResult<()> {
        let status = self.instance.restore("set_state", &state.snapshot);
        self.check(status, "set_state")?;
        self.now_ns = state.now_ns;
        Ok(())
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<System>()?;
    m.add_class::<State>()?;
    Ok(())
}
