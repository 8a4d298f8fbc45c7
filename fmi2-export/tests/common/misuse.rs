// The fault and misuse suite of the FMI C API (issue 8, item 1), `#[path]`-included by each FMU
// crate's tests/misuse.rs. It drives an FMU's real shared library, as a careless or hostile
// master would, with seeded random sequences of legal and illegal calls, and checks that:
// - nothing crashes (each FMU's fuzz runs in a child process, so a crash names its case),
// - nothing hangs (a watchdog aborts the child when one call takes longer than HANG_LIMIT),
// - every non-OK status comes with a logger message of that status and its category,
// - no fmi2GetReal answered fmi2OK returns NaN or an infinity. The rule: an FMU refuses a
//   non-finite value with fmi2Error wherever it can enter (fmi2SetReal, a deserialized FMU
//   state), so no output can be non-finite.
// Only calls the standard defines are made: arrays are never shorter than nvr, an instance is
// freed exactly once and never used afterwards. Other pointers (FMU states that are not this
// instance's, NULL arguments) are passed because the export layer promises to refuse them.
//
// MISUSE_CASES (default CI_CASES) sets the number of cases per FMU, MISUSE_SEED the first seed;
// MISUSE_TRACE=1 prints every call (with MISUSE_SEED=<seed> MISUSE_CASES=1: one case replayed).

#![allow(dead_code)]

use fmi2_export::master::{Callbacks, Component, State};
use std::collections::BTreeMap;
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// Cases per FMU in CI: about a second or two of a debug build on a loaded machine.
pub const CI_CASES: u64 = 300;
/// One call longer than this is a hang.
const HANG_LIMIT: Duration = Duration::from_secs(20);

const OK: c_int = 0;
const DISCARD: c_int = 2;
const ERROR: c_int = 3;
const STATUS_NAMES: [&str; 5] = ["OK", "Warning", "Discard", "Error", "Fatal"];
const CATEGORY_OF_STATUS: [&str; 5] = ["logCalls", "logStatusWarning", "logStatusDiscard", "logStatusError", "logStatusFatal"];

macro_rules! api {
    ($($name:ident : $ty:ty),* $(,)?) => {
        #[allow(non_snake_case, dead_code)]
        pub struct Api { _lib: libloading::Library, $(pub $name: $ty),* }
        impl Api {
            pub fn load(path: &Path) -> Api {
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

/// `$<var>` if set, else the cdylib cargo built beside this test executable.
pub fn library(var: &str, file: &str) -> PathBuf {
    if let Ok(p) = std::env::var(var) {
        return PathBuf::from(p);
    }
    let path = std::env::current_exe().unwrap().parent().unwrap().join(file);
    assert!(path.exists(), "{} not built: run `cargo test -p <fmu crate>` or set {var}", path.display());
    path
}

/// splitmix64: a tiny seeded PRNG, enough to pick calls and values reproducibly.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed ^ 0x9e37_79b9_7f4a_7c15)
    }
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    pub fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[self.below(items.len() as u64) as usize]
    }
}

#[derive(Clone, Debug)]
pub struct Variable {
    pub name: String,
    pub vr: c_uint,
    pub kind: &'static str,
    pub causality: String,
    pub start: Option<f64>,
}

/// The ScalarVariables of a modelDescription.xml (the binary's own, from rotorfmu_describe).
pub fn variables(xml: &str) -> Vec<Variable> {
    let attr = |s: &str, key: &str| -> Option<String> {
        let key = format!(" {key}=\"");
        let at = s.find(&key)? + key.len();
        Some(s[at..at + s[at..].find('"')?].to_string())
    };
    xml.split("<ScalarVariable").skip(1).map(|chunk| {
        let element = &chunk[..chunk.find("</ScalarVariable>").unwrap_or(chunk.len())];
        let kind = ["Real", "Integer", "Boolean", "String"].into_iter().find(|k| element.contains(&format!("<{k}"))).expect("a type element");
        Variable {
            name: attr(element, "name").unwrap(),
            vr: attr(element, "valueReference").unwrap().parse().unwrap(),
            kind,
            causality: attr(element, "causality").unwrap_or_else(|| "local".into()),
            start: attr(element, "start").and_then(|s| s.parse().ok()).or_else(|| match attr(element, "start").as_deref() {
                Some("true") => Some(1.0),
                Some("false") => Some(0.0),
                _ => None,
            }),
        }
    }).collect()
}

pub struct Fmu {
    pub api: Api,
    pub guid: CString,
    pub xml: String,
    pub vars: Vec<Variable>,
    /// `file://` URI of a resources folder holding the description file, if one was given.
    pub uri: Option<CString>,
    dir: Option<PathBuf>,
}

impl Drop for Fmu {
    fn drop(&mut self) {
        if let Some(dir) = &self.dir {
            let _ = std::fs::remove_dir_all(dir);
        }
    }
}

impl Fmu {
    /// The binary at `path`, for `description` (None: its built-in default).
    pub fn load(path: &Path, description: Option<&str>) -> Fmu {
        let api = Api::load(path);
        let mut out: *mut c_char = std::ptr::null_mut();
        let text = description.map(|d| CString::new(d).unwrap());
        let xml = unsafe {
            let code = (api.rotorfmu_describe)(text.as_ref().map_or(std::ptr::null(), |t| t.as_ptr()), 0, &mut out);
            let s = CStr::from_ptr(out).to_string_lossy().into_owned();
            (api.rotorfmu_free_string)(out);
            assert_eq!(code, 0, "{s}");
            s
        };
        let at = xml.find("guid=\"").unwrap() + 6;
        let guid = CString::new(&xml[at..at + xml[at..].find('"').unwrap()]).unwrap();
        let vars = variables(&xml);
        // One folder per Fmu: the tests of a binary run in parallel threads.
        static COUNT: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
        let dir = description.map(|d| {
            let n = COUNT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            let dir = std::env::temp_dir().join(format!("fmu-misuse-{}-{n}", std::process::id()));
            std::fs::create_dir_all(dir.join("resources")).unwrap();
            std::fs::write(dir.join("resources/description.toml"), d).unwrap();
            dir
        });
        let uri = dir.as_ref().map(|d| CString::new(format!("file://{}/resources", d.display())).unwrap());
        Fmu { api, guid, xml, vars, uri, dir }
    }
}

/// What the logger received; reached through componentEnvironment.
#[derive(Default)]
pub struct Sink {
    pub messages: Mutex<Vec<(c_int, String, String)>>,
}

/// Non-variadic stand-in for the variadic fmi2CallbackLogger (x86-64 System V: the fixed
/// arguments of a variadic call arrive as for a non-variadic one; the FMU passes no others).
unsafe extern "C" fn logger(env: *mut c_void, _name: *const c_char, status: c_int, category: *const c_char, message: *const c_char) {
    let sink = &*(env as *const Sink);
    let category = if category.is_null() { "<NULL>".into() } else { CStr::from_ptr(category).to_string_lossy().into_owned() };
    let message = if message.is_null() { "<NULL>".into() } else { CStr::from_ptr(message).to_string_lossy().into_owned() };
    sink.messages.lock().unwrap().push((status, category, message));
}

/// Per FMU: what the fuzz did and saw.
#[derive(Default)]
pub struct Record {
    pub cases: u64,
    pub calls: u64,
    /// function -> count per status 0..=4 (index 5: instantiate returned NULL).
    pub statuses: BTreeMap<&'static str, [u64; 6]>,
    pub slowest: (Duration, String),
    pub failures: Vec<String>,
    /// MISUSE_TRACE set: every call is printed with its arguments and status.
    pub trace: bool,
}

/// The call being made, for the watchdog and for crash reports.
static CURRENT: Mutex<Option<(Instant, String)>> = Mutex::new(None);

fn start_watchdog() {
    std::thread::spawn(|| loop {
        std::thread::sleep(Duration::from_millis(200));
        if let Some((since, what)) = CURRENT.lock().unwrap().as_ref() {
            if since.elapsed() > HANG_LIMIT {
                eprintln!("MISUSE HANG: {what} has run for {:?}", since.elapsed());
                std::process::abort();
            }
        }
    });
}

/// One fuzz case: one instance (or a refused instantiation) and a random sequence of calls.
struct Case<'a> {
    fmu: &'a Fmu,
    rng: Rng,
    label: String,
    record: &'a mut Record,
    sink: Box<Sink>,
    /// The logger is NULL: nothing can be checked about messages.
    silent: bool,
    /// fmi2SetDebugLogging switched categories off: warnings and discards may go unlogged.
    quiet: bool,
    c: Component,
    time: f64,
    states: Vec<State>,
    blobs: Vec<Vec<u8>>,
}

