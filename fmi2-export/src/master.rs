//! The master's side of the FMI 2.0 C API, declared once for the project's own loaders (the
//! C-ABI test harness of the FMU crates and `rotorfmu verify`): the callback struct a master
//! passes to `fmi2Instantiate` and the signatures of the 34 functions.

use std::ffi::{c_int, c_void};

/// `fmi2Status` values and `fmi2Type` of co-simulation, as a master compares them.
pub const OK: c_int = 0;
pub const WARNING: c_int = 1;
pub const DISCARD: c_int = 2;
pub const ERROR: c_int = 3;
pub const FATAL: c_int = 4;
pub const PENDING: c_int = 5;
pub const CO_SIMULATION: c_int = 1;

/// The standard's name of a status, for messages.
pub fn status_name(s: c_int) -> String {
    match s {
        OK => "fmi2OK".into(),
        WARNING => "fmi2Warning".into(),
        DISCARD => "fmi2Discard".into(),
        ERROR => "fmi2Error".into(),
        FATAL => "fmi2Fatal".into(),
        PENDING => "fmi2Pending".into(),
        other => format!("status {other} (not an fmi2Status)"),
    }
}

pub type Component = *mut c_void;
pub type State = *mut c_void;

/// `fmi2CallbackFunctions` as a master fills it: raw pointers, so a loader can pass a
/// non-variadic stand-in for the variadic logger (on x86-64 System V a non-variadic callee reads
/// the fixed arguments of a variadic call from the same registers) and null allocators.
#[repr(C)]
pub struct Callbacks {
    pub logger: *const c_void,
    pub allocate: *const c_void,
    pub free: *const c_void,
    pub step_finished: *const c_void,
    pub env: *mut c_void,
}

