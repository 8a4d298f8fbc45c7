//! Drives the built `amb` shared library through its real C ABI (libloading), as a master would.
//!
//! The library is `$AMB_FMU_SO` when set (scripts/test points it at the binary packed into
//! target/fmu/amb.fmu), else the debug build `target/debug/libfmu_amb.so`.
//! The reference for the physics is the `rotorsim` library called directly with the same inputs.

use rotorsim::amb::{Amb, AmbParameters};
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::path::PathBuf;
use std::sync::Mutex;

const LIBRARY_VAR: &str = "AMB_FMU_SO";
const LIBRARY_FILE: &str = "libfmu_amb.so";
const INSTANCE_NAME: &str = "amb1";
include!("../../fmi2-export/tests/common/c_abi_harness.rs");

/// Inputs of a test run at step n: a current ramp and an orbit well inside the gap.
fn inputs(n: usize) -> [f64; 4] {
    let t = n as f64 * 1e-4;
    [2.0 * (300.0 * t).sin(), -1.5 * (170.0 * t).cos(), 2e-4 * (250.0 * t).sin(), 1.5e-4 * (250.0 * t).cos()]
}

fn run(inst: &Instance, from: usize, steps: usize) -> Vec<[f64; 2]> {
    let mut out = Vec::with_capacity(steps);
    for n in from..from + steps {
        let u = inputs(n);
        for (name, v) in ["i_z", "i_y", "rz", "ry"].iter().zip(u) {
            assert_eq!(inst.set(name, v), OK);
        }
        assert_eq!(inst.step(n as f64 * 1e-4, 1e-4), OK, "{}", inst.sink.last());
        out.push([inst.get("Fz"), inst.get("Fy")]);
    }
    out
}

/// The FMU's outputs equal the library's own result for the same inputs (the binary is an
/// optimised LTO build, the reference a test build; IEEE arithmetic gives the same bits).
#[test]
fn outputs_match_the_library_for_the_same_inputs() {
    let fmu = Fmu::load();
    let inst = Instance::new(&fmu);
    inst.init();
    let fmu_out = run(&inst, 0, 500);
    let mut amb = Amb::new(AmbParameters::thesis()).unwrap();
    amb.settle([0.0, 0.0], [0.0, 0.0]).unwrap();
    for (n, got) in fmu_out.iter().enumerate() {
        let u = inputs(n);
        amb.step([u[0], u[1]], [u[2], u[3]], 1e-4).unwrap();
        assert_eq!(*got, amb.force_on_rotor(), "step {n}");
    }
    assert!((inst.get("k_i") - 563.0).abs() < 1.0);
}

#[test]
fn illegal_call_sequences_are_refused_with_a_message() {
    let fmu = Fmu::load();
    let inst = Instance::new(&fmu);
    let api = inst.api();
    unsafe {
        inst.refused(ERROR, "doStep before initialization", || inst.step(0.0, 1e-3));
        inst.refused(ERROR, "exit before enter", || (api.fmi2ExitInitializationMode)(inst.c));
        inst.refused(ERROR, "terminate before initialization", || (api.fmi2Terminate)(inst.c));
        let vr = fmu.vr("Fz");
        let mut v = 0.0;
        inst.refused(ERROR, "get in Instantiated", || (api.fmi2GetReal)(inst.c, &vr, 1, &mut v));
        inst.init();
        inst.refused(ERROR, "setupExperiment after init", || (api.fmi2SetupExperiment)(inst.c, 0, 0.0, 0.0, 0, 0.0));
        inst.refused(ERROR, "enter twice", || (api.fmi2EnterInitializationMode)(inst.c));
        assert_eq!(inst.step(0.0, 1e-3), OK);
        assert_eq!((api.fmi2Terminate)(inst.c), OK);
        inst.refused(ERROR, "set after terminate", || inst.set("i_z", 1.0));
        inst.refused(ERROR, "doStep after terminate", || inst.step(1e-3, 1e-3));
        assert_eq!((api.fmi2GetReal)(inst.c, &vr, 1, &mut v), OK, "get after terminate is legal");
        inst.refused(ERROR, "cancelStep without asynchronous step", || (api.fmi2CancelStep)(inst.c));
        // Reset returns to Instantiated with the start values, parameters and inputs alike.
        assert_eq!((api.fmi2Reset)(inst.c), OK);
        assert_eq!(inst.set("s0", 1.0e-3), OK);
        assert_eq!(inst.set("i_z", 2.0), OK);
        assert_eq!((api.fmi2Reset)(inst.c), OK);
        inst.init();
        assert_eq!(inst.get("s0"), 1.2e-3);
        assert_eq!(inst.get("i_z"), 0.0);
        assert_eq!(inst.step(0.0, 1e-3), OK);
    }
}

