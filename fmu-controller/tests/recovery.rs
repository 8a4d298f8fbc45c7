//! The controller FMU with `[model.recovery]` (configs/disk-recovery-controller.toml) through its
//! C ABI against the library controller it maps (rotorsim::controller with rotorsim::recovery,
//! checked on synthetic signals in rotorsim/tests/recovery.rs): currents and status outputs bit
//! for bit, at a communication step equal to the sample period and at one that is not a
//! multiple of it; a non-finite rotor angle refused with an error; no allocation while stepping.

mod common;

use common::{alloc_counter, fmu, library};

fn disk_recovery() -> String {
    common::config("disk-recovery-controller.toml")
}

/// A rub at the rotating-frame angle 0.3 rad, |w| = 0.78 mm > s_t, at Omega = 180 rad/s: the
/// station-frame displacement and the rotor angle at time t.
fn rub(t: f64) -> ([f64; 2], f64) {
    let phi = 180.0 * t;
    let a = phi + 0.3;
    ([0.78e-3 * a.cos(), 0.78e-3 * a.sin()], phi)
}

#[test]
fn recovery_outputs_equal_the_library_bit_for_bit() {
    let text = disk_recovery();
    for h in [1.0 / 8192.0, 3.3 / 8192.0] {
        let f = fmu(&text);
        let mut lib = library(&text);
        let inputs = [f.vr("aux.rz"), f.vr("aux.ry"), f.vr("phi")];
        let names = ["disk.Fz", "disk.Fy", "recovery.state", "recovery.attempts", "recovery.force", "recovery.force_phase"];
        let outputs: Vec<u32> = names.iter().map(|n| f.vr(n)).collect();
        let (q, phi) = rub(0.0);
        f.initialize(&[("aux.rz", q[0]), ("aux.ry", q[1]), ("phi", phi)]);
        lib.set_input(&[q]);
        lib.set_phi(phi);
        lib.initialize(0.0, true);
        let mut got = [0.0; 6];
        let steps = (2.0 / h) as usize;
        for k in 0..steps {
            unsafe {
                assert_eq!((f.get_real)(f.c, outputs.as_ptr(), 6, got.as_mut_ptr()), 0);
            }
            let r = lib.recovery().unwrap();
            let expected = [
                lib.output()[0],
                lib.output()[1],
                r.state() as i32 as f64,
                f64::from(r.attempts()),
                r.amplitude(),
                if r.amplitude() > 0.0 { r.force_phase() } else { 0.0 },
            ];
            assert_eq!(got, expected, "h = {h}, communication point {k}");
            let (q, phi) = rub((k + 1) as f64 * h);
            unsafe {
                assert_eq!((f.set_real)(f.c, inputs.as_ptr(), 3, [q[0], q[1], phi].as_ptr()), 0);
                assert_eq!((f.do_step)(f.c, k as f64 * h, h, 1), 0);
            }
            lib.set_input(&[q]);
            lib.set_phi(phi);
            lib.step(k as f64 * h, h, 0.0, true);
        }
        // Detected at 0.25 s, recovering from 0.625 s: by 2 s the force ramp has acted.
        assert_eq!(got[2], 3.0, "recovering: {got:?}");
        assert!(got[4] >= 300.0 && got[0].hypot(got[1]) > 300.0, "{got:?}");
    }
}

#[test]
fn a_non_finite_rotor_angle_is_an_error() {
    let f = fmu(&disk_recovery());
    f.initialize(&[]);
    let phi = f.vr("phi");
    let h = 1.0 / 8192.0;
    unsafe {
        // Refused at the set (fmi2Error = 3) or, if accepted, at the step; never a panic.
        let set = (f.set_real)(f.c, &phi, 1, &f64::NAN);
        let step = (f.do_step)(f.c, 0.0, h, 1);
        assert!(set == 3 || step == 3, "set {set}, step {step}");
    }
}

#[test]
fn recovery_stepping_does_not_allocate() {
    let f = fmu(&disk_recovery());
    f.initialize(&[]);
    let inputs = [f.vr("aux.rz"), f.vr("aux.ry"), f.vr("phi")];
    let outputs = [f.vr("disk.Fz"), f.vr("recovery.force")];
    let h = 1.0 / 8192.0;
    let mut out = [0.0; 2];
    unsafe {
        alloc_counter::start();
        for k in 0..12000 {
            let (q, phi) = rub(k as f64 * h);
            let a = (f.set_real)(f.c, inputs.as_ptr(), 3, [q[0], q[1], phi].as_ptr());
            let b = (f.do_step)(f.c, k as f64 * h, h, 1);
            let c = (f.get_real)(f.c, outputs.as_ptr(), 2, out.as_mut_ptr());
            if a != 0 || b != 0 || c != 0 {
                alloc_counter::stop();
                panic!("step {k} failed");
            }
        }
        assert_eq!(alloc_counter::stop(), 0, "heap allocations while stepping");
    }
    assert!(out[1] > 0.0, "the recovery acted: {out:?}");
}
