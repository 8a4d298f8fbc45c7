//! Experiment, kept to reproduce an open problem: LPV synthesis for the thesis rig on
//! [0, OMEGA_MAX] (hard preset, few modes). Today the interior-point solve fails numerically
//! (NumericalError) in every problem scaling even for one vertex with 4 modes (order 16), where the Riccati synthesis
//! gives gamma 0.56: the rig plant is too badly conditioned for the LMIs as posed (docs/CONTROL.md).
//! `cargo run --release -p rotorsim-lmi --example rig_lpv -- [modes] [omega_max]`
use rotorsim::control::amb_design::plant_with_modes;
use rotorsim::control::amb_plant::{augmented_plant, balancing_scaling, scale_states, AmbPlantSpec, HinfWeights};
use rotorsim::rotor::{RotorConfig, RotorModel};
use rotorsim_lmi::lpv::{lpv_synthesis, LmiOptions};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let modes: usize = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(4);
    let omega_max: f64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(628.0);
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/rig.toml")).unwrap();
    let model = RotorModel::assemble(&RotorConfig::from_toml(&text).unwrap()).unwrap();
    let spec = AmbPlantSpec::thesis_rig(0.0);
    let weights = HinfWeights::preset("hard").unwrap();
    let mut vertices: Vec<_> = [0.0, omega_max].iter().map(|&w| augmented_plant(&plant_with_modes(&model, &spec, modes, w).unwrap(), &weights).unwrap()).collect();
    let scaling = balancing_scaling(&vertices[0].sys.a);
    for v in &mut vertices {
        v.sys = scale_states(&v.sys, &scaling);
    }
    println!("order {}", vertices[0].sys.order());
    for single in [&vertices[..1], &vertices[..]] {
        let t0 = std::time::Instant::now();
        match lpv_synthesis(single, &LmiOptions::default()) {
            Ok(d) => println!("{} vertices: gamma {:.4}, certified {:.4}, {:?}, {:.1} s", single.len(), d.gamma, d.gamma_controllers, d.status, t0.elapsed().as_secs_f64()),
            Err(e) => println!("{} vertices: {e} ({:.1} s)", single.len(), t0.elapsed().as_secs_f64()),
        }
    }
    let r = rotorsim::control::hinf_synthesis(&vertices[0], Default::default()).unwrap();
    println!("Riccati gamma at 0 rad/s: {:.4}", r.gamma);
}
