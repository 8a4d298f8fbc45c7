//! An unpacked FMU loaded through its C ABI (one `Library` per FMU file) and its instances.
//! Every call's status is checked: fmi2Error / fmi2Fatal (and fmi2Discard from a step, which a
//! fixed-step master cannot honour) become an error naming the instance, time and function.

use std::cell::Cell;
use std::collections::HashMap;
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::rc::Rc;

use fmi2_export::master::{Callbacks, Component};

use crate::verify::model::{self, VarType};

use fmi2_export::master::{status_name, CO_SIMULATION, FATAL, OK, WARNING};

macro_rules! api {
    ($($name:ident : $ty:ty),* $(,)?) => {
        /// The 34 functions, each as the binary exports it (None: missing).
        #[allow(non_snake_case, dead_code)]
        struct Api { $($name: Option<$ty>),* }
        impl Api {
            fn load(lib: &libloading::Library) -> Api {
                // SAFETY: the FMI 2.0 header gives these signatures.
                Api { $($name: unsafe { lib.get::<$ty>(concat!(stringify!($name), "\0").as_bytes()) }.ok().map(|s| *s)),* }
            }
        }
    };
}
fmi2_export::with_fmi2_functions!(api);

type Simple = unsafe extern "C" fn(Component) -> c_int;
type GetReal = unsafe extern "C" fn(Component, *const c_uint, usize, *mut f64) -> c_int;
type SetReal = unsafe extern "C" fn(Component, *const c_uint, usize, *const f64) -> c_int;
type GetInt = unsafe extern "C" fn(Component, *const c_uint, usize, *mut c_int) -> c_int;
type SetInt = unsafe extern "C" fn(Component, *const c_uint, usize, *const c_int) -> c_int;

/// What the master needs of a variable.
#[derive(Debug, Clone, Copy)]
pub struct VariableInfo<'a> {
    pub vr: u32,
    pub var_type: VarType,
    pub causality: &'a str,
    pub variability: &'a str,
}

struct Variable {
    vr: u32,
    var_type: VarType,
    causality: String,
    variability: String,
}

/// One FMU file: its unpacked folder, its variables and the functions of its binary.
pub struct Library {
    guid: CString,
    resources_uri: CString,
    variables: HashMap<String, Variable>,
    instantiate: unsafe extern "C" fn(*const c_char, c_int, *const c_char, *const c_char, *const Callbacks, c_int, c_int) -> Component,
    free_instance: unsafe extern "C" fn(Component),
    setup_experiment: unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> c_int,
    enter_initialization_mode: Simple,
    exit_initialization_mode: Simple,
    terminate: Simple,
    get_real: GetReal,
    set_real: SetReal,
    get_integer: GetInt,
    set_integer: SetInt,
    get_boolean: GetInt,
    set_boolean: SetInt,
    do_step: unsafe extern "C" fn(Component, f64, f64, c_int) -> c_int,
    // Last: unloaded after everything above that points into it.
    _lib: libloading::Library,
}

