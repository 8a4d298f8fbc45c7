//! The rig's H-infinity designs on the thesis's signals (issue 18, docs/CONTROL.md "The
//! eight-signal designs"): all four sensor planes, disturbances at the AMBs and the disks, the
//! first-order `W_yi` and `W_a` of the `hard` and `soft` presets, 10 design modes (the thesis's
//! "first 5 modes" per plane). Every loop is checked on the 40-mode rotor with its internal
//! damping and 0.2 % modal damping, the AMB low-pass, continuous and sampled at 8192 Hz.

use rotorsim::control::amb_design::{check_loop_with, design_amb_hinf, least_damped_below, loop_abscissa, sampled_spectral_radius, stability_onset, AmbDesignOptions};
use rotorsim::control::amb_plant::{widen_to_sensors, AmbPlantSpec, HinfWeights};
use rotorsim::control::StateSpace;
use rotorsim::rotor::RotorModel;

mod common;
use common::{pd, rig};

const MODES: usize = 10;
const CHECK_MODES: usize = 40;
const DAMPING: f64 = 0.002;

fn design(model: &RotorModel, preset: &str, speed: f64, order: Option<usize>) -> StateSpace {
    let options = AmbDesignOptions { modes: MODES, speed, weights: HinfWeights::preset(preset).unwrap(), order };
    let d = design_amb_hinf(model, &AmbPlantSpec::thesis_rig_hinf(DAMPING), &options).unwrap();
    println!("{preset} at {speed} rad/s: gamma {:.4}, order {}", d.synthesis.gamma, d.controller.order());
    d.controller
}

fn check() -> AmbPlantSpec {
    AmbPlantSpec::thesis_rig_hinf(DAMPING)
}

/// The rig's PD (inner sensors only) as a controller of the eight-signal plant: zero columns for
/// the end sensors, so its `H` is measured on the same outputs.
fn pd_on_eight_signals() -> StateSpace {
    widen_to_sensors(&pd(), &["s5".to_string(), "s11".to_string()], &check()).unwrap()
}

fn worst_over(model: &RotorModel, k: &StateSpace, speeds: impl Iterator<Item = f64>) -> (f64, f64) {
    speeds.map(|w| (loop_abscissa(model, &check(), CHECK_MODES, w, k).unwrap(), w)).fold((f64::NEG_INFINITY, f64::NAN), |a, b| if b.0 > a.0 { b } else { a })
}

/// Thesis 3.4.3: the 151 rad/s designs "stable at all rotational speeds reached" in the 2-30 Hz
/// run-up. Ours hold on all of [0, 628] rad/s (grid every 4 rad/s), with every closed-loop mode
/// below 100 Hz (the rigid-body and first two bending pairs) damped at least 5 % on the run-up's
/// band; the hard design's peak of H below PD's; sampled at 8192 Hz, stable.
#[test]
fn the_151_rad_s_designs_hold_over_the_whole_speed_range() {
    let model = rig();
    let pd = pd_on_eight_signals();
    let pd_peak = check_loop_with(&model, &check(), CHECK_MODES, 151.0, &pd, false).unwrap().peak_h;
    for preset in ["hard", "soft"] {
        let k = design(&model, preset, 151.0, None);
        // The thesis ran 32-40 states: 20 rotor, 4 low-pass, 8 W_yi, 4 W_a.
        assert_eq!(k.order(), 36);
        let (worst, at) = worst_over(&model, &k, (0..=157).map(|i| 4.0 * i as f64));
        println!("{preset}: worst max Re {worst:.3} at {at} rad/s");
        assert!(worst < 0.0, "{preset}: unstable at {at} rad/s (max Re {worst})");
        for w in [10.0, 50.0, 100.0, 151.0, 190.0] {
            let (zeta, p) = least_damped_below(&model, &check(), CHECK_MODES, w, &k, 100.0).unwrap().unwrap();
            println!("{preset} at {w}: least damped below 100 Hz {zeta:.4} ({:.1} Hz)", p.im / std::f64::consts::TAU);
            assert!(zeta >= 0.05, "{preset} at {w} rad/s: damping ratio {zeta} at {:.1} Hz", p.im / std::f64::consts::TAU);
        }
        let peak = check_loop_with(&model, &check(), CHECK_MODES, 151.0, &k, false).unwrap().peak_h;
        println!("{preset}: peak sigma(H) {peak:.4e} m/N (PD {pd_peak:.4e})");
        if preset == "hard" {
            assert!(peak < pd_peak, "hard: peak of H {peak} not below PD's {pd_peak}");
        }
        for w in [0.0, 151.0, 314.0] {
            let rho = sampled_spectral_radius(&model, &check(), CHECK_MODES, w, &k, 8192.0).unwrap();
            assert!(rho < 1.0, "{preset} sampled at 8192 Hz, {w} rad/s: spectral radius {rho}");
        }
    }
}