#[test]
fn invalid_steps_and_values_are_refused_and_change_nothing() {
    let fmu = Fmu::load();
    let inst = Instance::new(&fmu);
    inst.init();
    assert_eq!(run(&inst, 0, 10).len(), 10);
    let before = (inst.get("Fz"), inst.get("Fy"));
    let t = 10.0 * 1e-4;
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        inst.refused(ERROR, &format!("step size {h}"), || inst.step(t, h));
    }
    inst.refused(ERROR, "communication point ahead of the FMU time", || inst.step(t + 1e-3, 1e-4));
    inst.refused(ERROR, "NaN communication point", || inst.step(f64::NAN, 1e-4));
    for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        inst.refused(ERROR, &format!("input {v}"), || inst.set("i_z", v));
    }
    inst.refused(ERROR, "fixed parameter while stepping", || inst.set("s0", 1e-3));
    inst.refused(ERROR, "output", || inst.set("Fz", 1.0));
    inst.refused(ERROR, "calculated parameter", || inst.set("k_i", 1.0));
    unsafe {
        let api = inst.api();
        let bad = 9999;
        let mut v = 0.0;
        inst.refused(ERROR, "unknown value reference", || (api.fmi2GetReal)(inst.c, &bad, 1, &mut v));
        let b = fmu.vr("saturate");
        inst.refused(ERROR, "Boolean read as Real", || (api.fmi2GetReal)(inst.c, &b, 1, &mut v));
        inst.refused(ERROR, "NULL vr", || (api.fmi2GetReal)(inst.c, std::ptr::null(), 1, &mut v));
        let vr = fmu.vr("Fz");
        inst.refused(ERROR, "NULL value", || (api.fmi2GetReal)(inst.c, &vr, 1, std::ptr::null_mut()));
        inst.refused(ERROR, "NULL value in set", || (api.fmi2SetReal)(inst.c, &vr, 1, std::ptr::null()));
        let mut s: *const c_char = std::ptr::null();
        inst.refused(ERROR, "no String variables", || (api.fmi2GetString)(inst.c, &vr, 1, &mut s));
        inst.refused(ERROR, "NULL FMUstate pointer", || (api.fmi2GetFMUstate)(inst.c, std::ptr::null_mut()));
        inst.refused(ERROR, "NULL FMUstate", || (api.fmi2SetFMUstate)(inst.c, std::ptr::null_mut()));
        inst.refused(ERROR, "no directional derivatives", || (api.fmi2GetDirectionalDerivative)(inst.c, &vr, 1, &vr, 1, &v, &mut v));
        let order = 1;
        inst.refused(ERROR, "cannot interpolate inputs", || (api.fmi2SetRealInputDerivatives)(inst.c, &vr, 1, &order, &v));
        inst.refused(ERROR, "no output derivatives", || (api.fmi2GetRealOutputDerivatives)(inst.c, &vr, 1, &order, &mut v));
        let mut status = 0;
        assert_eq!((api.fmi2GetStatus)(inst.c, 0, &mut status), DISCARD);
        let mut last = 0.0;
        assert_eq!((api.fmi2GetRealStatus)(inst.c, 2, &mut last), OK);
        assert_eq!(last, t);
        let mut terminated = 1;
        assert_eq!((api.fmi2GetBooleanStatus)(inst.c, 3, &mut terminated), OK);
        assert_eq!(terminated, 0);
        assert_eq!((api.fmi2GetIntegerStatus)(inst.c, 0, &mut status), DISCARD);
        assert_eq!((api.fmi2GetStringStatus)(inst.c, 0, &mut s), DISCARD);
        inst.refused(ERROR, "NULL status", || (api.fmi2GetRealStatus)(inst.c, 2, std::ptr::null_mut()));
        // A set of several values is refused whole when one of them is bad.
        let vrs = [fmu.vr("i_z"), fmu.vr("i_y")];
        let vals = [1.0, f64::NAN];
        inst.refused(ERROR, "one bad value of two", || (api.fmi2SetReal)(inst.c, vrs.as_ptr(), 2, vals.as_ptr()));
        assert_eq!(inst.get("i_z"), inputs(9)[0], "nothing was written");
    }
    assert_eq!((inst.get("Fz"), inst.get("Fy")), before, "state unchanged after refused calls");
    // Rounding of the communication point as fmpy produces it is accepted.
    assert_eq!(inst.step(t * (1.0 + 1e-15), 1e-4), OK);
}

