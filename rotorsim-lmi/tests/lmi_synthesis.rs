//! The LMI synthesis against SLICOT's optimum on problems of `rotorsim/tests/data/hinf/`
//! (generated with python-control's `hinfsyn`, slycot SB10AD, by `scripts/hinf_reference.py`),
//! the certificate of the controllers it builds, and a two-vertex (LPV) problem.

use faer::Mat;
use rotorsim::control::{hinf_norm, lft_lower, read_plant_json, AugmentedPlant, StateSpace};
use rotorsim_lmi::lpv::{interpolate, lpv_synthesis, segment_weights, LmiOptions};

fn problem(name: &str) -> (AugmentedPlant, f64) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../rotorsim/tests/data/hinf").join(name);
    let text = std::fs::read_to_string(&path).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    (read_plant_json(&text).unwrap(), json["gamma_opt_feasible"].as_f64().unwrap())
}

/// One vertex: the least gamma of the LMIs is the H-infinity optimum, which SB10AD's bisection
/// brackets to ~1e-8; the LMI synthesis must reach it to 1e-3 (the bound; measured 8e-5
/// textbook, 6.6e-5 distillation, 5.0e-4 one-axis AMB, 6.6e-4 rigid rotor, whose time constants
/// run from 1/0.6 s to 1/1.9e5 s and need the problem scalings of `lpv_synthesis`). Also what
/// must hold of any LMI solution: no gamma below SLICOT's optimum, and a controller whose closed
/// loop, computed independently (Hamiltonian bisection), is stable with a norm below its
/// certified level.
#[test]
fn one_vertex_reaches_the_riccati_optimum_on_the_textbook_problem() {
    for name in ["siso_textbook.json", "mimo_distillation.json", "amb_one_axis.json", "mimo_rigid_rotor.json"] {
        let (plant, reference) = problem(name);
        let started = std::time::Instant::now();
        let design = lpv_synthesis(std::slice::from_ref(&plant), &LmiOptions::default()).unwrap_or_else(|e| panic!("{name}: {e}"));
        let elapsed = started.elapsed().as_secs_f64();
        let closed = lft_lower(&plant.sys, plant.nu, plant.ny, &design.controllers[0]).unwrap();
        let stable = closed.is_stable().unwrap();
        let norm = hinf_norm(&closed, 1e-6).unwrap();
        println!(
            "{name}: order {}, LMI gamma {:.6} vs SB10AD {:.6} ({:+.1e}); controller certified {:.6}, closed-loop norm {:.6}; {:?}, {} iterations, {elapsed:.2} s",
            plant.sys.order(),
            design.gamma,
            reference,
            design.gamma / reference - 1.0,
            design.gamma_controllers,
            norm.value,
            design.status,
            design.iterations
        );
        assert!(design.gamma > reference * (1.0 - 1e-6), "{name}: LMI gamma {} below the optimum {reference}", design.gamma);
        assert!((design.gamma / reference - 1.0).abs() < 1e-3, "{name}: {} vs {reference}", design.gamma);
        assert!(stable, "{name}: closed loop unstable");
        assert!(norm.value <= design.gamma_controllers * (1.0 + 1e-6), "{name}: norm {} above {}", norm.value, design.gamma_controllers);
    }
}

/// The textbook plant with its first state's pole moved by a parameter `theta` in [0, 1]
/// (A affine in theta, everything else fixed): two vertices. The scheduled controller (3.41) at
/// 41 points of the segment: closed loop stable, and the common Lyapunov matrix certifies it
/// (`A_cl' X + X A_cl < 0` at every point), with the norm below the certified gamma.
#[test]
fn the_scheduled_controller_is_certified_on_the_whole_segment() {
    let (plant, _) = problem("siso_textbook.json");
    let vertex = |theta: f64| {
        let mut p = plant.clone();
        p.sys.a[(0, 0)] -= 2.0 * theta;
        p.sys.a[(1, 1)] += 20.0 * theta;
        p
    };
    let vertices = [vertex(0.0), vertex(1.0)];
    let design = lpv_synthesis(&vertices, &LmiOptions::default()).unwrap();
    println!("two vertices: gamma {:.6}, certified {:.6}, {:?}", design.gamma, design.gamma_controllers, design.status);
    let lyapunov = &design.lyapunov;
    let x_eig = lyapunov.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
    assert!(x_eig[0] > 0.0, "X not positive definite: {x_eig:?}");
    let mut worst_norm = 0.0f64;
    for k in 0..=40 {
        let theta = k as f64 / 40.0;
        let controller = interpolate(&design.controllers, &segment_weights(theta, 0.0, 1.0));
        let p = vertex(theta);
        let closed = lft_lower(&p.sys, p.nu, p.ny, &controller).unwrap();
        assert!(closed.is_stable().unwrap(), "unstable at theta = {theta}");
        worst_norm = worst_norm.max(hinf_norm(&closed, 1e-6).unwrap().value);
        let certificate = lyapunov_inequality(&closed, lyapunov);
        assert!(certificate < 0.0, "A_cl' X + X A_cl not negative definite at theta = {theta}: {certificate}");
    }
    println!("worst closed-loop norm over the segment {worst_norm:.6}");
    assert!(worst_norm <= design.gamma_controllers * (1.0 + 1e-6));
}

/// Largest eigenvalue of `A' X + X A` (the controller states of `closed` follow the plant's in
/// the LFT, the order of X's blocks).
fn lyapunov_inequality(closed: &StateSpace, x: &Mat<f64>) -> f64 {
    let xa = x * &closed.a;
    let m = &xa + xa.transpose();
    let ev = m.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
    *ev.last().unwrap()
}