impl Library {
    /// Reads `dir/modelDescription.xml` and loads `binaries/linux64/<modelIdentifier>.so`.
    pub fn load(dir: &Path) -> Result<Library, String> {
        let xml = std::fs::read_to_string(dir.join("modelDescription.xml")).map_err(|e| format!("modelDescription.xml: {e}"))?;
        let (md, findings) = model::parse(&xml);
        if let Some(f) = findings.iter().find(|f| f.rule == "xml.well-formed") {
            return Err(format!("modelDescription.xml: {}: {}", f.location, f.message));
        }
        let co_simulation = md.co_simulation.as_ref().ok_or("modelDescription.xml: not a Co-Simulation FMU (no <CoSimulation>)")?;
        let identifier = co_simulation.model_identifier.clone().ok_or("modelDescription.xml: <CoSimulation> without modelIdentifier")?;
        let guid = md.guid().ok_or("modelDescription.xml: no guid")?.to_string();
        let mut variables = HashMap::new();
        for v in &md.variables {
            if let (Some(vr), Some(var_type)) = (v.value_reference, v.var_type) {
                variables.insert(v.name.clone(), Variable { vr, var_type, causality: v.causality.clone(), variability: v.variability.clone() });
            }
        }
        let so: PathBuf = dir.join("binaries").join("linux64").join(format!("{identifier}.so"));
        // SAFETY: loading the FMU runs its initialisers, as every master does.
        let lib = unsafe { libloading::Library::new(&so) }.map_err(|e| {
            let why = std::error::Error::source(&e).map(|s| format!(": {s}")).unwrap_or_default();
            format!("cannot load binaries/linux64/{identifier}.so: {e}{why}")
        })?;
        let api = Api::load(&lib);
        macro_rules! need {
            ($f:ident) => {
                api.$f.ok_or_else(|| format!("binaries/linux64/{identifier}.so does not export {}", stringify!($f)))?
            };
        }
        let resources = std::fs::canonicalize(dir.join("resources")).unwrap_or_else(|_| dir.join("resources"));
        Ok(Library {
            guid: CString::new(guid).map_err(|_| "guid contains NUL")?,
            resources_uri: CString::new(format!("file://{}", resources.display())).map_err(|_| "path contains NUL")?,
            variables,
            instantiate: need!(fmi2Instantiate),
            free_instance: need!(fmi2FreeInstance),
            setup_experiment: need!(fmi2SetupExperiment),
            enter_initialization_mode: need!(fmi2EnterInitializationMode),
            exit_initialization_mode: need!(fmi2ExitInitializationMode),
            terminate: need!(fmi2Terminate),
            get_real: need!(fmi2GetReal),
            set_real: need!(fmi2SetReal),
            get_integer: need!(fmi2GetInteger),
            set_integer: need!(fmi2SetInteger),
            get_boolean: need!(fmi2GetBoolean),
            set_boolean: need!(fmi2SetBoolean),
            do_step: need!(fmi2DoStep),
            _lib: lib,
        })
    }

    pub fn variable(&self, name: &str) -> Option<VariableInfo<'_>> {
        self.variables.get(name).map(|v| VariableInfo { vr: v.vr, var_type: v.var_type, causality: &v.causality, variability: &v.variability })
    }
}

/// The logger's componentEnvironment: whose messages these are.
struct LogContext {
    instance: String,
}

/// Non-variadic stand-in for the variadic fmi2CallbackLogger (on x86-64 System V the fixed
/// arguments of a variadic call are in the same registers). The message is a printf format;
/// the project's FMUs pass no arguments and escape '%' as "%%", which is undone here. Never
/// unwinds into the FMU.
unsafe extern "C" fn logger(env: *mut c_void, _name: *const c_char, status: c_int, category: *const c_char, message: *const c_char) {
    let _ = std::panic::catch_unwind(|| {
        let text = |p: *const c_char| if p.is_null() { String::new() } else { CStr::from_ptr(p).to_string_lossy().into_owned() };
        let instance = if env.is_null() { "?".to_string() } else { (*(env as *const LogContext)).instance.clone() };
        let _ = writeln!(std::io::stderr(), "rotorfmu: [{instance}] {} {}: {}", status_name(status), text(category), text(message).replace("%%", "%"));
    });
}

/// One instantiated component.
pub struct Instance {
    component: Component,
    name: String,
    /// After fmi2Fatal the instance must not be called again, not even to be freed.
    fatal: Cell<bool>,
    _callbacks: Box<Callbacks>,
    _log_context: Box<LogContext>,
    pub library: Rc<Library>,
}

impl Instance {
    pub fn instantiate(library: Rc<Library>, name: &str) -> Result<Instance, String> {
        let log_context = Box::new(LogContext { instance: name.to_string() });
        let callbacks = Box::new(Callbacks {
            logger: logger as *const c_void,
            allocate: calloc as *const c_void,
            free: free as *const c_void,
            step_finished: std::ptr::null(),
            env: &*log_context as *const LogContext as *mut c_void,
        });
        let c_name = CString::new(name).map_err(|_| format!("instance name '{name}' contains NUL"))?;
        // SAFETY: the strings and callbacks outlive the instance (kept in the struct).
        let component = unsafe { (library.instantiate)(c_name.as_ptr(), CO_SIMULATION, library.guid.as_ptr(), library.resources_uri.as_ptr(), &*callbacks, 0, 0) };
        if component.is_null() {
            return Err(format!("instance '{name}': fmi2Instantiate failed (returned NULL; see the FMU's messages above)"));
        }
        Ok(Instance { component, name: name.to_string(), fatal: Cell::new(false), _callbacks: callbacks, _log_context: log_context, library })
    }

