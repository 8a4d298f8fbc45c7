//! CARE of order 60 and H-infinity synthesis: this library against python-control / SciPy on the
//! same problems, same run.
//!
//! CARE: the random LQR problem `random_lqr_problem(60, 60)` (the LCG is mirrored in
//! scripts/hinf_reference.py, so both sides solve the same matrices), best of 20. Synthesis: each
//! fixture of rotorsim/tests/data/hinf with the default options (bisection to 1e-6), best of 10;
//! python-control's hinfsyn (SLICOT SB10AD) on the same plants. The Python side runs if
//! `$ROTORSIM_PYTHON` (default `python3`) imports control and slycot
//! (`pip install -r requirements-test.txt`). Run: `cargo bench -p rotorsim --bench hinf`.

use rotorsim::control::amb_design::{design_amb_hinf, plant_with_modes, AmbDesignOptions};
use rotorsim::control::amb_plant::{augmented_plant, balancing_scaling, scale_states, AmbPlantSpec, HinfWeights};
use rotorsim::control::hinf_lpv::{central_scheduled_synthesis, riccati_lpv_synthesis, CentralScheduledOptions, RiccatiLpvOptions};
use rotorsim::control::random::random_lqr_problem;
use rotorsim::rotor::{RotorConfig, RotorModel};
use rotorsim::control::{hinf_synthesis, read_plant_json, solve_lqr_care, HinfOptions};
use std::collections::HashMap;
use std::path::PathBuf;
use std::process::Command;
#[path = "common/timing.rs"]
mod timing;
use timing::best_of;

