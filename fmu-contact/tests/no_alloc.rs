//! `fmi2SetReal` + `fmi2DoStep` + `fmi2GetReal` allocate nothing on the heap (the Model trait's
//! contract), in and out of contact, with the Keogh-Cole Newton solve on every evaluation. The
//! test executable interposes the C allocator and counts the stepping thread's calls.

#[path = "../../fmu-amb/tests/common/alloc_counter.rs"]
mod alloc_counter;
#[path = "../../fmi2-export/tests/common/fmu_loader.rs"]
mod fmu_loader;

use fmu_loader::{library_path, FmuInstance};

#[test]
fn stepping_does_not_allocate() {
    let fmu = FmuInstance::instantiate(&library_path("CONTACT_FMU_SO", "libfmu_contact.so"), None);
    fmu.initialize(&[]);
    let inputs = [fmu.vr("rz"), fmu.vr("ry"), fmu.vr("vz"), fmu.vr("vy"), fmu.vr("Omega")];
    let outputs = [fmu.vr("Fz"), fmu.vr("Fy"), fmu.vr("Fr")];
    unsafe {
        // The interposer must see the FMU's allocations at all, or the zero below means nothing.
        alloc_counter::start();
        let mut state = std::ptr::null_mut();
        assert_eq!((fmu.get_fmu_state)(fmu.c, &mut state), 0);
        assert!(alloc_counter::stop() > 0, "the malloc interposer does not see the FMU's allocations");

        let mut out = [0.0; 3];
        let mut contacts = 0;
        alloc_counter::start();
        for n in 0..10_000 {
            // An orbit of radius 0.8 .. 0.85 mm around the 0.825 mm clearance.
            let phase = n as f64 * 1e-3;
            let radius = 0.825e-3 + 25e-6 * (7.0 * phase).sin();
            let u = [radius * phase.cos(), radius * phase.sin(), -0.1 * phase.sin(), 0.1 * phase.cos(), 150.0];
            let a = (fmu.set_real)(fmu.c, inputs.as_ptr(), 5, u.as_ptr());
            let b = (fmu.do_step)(fmu.c, n as f64 * 1e-5, 1e-5, 1);
            let d = (fmu.get_real)(fmu.c, outputs.as_ptr(), 3, out.as_mut_ptr());
            if a != 0 || b != 0 || d != 0 {
                alloc_counter::stop();
                panic!("step {n} failed");
            }
            contacts += (out[2] > 0.0) as usize;
        }
        assert_eq!(alloc_counter::stop(), 0, "heap allocations while stepping");
        assert!(contacts > 1000 && contacts < 9000, "the run must cover contact and free flight: {contacts}");
    }
}
