//! Drives the built `contact` shared library through its real C ABI (libloading), as a master would.
//!
//! The library is `$CONTACT_FMU_SO` when set (scripts/test points it at the binary packed into
//! target/fmu/contact.fmu), else the debug build `target/debug/libfmu_contact.so`.
//! The reference for the physics is the `rotorsim` library called directly with the same inputs.

use rotorsim::contact::{Contact, ContactParameters};
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::path::PathBuf;
use std::sync::Mutex;

const LIBRARY_VAR: &str = "CONTACT_FMU_SO";
const LIBRARY_FILE: &str = "libfmu_contact.so";
const INSTANCE_NAME: &str = "contact1";
include!("../../fmi2-export/tests/common/c_abi_harness.rs");

impl Instance<'_> {
    fn set_inputs(&self, u: [f64; 5]) {
        for (name, value) in INPUTS.iter().zip(u) {
            assert_eq!(self.set(name, value), OK, "set {name}: {}", self.sink.last());
        }
    }

    fn outputs(&self) -> ([f64; 3], bool) {
        ([self.get("Fz"), self.get("Fy"), self.get("Fr")], self.get_bool("in_contact"))
    }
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
