//! Dynamic checks through the C ABI. Each probe runs in a child process (`rotorfmu
//! __verify-probe <name> <dir>`), so an FMU that crashes or hangs is a finding of that probe and
//! the other probes still run. The child prints one line `VERIFY-PROBE-RESULT <json>`.

use std::ffi::{c_char, c_int, c_uint};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

use serde_json::{json, Value};

use super::ffi::{self, c_str_or, c_string, status_name, Api, Callbacks, Component, Sink, State};
use super::model::{ModelDescription, VarType};
use super::reference::InputTable;
use super::Finding;

const RESULT_MARK: &str = "VERIFY-PROBE-RESULT ";

/// The probes, in the order they run, with the rule each reports under.
pub const PROBES: &[(&str, &str)] = &[
    ("simulate", "run.sequence"),
    ("start-values", "run.start-values"),
    ("step-before-init", "misuse.step-before-init"),
    ("wrong-guid", "misuse.wrong-guid"),
    ("non-positive-step", "misuse.non-positive-step"),
    ("invalid-value-reference", "misuse.invalid-value-reference"),
    ("repeat-instantiate", "run.repeat-instantiate"),
    ("two-instances", "run.two-instances"),
    ("threads", "run.threads"),
    ("reload", "run.reload"),
    ("reset", "run.reset"),
    ("resource-uri", "run.resource-uri"),
    ("strings", "run.strings"),
    ("log-categories", "misuse.unknown-log-category"),
    ("fmu-state", "state.get-set"),
    ("serialize-state", "state.serialize"),
];

/// What the parent passes to every probe (`<dir>/probe.json`).
#[derive(Clone)]
pub struct Plan {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    pub tolerance: Option<f64>,
    pub input_csv: Option<PathBuf>,
    pub result_csv: Option<PathBuf>,
}

impl Plan {
    fn to_json(&self) -> Value {
        json!({"start": self.start, "stop": self.stop, "step": self.step, "tolerance": self.tolerance,
               "input_csv": self.input_csv.as_ref().map(|p| p.display().to_string()),
               "result_csv": self.result_csv.as_ref().map(|p| p.display().to_string())})
    }
    fn from_json(v: &Value) -> Option<Plan> {
        Some(Plan {
            start: v["start"].as_f64()?,
            stop: v["stop"].as_f64()?,
            step: v["step"].as_f64()?,
            tolerance: v["tolerance"].as_f64(),
            input_csv: v["input_csv"].as_str().map(PathBuf::from),
            result_csv: v["result_csv"].as_str().map(PathBuf::from),
        })
    }
}

pub struct ProbeOutcome {
    pub findings: Vec<Finding>,
    pub info: Value,
    pub seconds: f64,
}

/// Runs probe `name` in a child process with `plan`, killed after `timeout`.
pub fn run(name: &str, rule: &str, dir: &Path, plan: &Plan, timeout: Duration) -> ProbeOutcome {
    let started = Instant::now();
    let fail = |message: String| ProbeOutcome { findings: vec![Finding::new(rule, format!("probe '{name}'"), message)], info: Value::Null, seconds: started.elapsed().as_secs_f64() };
    let config = dir.join(format!("probe-{name}.json"));
    if let Err(e) = std::fs::write(&config, plan.to_json().to_string()) {
        return fail(format!("cannot write {}: {e}", config.display()));
    }
    let exe = match std::env::current_exe() {
        Ok(e) => e,
        Err(e) => return fail(format!("cannot locate the rotorfmu executable to re-run: {e}")),
    };
    let out_path = dir.join(format!("probe-{name}.stdout"));
    let err_path = dir.join(format!("probe-{name}.stderr"));
    let (Ok(out), Ok(err)) = (std::fs::File::create(&out_path), std::fs::File::create(&err_path)) else {
        return fail(format!("cannot create the probe's output files in {}", dir.display()));
    };
    let mut child = match Command::new(exe).arg("__verify-probe").arg(name).arg(dir).stdin(Stdio::null()).stdout(out).stderr(err).spawn() {
        Ok(c) => c,
        Err(e) => return fail(format!("cannot start the probe process: {e}")),
    };
    let status = loop {
        match child.try_wait() {
            Ok(Some(s)) => break Some(s),
            Ok(None) if started.elapsed() > timeout => {
                let _ = child.kill();
                let _ = child.wait();
                break None;
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(5)),
            Err(e) => return fail(format!("waiting for the probe process: {e}")),
        }
    };
    let seconds = started.elapsed().as_secs_f64();
    let stdout = read_lossy(&out_path);
    let stderr = read_lossy(&err_path);
    let tail = |s: &str| s.lines().rev().take(3).collect::<Vec<_>>().into_iter().rev().collect::<Vec<_>>().join(" | ");
    let Some(status) = status else {
        return ProbeOutcome {
            findings: vec![Finding::new(rule, format!("probe '{name}'"), format!("did not finish within {} s (killed); a call hangs", timeout.as_secs_f64()))],
            info: Value::Null,
            seconds,
        };
    };
    if let Some(line) = stdout.lines().rev().find(|l| l.starts_with(RESULT_MARK)) {
        if let Ok(v) = serde_json::from_str::<Value>(&line[RESULT_MARK.len()..]) {
            let findings = v["findings"]
                .as_array()
                .map(|a| a.iter().map(|f| Finding::new(f["rule"].as_str().unwrap_or(rule), f["location"].as_str().unwrap_or("").to_string(), f["message"].as_str().unwrap_or("").to_string())).collect())
                .unwrap_or_default();
            return ProbeOutcome { findings, info: v["info"].clone(), seconds };
        }
    }
    use std::os::unix::process::ExitStatusExt;
    let how = match status.signal() {
        Some(sig) => format!("crashed: killed by signal {sig} ({})", signal_name(sig)),
        None => format!("the probe process ended with {status} before reporting"),
    };
    // What the FMU was doing: the probe's progress marks and the FMU's own output.
    let progress = stdout.lines().filter(|l| l.starts_with("VERIFY-PROBE-STEP ")).last().map(|l| l["VERIFY-PROBE-STEP ".len()..].to_string());
    let mut message = how;
    if let Some(p) = progress {
        message.push_str(&format!(" during {p}"));
    }
    if !stderr.trim().is_empty() {
        message.push_str(&format!("; stderr: {}", tail(&stderr)));
    }
    ProbeOutcome { findings: vec![Finding::new(rule, format!("probe '{name}'"), message)], info: Value::Null, seconds }
}

fn read_lossy(path: &Path) -> String {
    let mut bytes = Vec::new();
    if let Ok(mut f) = std::fs::File::open(path) {
        let _ = f.read_to_end(&mut bytes);
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

fn signal_name(sig: i32) -> &'static str {
    match sig {
        4 => "SIGILL",
        6 => "SIGABRT",
        7 => "SIGBUS",
        8 => "SIGFPE",
        9 => "SIGKILL",
        11 => "SIGSEGV",
        _ => "signal",
    }
}

// ----- the child side -----

/// `rotorfmu __verify-probe <name> <dir>`: runs one probe and prints its result line.
pub fn child_main(name: &str, dir: &Path) -> ExitCode {
    let mut findings = Vec::new();
    let mut info = json!({});
    if let Err(f) = child(name, dir, &mut findings, &mut info) {
        findings.push(f);
    }
    let list: Vec<Value> = findings.iter().map(|f| json!({"rule": f.rule, "location": f.location, "message": f.message})).collect();
    println!("{RESULT_MARK}{}", json!({"findings": list, "info": info}));
    ExitCode::SUCCESS
}

fn mark(what: &str) {
    // Flushed at once so the parent knows where a crash happened.
    use std::io::Write;
    println!("VERIFY-PROBE-STEP {what}");
    let _ = std::io::stdout().flush();
}

struct Ctx {
    api: Api,
    md: ModelDescription,
    guid: String,
    resources: String,
    plan: Plan,
    /// Outputs read each step: (name, value reference, type).
    outputs: Vec<(String, u32, VarType)>,
    rule: &'static str,
}

struct Instance<'a> {
    ctx: &'a Ctx,
    c: Component,
    sink: Box<Sink>,
    _callbacks: Box<Callbacks>,
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        if let Some(free) = self.ctx.api.fmi2FreeInstance {
            mark("fmi2FreeInstance");
            // SAFETY: c came from fmi2Instantiate of this library and is freed once.
            unsafe { free(self.c) };
        }
    }
}

