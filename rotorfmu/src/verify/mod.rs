//! `rotorfmu verify FMU`: regression test of any FMI 2.0 Co-Simulation FMU. Static checks of
//! the archive, modelDescription.xml and the binary; dynamic checks through the C ABI, each in a
//! child process; an optional comparison with cross-check reference results. Every problem is a
//! finding naming its rule and where it was broken (docs/VERIFY.md lists the rules).

pub mod elf;
mod ffi;
/// Also read by `rotorfmu system` for the ports of each FMU.
pub(crate) mod model;
mod probe;
mod reference;
mod report;
mod rules;
mod schema;

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use serde_json::{json, Value};

pub use probe::child_main as probe_main;

#[derive(Debug, Clone)]
pub struct Finding {
    pub rule: String,
    pub location: String,
    pub message: String,
}

impl Finding {
    pub fn new(rule: &str, location: String, message: String) -> Finding {
        Finding { rule: rule.to_string(), location, message }
    }
}

/// Every rule: id, what it checks (and where the standard says so).
pub const RULES: &[(&str, &str)] = &[
    ("archive.zip", "the FMU is a readable ZIP archive (FMI 2.0, 2.3)"),
    ("archive.layout", "modelDescription.xml at the root; relative paths with '/' only (FMI 2.0, 2.3)"),
    ("archive.binary", "binaries/linux64/<modelIdentifier>.so is present (FMI 2.0, 2.3)"),
    ("xml.well-formed", "modelDescription.xml is well-formed XML with root <fmiModelDescription>"),
    ("xml.fmi-version", "fmiVersion=\"2.0\" (FMI 2.0, 2.2.1)"),
    ("xml.schema", "modelDescription.xml is valid by the FMI 2.0 XSD: elements, their order and number, attributes and their types (FMI 2.0, 2.2, fmi2ModelDescription.xsd)"),
    ("xml.required-attributes", "modelName, guid; name, valueReference and one type element per ScalarVariable (FMI 2.0, 2.2.1, 2.2.7)"),
    ("xml.co-simulation", "a <CoSimulation> element with a C-identifier modelIdentifier (FMI 2.0, 4.3.1)"),
    ("xml.unique-names", "variable names are unique (FMI 2.0, 2.2.7)"),
    ("xml.structured-names", "names follow the grammar of variableNamingConvention (FMI 2.0, 2.2.9)"),
    ("xml.causality-variability", "legal causality/variability combination; only Real may be continuous (FMI 2.0, 2.2.7)"),
    ("xml.initial", "initial is one the table allows for the causality/variability (FMI 2.0, 2.2.7)"),
    ("xml.start-values", "start given where required (initial exact/approx, inputs), absent where forbidden (calculated, independent), parseable (FMI 2.0, 2.2.7)"),
    ("xml.derivative", "a derivative attribute references a Real variable (FMI 2.0, 2.2.7)"),
    ("xml.aliases", "variables sharing a value reference have the same variability (FMI 2.0, 2.2.7)"),
    ("xml.units", "units, display units and declared types referenced are defined (FMI 2.0, 2.2.2, 2.2.3)"),
    ("xml.default-experiment", "DefaultExperiment values are finite, stop > start, step > 0 (FMI 2.0, 2.2.5)"),
    ("structure.outputs", "ModelStructure/Outputs lists exactly the causality=output variables, in order (FMI 2.0, 2.2.8)"),
    ("structure.derivatives", "ModelStructure/Derivatives lists exactly the variables with a derivative attribute (FMI 2.0, 2.2.8)"),
    ("structure.initial-unknowns", "ModelStructure/InitialUnknowns is exactly the required set, ascending (FMI 2.0, 2.2.8)"),
    ("structure.indices", "Unknown index attributes reference variables (FMI 2.0, 2.2.8)"),
    ("structure.dependencies", "dependencies reference knowns; dependenciesKind has the same length and legal values (FMI 2.0, 2.2.8)"),
    ("binary.elf", "the linux64 binary is an x86-64 ELF shared library"),
    ("binary.symbols", "the binary exports all 34 fmi2 functions of the Co-Simulation API (FMI 2.0, 2.1, 4.2)"),
    ("binary.glibc", "the newest GLIBC symbol version the binary needs (a finding above --max-glibc)"),
    ("binary.platforms", "each binary of another platform (win64, darwin64, aarch64-linux) is a shared library of its format and architecture exporting the 34 fmi2 functions; a win64 DLL imports only system DLLs and DLLs the FMU carries (FMI 2.0, 2.3)"),
    ("run.platform", "fmi2GetTypesPlatform is \"default\" and fmi2GetVersion \"2.0\" (FMI 2.0, 2.1.4)"),
    ("run.sequence", "instantiate with the declared GUID and resource URI, setup, initialise, step to the stop time, get all outputs each step, terminate, free (FMI 2.0, 4.2.4)"),
    ("run.start-values", "every variable with initial=\"exact\" and every input reads back its declared start in Initialization Mode (Real bit for bit); parameters, constants and inputs also after initialisation (FMI 2.0, 2.2.7, 4.2.4)"),
    ("run.outputs-finite", "every Real/Integer/Boolean output is finite after every step"),
    ("run.repeat-instantiate", "20 instances in turn: instantiate, initialise, step, terminate, free"),
    ("run.two-instances", "unless canBeInstantiatedOnlyOncePerProcess: two instances alive at once, stepped in turn, give identical outputs (FMI 2.0, 2.1.5)"),
    ("run.threads", "unless canBeInstantiatedOnlyOncePerProcess: two instances in two threads at once, inputs driven at two phases, each gives its outputs alone (FMI 2.0, 2.1.5: instances are independent)"),
    ("run.reload", "the binary loaded, run, freed (dlclose) and loaded again in one process: the same outputs, no crash from what the first load left"),
    ("run.reset", "a run, fmi2Terminate, fmi2Reset, the same run: identical outputs (FMI 2.0, 2.1.6)"),
    ("run.resource-uri", "fmuResourceLocation in a folder with spaces (%20), as file:///path and file:/path: instantiate accepts both, the outputs are unchanged (FMI 2.0, 2.1.5)"),
    ("run.strings", "fmi2GetString gives a UTF-8 string for every String variable; a String parameter or input set before initialisation reads back, also after the master reused its buffer (FMI 2.0, 2.1.7)"),
    ("misuse.step-before-init", "fmi2DoStep before initialisation is rejected with fmi2Error, no crash (FMI 2.0, 4.2.4)"),
    ("misuse.wrong-guid", "fmi2Instantiate with a wrong GUID returns NULL (FMI 2.0, 2.1.5)"),
    ("misuse.non-positive-step", "fmi2DoStep with h = 0 and h < 0 is rejected with fmi2Error (FMI 2.0, 4.2.2)"),
    ("misuse.invalid-value-reference", "fmi2GetReal / fmi2SetReal with an undeclared value reference are rejected with fmi2Error"),
    ("misuse.unknown-log-category", "fmi2SetDebugLogging accepts the declared LogCategories and refuses an unknown category with fmi2Error (FMI 2.0, 2.1.5)"),
    ("state.get-set", "with canGetAndSetFMUstate: restoring a state and stepping again gives identical outputs (FMI 2.0, 2.1.8)"),
    ("state.serialize", "with canSerializeFMUstate: the same through serialize / deserialize; a truncated blob is refused (FMI 2.0, 2.1.8)"),
    ("reference.files", "--ref: <Model>_ref.csv, _ref.opt (and _in.csv) are readable (FMI cross-check layout)"),
    ("reference.simulate", "--ref: the FMU runs the reference experiment with the given inputs"),
    ("reference.band", "--ref: every reference signal lies within fmpy's cross-check band (at most 10 % outliers)"),
];

