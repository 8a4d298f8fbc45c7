//! The controller FMU through its real C ABI against the library controller it maps
//! (rotorsim::controller, itself checked against hand-written difference equations), including
//! a communication step that is not a multiple of the sample period, the direct feedthrough of a
//! continuous law, and stepping without heap allocation.

mod common;

use common::{alloc_counter, fmu, library};

fn rig_pd() -> String {
    common::config("rig-pd-controller.toml")
}

fn signal(k: usize) -> [[f64; 2]; 2] {
    let s = |a: f64| 1e-5 * (a * k as f64).sin();
    [[s(0.37), s(0.11)], [s(0.23), -s(0.05)]]
}

/// The rig PD at 8192 Hz, driven at h = Ts and at h = 3.3 Ts: every output at every
/// communication point equals the library's, bit for bit.
#[test]
fn outputs_equal_the_library_controller_bit_for_bit() {
    let text = rig_pd();
    for h in [1.0 / 8192.0, 3.3 / 8192.0] {
        let f = fmu(&text);
        let mut lib = library(&text);
        let inputs = [f.vr("s5.rz"), f.vr("s5.ry"), f.vr("s11.rz"), f.vr("s11.ry")];
        let outputs = [f.vr("amb_de.i_z"), f.vr("amb_de.i_y"), f.vr("amb_nde.i_z"), f.vr("amb_nde.i_y")];
        let first = signal(0);
        f.initialize(&[("s5.rz", first[0][0]), ("s5.ry", first[0][1]), ("s11.rz", first[1][0]), ("s11.ry", first[1][1])]);
        lib.set_input(&first);
        lib.initialize(0.0, true);
        let mut got = [0.0; 4];
        for k in 0..3000 {
            unsafe {
                assert_eq!((f.get_real)(f.c, outputs.as_ptr(), 4, got.as_mut_ptr()), 0);
            }
            assert_eq!(&got[..], lib.output(), "h = {h}, communication point {k}");
            let u = signal(k + 1);
            let flat = [u[0][0], u[0][1], u[1][0], u[1][1]];
            unsafe {
                assert_eq!((f.set_real)(f.c, inputs.as_ptr(), 4, flat.as_ptr()), 0);
                assert_eq!((f.do_step)(f.c, k as f64 * h, h, 1), 0);
            }
            lib.set_input(&u);
            lib.step(k as f64 * h, h, 0.0, true);
        }
        assert!(got.iter().any(|i| i.abs() > 1e-3), "the controller acted: {got:?}");
    }
}

/// A continuous PD has direct feedthrough (its proportional term): a set input shows in the
/// output before any step, as the ModelStructure declares.
#[test]
fn a_continuous_law_passes_a_set_input_through_at_once() {
    let text = rig_pd().replace("sample_rate = 8192.0", "");
    let f = fmu(&text);
    f.initialize(&[]);
    let (input, output) = (f.vr("s5.rz"), f.vr("amb_de.i_z"));
    let mut lib = library(&text);
    lib.set_input(&[[2e-5, 0.0], [0.0, 0.0]]);
    lib.initialize(0.0, true);
    let mut got = 0.0;
    unsafe {
        assert_eq!((f.set_real)(f.c, &input, 1, &2e-5), 0);
        assert_eq!((f.get_real)(f.c, &output, 1, &mut got), 0);
    }
    assert_eq!(got, lib.output()[0]);
    assert!(got.abs() > 0.1, "proportional and derivative terms: {got}");
}

#[test]
fn sampled_stepping_does_not_allocate() {
    let f = fmu(&rig_pd());
    f.initialize(&[]);
    let inputs = [f.vr("s5.rz"), f.vr("s5.ry"), f.vr("s11.rz"), f.vr("s11.ry")];
    let outputs = [f.vr("amb_de.i_z"), f.vr("amb_nde.i_y")];
    let h = 1.0 / 8192.0;
    let mut out = [0.0; 2];
    unsafe {
        alloc_counter::start();
        for k in 0..5000 {
            let u = [1e-6 * (k % 7) as f64, -1e-6, 2e-6, 0.0];
            let a = (f.set_real)(f.c, inputs.as_ptr(), 4, u.as_ptr());
            let b = (f.do_step)(f.c, k as f64 * h, h, 1);
            let c = (f.get_real)(f.c, outputs.as_ptr(), 2, out.as_mut_ptr());
            if a != 0 || b != 0 || c != 0 {
                alloc_counter::stop();
                panic!("step {k} failed");
            }
        }
        assert_eq!(alloc_counter::stop(), 0, "heap allocations while stepping");
    }
}