impl Ctx {
    fn finding(&self, location: &str, message: String) -> Finding {
        Finding::new(self.rule, location.to_string(), message)
    }

    fn need<T: Copy>(&self, f: Option<T>, name: &str) -> Result<T, Finding> {
        f.ok_or_else(|| self.finding(name, format!("{name} is not exported; probe skipped")))
    }

    fn instantiate_with(&self, guid: &str) -> Result<Option<Instance<'_>>, Finding> {
        self.instantiate_at(guid, &self.resources)
    }

    /// fmi2Instantiate with this GUID and fmuResourceLocation; None when it returns NULL.
    fn instantiate_at(&self, guid: &str, resources: &str) -> Result<Option<Instance<'_>>, Finding> {
        let instantiate = self.need(self.api.fmi2Instantiate, "fmi2Instantiate")?;
        let sink = Box::new(Sink::default());
        let callbacks = Box::new(ffi::callbacks_logging_to(&sink));
        let name = c_string("verify");
        let guid = c_string(guid);
        let resources = c_string(resources);
        mark("fmi2Instantiate");
        // SAFETY: valid C strings and callbacks that outlive the instance (boxed, moved into it).
        let c = unsafe { instantiate(name.as_ptr(), ffi::CO_SIMULATION, guid.as_ptr(), resources.as_ptr(), &*callbacks, 0, 0) };
        if c.is_null() {
            return Ok(None);
        }
        Ok(Some(Instance { ctx: self, c, sink, _callbacks: callbacks }))
    }

    fn instantiate(&self) -> Result<Instance<'_>, Finding> {
        self.instantiate_with(&self.guid)?.ok_or_else(|| self.finding("fmi2Instantiate", format!("returned NULL for the declared GUID {} and resource location {}", self.guid, self.resources)))
    }

    fn initialized(&self) -> Result<Instance<'_>, Finding> {
        let inst = self.instantiate()?;
        self.enter_init(&inst)?;
        Ok(inst)
    }

    /// fmi2SetupExperiment and fmi2EnterInitializationMode.
    fn enter_init(&self, inst: &Instance) -> Result<(), Finding> {
        let p = &self.plan;
        let setup = self.need(self.api.fmi2SetupExperiment, "fmi2SetupExperiment")?;
        mark("fmi2SetupExperiment");
        // SAFETY: a live instance.
        inst.check("fmi2SetupExperiment", unsafe { setup(inst.c, p.tolerance.is_some() as c_int, p.tolerance.unwrap_or(0.0), p.start, 1, p.stop) })?;
        let enter = self.need(self.api.fmi2EnterInitializationMode, "fmi2EnterInitializationMode")?;
        mark("fmi2EnterInitializationMode");
        inst.check("fmi2EnterInitializationMode", unsafe { enter(inst.c) })
    }

    fn exit_init(&self, inst: &Instance) -> Result<(), Finding> {
        let exit = self.need(self.api.fmi2ExitInitializationMode, "fmi2ExitInitializationMode")?;
        mark("fmi2ExitInitializationMode");
        inst.check("fmi2ExitInitializationMode", unsafe { exit(inst.c) })
    }

    fn stepping(&self) -> Result<Instance<'_>, Finding> {
        let inst = self.initialized()?;
        self.exit_init(&inst)?;
        Ok(inst)
    }
}

impl Instance<'_> {
    fn log_tail(&self) -> String {
        self.sink.last().map(|m| format!(" (log: {m})")).unwrap_or_default()
    }

    fn check(&self, call: &str, status: c_int) -> Result<(), Finding> {
        if status == ffi::OK || status == ffi::WARNING {
            Ok(())
        } else {
            Err(self.ctx.finding(call, format!("{call} returned {}{}", status_name(status), self.log_tail())))
        }
    }

    fn do_step(&self, t: f64, h: f64) -> c_int {
        match self.ctx.api.fmi2DoStep {
            // SAFETY: a live instance.
            Some(f) => unsafe { f(self.c, t, h, 1) },
            None => ffi::ERROR,
        }
    }

    fn step(&self, t: f64, h: f64) -> Result<(), Finding> {
        let s = self.do_step(t, h);
        if s == ffi::OK || s == ffi::WARNING {
            Ok(())
        } else {
            Err(self.ctx.finding("fmi2DoStep", format!("fmi2DoStep(t = {t}, h = {h}) returned {}{}", status_name(s), self.log_tail())))
        }
    }

    /// All outputs, as f64 (integers and booleans converted).
    fn outputs(&self) -> Result<Vec<f64>, Finding> {
        let ctx = self.ctx;
        let mut values = vec![0.0; ctx.outputs.len()];
        for t in [VarType::Real, VarType::Integer, VarType::Boolean] {
            let idx: Vec<usize> = (0..ctx.outputs.len()).filter(|&i| ctx.outputs[i].2 == t || (t == VarType::Integer && ctx.outputs[i].2 == VarType::Enumeration)).collect();
            if idx.is_empty() {
                continue;
            }
            let vrs: Vec<c_uint> = idx.iter().map(|&i| ctx.outputs[i].1).collect();
            match t {
                VarType::Real => {
                    let get = ctx.need(ctx.api.fmi2GetReal, "fmi2GetReal")?;
                    let mut v = vec![0.0f64; vrs.len()];
                    self.check("fmi2GetReal", unsafe { get(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) })?;
                    for (k, &i) in idx.iter().enumerate() {
                        values[i] = v[k];
                    }
                }
                _ => {
                    let get = if t == VarType::Integer { ctx.need(ctx.api.fmi2GetInteger, "fmi2GetInteger")? } else { ctx.need(ctx.api.fmi2GetBoolean, "fmi2GetBoolean")? };
                    let mut v = vec![0 as c_int; vrs.len()];
                    self.check(if t == VarType::Integer { "fmi2GetInteger" } else { "fmi2GetBoolean" }, unsafe { get(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()) })?;
                    for (k, &i) in idx.iter().enumerate() {
                        values[i] = v[k] as f64;
                    }
                }
            }
        }
        Ok(values)
    }

    fn terminate(&self) -> Result<(), Finding> {
        let f = self.ctx.need(self.ctx.api.fmi2Terminate, "fmi2Terminate")?;
        mark("fmi2Terminate");
        self.check("fmi2Terminate", unsafe { f(self.c) })
    }
}

fn file_uri(path: &Path) -> String {
    let mut uri = String::from("file://");
    for b in path.to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            uri.push(b as char);
        } else {
            uri.push_str(&format!("%{b:02X}"));
        }
    }
    if !uri.ends_with('/') {
        uri.push('/');
    }
    uri
}

