//! `rotorfmu design hinf --rotor`: the rig designs of docs/CONTROL.md, end to end, and the
//! committed controller files checked in closed loop with a 40-mode model, independently of the
//! design run (the files are read as the controller FMU reads them).

use rotorsim::amb::AmbParameters;
use rotorsim::control::amb_design::{check_loop, sampled_spectral_radius};
use rotorsim::control::amb_plant::{AmbPlantSpec, PlantActuator, PlantSensor};
use rotorsim::control::StateSpace;
use rotorsim::controller::{Controller, ControllerConfig};
use rotorsim::rotor::{RotorConfig, RotorModel};
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn rig() -> RotorModel {
    let text = std::fs::read_to_string(root().join("configs/rig.toml")).unwrap();
    RotorModel::assemble(&RotorConfig::from_toml(&text).unwrap()).unwrap()
}

/// The check model of docs/CONTROL.md: 0.2 % modal damping (the rotor file has none).
fn spec() -> AmbPlantSpec {
    let amb = AmbParameters::thesis();
    AmbPlantSpec {
        actuators: ["amb_de", "amb_nde"].iter().map(|s| PlantActuator { station: s.to_string(), amb: amb.clone() }).collect(),
        sensors: ["s5", "s11"].iter().map(|s| PlantSensor { station: s.to_string(), axis_angle: amb.axis_angle }).collect(),
        low_pass: true,
        modal_damping_ratio: 0.002,
    }
}

fn law(file: &str) -> StateSpace {
    let text = std::fs::read_to_string(root().join(file)).unwrap();
    let table: toml::Table = toml::from_str(&text).unwrap();
    let config: ControllerConfig = table["model"].clone().try_into().unwrap();
    Controller::new(&config).expect("the controller FMU accepts the file");
    let lti = Controller::continuous_law(&config).unwrap();
    StateSpace::new(lti.a, lti.b, lti.c, lti.d).unwrap()
}

/// At the design speed (151 rad/s) both committed designs are stable with 40 modes (22 more than
/// the design model), and the hard one has a lower peak of sigma_max(H) than the PD controller
/// of configs/rig-pd-controller.toml on the same model. The other speeds are reported in
/// docs/CONTROL.md: these LTI designs are not stable there (thesis 3.3.4 makes the same point).
#[test]
fn committed_rig_designs_are_stable_with_40_modes_at_the_design_speed() {
    let model = rig();
    let pd = check_loop(&model, &spec(), 40, 151.0, &law("configs/rig-pd-controller.toml")).unwrap();
    assert!(pd.stable(), "PD: {pd:?}");
    for file in ["configs/rig-hinf-hard.toml", "configs/rig-hinf-soft.toml"] {
        let check = check_loop(&model, &spec(), 40, 151.0, &law(file)).unwrap();
        assert!(check.stable(), "{file}: {check:?}");
        assert!(check.peak_h.is_finite() && check.peak_h > 0.0);
        // As the controller FMU runs it: zero-order hold at the file's 8192 Hz.
        let radius = sampled_spectral_radius(&model, &spec(), 40, 151.0, &law(file), 8192.0).unwrap();
        assert!(radius < 1.0, "{file}: sampled loop spectral radius {radius}");
        if file.contains("hard") {
            assert!(check.peak_h < pd.peak_h, "hard: peak sigma(H) {} not below PD's {}", check.peak_h, pd.peak_h);
        }
    }
}

/// The command writes a controller the FMU accepts and a report whose gamma is below 1 and
/// whose checks agree with an independent closed loop of the written file.
#[test]
fn design_command_writes_a_controller_and_a_consistent_report() {
    let dir = std::env::temp_dir().join(format!("rotorfmu-design-rig-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (out, report, plot) = (dir.join("k.toml"), dir.join("k.json"), dir.join("k.png"));
    let output = Command::new(env!("CARGO_BIN_EXE_rotorfmu"))
        .current_dir(root())
        .args(["design", "hinf", "--rotor", "configs/rig.toml", "--preset", "hard", "--speed", "151", "--modes", "18"])
        .args(["--damping", "0.002", "--check-damping", "0.002", "--check-modes", "30"])
        .arg("--report")
        .arg(&report)
        .arg("--plot")
        .arg(&plot)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(output.status.success(), "{}", String::from_utf8_lossy(&output.stderr));
    let r: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    let gamma = r["gamma"].as_f64().unwrap();
    assert!(gamma > 0.0 && gamma < 1.0, "gamma {gamma}");
    assert!(r["design_model_check"]["stable"].as_bool().unwrap());
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("fmu = \"controller\"") && text.contains("sample_rate = 8192.0"));
    assert!(text.contains(&format!("gamma = {gamma:.6}")));
    let table: toml::Table = toml::from_str(&text).unwrap();
    let config: ControllerConfig = table["model"].clone().try_into().unwrap();
    let lti = Controller::continuous_law(&config).unwrap();
    let k = StateSpace::new(lti.a, lti.b, lti.c, lti.d).unwrap();
    let check = check_loop(&rig(), &spec(), 30, 151.0, &k).unwrap();
    let reported = r["hinf_checks"].as_array().unwrap().iter().find(|c| c["speed_rad_s"].as_f64() == Some(151.0)).unwrap();
    // The file stores the matrices in round-trip precision: the same loop to rounding.
    assert!((reported["max_real_part"].as_f64().unwrap() - check.max_real_part).abs() <= 1e-6 * check.max_real_part.abs().max(1.0));
    // The figure of the loop's frequency responses (its curves are tested in
    // rotorsim/tests/loop_margins.rs): a PNG, five panels wide.
    let png = std::fs::read(&plot).unwrap();
    assert!(png.starts_with(b"\x89PNG") && png.len() > 20_000, "{} bytes", png.len());
    // Without --rotor the plant-JSON form is still required.
    let bad = Command::new(env!("CARGO_BIN_EXE_rotorfmu")).args(["design", "hinf"]).output().unwrap();
    assert!(!bad.status.success());
    std::fs::remove_dir_all(&dir).unwrap();
}
