//! The export layer with a toy model, called through the same generic functions the exported C
//! symbols use: what the amb FMU cannot exercise (a panic inside the model, direct feedthrough
//! in the ModelStructure, tunable parameters).

use fmi2_export::ffi;
use fmi2_export::instance::{Call, MachineState};
use fmi2_export::variables::{Kind, Value};
use fmi2_export::{Decl, Model, ModelInfo, RealVar, StepError, TableBuilder, Values, VariableTable};
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::sync::Mutex;

/// y = gain * u (feedthrough), integral z' = u; panics when u = 13 (a stand-in for any bug).
struct Toy {
    gain: RealVar,
    u: RealVar,
    y: RealVar,
    z: RealVar,
    integral: f64,
}

impl Model for Toy {
    type Config = ();
    const MODEL_IDENTIFIER: &'static str = "toy";

    fn info(_: &()) -> ModelInfo {
        ModelInfo {
            model_name: "toy".into(),
            model_identifier: "toy",
            description: "test model".into(),
            version: "1",
            default_step: 0.1,
            default_stop: 1.0,
            description_digest: None,
        }
    }

    fn declare(_: &()) -> Result<(VariableTable, Self), String> {
        let mut t = TableBuilder::new();
        let gain = t.real(Decl::parameter("gain", "").tunable().start(2.0).range(-10.0, 10.0));
        let u = t.real(Decl::input("u", "").start(0.0));
        let y = t.real(Decl::output("y", "").feedthrough(&["u"]).initially_depends_on(&["gain", "u"]));
        let z = t.real(Decl::output("z", "").initially_depends_on::<&str>(&[]));
        Ok((t.build(), Toy { gain, u, y, z, integral: 0.0 }))
    }

    fn initialize(&mut self, v: &mut Values) -> Result<(), String> {
        v[self.y] = v[self.gain] * v[self.u];
        v[self.z] = self.integral;
        Ok(())
    }

    fn update_outputs(&mut self, v: &mut Values) -> Result<(), String> {
        v[self.y] = v[self.gain] * v[self.u];
        Ok(())
    }

    fn do_step(&mut self, v: &mut Values, _time: f64, step: f64) -> Result<(), StepError> {
        if v[self.u] == 13.0 {
            panic!("unlucky input");
        }
        if v[self.u] < 0.0 {
            return Err(StepError::Discard("negative input".into()));
        }
        self.integral += v[self.u] * step;
        v[self.z] = self.integral;
        v[self.y] = v[self.gain] * v[self.u];
        Ok(())
    }

    fn state_len(&self) -> usize {
        1
    }
    fn save_state(&self, out: &mut [f64]) {
        out[0] = self.integral;
    }
    fn restore_state(&mut self, _: &Values, state: &[f64]) -> Result<(), String> {
        self.integral = state[0];
        Ok(())
    }
}

static MESSAGES: Mutex<Vec<String>> = Mutex::new(Vec::new());

unsafe extern "C" fn logger(_env: *mut c_void, _name: *const c_char, _status: c_int, _category: *const c_char, message: *const c_char) {
    MESSAGES.lock().unwrap().push(CStr::from_ptr(message).to_string_lossy().into_owned());
}

