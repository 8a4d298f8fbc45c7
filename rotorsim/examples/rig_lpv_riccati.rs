//! Experiment: Riccati LPV synthesis for the thesis rig on [0, OMEGA_MAX].
//! `cargo run --release -p rotorsim --example rig_lpv_riccati -- [modes] [omega_max] [preset]`
use rotorsim::control::amb_design::plant_with_modes;
use rotorsim::control::amb_plant::{augmented_plant, balancing_scaling, scale_states, AmbPlantSpec, HinfWeights};
use rotorsim::control::hinf_lpv::{riccati_lpv_synthesis, RiccatiLpvOptions};
use rotorsim::rotor::{RotorConfig, RotorModel};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let modes: usize = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(4);
    let omega_max: f64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(628.0);
    let preset = args.get(3).cloned().unwrap_or("hard".into());
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/");
    let text = std::fs::read_to_string(format!("{root}rig.toml")).unwrap();
    let model = RotorModel::assemble(&RotorConfig::from_toml(&text).unwrap()).unwrap();
    let spec = AmbPlantSpec::thesis_rig(0.0);
    let weights = HinfWeights::preset(&preset).unwrap();
    let mut vertices: Vec<_> = [0.0, omega_max].iter().map(|&w| augmented_plant(&plant_with_modes(&model, &spec, modes, w).unwrap(), &weights).unwrap()).collect();
    let scaling = balancing_scaling(&vertices[0].sys.a);
    for v in &mut vertices {
        v.sys = scale_states(&v.sys, &scaling);
    }
    println!("order {}", vertices[0].sys.order());
    if let Ok(g) = std::env::var("ONE") {
        let g: f64 = g.parse().unwrap();
        let s: f64 = std::env::var("S").map(|v| v.parse().unwrap()).unwrap_or(1.0);
        let options = RiccatiLpvOptions { verbose: true, regularisation: std::env::var("REG").map(|s| s.parse().unwrap()).unwrap_or(0.0), decay_rate: std::env::var("DECAY").map(|s| s.parse().unwrap()).unwrap_or(0.5), ..Default::default() };
        println!("{:?}", rotorsim::control::hinf_lpv::riccati_lpv_at(&vertices, &options, s, g).map(|d| (d.gamma, d.vertex_norms, d.certificate)));
        return;
    }
    let t0 = std::time::Instant::now();
    match riccati_lpv_synthesis(&vertices, &RiccatiLpvOptions { verbose: std::env::var("V").is_ok(), regularisation: std::env::var("REG").map(|s| s.parse().unwrap()).unwrap_or(0.0), decay_rate: std::env::var("DECAY").map(|s| s.parse().unwrap()).unwrap_or(0.5), ..Default::default() }) {
        Ok(d) => println!("gamma {:.4} (vertex optima {:?}), s {:.3e}, rank {}, certificate {:?}, vertex norms {:?}, {} evaluations, {:.2} s", d.gamma, d.vertex_optima, d.scale, d.rank, d.certificate, d.vertex_norms, d.evaluations, t0.elapsed().as_secs_f64()),
        Err(e) => println!("failed: {e} ({:.2} s)", t0.elapsed().as_secs_f64()),
    }
}