impl Case<'_> {
    /// Runs `call` under the watchdog, records its status and checks the logging rule.
    fn call(&mut self, function: &'static str, detail: impl Fn() -> String, call: impl FnOnce() -> c_int) -> c_int {
        let before = self.sink.messages.lock().unwrap().len();
        let what = format!("{} {function}", self.label);
        if self.record.trace {
            eprintln!("{what}({}) ...", detail());
        }
        *CURRENT.lock().unwrap() = Some((Instant::now(), what.clone()));
        let start = Instant::now();
        let status = call();
        let elapsed = start.elapsed();
        *CURRENT.lock().unwrap() = None;
        self.record.calls += 1;
        if self.record.trace {
            eprintln!("{what}({}) -> {status}", detail());
        }
        if elapsed > self.record.slowest.0 {
            self.record.slowest = (elapsed, format!("{what}({})", detail()));
        }
        let slot = if (0..=4).contains(&status) { status as usize } else { 5 };
        self.record.statuses.entry(function).or_default()[slot] += 1;
        if !(0..=4).contains(&status) {
            self.fail(format!("{function}({}) returned {status}, not an fmi2Status", detail()));
        } else if status != OK && !self.silent && !function.ends_with("(NULL)") && !(self.quiet && status <= DISCARD) {
            // A NULL instance has no logger to report to.
            let messages = self.sink.messages.lock().unwrap();
            let new = &messages[before..];
            let s = status as usize;
            if !new.iter().any(|(st, cat, _)| *st == status && cat == CATEGORY_OF_STATUS[s]) {
                let got: Vec<_> = new.iter().map(|m| format!("{}/{}: {}", m.0, m.1, m.2)).collect();
                drop(messages);
                self.fail(format!("{function}({}) returned fmi2{} without a {} message (got {got:?})", detail(), STATUS_NAMES[s], CATEGORY_OF_STATUS[s]));
            }
        }
        status
    }

    fn fail(&mut self, message: String) {
        if self.record.failures.len() < 20 {
            self.record.failures.push(format!("{}: {message}", self.label));
        }
    }

    fn real_value(&mut self) -> f64 {
        let special = [0.0, -0.0, 1.0, -1.0, 1e-3, -1e-6, f64::NAN, -f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e308, -1e308, f64::MAX, f64::MIN,
            5e-324, -5e-324, f64::MIN_POSITIVE, 1e-310, 1e30, 100.0, 1e5];
        match self.rng.below(3) {
            0 => self.rng.pick(&special),
            1 => (self.rng.unit() - 0.5) * 10f64.powi(self.rng.below(12) as i32 - 6),
            _ => f64::from_bits(self.rng.next()),
        }
    }

    fn vr(&mut self, kind: &str) -> c_uint {
        match self.rng.below(10) {
            0 => c_uint::MAX,
            1 => self.rng.next() as c_uint,
            2 => self.fmu.vars.len() as c_uint + self.rng.below(4) as c_uint,
            // Any variable, of any type.
            3 => self.fmu.vars[self.rng.below(self.fmu.vars.len() as u64) as usize].vr,
            _ => {
                let of_kind: Vec<c_uint> = self.fmu.vars.iter().filter(|v| v.kind == kind).map(|v| v.vr).collect();
                if of_kind.is_empty() { self.rng.next() as c_uint } else { self.rng.pick(&of_kind) }
            }
        }
    }

    fn vrs(&mut self, kind: &str) -> Vec<c_uint> {
        let n = self.rng.pick(&[0, 1, 1, 1, 2, 3, 5]);
        (0..n).map(|_| self.vr(kind)).collect()
    }

    /// A pointer to `v`, or NULL for an empty array (legal with nvr = 0) or now and then.
    fn ptr<T>(&mut self, v: &[T]) -> *const T {
        if v.is_empty() && self.rng.chance(0.5) || self.rng.chance(0.03) { std::ptr::null() } else { v.as_ptr() }
    }

    fn instantiate(&mut self) {
        let fmu = self.fmu;
        let api = &fmu.api;
        let r = &mut self.rng;
        let name = CString::new(r.pick(&["misuse", "misuse", "misuse", "misuse", "", "%s%n%d", "a\u{e9}b"])).unwrap();
        let bad_guid = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
        let guid: *const c_char = match r.below(20) {
            0 => bad_guid.as_ptr(),
            1 => std::ptr::null(),
            _ => self.fmu.guid.as_ptr(),
        };
        let fmu_type = if r.chance(0.08) { r.pick(&[0, 2, -1, 7]) } else { 1 };
        let garbage_uri = CString::new(r.pick(&["", "file:///nonexistent/dir", "http://x/y", "file://%zz", "not a uri", "file:"])).unwrap();
        let non_utf8 = [0xffu8, 0xfe, b'x', 0];
        let uri: *const c_char = match r.below(16) {
            0 => garbage_uri.as_ptr(),
            1 => non_utf8.as_ptr() as *const c_char,
            2 => std::ptr::null(),
            _ => self.fmu.uri.as_ref().map_or(std::ptr::null(), |u| u.as_ptr()),
        };
        let name_ptr = if r.chance(0.04) { std::ptr::null() } else { name.as_ptr() };
        self.silent = r.chance(0.05);
        let callbacks = Callbacks {
            logger: if self.silent { std::ptr::null() } else { logger as *const c_void },
            allocate: std::ptr::null(),
            free: std::ptr::null(),
            step_finished: std::ptr::null(),
            env: &*self.sink as *const Sink as *mut c_void,
        };
        let null_callbacks = r.chance(0.03);
        let logging_on = r.below(2) as c_int;
        let before = self.sink.messages.lock().unwrap().len();
        let what = format!("{} fmi2Instantiate", self.label);
        *CURRENT.lock().unwrap() = Some((Instant::now(), what));
        let c = unsafe {
            (api.fmi2Instantiate)(name_ptr, fmu_type, guid, uri, if null_callbacks { std::ptr::null() } else { &callbacks }, 0, logging_on)
        };
        *CURRENT.lock().unwrap() = None;
        self.record.calls += 1;
        let e = self.record.statuses.entry("fmi2Instantiate").or_default();
        if c.is_null() {
            e[5] += 1;
            let messages = self.sink.messages.lock().unwrap();
            let logged = messages[before..].iter().any(|m| m.0 == ERROR && m.1 == "logStatusError");
            drop(messages);
            if !logged && !self.silent && !null_callbacks {
                self.fail("fmi2Instantiate refused without a logStatusError message".into());
            }
        } else {
            e[0] += 1;
            // The callbacks struct may be dropped: the FMU keeps copies of its pointers.
        }
        self.c = c;
    }

    fn check_finite(&mut self, function: &str, vrs: &[c_uint], out: &[f64]) {
        if let Some((vr, x)) = vrs.iter().zip(out).find(|(_, x)| !x.is_finite()) {
            let name = self.fmu.vars.iter().find(|v| v.vr == *vr).map_or("?".to_string(), |v| v.name.clone());
            self.fail(format!("{function} returned fmi2OK with '{name}' (vr {vr}) = {x}"));
        }
    }

    /// One random call on the live instance.
    fn step(&mut self) {
        let fmu = self.fmu;
        let api = &fmu.api;
        let c = self.c;
        match self.rng.below(34) {
            0 => {
                let t = if self.rng.chance(0.8) { 0.0 } else { self.real_value() };
                let stop_defined = self.rng.below(2) as c_int;
                let stop = if self.rng.chance(0.5) { 1e9 } else { self.real_value() };
                let status = self.call("fmi2SetupExperiment", || format!("{t}, {stop_defined}, {stop}"), || unsafe { (api.fmi2SetupExperiment)(c, 0, 0.0, t, stop_defined, stop) });
                if status == OK {
                    self.time = t;
                }
            }
            1 | 2 => {
                self.call("fmi2EnterInitializationMode", String::new, || unsafe { (api.fmi2EnterInitializationMode)(c) });
            }
            3 | 4 => {
                self.call("fmi2ExitInitializationMode", String::new, || unsafe { (api.fmi2ExitInitializationMode)(c) });
            }
            5..=9 => {
                let h = match self.rng.below(4) {
                    0 => self.real_value(),
                    _ => self.rng.pick(&[1e-5, 1e-4, 1e-3, 1.0 / 8192.0]),
                };
                let t = if self.rng.chance(0.8) { self.time } else if self.rng.chance(0.5) { self.time + self.rng.pick(&[-1e-3, 1e-3, 1e-12]) } else { self.real_value() };
                let status = self.call("fmi2DoStep", || format!("t = {t}, h = {h}"), || unsafe { (api.fmi2DoStep)(c, t, h, 1) });
                if status == OK {
                    self.time = t + h;
                }
            }
            10..=12 => {
                let vrs = self.vrs("Real");
                let values: Vec<f64> = (0..vrs.len()).map(|_| self.real_value()).collect();
                let (pv, pa) = (self.ptr(&vrs), self.ptr(&values));
                self.call("fmi2SetReal", || format!("{vrs:?}, {values:?}"), || unsafe { (api.fmi2SetReal)(c, pv, vrs.len(), pa) });
            }
            13..=15 => {
                let vrs = self.vrs("Real");
                let mut out = vec![f64::NAN; vrs.len()];
                let pv = self.ptr(&vrs);
                let po = if out.is_empty() && self.rng.chance(0.5) || self.rng.chance(0.03) { std::ptr::null_mut() } else { out.as_mut_ptr() };
                let status = self.call("fmi2GetReal", || format!("{vrs:?}"), || unsafe { (api.fmi2GetReal)(c, pv, vrs.len(), po) });
                if status == OK {
                    self.check_finite("fmi2GetReal", &vrs, &out);
                }
            }
            16 => {
                let vrs = self.vrs("Integer");
                let values: Vec<c_int> = (0..vrs.len()).map(|_| self.rng.pick(&[0, 1, -1, c_int::MAX, c_int::MIN, 3, 100])).collect();
                let (pv, pa) = (self.ptr(&vrs), self.ptr(&values));
                self.call("fmi2SetInteger", || format!("{vrs:?}, {values:?}"), || unsafe { (api.fmi2SetInteger)(c, pv, vrs.len(), pa) });
            }
            17 => {
                let vrs = self.vrs("Integer");
                let mut out = vec![0; vrs.len()];
                let pv = self.ptr(&vrs);
                self.call("fmi2GetInteger", || format!("{vrs:?}"), || unsafe { (api.fmi2GetInteger)(c, pv, vrs.len(), out.as_mut_ptr()) });
            }
            18 => {
                let vrs = self.vrs("Boolean");
                let values: Vec<c_int> = (0..vrs.len()).map(|_| self.rng.pick(&[0, 1, 2, -1])).collect();
                let (pv, pa) = (self.ptr(&vrs), self.ptr(&values));
                self.call("fmi2SetBoolean", || format!("{vrs:?}, {values:?}"), || unsafe { (api.fmi2SetBoolean)(c, pv, vrs.len(), pa) });
            }
            19 => {
                let vrs = self.vrs("Boolean");
                let mut out = vec![-7; vrs.len()];
                let pv = self.ptr(&vrs);
                let status = self.call("fmi2GetBoolean", || format!("{vrs:?}"), || unsafe { (api.fmi2GetBoolean)(c, pv, vrs.len(), out.as_mut_ptr()) });
                if status == OK && out.iter().any(|&b| b != 0 && b != 1) {
                    self.fail(format!("fmi2GetBoolean returned fmi2OK with {out:?}"));
                }
            }
            20 => {
                let vrs = self.vrs("String");
                let text = CString::new("x").unwrap();
                let mut strings = vec![text.as_ptr(); vrs.len()];
                let pv = self.ptr(&vrs);
                if self.rng.chance(0.5) {
                    self.call("fmi2GetString", || format!("{vrs:?}"), || unsafe { (api.fmi2GetString)(c, pv, vrs.len(), strings.as_mut_ptr()) });
                } else {
                    self.call("fmi2SetString", || format!("{vrs:?}"), || unsafe { (api.fmi2SetString)(c, pv, vrs.len(), strings.as_ptr()) });
                }
            }
            21 | 30 | 31 => self.fmu_state(),
            22 | 32 | 33 => self.serialization(),
            23 => {
                self.call("fmi2Terminate", String::new, || unsafe { (api.fmi2Terminate)(c) });
            }
            24 => {
                if self.call("fmi2Reset", String::new, || unsafe { (api.fmi2Reset)(c) }) == OK {
                    self.time = 0.0;
                    self.quiet = false;
                }
            }
            25 => {
                self.call("fmi2CancelStep", String::new, || unsafe { (api.fmi2CancelStep)(c) });
            }
            26 => {
                let kind = self.rng.pick(&[0, 1, 2, 3, -1, 99]);
                let null = self.rng.chance(0.1);
                let mut i: c_int = 0;
                let mut x: f64 = 0.0;
                let mut s: *const c_char = std::ptr::null();
                let pi = if null { std::ptr::null_mut() } else { &mut i as *mut c_int };
                match self.rng.below(5) {
                    0 => { self.call("fmi2GetStatus", || format!("{kind}"), || unsafe { (api.fmi2GetStatus)(c, kind, pi) }); }
                    1 => {
                        let px = if null { std::ptr::null_mut() } else { &mut x as *mut f64 };
                        if self.call("fmi2GetRealStatus", || format!("{kind}"), || unsafe { (api.fmi2GetRealStatus)(c, kind, px) }) == OK && !x.is_finite() {
                            self.fail(format!("fmi2GetRealStatus returned fmi2OK with {x}"));
                        }
                    }
                    2 => { self.call("fmi2GetIntegerStatus", || format!("{kind}"), || unsafe { (api.fmi2GetIntegerStatus)(c, kind, pi) }); }
                    3 => { self.call("fmi2GetBooleanStatus", || format!("{kind}"), || unsafe { (api.fmi2GetBooleanStatus)(c, kind, pi) }); }
                    _ => {
                        let ps = if null { std::ptr::null_mut() } else { &mut s as *mut *const c_char };
                        self.call("fmi2GetStringStatus", || format!("{kind}"), || unsafe { (api.fmi2GetStringStatus)(c, kind, ps) });
                    }
                }
            }
            27 => {
                let cats = [c"logStatusError", c"logCalls", c"noSuchCategory"];
                let list: Vec<*const c_char> = (0..self.rng.below(3)).map(|_| self.rng.pick(&cats).as_ptr()).collect();
                let on = self.rng.below(2) as c_int;
                let pl = self.ptr(&list);
                let status = self.call("fmi2SetDebugLogging", || format!("{on}, {}", list.len()), || unsafe { (api.fmi2SetDebugLogging)(c, on, list.len(), pl) });
                if status == OK && on == 0 {
                    self.quiet = true;
                }
            }
            28 => {
                let vr = [self.vr("Real")];
                let order = [1 as c_int];
                let mut x = [0.0f64];
                match self.rng.below(3) {
                    0 => { self.call("fmi2GetDirectionalDerivative", String::new, || unsafe { (api.fmi2GetDirectionalDerivative)(c, vr.as_ptr(), 1, vr.as_ptr(), 1, x.as_ptr(), x.as_mut_ptr()) }); }
                    1 => { self.call("fmi2SetRealInputDerivatives", String::new, || unsafe { (api.fmi2SetRealInputDerivatives)(c, vr.as_ptr(), 1, order.as_ptr(), x.as_ptr()) }); }
                    _ => { self.call("fmi2GetRealOutputDerivatives", String::new, || unsafe { (api.fmi2GetRealOutputDerivatives)(c, vr.as_ptr(), 1, order.as_ptr(), x.as_mut_ptr()) }); }
                }
            }
            29 => {
                // A NULL instance: refused (nothing to log to).
                let status = self.call("fmi2DoStep(NULL)", String::new, || unsafe { (api.fmi2DoStep)(std::ptr::null_mut(), 0.0, 1e-3, 1) });
                if status != ERROR && status != 4 {
                    self.fail(format!("fmi2DoStep(NULL) returned {status}"));
                }
            }
            _ => unreachable!(),
        }
    }

    /// A non-NULL pointer that is no FMU state of this instance; the layer never dereferences it.
    fn foreign_state(&mut self) -> State {
        self.rng.pick(&[0x10usize, 0xdead_bee0, usize::MAX & !7]) as State
    }

    fn fmu_state(&mut self) {
        let fmu = self.fmu;
        let api = &fmu.api;
        let c = self.c;
        match self.rng.below(4) {
            0 => {
                // Into a fresh slot, or over one of ours (the FMU reuses it).
                let mut s: State = if !self.states.is_empty() && self.rng.chance(0.3) { self.rng.pick(&self.states) } else { std::ptr::null_mut() };
                let reused = !s.is_null();
                let ps = if self.rng.chance(0.05) { std::ptr::null_mut() } else { &mut s as *mut State };
                if self.call("fmi2GetFMUstate", String::new, || unsafe { (api.fmi2GetFMUstate)(c, ps) }) == OK && !reused {
                    self.states.push(s);
                }
            }
            1 => {
                let s = if !self.states.is_empty() && self.rng.chance(0.85) { self.rng.pick(&self.states) } else if self.rng.chance(0.5) { std::ptr::null_mut() } else { self.foreign_state() };
                self.call("fmi2SetFMUstate", String::new, || unsafe { (api.fmi2SetFMUstate)(c, s) });
            }
            2 => {
                let i = self.rng.below(self.states.len() as u64 + 1) as usize;
                let mut s = if i < self.states.len() { self.states[i] } else { self.foreign_state() };
                if self.call("fmi2FreeFMUstate", String::new, || unsafe { (api.fmi2FreeFMUstate)(c, &mut s) }) == OK && i < self.states.len() {
                    self.states.swap_remove(i);
                    if !s.is_null() {
                        self.fail("fmi2FreeFMUstate did not set *FMUstate to NULL".into());
                    }
                }
            }
            _ => {
                let mut s: State = std::ptr::null_mut();
                self.call("fmi2FreeFMUstate", || "*NULL".into(), || unsafe { (api.fmi2FreeFMUstate)(c, &mut s) });
            }
        }
    }

    fn serialization(&mut self) {
        let fmu = self.fmu;
        let api = &fmu.api;
        let c = self.c;
        if self.rng.chance(0.5) || self.blobs.is_empty() {
            let s = if !self.states.is_empty() && self.rng.chance(0.9) { self.rng.pick(&self.states) } else { self.foreign_state() };
            let mut size = 0usize;
            let psize = if self.rng.chance(0.05) { std::ptr::null_mut() } else { &mut size as *mut usize };
            if self.call("fmi2SerializedFMUstateSize", String::new, || unsafe { (api.fmi2SerializedFMUstateSize)(c, s, psize) }) != OK {
                return;
            }
            // The buffer is as long as the size passed, which is sometimes too small.
            let claimed = if self.rng.chance(0.2) { self.rng.below(size as u64 + 1) as usize } else { size };
            let mut buffer = vec![0u8; claimed];
            let status = self.call("fmi2SerializeFMUstate", || format!("{claimed} of {size}"), || unsafe { (api.fmi2SerializeFMUstate)(c, s, buffer.as_mut_ptr() as *mut c_char, claimed) });
            if status == OK {
                self.blobs.push(buffer);
            }
            return;
        }
        let original = self.rng.below(self.blobs.len() as u64) as usize;
        let mut blob = self.blobs[original].clone();
        let how = self.rng.below(7);
        match how {
            0 => {}
            1 => blob.truncate(self.rng.below(blob.len() as u64 + 1) as usize),
            2 => {
                for _ in 0..=self.rng.below(4) {
                    let i = self.rng.below(blob.len().max(1) as u64) as usize;
                    if i < blob.len() {
                        blob[i] ^= 1 << self.rng.below(8);
                    }
                }
            }
            3 => blob.extend((0..self.rng.below(16) + 1).map(|_| self.rng.next() as u8)),
            4 => blob = (0..self.rng.below(200)).map(|_| self.rng.next() as u8).collect(),
            // A master that knows the format: damaged values, consistent checksum.
            _ => {
                if blob.len() > 8 {
                    let body = blob.len() - 8;
                    let guid_len = u32::from_le_bytes(blob[12..16].try_into().unwrap()) as usize;
                    let payload_start = (16 + guid_len + 8).min(body);
                    for _ in 0..=self.rng.below(3) {
                        if payload_start + 8 <= body {
                            // An aligned f64 of the payload (after state, time and stale).
                            let i = payload_start + self.rng.below((body - payload_start) as u64) as usize;
                            let x = self.rng.pick(&[f64::NAN, f64::INFINITY, f64::NEG_INFINITY, -0.0, 1e308, 5e-324]);
                            let end = (i + 8).min(body);
                            blob[i..end].copy_from_slice(&x.to_le_bytes()[..end - i]);
                        }
                    }
                    let checksum = fnv1a(&blob[..body]);
                    blob[body..].copy_from_slice(&checksum.to_le_bytes());
                }
            }
        }
        let mut s: State = std::ptr::null_mut();
        let source = if self.record.trace { self.blobs[original].clone() } else { Vec::new() };
        let changed = |blob: &[u8]| -> Vec<usize> { blob.iter().zip(&source).enumerate().filter(|(_, (a, b))| a != b).map(|(i, _)| i).collect() };
        let status = self.call("fmi2DeSerializeFMUstate", || format!("damage {how}, {} bytes, changed {:?}", blob.len(), changed(&blob)), || unsafe { (api.fmi2DeSerializeFMUstate)(c, blob.as_ptr() as *const c_char, blob.len(), &mut s) });
        if status == OK {
            self.states.push(s);
            if self.rng.chance(0.7) {
                self.call("fmi2SetFMUstate", || format!("deserialized, damage {how}"), || unsafe { (api.fmi2SetFMUstate)(c, s) });
            }
        }
    }

    /// After the sequence: every real variable, read if the FMU allows it, must be finite.
    fn read_all_reals(&mut self) {
        let vrs: Vec<c_uint> = self.fmu.vars.iter().filter(|v| v.kind == "Real").map(|v| v.vr).collect();
        let mut out = vec![f64::NAN; vrs.len()];
        let fmu = self.fmu;
        let (api, c) = (&fmu.api, self.c);
        if self.call("fmi2GetReal", || "all reals".into(), || unsafe { (api.fmi2GetReal)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }) == OK {
            if self.record.trace {
                eprintln!("{} all reals: {out:?}", self.label);
            }
            self.check_finite("fmi2GetReal (all)", &vrs, &out);
        }
    }
}