#[test]
fn parameters_out_of_range_or_inconsistent_are_refused() {
    let fmu = Fmu::load();
    let inst = Instance::new(&fmu);
    inst.refused(ERROR, "negative air gap", || inst.set("s0", -1e-3));
    inst.refused(ERROR, "air gap above its maximum", || inst.set("s0", 1.0));
    unsafe {
        let api = inst.api();
        let n_c = fmu.vr("n_c");
        inst.refused(ERROR, "zero turns", || (api.fmi2SetInteger)(inst.c, &n_c, 1, &0));
        assert_eq!((api.fmi2SetInteger)(inst.c, &n_c, 1, &300), OK);
        let linearised = fmu.vr("linearised");
        assert_eq!((api.fmi2SetBoolean)(inst.c, &linearised, 1, &1), OK);
        assert_eq!((api.fmi2SetBoolean)(inst.c, &linearised, 1, &0), OK);
        let name = CString::new("x").unwrap();
        inst.refused(ERROR, "no String variables", || (api.fmi2SetString)(inst.c, &n_c, 1, &name.as_ptr()));
        // In range one by one, inconsistent together: refused at exitInitializationMode,
        // which leaves the instance in Initialization Mode so it can be corrected.
        assert_eq!(inst.set("i_g", 6.0), OK);
        assert_eq!((api.fmi2EnterInitializationMode)(inst.c), OK);
        inst.refused(ERROR, "|i_g| >= i0", || (api.fmi2ExitInitializationMode)(inst.c));
        assert!(inst.sink.last().contains("i_g"), "{}", inst.sink.last());
        assert_eq!(inst.set("i_g", 0.65), OK);
        assert_eq!((api.fmi2ExitInitializationMode)(inst.c), OK);
    }
    unsafe {
        let api = inst.api();
        let mut n = 0;
        assert_eq!((api.fmi2GetInteger)(inst.c, &fmu.vr("n_c"), 1, &mut n), OK);
        assert_eq!(n, 300);
        let mut flag = -1;
        assert_eq!((api.fmi2GetBoolean)(inst.c, &fmu.vr("saturate"), 1, &mut flag), OK);
        assert_eq!(flag, 1);
        assert_eq!((api.fmi2GetBoolean)(inst.c, &fmu.vr("linearised"), 1, &mut flag), OK);
        assert_eq!(flag, 0);
        inst.refused(ERROR, "Real read as Integer", || (api.fmi2GetInteger)(inst.c, &fmu.vr("s0"), 1, &mut n));
    }
    // n_c = 300 instead of 316 scales k_M by (300/316)^2.
    let k_m = AmbParameters { n_c: 300.0, ..AmbParameters::thesis() }.k_m();
    assert_eq!(inst.get("k_M"), k_m);
}

#[test]
fn rotor_at_the_pole_is_a_discarded_step_that_keeps_the_last_state() {
    let fmu = Fmu::load();
    let inst = Instance::new(&fmu);
    inst.init();
    run(&inst, 0, 5);
    let before = inst.get("Fz");
    // Along bearing axis 1 (at -45 deg) this is 1.8 mm cos 45 = 1.27 mm > s0 = 1.2 mm.
    assert_eq!(inst.set("rz", 1.8e-3), OK);
    inst.refused(DISCARD, "rotor beyond s0 along a bearing axis", || inst.step(5e-4, 1e-4));
    assert_eq!(inst.get("Fz"), before);
    let mut last = 0.0;
    unsafe {
        assert_eq!((inst.api().fmi2GetRealStatus)(inst.c, 2, &mut last), OK);
        assert_eq!((inst.api().fmi2Terminate)(inst.c), OK);
    }
    assert_eq!(last, 5e-4);
}

