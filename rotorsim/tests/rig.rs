//! The thesis rig (configs/rig-pd.toml, configs/rig.toml; docs/RIG.md): the calibrated layout
//! reproduces the thesis's Omega = 0 frequencies, and the free rotor of the FMU is the same rotor.

use rotorsim::rotor::modal::ModalSolver;
use rotorsim::rotor::{RotorConfig, RotorModel};

fn config(name: &str) -> RotorConfig {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs").join(name);
    RotorConfig::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// Thesis Fig. 2.11 (SPEC section 3): modes 1, 2, 4, 5 at Omega = 0 on PD-equivalent bearings.
/// The calibration holds each within a +-0.5 % band (it trades frequency error for receptance fit
/// inside that band), so the bound is the band; 1e-5 covers the printed digits of the lengths.
#[test]
fn rig_on_pd_bearings_has_the_thesis_frequencies() {
    let model = RotorModel::assemble(&config("rig-pd.toml")).unwrap();
    let modes = ModalSolver::new(&model).unwrap().modes(0.0).unwrap();
    // At rest the rotor is isotropic: every frequency is a z/y pair. Keep one of each.
    let mut distinct: Vec<(f64, f64)> = Vec::new();
    for m in &modes {
        if !distinct.iter().any(|(f, _)| (f - m.freq_hz).abs() < 1e-6 * f) {
            distinct.push((m.freq_hz, m.damping_ratio));
        }
    }
    distinct.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap());
    for (mode, thesis) in [(1, 12.76), (2, 18.84), (4, 69.58), (5, 158.49)] {
        let (f, _) = distinct[mode - 1];
        let error = f / thesis - 1.0;
        assert!(error.abs() < 0.005 + 1e-5, "mode {mode}: {f:.3} Hz against the thesis's {thesis} Hz ({:+.3} %)", 100.0 * error);
    }
    // Mode 3 (first bending) lost its label in the OCR; SPEC expects it near 29-30 Hz.
    assert!((28.5..30.5).contains(&distinct[2].0), "mode 3 at {} Hz", distinct[2].0);
    // The rig ran on these bearings, so the first five modes are damped.
    for (k, (f, zeta)) in distinct[..5].iter().enumerate() {
        assert!(*zeta > 0.002, "mode {} at {f:.2} Hz has damping ratio {zeta}", k + 1);
    }
}

/// rig.toml (the FMU's free rotor) is rig-pd.toml without its bearings: both are written by
/// scripts/calibrate_rig.py, and this catches a hand edit of one of them.
#[test]
fn free_rig_is_the_calibrated_rotor_without_bearings() {
    let free = config("rig.toml");
    let on_bearings = config("rig-pd.toml");
    assert!(free.bearings.is_empty());
    assert_eq!(on_bearings.bearings.len(), 2);
    assert_eq!(free.materials, on_bearings.materials);
    assert_eq!(free.shaft, on_bearings.shaft);
    assert_eq!(free.disks, on_bearings.disks);
    assert_eq!(free.stations, on_bearings.stations);
    assert_eq!(free.theory, on_bearings.theory);
    // Thesis Table 2.1: shaft 32.98 kg, four disks of 12.95 kg, two AMB cores of 7.99 kg.
    let model = RotorModel::assemble(&free).unwrap();
    let expected = 32.98 + 4.0 * 12.95 + 2.0 * 7.99;
    assert!((model.total_mass - expected).abs() < 1e-3, "rotor mass {} kg", model.total_mass);
}

/// The rig in the explicit-node form: `node_x` and one 2.14 m segment give the same matrices as
/// the 14 one-element segments of rig.toml.
#[test]
fn explicit_node_positions_give_the_same_rotor_as_segments() {
    let segments = config("rig.toml");
    let model = RotorModel::assemble(&segments).unwrap();
    let positions: Vec<String> = model.node_x.iter().map(|x| format!("{x:?}")).collect();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/rig.toml");
    let text = std::fs::read_to_string(path).unwrap();
    // Keep everything but the shaft segments; add node_x and a single segment.
    let mut explicit = String::new();
    let mut skipping = false;
    for line in text.lines() {
        if line.starts_with("[[model.shaft]]") {
            skipping = true;
            continue;
        }
        if skipping && line.starts_with('[') {
            skipping = false;
        }
        if !skipping {
            explicit.push_str(line);
            explicit.push('\n');
        }
        if line.starts_with("theory") {
            explicit.push_str(&format!("node_x = [{}]\n", positions.join(", ")));
        }
    }
    explicit.push_str("\n[[model.shaft]]\nlength = 2.14\nouter_diameter = 0.05\nmaterial = \"steel\"\n");
    let other = RotorModel::assemble(&RotorConfig::from_toml(&explicit).unwrap()).unwrap();
    assert_eq!(other.dof_count(), model.dof_count());
    for (a, b) in [(&model.mass, &other.mass), (&model.stiffness, &other.stiffness), (&model.gyroscopic, &other.gyroscopic)] {
        let scale = (0..a.nrows()).flat_map(|r| (0..a.ncols()).map(move |c| (r, c))).map(|(r, c)| a[(r, c)].abs()).fold(0.0, f64::max);
        for r in 0..a.nrows() {
            for c in 0..a.ncols() {
                assert!((a[(r, c)] - b[(r, c)]).abs() <= 1e-12 * scale, "entry ({r}, {c}): {} against {}", a[(r, c)], b[(r, c)]);
            }
        }
    }
}

#[test]
fn bad_node_positions_are_refused_naming_the_field() {
    let base = |node_x: &str, shaft: &str| {
        format!(
            "[model]\nnode_x = {node_x}\n[[model.materials]]\nname = \"steel\"\nE = 2e11\nrho = 7800.0\nnu = 0.3\n{shaft}"
        )
    };
    let segment = |length: f64, extra: &str| format!("[[model.shaft]]\nlength = {length}\nouter_diameter = 0.05\nmaterial = \"steel\"\n{extra}");
    let cases = [
        (base("[0.0, 0.5, 0.4]", &segment(0.4, "")), "node_x[2] = 0.4: must be greater than node_x[1] = 0.5"),
        (base("[0.0]", &segment(0.4, "")), "node_x: 1 position(s)"),
        (base("[0.0, 0.2, 0.5]", &(segment(0.3, "") + &segment(0.2, ""))), "shaft[0]: ends at x = 0.3 m, which is not in node_x"),
        (base("[0.0, 0.2, 0.4]", &segment(0.5, "")), "shaft[0]: ends at x = 0.5 m"),
        (base("[0.0, 0.2, 0.4]", &segment(0.4, "elements = 2\n")), "shaft[0].elements: give node_x or elements per segment, not both"),
        (base("[0.0, 0.2, 0.5]", &segment(0.4, "")), "shaft[0]: ends at x = 0.4 m"),
        (format!("[model]\n[[model.materials]]\nname = \"steel\"\nE = 2e11\nrho = 7800.0\nnu = 0.3\n{}", segment(0.4, "")), "shaft[0].elements: missing"),
    ];
    for (text, expected) in cases {
        let err = RotorConfig::from_toml(&text).unwrap_err();
        assert!(err.contains(expected), "expected '{expected}' in: {err}");
    }
}