pub struct Options {
    pub fmu: PathBuf,
    pub reference: Option<PathBuf>,
    pub junit: Option<PathBuf>,
    pub json: Option<PathBuf>,
    pub timeout: Duration,
    pub stop_time: Option<f64>,
    pub step_size: Option<f64>,
    pub max_glibc: Option<String>,
    pub keep: bool,
}

// No line continuation before the first line: it would eat its indentation.
pub const USAGE: &str = "  rotorfmu verify <model.fmu> [--ref DIR] [--junit FILE] [--json FILE] [--timeout SECONDS]
           [--stop-time T] [--step-size H] [--max-glibc 2.17] [--keep]
      Regression test of any FMI 2.0 Co-Simulation FMU (docs/VERIFY.md): the archive and
      modelDescription.xml against the FMI 2.0 schema and rules, the 34 fmi2 symbols and GLIBC
      versions of binaries/linux64, then through the C ABI (each probe in a child process, killed
      after SECONDS, default 120): the standard call sequence to the DefaultExperiment stop time,
      start values, misuse probes, FMU state round trips, 20 instances, two threads, reload,
      reset, resource URIs, strings. --ref DIR: compare with cross-check reference data
      (<Model>_ref.csv, _ref.opt, _in.csv) by fmpy's band rule. Prints a summary, writes JUnit
      XML / JSON reports, exits 1 on any finding, 2 on a usage error.";