const FIXTURES: [&str; 6] = ["siso_textbook", "amb_one_axis", "siso_biproper_d22", "mimo_distillation", "mimo_rigid_rotor", "mimo_flexible_rotor"];

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let (a, b, q, r) = random_lqr_problem(60, 60);
    let (t_care, sol) = best_of(20, || solve_lqr_care(&a, &b, &q, &r).unwrap());
    println!("rotorsim: CARE order 60 (15 inputs): {t_care:.6} s, relative residual {:.2e}, {} Newton steps", sol.relative_residual, sol.refinement_steps);
    let mut ours = HashMap::new();
    for name in FIXTURES {
        let text = std::fs::read_to_string(root.join(format!("rotorsim/tests/data/hinf/{name}.json"))).unwrap();
        let plant = read_plant_json(&text).unwrap();
        let (t, design) = best_of(10, || hinf_synthesis(&plant, HinfOptions::default()).unwrap());
        println!("rotorsim: hinf_synthesis {name} (order {}): {t:.6} s, gamma {:.8}, {} gamma values", plant.sys.order(), design.gamma, design.iterations);
        ours.insert(name, t);
    }

    // The committed rig design of docs/CONTROL.md (configs/rig-hinf-hard.toml): hard preset, eight
    // sensor signals, 10 modes at 151 rad/s, augmented order 36, including the plant assembly
    // and the modal reduction.
    let rig = std::fs::read_to_string(root.join("configs/rig.toml")).unwrap();
    let model = RotorModel::assemble(&RotorConfig::from_toml(&rig).unwrap()).unwrap();
    let options = AmbDesignOptions { modes: 10, speed: 151.0, weights: HinfWeights::preset("hard").unwrap(), order: None };
    let (t8, design) = best_of(5, || design_amb_hinf(&model, &AmbPlantSpec::thesis_rig_hinf(0.002), &options).unwrap());
    println!("rotorsim: rig hard design, eight signals (augmented order {}): {t8:.6} s, gamma {:.6}, {} gamma values", design.augmented_order, design.synthesis.gamma, design.synthesis.iterations);
    // The first reading's design (configs/rig-hinf-hard-static.toml): inner sensors, 18 modes,
    // augmented order 44; the LPV designs below are built on it, so their ratios are to this one.
    let options = AmbDesignOptions { modes: 18, speed: 151.0, weights: HinfWeights::preset("hard-static").unwrap(), order: None };
    let (t, design) = best_of(5, || design_amb_hinf(&model, &AmbPlantSpec::thesis_rig(0.002), &options).unwrap());
    println!("rotorsim: rig hard design, first reading (augmented order {}): {t:.6} s, gamma {:.6}, {} gamma values", design.augmented_order, design.synthesis.gamma, design.synthesis.iterations);

    // The rig's gain-scheduled design (docs/CONTROL.md, Riccati method): hard preset, 4 modes,
    // vertices at 0 and 628 rad/s, in the state scaling `design lpv` uses; the ratio to the LTI
    // design above is measured in the same run.
    let spec = AmbPlantSpec::thesis_rig(0.0);
    let weights = HinfWeights::preset("hard-static").unwrap();
    let mut vertices: Vec<_> = [0.0, 628.0].iter().map(|&w| augmented_plant(&plant_with_modes(&model, &spec, 4, w).unwrap(), &weights).unwrap()).collect();
    let scaling = balancing_scaling(&vertices[0].sys.a);
    for v in &mut vertices {
        v.sys = scale_states(&v.sys, &scaling);
    }
    let (t_lpv, lpv) = best_of(3, || riccati_lpv_synthesis(&vertices, &RiccatiLpvOptions::default()).unwrap());
    println!("rotorsim: rig LPV design (Riccati method, 4 modes, [0, 628] rad/s): {t_lpv:.3} s, certified gamma {:.4}, {} Riccati pairs; {:.1} x the LTI design's time", lpv.gamma, lpv.evaluations, t_lpv / t);

    // The committed rig LPV controller (configs/rig-lpv-hard.toml): the scheduled central
    // controller on 18 modes with 0.2 % modal damping, as `design lpv --rotor` makes it (the
    // synthesis and the vertex checks, not the report's loop checks).
    let spec = AmbPlantSpec::thesis_rig(0.002);
    let mut vertices: Vec<_> = [0.0, 628.0].iter().map(|&w| augmented_plant(&plant_with_modes(&model, &spec, 18, w).unwrap(), &weights).unwrap()).collect();
    let scaling = balancing_scaling(&vertices[0].sys.a);
    for v in &mut vertices {
        v.sys = scale_states(&v.sys, &scaling);
    }
    let (t_central, central) = best_of(3, || central_scheduled_synthesis(&vertices, &CentralScheduledOptions::default()).unwrap());
    println!("rotorsim: rig LPV design (central method, 18 modes, [0, 628] rad/s): {t_central:.3} s, vertex norms {:?}; {:.1} x the LTI design's time", central.vertex_norms, t_central / t);

    let python = std::env::var("ROTORSIM_PYTHON").unwrap_or_else(|_| "python3".into());
    let out = match Command::new(&python).arg(root.join("scripts/hinf_reference.py")).arg("--bench").output() {
        Ok(o) if o.status.success() => o,
        Ok(o) => {
            println!("python-control: not available ({python}: {}), no comparison", String::from_utf8_lossy(&o.stderr).lines().last().unwrap_or(""));
            return;
        }
        Err(e) => {
            println!("python-control: cannot run {python} ({e}), no comparison");
            return;
        }
    };
    let stdout = String::from_utf8_lossy(&out.stdout);
    let value = |key: &str| -> f64 {
        stdout
            .lines()
            .find_map(|l| l.strip_prefix(&format!("{key}=")))
            .and_then(|v| v.trim().parse().ok())
            .unwrap_or_else(|| panic!("no {key} in the script's output: {stdout}"))
    };
    let (scipy, control) = (value("python_care60_scipy_seconds"), value("python_care60_control_seconds"));
    println!("SciPy solve_continuous_are, same problem: {scipy:.6} s (relative residual {:.2e}); ratio SciPy / rotorsim {:.2}", value("python_care60_scipy_relative_residual"), scipy / t_care);
    println!("python-control care (slycot SB02MD), same problem: {control:.6} s; ratio python-control / rotorsim {:.2}", control / t_care);
    for name in FIXTURES {
        let t = value(&format!("python_hinfsyn_{name}_seconds"));
        let t_sb10ad = value(&format!("python_sb10ad_{name}_seconds"));
        println!(
            "python-control hinfsyn {name}: {t:.6} s, SB10AD call alone {t_sb10ad:.6} s; ratios to rotorsim: hinfsyn {:.2}, SB10AD {:.2}",
            t / ours[name],
            t_sb10ad / ours[name]
        );
    }
}
