//! The contact-mode analysis of thesis chapter 4 (rotorsim::contact_modes) against closed forms,
//! a direct time integration, the stationary-frame model, and the thesis's Figure 4.1, Table
//! 4.1 and Table 5.1 (docs/CONTACT_MODES.md lists every difference).

use rotorsim::contact_modes::*;
use rotorsim::rotor::modal::harmonic_response;
use rotorsim::rotor::{c64, RotorConfig, RotorModel};
use std::f64::consts::PI;

fn model(config: &str) -> RotorModel {
    let text = std::fs::read_to_string(format!("{}/../configs/{config}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    RotorModel::assemble(&RotorConfig::from_toml(&text).unwrap()).unwrap()
}

fn disk(omega: f64) -> ContactModeAnalysis {
    ContactModeAnalysis::for_model(&model("disk.toml"), omega, "aux", "disk", ContactModeParameters::thesis_disk()).unwrap()
}

/// The disk system's unbalance force at eccentricity `eps` (M = 50 kg).
fn unbalance(eps: f64, omega: f64) -> f64 {
    50.0 * eps * omega * omega
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn disk_contact_free_limit_is_the_closed_form_and_the_stationary_response_reaches_the_clearance() {
    let m = model("disk.toml");
    for omega in [100.0, 125.0, 180.0, 300.0] {
        let analysis = disk(omega);
        let (force, eps) = disk_contact_free_limit(50.0, 1400.0, 1.0e6, omega, 0.8e-3);
        // Same formula two ways (complex FE matrices vs scalars): rounding only.
        assert!(relative(analysis.contact_free_limit(), force) < 1e-12, "{omega}");
        // Independent: the stationary-frame harmonic response to that force has amplitude s_c.
        let r = harmonic_response(&m, omega, omega, &[c64::new(force, 0.0), c64::new(0.0, -force)]);
        assert!(relative(r[0].norm(), 0.8e-3) < 1e-12 && relative(r[1].norm(), 0.8e-3) < 1e-12);
        assert!(relative(eps * 50.0 * omega * omega, force) < 1e-15);
    }
    // Hand values: 0.8e-3 |1e6 - 180^2 50 + j 180 1400| = 535.405 N, eps = 0.33050 mm.
    let (f180, e180) = disk_contact_free_limit(50.0, 1400.0, 1.0e6, 180.0, 0.8e-3);
    assert!((f180 - 535.405).abs() < 1e-3 && (e180 - 0.33050e-3).abs() < 1e-8, "{f180} {e180}");
    let (f300, e300) = disk_contact_free_limit(50.0, 1400.0, 1.0e6, 300.0, 0.8e-3);
    assert!((f300 - 2820.088).abs() < 1e-3 && (e300 - 0.62669e-3).abs() < 1e-8, "{f300} {e300}");
}

#[test]
fn rotating_frame_static_response_is_the_stationary_unbalance_response_of_the_rig() {
    // Gyroscopic, non-collocated PD bearings, internal damping: K_w^-1 R_d (4.12) must be the
    // forward synchronous response of the real stationary model (harmonic_response).
    let m = model("rig-pd.toml");
    for omega in [151.0, 226.0] {
        let rotor = ComplexRotor::new(&m, omega).unwrap();
        let frame = RotatingFrame::new(&rotor, omega);
        let disk = m.station("disk4").unwrap();
        let n = rotor.dof_count();
        let unit: Vec<c64> = (0..n).map(|r| c64::new(if Some(r) == rotor.complex_dof(disk.rz) { 1.0 } else { 0.0 }, 0.0)).collect();
        let mut x = faer::Mat::<c64>::from_fn(n, 1, |r, _| unit[r]);
        use faer::linalg::solvers::Solve;
        frame.stiffness.partial_piv_lu().solve_in_place(x.as_mut());
        // Real force f_z = cos(W t), f_y = sin(W t): phasors (1, -j).
        let mut force = vec![c64::new(0.0, 0.0); m.dof_count()];
        force[disk.rz] = c64::new(1.0, 0.0);
        force[disk.ry] = c64::new(0.0, -1.0);
        let q = harmonic_response(&m, omega, omega, &force);
        let scale = (0..n).map(|r| x[(r, 0)].norm()).fold(0.0, f64::max);
        for (k, (&z, &y)) in rotor.z_dofs.iter().zip(&rotor.y_dofs).enumerate() {
            // q_z + j q_y of the phasors is the forward amplitude; the backward one vanishes.
            let forward = q[z] + c64::new(0.0, 1.0) * q[y];
            let backward = q[z] - c64::new(0.0, 1.0) * q[y];
            // 1e-9 of the largest amplitude: two dense solves of a 60-DOF model.
            assert!((forward * 0.5 - x[(k, 0)]).norm() < 1e-9 * scale, "Omega {omega}, DOF {k}");
            assert!(backward.norm() < 1e-9 * scale);
        }
    }
}

#[test]
fn closed_form_harmonic_sums_match_truncated_fourier_sums() {
    for (analysis, omega_c) in [(disk(180.0), 458.0), (disk(300.0), 555.8), (disk(300.0), 12857.0)] {
        let exact = analysis.sums(omega_c);
        let mut previous_error = f64::INFINITY;
        for harmonics in [100, 1000, 10000] {
            let truncated = analysis.fourier_sums(omega_c, harmonics);
            let error = (truncated.displacement[0] - exact.displacement[0]).norm() / exact.displacement[0].norm();
            let velocity_error = (truncated.velocity[0] - exact.velocity[0]).norm() / exact.velocity[0].norm();
            // The tails fall like 1/N (terms ~ 1/i^2); at N = 10000 below 1e-3.
            assert!(error < previous_error, "{omega_c} {harmonics}");
            previous_error = error;
            if harmonics == 10000 {
                assert!(error < 1e-3 && velocity_error < 1e-3, "{omega_c}: {error} {velocity_error}");
            }
        }
    }
}

/// Integrates the disk system in the stationary frame (RK4, real coordinates) over `time`.
fn integrate_disk(q: c64, v: c64, omega: f64, force: f64, time: f64, steps: usize) -> (c64, c64) {
    let (m, d, k) = (50.0, 1400.0, 1.0e6);
    let rhs = |t: f64, q: c64, v: c64| (v, (c64::cis(omega * t) * force - v * d - q * k) / m);
    let h = time / steps as f64;
    let (mut q, mut v, mut t) = (q, v, 0.0);
    for _ in 0..steps {
        let (k1q, k1v) = rhs(t, q, v);
        let (k2q, k2v) = rhs(t + h / 2.0, q + k1q * (h / 2.0), v + k1v * (h / 2.0));
        let (k3q, k3v) = rhs(t + h / 2.0, q + k2q * (h / 2.0), v + k2v * (h / 2.0));
        let (k4q, k4v) = rhs(t + h, q + k3q * h, v + k3v * h);
        q += (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (h / 6.0);
        v += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
        t += h;
    }
    (q, v)
}

#[test]
fn periodic_solution_returns_to_the_contact_point_in_a_direct_time_integration() {
    // From the state after an impact, the free motion under unbalance over one contact period
    // must end at the clearance (in the rotating frame at w = s_c, real), with an approach
    // velocity that the impulse (4.14) maps back onto the initial one, and with the normal
    // kinetic energy ratio beta of (4.28).
    for (omega, eps) in [(180.0, 0.266e-3), (300.0, 0.266e-3), (180.0, 0.4e-3)] {
        let analysis = disk(omega);
        for omega_c in analysis.energy_roots(omega, 100.0 * omega, 2000) {
            for mode in analysis.modes(omega_c, unbalance(eps, omega)) {
                let state = analysis.mode_state(&mode);
                let period = 2.0 * PI / omega_c;
                let (q, v) = integrate_disk(state.q[0], state.q_dot[0], omega, mode.force, period, 20000);
                let rotation = c64::cis(-(omega * period + mode.psi));
                let w = q * rotation;
                // RK4 with 20000 steps per period: error << 1e-9 m; 1e-9 m is 1e-6 s_c.
                assert!((w - c64::new(0.8e-3, 0.0)).norm() < 1e-9, "{omega} {omega_c}: w(T) = {w}");
                let v_rot = v * rotation;
                let after = v_rot - c64::new(1.0, 0.15) * (mode.impulse / 50.0);
                let v0 = state.w_dot[0] + c64::new(0.0, omega) * state.w[0];
                assert!((after - v0).norm() < 1e-6 * v0.norm().max(1e-3), "{omega} {omega_c}");
                // Normal velocity ratio^2 = beta (single mass: V_xi ~ Re(v)^2).
                let ratio = (v0.re / v_rot.re).powi(2);
                assert!((ratio - 0.98).abs() < 1e-6, "{ratio}");
                assert!(v_rot.re > 0.0 && v0.re < 0.0, "approaching before, leaving after the impact");
            }
        }
    }
}

/// Thesis 4.3.1 (Figure 4.1): the roots of Pi as T_c / T_Omega = Omega / omega_c.
#[test]
fn energy_roots_match_thesis_figure_4_1() {
    let thesis: [(f64, &[f64]); 4] = [(100.0, &[]), (125.0, &[0.0653, 0.2551]), (180.0, &[0.0336, 0.3923]), (300.0, &[0.0234, 0.5392, 1.6128, 1.9565])];
    for (omega, expected) in thesis {
        let analysis = disk(omega);
        // Figure 4.1 spans T_c / T_Omega up to 3: omega_c from Omega / 3 to 100 Omega.
        let mut ratios: Vec<f64> = analysis.energy_roots(omega / 3.0, 100.0 * omega, 4000).iter().map(|w| omega / w).collect();
        ratios.sort_by(f64::total_cmp);
        assert_eq!(ratios.len(), expected.len(), "Omega {omega}: {ratios:?}");
        for (ours, theirs) in ratios.iter().zip(expected) {
            // Largest difference 0.66 % (0.06487 vs 0.0653 at 125 rad/s); the thesis read its
            // roots off a truncated Fourier sum / plot. 1 % bound.
            assert!(relative(*ours, *theirs) < 0.01, "Omega {omega}: {ours} vs {theirs}");
        }
    }
}

#[test]
fn f_dmin_matches_thesis_table_5_1() {
    // F_dmin at the first super-synchronous root: 215 N (180 rad/s), 305 N (300 rad/s).
    for (omega, omega_c_guess, thesis) in [(180.0, 459.0, 215.0), (300.0, 556.0, 305.0)] {
        let analysis = disk(omega);
        let root = analysis.energy_roots(0.9 * omega_c_guess, 1.1 * omega_c_guess, 50)[0];
        let f_dmin = analysis.line(root).f_dmin;
        // Ours 215.0 and 304.0 N; the thesis gives three digits: within 0.5 %.
        assert!(relative(f_dmin, thesis) < 0.005, "{omega}: {f_dmin}");
        // The ray of (4.24) in (4.41)-(4.43) form: y = k x + c passes through s_c K~_w.
        let line = analysis.line(root);
        assert!((line.slope * line.origin.re + line.intercept - line.origin.im).abs() < 1e-9 * line.origin.norm());
        // F_dmin below the contact-free limit: the bistable range of 4.4.
        assert!(f_dmin < analysis.contact_free_limit());
    }
}

#[test]
fn modes_match_thesis_table_4_1() {
    // (Omega, omega_c near, eps, psi, alpha, stable) for modes A-F of Table 4.1; stability as
    // the thesis's 4.3.4 discussion reads it.
    let table: [(f64, f64, f64, f64, f64, bool); 11] = [
        (180.0, 459.0, 0.266e-3, -2.64, 1496.0, false), // A
        (180.0, 459.0, 0.266e-3, -0.55, 11056.0, true), // C
        (180.0, 459.0, 0.4e-3, -0.36, 14082.0, true),   // D
        (180.0, 5310.0, 0.266e-3, -0.83, 1150.0, true), // E
        (180.0, 5310.0, 0.4e-3, -0.58, 1515.0, true),   // F
        (300.0, 556.0, 0.4e-3, -2.95, 4928.0, false),   // A
        (300.0, 556.0, 0.266e-3, -2.87, 7846.0, false), // B
        (300.0, 556.0, 0.133e-3, -2.59, 10911.0, false), // C
        (300.0, 556.0, 0.133e-3, -0.52, 15817.0, true), // D
        (300.0, 556.0, 0.266e-3, -0.24, 18881.0, true), // E
        (300.0, 556.0, 0.4e-3, -0.16, 21799.0, true),   // F
    ];
    for (omega, guess, eps, psi, alpha, stable) in table {
        let analysis = disk(omega);
        let root = analysis.energy_roots(0.95 * guess, 1.05 * guess, 50)[0];
        let modes = analysis.modes(root, unbalance(eps, omega));
        let mode = modes.iter().find(|m| m.stable == stable).unwrap_or_else(|| panic!("{omega} {guess} {eps}: {modes:?}"));
        // Largest differences: psi 0.01 rad, alpha 0.6 % (E at 180: 1144 vs 1150 Ns/m); the
        // thesis read these off its Figure 4.3. Bounds 0.02 rad and 1 %.
        assert!((mode.psi - psi).abs() < 0.02, "{omega} {eps}: psi {} vs {psi}", mode.psi);
        assert!(relative(mode.alpha, alpha) < 0.01, "{omega} {eps}: alpha {} vs {alpha}", mode.alpha);
        assert!(relative(mode.impulse, mode.alpha * 0.8e-3) < 1e-12);
    }
    // Mode B at 180 rad/s is the tangent point (the circle of 215 N just touches the ray):
    // psi -1.59 rad, alpha 6290 Ns/m. Ours: the foot of the perpendicular.
    let analysis = disk(180.0);
    let root = analysis.energy_roots(440.0, 480.0, 50)[0];
    let line = analysis.line(root);
    let foot = -(line.origin * line.direction.conj()).re / line.direction.norm_sqr();
    let psi = -line.at(foot).arg();
    // psi within 0.02 rad, alpha 0.4 % (6265 vs 6290).
    assert!((psi - -1.59).abs() < 0.02 && relative(foot, 6290.0) < 0.01, "{psi} {foot}");
}

#[test]
fn errors_name_the_argument() {
    let m = model("disk.toml");
    let err = ContactModeAnalysis::for_model(&m, 180.0, "nope", "disk", ContactModeParameters::thesis_disk()).err().unwrap();
    assert!(err.contains("station 'nope'") && err.contains("aux"), "{err}");
    for bad in [0.0, -1.0, f64::NAN] {
        let err = ContactModeAnalysis::for_model(&m, bad, "aux", "disk", ContactModeParameters::thesis_disk()).err().unwrap();
        assert!(err.contains("omega"), "{err}");
    }
    let params = ContactModeParameters { beta: 1.5, ..ContactModeParameters::thesis_disk() };
    assert!(ContactModeAnalysis::for_model(&m, 180.0, "aux", "disk", params).err().unwrap().contains("beta = 1.5"));
}

/// The FE rig (thesis 4.5): PD bearings, contact at node 15 (station nde), unbalance on the
/// non-driven-end disk (disk4). What converges in the number of retained modes per plane: the
/// contact-free limit and the ray of (4.24) (F_dmin(omega_c)); the displacement sums fall like
/// 1/omega_k^2 per mode. The energy function does not (docs/CONTACT_MODES.md).
#[test]
fn rig_contact_free_limit_and_f_dmin_converge_in_the_number_of_modes() {
    let m = model("rig-pd.toml");
    let params = ContactModeParameters { clearance: 0.825e-3, mu: 0.15, beta: 0.98 };
    for omega in [151.0, 226.0] {
        let full = ContactModeAnalysis::for_model_reduced(&m, omega, "nde", "disk4", params, None).unwrap();
        let mut previous = f64::INFINITY;
        for modes in [4, 6, 10, 20] {
            let reduced = ContactModeAnalysis::for_model_reduced(&m, omega, "nde", "disk4", params, Some(modes)).unwrap();
            let error = relative(reduced.contact_free_limit(), full.contact_free_limit());
            if modes == 20 {
                // Converging (not monotonically: 0.25 / 0.07 / 0.09 / 0.02 % at 226 rad/s).
                assert!(error < 2e-3 && error < 0.5 * previous, "Omega {omega}: {error} after {previous}");
            }
            if modes == 4 {
                previous = error;
            }
            if modes >= 10 {
                // 10 modes per plane (the FMU's 20 real modes): 0.65 % (151 rad/s); 20 modes:
                // 0.12 %. Bound 1 %.
                assert!(error < 1e-2, "Omega {omega}: {error}");
                for ratio in [2.0, 3.0, 5.0] {
                    let (a, b) = (reduced.line(ratio * omega).f_dmin, full.line(ratio * omega).f_dmin);
                    // F_dmin(omega_c): within 1.5 % at 10 modes (measured <= 1.1 %).
                    assert!(relative(a, b) < 0.015, "Omega {omega}, omega_c {}: {a} vs {b}", ratio * omega);
                }
            }
        }
    }
    // The full model's limits: 160.2 N (151 rad/s), 567.2 N (226 rad/s); the thesis gives no
    // number, only that |s_c K_w| is far above F_dmin (61 N and 47 N) -- as here.
    let limit = |omega| ContactModeAnalysis::for_model(&m, omega, "nde", "disk4", params).unwrap().contact_free_limit();
    assert!((limit(151.0) - 160.2).abs() < 0.1 && (limit(226.0) - 567.2).abs() < 0.1);
}

/// With 4 modes per plane (rigid body + first two bending, the reduction whose first
/// super-synchronous roots come closest to the thesis) Pi has super-synchronous roots, and their
/// F_dmin is of the thesis's order: 71 N vs 61 N (151 rad/s), 38 N vs 47 N (226 rad/s).
#[test]
fn rig_four_mode_first_super_synchronous_root_and_f_dmin() {
    let m = model("rig-pd.toml");
    let params = ContactModeParameters { clearance: 0.825e-3, mu: 0.15, beta: 0.98 };
    for (omega, thesis) in [(151.0, 61.0), (226.0, 47.0)] {
        let a = ContactModeAnalysis::for_model_reduced(&m, omega, "nde", "disk4", params, Some(4)).unwrap();
        let root = a.energy_roots(omega, 100.0 * omega, 4000)[0];
        let f_dmin = a.line(root).f_dmin;
        // "above approximately twice the rotation speed" (thesis 4.5.1): 2.2 and 1.8 Omega here.
        assert!(root > 1.5 * omega && root < 2.5 * omega, "{omega}: {root}");
        // Within 25 % of the thesis (its model reduction is not stated; see the doc).
        assert!(relative(f_dmin, thesis) < 0.25, "{omega}: {f_dmin} vs {thesis}");
    }
}
