//! Probe of the rig's eight-signal hard plant at 151 rad/s: the central controller at given
//! gammas (or why none), and the closed-loop norm each achieves (Hamiltonian bisection).
use rotorsim::control::amb_design::plant_with_modes;
use rotorsim::control::amb_plant::{augmented_plant, balance_states, AmbPlantSpec, HinfWeights};
use rotorsim::control::hinf::hinf_controller_at;
use rotorsim::control::{hinf_norm, lft_lower};
use rotorsim::rotor::{RotorConfig, RotorModel};

fn main() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/rig.toml")).unwrap();
    let model = RotorModel::assemble(&RotorConfig::from_toml(&text).unwrap()).unwrap();
    let spec = AmbPlantSpec::thesis_rig_hinf(0.002);
    let mut p = augmented_plant(&plant_with_modes(&model, &spec, 10, 151.0).unwrap(), &HinfWeights::preset("hard").unwrap()).unwrap();
    p.sys = balance_states(&p.sys);
    if let Ok(path) = std::env::var("DUMP") {
        // The plant in `design hinf <plant.json>`'s format, for SLICOT (scripts/hinf_reference.py).
        let rows = |m: &faer::Mat<f64>| (0..m.nrows()).map(|r| (0..m.ncols()).map(|c| m[(r, c)]).collect::<Vec<f64>>()).collect::<Vec<_>>();
        let json = format!(
            "{{\"A\": {:?}, \"B\": {:?}, \"C\": {:?}, \"D\": {:?}, \"nw\": {}, \"nu\": {}, \"nz\": {}, \"ny\": {}}}",
            rows(&p.sys.a), rows(&p.sys.b), rows(&p.sys.c), rows(&p.sys.d), p.nw, p.nu, p.nz, p.ny
        );
        std::fs::write(&path, json).unwrap();
    }
    for g in std::env::args().skip(1).map(|a| a.parse::<f64>().unwrap()) {
        match hinf_controller_at(&p, g) {
            Ok(k) => {
                let cl = lft_lower(&p.sys, p.nu, p.ny, &k).unwrap();
                let stable = cl.is_stable().unwrap();
                let norm = if stable { hinf_norm(&cl, 1e-6).map(|n| n.value).unwrap_or(f64::NAN) } else { f64::NAN };
                println!("gamma {g}: controller, closed loop stable {stable}, norm {norm:.4}");
            }
            Err(e) => println!("gamma {g}: {e}"),
        }
    }
}
