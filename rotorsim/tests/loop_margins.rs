//! The closed-loop transfer functions and disk margins of `amb_design::loop_margins`, checked
//! independently: `S_o` and `J_d` against the loop closed by hand on the frequency responses of
//! plant and controller, their peaks against a dense frequency grid, and the disk margin's
//! guaranteed gain range against the closed-loop poles with each actuator channel's gain scaled.

use faer::linalg::solvers::DenseSolveCore;
use faer::Mat;
use rotorsim::control::amb_design::{check_loop, disk_margin_gain_phase, loop_curves, loop_margins, plant_with_modes};
use rotorsim::control::amb_plant::AmbPlantSpec;
use rotorsim::control::StateSpace;
use rotorsim::rotor::c64;

mod common;
use common::{rig, pd};

fn block(m: &Mat<c64>, r0: usize, nr: usize, c0: usize, nc: usize) -> Mat<c64> {
    m.as_ref().submatrix(r0, c0, nr, nc).to_owned()
}

fn inverse(m: &Mat<c64>) -> Mat<c64> {
    m.partial_piv_lu().inverse()
}

fn sigma_max(m: &Mat<c64>) -> f64 {
    m.singular_values().unwrap()[0]
}

/// `S_o = (I - G K)^-1` and `J_d = k_i i + k_s r_b` per unit disturbance, closed by hand at
/// `w` from the frequency responses.
fn by_hand(plant: &rotorsim::control::amb_plant::AmbPlant, k: &StateSpace, w: f64) -> (Mat<c64>, Mat<c64>) {
    let (nd, ny) = (2 * plant.actuators, 2 * plant.sensors);
    let g = plant.sys.frequency_response(w).unwrap();
    let kk = k.frequency_response(w).unwrap();
    let (g_yd, g_yi) = (block(&g, 0, ny, 0, nd), block(&g, 0, ny, nd, nd));
    let (g_rd, g_ri) = (block(&g, ny, nd, 0, nd), block(&g, ny, nd, nd, nd));
    let eye_y = Mat::<c64>::identity(ny, ny);
    let eye_u = Mat::<c64>::identity(nd, nd);
    let s_o = inverse(&(&eye_y - &g_yi * &kk));
    let i_per_d = &inverse(&(&eye_u - &kk * &g_yi)) * &kk * &g_yd;
    let r_per_d = &g_rd + &g_ri * &i_per_d;
    let jd = Mat::<c64>::from_fn(nd, nd, |r, c| c64::new(plant.k_i[r / 2], 0.0) * i_per_d[(r, c)] + c64::new(plant.k_s[r / 2], 0.0) * r_per_d[(r, c)]);
    (s_o, jd)
}

#[test]
fn sensitivities_and_jd_equal_the_loop_closed_by_hand() {
    let model = rig();
    let spec = AmbPlantSpec::thesis_rig(0.0);
    let plant = plant_with_modes(&model, &spec, 8, 151.0).unwrap();
    let k = pd();
    let margins = loop_margins(&plant, &k).unwrap();
    // The state-space S_o, T_o and J_d against the hand-closed loop at their reported peaks.
    let (so_peak, so_w) = margins.peak_so;
    let (jd_peak, jd_w) = margins.peak_jd;
    let (so, _) = by_hand(&plant, &k, so_w);
    let (_, jd) = by_hand(&plant, &k, jd_w);
    println!("peaks: S_o {so_peak:.5} at {so_w:.1} rad/s (by hand {:.5}), J_d {jd_peak:.5} at {jd_w:.1} rad/s (by hand {:.5}), T_o {:.5}, S_i {:.5}", sigma_max(&so), sigma_max(&jd), margins.peak_to.0, margins.peak_si.0);
    assert!((sigma_max(&so) / so_peak - 1.0).abs() < 1e-6);
    assert!((sigma_max(&jd) / jd_peak - 1.0).abs() < 1e-6);
    // No grid point above the Hamiltonian peaks (tolerance 1e-4 of the bisection).
    let mut grid_so = 0.0f64;
    let mut grid_jd = 0.0f64;
    let mut grid_to = 0.0f64;
    for k_w in 0..2000 {
        let w = 10f64.powf(-1.0 + 6.0 * k_w as f64 / 1999.0);
        let (so, jd) = by_hand(&plant, &k, w);
        grid_so = grid_so.max(sigma_max(&so));
        grid_jd = grid_jd.max(sigma_max(&jd));
        let to = &Mat::<c64>::identity(so.nrows(), so.ncols()) - &so;
        grid_to = grid_to.max(sigma_max(&to));
    }
    println!("grid peaks: S_o {grid_so:.5}, T_o {grid_to:.5}, J_d {grid_jd:.5}");
    for (name, grid, peak) in [("S_o", grid_so, so_peak), ("T_o", grid_to, margins.peak_to.0), ("J_d", grid_jd, jd_peak)] {
        assert!(grid <= peak * (1.0 + 2e-4), "{name}: grid {grid} above the Hamiltonian peak {peak}");
        assert!(grid >= peak * 0.99, "{name}: grid {grid} far below the peak {peak} (the grid should come within 1 %)");
    }
}

