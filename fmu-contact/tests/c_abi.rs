//! Drives the built `contact` shared library through its real C ABI (libloading), as a master would.
//!
//! The library is `$CONTACT_FMU_SO` when set (scripts/test points it at the binary packed into
//! target/fmu/contact.fmu), else the debug build `target/debug/libfmu_contact.so`.
//! The reference for the physics is the `rotorsim` library called directly with the same inputs.

use rotorsim::contact::{Contact, ContactParameters};
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::path::PathBuf;
use std::sync::Mutex;

type Component = *mut c_void;
type State = *mut c_void;
const OK: c_int = 0;
const ERROR: c_int = 3;

/// What the logger callback received; reached through componentEnvironment.
#[derive(Default)]
struct Sink {
    messages: Mutex<Vec<(c_int, String, String)>>,
}

impl Sink {
    fn count(&self) -> usize {
        self.messages.lock().unwrap().len()
    }
    fn last(&self) -> String {
        self.messages.lock().unwrap().last().map(|m| m.2.clone()).unwrap_or_default()
    }
}

/// Non-variadic stand-in for the variadic fmi2CallbackLogger. The FMU passes no variadic
/// arguments, and on x86-64 System V a non-variadic callee is ABI-compatible with such a call.
unsafe extern "C" fn logger(env: *mut c_void, _name: *const c_char, status: c_int, category: *const c_char, message: *const c_char) {
    let sink = &*(env as *const Sink);
    let category = CStr::from_ptr(category).to_string_lossy().into_owned();
    // Kept raw: the FMU escapes '%' as "%%" for printf-style masters.
    let message = CStr::from_ptr(message).to_string_lossy().into_owned();
    sink.messages.lock().unwrap().push((status, category, message));
}

#[repr(C)]
struct Callbacks {
    logger: *const c_void,
    allocate: *const c_void,
    free: *const c_void,
    step_finished: *const c_void,
    env: *mut c_void,
}

/// Callbacks whose logger writes into `sink` (passed as componentEnvironment).
fn callbacks_logging_to(sink: &Sink) -> Callbacks {
    Callbacks {
        logger: logger as *const c_void,
        allocate: std::ptr::null(),
        free: std::ptr::null(),
        step_finished: std::ptr::null(),
        env: sink as *const Sink as *mut c_void,
    }
}

macro_rules! api {
    ($($name:ident : $ty:ty),* $(,)?) => {
        // Every field is loaded so a missing symbol fails the load; not every test calls each one.
        #[allow(non_snake_case, dead_code)]
        struct Api { _lib: libloading::Library, $($name: $ty),* }
        impl Api {
            #[allow(non_snake_case)]
            fn load(path: &PathBuf) -> Api {
                unsafe {
                    let lib = libloading::Library::new(path).unwrap_or_else(|e| panic!("load {}: {e}", path.display()));
                    $(let $name: $ty = *lib.get::<$ty>(concat!(stringify!($name), "\0").as_bytes())
                        .unwrap_or_else(|e| panic!("symbol {} missing: {e}", stringify!($name)));)*
                    Api { _lib: lib, $($name),* }
                }
            }
        }
    };
}

