//! `fmi2SetReal` + `fmi2DoStep` + `fmi2GetReal` of the rotor FMU at a fixed speed and step allocate
//! nothing (DEVELOPERS.md target): the step matrices are cached, the buffers preallocated.

#[path = "../../fmu-amb/tests/common/alloc_counter.rs"]
mod alloc_counter;
mod common;

use common::{ross_check_with_modes, rotor};

#[test]
fn stepping_at_fixed_speed_does_not_allocate() {
    let fmu = rotor(&ross_check_with_modes(20), 300.0);
    let inputs = [fmu.vr("disk.Fz"), fmu.vr("disk.Fy"), fmu.vr("disk.eps")];
    let outputs = [fmu.vr("nde.rz"), fmu.vr("nde.ry"), fmu.vr("disk.vz"), fmu.vr("phi")];
    let h = 1.0 / 8192.0;
    let mut out = [0.0; 4];
    unsafe {
        // First step computes the step matrices (allowed to allocate).
        assert_eq!((fmu.do_step)(fmu.c, 0.0, h, 1), 0);
        alloc_counter::start();
        for n in 1..5000 {
            let u = [10.0 * (n % 13) as f64, -5.0, 1e-5];
            let a = (fmu.set_real)(fmu.c, inputs.as_ptr(), 3, u.as_ptr());
            let b = (fmu.do_step)(fmu.c, n as f64 * h, h, 1);
            let c = (fmu.get_real)(fmu.c, outputs.as_ptr(), 4, out.as_mut_ptr());
            if a != 0 || b != 0 || c != 0 {
                alloc_counter::stop();
                panic!("step {n} failed");
            }
        }
        assert_eq!(alloc_counter::stop(), 0, "heap allocations while stepping");
    }
    assert!(out.iter().all(|x| x.is_finite()) && out[0] != 0.0);
}

/// A run-up (the speed changes at every step) allocates nothing either once the speed table is
/// built: the first changing-speed step builds it; the ramp then interpolates.
#[test]
fn a_run_up_does_not_allocate_after_the_first_ramp_step() {
    let fmu = rotor(&ross_check_with_modes(20), 0.0);
    let omega = [fmu.vr("Omega")];
    let outputs = [fmu.vr("nde.rz"), fmu.vr("nde.ry"), fmu.vr("disk.vz"), fmu.vr("phi")];
    let h = 1.0 / 8192.0;
    let mut out = [0.0; 4];
    unsafe {
        for n in 0..2 {
            assert_eq!((fmu.set_real)(fmu.c, omega.as_ptr(), 1, [0.1 * n as f64].as_ptr()), 0);
            assert_eq!((fmu.do_step)(fmu.c, n as f64 * h, h, 1), 0);
        }
        alloc_counter::start();
        for n in 2..5000 {
            // 0 -> 500 rad/s in 0.6 s, inside the default table (Omega_max = 1000 rad/s).
            let a = (fmu.set_real)(fmu.c, omega.as_ptr(), 1, [0.1 * n as f64].as_ptr());
            let b = (fmu.do_step)(fmu.c, n as f64 * h, h, 1);
            let c = (fmu.get_real)(fmu.c, outputs.as_ptr(), 4, out.as_mut_ptr());
            if a != 0 || b != 0 || c != 0 {
                alloc_counter::stop();
                panic!("step {n} failed");
            }
        }
        assert_eq!(alloc_counter::stop(), 0, "heap allocations during the run-up");
    }
    assert!((out[3] - (0..5000).map(|n| 0.1 * n as f64 * h).sum::<f64>()).abs() < 1e-9);
}
