//! Cost of one co-simulation step of the amb FMU through its C ABI, against the library.
//!
//! Per step: `fmi2SetReal` (4 inputs in one call), `fmi2DoStep`, `fmi2GetReal` (2 outputs in one
//! call), on the release binary (`$AMB_FMU_SO`, default the glibc-2.17 build of scripts/build-fmus).
//! Baseline measured in the same run: `rotorsim::amb::Amb::step` + `force_on_rotor` called
//! directly with the same inputs. Reported: nanoseconds per step (best of 7 runs of 10^6 steps)
//! and the ratio FMU / library. Run: `scripts/build-fmus && cargo bench -p fmu-amb`.

#[path = "../../fmi2-export/tests/common/fmu_loader.rs"]
mod fmu_loader;

use fmu_loader::FmuInstance;
use rotorsim::amb::{Amb, AmbParameters};
use std::hint::black_box;
use std::path::PathBuf;

const STEPS: usize = 1_000_000;
const RUNS: usize = 7;
const H: f64 = 1.0 / 8192.0;

fn input(n: usize) -> [f64; 4] {
    // Cheap deterministic variation so nothing is constant-folded.
    let x = (n % 1024) as f64 / 1024.0;
    [x - 0.5, 0.5 - x, 1e-4 * x, -1e-4 * x]
}

fn best_ns_per_step(f: impl FnMut()) -> f64 {
    fmu_loader::best_ns_per_call(RUNS, STEPS, f)
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let path = std::env::var("AMB_FMU_SO")
        .map(PathBuf::from)
        .unwrap_or_else(|_| root.join("target/x86_64-unknown-linux-gnu/release/libfmu_amb.so"));
    let fmu = FmuInstance::instantiate(&path, None);
    fmu.initialize(&[]);
    let inputs = [fmu.vr("i_z"), fmu.vr("i_y"), fmu.vr("rz"), fmu.vr("ry")];
    let outputs = [fmu.vr("Fz"), fmu.vr("Fy")];
    let mut step = 0usize;
    let mut out = [0.0; 2];
    let fmu_ns = best_ns_per_step(|| unsafe {
        for _ in 0..STEPS {
            let u = input(step);
            (fmu.set_real)(fmu.c, inputs.as_ptr(), 4, u.as_ptr());
            let status = (fmu.do_step)(fmu.c, step as f64 * H, H, 1);
            debug_assert_eq!(status, 0);
            (fmu.get_real)(fmu.c, outputs.as_ptr(), 2, out.as_mut_ptr());
            black_box(&out);
            step += 1;
        }
    });

    let mut amb = Amb::new(AmbParameters::thesis()).unwrap();
    amb.settle([0.0; 2], [0.0; 2]).unwrap();
    let mut step = 0usize;
    let library_ns = best_ns_per_step(|| {
        for _ in 0..STEPS {
            let u = black_box(input(step));
            amb.step([u[0], u[1]], [u[2], u[3]], black_box(H)).unwrap();
            black_box(amb.force_on_rotor());
            step += 1;
        }
    });

    println!("amb FMU, set 4 inputs + fmi2DoStep + get 2 outputs through the C ABI: {fmu_ns:.1} ns/step");
    println!("library baseline, Amb::step + force_on_rotor:                    {library_ns:.1} ns/step");
    println!("ratio FMU / library: {:.2}", fmu_ns / library_ns);
    println!("real-time factor of the FMU alone at 8192 Hz: {:.0}x", 1e9 / 8192.0 / fmu_ns);
}