fn child(name: &str, dir: &Path, findings: &mut Vec<Finding>, info: &mut Value) -> Result<(), Finding> {
    let rule = PROBES.iter().find(|(n, _)| *n == name).map(|(_, r)| *r).unwrap_or(if name == "reference" { "reference.simulate" } else { "run.sequence" });
    let fail = |m: String| Finding::new(rule, format!("probe '{name}'"), m);
    let xml = std::fs::read_to_string(dir.join("modelDescription.xml")).map_err(|e| fail(format!("modelDescription.xml: {e}")))?;
    let (md, _) = super::model::parse(&xml);
    let plan_text = std::fs::read_to_string(dir.join(format!("probe-{name}.json"))).map_err(|e| fail(format!("probe configuration: {e}")))?;
    let plan = serde_json::from_str::<Value>(&plan_text).ok().as_ref().and_then(Plan::from_json).ok_or_else(|| fail("probe configuration unreadable".into()))?;
    let id = md.model_identifier().unwrap_or("").to_string();
    let so = dir.join("binaries").join("linux64").join(format!("{id}.so"));
    mark("loading the binary");
    let api = Api::load(&so).map_err(fail)?;
    let outputs = md
        .variables
        .iter()
        .filter(|v| v.causality == "output")
        .filter_map(|v| Some((v.name.clone(), v.value_reference?, v.var_type.filter(|t| *t != VarType::String)?)))
        .collect();
    let ctx = Ctx { api, guid: md.guid().unwrap_or("").to_string(), resources: file_uri(&dir.join("resources")), md, plan, outputs, rule };
    match name {
        "simulate" | "reference" => simulate(&ctx, findings, info),
        "step-before-init" => {
            let inst = ctx.instantiate()?;
            mark("fmi2DoStep before initialisation");
            let s = inst.do_step(ctx.plan.start, ctx.plan.step);
            expect_rejected(&ctx, findings, "fmi2DoStep before fmi2EnterInitializationMode", s, &inst);
            Ok(())
        }
        "wrong-guid" => {
            let wrong = if ctx.guid == "{00000000-0000-0000-0000-000000000000}" { "{11111111-1111-1111-1111-111111111111}" } else { "{00000000-0000-0000-0000-000000000000}" };
            if ctx.instantiate_with(wrong)?.is_some() {
                findings.push(ctx.finding("fmi2Instantiate", format!("accepted the wrong GUID {wrong} (declared {}); it must return NULL (FMI 2.0, 2.1.5)", ctx.guid)));
            }
            Ok(())
        }
        "non-positive-step" => {
            for h in [0.0, -ctx.plan.step] {
                let inst = ctx.stepping()?;
                mark(&format!("fmi2DoStep with h = {h}"));
                let s = inst.do_step(ctx.plan.start, h);
                expect_rejected(&ctx, findings, &format!("fmi2DoStep(t = {}, h = {h})", ctx.plan.start), s, &inst);
            }
            Ok(())
        }
        "invalid-value-reference" => {
            let max_vr = ctx.md.variables.iter().filter_map(|v| v.value_reference).max().unwrap_or(0);
            let bad: c_uint = max_vr.saturating_add(1000);
            let get = ctx.need(ctx.api.fmi2GetReal, "fmi2GetReal")?;
            let set = ctx.need(ctx.api.fmi2SetReal, "fmi2SetReal")?;
            {
                let inst = ctx.stepping()?;
                let mut v = 0.0f64;
                mark("fmi2GetReal with an undeclared value reference");
                let s = unsafe { get(inst.c, &bad, 1, &mut v) };
                expect_rejected(&ctx, findings, &format!("fmi2GetReal(vr = {bad}, undeclared)"), s, &inst);
            }
            {
                let inst = ctx.stepping()?;
                let v = 1.0f64;
                mark("fmi2SetReal with an undeclared value reference");
                let s = unsafe { set(inst.c, &bad, 1, &v) };
                expect_rejected(&ctx, findings, &format!("fmi2SetReal(vr = {bad}, undeclared)"), s, &inst);
            }
            Ok(())
        }
        "repeat-instantiate" => {
            let n = 20;
            for k in 0..n {
                let inst = ctx.stepping().map_err(|f| Finding { message: format!("instance {} of {n}: {}", k + 1, f.message), ..f })?;
                inst.step(ctx.plan.start, ctx.plan.step).map_err(|f| Finding { message: format!("instance {} of {n}: {}", k + 1, f.message), ..f })?;
                inst.terminate()?;
            }
            info["instances"] = json!(n);
            Ok(())
        }
        "two-instances" => {
            if ctx.md.co_simulation.as_ref().is_some_and(|c| c.flag("canBeInstantiatedOnlyOncePerProcess")) {
                info["skipped"] = json!("canBeInstantiatedOnlyOncePerProcess is declared");
                return Ok(());
            }
            // Two live instances stepped in turn must not see each other (no shared state).
            let a = ctx.stepping()?;
            let b = ctx.stepping()?;
            let mut t = ctx.plan.start;
            let n = steps_of(&ctx.plan).min(200);
            for k in 0..n {
                a.step(t, ctx.plan.step)?;
                b.step(t, ctx.plan.step)?;
                t += ctx.plan.step;
                let (ya, yb) = (a.outputs()?, b.outputs()?);
                if let Some(i) = (0..ya.len()).find(|&i| ya[i].to_bits() != yb[i].to_bits()) {
                    findings.push(ctx.finding(
                        &format!("output '{}' at step {}", ctx.outputs[i].0, k + 1),
                        format!("two instances stepped in turn differ: {:?} and {:?}", ya[i], yb[i]),
                    ));
                    break;
                }
            }
            info["steps_compared"] = json!(n);
            Ok(())
        }
        "threads" => threads(&ctx, findings, info),
        "reload" => reload(ctx, &so, findings, info),
        "reset" => reset(&ctx, findings, info),
        "resource-uri" => resource_uri(&ctx, dir, findings, info),
        "strings" => strings(&ctx, findings, info),
        "log-categories" => log_categories(&ctx, findings, info),
        "start-values" => start_values(&ctx, findings, info),
        "fmu-state" | "serialize-state" => state_round_trip(&ctx, name == "serialize-state", findings, info),
        other => Err(fail(format!("unknown probe '{other}'"))),
    }
}

fn expect_rejected(ctx: &Ctx, findings: &mut Vec<Finding>, call: &str, status: c_int, inst: &Instance) {
    if status != ffi::ERROR && status != ffi::FATAL {
        findings.push(ctx.finding(call, format!("{call} returned {}; an illegal call must be rejected with fmi2Error (FMI 2.0, 4.2.4){}", status_name(status), inst.log_tail())));
    }
}

/// A variable whose declared start value the FMU must return.
struct StartCheck<'a> {
    name: &'a str,
    vr: u32,
    t: VarType,
    start: &'a str,
    /// The standard also fixes the value after initialisation (parameters, constants, inputs).
    after_init: bool,
}

/// What the FMU returned for one variable, formatted, and whether it equals the declared start
/// (Real bit for bit, Integer / Enumeration / Boolean / String exactly). None: start unparseable
/// (xml.start-values reports that).
fn read_start(inst: &Instance, v: &StartCheck) -> Result<Option<(bool, String, String)>, Finding> {
    let ctx = inst.ctx;
    let vr = [v.vr as c_uint];
    let start = v.start.trim();
    match v.t {
        VarType::Real => {
            let Ok(declared) = start.parse::<f64>() else { return Ok(None) };
            let get = ctx.need(ctx.api.fmi2GetReal, "fmi2GetReal")?;
            let mut x = 0.0f64;
            mark(&format!("fmi2GetReal of '{}'", v.name));
            inst.check(&format!("fmi2GetReal of '{}'", v.name), unsafe { get(inst.c, vr.as_ptr(), 1, &mut x) })?;
            Ok(Some((x.to_bits() == declared.to_bits(), format!("{declared:?}"), format!("{x:?}"))))
        }
        VarType::Integer | VarType::Enumeration | VarType::Boolean => {
            let declared: c_int = match (v.t, start) {
                (VarType::Boolean, "true" | "1") => 1,
                (VarType::Boolean, "false" | "0") => 0,
                (VarType::Boolean, _) => return Ok(None),
                _ => match start.parse::<i32>() {
                    Ok(n) => n,
                    Err(_) => return Ok(None),
                },
            };
            let (get, call) = if v.t == VarType::Boolean { (ctx.need(ctx.api.fmi2GetBoolean, "fmi2GetBoolean")?, "fmi2GetBoolean") } else { (ctx.need(ctx.api.fmi2GetInteger, "fmi2GetInteger")?, "fmi2GetInteger") };
            let mut x: c_int = 0;
            mark(&format!("{call} of '{}'", v.name));
            inst.check(&format!("{call} of '{}'", v.name), unsafe { get(inst.c, vr.as_ptr(), 1, &mut x) })?;
            let show = |n: c_int| if v.t == VarType::Boolean { match n { 0 => "false (0)".to_string(), 1 => "true (1)".to_string(), n => format!("{n} (neither fmi2False nor fmi2True)") } } else { n.to_string() };
            Ok(Some((x == declared, show(declared), show(x))))
        }
        VarType::String => {
            let get = ctx.need(ctx.api.fmi2GetString, "fmi2GetString")?;
            let mut p: *const c_char = std::ptr::null();
            mark(&format!("fmi2GetString of '{}'", v.name));
            inst.check(&format!("fmi2GetString of '{}'", v.name), unsafe { get(inst.c, vr.as_ptr(), 1, &mut p) })?;
            let x = c_str_or(p, "(NULL)");
            // The attribute value as written (XML entities resolved), not trimmed.
            Ok(Some((!p.is_null() && x == v.start, format!("{:?}", v.start), if p.is_null() { x } else { format!("{x:?}") })))
        }
    }
}

