//! The Riccati LPV synthesis (`control::hinf_lpv`) on the thesis rig on [0, 628] rad/s (hard
//! preset, 4 modes, the plant of Fig. 3.19): the polytope's assumption (only A depends on the
//! speed, affinely), the certificate, and the scheduled loop at 41 speeds checked independently
//! of the certificate (plant built at each speed, poles by eigenvalues, norm by Hamiltonian
//! bisection). Also the refusal of vertices that differ in more than A.

use rotorsim::control::amb_design::plant_with_modes;
use rotorsim::control::amb_plant::{augmented_plant, balancing_scaling, scale_states, AmbPlantSpec, HinfWeights};
use rotorsim::control::dense::{fro, scale};
use rotorsim::control::hinf_lpv::{riccati_lpv_synthesis, RiccatiLpvOptions};
use rotorsim::control::{hinf_norm, lft_lower, AugmentedPlant, StateSpace};
use rotorsim::rotor::RotorModel;

mod common;
use common::rig;

const OMEGA_MAX: f64 = 628.0;
const MODES: usize = 4;

/// The augmented plant at `speed`, in the state scaling of the plant at rest (as `design lpv`).
fn plant_at(model: &RotorModel, speed: f64, scaling: &[f64]) -> AugmentedPlant {
    let spec = AmbPlantSpec::thesis_rig(0.0);
    let mut p = augmented_plant(&plant_with_modes(model, &spec, MODES, speed).unwrap(), &HinfWeights::preset("hard-static").unwrap()).unwrap();
    p.sys = scale_states(&p.sys, scaling);
    p
}

fn interpolate(controllers: &[StateSpace], l: f64) -> StateSpace {
    let mix = |a: &faer::Mat<f64>, b: &faer::Mat<f64>| &scale(a, 1.0 - l) + &scale(b, l);
    let (k0, k1) = (&controllers[0], &controllers[1]);
    StateSpace::new(mix(&k0.a, &k1.a), mix(&k0.b, &k1.b), mix(&k0.c, &k1.c), mix(&k0.d, &k1.d)).unwrap()
}

#[test]
fn the_rig_lpv_design_is_certified_and_holds_at_every_speed() {
    let model = rig();
    let spec = AmbPlantSpec::thesis_rig(0.0);
    let rest = augmented_plant(&plant_with_modes(&model, &spec, MODES, 0.0).unwrap(), &HinfWeights::preset("hard-static").unwrap()).unwrap();
    let scaling = balancing_scaling(&rest.sys.a);
    let vertices = [plant_at(&model, 0.0, &scaling), plant_at(&model, OMEGA_MAX, &scaling)];

    // The polytope: B, C, D equal, and A affine in the speed (the plant at 314 rad/s is the
    // vertices' mean to rounding; 1e-12 of |A| ~ 6e5 is ~1e-6 absolute).
    let middle = plant_at(&model, OMEGA_MAX / 2.0, &scaling);
    let mean = scale(&(&vertices[0].sys.a + &vertices[1].sys.a), 0.5);
    assert!(fro(&(&middle.sys.a - &mean)) <= 1e-12 * fro(&mean), "A is not affine in the speed");
    assert_eq!(fro(&(&vertices[0].sys.b - &vertices[1].sys.b)), 0.0);

    let options = RiccatiLpvOptions::default();
    let design = riccati_lpv_synthesis(&vertices, &options).unwrap();
    println!(
        "rig LPV on [0, {OMEGA_MAX}] rad/s, {MODES} modes: certified gamma {:.4} (vertex LTI optima {:?}), vertex norms {:?}, certificate {:?}, {} Riccati pairs",
        design.gamma, design.vertex_optima, design.vertex_norms, design.certificate, design.evaluations
    );
    // No LPV controller can beat the LTI optimum at either vertex.
    let lower = design.vertex_optima.iter().copied().fold(0.0, f64::max);
    assert!(design.gamma >= lower, "gamma {} below the vertex optimum {lower}", design.gamma);
    assert!(design.certificate.iter().all(|c| c.certified()), "{:?}", design.certificate);

    // 41 speeds, each plant built from the rotor model (not interpolated).
    let mut worst_norm = 0.0f64;
    let mut worst_abscissa = f64::NEG_INFINITY;
    for k in 0..=40 {
        let speed = OMEGA_MAX * k as f64 / 40.0;
        let plant = plant_at(&model, speed, &scaling);
        let controller = interpolate(&design.controllers, speed / OMEGA_MAX);
        let closed = lft_lower(&plant.sys, plant.nu, plant.ny, &controller).unwrap();
        let abscissa = closed.poles().unwrap().iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
        // The design guarantees poles left of -a (RiccatiLpvOptions::decay_rate); 1e-6
        // relative covers the eigenvalues' rounding on a loop with poles up to 1e6 rad/s.
        assert!(abscissa < -options.decay_rate * (1.0 - 1e-6), "{speed} rad/s: a pole at Re {abscissa}");
        let norm = hinf_norm(&closed, 1e-6).unwrap().value;
        assert!(norm <= design.gamma * (1.0 + 1e-6), "{speed} rad/s: norm {norm} above the certified {}", design.gamma);
        worst_norm = worst_norm.max(norm);
        worst_abscissa = worst_abscissa.max(abscissa);
    }
    println!("over 41 speeds: worst norm {worst_norm:.4}, largest real part {worst_abscissa:.3}");
}

#[test]
fn vertices_that_differ_in_more_than_a_are_refused() {
    let model = rig();
    let spec = AmbPlantSpec::thesis_rig(0.0);
    let rest = augmented_plant(&plant_with_modes(&model, &spec, MODES, 0.0).unwrap(), &HinfWeights::preset("hard-static").unwrap()).unwrap();
    let mut other = rest.clone();
    other.sys.b[(0, 0)] += 1.0;
    let err = riccati_lpv_synthesis(&[rest.clone(), other], &RiccatiLpvOptions::default()).unwrap_err();
    assert!(err.contains("differ in B"), "{err}");
    let err = riccati_lpv_synthesis(std::slice::from_ref(&rest), &RiccatiLpvOptions::default()).unwrap_err();
    assert!(err.contains("two vertex plants"), "{err}");
}
