//! Cost of one co-simulation step of the rotor FMU through its C ABI versus the number of
//! retained modes, at a fixed speed (step matrices cached), against the library's own step
//! (`RotorStepper::step`) measured in the same run.
//!
//! Per step: `fmi2SetReal` of two force inputs, `fmi2DoStep`, `fmi2GetReal` of four outputs.
//! Rotors: configs/ross-check.toml with `[model.reduction] modes = N`, and the thesis rig
//! (configs/rig.toml, 20 modes, six disks: the unbalance of its four named disks is evaluated). Best of 5 runs of 2e5
//! steps at 8192 Hz. Run: `scripts/build-fmus && ROTOR_FMU_SO=target/x86_64-unknown-linux-gnu/release/libfmu_rotor.so cargo bench -p fmu-rotor`.

#[path = "../tests/common/mod.rs"]
mod common;

use rotorsim::rotor::reduced::{ReducedRotor, Reduction, RotorStepper};
use rotorsim::rotor::{RotorConfig, RotorModel};
use std::hint::black_box;
use std::time::Instant;

const STEPS: usize = 200_000;
const H: f64 = 1.0 / 8192.0;

fn best(mut f: impl FnMut()) -> f64 {
    (0..5)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_nanos() as f64 / STEPS as f64
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    println!("rotor             modes  FMU ns/step  library ns/step  ratio  real-time factor (FMU, 8192 Hz)");
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut cases: Vec<(&str, String, usize, &str, &str)> =
        [4, 10, 20, 40].into_iter().map(|m| ("ross-check", common::ross_check_with_modes(m), m, "disk", "nde")).collect();
    // The thesis rig as the closed loop uses it: free rotor, 20 modes (configs/rig.toml).
    cases.push(("rig", std::fs::read_to_string(root.join("configs/rig.toml")).unwrap(), 20, "amb_nde", "nde"));
    for (label, text, modes, force_at, output_at) in cases {
        let fmu = common::rotor(&text, 300.0);
        let inputs = [fmu.vr(&format!("{force_at}.Fz")), fmu.vr(&format!("{force_at}.Fy"))];
        let outputs = [
            fmu.vr(&format!("{output_at}.rz")),
            fmu.vr(&format!("{output_at}.ry")),
            fmu.vr(&format!("{force_at}.rz")),
            fmu.vr(&format!("{force_at}.ry")),
        ];
        let mut step = 0usize;
        let mut out = [0.0; 4];
        let fmu_ns = best(|| unsafe {
            for _ in 0..STEPS {
                let u = [(step % 17) as f64, -1.0];
                (fmu.set_real)(fmu.c, inputs.as_ptr(), 2, u.as_ptr());
                (fmu.do_step)(fmu.c, step as f64 * H, H, 1);
                (fmu.get_real)(fmu.c, outputs.as_ptr(), 4, out.as_mut_ptr());
                black_box(&out);
                step += 1;
            }
        });
        let config = RotorConfig::from_toml(&text).unwrap();
        let model = RotorModel::assemble(&config).unwrap();
        let mut stepper = RotorStepper::new(ReducedRotor::new(&model, Reduction::Modes(modes)).unwrap());
        let output_dof = model.station(output_at).unwrap().rz;
        let force_dof = model.station(force_at).unwrap().rz;
        let mut force = vec![0.0; modes];
        let unbalance = vec![(0.0, 0.0); model.unbalances.len()];
        let lib_ns = best(|| {
            for i in 0..STEPS {
                force.iter_mut().for_each(|f| *f = 0.0);
                stepper.add_force(force_dof, (i % 17) as f64, &mut force);
                stepper.step(300.0, 0.0, H, &force, &unbalance);
                black_box(stepper.dof_motion(output_dof));
            }
        });
        println!("{label:<17} {modes:<6} {fmu_ns:<12.0} {lib_ns:<16.0} {:<6.2} {:.0}x", fmu_ns / lib_ns, 1e9 / 8192.0 / fmu_ns);
    }

    // A run-up of the rig: Omega changes at every step (0 -> 600 rad/s over each run of 2e5
    // steps), so the step matrices come from the speed table; baseline: the fixed-speed step of
    // the same FMU measured just before.
    let text = std::fs::read_to_string(root.join("configs/rig.toml")).unwrap();
    let fmu = common::rotor(&text, 0.0);
    let omega = [fmu.vr("Omega")];
    let inputs = [fmu.vr("amb_nde.Fz"), fmu.vr("amb_nde.Fy")];
    let outputs = [fmu.vr("nde.rz"), fmu.vr("nde.ry"), fmu.vr("amb_nde.rz"), fmu.vr("amb_nde.ry")];
    let mut out = [0.0; 4];
    let mut step = 0usize;
    let mut run = |ramp: bool| {
        best(|| unsafe {
            for i in 0..STEPS {
                let speed = if ramp { 600.0 * i as f64 / STEPS as f64 } else { 300.0 };
                let u = [(step % 17) as f64, -1.0];
                (fmu.set_real)(fmu.c, omega.as_ptr(), 1, [speed].as_ptr());
                (fmu.set_real)(fmu.c, inputs.as_ptr(), 2, u.as_ptr());
                (fmu.do_step)(fmu.c, step as f64 * H, H, 1);
                (fmu.get_real)(fmu.c, outputs.as_ptr(), 4, out.as_mut_ptr());
                black_box(&out);
                step += 1;
            }
        })
    };
    let fixed_ns = run(false);
    let ramp_ns = run(true);
    println!("rig run-up (speed table): {ramp_ns:.0} ns/step against {fixed_ns:.0} ns/step at fixed speed (ratio {:.2}), {:.0}x real time", ramp_ns / fixed_ns, 1e9 / 8192.0 / ramp_ns);
}
