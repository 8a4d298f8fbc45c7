//! The scheduled central controller (`control::hinf_lpv::central_scheduled_synthesis`) on the
//! thesis rig, hard preset, 18 modes (the LTI designs' model), 0.2 % modal damping, on
//! [0, 628] rad/s: the controller family is the central controller with the plant's own A(Omega)
//! (checked on the matrices), and thesis Fig. 3.25 by poles on a 40-mode model, against the LTI
//! design of 151 rad/s built by the same function with the same weights and decay rate.

use rotorsim::control::amb_design::{loop_abscissa, plant_with_modes};
use rotorsim::control::amb_plant::{augmented_plant, balancing_scaling, scale_states, AmbPlantSpec, HinfWeights};
use rotorsim::control::dense::{fro, scale};
use rotorsim::control::hinf_lpv::{central_scheduled_synthesis, CentralScheduledOptions};
use rotorsim::control::{AugmentedPlant, StateSpace};
use rotorsim::rotor::RotorModel;

mod common;
use common::rig;

const OMEGA_MAX: f64 = 628.0;
const MODES: usize = 18;
const CHECK_MODES: usize = 40;
const DAMPING: f64 = 0.002;

fn plant_at(model: &RotorModel, speed: f64, scaling: &[f64]) -> AugmentedPlant {
    let spec = AmbPlantSpec::thesis_rig(DAMPING);
    let mut p = augmented_plant(&plant_with_modes(model, &spec, MODES, speed).unwrap(), &HinfWeights::preset("hard-static").unwrap()).unwrap();
    p.sys = scale_states(&p.sys, scaling);
    p
}

fn rest_scaling(model: &RotorModel) -> Vec<f64> {
    let spec = AmbPlantSpec::thesis_rig(DAMPING);
    let rest = augmented_plant(&plant_with_modes(model, &spec, MODES, 0.0).unwrap(), &HinfWeights::preset("hard-static").unwrap()).unwrap();
    balancing_scaling(&rest.sys.a)
}

fn at(controllers: &[StateSpace], speed: f64) -> StateSpace {
    let l = speed / OMEGA_MAX;
    let (k0, k1) = (&controllers[0], &controllers[1]);
    StateSpace::new(&scale(&k0.a, 1.0 - l) + &scale(&k1.a, l), k0.b.clone(), k0.c.clone(), k0.d.clone()).unwrap()
}

#[test]
fn the_scheduled_central_controller_holds_where_the_lti_design_fails() {
    let model = rig();
    let scaling = rest_scaling(&model);
    let vertices = [plant_at(&model, 0.0, &scaling), plant_at(&model, OMEGA_MAX, &scaling)];
    let options = CentralScheduledOptions::default();
    let design = central_scheduled_synthesis(&vertices, &options).unwrap();
    let (k0, k1) = (&design.controllers[0], &design.controllers[1]);
    println!("centre optimum {:.4}, pair at {:.4}, vertex norms {:?}, certificate: {:?}", design.centre_optimum, design.riccati_gamma, design.vertex_norms, design.certificate.as_ref().map(|c| c.0));

    // The family: only A_K depends on the speed, and by exactly the plant's dA (A_K = A +
    // B1 B1'X / gamma^2 + B2 F + Z L C2 with X, Y, F, L, Z of the centre). Tolerance: rounding of
    // entries up to |A_K| ~ 1e6 over a dozen products, 1e-9 relative.
    for (name, a, b) in [("B", &k0.b, &k1.b), ("C", &k0.c, &k1.c), ("D", &k0.d, &k1.d)] {
        assert!(fro(&(a - b)) <= 1e-12 * fro(a), "vertex controllers differ in {name}");
    }
    let plant_da = &vertices[1].sys.a - &vertices[0].sys.a;
    let controller_da = &k1.a - &k0.a;
    let mismatch = fro(&(&controller_da - &plant_da));
    assert!(mismatch <= 1e-9 * fro(&k0.a), "A_K(628) - A_K(0) differs from the plant's dA by {mismatch:e} (|dA| {:e})", fro(&plant_da));
    // The vertex loops' frozen norms within 20 % of the level the pair was built at (measured
    // 4 %): the speed costs the centre's gains little performance.
    for n in &design.vertex_norms {
        assert!(*n < 1.2 * design.riccati_gamma, "vertex norm {n} against the pair's {}", design.riccati_gamma);
    }

    // The LTI design of 151 rad/s: the same function with both vertices at 151 rad/s (same
    // weights, same decay rate), i.e. the central controller of that plant.
    let lti_plant = plant_at(&model, 151.0, &scaling);
    let lti = central_scheduled_synthesis(&[lti_plant.clone(), lti_plant], &options).unwrap().controllers.remove(0);
    let spec = AmbPlantSpec::thesis_rig(DAMPING);
    let lti_151 = loop_abscissa(&model, &spec, CHECK_MODES, 151.0, &lti).unwrap();
    let lti_314 = loop_abscissa(&model, &spec, CHECK_MODES, 314.0, &lti).unwrap();
    println!("LTI of 151 rad/s on {CHECK_MODES} modes: max Re {lti_151:.3} at 151, {lti_314:.3} at 314 rad/s");
    // Measured -2.49 and +18.9 1/s: the decay rate (2 1/s) holds at the design speed only.
    assert!(lti_151 < -options.decay_rate * 0.99, "LTI at its design speed: {lti_151}");
    assert!(lti_314 > 0.0, "LTI at 314 rad/s: {lti_314}");
    // The scheduled controller at 17 speeds of [0, 628] (the CLI and rotorfmu/tests/design_rig.rs
    // check 315): left of -1.9 (measured -1.95 at 628 rad/s, -2.48 at 314).
    for k in 0..=16 {
        let speed = OMEGA_MAX * k as f64 / 16.0;
        let abscissa = loop_abscissa(&model, &spec, CHECK_MODES, speed, &at(&design.controllers, speed)).unwrap();
        assert!(abscissa < -1.9, "scheduled at {speed} rad/s: max Re {abscissa}");
    }
}

#[test]
fn bad_vertices_and_options_are_refused() {
    let model = rig();
    let scaling = rest_scaling(&model);
    let v0 = plant_at(&model, 0.0, &scaling);
    let mut v1 = plant_at(&model, OMEGA_MAX, &scaling);
    let options = CentralScheduledOptions::default();
    let err = central_scheduled_synthesis(&[v0.clone()], &options).unwrap_err();
    assert!(err.contains("two vertex plants"), "{err}");
    let err = central_scheduled_synthesis(&[v0.clone(), v1.clone()], &CentralScheduledOptions { gamma_factor: 1.0, ..options }).unwrap_err();
    assert!(err.contains("gamma factor"), "{err}");
    let err = central_scheduled_synthesis(&[v0.clone(), v1.clone()], &CentralScheduledOptions { decay_rate: f64::NAN, ..options }).unwrap_err();
    assert!(err.contains("decay rate"), "{err}");
    v1.sys.b[(0, 0)] += 1.0;
    let err = central_scheduled_synthesis(&[v0, v1], &options).unwrap_err();
    assert!(err.contains("differ in B"), "{err}");
}
