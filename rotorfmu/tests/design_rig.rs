//! `rotorfmu design hinf --rotor`: the rig designs of docs/CONTROL.md, end to end, and the
//! committed controller files checked in closed loop with a 40-mode model, independently of the
//! design run (the files are read as the controller FMU reads them).

use rotorsim::amb::AmbParameters;
use rotorsim::control::amb_design::{check_loop, sampled_spectral_radius};
use rotorsim::control::amb_plant::{widen_to_sensors, AmbPlantSpec, PlantActuator, PlantSensor};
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
        disturbance_stations: Vec::new(),
    }
}

fn law(file: &str) -> StateSpace {
    state_space(Controller::continuous_law(&config(file)).unwrap())
}

/// The first reading's designs (inner sensors, static W_yi; configs/rig-hinf-*-static.toml): at
/// the design speed (151 rad/s) stable with 40 modes (22 more than the design model), and the
/// hard one has a lower peak of sigma_max(H) than the PD controller of
/// configs/rig-pd-controller.toml on the same model. Away from 151 rad/s they are not stable
/// (docs/CONTROL.md; the next test).
#[test]
fn first_reading_designs_are_stable_with_40_modes_at_the_design_speed() {
    let model = rig();
    let pd = check_loop(&model, &spec(), 40, 151.0, &law("configs/rig-pd-controller.toml")).unwrap();
    assert!(pd.stable(), "PD: {pd:?}");
    for file in ["configs/rig-hinf-hard-static.toml", "configs/rig-hinf-soft-static.toml"] {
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

/// The committed eight-signal designs (configs/rig-hinf-{hard,soft}.toml of 151 rad/s and
/// -0.toml of 0 rad/s), read as the controller FMU reads them: inputs the four sensor planes in
/// the plant's order, stable on the 40-mode model at every speed of a 4 rad/s grid of [0, 628],
/// sampled at 8192 Hz stable at 0, 151 and 314 rad/s, and the hard designs' peak of H below PD's
/// on the same eight outputs (PD reads the inner sensors only).
#[test]
fn committed_eight_signal_designs_hold_over_the_speed_range() {
    let model = rig();
    let spec8 = AmbPlantSpec::thesis_rig_hinf(0.002);
    let pd = widen_to_sensors(&law("configs/rig-pd-controller.toml"), &["s5".to_string(), "s11".to_string()], &spec8).unwrap();
    let pd_peak = check_loop(&model, &spec8, 40, 151.0, &pd).unwrap().peak_h;
    for file in ["configs/rig-hinf-hard.toml", "configs/rig-hinf-soft.toml", "configs/rig-hinf-hard-0.toml", "configs/rig-hinf-soft-0.toml"] {
        let names: Vec<String> = config(file).sensors.iter().map(|s| s.name.clone()).collect();
        let planes: Vec<String> = spec8.sensors.iter().map(|s| s.station.clone()).collect();
        assert_eq!(names, planes, "{file}");
        let k = law(file);
        for i in 0..=157 {
            let w = 4.0 * i as f64;
            let a = rotorsim::control::amb_design::loop_abscissa(&model, &spec8, 40, w, &k).unwrap();
            assert!(a < 0.0, "{file}: unstable at {w} rad/s (max Re {a})");
        }
        for w in [0.0, 151.0, 314.0] {
            let radius = sampled_spectral_radius(&model, &spec8, 40, w, &k, 8192.0).unwrap();
            assert!(radius < 1.0, "{file}: sampled at {w} rad/s, spectral radius {radius}");
        }
        if file.contains("hard") {
            let peak = check_loop(&model, &spec8, 40, 151.0, &k).unwrap().peak_h;
            assert!(peak < pd_peak, "{file}: peak sigma(H) {peak} not below PD's {pd_peak}");
        }
    }
}

/// The eight-signal LPV designs (configs/rig-lpv8-{hard,soft}.toml, `design lpv --preset
/// hard|soft`), read as the controller FMU reads them (`Controller::continuous_law_at`, the
/// convex combination (3.41)): stable on the 40-mode model at every frozen speed of a 4 rad/s grid
/// of [0, 628] rad/s, sampled at 8192 Hz stable at 0, 314 and 628 rad/s, and the hard one's peak
/// of H at 151 rad/s within 10 % of the LTI hard design's (measured 3.40e-6 against 3.43e-6 m/N).
#[test]
fn committed_eight_signal_lpv_designs_hold_at_every_frozen_speed() {
    let model = rig();
    let spec8 = AmbPlantSpec::thesis_rig_hinf(0.002);
    let lti_peak = check_loop(&model, &spec8, 40, 151.0, &law("configs/rig-hinf-hard.toml")).unwrap().peak_h;
    for file in ["configs/rig-lpv8-hard.toml", "configs/rig-lpv8-soft.toml"] {
        let lpv = config(file);
        for i in 0..=157 {
            let w = 4.0 * i as f64;
            let k = state_space(Controller::continuous_law_at(&lpv, w).unwrap());
            let a = rotorsim::control::amb_design::loop_abscissa(&model, &spec8, 40, w, &k).unwrap();
            assert!(a < 0.0, "{file}: unstable at {w} rad/s (max Re {a})");
        }
        for w in [0.0, 314.0, 628.0] {
            let sampled = state_space(Controller::sampled_law_at(&lpv, w).unwrap());
            let radius = rotorsim::control::amb_design::sampled_spectral_radius_of(&model, &spec8, 40, w, &sampled, 8192.0).unwrap();
            assert!(radius < 1.0, "{file} sampled at {w} rad/s: spectral radius {radius}");
        }
        if file.contains("hard") {
            let k = state_space(Controller::continuous_law_at(&lpv, 151.0).unwrap());
            let peak = check_loop(&model, &spec8, 40, 151.0, &k).unwrap().peak_h;
            assert!((peak - lti_peak).abs() <= 0.1 * lti_peak, "{file}: peak of H {peak} against the LTI's {lti_peak}");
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
        .args(["design", "hinf", "--rotor", "configs/rig.toml", "--preset", "hard-static", "--speed", "151", "--modes", "18"])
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

fn config(file: &str) -> ControllerConfig {
    let text = std::fs::read_to_string(root().join(file)).unwrap();
    let table: toml::Table = toml::from_str(&text).unwrap();
    let config: ControllerConfig = table["model"].clone().try_into().unwrap();
    Controller::new(&config).expect("the controller FMU accepts the file");
    config
}

fn state_space(lti: rotorsim::controller::Lti) -> StateSpace {
    StateSpace::new(lti.a, lti.b, lti.c, lti.d).unwrap()
}

/// Thesis Fig. 3.25 by closed-loop poles, on the 40-mode check model (22 modes more than either
/// design model), with the committed files read as the controller FMU reads them: the LTI hard
/// design of 151 rad/s is stable there and unstable at 314 rad/s; the LPV controller
/// (configs/rig-lpv-hard.toml, scheduled on the speed) is stable at both, continuous and as the
/// FMU samples it at 8192 Hz (the convex combination of the zero-order-hold vertices).
#[test]
fn lti_design_of_151_fails_at_314_where_the_lpv_controller_holds() {
    let model = rig();
    // The first reading's design: the eight-signal ones hold at 314 rad/s too (previous test).
    let lti = law("configs/rig-hinf-hard-static.toml");
    let at_151 = check_loop(&model, &spec(), 40, 151.0, &lti).unwrap();
    let at_314 = check_loop(&model, &spec(), 40, 314.0, &lti).unwrap();
    assert!(at_151.stable(), "LTI at its design speed: {at_151:?}");
    // docs/CONTROL.md: +16.0 1/s; any positive real part is the claim.
    assert!(!at_314.stable(), "LTI at 314 rad/s: {at_314:?}");
    let lpv = config("configs/rig-lpv-hard.toml");
    for speed in [151.0, 314.0] {
        let k = state_space(Controller::continuous_law_at(&lpv, speed).unwrap());
        let check = check_loop(&model, &spec(), 40, speed, &k).unwrap();
        // The design's decay rate is 2 1/s; docs/rig-lpv-hard.json reports -2.24 and -2.48 here.
        assert!(check.max_real_part < -1.0, "LPV at {speed} rad/s: {check:?}");
        let sampled = state_space(Controller::sampled_law_at(&lpv, speed).unwrap());
        let radius = rotorsim::control::amb_design::sampled_spectral_radius_of(&model, &spec(), 40, speed, &sampled, 8192.0).unwrap();
        assert!(radius < 1.0, "LPV sampled at {speed} rad/s: spectral radius {radius}");
        // Performance near the LTI design's at its speed: the peak of sigma_max(H) within a factor
        // 1.5 of the LTI one (measured 2.93e-6 against 2.71e-6; the thesis finds LPV worse too).
        assert!(check.peak_h < 1.5 * at_151.peak_h, "LPV peak H {} against LTI {}", check.peak_h, at_151.peak_h);
    }
}

/// The LPV controller on a fine speed grid of [0, 628] rad/s with the 40-mode model: stable at
/// every frozen speed (the `central` design has no common Lyapunov matrix, so the grid is the
/// evidence). Between the report's points, 31.4 rad/s apart, the abscissa moves by at most
/// 0.06 1/s, so between points 2 rad/s apart it cannot reach the axis from -1.95.
#[test]
fn lpv_controller_is_stable_on_a_fine_speed_grid() {
    let model = rig();
    let lpv = config("configs/rig-lpv-hard.toml");
    let mut worst = f64::NEG_INFINITY;
    for k in 0..=314 {
        let speed = 2.0 * k as f64;
        let controller = state_space(Controller::continuous_law_at(&lpv, speed).unwrap());
        let abscissa = rotorsim::control::amb_design::loop_abscissa(&model, &spec(), 40, speed, &controller).unwrap();
        assert!(abscissa < 0.0, "unstable at {speed} rad/s: max Re {abscissa}");
        worst = worst.max(abscissa);
    }
    // docs/rig-lpv-hard.json: -1.954 at 628 rad/s.
    assert!(worst < -1.0, "worst max Re {worst}");
}

/// The committed LPV controller is stable for any speed trajectory on [0, 628] rad/s, however
/// fast (thesis 3.49), on its 18-mode design model: the common Lyapunov matrix of
/// docs/rig-lpv-certificate.json (found by `rotorsim-lmi`'s barrier solver, example
/// `rig_lpv_certificate`) satisfies `A_i'P + P A_i + 2 a P < 0` at both vertex closed loops,
/// hence at every convex combination, which is the closed loop at any speed (plant and controller
/// affine in the speed, B, C, D fixed). Checked here independently of the solver: eigenvalues in
/// the coordinates where P = I, against their rounding bound (`cqlf::lyapunov_check`), on the
/// loops balanced by a power-of-2 diagonal scaling (the same matrices exactly; P transformed
/// exactly). Rate: 1.5 1/s, below the 1.70 the example certifies and the frozen loops' slowest
/// mode, -1.95 1/s, which bounds any quadratic rate.
#[test]
fn lpv_controller_has_a_common_lyapunov_matrix() {
    // Found at 1.70 1/s (docs/CONTROL.md); checked at 1.5.
    check_lyapunov_certificate("configs/rig-lpv-hard.toml", "docs/rig-lpv-certificate.json", &AmbPlantSpec::thesis_rig(0.002), 18, 1.5);
}

/// The same for the eight-signal LPV designs (configs/rig-lpv8-{hard,soft}.toml, their 10-mode design
/// model): found at 0.251 1/s (`CONTROLLER=rig-lpv8-hard.toml cargo run --release -p
/// rotorsim-lmi --example rig_lpv_certificate`), checked at 0.2.
#[test]
fn eight_signal_lpv_controller_has_a_common_lyapunov_matrix() {
    check_lyapunov_certificate("configs/rig-lpv8-hard.toml", "docs/rig-lpv8-hard-certificate.json", &AmbPlantSpec::thesis_rig_hinf(0.002), 10, 0.2);
    // The soft one: found at 0.645 1/s, checked at 0.5.
    check_lyapunov_certificate("configs/rig-lpv8-soft.toml", "docs/rig-lpv8-soft-certificate.json", &AmbPlantSpec::thesis_rig_hinf(0.002), 10, 0.5);
}

/// The committed P satisfies `A'P + PA + 2 rate P < 0` at both vertex closed loops and at the
/// centre, on the loops balanced by powers of 2 (exactly the loops), and the identity does not.
fn check_lyapunov_certificate(file: &str, certificate: &str, spec: &AmbPlantSpec, modes: usize, rate: f64) {
    use rotorsim::control::amb_design::plant_with_modes;
    use rotorsim::control::amb_plant::{balancing_scaling, closed_loop};
    let model = rig();
    let lpv = config(file);
    let loops: Vec<faer::Mat<f64>> = [0.0, 628.0]
        .iter()
        .map(|&w| closed_loop(&plant_with_modes(&model, spec, modes, w).unwrap(), &state_space(Controller::continuous_law_at(&lpv, w).unwrap())).unwrap().a)
        .collect();
    let text = std::fs::read_to_string(root().join(certificate)).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    let rows = json["P"].as_array().unwrap();
    let n = loops[0].nrows();
    assert_eq!(rows.len(), n, "the certificate's order against the closed loop's");
    let p = faer::Mat::<f64>::from_fn(n, n, |r, c| rows[r][c].as_f64().unwrap());
    let centre = faer::Mat::<f64>::from_fn(n, n, |r, c| 0.5 * (loops[0][(r, c)] + loops[1][(r, c)]));
    let d = balancing_scaling(&centre);
    assert!(d.iter().all(|x| x.log2().fract() == 0.0), "the balancing is by powers of 2");
    for (k, l) in [(0.0, "0 rad/s"), (0.5, "314 rad/s"), (1.0, "628 rad/s")] {
        // A~ = D^-1 A D and P~ = D P D: exact (powers of 2); the mid point by one rounding.
        let a = faer::Mat::<f64>::from_fn(n, n, |r, c| ((1.0 - k) * loops[0][(r, c)] + k * loops[1][(r, c)]) * d[c] / d[r]);
        let pb = faer::Mat::<f64>::from_fn(n, n, |r, c| p[(r, c)] * d[r] * d[c]);
        let check = rotorsim_lmi::cqlf::lyapunov_check(&a, &pb, rate).unwrap();
        assert!(check.certified(), "{file}, {l}: largest eigenvalue {} against the rounding bound {}", check.largest, check.rounding);
        // The check has teeth: the identity, in these same coordinates, certifies nothing.
        let identity = faer::Mat::<f64>::from_fn(n, n, |r, c| if r == c { 1.0 } else { 0.0 });
        assert!(!rotorsim_lmi::cqlf::lyapunov_check(&a, &identity, 0.0).unwrap().certified(), "{file}, {l}: P = I");
    }
}