/// Thesis 3.7.3: a controller designed for -176 rad/s ran stable at +176 rad/s. Ours: designed
/// for -151 and -176 rad/s, stable at +151 and +176 rad/s, and the designs of -176 rad/s stable
/// beyond the thesis's onset of instability (a detuning of about 380 rad/s).
#[test]
fn the_detuned_designs_are_stable_at_the_opposite_speed() {
    let model = rig();
    for preset in ["hard", "soft"] {
        for design_speed in [-151.0, -176.0] {
            let k = design(&model, preset, design_speed, None);
            let a = loop_abscissa(&model, &check(), CHECK_MODES, -design_speed, &k).unwrap();
            println!("{preset} designed at {design_speed}, run at {}: max Re {a:.3}", -design_speed);
            assert!(a < 0.0, "{preset} designed at {design_speed} rad/s is unstable at {} rad/s ({a})", -design_speed);
        }
    }
    // Where the detuning breaks it: the first unstable speed above +176 rad/s, to 1 rad/s.
    for preset in ["hard", "soft"] {
        let k = design(&model, preset, -176.0, None);
        let (worst, at) = worst_over(&model, &k, (0..=157).map(|i| 4.0 * i as f64));
        let onset = if worst < 0.0 { f64::INFINITY } else { stability_onset(&model, &check(), CHECK_MODES, &k, 176.0, at, 1.0).unwrap() };
        println!("{preset} of -176 rad/s: stable from -176 up to {onset:.0} rad/s (detuning {:.0} rad/s)", onset + 176.0);
        assert!(onset + 176.0 >= 380.0, "{preset} of -176 rad/s: unstable from {onset} rad/s");
    }
}

/// Thesis 3.3.3's nominal designs at rest: stable from 0 up, over the whole range.
#[test]
fn the_rest_designs_hold_from_zero_up() {
    let model = rig();
    for preset in ["hard", "soft"] {
        let k = design(&model, preset, 0.0, None);
        let (worst, at) = worst_over(&model, &k, (0..=157).map(|i| 4.0 * i as f64));
        println!("{preset} of 0 rad/s: worst max Re {worst:.3} at {at} rad/s");
        assert!(worst < 0.0, "{preset} of 0 rad/s: unstable at {at} rad/s ({worst})");
    }
}

/// Thesis 3.4: Hankel reduction of the controllers to 24-28 states "without loss of
/// performance". The 28-state balanced truncation keeps stability over the whole range and the
/// peak of H within 10 % of the full order's.
#[test]
fn the_28_state_reductions_keep_stability_and_performance() {
    let model = rig();
    for preset in ["hard", "soft"] {
        let full = design(&model, preset, 151.0, None);
        let reduced = design(&model, preset, 151.0, Some(28));
        assert_eq!(reduced.order(), 28);
        let (worst, at) = worst_over(&model, &reduced, (0..=78).map(|i| 8.0 * i as f64));
        assert!(worst < 0.0, "{preset} reduced to 28: unstable at {at} rad/s ({worst})");
        let peak = |k: &StateSpace| check_loop_with(&model, &check(), CHECK_MODES, 151.0, k, false).unwrap().peak_h;
        let (pf, pr) = (peak(&full), peak(&reduced));
        println!("{preset}: peak sigma(H) full {pf:.4e}, 28 states {pr:.4e}");
        assert!((pr - pf).abs() <= 0.1 * pf, "{preset}: reduction moved the peak of H from {pf} to {pr}");
    }
}