/// Scaling one actuator channel's current by a real gain inside the guaranteed range
/// `[1/g, g]` of its loop-at-a-time disk margin keeps the loop stable; the multiloop bound
/// guarantees all channels scaled at once.
#[test]
fn disk_margin_gains_keep_the_loop_stable() {
    let model = rig();
    let spec = AmbPlantSpec::thesis_rig(0.0);
    let speed = 151.0;
    let plant = plant_with_modes(&model, &spec, 8, speed).unwrap();
    let k = pd();
    let margins = loop_margins(&plant, &k).unwrap();
    println!("input disk margins loop at a time {:?}, multiloop >= {:.4}", margins.disk_margin_input_loop_at_a_time, margins.disk_margin_input_multiloop_lower_bound);
    let scaled = |gains: &[f64]| {
        let mut s = k.clone();
        for (r, g) in gains.iter().enumerate() {
            for c in 0..s.c.ncols() {
                s.c[(r, c)] *= g;
            }
            for c in 0..s.d.ncols() {
                s.d[(r, c)] *= g;
            }
        }
        check_loop(&model, &spec, 8, speed, &s).unwrap().max_real_part
    };
    for (channel, &alpha) in margins.disk_margin_input_loop_at_a_time.iter().enumerate() {
        let (g, phase) = disk_margin_gain_phase(alpha);
        println!("channel {channel}: alpha {alpha:.4}, gain margin [{:.4}, {g:.4}], phase {phase:.1} deg", 1.0 / g);
        for factor in [0.999 * g.min(1e3), 1.001 / g] {
            let mut gains = vec![1.0; margins.disk_margin_input_loop_at_a_time.len()];
            gains[channel] = factor;
            assert!(scaled(&gains) < 0.0, "channel {channel} scaled by {factor} (inside the disk margin) made the loop unstable");
        }
    }
    let (g, _) = disk_margin_gain_phase(margins.disk_margin_input_multiloop_lower_bound);
    for factor in [0.999 * g.min(1e3), 1.001 / g] {
        assert!(scaled(&vec![factor; 4]) < 0.0, "all channels scaled by {factor}: unstable");
    }
}

/// The plotted curves (`design hinf --plot`) are the same transfer functions: `S_o`, `T_o` and
/// `J_d` equal the loop closed by hand at every grid point (1e-6: both are direct evaluations of
/// the same rational functions), no point is above the Hamiltonian peaks, and the per-frequency
/// disk margin never falls below the loop-at-a-time disk margin (its minimum over frequency).
#[test]
fn plotted_curves_equal_the_loop_closed_by_hand() {
    let model = rig();
    let spec = AmbPlantSpec::thesis_rig(0.0);
    let plant = plant_with_modes(&model, &spec, 8, 151.0).unwrap();
    let k = pd();
    let margins = loop_margins(&plant, &k).unwrap();
    let grid: Vec<f64> = (0..200).map(|i| 10f64.powf(0.0 + 5.0 * i as f64 / 199.0)).chain([margins.peak_so.1]).collect();
    let curves = loop_curves(&plant, &k, &grid).unwrap();
    for (i, &w) in grid.iter().enumerate() {
        let (so, jd) = by_hand(&plant, &k, w);
        let to = &Mat::<c64>::identity(so.nrows(), so.ncols()) - &so;
        for (name, curve, hand) in [("S_o", curves.s_o[i], sigma_max(&so)), ("T_o", curves.t_o[i], sigma_max(&to)), ("J_d", curves.j_d[i], sigma_max(&jd))] {
            assert!((curve / hand - 1.0).abs() < 1e-6, "{name} at {w} rad/s: curve {curve}, by hand {hand}");
        }
        assert!(curves.s_o[i] <= margins.peak_so.0 * (1.0 + 2e-4) && curves.t_o[i] <= margins.peak_to.0 * (1.0 + 2e-4));
        let worst_channel = margins.disk_margin_input_loop_at_a_time.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(curves.input_disk_margin[i] >= worst_channel * (1.0 - 2e-4), "disk margin at {w} rad/s {} below its minimum {worst_channel}", curves.input_disk_margin[i]);
    }
    // At the reported S_o peak frequency the curve reaches the peak.
    let last = grid.len() - 1;
    assert!((curves.s_o[last] / margins.peak_so.0 - 1.0).abs() < 2e-4);
}
