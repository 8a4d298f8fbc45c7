//! Cost of one co-simulation step of the contact FMU through its C ABI, against the library.
//!
//! Per step: `fmi2SetReal` (5 inputs in one call, which also recomputes the feedthrough),
//! `fmi2DoStep`, `fmi2GetReal` (3 outputs in one call), on the release binary
//! (`$CONTACT_FMU_SO`, default the glibc-2.17 build of scripts/build-fmus), with the journal in
//! contact on every step (the Keogh-Cole Newton solve each time). Baseline measured in the same
//! run: `rotorsim::contact::Contact::force` called directly with the same inputs. Reported:
//! nanoseconds per step (best of 7 runs of 10^6 steps) and the ratio FMU / library.
//! Run: `scripts/build-fmus && cargo bench -p fmu-contact`.

#[path = "../../fmi2-export/tests/common/fmu_loader.rs"]
mod fmu_loader;

use fmu_loader::FmuInstance;
use rotorsim::contact::{Contact, ContactParameters};
use std::hint::black_box;
use std::path::PathBuf;

const STEPS: usize = 1_000_000;
const RUNS: usize = 7;
const H: f64 = 1e-5;

fn input(n: usize) -> [f64; 5] {
    // Cheap deterministic variation, always 1 .. 21 um beyond the 0.825 mm clearance.
    let x = (n % 1024) as f64 / 1024.0;
    [0.826e-3 + 20e-6 * x, 1e-5 * x, 0.01 * x, -0.01 * x, 150.0 * x]
}

fn best_ns_per_step(f: impl FnMut()) -> f64 {
    fmu_loader::best_ns_per_call(RUNS, STEPS, f)
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let path = std::env::var("CONTACT_FMU_SO")
        .map(PathBuf::from)
        .unwrap_or_else(|_| root.join("target/x86_64-unknown-linux-gnu/release/libfmu_contact.so"));
    let fmu = FmuInstance::instantiate(&path, None);
    fmu.initialize(&[]);
    let inputs = [fmu.vr("rz"), fmu.vr("ry"), fmu.vr("vz"), fmu.vr("vy"), fmu.vr("Omega")];
    let outputs = [fmu.vr("Fz"), fmu.vr("Fy"), fmu.vr("Fr")];
    let mut step = 0usize;
    let mut out = [0.0; 3];
    let fmu_ns = best_ns_per_step(|| unsafe {
        for _ in 0..STEPS {
            let u = input(step);
            (fmu.set_real)(fmu.c, inputs.as_ptr(), 5, u.as_ptr());
            let status = (fmu.do_step)(fmu.c, step as f64 * H, H, 1);
            debug_assert_eq!(status, 0);
            (fmu.get_real)(fmu.c, outputs.as_ptr(), 3, out.as_mut_ptr());
            black_box(&out);
            step += 1;
        }
    });
    assert!(out[2] > 0.0, "the benchmark must run in contact");

    let contact = Contact::new(ContactParameters::rig_nde()).unwrap();
    let mut step = 0usize;
    let library_ns = best_ns_per_step(|| {
        for _ in 0..STEPS {
            let u = black_box(input(step));
            black_box(contact.force([u[0], u[1]], [u[2], u[3]], u[4]).unwrap());
            step += 1;
        }
    });

    println!("contact FMU, set 5 inputs + fmi2DoStep + get 3 outputs through the C ABI: {fmu_ns:.1} ns/step");
    println!("library baseline, Contact::force (Keogh-Cole, in contact):             {library_ns:.1} ns/step");
    println!("ratio FMU / library: {:.2}", fmu_ns / library_ns);
    println!("real-time factor of the FMU alone at h = 1e-5 s: {:.0}x", 1e-5 * 1e9 / fmu_ns);
}
