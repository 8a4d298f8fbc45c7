//! Experiment: LPV synthesis for the thesis rig on [0, OMEGA_MAX] (hard preset, few modes),
//! with and without the inner PD loop of thesis Fig. 3.7 (configs/rig-pd-controller.toml).
//! `cargo run --release -p rotorsim-lmi --example rig_lpv -- [modes] [omega_max] [inner]`
use rotorsim::control::amb_design::plant_with_modes;
use rotorsim::control::amb_plant::{augmented_plant, balancing_scaling, scale_states, with_inner_loop, AmbPlantSpec, HinfWeights};
use rotorsim::control::StateSpace;
use rotorsim::controller::{Controller, ControllerConfig};
use rotorsim::rotor::{RotorConfig, RotorModel};
use rotorsim_lmi::lpv::{lpv_synthesis, LmiOptions};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let modes: usize = args.get(1).map(|s| s.parse().unwrap()).unwrap_or(4);
    let omega_max: f64 = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(628.0);
    let inner = args.get(3).map(|s| s == "inner").unwrap_or(false);
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/");
    let text = std::fs::read_to_string(format!("{root}rig.toml")).unwrap();
    let model = RotorModel::assemble(&RotorConfig::from_toml(&text).unwrap()).unwrap();
    let pd_table: toml::Table = toml::from_str(&std::fs::read_to_string(format!("{root}rig-pd-controller.toml")).unwrap()).unwrap();
    let pd_config: ControllerConfig = pd_table["model"].clone().try_into().unwrap();
    let pd = Controller::continuous_law(&pd_config).unwrap();
    let pd = StateSpace::new(pd.a, pd.b, pd.c, pd.d).unwrap();
    let spec = AmbPlantSpec::thesis_rig(0.0);
    let weights = HinfWeights::preset("hard-static").unwrap();
    let mut vertices: Vec<_> = [0.0, omega_max]
        .iter()
        .map(|&w| {
            let p = augmented_plant(&plant_with_modes(&model, &spec, modes, w).unwrap(), &weights).unwrap();
            if inner { with_inner_loop(&p, &pd).unwrap() } else { p }
        })
        .collect();
    let scaling = balancing_scaling(&vertices[0].sys.a);
    for v in &mut vertices {
        v.sys = scale_states(&v.sys, &scaling);
    }
    println!("order {}, inner PD loop {inner}", vertices[0].sys.order());
    let options = LmiOptions { verbose: std::env::var("LMI_VERBOSE").is_ok(), ..LmiOptions::default() };
    let counts: Vec<usize> = std::env::var("VERTEX_COUNTS").map(|s| s.split(',').map(|c| c.parse().unwrap()).collect()).unwrap_or(vec![1, 2]);
    for single in counts.iter().map(|&k| &vertices[..k]) {
        let t0 = std::time::Instant::now();
        match lpv_synthesis(single, &options) {
            Ok(d) => println!("{} vertices: gamma {:.4}, certified {:.4}, {:?}, scaling {:?}, {:.1} s", single.len(), d.gamma, d.gamma_controllers, d.status, d.scaling, t0.elapsed().as_secs_f64()),
            Err(e) => println!("{} vertices: {e} ({:.1} s)", single.len(), t0.elapsed().as_secs_f64()),
        }
    }
    for (w, v) in [0.0, omega_max].iter().zip(&vertices) {
        match rotorsim::control::hinf_synthesis(v, Default::default()) {
            Ok(r) => println!("Riccati gamma at {w} rad/s: {:.4}", r.gamma),
            Err(e) => println!("Riccati at {w} rad/s: {e}"),
        }
    }
}