api! {
    fmi2GetTypesPlatform: unsafe extern "C" fn() -> *const c_char,
    fmi2GetVersion: unsafe extern "C" fn() -> *const c_char,
    fmi2SetDebugLogging: unsafe extern "C" fn(Component, c_int, usize, *const *const c_char) -> c_int,
    fmi2Instantiate: unsafe extern "C" fn(*const c_char, c_int, *const c_char, *const c_char, *const Callbacks, c_int, c_int) -> Component,
    fmi2FreeInstance: unsafe extern "C" fn(Component),
    fmi2SetupExperiment: unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> c_int,
    fmi2EnterInitializationMode: unsafe extern "C" fn(Component) -> c_int,
    fmi2ExitInitializationMode: unsafe extern "C" fn(Component) -> c_int,
    fmi2Terminate: unsafe extern "C" fn(Component) -> c_int,
    fmi2Reset: unsafe extern "C" fn(Component) -> c_int,
    fmi2GetReal: unsafe extern "C" fn(Component, *const c_uint, usize, *mut f64) -> c_int,
    fmi2GetInteger: unsafe extern "C" fn(Component, *const c_uint, usize, *mut c_int) -> c_int,
    fmi2GetBoolean: unsafe extern "C" fn(Component, *const c_uint, usize, *mut c_int) -> c_int,
    fmi2GetString: unsafe extern "C" fn(Component, *const c_uint, usize, *mut *const c_char) -> c_int,
    fmi2SetReal: unsafe extern "C" fn(Component, *const c_uint, usize, *const f64) -> c_int,
    fmi2SetInteger: unsafe extern "C" fn(Component, *const c_uint, usize, *const c_int) -> c_int,
    fmi2SetBoolean: unsafe extern "C" fn(Component, *const c_uint, usize, *const c_int) -> c_int,
    fmi2SetString: unsafe extern "C" fn(Component, *const c_uint, usize, *const *const c_char) -> c_int,
    fmi2GetFMUstate: unsafe extern "C" fn(Component, *mut State) -> c_int,
    fmi2SetFMUstate: unsafe extern "C" fn(Component, State) -> c_int,
    fmi2FreeFMUstate: unsafe extern "C" fn(Component, *mut State) -> c_int,
    fmi2SerializedFMUstateSize: unsafe extern "C" fn(Component, State, *mut usize) -> c_int,
    fmi2SerializeFMUstate: unsafe extern "C" fn(Component, State, *mut c_char, usize) -> c_int,
    fmi2DeSerializeFMUstate: unsafe extern "C" fn(Component, *const c_char, usize, *mut State) -> c_int,
    fmi2GetDirectionalDerivative: unsafe extern "C" fn(Component, *const c_uint, usize, *const c_uint, usize, *const f64, *mut f64) -> c_int,
    fmi2SetRealInputDerivatives: unsafe extern "C" fn(Component, *const c_uint, usize, *const c_int, *const f64) -> c_int,
    fmi2GetRealOutputDerivatives: unsafe extern "C" fn(Component, *const c_uint, usize, *const c_int, *mut f64) -> c_int,
    fmi2DoStep: unsafe extern "C" fn(Component, f64, f64, c_int) -> c_int,
    fmi2CancelStep: unsafe extern "C" fn(Component) -> c_int,
    fmi2GetStatus: unsafe extern "C" fn(Component, c_int, *mut c_int) -> c_int,
    fmi2GetRealStatus: unsafe extern "C" fn(Component, c_int, *mut f64) -> c_int,
    fmi2GetIntegerStatus: unsafe extern "C" fn(Component, c_int, *mut c_int) -> c_int,
    fmi2GetBooleanStatus: unsafe extern "C" fn(Component, c_int, *mut c_int) -> c_int,
    fmi2GetStringStatus: unsafe extern "C" fn(Component, c_int, *mut *const c_char) -> c_int,
    rotorfmu_describe: unsafe extern "C" fn(*const c_char, c_int, *mut *mut c_char) -> c_int,
    rotorfmu_free_string: unsafe extern "C" fn(*mut c_char),
}

fn library_path() -> PathBuf {
    if let Ok(p) = std::env::var("CONTACT_FMU_SO") {
        return PathBuf::from(p);
    }
    fmu_beside_test_executable()
}

struct Fmu {
    api: Api,
    guid: CString,
    xml: String,
}

impl Fmu {
    fn load() -> Fmu {
        let api = Api::load(&library_path());
        let xml = describe(&api, None).expect("default description");
        let guid = CString::new(guid_of(&xml)).unwrap();
        Fmu { api, guid, xml }
    }

    /// Value reference of a variable, read from the XML the binary produced.
    fn vr(&self, name: &str) -> c_uint {
        let key = format!("name=\"{name}\" valueReference=\"");
        let at = self.xml.find(&key).unwrap_or_else(|| panic!("no variable {name}")) + key.len();
        self.xml[at..at + self.xml[at..].find('"').unwrap()].parse().unwrap()
    }
}

