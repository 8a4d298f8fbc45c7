//! Reduction and discretisation of synthesised H-infinity controllers (SPEC.md section 7: the
//! thesis reduced its controllers by balanced truncation and ran them by zero-order hold at
//! 8192 Hz).

use faer::Mat;
use rotorsim::control::{hinf_controller_at, balanced_truncation, c2d_zoh, hinf_norm, hinf_synthesis, lft_lower, read_plant_json, HinfOptions, StateSpace};
use std::path::PathBuf;

fn design(name: &str) -> (rotorsim::control::AugmentedPlant, StateSpace) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/hinf").join(format!("{name}.json"));
    let plant = read_plant_json(&std::fs::read_to_string(path).unwrap()).unwrap();
    let k = hinf_synthesis(&plant, HinfOptions::default()).unwrap().controller;
    (plant, k)
}

/// Glover's bounds on the truncation error of a synthesised controller, the error norm computed
/// by the Hamiltonian routine: sigma_{r+1} <= ||K - K_r||_inf <= 2 sum_{i>r} sigma_i.
#[test]
fn truncated_rigid_rotor_controller_obeys_the_hankel_bounds() {
    let (_, k) = design("mimo_rigid_rotor");
    assert!(k.is_stable().unwrap(), "this design's controller is stable (else truncation does not apply)");
    let full = balanced_truncation(&k, k.order()).unwrap();
    eprintln!("Hankel singular values of the rigid-rotor controller: {:?}", full.hankel_singular_values.iter().map(|s| format!("{s:.3e}")).collect::<Vec<_>>());
    for order in 1..k.order() {
        let red = balanced_truncation(&k, order).unwrap();
        let err = hinf_norm(&k.minus(&red.reduced).unwrap(), 1e-9).unwrap().value;
        let lower = red.hankel_singular_values[order];
        // 1e-6 relative: the norm is computed to 1e-9; the Gramians carry rounding of their solves.
        assert!(err >= lower * (1.0 - 1e-6) && err <= red.error_bound * (1.0 + 1e-6), "order {order}: {lower:.4e} <= {err:.4e} <= {:.4e}", red.error_bound);
    }
}

/// Step invariance of the zero-order hold: the discretised controller's step response at the
/// samples equals the continuous one, here integrated independently by RK4 with 2000 substeps
/// per sample. Measured difference 4.1e-9 relative, the same with 500 substeps, so it is rounding
/// (amplified by cancellation in the controller's unbalanced C x), not integration error; bound
/// 1e-8. The controller is designed 5 % above the optimal gamma, as practical designs are:
/// the near-optimal one has a pole at -4e7 rad/s that RK4 at this step cannot follow.
#[test]
fn zoh_controller_is_step_invariant() {
    let (plant, _) = design("amb_one_axis");
    let gamma = hinf_synthesis(&plant, HinfOptions::default()).unwrap().gamma;
    let k = hinf_controller_at(&plant, 1.05 * gamma).unwrap();
    let ts = 1.0 / 8192.0;
    let kd = c2d_zoh(&k, ts).unwrap();
    let n = k.order();
    let u = Mat::<f64>::from_fn(k.inputs(), 1, |_, _| 1.0);
    let bu = &k.b * &u;
    let f = |x: &Mat<f64>| &k.a * x + &bu;
    let mut xc = Mat::<f64>::zeros(n, 1);
    let mut xd = Mat::<f64>::zeros(n, 1);
    let h = ts / 2000.0;
    let mut worst = 0.0f64;
    for _ in 0..40 {
        for _ in 0..2000 {
            let k1 = f(&xc);
            let k2 = f(&(&xc + &k1 * (h / 2.0)));
            let k3 = f(&(&xc + &k2 * (h / 2.0)));
            let k4 = f(&(&xc + &k3 * h));
            xc = &xc + (&k1 + &k2 * 2.0 + &k3 * 2.0 + &k4) * (h / 6.0);
        }
        xd = &kd.a * &xd + &kd.b * &u;
        let yc = &k.c * &xc + &k.d * &u;
        let yd = &kd.c * &xd + &kd.d * &u;
        let scale = yc.norm_max().max(1e-300);
        worst = worst.max((&yc - &yd).norm_max() / scale);
    }
    eprintln!("ZOH against RK4, 40 samples at 8192 Hz: worst relative output difference {worst:.2e}");
    assert!(worst < 1e-8, "{worst:.2e}");
}

/// The discretised controller at 8192 Hz (the rig's rate) still stabilises the ZOH-discretised
/// one-axis AMB plant, both the near-optimal design and one 5 % above the optimal gamma. The
/// closed-loop norms are printed for the report (the continuous design's performance is not kept:
/// ZOH adds phase lag near the loop's crossover), and the discrete norm is checked by a sweep.
#[test]
fn discretised_controller_stabilises_the_sampled_amb_plant() {
    let (plant, k_opt) = design("amb_one_axis");
    let gamma = hinf_synthesis(&plant, HinfOptions::default()).unwrap().gamma;
    let k_backed_off = hinf_controller_at(&plant, 1.05 * gamma).unwrap();
    let ts = 1.0 / 8192.0;
    let pd = c2d_zoh(&plant.sys, ts).unwrap();
    for (label, k) in [("near-optimal", k_opt), ("5 % above optimal gamma", k_backed_off)] {
        let kd = c2d_zoh(&k, ts).unwrap();
        let cl = lft_lower(&pd, plant.nu, plant.ny, &kd).unwrap();
        let radius = cl.poles().unwrap().iter().map(|p| p.norm()).fold(0.0, f64::max);
        assert!(cl.is_stable().unwrap(), "{label}: spectral radius {radius}");
        let continuous = lft_lower(&plant.sys, plant.nu, plant.ny, &k).unwrap();
        let (norm_c, norm_d) = (hinf_norm(&continuous, 1e-9).unwrap().value, hinf_norm(&cl, 1e-9).unwrap().value);
        // The discrete norm (bilinear map to continuous time) against a 20000-point sweep of
        // sigma_max(G(e^{jwT})) up to Nyquist: the sweep can only fall short of the peak.
        let nyquist = std::f64::consts::PI / ts;
        let sweep = (0..20000)
            .map(|i| cl.sigma_max_at(1e-2 * (nyquist / 1e-2f64).powf(i as f64 / 19999.0)).unwrap())
            .fold(0.0, f64::max);
        assert!(sweep <= norm_d * (1.0 + 1e-9) && sweep >= norm_d * (1.0 - 1e-3), "{label}: sweep {sweep} vs norm {norm_d}");
        eprintln!("sampled AMB loop at 8192 Hz, {label} controller: spectral radius {radius:.6}, closed-loop norm {norm_d:.4} (sweep {sweep:.4}; continuous {norm_c:.4})");
    }
}
