//! The rotor FMU with its auxiliary bearing integrated inside (`[[model.contacts]]`), through the
//! C ABI: against the standalone `contact` FMU coupled by a master at a fine step, stepping in
//! persistent contact without allocation, and the failed step (`fmi2Discard`, state kept).

#[path = "../../fmu-amb/tests/common/alloc_counter.rs"]
mod alloc_counter;
mod common;

use common::fmu_loader::{library_path, FmuInstance};

const CLEARANCE: f64 = 0.8e-3;

fn config(name: &str) -> String {
    std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs").join(name)).unwrap()
}

fn rotor(name: &str) -> FmuInstance {
    FmuInstance::instantiate(&library_path("ROTOR_FMU_SO", "libfmu_rotor.so"), Some(&config(name)))
}

fn get(fmu: &FmuInstance, names: &[&str]) -> Vec<f64> {
    let refs: Vec<u32> = names.iter().map(|n| fmu.vr(n)).collect();
    let mut out = vec![0.0; refs.len()];
    unsafe { assert_eq!((fmu.get_real)(fmu.c, refs.as_ptr(), refs.len(), out.as_mut_ptr()), 0) };
    out
}

fn set(fmu: &FmuInstance, names: &[&str], values: &[f64]) {
    let refs: Vec<u32> = names.iter().map(|n| fmu.vr(n)).collect();
    unsafe { assert_eq!((fmu.set_real)(fmu.c, refs.as_ptr(), refs.len(), values.as_ptr()), 0) };
}

/// Orbit samples `(rz, ry)` at the multiples of `every` of the disk-contact rotor, internal
/// contact, communication step `h`; the unbalance eps = 0.4 mm at 180 rad/s from rest (past the
/// contact-free onset of 0.33 mm: the orbit grows into bouncing contact).
fn internal(h: f64, every: f64, samples: usize) -> Vec<[f64; 2]> {
    let fmu = rotor("disk-contact.toml");
    fmu.initialize(&[("Omega", 180.0), ("disk.eps", 0.4e-3)]);
    let per = (every / h).round() as usize;
    let mut out = Vec::new();
    let mut n = 0usize;
    for _ in 0..samples {
        for _ in 0..per {
            unsafe { assert_eq!((fmu.do_step)(fmu.c, n as f64 * h, h, 1), 0) };
            n += 1;
        }
        let y = get(&fmu, &["aux.rz", "aux.ry"]);
        out.push([y[0], y[1]]);
    }
    out
}

/// The same system as two FMUs, the disk rotor without contact and the standalone contact FMU
/// (configs/contact-disk.toml), coupled by a zero-order-hold master at step `h`.
fn co_simulated(h: f64, every: f64, samples: usize) -> Vec<[f64; 2]> {
    let rotor = rotor("disk.toml");
    rotor.initialize(&[("Omega", 180.0), ("disk.eps", 0.4e-3)]);
    let contact = FmuInstance::instantiate(&library_path("CONTACT_FMU_SO", "libfmu_contact.so"), Some(&config("contact-disk.toml")));
    contact.initialize(&[("Omega", 180.0)]);
    let per = (every / h).round() as usize;
    let motion = [rotor.vr("aux.rz"), rotor.vr("aux.ry"), rotor.vr("aux.vz"), rotor.vr("aux.vy")];
    let contact_in = [contact.vr("rz"), contact.vr("ry"), contact.vr("vz"), contact.vr("vy")];
    let contact_out = [contact.vr("Fz"), contact.vr("Fy")];
    let force_in = [rotor.vr("aux.Fz"), rotor.vr("aux.Fy")];
    let (mut m, mut f) = ([0.0; 4], [0.0; 2]);
    let mut out = Vec::new();
    let mut n = 0usize;
    unsafe {
        for _ in 0..samples {
            for _ in 0..per {
                assert_eq!((rotor.get_real)(rotor.c, motion.as_ptr(), 4, m.as_mut_ptr()), 0);
                assert_eq!((contact.set_real)(contact.c, contact_in.as_ptr(), 4, m.as_ptr()), 0);
                assert_eq!((contact.get_real)(contact.c, contact_out.as_ptr(), 2, f.as_mut_ptr()), 0);
                assert_eq!((rotor.set_real)(rotor.c, force_in.as_ptr(), 2, f.as_ptr()), 0);
                assert_eq!((rotor.do_step)(rotor.c, n as f64 * h, h, 1), 0);
                assert_eq!((contact.do_step)(contact.c, n as f64 * h, h, 1), 0);
                n += 1;
            }
            assert_eq!((rotor.get_real)(rotor.c, motion.as_ptr(), 2, m.as_mut_ptr()), 0);
            out.push([m[0], m[1]]);
        }
    }
    out
}