/// Calls `$callback! { name: type, ... }` with the 34 `fmi2*` functions of FMI 2.0 (section
/// 2.1 and 4.2), followed by any `extra` entries; the callback macro decides how to load them.
#[macro_export]
macro_rules! with_fmi2_functions {
    ($callback:ident $(, $($extra:tt)*)?) => {
        $callback! {
            fmi2GetTypesPlatform: unsafe extern "C" fn() -> *const ::std::ffi::c_char,
            fmi2GetVersion: unsafe extern "C" fn() -> *const ::std::ffi::c_char,
            fmi2SetDebugLogging: unsafe extern "C" fn($crate::master::Component, ::std::ffi::c_int, usize, *const *const ::std::ffi::c_char) -> ::std::ffi::c_int,
            fmi2Instantiate: unsafe extern "C" fn(*const ::std::ffi::c_char, ::std::ffi::c_int, *const ::std::ffi::c_char, *const ::std::ffi::c_char, *const $crate::master::Callbacks, ::std::ffi::c_int, ::std::ffi::c_int) -> $crate::master::Component,
            fmi2FreeInstance: unsafe extern "C" fn($crate::master::Component),
            fmi2SetupExperiment: unsafe extern "C" fn($crate::master::Component, ::std::ffi::c_int, f64, f64, ::std::ffi::c_int, f64) -> ::std::ffi::c_int,
            fmi2EnterInitializationMode: unsafe extern "C" fn($crate::master::Component) -> ::std::ffi::c_int,
            fmi2ExitInitializationMode: unsafe extern "C" fn($crate::master::Component) -> ::std::ffi::c_int,
            fmi2Terminate: unsafe extern "C" fn($crate::master::Component) -> ::std::ffi::c_int,
            fmi2Reset: unsafe extern "C" fn($crate::master::Component) -> ::std::ffi::c_int,
            fmi2GetReal: unsafe extern "C" fn($crate::master::Component, *const ::std::ffi::c_uint, usize, *mut f64) -> ::std::ffi::c_int,
            fmi2GetInteger: unsafe extern "C" fn($crate::master::Component, *const ::std::ffi::c_uint, usize, *mut ::std::ffi::c_int) -> ::std::ffi::c_int,
            fmi2GetBoolean: unsafe extern "C" fn($crate::master::Component, *const ::std::ffi::c_uint, usize, *mut ::std::ffi::c_int) -> ::std::ffi::c_int,
            fmi2GetString: unsafe extern "C" fn($crate::master::Component, *const ::std::ffi::c_uint, usize, *mut *const ::std::ffi::c_char) -> ::std::ffi::c_int,
            fmi2SetReal: unsafe extern "C" fn($crate::master::Component, *const ::std::ffi::c_uint, usize, *const f64) -> ::std::ffi::c_int,
            fmi2SetInteger: unsafe extern "C" fn($crate::master::Component, *const ::std::ffi::c_uint, usize, *const ::std::ffi::c_int) -> ::std::ffi::c_int,
            fmi2SetBoolean: unsafe extern "C" fn($crate::master::Component, *const ::std::ffi::c_uint, usize, *const ::std::ffi::c_int) -> ::std::ffi::c_int,
            fmi2SetString: unsafe extern "C" fn($crate::master::Component, *const ::std::ffi::c_uint, usize, *const *const ::std::ffi::c_char) -> ::std::ffi::c_int,
            fmi2GetFMUstate: unsafe extern "C" fn($crate::master::Component, *mut $crate::master::State) -> ::std::ffi::c_int,
            fmi2SetFMUstate: unsafe extern "C" fn($crate::master::Component, $crate::master::State) -> ::std::ffi::c_int,
            fmi2FreeFMUstate: unsafe extern "C" fn($crate::master::Component, *mut $crate::master::State) -> ::std::ffi::c_int,
            fmi2SerializedFMUstateSize: unsafe extern "C" fn($crate::master::Component, $crate::master::State, *mut usize) -> ::std::ffi::c_int,
            fmi2SerializeFMUstate: unsafe extern "C" fn($crate::master::Component, $crate::master::State, *mut ::std::ffi::c_char, usize) -> ::std::ffi::c_int,
            fmi2DeSerializeFMUstate: unsafe extern "C" fn($crate::master::Component, *const ::std::ffi::c_char, usize, *mut $crate::master::State) -> ::std::ffi::c_int,
            fmi2GetDirectionalDerivative: unsafe extern "C" fn($crate::master::Component, *const ::std::ffi::c_uint, usize, *const ::std::ffi::c_uint, usize, *const f64, *mut f64) -> ::std::ffi::c_int,
            fmi2SetRealInputDerivatives: unsafe extern "C" fn($crate::master::Component, *const ::std::ffi::c_uint, usize, *const ::std::ffi::c_int, *const f64) -> ::std::ffi::c_int,
            fmi2GetRealOutputDerivatives: unsafe extern "C" fn($crate::master::Component, *const ::std::ffi::c_uint, usize, *const ::std::ffi::c_int, *mut f64) -> ::std::ffi::c_int,
            fmi2DoStep: unsafe extern "C" fn($crate::master::Component, f64, f64, ::std::ffi::c_int) -> ::std::ffi::c_int,
            fmi2CancelStep: unsafe extern "C" fn($crate::master::Component) -> ::std::ffi::c_int,
            fmi2GetStatus: unsafe extern "C" fn($crate::master::Component, ::std::ffi::c_int, *mut ::std::ffi::c_int) -> ::std::ffi::c_int,
            fmi2GetRealStatus: unsafe extern "C" fn($crate::master::Component, ::std::ffi::c_int, *mut f64) -> ::std::ffi::c_int,
            fmi2GetIntegerStatus: unsafe extern "C" fn($crate::master::Component, ::std::ffi::c_int, *mut ::std::ffi::c_int) -> ::std::ffi::c_int,
            fmi2GetBooleanStatus: unsafe extern "C" fn($crate::master::Component, ::std::ffi::c_int, *mut ::std::ffi::c_int) -> ::std::ffi::c_int,
            fmi2GetStringStatus: unsafe extern "C" fn($crate::master::Component, ::std::ffi::c_int, *mut *const ::std::ffi::c_char) -> ::std::ffi::c_int,
            $($($extra)*)?
        }
    };
}