/// The scheduled central controller (`design lpv --rotor ... --preset hard`, thesis 3.5-3.6) on
/// the eight-signal plants: vertices at 0 and 628 rad/s on the 10-mode design model, the vertex
/// controllers interpolated as the controller FMU does (3.41). Stable on the 40-mode model at
/// every frozen speed of a 4 rad/s grid of [0, 628] rad/s (measured worst -4.33 1/s at 628), with
/// the peak of H of the LTI hard design (measured 3.40e-6 against 3.43e-6 m/N). Not committed as
/// an FMU, and not certified for a varying speed (docs/CONTROL.md).
#[test]
fn the_eight_signal_lpv_design_holds_at_every_frozen_speed() {
    use rotorsim::control::amb_design::plant_with_modes;
    use rotorsim::control::amb_plant::{augmented_plant, balancing_scaling, scale_states};
    use rotorsim::control::dense::scale;
    use rotorsim::control::hinf_lpv::{central_scheduled_synthesis, CentralScheduledOptions};
    let model = rig();
    let spec = AmbPlantSpec::thesis_rig_hinf(DAMPING);
    let weights = HinfWeights::preset("hard").unwrap();
    let mut vertices: Vec<_> = [0.0, 628.0].iter().map(|&w| augmented_plant(&plant_with_modes(&model, &spec, MODES, w).unwrap(), &weights).unwrap()).collect();
    let scaling = balancing_scaling(&vertices[0].sys.a);
    for v in &mut vertices {
        v.sys = scale_states(&v.sys, &scaling);
    }
    let design = central_scheduled_synthesis(&vertices, &CentralScheduledOptions::default()).unwrap();
    println!("eight-signal LPV: pair at {:.4}, vertex norms {:?}", design.riccati_gamma, design.vertex_norms);
    let (k0, k1) = (&design.controllers[0], &design.controllers[1]);
    let at = |speed: f64| {
        let l = speed / 628.0;
        StateSpace::new(&scale(&k0.a, 1.0 - l) + &scale(&k1.a, l), k0.b.clone(), k0.c.clone(), k0.d.clone()).unwrap()
    };
    let mut worst = (f64::NEG_INFINITY, 0.0);
    for i in 0..=157 {
        let w = 4.0 * i as f64;
        let a = loop_abscissa(&model, &check(), CHECK_MODES, w, &at(w)).unwrap();
        if a > worst.0 {
            worst = (a, w);
        }
    }
    println!("eight-signal LPV: worst max Re {:.3} at {} rad/s", worst.0, worst.1);
    assert!(worst.0 < 0.0, "unstable at {} rad/s ({})", worst.1, worst.0);
    let lti = design_amb_hinf(&model, &spec, &AmbDesignOptions { modes: MODES, speed: 151.0, weights, order: None }).unwrap().controller;
    let peak = |k: &StateSpace| check_loop_with(&model, &check(), CHECK_MODES, 151.0, k, false).unwrap().peak_h;
    let (p_lpv, p_lti) = (peak(&at(151.0)), peak(&lti));
    println!("peak sigma(H) at 151 rad/s: LPV {p_lpv:.4e}, LTI {p_lti:.4e}");
    // Thesis 3.6.2: the gain-scheduled design performs somewhat worse than the LTI one; here
    // within 10 % either way.
    assert!((p_lpv - p_lti).abs() <= 0.1 * p_lti);
}