fn largest_difference(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    a.iter().zip(b).map(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1])).fold(0.0, f64::max)
}

#[test]
fn internal_contact_agrees_with_the_contact_fmu_through_a_master_at_a_fine_step() {
    // 0.12 s: the orbit grows into the ring at ~0.06 s and bounces a few times.
    let (every, samples) = (2e-3, 60);
    let reference = internal(1e-4, every, samples);
    let touched = reference.iter().any(|p| p[0].hypot(p[1]) > 0.99 * CLEARANCE);
    assert!(touched, "the scenario must reach the ring");
    // The master holds the contact force over each step: an O(h) error (energy injected at
    // each impact, docs/CONTACT.md), so the difference must shrink with h towards the internal
    // solution. Measured: 0.151, 0.057, 0.0153 of s_c.
    let mut differences = Vec::new();
    for h in [1e-6, 2e-7, 5e-8] {
        let cosim = co_simulated(h, every, samples);
        let d = largest_difference(&cosim, &reference);
        println!("co-simulation h = {h:e} vs internal contact (h = 1e-4): largest orbit difference {d:.3e} m ({:.2e} of s_c)", d / CLEARANCE);
        differences.push(d);
    }
    assert!(differences[1] < differences[0] / 2.0 && differences[2] < differences[1] / 2.0, "no convergence: {differences:?}");
    assert!(differences[2] < 0.02 * CLEARANCE, "{differences:?}");
}

#[test]
fn internal_contact_gives_the_same_trajectory_for_communication_steps_from_1e_5_to_1e_2() {
    let (every, samples) = (1e-2, 20);
    let reference = internal(1e-5, every, samples);
    for h in [1e-4, 1e-3, 1e-2] {
        let d = largest_difference(&internal(h, every, samples), &reference);
        println!("h = {h:e}: largest orbit difference to h = 1e-5 over 0.2 s: {d:.3e} m ({:.2e} of s_c)", d / CLEARANCE);
        // The splitting error at the FMU's default sub-step phase 0.1: the library test measures
        // 1.9e-4 s_c at phase 0.05 and second order, so ~7.6e-4 s_c is expected here (measured
        // 7.6e-4); the bound leaves room for rounding that differs between CPUs in this bouncing
        // motion.
        assert!(d < 2e-3 * CLEARANCE, "{d}");
    }
}