pub fn parse_options(args: &[String]) -> Result<Options, String> {
    let mut o = Options { fmu: PathBuf::new(), reference: None, junit: None, json: None, timeout: Duration::from_secs(120), stop_time: None, step_size: None, max_glibc: None, keep: false };
    let mut fmu = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = || it.next().cloned().ok_or_else(|| format!("verify: {a} needs a value"));
        let number = |s: String| s.parse::<f64>().ok().filter(|x| x.is_finite() && *x > 0.0).ok_or_else(|| format!("verify: {a} {s}: not a positive number"));
        match a.as_str() {
            "--ref" => o.reference = Some(PathBuf::from(value()?)),
            "--junit" => o.junit = Some(PathBuf::from(value()?)),
            "--json" => o.json = Some(PathBuf::from(value()?)),
            "--timeout" => o.timeout = Duration::from_secs_f64(number(value()?)?),
            "--stop-time" => o.stop_time = Some(number(value()?)?),
            "--step-size" => o.step_size = Some(number(value()?)?),
            "--max-glibc" => o.max_glibc = Some(value()?.trim_start_matches("GLIBC_").to_string()),
            "--keep" => o.keep = true,
            s if s.starts_with('-') => return Err(format!("verify: unknown option '{s}'")),
            s if fmu.is_none() => fmu = Some(PathBuf::from(s)),
            s => return Err(format!("verify: unexpected argument '{s}'")),
        }
    }
    o.fmu = fmu.ok_or("verify: which FMU?")?;
    Ok(o)
}

/// Everything a run found, for the reports.
pub struct Outcome {
    pub fmu: PathBuf,
    pub findings: Vec<Finding>,
    /// Rules that did not run, with the reason.
    pub skipped: Vec<(String, String)>,
    pub info: serde_json::Map<String, Value>,
    /// Seconds spent per rule (probes), for JUnit.
    pub seconds: Vec<(String, f64)>,
    pub total_seconds: f64,
    /// Rules (or rule prefixes) that ran; a rule that ran without findings passed.
    pub ran: Vec<String>,
}

impl Outcome {
    pub fn passed(&self) -> bool {
        self.findings.is_empty()
    }
}

pub fn main(args: &[String]) -> ExitCode {
    let options = match parse_options(args) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("rotorfmu: {e}\nusage:\n{USAGE}");
            return ExitCode::from(2);
        }
    };
    let outcome = verify(&options);
    print!("{}", report::summary(&outcome));
    let mut ok = outcome.passed();
    if let Some(p) = &options.junit {
        if let Err(e) = write_file(p, &report::junit(&outcome)) {
            eprintln!("rotorfmu: {e}");
            ok = false;
        }
    }
    if let Some(p) = &options.json {
        if let Err(e) = write_file(p, &report::json(&outcome)) {
            eprintln!("rotorfmu: {e}");
            ok = false;
        }
    }
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

fn write_file(path: &Path, text: &str) -> Result<(), String> {
    if let Some(d) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(d).map_err(|e| format!("{}: {e}", d.display()))?;
    }
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

struct TempDir(PathBuf, bool);