#[test]
fn instantiation_is_refused_for_bad_arguments() {
    let fmu = Fmu::load();
    let wrong = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
    assert!(Instance::with(&fmu, &wrong, None).is_none(), "wrong GUID");
    unsafe {
        let name = CString::new("x").unwrap();
        // No callbacks at all: refused without a crash (nothing to log to).
        assert!((fmu.api.fmi2Instantiate)(name.as_ptr(), 1, fmu.guid.as_ptr(), std::ptr::null(), std::ptr::null(), 0, 0).is_null());
        let sink = Sink::default();
        let callbacks = callbacks_logging_to(&sink);
        assert!((fmu.api.fmi2Instantiate)(std::ptr::null(), 1, fmu.guid.as_ptr(), std::ptr::null(), &callbacks, 0, 0).is_null());
        assert!((fmu.api.fmi2Instantiate)(name.as_ptr(), 0, fmu.guid.as_ptr(), std::ptr::null(), &callbacks, 0, 0).is_null(), "Model Exchange");
        assert!((fmu.api.fmi2Instantiate)(name.as_ptr(), 1, std::ptr::null(), std::ptr::null(), &callbacks, 0, 0).is_null(), "NULL GUID");
        assert!(sink.count() >= 3);
        // A NULL logger is never called.
        let silent = Callbacks { logger: std::ptr::null(), ..callbacks };
        assert!((fmu.api.fmi2Instantiate)(name.as_ptr(), 1, wrong.as_ptr(), std::ptr::null(), &silent, 0, 0).is_null());
        let c = (fmu.api.fmi2Instantiate)(name.as_ptr(), 1, fmu.guid.as_ptr(), std::ptr::null(), &silent, 0, 1);
        assert!(!c.is_null());
        assert_eq!((fmu.api.fmi2DoStep)(c, 0.0, 1e-3, 0), ERROR);
        (fmu.api.fmi2FreeInstance)(c);
        // NULL components are refused, and freeing NULL is harmless.
        assert_eq!((fmu.api.fmi2DoStep)(std::ptr::null_mut(), 0.0, 1e-3, 0), ERROR);
        (fmu.api.fmi2FreeInstance)(std::ptr::null_mut());
    }
}

#[test]
fn resources_are_read_from_every_uri_form() {
    let fmu = Fmu::load();
    let dir = std::env::temp_dir().join(format!("amb fmu {}", std::process::id())).join("resources");
    std::fs::create_dir_all(&dir).unwrap();
    let text = "fmu = \"amb\"\n[parameters]\ns0 = 1.0e-3\n";
    std::fs::write(dir.join("description.toml"), text).unwrap();
    let guid = CString::new(guid_of(&describe(&fmu.api, Some(text)).unwrap())).unwrap();
    assert_ne!(guid, fmu.guid);
    let path = dir.to_str().unwrap().replace(' ', "%20");
    for uri in [format!("file://{path}"), format!("file://{path}/"), format!("file:{path}"), format!("file://localhost{path}/")] {
        let inst = Instance::with(&fmu, &guid, Some(&uri)).unwrap_or_else(|| panic!("{uri}"));
        inst.init();
        assert_eq!(inst.get("s0"), 1.0e-3, "{uri}");
    }
    // The default GUID does not match this description: binary and XML would disagree.
    assert!(Instance::with(&fmu, &fmu.guid, Some(&format!("file://{path}"))).is_none());
    // A broken description is refused with the field named.
    std::fs::write(dir.join("description.toml"), "fmu = \"amb\"\n[parameters]\ns0 = \"wide\"\n").unwrap();
    let sink_msg = {
        let sink = Sink::default();
        let callbacks = callbacks_logging_to(&sink);
        let name = CString::new("x").unwrap();
        let uri = CString::new(format!("file://{path}")).unwrap();
        let c = unsafe { (fmu.api.fmi2Instantiate)(name.as_ptr(), 1, guid.as_ptr(), uri.as_ptr(), &callbacks, 0, 0) };
        assert!(c.is_null());
        sink.last()
    };
    assert!(sink_msg.contains("parameters.s0"), "{sink_msg}");
    std::fs::remove_dir_all(dir.parent().unwrap()).unwrap();
}

#[test]
fn thousand_instantiate_free_cycles() {
    let fmu = Fmu::load();
    for _ in 0..1000 {
        let inst = Instance::new(&fmu);
        inst.init();
        assert_eq!(inst.step(0.0, 1e-4), OK);
    }
}