    fn check(&self, status: c_int, function: &str, time: f64) -> Result<(), String> {
        match status {
            OK | WARNING => Ok(()),
            s => {
                if s == FATAL {
                    self.fatal.set(true);
                }
                Err(format!("instance '{}': {function} at t = {time} s returned {}", self.name, status_name(s)))
            }
        }
    }

    pub fn setup_experiment(&self, start: f64) -> Result<(), String> {
        // As libcosim: no tolerance, no stop time (the run may be extended by the caller).
        let s = unsafe { (self.library.setup_experiment)(self.component, 0, 0.0, start, 0, 0.0) };
        self.check(s, "fmi2SetupExperiment", start)
    }

    pub fn enter_initialization_mode(&self, time: f64) -> Result<(), String> {
        let s = unsafe { (self.library.enter_initialization_mode)(self.component) };
        self.check(s, "fmi2EnterInitializationMode", time)
    }

    pub fn exit_initialization_mode(&self, time: f64) -> Result<(), String> {
        let s = unsafe { (self.library.exit_initialization_mode)(self.component) };
        self.check(s, "fmi2ExitInitializationMode", time)
    }

    pub fn terminate(&self, time: f64) -> Result<(), String> {
        let s = unsafe { (self.library.terminate)(self.component) };
        self.check(s, "fmi2Terminate", time)
    }

    pub fn do_step(&self, time: f64, step: f64) -> Result<(), String> {
        let s = unsafe { (self.library.do_step)(self.component, time, step, 1) };
        self.check(s, "fmi2DoStep", time)
    }

    // SAFETY of the get/set calls below: the pointers and lengths come from slices of equal
    // length (checked), as the FMI signatures require.
    pub fn get_real(&self, vrs: &[u32], values: &mut [f64], time: f64) -> Result<(), String> {
        if vrs.is_empty() {
            return Ok(());
        }
        assert_eq!(vrs.len(), values.len());
        let s = unsafe { (self.library.get_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        self.check(s, "fmi2GetReal", time)
    }

    pub fn set_real(&self, vrs: &[u32], values: &[f64], time: f64) -> Result<(), String> {
        if vrs.is_empty() {
            return Ok(());
        }
        assert_eq!(vrs.len(), values.len());
        let s = unsafe { (self.library.set_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        self.check(s, "fmi2SetReal", time)
    }

    pub fn get_integer(&self, vrs: &[u32], values: &mut [i32], time: f64) -> Result<(), String> {
        if vrs.is_empty() {
            return Ok(());
        }
        assert_eq!(vrs.len(), values.len());
        let s = unsafe { (self.library.get_integer)(self.component, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        self.check(s, "fmi2GetInteger", time)
    }

    pub fn set_integer(&self, vrs: &[u32], values: &[i32], time: f64) -> Result<(), String> {
        if vrs.is_empty() {
            return Ok(());
        }
        assert_eq!(vrs.len(), values.len());
        let s = unsafe { (self.library.set_integer)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        self.check(s, "fmi2SetInteger", time)
    }

    pub fn get_boolean(&self, vrs: &[u32], values: &mut [i32], time: f64) -> Result<(), String> {
        if vrs.is_empty() {
            return Ok(());
        }
        assert_eq!(vrs.len(), values.len());
        let s = unsafe { (self.library.get_boolean)(self.component, vrs.as_ptr(), vrs.len(), values.as_mut_ptr()) };
        self.check(s, "fmi2GetBoolean", time)
    }

    pub fn set_boolean(&self, vrs: &[u32], values: &[i32], time: f64) -> Result<(), String> {
        if vrs.is_empty() {
            return Ok(());
        }
        assert_eq!(vrs.len(), values.len());
        let s = unsafe { (self.library.set_boolean)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        self.check(s, "fmi2SetBoolean", time)
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if !self.fatal.get() {
            // SAFETY: the instance came from this library's fmi2Instantiate and is freed once.
            unsafe { (self.library.free_instance)(self.component) }
        }
    }
}

extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}