pub fn fnv1a(bytes: &[u8]) -> u64 {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        hash ^= b as u64;
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    hash
}

/// Runs `cases` seeded cases on `fmu` in this process.
pub fn fuzz(fmu: &Fmu, first_seed: u64, cases: u64, record: &mut Record) {
    for seed in first_seed..first_seed + cases {
        // The last line a crashed child wrote names its case.
        eprintln!("case seed {seed}");
        let mut case = Case {
            fmu,
            rng: Rng::new(seed),
            label: format!("seed {seed}"),
            record: &mut *record,
            sink: Box::default(),
            silent: false,
            quiet: false,
            c: std::ptr::null_mut(),
            time: 0.0,
            states: Vec::new(),
            blobs: Vec::new(),
        };
        case.instantiate();
        if !case.c.is_null() {
            // Half the cases start on the legal path, so the later states are reached too.
            if case.rng.chance(0.5) {
                let (api, c) = (&fmu.api, case.c);
                case.call("fmi2SetupExperiment", String::new, || unsafe { (api.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0) });
                case.call("fmi2EnterInitializationMode", String::new, || unsafe { (api.fmi2EnterInitializationMode)(c) });
                case.call("fmi2ExitInitializationMode", String::new, || unsafe { (api.fmi2ExitInitializationMode)(c) });
            }
            for _ in 0..case.rng.below(60) + 1 {
                case.step();
            }
            case.read_all_reals();
            // Freeing states explicitly or leaving them to fmi2FreeInstance are both legal.
            if case.rng.chance(0.5) {
                for mut s in std::mem::take(&mut case.states) {
                    let (api, c) = (&fmu.api, case.c);
                    case.call("fmi2FreeFMUstate", String::new, || unsafe { (api.fmi2FreeFMUstate)(c, &mut s) });
                }
            }
            let what = format!("{} fmi2FreeInstance", case.label);
            *CURRENT.lock().unwrap() = Some((Instant::now(), what));
            unsafe { (fmu.api.fmi2FreeInstance)(case.c) };
            *CURRENT.lock().unwrap() = None;
            case.record.calls += 1;
        }
        record.cases += 1;
    }
}