/// Persistent bouncing and rubbing (eps = 0.4 mm at 180 rad/s): once the sub-step ladder's
/// matrices are cached, `fmi2SetReal` + `fmi2DoStep` + `fmi2GetReal` allocate nothing.
#[test]
fn stepping_in_persistent_contact_does_not_allocate() {
    let fmu = rotor("disk-contact.toml");
    fmu.initialize(&[("Omega", 180.0), ("disk.eps", 0.4e-3)]);
    let eps = [fmu.vr("disk.eps")];
    let outputs = [fmu.vr("aux.rz"), fmu.vr("aux.ry"), fmu.vr("aux.Fcz"), fmu.vr("aux.Fr")];
    let in_contact = [fmu.vr("aux.in_contact")];
    let h = 1e-3;
    let mut out = [0.0; 4];
    let mut contact_flag = [0i32];
    let mut contact_steps = 0;
    unsafe {
        let get_boolean: unsafe extern "C" fn(*mut std::ffi::c_void, *const u32, usize, *mut i32) -> i32 = {
            let lib = libloading::Library::new(library_path("ROTOR_FMU_SO", "libfmu_rotor.so")).unwrap();
            let f = *lib.get(b"fmi2GetBoolean\0").unwrap();
            std::mem::forget(lib);
            f
        };
        // Warm-up: the orbit grows into the ring; the ladder's step matrices get cached.
        for n in 0..1000 {
            assert_eq!((fmu.do_step)(fmu.c, n as f64 * h, h, 1), 0);
        }
        alloc_counter::start();
        for n in 1000..3000 {
            let a = (fmu.set_real)(fmu.c, eps.as_ptr(), 1, [0.4e-3].as_ptr());
            let b = (fmu.do_step)(fmu.c, n as f64 * h, h, 1);
            let c = (fmu.get_real)(fmu.c, outputs.as_ptr(), 4, out.as_mut_ptr());
            let d = get_boolean(fmu.c, in_contact.as_ptr(), 1, contact_flag.as_mut_ptr());
            if a != 0 || b != 0 || c != 0 || d != 0 {
                alloc_counter::stop();
                panic!("step {n} failed");
            }
            contact_steps += (out[3] > 0.0) as usize;
        }
        assert_eq!(alloc_counter::stop(), 0, "heap allocations while stepping in contact");
    }
    // Bouncing contact: measured 96 of 2000 communication points with the journal in the ring.
    println!("{contact_steps} of 2000 communication points in contact");
    assert!(contact_steps > 0, "the run must include contact");
    assert!(out.iter().all(|x| x.is_finite()));
}

/// A step the contact law cannot describe (a 10 MN push drives the journal beyond the
/// Keogh-Cole range) returns fmi2Discard (2) and keeps the last good state (FMI 2.0: after a
/// discarded step the master may only read, reset or terminate).
#[test]
fn a_step_beyond_the_contact_law_is_discarded_and_keeps_the_state() {
    let fmu = rotor("disk-contact.toml");
    fmu.initialize(&[("Omega", 180.0)]);
    let h = 1e-3;
    let names = ["aux.rz", "aux.ry", "aux.vz", "aux.vy", "aux.Fcz", "phi"];
    unsafe {
        for n in 0..10 {
            set(&fmu, &["aux.Fz"], &[200.0]);
            assert_eq!((fmu.do_step)(fmu.c, n as f64 * h, h, 1), 0);
        }
        let before = get(&fmu, &names);
        set(&fmu, &["aux.Fz"], &[1e7]);
        assert_eq!((fmu.do_step)(fmu.c, 10.0 * h, h, 1), 2, "fmi2Discard expected");
        let after = get(&fmu, &names);
        assert_eq!(before, after, "the state must be the last good one");
        assert!(after.iter().all(|x| x.is_finite()));
    }
}

