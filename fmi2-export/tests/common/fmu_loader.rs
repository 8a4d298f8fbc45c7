//! Test and benchmark support: loads an FMU binary of this project through its real C ABI.
//!
//! The GUID and value references come from the binary's own `rotorfmu_describe`; a description
//! text, when given, is written to a temporary `resources/description.toml` for instantiation.
//! Shared by the FMU crates' tests and benches (`#[path]`-included).

#![allow(dead_code)]

use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::path::{Path, PathBuf};

pub use fmi2_export::master::Callbacks;

type Simple = unsafe extern "C" fn(*mut c_void) -> c_int;

pub struct FmuInstance {
    pub c: *mut c_void,
    xml: String,
    _callbacks: Box<Callbacks>,
    pub set_real: unsafe extern "C" fn(*mut c_void, *const c_uint, usize, *const f64) -> c_int,
    pub get_real: unsafe extern "C" fn(*mut c_void, *const c_uint, usize, *mut f64) -> c_int,
    pub do_step: unsafe extern "C" fn(*mut c_void, f64, f64, c_int) -> c_int,
    pub get_fmu_state: unsafe extern "C" fn(*mut c_void, *mut *mut c_void) -> c_int,
    enter: Simple,
    exit: Simple,
    free: unsafe extern "C" fn(*mut c_void),
    // Last: dropped after the instance is freed.
    _lib: libloading::Library,
}

/// `$<VAR>` if set, else the cdylib `lib<crate>.so` that cargo built beside this executable.
pub fn library_path(var: &str, file: &str) -> PathBuf {
    if let Ok(p) = std::env::var(var) {
        return PathBuf::from(p);
    }
    let exe = std::env::current_exe().unwrap();
    let path = exe.parent().unwrap().join(file);
    assert!(path.exists(), "{} not built: run `cargo test --workspace` or set {var}", path.display());
    path
}

impl FmuInstance {
    /// Instantiates (no logger) for `description` (None: the binary's built-in default).
    pub fn instantiate(library: &Path, description: Option<&str>) -> FmuInstance {
        unsafe {
            let lib = libloading::Library::new(library).unwrap_or_else(|e| panic!("{}: {e}", library.display()));
            let describe: unsafe extern "C" fn(*const c_char, c_int, *mut *mut c_char) -> c_int = *lib.get(b"rotorfmu_describe\0").unwrap();
            let text = description.map(|d| CString::new(d).unwrap());
            let mut out: *mut c_char = std::ptr::null_mut();
            let code = describe(text.as_ref().map_or(std::ptr::null(), |t| t.as_ptr()), 0, &mut out);
            let xml = CStr::from_ptr(out).to_string_lossy().into_owned();
            assert_eq!(code, 0, "{xml}");
            let at = xml.find("guid=\"").unwrap() + 6;
            let guid = CString::new(&xml[at..at + 38]).unwrap();
            let dir = description.map(|d| {
                // One folder per instance: tests run in parallel threads of one process.
                static INSTANCES: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
                let count = INSTANCES.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let dir = std::env::temp_dir().join(format!("fmu-test-{}-{}-{count}", std::process::id(), &xml[at + 1..at + 9])).join("resources");
                std::fs::create_dir_all(&dir).unwrap();
                std::fs::write(dir.join("description.toml"), d).unwrap();
                dir
            });
            let uri = dir.as_ref().map(|d| CString::new(format!("file://{}", d.display())).unwrap());
            let instantiate: unsafe extern "C" fn(*const c_char, c_int, *const c_char, *const c_char, *const Callbacks, c_int, c_int) -> *mut c_void =
                *lib.get(b"fmi2Instantiate\0").unwrap();
            let callbacks = Box::new(Callbacks {
                logger: std::ptr::null(),
                allocate: std::ptr::null(),
                free: std::ptr::null(),
                step_finished: std::ptr::null(),
                env: std::ptr::null_mut(),
            });
            let name = CString::new("test").unwrap();
            let c = instantiate(name.as_ptr(), 1, guid.as_ptr(), uri.as_ref().map_or(std::ptr::null(), |u| u.as_ptr()), &*callbacks, 0, 0);
            assert!(!c.is_null());
            if let Some(dir) = dir {
                std::fs::remove_dir_all(dir.parent().unwrap()).unwrap();
            }
            FmuInstance {
                set_real: *lib.get(b"fmi2SetReal\0").unwrap(),
                get_real: *lib.get(b"fmi2GetReal\0").unwrap(),
                do_step: *lib.get(b"fmi2DoStep\0").unwrap(),
                get_fmu_state: *lib.get(b"fmi2GetFMUstate\0").unwrap(),
                enter: *lib.get(b"fmi2EnterInitializationMode\0").unwrap(),
                exit: *lib.get(b"fmi2ExitInitializationMode\0").unwrap(),
                free: *lib.get(b"fmi2FreeInstance\0").unwrap(),
                c,
                xml,
                _callbacks: callbacks,
                _lib: lib,
            }
        }
    }

    /// Sets the given reals (before initialization: start values) and initializes.
    pub fn initialize(&self, start: &[(&str, f64)]) {
        unsafe {
            for (name, value) in start {
                assert_eq!((self.set_real)(self.c, &self.vr(name), 1, value), 0, "set {name}");
            }
            assert_eq!((self.enter)(self.c), 0);
            assert_eq!((self.exit)(self.c), 0);
        }
    }

    pub fn vr(&self, name: &str) -> c_uint {
        let key = format!("name=\"{name}\" valueReference=\"");
        let at = self.xml.find(&key).unwrap_or_else(|| panic!("no variable {name}")) + key.len();
        self.xml[at..at + self.xml[at..].find('"').unwrap()].parse().unwrap()
    }
}

impl Drop for FmuInstance {
    fn drop(&mut self) {
        unsafe { (self.free)(self.c) }
    }
}

/// Best of `runs` timings of `f`, in nanoseconds per each of the `calls` calls `f` makes (for
/// benches: the minimum is the least disturbed run on a noisy machine).
pub fn best_ns_per_call(runs: usize, calls: usize, mut f: impl FnMut()) -> f64 {
    (0..runs)
        .map(|_| {
            let start = std::time::Instant::now();
            f();
            start.elapsed().as_nanos() as f64 / calls as f64
        })
        .fold(f64::INFINITY, f64::min)
}