/// FMI 2.0, 2.2.7 (`start`, `initial`) with the state machine of 4.2.4: fmi2GetXXX is not
/// allowed in Instantiated state, so the first read is in Initialization Mode, right after
/// fmi2EnterInitializationMode with no fmi2SetXXX before it. There every variable with
/// initial="exact" (after the defaults of the table: parameters, constants, and outputs/locals
/// declared exact) and every input (start required, used until set) holds its start value: in
/// Initialization Mode these are the knowns (2.2.8). After fmi2ExitInitializationMode the
/// standard still fixes the parameters (nothing set them), the constants and the inputs (not
/// set); exact outputs/locals may change at the initial event, approx variables are only the
/// guess the initialisation iterates from, and calculated ones have no start.
fn start_values(ctx: &Ctx, findings: &mut Vec<Finding>, info: &mut Value) -> Result<(), Finding> {
    let checks: Vec<StartCheck> = ctx
        .md
        .variables
        .iter()
        .filter_map(|v| {
            let (vr, t, start) = (v.value_reference?, v.var_type?, v.start.as_deref()?);
            let exact = v.effective_initial() == Some("exact");
            let input = v.causality == "input";
            if !(exact || input) {
                return None;
            }
            let after_init = input || v.variability == "constant" || (exact && v.causality == "parameter");
            Some(StartCheck { name: &v.name, vr, t, start, after_init })
        })
        .collect();
    if checks.is_empty() {
        info["skipped"] = json!("no variable with initial=\"exact\" or causality=\"input\" declares a start value");
        return Ok(());
    }
    const MAX_REPORTED: usize = 20;
    let mut wrong = 0usize;
    let mut compare = |inst: &Instance, when: &str, after_init: bool| -> Result<usize, Finding> {
        let mut n = 0;
        for v in checks.iter().filter(|v| !after_init || v.after_init) {
            let Some((equal, declared, read)) = read_start(inst, v)? else { continue };
            n += 1;
            if !equal {
                wrong += 1;
                if wrong <= MAX_REPORTED {
                    findings.push(ctx.finding(
                        &format!("variable '{}' (valueReference {}, {})", v.name, v.vr, v.t.name()),
                        format!("{when}: declared start=\"{}\" ({declared}), the FMU returns {read} (FMI 2.0, 2.2.7)", v.start),
                    ));
                }
            }
        }
        Ok(n)
    };
    let inst = ctx.initialized()?;
    let in_init = compare(&inst, "in Initialization Mode, before any fmi2Set call", false)?;
    ctx.exit_init(&inst)?;
    let after = compare(&inst, "after fmi2ExitInitializationMode, nothing set", true)?;
    inst.terminate()?;
    drop(compare);
    if wrong > MAX_REPORTED {
        findings.push(ctx.finding("start values", format!("{} more mismatches not listed ({wrong} in all)", wrong - MAX_REPORTED)));
    }
    info["checked_in_initialization"] = json!(in_init);
    info["checked_after_initialization"] = json!(after);
    Ok(())
}

/// Number of communication steps of the plan.
fn steps_of(plan: &Plan) -> usize {
    (((plan.stop - plan.start) / plan.step) - 1e-9).ceil().max(1.0) as usize
}

/// The standard call sequence (or the reference run with inputs): outputs after every step,
/// written as CSV when the plan asks for it.
fn simulate(ctx: &Ctx, findings: &mut Vec<Finding>, info: &mut Value) -> Result<(), Finding> {
    if !ctx.api.missing.is_empty() {
        info["missing_symbols"] = json!(ctx.api.missing);
    }
    if let Some(f) = ctx.api.fmi2GetTypesPlatform {
        let p = c_str_or(unsafe { f() }, "(NULL)");
        if p != "default" {
            findings.push(Finding::new("run.platform", "fmi2GetTypesPlatform".into(), format!("returned \"{p}\", expected \"default\" (FMI 2.0, 2.1.4)")));
        }
    }
    if let Some(f) = ctx.api.fmi2GetVersion {
        let v = c_str_or(unsafe { f() }, "(NULL)");
        if v != "2.0" {
            findings.push(Finding::new("run.platform", "fmi2GetVersion".into(), format!("returned \"{v}\", expected \"2.0\"")));
        }
    }
    let input = match &ctx.plan.input_csv {
        None => None,
        Some(p) => Some(InputTable::load(p, &ctx.md).map_err(|m| ctx.finding("input CSV", m))?),
    };
    let variable_step = ctx.md.co_simulation.as_ref().is_some_and(|c| c.flag("canHandleVariableCommunicationStepSize"));
    let started = Instant::now();
    let inst = ctx.initialized()?;
    if let Some(input) = &input {
        input.apply(&inst_setter(&inst), ctx.plan.start, false).map_err(|m| ctx.finding("input", m))?;
    }
    ctx.exit_init(&inst)?;
    let mut times = vec![ctx.plan.start];
    let mut rows = vec![inst.outputs()?];
    let p = &ctx.plan;
    let mut time = p.start;
    let mut n_steps = 0usize;
    mark("fmi2DoStep loop");
    // fmpy's simulateCS loop: regular points start + n h, shortened to input events when the
    // FMU can vary its step, the last step ending at the stop time.
    loop {
        if time > p.stop || isclose(time, p.stop) {
            break;
        }
        let next_regular = p.start + (n_steps + 1) as f64 * p.step;
        let mut next = next_regular;
        let next_event = input.as_ref().map_or(f64::INFINITY, |i| i.next_event(time));
        if variable_step && next > next_event && !isclose(next, next_event) {
            next = next_event;
        }
        if next > p.stop && !isclose(next, p.stop) {
            if variable_step {
                next = p.stop;
            } else {
                break;
            }
        }
        if let Some(input) = &input {
            input.apply(&inst_setter(&inst), time, true).map_err(|m| ctx.finding("input", m))?;
        }
        inst.step(time, next - time)?;
        time = next;
        let row = inst.outputs()?;
        if let Some(i) = row.iter().position(|x| !x.is_finite()) {
            findings.push(Finding::new("run.outputs-finite", format!("output '{}' at t = {time}", ctx.outputs[i].0), format!("value {} is not finite", row[i])));
            rows.push(row);
            times.push(time);
            break;
        }
        rows.push(row);
        times.push(time);
        if isclose(time, next_regular) {
            n_steps += 1;
        }
    }
    let seconds = started.elapsed().as_secs_f64();
    inst.terminate()?;
    drop(inst);
    info["steps"] = json!(times.len() - 1);
    info["final_time"] = json!(time);
    info["simulation_seconds"] = json!(seconds);
    info["outputs"] = json!(ctx.outputs.len());
    if let Some(path) = &ctx.plan.result_csv {
        let mut text = String::from("time");
        for (n, _, _) in &ctx.outputs {
            text.push(',');
            text.push_str(n);
        }
        text.push('\n');
        for (t, row) in times.iter().zip(&rows) {
            text.push_str(&format!("{t:?}"));
            for x in row {
                text.push_str(&format!(",{x:?}"));
            }
            text.push('\n');
        }
        std::fs::write(path, text).map_err(|e| ctx.finding("result CSV", format!("{}: {e}", path.display())))?;
    }
    Ok(())
}

