//! Contact inside the rotor FMU: simulated seconds per wall-clock second and internal sub-steps
//! per communication step, in persistent contact.
//!
//! - Disk system (configs/disk-contact.toml), Omega = 180 rad/s, eps = 0.4 mm (past the onset at
//!   0.33 mm): through the FMU's C ABI, and the sub-step counts from the library stepper the FMU
//!   wraps, over the same run.
//! - Thesis rig (configs/rig-contact.toml, 20 modes, NDE auxiliary bearing at node 15), Omega =
//!   151 rad/s, eps = 0.4 mm on disk4: PD-equivalent bearings (1 MN/m, 3500 N s/m on the sensor
//!   motion s5 -> amb_de, s11 -> amb_nde, thesis 2.43) closed by this loop at the communication
//!   step, the library stepper timed directly.
//!
//! Each: 1 s warm-up into contact, then 2 s measured. Run: `cargo bench -p fmu-rotor --bench contact`.

#[path = "../tests/common/mod.rs"]
mod common;

use common::fmu_loader::{library_path, FmuInstance};
use rotorsim::rotor::contact_stepper::{contacts_of, ContactRotorStepper, StepInputs};
use rotorsim::rotor::reduced::{ReducedRotor, Reduction, RotorStepper};
use rotorsim::rotor::{RotorConfig, RotorModel};
use std::time::Instant;

fn config(name: &str) -> String {
    std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs").join(name)).unwrap()
}

fn library(text: &str) -> (ContactRotorStepper, RotorModel) {
    let config = RotorConfig::from_toml(text).unwrap();
    let model = RotorModel::assemble(&config).unwrap();
    let linear = RotorStepper::new(ReducedRotor::new(&model, Reduction::from_config(&config)).unwrap());
    let contacts = contacts_of(&config, &model).unwrap();
    (ContactRotorStepper::new(linear, contacts), model)
}

/// Runs `seconds` at step `h` with the PD bearings (if any) closed at the step; returns (wall
/// seconds, mean sub-steps per step, fraction of steps with contact force).
#[allow(clippy::too_many_arguments)]
fn run(s: &mut ContactRotorStepper, model: &RotorModel, omega: f64, disk: usize, eps: f64, pd: &[(&str, &str)], h: f64, seconds: f64) -> (f64, f64, f64) {
    let modes = s.linear.rotor.modes;
    let mut force = vec![0.0; modes];
    let mut unbalance = vec![(0.0, 0.0); model.unbalances.len()];
    unbalance[disk] = (model.unbalances[disk].mass * eps, 0.0);
    let pd: Vec<_> = pd.iter().map(|(at, sensor)| (model.station(at).unwrap().clone(), model.station(sensor).unwrap().clone())).collect();
    let steps = (seconds / h).round() as usize;
    let (mut sub, mut contact) = (0usize, 0usize);
    let start = Instant::now();
    for _ in 0..steps {
        force.iter_mut().for_each(|f| *f = 0.0);
        for (at, sensor) in &pd {
            for (dof, sensed) in [(at.rz, sensor.rz), (at.ry, sensor.ry)] {
                let (x, v) = s.linear.dof_motion(sensed);
                s.linear.add_force(dof, -(1e6 * x + 3500.0 * v), &mut force);
            }
        }
        s.step(h, StepInputs { omega, omega_dot: 0.0, modal_force: &force, unbalance: &unbalance, housing: [0.0; 4] }).unwrap();
        sub += s.stats.sub_steps;
        contact += (s.stats.contact_kicks > 0) as usize;
    }
    (start.elapsed().as_secs_f64(), sub as f64 / steps as f64, contact as f64 / steps as f64)
}

fn main() {
    println!("system  h [s]       sim s / wall s  sub-steps per step  steps with contact");
    for h in [1.0 / 8192.0, 1e-3] {
        let (mut s, model) = library(&config("disk-contact.toml"));
        run(&mut s, &model, 180.0, 0, 0.4e-3, &[], h, 1.0);
        let (wall, sub, contact) = run(&mut s, &model, 180.0, 0, 0.4e-3, &[], h, 2.0);
        println!("disk    {h:<11.3e} {:<15.1} {sub:<19.1} {:.0} %", 2.0 / wall, 100.0 * contact);
    }
    for h in [1.0 / 8192.0, 1e-3] {
        let (mut s, model) = library(&config("rig-contact.toml"));
        let pd = [("amb_de", "s5"), ("amb_nde", "s11")];
        let disk4 = model.unbalances.iter().position(|u| u.name.as_deref() == Some("disk4")).unwrap();
        run(&mut s, &model, 151.0, disk4, 0.4e-3, &pd, h, 1.0);
        let (wall, sub, contact) = run(&mut s, &model, 151.0, disk4, 0.4e-3, &pd, h, 2.0);
        println!("rig     {h:<11.3e} {:<15.2} {sub:<19.1} {:.0} %", 2.0 / wall, 100.0 * contact);
    }
    // The disk through the FMU's C ABI (the mapping's overhead on top of the stepper).
    let fmu = FmuInstance::instantiate(&library_path("ROTOR_FMU_SO", "libfmu_rotor.so"), Some(&config("disk-contact.toml")));
    fmu.initialize(&[("Omega", 180.0), ("disk.eps", 0.4e-3)]);
    let h = 1e-3;
    let outputs = [fmu.vr("aux.rz"), fmu.vr("aux.ry"), fmu.vr("aux.Fcz"), fmu.vr("aux.Fcy")];
    let mut out = [0.0; 4];
    let mut n = 0usize;
    let mut advance = |steps: usize| unsafe {
        for _ in 0..steps {
            assert_eq!((fmu.do_step)(fmu.c, n as f64 * h, h, 1), 0);
            (fmu.get_real)(fmu.c, outputs.as_ptr(), 4, out.as_mut_ptr());
            n += 1;
        }
    };
    advance(1000);
    let start = Instant::now();
    advance(2000);
    println!("disk FMU (C ABI), h = 1e-3: {:.1} simulated s per wall-clock s", 2.0 / start.elapsed().as_secs_f64());
}