/// The rig FMU with its NDE bearing (configs/rig-contact.toml, 20 modes) through the C ABI at
/// 8192 Hz, on PD-equivalent bearings closed by this master (1 MN/m, 3500 N s/m on the sensors
/// s5 -> amb_de, s11 -> amb_nde, thesis 2.43): a 3 kN push at the NDE magnet (static deflection
/// beyond the 0.825 mm clearance) drives node 15 into its ring, not spinning. The motion stays in
/// the z plane, so whenever in contact the force is purely radial along -z (no slip, no friction).
/// Measured: node 15 keeps chattering on the ring (in contact at 3454 of the 4096 points, 0.5 s):
/// the hysteretic law hardly damps slow impacts (restitution -> 1 as the impact speed -> 0)
/// and the free rig's bending modes have no damping of their own.
#[test]
fn the_rig_fmu_pushed_into_its_nde_bearing_gets_a_radial_contact_force() {
    let fmu = rotor("rig-contact.toml");
    fmu.initialize(&[("Omega", 0.0)]);
    let h = 1.0 / 8192.0;
    let sensors = ["s5.rz", "s5.ry", "s5.vz", "s5.vy", "s11.rz", "s11.ry", "s11.vz", "s11.vy"];
    let names = ["nde.rz", "nde.ry", "nde.Fcz", "nde.Fcy", "nde.Fr"];
    let (k, d) = (1e6, 3500.0);
    let (mut in_contact, mut peak) = (0, 0.0f64);
    unsafe {
        for n in 0..4096 {
            let s = get(&fmu, &sensors);
            let f = [-(k * s[0] + d * s[2]), -(k * s[1] + d * s[3]), -(k * s[4] + d * s[6]) + 3000.0, -(k * s[5] + d * s[7])];
            set(&fmu, &["amb_de.Fz", "amb_de.Fy", "amb_nde.Fz", "amb_nde.Fy"], &f);
            assert_eq!((fmu.do_step)(fmu.c, n as f64 * h, h, 1), 0);
            let y = get(&fmu, &names);
            assert!(y.iter().all(|x| x.is_finite()));
            if y[4] > 0.0 {
                in_contact += 1;
                peak = peak.max(y[4]);
                // The degenerate z/y mode pairs mix the planes to rounding (~1e-16 m).
                assert!(y[0] > 0.825e-3 && y[1].abs() < 1e-12 * y[0], "{y:?}");
                assert!((y[2] + y[4]).abs() <= 1e-9 * y[4] && y[3].abs() <= 1e-9 * y[4], "radial along -z: {y:?}");
            }
        }
    }
    println!("rig: in contact at {in_contact} of 4096 points, peak Fr {peak:.0} N");
    assert!(in_contact > 0);
}

/// fmi2GetFMUstate in bouncing contact, 200 steps on, fmi2SetFMUstate back and the same 200 steps
/// again: the continuation is bit-identical (contact outputs included), since the contact
/// stepper's only state is the rotor's plus its bookkeeping and what its event location keeps of
/// the last kicks (all serialised).
#[test]
fn the_fmu_state_round_trip_in_contact_repeats_the_run_exactly() {
    let fmu = rotor("disk-contact.toml");
    fmu.initialize(&[("Omega", 180.0), ("disk.eps", 0.4e-3)]);
    let h = 1e-3;
    let names = ["aux.rz", "aux.ry", "aux.vz", "aux.vy", "aux.Fcz", "aux.Fcy", "aux.Fr", "phi"];
    type SetState = unsafe extern "C" fn(*mut std::ffi::c_void, *mut std::ffi::c_void) -> i32;
    let lib = unsafe { libloading::Library::new(library_path("ROTOR_FMU_SO", "libfmu_rotor.so")).unwrap() };
    let set_state: SetState = unsafe { *lib.get(b"fmi2SetFMUstate\0").unwrap() };
    let run = |from: usize| {
        let mut out = Vec::new();
        for n in from..from + 200 {
            unsafe { assert_eq!((fmu.do_step)(fmu.c, n as f64 * h, h, 1), 0) };
            out.push(get(&fmu, &names));
        }
        out
    };
    run(0);
    run(200);
    run(400);
    let mut state = std::ptr::null_mut();
    unsafe { assert_eq!((fmu.get_fmu_state)(fmu.c, &mut state), 0) };
    let first = run(600);
    assert!(first.iter().any(|y| y[6] > 0.0), "the continuation must include contact");
    unsafe { assert_eq!(set_state(fmu.c, state), 0) };
    let second = run(600);
    assert_eq!(first, second);
    type FreeState = unsafe extern "C" fn(*mut std::ffi::c_void, *mut *mut std::ffi::c_void) -> i32;
    let free_state: FreeState = unsafe { *lib.get(b"fmi2FreeFMUstate\0").unwrap() };
    unsafe { assert_eq!(free_state(fmu.c, &mut state), 0) };
}