fn describe(api: &Api, text: Option<&str>) -> Result<String, String> {
    let text = text.map(|t| CString::new(t).unwrap());
    let mut out: *mut c_char = std::ptr::null_mut();
    unsafe {
        let code = (api.rotorfmu_describe)(text.as_ref().map_or(std::ptr::null(), |t| t.as_ptr()), 0, &mut out);
        let s = CStr::from_ptr(out).to_string_lossy().into_owned();
        (api.rotorfmu_free_string)(out);
        if code == 0 {
            Ok(s)
        } else {
            Err(s)
        }
    }
}

fn guid_of(xml: &str) -> String {
    let at = xml.find("guid=\"").unwrap() + 6;
    xml[at..at + xml[at..].find('"').unwrap()].to_string()
}

/// One instance with its own log sink; freed on drop.
struct Instance<'a> {
    fmu: &'a Fmu,
    c: Component,
    sink: Box<Sink>,
    _callbacks: Box<Callbacks>,
}

impl<'a> Instance<'a> {
    fn new(fmu: &'a Fmu) -> Instance<'a> {
        Self::with(fmu, &fmu.guid, None).expect("instantiate")
    }

    fn with(fmu: &'a Fmu, guid: &CStr, resources: Option<&str>) -> Option<Instance<'a>> {
        let sink = Box::new(Sink::default());
        let callbacks = Box::new(callbacks_logging_to(&*sink));
        let name = CString::new("contact1").unwrap();
        let resources = resources.map(|r| CString::new(r).unwrap());
        let c = unsafe {
            (fmu.api.fmi2Instantiate)(
                name.as_ptr(),
                1,
                guid.as_ptr(),
                resources.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
                &*callbacks,
                0,
                0,
            )
        };
        if c.is_null() {
            assert!(sink.count() > 0, "a refused instantiation must say why");
            return None;
        }
        Some(Instance { fmu, c, sink, _callbacks: callbacks })
    }

    fn api(&self) -> &Api {
        &self.fmu.api
    }

    fn set(&self, name: &str, value: f64) -> c_int {
        let vr = self.fmu.vr(name);
        unsafe { (self.api().fmi2SetReal)(self.c, &vr, 1, &value) }
    }

    fn get(&self, name: &str) -> f64 {
        let vr = self.fmu.vr(name);
        let mut v = f64::NAN;
        assert_eq!(unsafe { (self.api().fmi2GetReal)(self.c, &vr, 1, &mut v) }, OK, "get {name}: {}", self.sink.last());
        v
    }

    fn init(&self) {
        unsafe {
            assert_eq!((self.api().fmi2SetupExperiment)(self.c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!((self.api().fmi2EnterInitializationMode)(self.c), OK);
            assert_eq!((self.api().fmi2ExitInitializationMode)(self.c), OK, "{}", self.sink.last());
        }
    }

    fn step(&self, t: f64, h: f64) -> c_int {
        unsafe { (self.api().fmi2DoStep)(self.c, t, h, 1) }
    }

    /// `call` is refused with `expected` and logs a new message.
    fn refused(&self, expected: c_int, what: &str, call: impl FnOnce() -> c_int) {
        let before = self.sink.count();
        assert_eq!(call(), expected, "{what}");
        assert!(self.sink.count() > before, "{what}: no log message");
    }

    fn get_bool(&self, name: &str) -> bool {
        let vr = self.fmu.vr(name);
        let mut v: c_int = -1;
        assert_eq!(unsafe { (self.api().fmi2GetBoolean)(self.c, &vr, 1, &mut v) }, OK, "get {name}: {}", self.sink.last());
        assert!(v == 0 || v == 1);
        v == 1
    }

    fn set_inputs(&self, u: [f64; 5]) {
        for (name, value) in INPUTS.iter().zip(u) {
            assert_eq!(self.set(name, value), OK, "set {name}: {}", self.sink.last());
        }
    }

    fn outputs(&self) -> ([f64; 3], bool) {
        ([self.get("Fz"), self.get("Fy"), self.get("Fr")], self.get_bool("in_contact"))
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        unsafe { (self.fmu.api.fmi2FreeInstance)(self.c) }
    }
}

fn fmu_beside_test_executable() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let path = exe.parent().unwrap().join("libfmu_contact.so");
    assert!(path.exists(), "{} not built: run `cargo test --workspace` or set CONTACT_FMU_SO", path.display());
    path
}

const INPUTS: [&str; 5] = ["rz", "ry", "vz", "vy", "Omega"];

/// Inputs of a test run at step n: an orbit whose radius crosses the 0.825 mm clearance, forward
/// and backward whirl, spin reversing.
fn inputs(n: usize) -> [f64; 5] {
    let t = n as f64 * 1e-5;
    let radius = 0.825e-3 + 30e-6 * (900.0 * t).sin();
    let angle = 150.0 * t;
    let whirl = 0.2 * (40.0 * t).cos();
    [radius * angle.cos(), radius * angle.sin(), -whirl * angle.sin(), whirl * angle.cos(), 200.0 * (30.0 * t).cos()]
}

#[test]
fn exports_all_34_functions_and_reports_version() {
    let fmu = Fmu::load();
    unsafe {
        assert_eq!(CStr::from_ptr((fmu.api.fmi2GetVersion)()).to_str().unwrap(), "2.0");
        assert_eq!(CStr::from_ptr((fmu.api.fmi2GetTypesPlatform)()).to_str().unwrap(), "default");
    }
}

/// The FMU's outputs equal the library's own result for the same inputs, bit for bit (the
/// binary is an optimised LTO build, the reference a test build; IEEE arithmetic gives the same
/// bits), after each step and, through the direct feedthrough, right after the inputs are set.
#[test]
fn outputs_match_the_library_and_follow_the_inputs_at_once() {
    let fmu = Fmu::load();
    let inst = Instance::new(&fmu);
    inst.init();
    let contact = Contact::new(ContactParameters::rig_nde()).unwrap();
    let mut in_contact = 0;
    for n in 0..3000 {
        let u = inputs(n);
        inst.set_inputs(u);
        let reference = contact.force([u[0], u[1]], [u[2], u[3]], u[4]).unwrap();
        let expected = ([reference.on_rotor[0], reference.on_rotor[1], reference.radial], reference.in_contact);
        assert_eq!(inst.outputs(), expected, "after set, step {n}");
        assert_eq!(inst.step(n as f64 * 1e-5, 1e-5), OK, "{}", inst.sink.last());
        assert_eq!(inst.outputs(), expected, "after step {n}");
        in_contact += reference.in_contact as usize;
    }
    assert!(in_contact > 500 && in_contact < 2500, "the run crosses the clearance: {in_contact} of 3000 in contact");
    let alpha_c = inst.get("alpha_c");
    assert_eq!(alpha_c, contact.parameters().alpha_c);
}

/// NaN or infinite inputs never reach the outputs: the set is refused with fmi2Error and a log
/// message, and the outputs keep their last values.
#[test]
fn non_finite_inputs_are_refused_and_the_outputs_stay_finite() {
    let fmu = Fmu::load();
    let inst = Instance::new(&fmu);
    inst.init();
    inst.set_inputs([0.9e-3, 0.0, 0.01, 0.0, 100.0]);
    let before = inst.outputs();
    assert!(before.1 && before.0[2] > 0.0);
    for (name, bad) in [("rz", f64::NAN), ("vy", f64::INFINITY), ("Omega", f64::NEG_INFINITY)] {
        inst.refused(ERROR, &format!("{name} = {bad}"), || inst.set(name, bad));
        assert!(inst.sink.last().contains(name), "{}", inst.sink.last());
        assert_eq!(inst.outputs(), before);
    }
    assert_eq!(inst.step(0.0, 1e-5), OK);
    assert_eq!(inst.outputs(), before);
}

#[test]
fn invalid_parameters_are_refused_with_a_message() {
    let fmu = Fmu::load();
    let inst = Instance::new(&fmu);
    inst.refused(ERROR, "negative clearance", || inst.set("clearance", -1e-3));
    assert!(inst.sink.last().contains("clearance"), "{}", inst.sink.last());
    inst.refused(ERROR, "nu = 0.5", || inst.set("nu", 0.5));
    let law = fmu.vr("law");
    inst.refused(ERROR, "law = 7", || unsafe { (inst.api().fmi2SetInteger)(inst.c, &law, 1, &7) });
    // A valid value before initialization is accepted and used.
    assert_eq!(unsafe { (inst.api().fmi2SetInteger)(inst.c, &law, 1, &2) }, OK);
    assert_eq!(inst.set("k_c", 2e9), OK);
    inst.init();
    inst.set_inputs([0.0, -0.835e-3, 0.0, 0.0, 0.0]);
    let (f, in_contact) = inst.outputs();
    assert!(in_contact);
    assert!((f[2] - 2e9 * 10e-6).abs() < 1e-6 * f[2], "linear law: F_r = k_c u = {}", f[2]);
    assert!((f[1] - f[2]).abs() < 1e-9 * f[2] && f[0].abs() < 1e-9 * f[2], "pushed back towards the centre, along +y: {f:?}");
}

#[test]
fn fmu_state_round_trip_restores_the_outputs() {
    let fmu = Fmu::load();
    let inst = Instance::new(&fmu);
    inst.init();
    inst.set_inputs(inputs(10));
    let saved_outputs = inst.outputs();
    let api = inst.api();
    unsafe {
        let mut state: State = std::ptr::null_mut();
        assert_eq!((api.fmi2GetFMUstate)(inst.c, &mut state), OK);
        let mut size = 0usize;
        assert_eq!((api.fmi2SerializedFMUstateSize)(inst.c, state, &mut size), OK);
        let mut bytes = vec![0 as c_char; size];
        assert_eq!((api.fmi2SerializeFMUstate)(inst.c, state, bytes.as_mut_ptr(), size), OK);
        inst.set_inputs(inputs(500));
        assert_eq!(inst.step(0.0, 1e-5), OK);
        assert_ne!(inst.outputs(), saved_outputs);
        let mut restored: State = std::ptr::null_mut();
        assert_eq!((api.fmi2DeSerializeFMUstate)(inst.c, bytes.as_ptr(), size, &mut restored), OK);
        assert_eq!((api.fmi2SetFMUstate)(inst.c, restored), OK, "{}", inst.sink.last());
        assert_eq!(inst.outputs(), saved_outputs);
        assert_eq!((api.fmi2FreeFMUstate)(inst.c, &mut state), OK);
        assert_eq!((api.fmi2FreeFMUstate)(inst.c, &mut restored), OK);
    }
}

/// The disk-system description file, passed as the FMU's resources, sets the 0.8 mm clearance.
#[test]
fn the_disk_description_file_is_read_from_the_resources() {
    let fmu = Fmu::load();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let text = std::fs::read_to_string(root.join("configs/contact-disk.toml")).unwrap();
    let xml = describe(&fmu.api, Some(&text)).unwrap();
    let dir = std::env::temp_dir().join(format!("contact-disk-{}", std::process::id())).join("resources");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("description.toml"), &text).unwrap();
    let guid = CString::new(guid_of(&xml)).unwrap();
    let inst = Instance::with(&fmu, &guid, Some(&format!("file://{}", dir.display()))).expect("instantiate with the disk description");
    inst.init();
    assert_eq!(inst.get("clearance"), 0.8e-3);
    inst.set_inputs([0.81e-3, 0.0, 0.0, 0.0, 0.0]);
    let reference = Contact::new(ContactParameters::disk()).unwrap().force([0.81e-3, 0.0], [0.0, 0.0], 0.0).unwrap();
    assert_eq!(inst.outputs(), ([reference.on_rotor[0], reference.on_rotor[1], reference.radial], true));
    drop(inst);
    std::fs::remove_dir_all(dir.parent().unwrap()).unwrap();
}