struct SendComponent<'a>(Instance<'a>);
unsafe impl Send for SendComponent<'_> {}

#[test]
fn two_threads_give_the_same_result_as_one_after_the_other() {
    let fmu = Fmu::load();
    let sequential: Vec<Vec<[f64; 2]>> = (0..2)
        .map(|_| {
            let inst = Instance::new(&fmu);
            inst.init();
            run(&inst, 0, 2000)
        })
        .collect();
    let a = SendComponent(Instance::new(&fmu));
    let b = SendComponent(Instance::new(&fmu));
    let (ra, rb) = std::thread::scope(|s| {
        let ha = s.spawn(move || {
            let a = a;
            a.0.init();
            run(&a.0, 0, 2000)
        });
        let hb = s.spawn(move || {
            let b = b;
            b.0.init();
            run(&b.0, 0, 2000)
        });
        (ha.join().unwrap(), hb.join().unwrap())
    });
    assert_eq!(ra, sequential[0]);
    assert_eq!(rb, sequential[1]);
}

#[test]
fn fmu_state_and_its_serialization_reproduce_the_continuation_bit_for_bit() {
    let fmu = Fmu::load();
    let inst = Instance::new(&fmu);
    inst.init();
    run(&inst, 0, 100);
    let api = inst.api();
    unsafe {
        let mut state: State = std::ptr::null_mut();
        assert_eq!((api.fmi2GetFMUstate)(inst.c, &mut state), OK);
        let reference = run(&inst, 100, 300);
        assert_eq!((api.fmi2SetFMUstate)(inst.c, state), OK);
        assert_eq!(run(&inst, 100, 300), reference, "get/set state");

        // Serialize, restore into a fresh instance, continue there.
        let mut size = 0usize;
        assert_eq!((api.fmi2SerializedFMUstateSize)(inst.c, state, &mut size), OK);
        let mut blob = vec![0 as c_char; size];
        inst.refused(ERROR, "buffer too small", || (api.fmi2SerializeFMUstate)(inst.c, state, blob.as_mut_ptr(), size - 1));
        assert_eq!((api.fmi2SerializeFMUstate)(inst.c, state, blob.as_mut_ptr(), size), OK);
        let other = Instance::new(&fmu);
        let mut restored: State = std::ptr::null_mut();
        assert_eq!((api.fmi2DeSerializeFMUstate)(other.c, blob.as_ptr(), size, &mut restored), OK);
        assert_eq!((api.fmi2SetFMUstate)(other.c, restored), OK);
        assert_eq!(run(&other, 100, 300), reference, "serialized state in another instance");

        // Truncated or corrupted blobs are refused.
        let mut junk: State = std::ptr::null_mut();
        other.refused(ERROR, "truncated", || (api.fmi2DeSerializeFMUstate)(other.c, blob.as_ptr(), size / 2, &mut junk));
        let mut flipped = blob.clone();
        flipped[size - 12] ^= 1;
        other.refused(ERROR, "bit flip", || (api.fmi2DeSerializeFMUstate)(other.c, flipped.as_ptr(), size, &mut junk));
        other.refused(ERROR, "NULL blob", || (api.fmi2DeSerializeFMUstate)(other.c, std::ptr::null(), size, &mut junk));
        assert!(junk.is_null());

        // A blob from an FMU with another GUID (other parameters) is refused.
        let dir = std::env::temp_dir().join(format!("amb-other-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let text = "fmu = \"amb\"\n[parameters]\ni0 = 4.0\n";
        std::fs::write(dir.join("description.toml"), text).unwrap();
        let guid = CString::new(guid_of(&describe(&fmu.api, Some(text)).unwrap())).unwrap();
        let foreign = Instance::with(&fmu, &guid, Some(&format!("file://{}", dir.display()))).unwrap();
        foreign.refused(ERROR, "blob of another FMU", || (api.fmi2DeSerializeFMUstate)(foreign.c, blob.as_ptr(), size, &mut junk));
        assert!(foreign.sink.last().contains("GUID"), "{}", foreign.sink.last());
        foreign.refused(ERROR, "state of another FMU", || (api.fmi2SetFMUstate)(foreign.c, restored));
        std::fs::remove_dir_all(&dir).unwrap();

        // Reusing an existing state object overwrites it: restoring it now gives the later state.
        let later = [inst.get("Fz"), inst.get("Fy")];
        let previous = state;
        assert_eq!((api.fmi2GetFMUstate)(inst.c, &mut state), OK);
        assert_eq!(state, previous, "the state object was reused");
        run(&inst, 400, 10);
        assert_eq!((api.fmi2SetFMUstate)(inst.c, state), OK);
        assert_eq!([inst.get("Fz"), inst.get("Fy")], later);
        // A state of one instance is not accepted by another, and freeing clears the pointer.
        other.refused(ERROR, "state of another instance", || (api.fmi2SetFMUstate)(other.c, state));
        assert_eq!((api.fmi2FreeFMUstate)(inst.c, &mut state), OK);
        assert!(state.is_null());
        assert_eq!((api.fmi2FreeFMUstate)(inst.c, &mut state), OK, "freeing NULL state");
        assert_eq!((api.fmi2FreeFMUstate)(other.c, &mut restored), OK);
    }
}

#[test]
fn debug_logging_categories() {
    let fmu = Fmu::load();
    let inst = Instance::new(&fmu);
    let api = inst.api();
    unsafe {
        let calls = CString::new("logCalls").unwrap();
        let list = [calls.as_ptr()];
        assert_eq!((api.fmi2SetDebugLogging)(inst.c, 1, 1, list.as_ptr()), OK);
        inst.init();
        let n = inst.sink.count();
        assert_eq!(inst.step(0.0, 1e-4), OK);
        assert!(inst.sink.count() > n, "logCalls traces doStep");
        assert!(inst.sink.messages.lock().unwrap().iter().any(|m| m.1 == "logCalls"));
        let bogus = CString::new("logNothing").unwrap();
        let list = [bogus.as_ptr()];
        inst.refused(ERROR, "unknown category", || (api.fmi2SetDebugLogging)(inst.c, 1, 1, list.as_ptr()));
        inst.refused(ERROR, "NULL categories", || (api.fmi2SetDebugLogging)(inst.c, 1, 1, std::ptr::null()));
        // All categories off: call tracing stops, but an fmi2Error is still explained.
        assert_eq!((api.fmi2SetDebugLogging)(inst.c, 0, 0, std::ptr::null()), OK);
        let n = inst.sink.count();
        assert_eq!(inst.step(1e-4, 1e-4), OK);
        assert_eq!(inst.sink.count(), n, "no tracing with logging off");
        inst.refused(ERROR, "negative step with logging off", || inst.step(2e-4, -1.0));
    }
}

#[test]
fn a_message_with_percent_signs_reaches_the_logger_intact() {
    let fmu = Fmu::load();
    let dir = std::env::temp_dir().join(format!("amb-pct-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("description.toml"), "fmu = \"amb\"\n[parameters]\n\"s%d\" = 1.0\n").unwrap();
    let sink = Sink::default();
    let callbacks = callbacks_logging_to(&sink);
    let name = CString::new("x").unwrap();
    let uri = CString::new(format!("file://{}", dir.display())).unwrap();
    let c = unsafe { (fmu.api.fmi2Instantiate)(name.as_ptr(), 1, fmu.guid.as_ptr(), uri.as_ptr(), &callbacks, 0, 0) };
    assert!(c.is_null());
    // Escaped for masters that pass the message through printf (fmpy, libcosim).
    assert!(sink.last().contains("'s%%d'"), "{}", sink.last());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `cargo test` builds the cdylib into the same `deps/` folder as this test executable (it
/// does not refresh `target/debug/libfmu_amb.so`).
#[test]
fn no_step_beyond_a_defined_stop_time() {
    let fmu = Fmu::load();
    let inst = Instance::new(&fmu);
    unsafe {
        assert_eq!((inst.api().fmi2SetupExperiment)(inst.c, 0, 0.0, 0.0, 1, 1e-3), OK);
        assert_eq!((inst.api().fmi2EnterInitializationMode)(inst.c), OK);
        assert_eq!((inst.api().fmi2ExitInitializationMode)(inst.c), OK);
    }
    assert_eq!(inst.step(0.0, 5e-4), OK);
    inst.refused(ERROR, "step past stopTime", || inst.step(5e-4, 1e-3));
    // Landing on stopTime up to rounding is fine.
    assert_eq!(inst.step(5e-4, 5e-4 * (1.0 + 1e-15)), OK);
}