fn instantiate() -> ffi::Component {
    let (definition, _) = fmi2_export::instance::define::<Toy>(None).unwrap();
    let callbacks = ffi::CallbackFunctions {
        // SAFETY (test): a non-variadic callee for a call without variadic arguments (x86-64 SysV).
        logger: Some(unsafe { std::mem::transmute::<*const (), fmi2_export::instance::LoggerFn>(logger as *const ()) }),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    let name = CString::new("toy").unwrap();
    let guid = CString::new(definition.guid).unwrap();
    let c = unsafe { ffi::instantiate::<Toy>(name.as_ptr(), 1, guid.as_ptr(), std::ptr::null(), &callbacks, 0, 0) };
    assert!(!c.is_null());
    c
}

fn set_real(c: ffi::Component, vr: u32, x: f64) -> c_int {
    unsafe { ffi::set::<Toy, f64>(c, "fmi2SetReal", &vr, 1, &x, Value::Real) }
}

fn get_real(c: ffi::Component, vr: u32) -> f64 {
    let mut x = f64::NAN;
    let status = unsafe {
        ffi::get::<Toy, f64>(c, "fmi2GetReal", Kind::Real, &vr, 1, &mut x, |v| match v {
            Value::Real(x) => x,
            _ => unreachable!(),
        })
    };
    assert_eq!(status, 0);
    x
}

fn state_of(c: ffi::Component) -> MachineState {
    unsafe { (*(c as *mut fmi2_export::instance::Instance<Toy>)).state }
}

const GAIN: u32 = 0;
const U: u32 = 1;

#[test]
fn a_panic_in_the_model_becomes_fmi2_error_and_never_unwinds_into_c() {
    let c = instantiate();
    unsafe {
        assert_eq!(ffi::simple::<Toy>(c, Call::EnterInitializationMode), 0);
        assert_eq!(ffi::simple::<Toy>(c, Call::ExitInitializationMode), 0);
        assert_eq!(set_real(c, U, 13.0), 0);
        assert_eq!(ffi::do_step::<Toy>(c, 0.0, 0.1, 0), 3);
        assert_eq!(state_of(c), MachineState::Error);
        assert!(MESSAGES.lock().unwrap().iter().any(|m| m.contains("internal error") && m.contains("unlucky input")));
        // In the Error state only diagnostics, reset and free are legal.
        assert_eq!(ffi::do_step::<Toy>(c, 0.0, 0.1, 0), 3);
        assert_eq!(ffi::simple::<Toy>(c, Call::Reset), 0);
        assert_eq!(state_of(c), MachineState::Instantiated);
        ffi::free_instance::<Toy>(c);
    }
}

#[test]
fn discard_keeps_the_state_and_tunable_parameters_can_change_while_stepping() {
    let c = instantiate();
    unsafe {
        assert_eq!(ffi::simple::<Toy>(c, Call::EnterInitializationMode), 0);
        assert_eq!(ffi::simple::<Toy>(c, Call::ExitInitializationMode), 0);
        assert_eq!(set_real(c, U, 1.0), 0);
        assert_eq!(ffi::do_step::<Toy>(c, 0.0, 0.5, 0), 0);
        // gain is tunable: settable while stepping, within its range only.
        assert_eq!(set_real(c, GAIN, 3.0), 0);
        assert_eq!(set_real(c, GAIN, 30.0), 3);
        assert_eq!(ffi::do_step::<Toy>(c, 0.5, 0.5, 0), 0);
        let mut y = [0.0; 2];
        let status = ffi::get::<Toy, f64>(c, "fmi2GetReal", Kind::Real, [2, 3].as_ptr(), 2, y.as_mut_ptr(), |v| match v {
            Value::Real(x) => x,
            _ => unreachable!(),
        });
        assert_eq!(status, 0);
        assert_eq!(y, [3.0, 1.0]);
        // Direct feedthrough: a set input shows in y at once, without a step; z waits for one.
        assert_eq!(set_real(c, U, 5.0), 0);
        assert_eq!(get_real(c, 2), 15.0);
        assert_eq!(get_real(c, 3), 1.0);
        assert_eq!(set_real(c, U, -1.0), 0);
        assert_eq!(ffi::do_step::<Toy>(c, 1.0, 0.5, 0), 2);
        assert_eq!(state_of(c), MachineState::StepFailed);
        let mut last = 0.0;
        assert_eq!(ffi::status::<Toy, f64>(c, "fmi2GetRealStatus", 2, &mut last, ffi::last_successful_time::<Toy>), 0);
        assert_eq!(last, 1.0);
        assert_eq!(ffi::simple::<Toy>(c, Call::Terminate), 0);
        ffi::free_instance::<Toy>(c);
    }
}

#[test]
fn model_structure_lists_feedthrough_and_initial_dependencies_exactly() {
    let (definition, _) = fmi2_export::instance::define::<Toy>(None).unwrap();
    let xml = definition.xml;
    // Indices are 1-based: gain = 1, u = 2, y = 3, z = 4.
    let outputs = &xml[xml.find("<Outputs>").unwrap()..xml.find("</Outputs>").unwrap()];
    assert!(outputs.contains("<Unknown index=\"3\" dependencies=\"2\"/>"), "{outputs}");
    assert!(outputs.contains("<Unknown index=\"4\" dependencies=\"\"/>"), "{outputs}");
    let initial = &xml[xml.find("<InitialUnknowns>").unwrap()..xml.find("</InitialUnknowns>").unwrap()];
    assert!(initial.contains("<Unknown index=\"3\" dependencies=\"1 2\"/>"), "{initial}");
    assert!(initial.contains("<Unknown index=\"4\" dependencies=\"\"/>"), "{initial}");
    assert!(xml.contains("causality=\"parameter\" variability=\"tunable\" initial=\"exact\""));
    // The generated documentation names the same feedthrough.
    let doc = fmi2_export::description::documentation_html(&definition.info, &definition.table, &definition.guid);
    assert!(doc.contains("Direct feedthrough") && doc.contains("<code>y</code> on <code>u</code>"), "{doc}");
    assert!(!doc.contains("<code>z</code> on"), "z depends on the state only");
}

#[test]
fn guid_is_a_pure_function_of_the_description() {
    let guid = |text: Option<&str>| fmi2_export::instance::define::<Toy>(text).unwrap().0.guid;
    let plain = "fmu = \"toy\"\n";
    assert_eq!(guid(Some(plain)), guid(Some(plain)));
    // Any change of the description (here a start value) changes the GUID ...
    assert_ne!(guid(Some(plain)), guid(Some("fmu = \"toy\"\n[parameters]\ngain = 3.0\n")));
    // ... and so does one that reaches no variable: the description's digest is in the XML.
    assert_ne!(guid(Some(plain)), guid(Some("fmu = \"toy\"\n# a comment\n")));
    assert_ne!(guid(None), guid(Some(plain)));
    assert_eq!(guid(None).len(), 38);
}
