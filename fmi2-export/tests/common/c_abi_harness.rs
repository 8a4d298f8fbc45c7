// The C-ABI test harness of the FMU crates, `include!`d by their tests/c_abi.rs (one copy of
// the loader, the logging callbacks and the instance wrapper). The including file defines
// LIBRARY_VAR (the environment variable naming the binary, e.g. "AMB_FMU_SO"), LIBRARY_FILE (the
// cdylib beside the test executable, e.g. "libfmu_amb.so") and INSTANCE_NAME, and imports
// std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString}, std::path::PathBuf, std::sync::Mutex.

use fmi2_export::master::{Callbacks, Component, State};
const OK: c_int = 0;
#[allow(dead_code)]
const DISCARD: c_int = 2;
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

fmi2_export::with_fmi2_functions!(api,
    rotorfmu_describe: unsafe extern "C" fn(*const c_char, c_int, *mut *mut c_char) -> c_int,
    rotorfmu_free_string: unsafe extern "C" fn(*mut c_char),
);

fn library_path() -> PathBuf {
    if let Ok(p) = std::env::var(LIBRARY_VAR) {
        return PathBuf::from(p);
    }
    fmu_beside_test_executable()
}

fn fmu_beside_test_executable() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let path = exe.parent().unwrap().join(LIBRARY_FILE);
    assert!(path.exists(), "{} not built: run `cargo test --workspace` or set {LIBRARY_VAR}", path.display());
    path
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
        let name = CString::new(INSTANCE_NAME).unwrap();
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

    #[allow(dead_code)]
    fn get_bool(&self, name: &str) -> bool {
        let vr = self.fmu.vr(name);
        let mut v: c_int = -1;
        assert_eq!(unsafe { (self.api().fmi2GetBoolean)(self.c, &vr, 1, &mut v) }, OK, "get {name}: {}", self.sink.last());
        assert!(v == 0 || v == 1);
        v == 1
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
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        unsafe { (self.fmu.api.fmi2FreeInstance)(self.c) }
    }
}


/// Loading checks every one of the 34 fmi2 symbols (Api::load); the version strings are FMI 2.0's.
#[test]
fn exports_all_34_functions_and_reports_version() {
    let fmu = Fmu::load();
    unsafe {
        assert_eq!(CStr::from_ptr((fmu.api.fmi2GetVersion)()).to_str().unwrap(), "2.0");
        assert_eq!(CStr::from_ptr((fmu.api.fmi2GetTypesPlatform)()).to_str().unwrap(), "default");
    }
}

