//! The FMI 2.0 C API, loaded symbol by symbol (a missing one is reported, not fatal).

use std::cell::RefCell;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::Path;

pub use fmi2_export::master::{Callbacks, Component, State};

pub use fmi2_export::master::{status_name, CO_SIMULATION, ERROR, FATAL, OK, WARNING};

/// What the logger received, reached through componentEnvironment.
#[derive(Default)]
pub struct Sink {
    pub messages: RefCell<Vec<String>>,
}

impl Sink {
    pub fn last(&self) -> Option<String> {
        self.messages.borrow().last().cloned()
    }
}

/// Non-variadic stand-in for the variadic fmi2CallbackLogger: on x86-64 System V a
/// non-variadic callee reads the fixed arguments a variadic call passes in the same registers.
/// The message is kept as the FMU wrote it (no printf expansion).
unsafe extern "C" fn logger(env: *mut c_void, _name: *const c_char, status: c_int, category: *const c_char, message: *const c_char) {
    if env.is_null() {
        return;
    }
    let sink = &*(env as *const Sink);
    let text = |p: *const c_char| if p.is_null() { String::new() } else { CStr::from_ptr(p).to_string_lossy().into_owned() };
    if let Ok(mut m) = sink.messages.try_borrow_mut() {
        m.push(format!("[{} {}] {}", status_name(status), text(category), text(message)));
    }
}

extern "C" {
    fn calloc(n: usize, size: usize) -> *mut c_void;
    fn free(p: *mut c_void);
}

unsafe extern "C" fn allocate(n: usize, size: usize) -> *mut c_void {
    calloc(n, size)
}

unsafe extern "C" fn release(p: *mut c_void) {
    free(p)
}

/// Callbacks whose logger writes into `sink` (passed as componentEnvironment), with calloc/free.
pub fn callbacks_logging_to(sink: &Sink) -> Callbacks {
    Callbacks {
        logger: logger as *const c_void,
        allocate: allocate as *const c_void,
        free: release as *const c_void,
        step_finished: std::ptr::null(),
        env: sink as *const Sink as *mut c_void,
    }
}

#[allow(non_snake_case)]
macro_rules! api {
    ($($name:ident : $ty:ty),* $(,)?) => {
        #[allow(non_snake_case)]
        // All 34 are loaded; the probes call the ones they test.
        #[allow(dead_code)]
        pub struct Api { _lib: libloading::Library, pub missing: Vec<&'static str>, $(pub $name: Option<$ty>),* }
        impl Api {
            #[allow(non_snake_case)]
            pub fn load(path: &Path) -> Result<Api, String> {
                // SAFETY: loading the FMU runs its initialisers; that is what every master does,
                // and it happens in a probe child process so a crash is contained.
                let lib = unsafe { libloading::Library::new(path) }.map_err(|e| {
                    // libloading puts dlerror()'s text (the missing symbol or library) in the source.
                    let why = std::error::Error::source(&e).map(|s| format!(": {s}")).unwrap_or_default();
                    format!("cannot load {}: {e}{why}", path.display())
                })?;
                let mut missing = Vec::new();
                $(
                    // SAFETY: the FMI 2.0 header gives these signatures.
                    let $name: Option<$ty> = unsafe { lib.get::<$ty>(concat!(stringify!($name), "\0").as_bytes()) }.ok().map(|s| *s);
                    if $name.is_none() { missing.push(stringify!($name)); }
                )*
                Ok(Api { _lib: lib, missing, $($name),* })
            }
        }
    };
}

fmi2_export::with_fmi2_functions!(api);

pub fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "")).unwrap_or_default()
}

pub fn c_str_or(p: *const c_char, default: &str) -> String {
    if p.is_null() {
        default.to_string()
    } else {
        // SAFETY: the FMU returns a NUL-terminated string it owns.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}
