//! The rig in closed loop in the library's own loop (the "Rust runner" of the targets): the
//! 20-mode rig rotor (configs/rig.toml), two nonlinear thesis bearings and the PD controller of
//! configs/rig-pd-controller.toml sampled at 8192 Hz, stepped together at 8192 Hz with a 100 N
//! pulse at the non-driven end. Baseline in the same run: the rotor step alone. Reports
//! simulated seconds per wall-clock second. Run: `cargo bench -p rotorsim --bench closed_loop`.

use rotorsim::amb::{Amb, AmbParameters};
use rotorsim::controller::{Controller, ControllerConfig};
use rotorsim::rotor::reduced::{ReducedRotor, Reduction, RotorStepper};
use rotorsim::rotor::{RotorConfig, RotorModel};
use std::hint::black_box;
use std::time::Instant;

const H: f64 = 1.0 / 8192.0;
const SECONDS: f64 = 10.0;

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let text = std::fs::read_to_string(root.join("configs/rig-pd-controller.toml")).unwrap();
    let table: toml::Table = toml::from_str(&text).unwrap();
    let config: ControllerConfig = table["model"].clone().try_into().unwrap();
    let rotor_text = std::fs::read_to_string(root.join("configs/rig.toml")).unwrap();
    let model = RotorModel::assemble(&RotorConfig::from_toml(&rotor_text).unwrap()).unwrap();
    let reduced = ReducedRotor::new(&model, Reduction::Modes(20)).unwrap();
    let station = |n: &str| model.station(n).unwrap().clone();
    let (de, nde, s5, s11, tip) = (station("amb_de"), station("amb_nde"), station("s5"), station("s11"), station("nde"));
    let unbalance = vec![(0.0, 0.0); model.unbalances.len()];
    let steps = (SECONDS / H) as usize;

    let mut best_loop = f64::INFINITY;
    let mut best_rotor = f64::INFINITY;
    for _ in 0..3 {
        let mut controller = Controller::new(&config).unwrap();
        let mut rotor = RotorStepper::new(reduced.clone());
        let params = AmbParameters { i_g: 0.0, ..AmbParameters::thesis() };
        let mut ambs = [Amb::new(params.clone()).unwrap(), Amb::new(params).unwrap()];
        controller.set_input(&[[0.0; 2], [0.0; 2]]);
        controller.initialize(0.0, true);
        let mut force = vec![0.0; 20];
        let start = Instant::now();
        for k in 0..steps {
            let motion = |r: &RotorStepper, s: &rotorsim::rotor::model::StationDofs| [r.dof_motion(s.rz).0, r.dof_motion(s.ry).0];
            force.iter_mut().for_each(|f| *f = 0.0);
            for (amb, s) in ambs.iter().zip([&de, &nde]) {
                let [fz, fy] = amb.force_on_rotor();
                rotor.add_force(s.rz, fz, &mut force);
                rotor.add_force(s.ry, fy, &mut force);
            }
            if (k as f64) * H < 0.015 {
                rotor.add_force(tip.rz, 100.0, &mut force);
            }
            let out = controller.output();
            let currents = [[out[0], out[1]], [out[2], out[3]]];
            let displacement = [motion(&rotor, &de), motion(&rotor, &nde)];
            let sensors = [motion(&rotor, &s5), motion(&rotor, &s11)];
            rotor.step(0.0, 0.0, H, &force, &unbalance);
            for (i, amb) in ambs.iter_mut().enumerate() {
                amb.step(currents[i], displacement[i], H).unwrap();
            }
            controller.set_input(&sensors);
            controller.step(k as f64 * H, H, 0.0, true);
        }
        best_loop = best_loop.min(start.elapsed().as_secs_f64());
        black_box(rotor.state());

        let mut alone = RotorStepper::new(reduced.clone());
        let zero = vec![0.0; 20];
        let start = Instant::now();
        for _ in 0..steps {
            alone.step(0.0, 0.0, H, &zero, &unbalance);
        }
        best_rotor = best_rotor.min(start.elapsed().as_secs_f64());
        black_box(alone.state());
    }
    println!(
        "rig closed loop (20-mode rotor, 2 nonlinear AMBs, PD at 8192 Hz): {SECONDS} s in {best_loop:.3} s = {:.0}x real time; \
         rotor step alone {:.0}x; loop / rotor cost {:.2}",
        SECONDS / best_loop,
        SECONDS / best_rotor,
        best_loop / best_rotor
    );
}
