//! Campbell diagram at 100 speeds: this library against ROSS on the same rotor, same run.
//!
//! Rotors: configs/ross-check.toml (12 Timoshenko elements, one disk; 52 DOFs), 0-800 rad/s,
//! and the thesis rig (15 nodes, 60 DOFs), 0-628 rad/s: on its non-collocated PD bearings
//! (configs/rig-pd.toml, ours only: ROSS cannot represent them) and on collocated bearings
//! k = 1 MN/m, d = 3500 Ns/m at the magnets (both codes). Ours: parse, assembly, modal basis
//! and 100 eigen-solves with mode tracking, best of 5. ROSS (if scripts/setup-ross-venv was
//! run): the wall time of its 100 `run_modal` calls as scripts/ross_eigen.py reports it (JIT
//! warm-up excluded). Run: `cargo bench -p rotorsim --bench campbell`.

use rotorsim::rotor::modal::ModalSolver;
use rotorsim::rotor::{RotorConfig, RotorModel};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

fn ours(text: &str, max_speed: f64, modes: usize) -> f64 {
    let speeds: Vec<f64> = (0..100).map(|i| max_speed * i as f64 / 99.0).collect();
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let start = Instant::now();
        let config = RotorConfig::from_toml(text).unwrap();
        let model = RotorModel::assemble(&config).unwrap();
        let solver = ModalSolver::new(&model).unwrap();
        let table = solver.campbell(&speeds, modes).unwrap();
        assert_eq!(table.len() * table[0].len(), 100 * modes);
        best = best.min(start.elapsed().as_secs_f64());
    }
    best
}

fn ross(root: &Path, config: &Path, max_speed: f64, modes: usize) -> Option<f64> {
    let python = root.join(".venv-ross/bin/python");
    if !python.exists() {
        return None;
    }
    let out = Command::new(&python)
        .arg(root.join("scripts/ross_eigen.py"))
        .arg(config)
        .args(["--speeds", &format!("0:{max_speed}:100"), "--modes", &modes.to_string()])
        .output()
        .expect("run ROSS");
    let stderr = String::from_utf8_lossy(&out.stderr);
    let seconds = stderr
        .lines()
        .find_map(|l| l.strip_prefix("ross_seconds="))
        .and_then(|v| v.trim().parse::<f64>().ok())
        .unwrap_or_else(|| panic!("no ross_seconds in ROSS output: {stderr}"));
    Some(seconds)
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let read = |name: &str| std::fs::read_to_string(root.join("configs").join(name)).unwrap();
    // The rig rotor on collocated bearings, as tests/test_rotor_ross.py builds it.
    // Without the rig's internal damping, which ROSS does not model.
    let mut collocated = read("rig.toml").replace("[model.reduction]\nmodes = 20", "").replace("\neta_v = 4.0e-06 ", "\neta_v = 0.0 ");
    for node in [4, 12] {
        collocated.push_str(&format!("\n[[model.bearings]]\nnode = {node}\nk = 1.0e6\nd = 3500.0\n"));
    }
    let collocated_path = std::env::temp_dir().join(format!("rig-collocated-{}.toml", std::process::id()));
    std::fs::write(&collocated_path, &collocated).unwrap();

    println!("rotor                         speeds  modes  rotorsim [s]  ROSS [s]  ROSS / rotorsim");
    let cases = [
        ("ross-check.toml", read("ross-check.toml"), Some(root.join("configs/ross-check.toml")), 800.0, 8),
        ("rig-pd.toml (non-collocated)", read("rig-pd.toml"), None, 628.0, 10),
        ("rig, collocated bearings", collocated, Some(collocated_path.clone()), 628.0, 10),
    ];
    for (name, text, ross_config, max_speed, modes) in cases {
        let mine = ours(&text, max_speed, modes);
        match ross_config.and_then(|c| ross(&root, &c, max_speed, modes)) {
            Some(theirs) => println!("{name:<29} 100     {modes:<6} {mine:<13.4} {theirs:<9.3} {:.1}", theirs / mine),
            None => println!("{name:<29} 100     {modes:<6} {mine:<13.4} -         -"),
        }
    }
    std::fs::remove_file(&collocated_path).ok();
}