pub fn report(name: &str, record: &Record, elapsed: Duration) -> String {
    let mut s = format!(
        "{name}: {} cases, {} calls in {:.2} s ({:.0} cases/s, {:.0} calls/s); slowest call {:?}: {}\n",
        record.cases,
        record.calls,
        elapsed.as_secs_f64(),
        record.cases as f64 / elapsed.as_secs_f64(),
        record.calls as f64 / elapsed.as_secs_f64(),
        record.slowest.0,
        record.slowest.1
    );
    let mut totals = [0u64; 6];
    for (function, counts) in &record.statuses {
        s += &format!("  {function:30} OK {:6} Warning {:3} Discard {:5} Error {:6} Fatal {:3} NULL {:5}\n", counts[0], counts[1], counts[2], counts[3], counts[4], counts[5]);
        totals.iter_mut().zip(counts).for_each(|(t, c)| *t += c);
    }
    s += &format!("  {:30} OK {:6} Warning {:3} Discard {:5} Error {:6} Fatal {:3} NULL {:5}\n", "all", totals[0], totals[1], totals[2], totals[3], totals[4], totals[5]);
    s
}

/// The test body: in the parent, re-runs this test in a child process (a crash there then
/// names the FMU and the last case it started); in the child, fuzzes and asserts.
pub fn run_in_child(test_name: &str, fmu_name: &str, library: &Path, description: Option<&str>) {
    let cases = std::env::var("MISUSE_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(CI_CASES);
    let seed = std::env::var("MISUSE_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(1);
    if std::env::var_os("MISUSE_CHILD").is_some() {
        start_watchdog();
        let fmu = Fmu::load(library, description);
        let mut record = Record { trace: std::env::var_os("MISUSE_TRACE").is_some(), ..Record::default() };
        let start = Instant::now();
        fuzz(&fmu, seed, cases, &mut record);
        let text = report(fmu_name, &record, start.elapsed());
        println!("MISUSE REPORT\n{text}");
        assert!(record.failures.is_empty(), "{} failures, the first:\n{}", record.failures.len(), record.failures.join("\n"));
        return;
    }
    let output = std::process::Command::new(std::env::current_exe().unwrap())
        .args([test_name, "--exact", "--nocapture", "--test-threads=1"])
        .env("MISUSE_CHILD", "1")
        .output()
        .expect("run the child");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    if let Some(at) = stdout.find("MISUSE REPORT") {
        println!("{}", &stdout[at..stdout[at..].find("\n\n").map_or(stdout.len(), |e| at + e)]);
    }
    let tail: Vec<&str> = stderr.lines().rev().take(30).collect::<Vec<_>>().into_iter().rev().collect();
    assert!(output.status.success(), "the misuse fuzz of {fmu_name} failed ({}), seeds {seed}..{}:\n{stdout}\n...\n{}", output.status, seed + cases, tail.join("\n"));
}

/// The defaultExperiment's stepSize, else 1e-4 s.
pub fn default_step(xml: &str) -> f64 {
    xml.find("stepSize=\"").and_then(|at| {
        let s = &xml[at + 10..];
        s[..s.find('"')?].parse().ok()
    }).unwrap_or(1e-4)
}

/// Live instances, stepped together: instantiated with a logger, initialized, then per step
/// inputs set (from the instance id and the step), one fmi2DoStep and all outputs read.
pub struct Stepped<'a> {
    fmu: &'a Fmu,
    pub c: Component,
    id: u64,
    sink: Box<Sink>,
    /// Statuses and output bits, in call order: what must not depend on the threads.
    pub trace: Vec<u64>,
    pub ok_steps: usize,
}

// Each instance is used by one thread at a time, as FMI allows.
unsafe impl Send for Stepped<'_> {}

impl<'a> Stepped<'a> {
    pub fn new(fmu: &'a Fmu, id: u64) -> Stepped<'a> {
        let sink = Box::<Sink>::default();
        let callbacks = Callbacks {
            logger: logger as *const c_void,
            allocate: std::ptr::null(),
            free: std::ptr::null(),
            step_finished: std::ptr::null(),
            env: &*sink as *const Sink as *mut c_void,
        };
        let name = CString::new(format!("parallel{id}")).unwrap();
        let api = &fmu.api;
        let c = unsafe { (api.fmi2Instantiate)(name.as_ptr(), 1, fmu.guid.as_ptr(), fmu.uri.as_ref().map_or(std::ptr::null(), |u| u.as_ptr()), &callbacks, 0, 0) };
        assert!(!c.is_null(), "instantiate: {:?}", sink.messages.lock().unwrap());
        let mut trace = Vec::new();
        unsafe {
            trace.push((api.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0) as u64);
            trace.push((api.fmi2EnterInitializationMode)(c) as u64);
            trace.push((api.fmi2ExitInitializationMode)(c) as u64);
        }
        Stepped { fmu, c, id, sink, trace, ok_steps: 0 }
    }

    pub fn sink_messages(&self) -> Vec<(c_int, String, String)> {
        self.sink.messages.lock().unwrap().clone()
    }

    pub fn step(&mut self, k: usize) {
        let fmu = self.fmu;
        let h = default_step(&fmu.xml);
        let phase = self.id as f64 * 0.37 + k as f64 * 0.11;
        for v in fmu.vars.iter().filter(|v| v.causality == "input" && v.kind == "Real") {
            let start = v.start.unwrap_or(0.0);
            let x = start * (1.0 + 1e-3 * phase.sin()) + 1e-6 * (phase + v.vr as f64).cos();
            self.trace.push(unsafe { (fmu.api.fmi2SetReal)(self.c, &v.vr, 1, &x) } as u64);
        }
        let status = unsafe { (fmu.api.fmi2DoStep)(self.c, k as f64 * h, h, 1) };
        self.ok_steps += (status == OK) as usize;
        self.trace.push(status as u64);
        let outputs: Vec<c_uint> = fmu.vars.iter().filter(|v| v.causality == "output" && v.kind == "Real").map(|v| v.vr).collect();
        let mut out = vec![0.0; outputs.len()];
        self.trace.push(unsafe { (fmu.api.fmi2GetReal)(self.c, outputs.as_ptr(), outputs.len(), out.as_mut_ptr()) } as u64);
        self.trace.extend(out.iter().map(|x| x.to_bits()));
    }
}

impl Drop for Stepped<'_> {
    fn drop(&mut self) {
        unsafe { (self.fmu.api.fmi2FreeInstance)(self.c) }
    }
}

/// `threads` threads of `per_thread` instances each, stepped `steps` times concurrently, give
/// the same statuses and output bits as the same instances stepped in one thread.
pub fn threads_equal_sequential(library: &Path, description: Option<&str>, threads: u64, per_thread: u64, steps: usize) {
    let fmu = Fmu::load(library, description);
    let run = |ids: std::ops::Range<u64>| -> Vec<Vec<u64>> {
        let mut instances: Vec<Stepped> = ids.map(|id| Stepped::new(&fmu, id)).collect();
        for k in 0..steps {
            instances.iter_mut().for_each(|i| i.step(k));
        }
        // Equal traces of failed steps would prove nothing: every step must succeed.
        for i in &instances {
            assert_eq!(i.ok_steps, steps, "instance {}: {:?}", i.id, i.sink_messages());
        }
        instances.iter().map(|i| i.trace.clone()).collect()
    };
    let start = Instant::now();
    let concurrent: Vec<Vec<Vec<u64>>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..threads).map(|t| {
            let run = &run;
            s.spawn(move || run(t * per_thread..(t + 1) * per_thread))
        }).collect();
        handles.into_iter().map(|h| h.join().expect("a thread panicked")).collect()
    });
    let parallel_time = start.elapsed();
    let start = Instant::now();
    let sequential: Vec<Vec<Vec<u64>>> = (0..threads).map(|t| run(t * per_thread..(t + 1) * per_thread)).collect();
    println!("{threads} threads x {per_thread} instances x {steps} steps: concurrent {parallel_time:?}, sequential {:?}", start.elapsed());
    let ok_steps = sequential.iter().flatten().filter(|trace| trace[..3] == [0, 0, 0]).count();
    assert_eq!(ok_steps as u64, threads * per_thread, "every instance initializes");
    for (t, (a, b)) in concurrent.iter().zip(&sequential).enumerate() {
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(x == y, "thread {t}, instance {i}: the concurrent run differs from the sequential one");
        }
    }
}