impl Drop for TempDir {
    fn drop(&mut self) {
        if !self.1 {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

pub fn verify(o: &Options) -> Outcome {
    let started = Instant::now();
    let mut out = Outcome { fmu: o.fmu.clone(), findings: Vec::new(), skipped: Vec::new(), info: Default::default(), seconds: Vec::new(), total_seconds: 0.0, ran: Vec::new() };
    let stamp = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_nanos()).unwrap_or(0);
    let tmp = TempDir(std::env::temp_dir().join(format!("rotorfmu-verify-{}-{stamp}", std::process::id())), o.keep);
    if o.keep {
        out.info.insert("extracted_to".into(), json!(tmp.0.display().to_string()));
    }
    let result = static_and_dynamic(o, &tmp.0, &mut out);
    let reason = result.err().unwrap_or_else(|| "not run".into());
    for (id, _) in RULES {
        let has_findings = out.findings.iter().any(|f| f.rule == *id);
        let accounted = out.skipped.iter().any(|(s, _)| s == id) || out.ran.iter().any(|r| id.starts_with(r));
        if !has_findings && !accounted {
            out.skipped.push((id.to_string(), reason.clone()));
        }
    }
    out.total_seconds = started.elapsed().as_secs_f64();
    out
}

/// Extracts the archive into `dir`; Err(reason) when the checks that follow cannot run.
fn extract(o: &Options, dir: &Path, out: &mut Outcome) -> Result<Vec<String>, String> {
    let file = std::fs::File::open(&o.fmu).map_err(|e| {
        out.findings.push(Finding::new("archive.zip", o.fmu.display().to_string(), format!("cannot open: {e}")));
        "the FMU cannot be read".to_string()
    })?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| {
        out.findings.push(Finding::new("archive.zip", o.fmu.display().to_string(), format!("not a ZIP archive: {e}")));
        "the FMU is not a ZIP archive".to_string()
    })?;
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let mut names = Vec::new();
    for i in 0..zip.len() {
        let mut entry = match zip.by_index(i) {
            Ok(e) => e,
            Err(e) => {
                out.findings.push(Finding::new("archive.zip", format!("entry {i}"), format!("unreadable: {e}")));
                continue;
            }
        };
        let raw = String::from_utf8_lossy(entry.name_raw()).into_owned();
        if raw.contains('\\') {
            out.findings.push(Finding::new("archive.layout", format!("entry '{raw}'"), "the path contains a backslash; ZIP paths use '/' (FMI 2.0, 2.3)".into()));
        }
        let Some(rel) = entry.enclosed_name() else {
            out.findings.push(Finding::new("archive.layout", format!("entry '{raw}'"), "absolute path or '..' component; not extracted".into()));
            continue;
        };
        names.push(raw.clone());
        let path = dir.join(rel);
        if entry.is_dir() {
            let _ = std::fs::create_dir_all(&path);
            continue;
        }
        if let Some(p) = path.parent() {
            let _ = std::fs::create_dir_all(p);
        }
        let mut bytes = Vec::new();
        if let Err(e) = entry.read_to_end(&mut bytes) {
            out.findings.push(Finding::new("archive.zip", format!("entry '{raw}'"), format!("cannot decompress: {e}")));
            continue;
        }
        std::fs::write(&path, bytes).map_err(|e| format!("cannot extract to {}: {e}", path.display()))?;
    }
    Ok(names)
}

fn static_and_dynamic(o: &Options, dir: &Path, out: &mut Outcome) -> Result<(), String> {
    let names = extract(o, dir, out)?;
    out.ran.extend(["archive.zip".to_string(), "archive.layout".to_string()]);
    if !names.iter().any(|n| n == "modelDescription.xml") {
        out.findings.push(Finding::new("archive.layout", "archive root".into(), "no modelDescription.xml at the root of the archive".into()));
        return Err("no modelDescription.xml".into());
    }
    let xml_bytes = std::fs::read(dir.join("modelDescription.xml")).map_err(|e| e.to_string())?;
    let xml = match String::from_utf8(xml_bytes) {
        Ok(s) => s,
        Err(_) => {
            out.findings.push(Finding::new("xml.well-formed", "modelDescription.xml".into(), "not UTF-8 (FMI 2.0, 2.2: UTF-8 encoding)".into()));
            return Err("modelDescription.xml is not UTF-8".into());
        }
    };
    let (md, parse_findings) = model::parse(&xml);
    let broken_xml = !parse_findings.is_empty() && parse_findings.iter().any(|f| f.rule == "xml.well-formed");
    out.findings.extend(parse_findings);
    if broken_xml {
        return Err("modelDescription.xml is not well-formed".into());
    }
    out.findings.extend(schema::check(&xml));
    out.findings.extend(rules::check(&md));
    out.ran.extend(["xml.".to_string(), "structure.".to_string()]);
    out.info.insert("model_name".into(), json!(md.attribute("modelName")));
    out.info.insert("guid".into(), json!(md.guid()));
    out.info.insert("variables".into(), json!(md.variables.len()));
    let Some(id) = md.model_identifier().filter(|s| !s.is_empty()).map(String::from) else {
        return Err("no CoSimulation modelIdentifier".into());
    };
    out.info.insert("model_identifier".into(), json!(id));
    let binary_name = format!("binaries/linux64/{id}.so");
    if !names.iter().any(|n| *n == binary_name) {
        let others: Vec<&String> = names.iter().filter(|n| n.starts_with("binaries/")).collect();
        out.findings.push(Finding::new("archive.binary", binary_name.clone(), format!("missing (binaries in the archive: {others:?})")));
        return Err(format!("no {binary_name}"));
    }
    out.ran.push("archive.binary".into());
    // The binary, statically.
    let so = std::fs::read(dir.join(&binary_name)).map_err(|e| e.to_string())?;
    match elf::read(&so) {
        Err(e) => {
            out.findings.push(Finding::new("binary.elf", binary_name.clone(), e));
            return Err("the binary is not a readable x86-64 ELF file".into());
        }
        Ok(info) => {
            out.ran.push("binary.".into());
            let missing: Vec<&str> = elf::FMI2_FUNCTIONS.iter().copied().filter(|f| !info.exported_functions.iter().any(|e| e == f)).collect();
            if !missing.is_empty() {
                out.findings.push(Finding::new(
                    "binary.symbols",
                    binary_name.clone(),
                    format!("{} of the 34 fmi2 functions are not exported: {}", missing.len(), missing.join(", ")),
                ));
            }
            let newest = info.glibc_versions.last().cloned();
            out.info.insert("glibc_newest".into(), json!(newest));
            out.info.insert("needed_libraries".into(), json!(info.needed_libraries));
            if let (Some(limit), Some(newest)) = (&o.max_glibc, &newest) {
                if elf::version_key(newest) > elf::version_key(&format!("GLIBC_{limit}")) {
                    out.findings.push(Finding::new("binary.glibc", binary_name.clone(), format!("needs {newest}, newer than --max-glibc {limit}")));
                }
            }
        }
    }
    // Binaries of other platforms, statically: they cannot be loaded here.
    let mut others = 0;
    for platform in crate::platforms::PLATFORMS.into_iter().filter(|p| *p != crate::platforms::Platform::Linux64) {
        let name = platform.file_name(&id);
        let folder = format!("binaries/{}/", platform.folder());
        let in_folder: Vec<String> = names.iter().filter_map(|n| n.strip_prefix(folder.as_str())).filter(|n| !n.is_empty()).map(str::to_string).collect();
        if in_folder.is_empty() {
            continue;
        }
        others += 1;
        if !names.iter().any(|n| *n == name) {
            out.findings.push(Finding::new("binary.platforms", folder.clone(), format!("holds {in_folder:?} but not the model's binary {name}")));
            continue;
        }
        let bytes = std::fs::read(dir.join(&name)).map_err(|e| e.to_string())?;
        if let Err(e) = crate::platforms::check_binary(platform, &bytes, &in_folder) {
            out.findings.push(Finding::new("binary.platforms", name.clone(), e));
        }
    }
    if others == 0 {
        out.skipped.push(("binary.platforms".into(), "no binary of another platform".into()));
    }
    // Dynamic checks.
    let de = md.default_experiment.clone().unwrap_or_default();
    let num = |s: &Option<String>| s.as_deref().and_then(|v| v.trim().parse::<f64>().ok()).filter(|x| x.is_finite());
    let start = num(&de.start_time).unwrap_or(0.0);
    let stop = o.stop_time.or(num(&de.stop_time).filter(|&s| s > start)).unwrap_or(start + 1.0);
    let step = o.step_size.or(num(&de.step_size).filter(|&h| h > 0.0)).unwrap_or((stop - start) / 1000.0);
    out.info.insert("experiment".into(), json!({"start": start, "stop": stop, "step": step}));
    let plan = || probe::Plan { start, stop, step, tolerance: None, input_csv: None, result_csv: None };
    // Without a loadable binary or an instance the other probes would all repeat one finding.
    let mut blocked: Option<(&str, bool)> = None;
    for (name, rule) in probe::PROBES {
        if let Some((why, allows_wrong_guid)) = blocked {
            if !(allows_wrong_guid && *name == "wrong-guid") {
                out.skipped.push((rule.to_string(), why.to_string()));
                continue;
            }
        }
        let outcome = probe::run(name, rule, dir, &plan(), o.timeout);
        if *name == "simulate" {
            if outcome.findings.iter().any(|f| f.message.starts_with("cannot load ")) {
                blocked = Some(("the binary cannot be loaded (run.sequence)", false));
            } else if outcome.findings.iter().any(|f| f.location == "fmi2Instantiate") {
                blocked = Some(("fmi2Instantiate failed in run.sequence", true));
            }
        }
        out.seconds.push((rule.to_string(), outcome.seconds));
        out.ran.push(rule.to_string());
        if *name == "simulate" {
            out.ran.extend(["run.platform".to_string(), "run.outputs-finite".to_string()]);
        }
        if let Some(reason) = outcome.info.get("skipped").and_then(Value::as_str) {
            out.skipped.push((rule.to_string(), reason.to_string()));
        }
        if !outcome.info.is_null() && outcome.info.as_object().is_some_and(|m| !m.is_empty()) {
            out.info.insert(format!("probe.{name}"), outcome.info);
        }
        out.findings.extend(outcome.findings);
    }
    // Reference comparison.
    match &o.reference {
        None => {
            for r in ["reference.files", "reference.simulate", "reference.band"] {
                out.skipped.push((r.into(), "no --ref given".into()));
            }
        }
        Some(ref_dir) => {
            out.ran.push("reference.files".into());
            compare_with_reference(ref_dir, &id, o, dir, out)
        }
    }
    Ok(())
}

fn compare_with_reference(ref_dir: &Path, id: &str, o: &Options, dir: &Path, out: &mut Outcome) {
    let stem = o.fmu.file_stem().and_then(|s| s.to_str()).unwrap_or("");
    let skip_rest = |out: &mut Outcome, from: &[&str], why: &str| {
        for r in from {
            out.skipped.push((r.to_string(), why.to_string()));
        }
    };
    let files = match reference::find(ref_dir, &[id, stem]) {
        Ok(f) => f,
        Err(e) => {
            out.findings.push(Finding::new("reference.files", ref_dir.display().to_string(), e));
            return skip_rest(out, &["reference.simulate", "reference.band"], "no reference files");
        }
    };
    let loaded = reference::read_opt(&files.options).and_then(|opt| Ok((opt, reference::read_csv(&files.reference)?)));
    let (opt, table) = match loaded {
        Ok(x) => x,
        Err(e) => {
            out.findings.push(Finding::new("reference.files", files.model.clone(), e));
            return skip_rest(out, &["reference.simulate", "reference.band"], "reference files unreadable");
        }
    };
    let result_csv = dir.join("reference-result.csv");
    let plan = probe::Plan { start: opt.start, stop: opt.stop, step: opt.step, tolerance: opt.rel_tol, input_csv: files.input.clone(), result_csv: Some(result_csv.clone()) };
    let outcome = probe::run("reference", "reference.simulate", dir, &plan, o.timeout);
    out.seconds.push(("reference.simulate".into(), outcome.seconds));
    out.ran.extend(["reference.simulate".to_string(), "reference.band".to_string()]);
    let failed = !outcome.findings.is_empty();
    out.findings.extend(outcome.findings);
    if failed {
        return skip_rest(out, &["reference.band"], "the reference run failed");
    }
    let result = match reference::read_csv(&result_csv) {
        Ok(r) => r,
        Err(e) => {
            out.findings.push(Finding::new("reference.simulate", "result".into(), e));
            return;
        }
    };
    let loc = format!("{}_ref.csv", files.model);
    match reference::validate_result(&result, &table, opt.start, opt.stop) {
        Err(problem) => out.findings.push(Finding::new("reference.band", loc, problem)),
        Ok(checks) => {
            let worst = checks.iter().max_by(|a, b| a.outlier_fraction().total_cmp(&b.outlier_fraction()).then(a.max_deviation.0.total_cmp(&b.max_deviation.0)));
            if let Some(w) = worst {
                out.info.insert(
                    "reference".into(),
                    json!({"model": files.model, "signals": checks.len(), "worst_signal": w.name, "outlier_fraction": w.outlier_fraction(),
                           "max_deviation": w.max_deviation.0, "max_deviation_time": w.max_deviation.1,
                           "per_signal": checks.iter().map(|c| json!({"name": c.name, "outliers": c.outliers, "samples": c.samples,
                               "max_deviation": c.max_deviation.0})).collect::<Vec<_>>()}),
                );
            }
            for c in checks.iter().filter(|c| c.outlier_fraction() > 0.1) {
                let (outside, t) = c.worst.unwrap_or((0.0, 0.0));
                out.findings.push(Finding::new(
                    "reference.band",
                    format!("{loc}: signal '{}'", c.name),
                    format!(
                        "{} of {} samples ({:.1} %) outside the band (more than 10 %); worst at t = {t}: {outside:.6e} outside the band, largest deviation from the reference {:.6e} at t = {}",
                        c.outliers,
                        c.samples,
                        100.0 * c.outlier_fraction(),
                        c.max_deviation.0,
                        c.max_deviation.1
                    ),
                ));
            }
        }
    }
}