/// math.isclose with its defaults (rel_tol 1e-9), as fmpy uses it.
pub fn isclose(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

fn inst_setter<'a>(inst: &'a Instance<'a>) -> impl Fn(VarType, &[u32], &[f64]) -> Result<(), String> + 'a {
    move |t, vrs, values| {
        let api = &inst.ctx.api;
        let status = unsafe {
            match t {
                VarType::Real => match api.fmi2SetReal {
                    Some(f) => f(inst.c, vrs.as_ptr(), vrs.len(), values.as_ptr()),
                    None => return Err("fmi2SetReal is not exported".into()),
                },
                VarType::Integer | VarType::Enumeration | VarType::Boolean => {
                    let ints: Vec<c_int> = values.iter().map(|&x| x as c_int).collect();
                    let f = if t == VarType::Boolean { api.fmi2SetBoolean } else { api.fmi2SetInteger };
                    match f {
                        Some(f) => f(inst.c, vrs.as_ptr(), vrs.len(), ints.as_ptr()),
                        None => return Err("fmi2SetInteger/Boolean is not exported".into()),
                    }
                }
                VarType::String => return Ok(()),
            }
        };
        if status == ffi::OK || status == ffi::WARNING {
            Ok(())
        } else {
            Err(format!("setting inputs {vrs:?} to {values:?} returned {}{}", status_name(status), inst.log_tail()))
        }
    }
}

/// The deterministic input signal of the state probes (and of run.threads, run.reload,
/// run.reset, run.resource-uri): before step k every input is set from k alone, so both
/// continuations see the same inputs. Real: within [min, max] when both are declared (centre
/// plus 45 % of the width times a sine of period 37 steps, phase per input),
/// else around the start (0 if none) with 10 % of |start| (1e-3 nominal if start is 0) as
/// amplitude, clamped to a one-sided bound. Integer/Enumeration with both min and max
/// declared: the start and its neighbour inside the bounds, alternating every 10 steps
/// (otherwise held at start). Boolean: the start and its negation, alternating every 10 steps.
/// String inputs and parameters are left as declared.
struct InputSignal {
    /// (value reference, type, what to set at step k)
    inputs: Vec<(u32, VarType, Shape)>,
}

enum Shape {
    Sine { centre: f64, amplitude: f64, phase: f64, lo: f64, hi: f64 },
    Alternate { a: f64, b: f64 },
}

impl InputSignal {
    fn of(md: &ModelDescription) -> InputSignal {
        Self::scaled(md, 1.0)
    }

    /// As `of`, with the amplitude of inputs that declare no range (no scale of their own)
    /// times `scale`.
    fn scaled(md: &ModelDescription, scale: f64) -> InputSignal {
        let num = |s: &Option<String>| s.as_deref().and_then(|x| x.trim().parse::<f64>().ok()).filter(|x| x.is_finite());
        let mut inputs = Vec::new();
        for v in md.variables.iter().filter(|v| v.causality == "input") {
            let (Some(vr), Some(t)) = (v.value_reference, v.var_type) else { continue };
            let (min, max, start) = (num(&v.min), num(&v.max), num(&v.start));
            let shape = match t {
                VarType::Real => {
                    let phase = 1.3 * inputs.len() as f64;
                    let (lo, hi) = (min.unwrap_or(f64::NEG_INFINITY), max.unwrap_or(f64::INFINITY));
                    match (min, max) {
                        (Some(a), Some(b)) if b > a => Shape::Sine { centre: 0.5 * (a + b), amplitude: 0.45 * (b - a), phase, lo, hi },
                        _ => {
                            let s = start.unwrap_or(0.0);
                            let amplitude = scale * if s != 0.0 { 0.1 * s.abs() } else { 1e-3 * num(&v.nominal).map(f64::abs).filter(|&n| n > 0.0).unwrap_or(1.0) };
                            Shape::Sine { centre: s, amplitude, phase, lo, hi }
                        }
                    }
                }
                VarType::Integer | VarType::Enumeration => {
                    let (Some(a), Some(b), s) = (min, max, start) else { continue };
                    let s = s.unwrap_or(a).clamp(a, b);
                    let other = if s + 1.0 <= b { s + 1.0 } else { s - 1.0 };
                    if other < a {
                        continue;
                    }
                    Shape::Alternate { a: s, b: other }
                }
                VarType::Boolean => {
                    let s = match v.start.as_deref().map(str::trim) {
                        Some("true" | "1") => 1.0,
                        _ => 0.0,
                    };
                    Shape::Alternate { a: s, b: 1.0 - s }
                }
                VarType::String => continue,
            };
            inputs.push((vr, if t == VarType::Enumeration { VarType::Integer } else { t }, shape));
        }
        InputSignal { inputs }
    }

    fn value(shape: &Shape, k: usize) -> f64 {
        match *shape {
            Shape::Sine { centre, amplitude, phase, lo, hi } => (centre + amplitude * (std::f64::consts::TAU * k as f64 / 37.0 + phase).sin()).clamp(lo, hi),
            Shape::Alternate { a, b } => {
                if (k / 10) % 2 == 0 {
                    a
                } else {
                    b
                }
            }
        }
    }

    fn apply(&self, inst: &Instance, k: usize) -> Result<(), String> {
        let set = inst_setter(inst);
        for t in [VarType::Real, VarType::Integer, VarType::Boolean] {
            let chosen: Vec<&(u32, VarType, Shape)> = self.inputs.iter().filter(|(_, u, _)| *u == t).collect();
            if chosen.is_empty() {
                continue;
            }
            let vrs: Vec<u32> = chosen.iter().map(|(vr, _, _)| *vr).collect();
            let values: Vec<f64> = chosen.iter().map(|(_, _, s)| Self::value(s, k)).collect();
            set(t, &vrs, &values)?;
        }
        Ok(())
    }
}

/// Steps of the runs that run.threads, run.reload, run.reset and run.resource-uri compare (two
/// to four fresh instances each): enough for a difference to show. (Their cost is elsewhere: a
/// fresh rotor FMU whose speed input changes from step to step builds a table of step matrices
/// once, 0.2-0.4 s on rig_rotor.)
const RUN_PROBE_STEPS: usize = 16;

/// A run of `steps` steps with the inputs driven by `signal` from its step `offset` on: the
/// outputs after initialisation and after every step.
fn driven_run(inst: &Instance, signal: &InputSignal, offset: usize, steps: usize) -> Result<Vec<Vec<f64>>, Finding> {
    let p = &inst.ctx.plan;
    let mut rows = vec![inst.outputs()?];
    let mut t = p.start;
    for k in 0..steps {
        signal.apply(inst, k + offset).map_err(|m| inst.ctx.finding("inputs", m))?;
        inst.step(t, p.step)?;
        t += p.step;
        rows.push(inst.outputs()?);
    }
    Ok(rows)
}

/// A fresh instance through `driven_run`, terminated.
fn fresh_run(ctx: &Ctx, signal: &InputSignal, offset: usize, steps: usize) -> Result<Vec<Vec<f64>>, Finding> {
    let inst = ctx.stepping()?;
    let rows = driven_run(&inst, signal, offset, steps)?;
    inst.terminate()?;
    Ok(rows)
}

/// The first (row, output) where two runs differ bit for bit, with both values.
fn first_difference(a: &[Vec<f64>], b: &[Vec<f64>]) -> Option<(usize, usize, f64, f64)> {
    a.iter().zip(b).enumerate().find_map(|(r, (x, y))| x.iter().zip(y).position(|(u, v)| u.to_bits() != v.to_bits()).map(|i| (r, i, x[i], y[i])))
}

/// Where row `r` of a `driven_run` is: the output and its time.
fn at_row(ctx: &Ctx, r: usize, i: usize) -> String {
    let t = ctx.plan.start + r as f64 * ctx.plan.step;
    format!("output '{}' at t = {t}{}", ctx.outputs[i].0, if r == 0 { " (after initialisation)" } else { "" })
}

/// Two instances, each created, initialised and stepped in a thread of its own at the same time
/// (they start together), with the same driven inputs: each must give what one instance gives
/// alone. Global data read, modified and written without a lock by both threads (a shared
/// scratch variable, a counter) changes what each computes although instances are independent
/// (FMI 2.0, 2.1.5); a master such as libcosim steps its FMUs in parallel. (One reference run
/// for both: a fresh rotor FMU with a driven speed builds a table of step matrices, 0.2-0.4 s.)
fn threads(ctx: &Ctx, findings: &mut Vec<Finding>, info: &mut Value) -> Result<(), Finding> {
    if ctx.md.co_simulation.as_ref().is_some_and(|c| c.flag("canBeInstantiatedOnlyOncePerProcess")) {
        info["skipped"] = json!("canBeInstantiatedOnlyOncePerProcess is declared");
        return Ok(());
    }
    const THREADS: usize = 2;
    let n = steps_of(&ctx.plan).min(RUN_PROBE_STEPS);
    let signal = InputSignal::of(&ctx.md);
    let alone = fresh_run(ctx, &signal, 0, n)?;
    let barrier = std::sync::Barrier::new(THREADS);
    mark("two instances instantiated, initialised and stepped in two threads at once");
    let together: Vec<Result<Vec<Vec<f64>>, Finding>> = std::thread::scope(|scope| {
        let (barrier, signal) = (&barrier, &signal);
        let handles: Vec<_> = (0..THREADS)
            .map(|_| {
                scope.spawn(move || {
                    let inst = ctx.stepping();
                    // Both threads wait here, also when one failed, so that neither waits forever.
                    barrier.wait();
                    let inst = inst?;
                    let rows = driven_run(&inst, signal, 0, n)?;
                    inst.terminate()?;
                    Ok(rows)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap_or_else(|_| Err(ctx.finding("thread", "a probe thread panicked".into())))).collect()
    });
    for (k, result) in together.into_iter().enumerate() {
        match result {
            Err(f) => findings.push(Finding { message: format!("instance {} of 2, in its own thread while the other stepped: {}", k + 1, f.message), ..f }),
            Ok(rows) => {
                if let Some((r, i, a, b)) = first_difference(&alone, &rows) {
                    findings.push(ctx.finding(
                        &at_row(ctx, r, i),
                        format!("instance {} of 2, stepped in its own thread while the other stepped in another, gives {b:?}; one instance alone gives {a:?} (state shared between instances without a lock)", k + 1),
                    ));
                }
            }
        }
    }
    info["steps_compared"] = json!(n);
    info["inputs_driven"] = json!(signal.inputs.len());
    Ok(())
}

/// Whether the binary is still mapped: dlopen with RTLD_NOLOAD finds it.
fn is_loaded(so: &Path) -> bool {
    // <dlfcn.h> (glibc): RTLD_NOLOAD loads nothing and runs no initialiser.
    const RTLD_NOLOAD: c_int = 4;
    // SAFETY: nothing is loaded; the handle found (if any) is closed when dropped.
    unsafe { libloading::os::unix::Library::open(Some(so), RTLD_NOLOAD | libloading::os::unix::RTLD_LAZY) }.is_ok()
}

/// The binary loaded, run, freed (dlclose) and loaded again in one process, as a master that
/// loads an FMU per simulation does (fmpy's `simulate_fmu` in a loop): the second run must give
/// the first one's outputs, and nothing the binary left behind may crash the process (a thread
/// still running in the unmapped code: the probe waits 25 ms before loading again). Whether
/// dlclose really unmapped the binary is reported (`unloaded`; glibc keeps a library with
/// thread-local destructors, such as Rust's, mapped).
fn reload(ctx: Ctx, so: &Path, findings: &mut Vec<Finding>, info: &mut Value) -> Result<(), Finding> {
    let n = steps_of(&ctx.plan).min(RUN_PROBE_STEPS);
    let signal = InputSignal::of(&ctx.md);
    let first = fresh_run(&ctx, &signal, 0, n)?;
    let Ctx { api, md, guid, resources, plan, outputs, rule } = ctx;
    mark("dlclose of the binary");
    drop(api);
    let still_loaded = is_loaded(so);
    info["unloaded"] = json!(!still_loaded);
    mark("the binary unloaded (dlclose), waiting 25 ms");
    std::thread::sleep(Duration::from_millis(25));
    mark("loading the binary a second time");
    let api = Api::load(so).map_err(|m| Finding::new(rule, "dlopen after dlclose".into(), m))?;
    let ctx = Ctx { api, md, guid, resources, plan, outputs, rule };
    let second = fresh_run(&ctx, &signal, 0, n)?;
    if let Some((r, i, a, b)) = first_difference(&first, &second) {
        let how = if still_loaded { "the binary stayed mapped" } else { "the binary was unmapped and mapped again" };
        findings.push(ctx.finding(&at_row(&ctx, r, i), format!("after dlclose and a second dlopen the same run gives {b:?} instead of {a:?} ({how}): state left behind by the first load")));
    }
    info["steps_compared"] = json!(n);
    Ok(())
}

/// The same run, fmi2Terminate, fmi2Reset and the run again: identical outputs, bit for bit
/// (FMI 2.0, 2.1.6: after fmi2Reset the FMU is as after fmi2Instantiate).
fn reset(ctx: &Ctx, findings: &mut Vec<Finding>, info: &mut Value) -> Result<(), Finding> {
    let reset = ctx.need(ctx.api.fmi2Reset, "fmi2Reset")?;
    let n = steps_of(&ctx.plan).min(RUN_PROBE_STEPS);
    let signal = InputSignal::of(&ctx.md);
    let inst = ctx.stepping()?;
    let first = driven_run(&inst, &signal, 0, n)?;
    inst.terminate()?;
    mark("fmi2Reset");
    inst.check("fmi2Reset", unsafe { reset(inst.c) })?;
    ctx.enter_init(&inst)?;
    ctx.exit_init(&inst)?;
    let second = driven_run(&inst, &signal, 0, n)?;
    inst.terminate()?;
    if let Some((r, i, a, b)) = first_difference(&first, &second) {
        findings.push(ctx.finding(&at_row(ctx, r, i), format!("after fmi2Terminate and fmi2Reset the same run gives {b:?} instead of {a:?} (the FMU must be as after fmi2Instantiate)")));
    }
    info["steps_compared"] = json!(n);
    Ok(())
}

fn copy_dir(from: &Path, to: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(to)?;
    if !from.is_dir() {
        return Ok(());
    }
    for entry in std::fs::read_dir(from)? {
        let entry = entry?;
        let target = to.join(entry.file_name());
        if entry.file_type()?.is_dir() {
            copy_dir(&entry.path(), &target)?;
        } else {
            std::fs::copy(entry.path(), &target)?;
        }
    }
    Ok(())
}

/// fmuResourceLocation as other masters write it (FMI 2.0, 2.1.5: a URI, RFC 3986): the
/// extracted resources/ copied into a folder whose name has spaces (percent-encoded, %20), given
/// as file:///path (fmpy, verify) and as file:/path (no authority, RFC 8089; Java and some C
/// masters write it). fmi2Instantiate must accept both, and both runs must give the outputs of
/// the run with verify's own location. The inputs are left at their start values: what a wrong
/// location breaks shows at instantiation and initialisation, and a driven speed input would
/// make each of the three rotor FMU instances build its table of step matrices (0.2-0.4 s).
fn resource_uri(ctx: &Ctx, dir: &Path, findings: &mut Vec<Finding>, info: &mut Value) -> Result<(), Finding> {
    let target = dir.join("resource location with spaces").join("resources");
    copy_dir(&dir.join("resources"), &target).map_err(|e| ctx.finding("resources", format!("cannot copy resources/ to {}: {e}", target.display())))?;
    let triple_slash = file_uri(&target);
    let single_slash = format!("file:{}", &triple_slash["file://".len()..]);
    let n = steps_of(&ctx.plan).min(RUN_PROBE_STEPS);
    let at_rest = InputSignal { inputs: Vec::new() };
    let run_at = |uri: &str| -> Result<Option<Vec<Vec<f64>>>, Finding> {
        let Some(inst) = ctx.instantiate_at(&ctx.guid, uri)? else { return Ok(None) };
        ctx.enter_init(&inst)?;
        ctx.exit_init(&inst)?;
        let rows = driven_run(&inst, &at_rest, 0, n)?;
        inst.terminate()?;
        Ok(Some(rows))
    };
    let own = run_at(&ctx.resources)?.ok_or_else(|| ctx.finding("fmi2Instantiate", format!("returned NULL for verify's own resource location {}", ctx.resources)))?;
    for uri in [&triple_slash, &single_slash] {
        match run_at(uri) {
            Err(f) => findings.push(Finding { message: format!("with fmuResourceLocation \"{uri}\": {}", f.message), ..f }),
            Ok(None) => findings.push(ctx.finding("fmi2Instantiate", format!("returned NULL for fmuResourceLocation \"{uri}\" (the resources/ folder, in a folder whose name has spaces)"))),
            Ok(Some(rows)) => {
                if let Some((r, i, a, b)) = first_difference(&own, &rows) {
                    findings.push(ctx.finding(&at_row(ctx, r, i), format!("with fmuResourceLocation \"{uri}\" the run gives {b:?}, with \"{}\" {a:?}", ctx.resources)));
                }
            }
        }
    }
    info["locations"] = json!([triple_slash, single_slash]);
    Ok(())
}

/// String variables (FMI 2.0, 2.1.7): fmi2GetString returns a UTF-8 string for every one, in
/// Initialization Mode and after it; a String input or fixed/tunable parameter set before
/// initialisation (as masters set start values) reads back the value set, also after the master
/// reused its buffer: the FMU must copy the string, not keep the pointer.
fn strings(ctx: &Ctx, findings: &mut Vec<Finding>, info: &mut Value) -> Result<(), Finding> {
    let declared: Vec<(&str, u32, bool)> = ctx
        .md
        .variables
        .iter()
        .filter(|v| v.var_type == Some(VarType::String))
        .filter_map(|v| Some((v.name.as_str(), v.value_reference?, v.causality == "input" || (v.causality == "parameter" && matches!(v.variability.as_str(), "fixed" | "tunable")))))
        .collect();
    if declared.is_empty() {
        info["skipped"] = json!("no String variables are declared");
        return Ok(());
    }
    let get = ctx.need(ctx.api.fmi2GetString, "fmi2GetString")?;
    let set = ctx.need(ctx.api.fmi2SetString, "fmi2SetString")?;
    let settable: Vec<&(&str, u32, bool)> = declared.iter().filter(|v| v.2).collect();
    // Longer than a small fixed buffer, non-ASCII, with a '%' and quotes.
    let values: Vec<String> = settable.iter().map(|(name, _, _)| format!("verify: {name} = \"\u{fc}nic\u{f6}de \u{20ac} 100%\" {}", "x".repeat(80))).collect();
    let mut buffers: Vec<Vec<u8>> = values.iter().map(|v| c_string(v).into_bytes_with_nul()).collect();
    let inst = ctx.instantiate()?;
    if !settable.is_empty() {
        let ptrs: Vec<*const c_char> = buffers.iter().map(|b| b.as_ptr() as *const c_char).collect();
        let vrs: Vec<c_uint> = settable.iter().map(|v| v.1).collect();
        mark("fmi2SetString before initialisation");
        inst.check("fmi2SetString before initialisation", unsafe { set(inst.c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr()) })?;
        // The master reuses its buffers.
        for b in buffers.iter_mut() {
            let end = b.len() - 1;
            b[..end].fill(b'#');
        }
    }
    ctx.enter_init(&inst)?;
    let mut compare = |when: &str| -> Result<(), Finding> {
        for (name, vr, _) in &declared {
            let mut p: *const c_char = std::ptr::null();
            mark(&format!("fmi2GetString of '{name}' {when}"));
            inst.check(&format!("fmi2GetString of '{name}'"), unsafe { get(inst.c, vr, 1, &mut p) })?;
            let location = format!("variable '{name}' (valueReference {vr}, String)");
            if p.is_null() {
                findings.push(ctx.finding(&location, format!("{when}: fmi2GetString returned fmi2OK and NULL")));
                continue;
            }
            // SAFETY: a NUL-terminated string the FMU owns until its next call.
            let Ok(text) = unsafe { std::ffi::CStr::from_ptr(p) }.to_str() else {
                findings.push(ctx.finding(&location, format!("{when}: fmi2GetString returned a string that is not UTF-8")));
                continue;
            };
            if let Some(k) = settable.iter().position(|v| v.1 == *vr && v.0 == *name) {
                if text != values[k] {
                    findings.push(ctx.finding(&location, format!("{when}: set to {:?} before initialisation, fmi2GetString returns {text:?} (the FMU must copy the string; the master may reuse its buffer)", values[k])));
                }
            }
        }
        Ok(())
    };
    compare("in Initialization Mode")?;
    ctx.exit_init(&inst)?;
    compare("after fmi2ExitInitializationMode")?;
    inst.terminate()?;
    // The buffers lived until the last read: a kept pointer read '#', not freed memory.
    drop(buffers);
    info["strings"] = json!(declared.len());
    info["set"] = json!(settable.len());
    Ok(())
}

/// fmi2SetDebugLogging (FMI 2.0, 2.1.5): the categories of LogCategories are accepted, and a
/// category that is not an allowed value is an illegal argument, refused with fmi2Error (as the
/// Reference FMUs do). The standard lets an FMU allow categories it does not declare, so the
/// probe's unknown category is a name no FMU can mean.
fn log_categories(ctx: &Ctx, findings: &mut Vec<Finding>, info: &mut Value) -> Result<(), Finding> {
    let set = ctx.need(ctx.api.fmi2SetDebugLogging, "fmi2SetDebugLogging")?;
    let declared = &ctx.md.log_categories;
    if !declared.is_empty() {
        let inst = ctx.instantiate()?;
        let names: Vec<std::ffi::CString> = declared.iter().map(|c| c_string(c)).collect();
        let ptrs: Vec<*const c_char> = names.iter().map(|c| c.as_ptr()).collect();
        mark("fmi2SetDebugLogging with the declared categories");
        let s = unsafe { set(inst.c, 1, ptrs.len(), ptrs.as_ptr()) };
        if s != ffi::OK && s != ffi::WARNING {
            findings.push(ctx.finding("fmi2SetDebugLogging", format!("fmi2SetDebugLogging(fmi2True, the {} categories of LogCategories {declared:?}) returned {}{}", declared.len(), status_name(s), inst.log_tail())));
        }
    }
    let unknown = "verify-no-such-category-7f3a";
    let inst = ctx.instantiate()?;
    let name = c_string(unknown);
    let ptrs = [name.as_ptr()];
    mark("fmi2SetDebugLogging with an unknown category");
    let s = unsafe { set(inst.c, 1, 1, ptrs.as_ptr()) };
    if s != ffi::ERROR && s != ffi::FATAL {
        findings.push(ctx.finding(
            "fmi2SetDebugLogging",
            format!("fmi2SetDebugLogging(fmi2True, [\"{unknown}\"]) returned {}; a category the FMU does not know must be refused with fmi2Error (LogCategories declares {declared:?})", status_name(s)),
        ));
    }
    info["declared_categories"] = json!(declared.len());
    Ok(())
}

/// The longest continuation of the state probes (8 s at 8192 Hz), to bound their time on an FMU
/// whose outputs never change.
const LONGEST_STATE_WINDOW: usize = 1 << 16;

/// Get (or serialize) the state halfway, step on, restore, step again: the two continuations
/// must be identical bit for bit (FMI 2.0, 2.1.8: the state is the complete FMU state).
///
/// Inputs without a declared range have no scale, and the default amplitude can take a physical
/// system out of its domain (1 mm of housing motion at the signal's 270 Hz drives the rig in
/// closed loop, rig_pd_system.fmu, past its magnetic bearings' gap, which the bearing refuses
/// with fmi2Error, as it should). So when a step or a set fails while driving, the probe runs
/// once more with those inputs at a thousandth of the amplitude, and reports the first failure
/// in its information (`backed_off`), not as a finding; the round trip itself is checked as
/// strictly.
fn state_round_trip(ctx: &Ctx, serialize: bool, findings: &mut Vec<Finding>, info: &mut Value) -> Result<(), Finding> {
    let flag = if serialize { "canSerializeFMUstate" } else { "canGetAndSetFMUstate" };
    if !ctx.md.co_simulation.as_ref().is_some_and(|c| c.flag(flag)) {
        info["skipped"] = json!(format!("{flag} is not declared"));
        return Ok(());
    }
    let mut attempt = Vec::new();
    match state_round_trip_driven(ctx, serialize, &InputSignal::of(&ctx.md), &mut attempt, info) {
        Err(failure) => {
            info["backed_off"] = json!(format!("with the default amplitude: {}", failure.message));
            state_round_trip_driven(ctx, serialize, &InputSignal::scaled(&ctx.md, 1e-3), findings, info)
        }
        Ok(()) => {
            findings.extend(attempt);
            Ok(())
        }
    }
}

fn state_round_trip_driven(ctx: &Ctx, serialize: bool, signal: &InputSignal, findings: &mut Vec<Finding>, info: &mut Value) -> Result<(), Finding> {
    let get_state = ctx.need(ctx.api.fmi2GetFMUstate, "fmi2GetFMUstate")?;
    let set_state = ctx.need(ctx.api.fmi2SetFMUstate, "fmi2SetFMUstate")?;
    let free_state = ctx.need(ctx.api.fmi2FreeFMUstate, "fmi2FreeFMUstate")?;
    let p = &ctx.plan;
    let total = steps_of(p).min(200);
    let half = (total / 2).max(1);
    let inst = ctx.stepping()?;
    let drive = |k: usize| signal.apply(&inst, k).map_err(|m| ctx.finding("inputs", m));
    let mut time = p.start;
    for k in 0..half {
        drive(k)?;
        inst.step(time, p.step)?;
        time += p.step;
    }
    let saved_time = time;
    let at_saved = inst.outputs()?;
    let mut state: State = std::ptr::null_mut();
    mark("fmi2GetFMUstate");
    inst.check("fmi2GetFMUstate", unsafe { get_state(inst.c, &mut state) })?;
    let mut blob: Vec<c_char> = Vec::new();
    if serialize {
        let size_of = ctx.need(ctx.api.fmi2SerializedFMUstateSize, "fmi2SerializedFMUstateSize")?;
        let ser = ctx.need(ctx.api.fmi2SerializeFMUstate, "fmi2SerializeFMUstate")?;
        let mut size = 0usize;
        mark("fmi2SerializedFMUstateSize");
        inst.check("fmi2SerializedFMUstateSize", unsafe { size_of(inst.c, state, &mut size) })?;
        blob = vec![0; size];
        mark("fmi2SerializeFMUstate");
        inst.check("fmi2SerializeFMUstate", unsafe { ser(inst.c, state, blob.as_mut_ptr(), size) })?;
        // The state is rebuilt from the bytes only.
        mark("fmi2FreeFMUstate");
        inst.check("fmi2FreeFMUstate", unsafe { free_state(inst.c, &mut state) })?;
        info["serialized_bytes"] = json!(size);
    }
    // The compared window: `total - half` steps, but an FMU whose outputs only move later (a
    // sampled logic that acts at the end of a 0.25 s window, disk_recovery) would make it
    // vacuous, so the first continuation runs on until an output has changed and then as many
    // steps again, at most to the stop time (and LONGEST_STATE_WINDOW steps); the second
    // continuation runs the same number of steps.
    let minimum = total.max(half + 1) - half;
    let longest = steps_of(p).saturating_sub(half).clamp(minimum, LONGEST_STATE_WINDOW);
    let run_on = |from: f64, steps: Option<usize>| -> Result<Vec<Vec<f64>>, Finding> {
        let mut rows: Vec<Vec<f64>> = Vec::new();
        let mut t = from;
        let mut changed_at: Option<usize> = None;
        for k in half.. {
            let n = rows.len();
            let done = match steps {
                Some(s) => n >= s,
                None => n >= longest || (n >= minimum && changed_at.is_some_and(|c| n >= c + minimum)),
            };
            if done {
                break;
            }
            drive(k)?;
            inst.step(t, p.step)?;
            t += p.step;
            let row = inst.outputs()?;
            if changed_at.is_none() && row.iter().zip(&at_saved).any(|(x, y)| x.to_bits() != y.to_bits()) {
                changed_at = Some(n);
            }
            rows.push(row);
        }
        Ok(rows)
    };
    let first = run_on(saved_time, None)?;
    if serialize {
        let de = ctx.need(ctx.api.fmi2DeSerializeFMUstate, "fmi2DeSerializeFMUstate")?;
        mark("fmi2DeSerializeFMUstate");
        inst.check("fmi2DeSerializeFMUstate", unsafe { de(inst.c, blob.as_ptr(), blob.len(), &mut state) })?;
    }
    mark("fmi2SetFMUstate");
    inst.check("fmi2SetFMUstate", unsafe { set_state(inst.c, state) })?;
    let second = run_on(saved_time, Some(first.len()))?;
    let _ = unsafe { free_state(inst.c, &mut state) };
    let rule = if serialize { "state.serialize" } else { "state.get-set" };
    'outer: for (k, (a, b)) in first.iter().zip(&second).enumerate() {
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            if x.to_bits() != y.to_bits() {
                findings.push(Finding::new(
                    rule,
                    format!("output '{}' at t = {}", ctx.outputs[i].0, saved_time + (k + 1) as f64 * p.step),
                    format!("after restoring the state of t = {saved_time}, the re-run gives {y:?} instead of {x:?}"),
                ));
                break 'outer;
            }
        }
    }
    // A round trip over outputs that never change compares nothing (e.g. a broken
    // fmi2SetFMUstate on an FMU resting at zero): inconclusive, a finding.
    if first.iter().all(|row| row.iter().zip(&at_saved).all(|(x, y)| x.to_bits() == y.to_bits())) {
        let what = if ctx.outputs.is_empty() { "the FMU has no outputs to compare".to_string() } else { format!("none of the {} outputs changed", ctx.outputs.len()) };
        findings.push(Finding::new(
            rule,
            format!("outputs from t = {saved_time} over {} steps", first.len()),
            format!("inconclusive: {what} over the compared steps, with {} inputs driven by the deterministic signal; the round trip proves nothing", signal.inputs.len()),
        ));
    }
    if serialize && blob.len() > 1 {
        // A truncated blob is malformed input: it must be refused, not read past its end.
        let de = ctx.need(ctx.api.fmi2DeSerializeFMUstate, "fmi2DeSerializeFMUstate")?;
        let mut s2: State = std::ptr::null_mut();
        mark("fmi2DeSerializeFMUstate with a truncated blob");
        let status = unsafe { de(inst.c, blob.as_ptr(), blob.len() / 2, &mut s2) };
        if status == ffi::OK || status == ffi::WARNING {
            findings.push(Finding::new(rule, "fmi2DeSerializeFMUstate".into(), format!("accepted a blob truncated to {} of {} bytes", blob.len() / 2, blob.len())));
            let _ = unsafe { free_state(inst.c, &mut s2) };
        }
    }
    info["steps_compared"] = json!(first.len());
    info["inputs_driven"] = json!(signal.inputs.len());
    inst.terminate()?;
    Ok(())
}