/// Regression (found by the misuse fuzz on the contact FMU, seed 1088 of a 3000-case run): a
/// serialized FMU state whose values a master changed to NaN or an infinity, with the checksum
/// recomputed, was restored, and fmi2GetReal then returned -inf with fmi2OK. Such a state is
/// now refused by fmi2SetFMUstate with fmi2Error and a message, and the instance keeps its values.
pub fn crafted_non_finite_state_is_refused(library: &Path, description: Option<&str>) {
    let fmu = Fmu::load(library, description);
    let stepped = Stepped::new(&fmu, 0);
    let api = &fmu.api;
    let reals: Vec<c_uint> = fmu.vars.iter().filter(|v| v.kind == "Real").map(|v| v.vr).collect();
    let read = || {
        let mut out = vec![f64::NAN; reals.len()];
        assert_eq!(unsafe { (api.fmi2GetReal)(stepped.c, reals.as_ptr(), reals.len(), out.as_mut_ptr()) }, OK);
        out.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    };
    let before = read();
    let mut state: State = std::ptr::null_mut();
    let mut size = 0;
    unsafe {
        assert_eq!((api.fmi2GetFMUstate)(stepped.c, &mut state), OK);
        assert_eq!((api.fmi2SerializedFMUstateSize)(stepped.c, state, &mut size), OK);
    }
    let mut blob = vec![0u8; size];
    assert_eq!(unsafe { (api.fmi2SerializeFMUstate)(stepped.c, state, blob.as_mut_ptr() as *mut c_char, size) }, OK);
    // snapshot.rs: magic, version, GUID length and GUID, payload length; the payload starts with
    // machine state (u32), time (f64), stale (u8), the number of reals (u32), the reals.
    let guid_len = u32::from_le_bytes(blob[12..16].try_into().unwrap()) as usize;
    let payload = 16 + guid_len + 8;
    let (time_at, first_real_at) = (payload + 4, payload + 4 + 8 + 1 + 4);
    // Every Real in turn (the model checks some of them itself, the layer all) and the time.
    let places = std::iter::once(time_at).chain((0..reals.len()).map(|slot| first_real_at + 8 * slot));
    for (at, bad) in places.flat_map(|at| [(at, f64::NAN), (at, f64::NEG_INFINITY)]) {
        let mut crafted = blob.clone();
        crafted[at..at + 8].copy_from_slice(&bad.to_le_bytes());
        let body = crafted.len() - 8;
        let checksum = fnv1a(&crafted[..body]);
        crafted[body..].copy_from_slice(&checksum.to_le_bytes());
        let mut restored: State = std::ptr::null_mut();
        assert_eq!(unsafe { (api.fmi2DeSerializeFMUstate)(stepped.c, crafted.as_ptr() as *const c_char, crafted.len(), &mut restored) }, OK, "the blob parses");
        let count = stepped.sink_messages().len();
        assert_eq!(unsafe { (api.fmi2SetFMUstate)(stepped.c, restored) }, ERROR, "a state holding {bad} at byte {at}");
        let messages = stepped.sink_messages();
        assert!(messages[count..].iter().any(|m| m.0 == ERROR), "{messages:?}");
        assert_eq!(read(), before, "the values are unchanged");
        unsafe { (api.fmi2FreeFMUstate)(stepped.c, &mut restored) };
    }
    unsafe { (api.fmi2FreeFMUstate)(stepped.c, &mut state) };
}

/// Callbacks whose logger writes into `sink` (passed as componentEnvironment).
pub fn callbacks_logging_to(sink: &Sink) -> Callbacks {
    Callbacks {
        logger: logger as *const c_void,
        allocate: std::ptr::null(),
        free: std::ptr::null(),
        step_finished: std::ptr::null(),
        env: sink as *const Sink as *mut c_void,
    }
}

/// Replays one fuzz case in this process and asserts it finds nothing: the regression test of
/// a defect the fuzz found with that seed.
pub fn replay(library: &Path, description: Option<&str>, seed: u64) {
    let fmu = Fmu::load(library, description);
    let mut record = Record::default();
    fuzz(&fmu, seed, 1, &mut record);
    assert!(record.failures.is_empty(), "{}", record.failures.join("\n"));
}
