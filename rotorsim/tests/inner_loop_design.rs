//! The Fig. 3.7 design (an inner PD loop closed inside the augmented plant,
//! `amb_design::design_amb_hinf_inner_loop`) against the plain Fig. 3.8 design: a change of
//! controller variable `K = K_PD + K_outer`, so the optimal gamma must be the same. With the
//! PD's feedthrough left to the outer controller (the D11 loop shift) it is; the total
//! controller is checked on the augmented plant (its closed-loop norm, computed independently
//! by Hamiltonian bisection, is at most gamma) and on the rig (stable at the design speed).

use rotorsim::control::amb_design::{check_loop, design_amb_hinf, design_amb_hinf_inner_loop, plant_with_modes, AmbDesignOptions, InnerFeedthrough};
use rotorsim::control::amb_plant::{augmented_plant, balance_states, AmbPlantSpec, HinfWeights};
use rotorsim::control::{hinf_norm, lft_lower};

mod common;
use common::{rig, pd};

fn compare(modes: usize, speed: f64, damping: f64) {
    let model = rig();
    let spec = AmbPlantSpec::thesis_rig(damping);
    let options = AmbDesignOptions { modes, speed, weights: HinfWeights::preset("hard-static").unwrap(), order: None };
    let plain = design_amb_hinf(&model, &spec, &options).unwrap();
    let (inner, outer) = design_amb_hinf_inner_loop(&model, &spec, &options, &pd(), InnerFeedthrough::InController).unwrap();
    let full = design_amb_hinf_inner_loop(&model, &spec, &options, &pd(), InnerFeedthrough::InPlant);
    println!(
        "{modes} modes, {speed} rad/s, damping {damping}: gamma plain {:.6}, inner PD (feedthrough in the controller) {:.6} (outer order {}, total {}), inner PD (whole PD in the plant) {}",
        plain.synthesis.gamma,
        inner.synthesis.gamma,
        outer.order(),
        inner.controller.order(),
        match &full {
            Ok((d, _)) => format!("{:.6}", d.synthesis.gamma),
            Err(e) => format!("failed: {e}"),
        }
    );
    // Same optimum: both bisections stop within 1e-6 relative of their optimum, and 1e-3 is
    // the brief's (and the python-control comparison's) tolerance.
    assert!((inner.synthesis.gamma / plain.synthesis.gamma - 1.0).abs() < 1e-3);
    // The total controller K_PD + K_outer on the original augmented plant: norm <= gamma.
    let mut p = augmented_plant(&plant_with_modes(&model, &spec, modes, speed).unwrap(), &options.weights).unwrap();
    p.sys = balance_states(&p.sys);
    let cl = balance_states(&lft_lower(&p.sys, p.nu, p.ny, &inner.controller).unwrap());
    assert!(cl.is_stable().unwrap());
    let norm = hinf_norm(&cl, 1e-6).unwrap();
    println!("  total controller on the Fig. 3.8 plant: ||F_l(P, K)|| {:.6}", norm.value);
    // gamma is an upper bound; the bisection's tolerance 1e-6 relative.
    assert!(norm.value <= inner.synthesis.gamma * (1.0 + 1e-6));
    // Both loops on the design model and on 40 modes at the design speed.
    for m in [modes, 40] {
        let a = check_loop(&model, &spec, m, speed, &plain.controller).unwrap();
        let b = check_loop(&model, &spec, m, speed, &inner.controller).unwrap();
        println!("  {m} modes, {speed} rad/s: max Re plain {:.4} ({:.2} j), inner {:.4} ({:.2} j); peak H plain {:.4e}, inner {:.4e}", a.max_real_part, a.worst_pole.1, b.max_real_part, b.worst_pole.1, a.peak_h, b.peak_h);
        if m == modes {
            assert!(b.stable());
        }
    }
}

#[test]
fn inner_pd_loop_gives_the_plain_optimum_4_modes() {
    compare(4, 151.0, 0.002);
}

/// The case of `rotorsim-lmi --example rig_lpv -- 4 628 inner` (undamped, the vertices 0 and
/// 628 rad/s), where docs/CONTROL.md reported the Riccati synthesis stopping at gamma 3.67.
#[test]
fn inner_pd_loop_gives_the_plain_optimum_undamped_vertices() {
    compare(4, 0.0, 0.0);
    compare(4, 628.0, 0.0);
}

#[test]
fn inner_pd_loop_gives_the_plain_optimum_18_modes() {
    compare(18, 151.0, 0.002);
}

/// The exact plants of `rig_lpv -- 4 628 inner`: the whole PD closed inside the augmented plant
/// (`with_inner_loop`, D11 = D12 D_PD D21 included), both vertices in the state scaling that
/// balances the 0 rad/s vertex, the Riccati synthesis directly: the plain optimum at both.
#[test]
fn rig_lpv_inner_plants_reach_the_riccati_optimum() {
    use rotorsim::control::amb_plant::{balancing_scaling, scale_states, with_inner_loop};
    use rotorsim::control::hinf_synthesis;
    let model = rig();
    let spec = AmbPlantSpec::thesis_rig(0.0);
    let weights = HinfWeights::preset("hard-static").unwrap();
    let plain: Vec<_> = [0.0, 628.0].iter().map(|&w| augmented_plant(&plant_with_modes(&model, &spec, 4, w).unwrap(), &weights).unwrap()).collect();
    let mut inner: Vec<_> = plain.iter().map(|p| with_inner_loop(p, &pd()).unwrap()).collect();
    let scaling = balancing_scaling(&inner[0].sys.a);
    for v in &mut inner {
        v.sys = scale_states(&v.sys, &scaling);
    }
    for (p, v) in plain.iter().zip(&inner) {
        let mut p = p.clone();
        p.sys = balance_states(&p.sys);
        let (g_plain, g_inner) = (hinf_synthesis(&p, Default::default()).unwrap().gamma, hinf_synthesis(v, Default::default()).unwrap().gamma);
        println!("gamma plain {g_plain:.6}, inner-loop plant {g_inner:.6}");
        // Same tolerance as above.
        assert!((g_inner / g_plain - 1.0).abs() < 1e-3);
    }
}
