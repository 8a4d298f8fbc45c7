//! The reduced rotor and its exact time stepping: conservation, closed-form unbalance response,
//! step-size independence and the reduction error against the full model.

use rotorsim::rotor::modal::harmonic_response;
use rotorsim::rotor::reduced::{ReducedRotor, Reduction, RotorStepper};
use rotorsim::rotor::{c64, RotorConfig, RotorModel};

fn load(name: &str) -> RotorModel {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs").join(name);
    RotorModel::assemble(&RotorConfig::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap()).unwrap()
}

fn energy(rotor: &ReducedRotor, state: &[f64]) -> f64 {
    let n = rotor.modes;
    let (eta, rate) = state.split_at(n);
    let kinetic: f64 = rate.iter().map(|v| v * v).sum::<f64>() / 2.0;
    let potential: f64 = (0..n).map(|r| (0..n).map(|c| eta[r] * rotor.stiffness[(r, c)] * eta[c]).sum::<f64>()).sum::<f64>() / 2.0;
    kinetic + potential
}

/// An undamped rotor without input keeps its energy `eta'^T eta' / 2 + eta^T K eta / 2`
/// (mass-normalised modes); the gyroscopic forces do no work, so this holds spinning too.
/// The exponential is exact, so only rounding accumulates: 1e-9 over 1e5 steps.
#[test]
fn undamped_rotor_conserves_energy_at_rest_and_spinning() {
    let model = load("ross-check.toml");
    let rotor = ReducedRotor::new(&model, Reduction::Modes(12)).unwrap();
    for omega in [0.0, 500.0] {
        let mut stepper = RotorStepper::new(rotor.clone());
        let initial: Vec<f64> = (0..2 * rotor.modes).map(|i| 1e-4 * ((i * 7 + 3) % 11) as f64 / 11.0).collect();
        stepper.set_state(&initial);
        let e0 = energy(&rotor, &initial);
        let zero = vec![0.0; rotor.modes];
        for _ in 0..100_000 {
            stepper.step(omega, 0.0, 1e-4, &zero, &[]);
        }
        let drift = (energy(&rotor, stepper.state()) - e0).abs() / e0;
        assert!(drift < 1e-9, "Omega = {omega}: relative energy drift {drift:e}");
        assert!(stepper.state().iter().zip(&initial).any(|(a, b)| (a - b).abs() > 1e-6), "the rotor moved");
    }
}

/// The disk system (Jeffcott rotor) with unbalance at 180 rad/s, integrated with a coarse step
/// (Omega h = 0.18 rad: a held unbalance force would be off by ~9 %): after the transient has
/// decayed (zeta omega_n t = 42) the orbit is the closed form
/// `r = m eps Omega^2 e^{j beta} / (k - m Omega^2 + j Omega d)` rotating with the rotor angle.
#[test]
fn unbalance_response_is_exact_at_a_coarse_step() {
    let model = load("disk.toml");
    let rotor = ReducedRotor::new(&model, Reduction::Full).unwrap();
    let mut stepper = RotorStepper::new(rotor);
    let (m, k, d, eps, beta, omega): (f64, f64, f64, f64, f64, f64) = (50.0, 1e6, 1400.0, 1e-4, 0.4, 180.0);
    let h = 1e-3;
    let zero = vec![0.0; stepper.rotor.modes];
    for _ in 0..3000 {
        stepper.step(omega, 0.0, h, &zero, &[(m * eps, beta)]);
    }
    let station = model.station("disk").unwrap();
    let (z, _) = stepper.dof_motion(station.rz);
    let (y, _) = stepper.dof_motion(station.ry);
    let amplitude = c64::new(m * eps * omega * omega, 0.0) * c64::new(beta.cos(), beta.sin()) / c64::new(k - m * omega * omega, omega * d);
    let rotating = amplitude * c64::new(stepper.angle.cos(), stepper.angle.sin());
    // z = Re(r e^{j phi}), y = Im(r e^{j phi}) (forward circular orbit).
    assert!((z - rotating.re).abs() < 1e-9 * amplitude.norm(), "z {z} vs {}", rotating.re);
    assert!((y - rotating.im).abs() < 1e-9 * amplitude.norm(), "y {y} vs {}", rotating.im);
}

/// Exact integration: ten steps of 1 ms land where a hundred steps of 0.1 ms land, for held
/// forces and a rotating unbalance alike (to rounding).
#[test]
fn results_do_not_depend_on_the_step_size() {
    let model = load("ross-check.toml");
    let rotor = ReducedRotor::new(&model, Reduction::Modes(10)).unwrap();
    let run = |h: f64, steps: usize| {
        let mut s = RotorStepper::new(rotor.clone());
        let mut force = vec![0.0; rotor.modes];
        s.add_force(model.station("disk").unwrap().rz, 100.0, &mut force);
        for _ in 0..steps {
            s.step(300.0, 0.0, h, &force, &[(32.6 * 1e-5, 0.0)]);
        }
        s.dof_motion(model.station("nde").unwrap().rz)
    };
    let (a, b) = (run(1e-3, 10), run(1e-4, 100));
    assert!((a.0 - b.0).abs() < 1e-9 * a.0.abs().max(1e-12), "{a:?} vs {b:?}");
    assert!((a.1 - b.1).abs() < 1e-9 * a.1.abs().max(1e-12), "{a:?} vs {b:?}");
}

/// Reduction error: receptance disk -> nde of the reduced model against the full model (52
/// DOFs) over 5-200 Hz, at rest and at 400 rad/s. Keeping every mode reproduces the full model to
/// rounding. Truncation leaves out the residual flexibility of the higher modes; the relative
/// error is largest near anti-resonances and falls as modes are added (measured at rest: 8 modes
/// 0.21, 12: 0.032, 16: 6.2e-3, 20: 1.8e-3, 30: 1.3e-4). With 20 modes (up to 2.1 kHz, ten
/// times the band) the tolerance is 5e-3.
#[test]
fn reduced_frequency_response_matches_the_full_model_below_the_cutoff() {
    let model = load("ross-check.toml");
    let (from, to) = (model.station("disk").unwrap().rz, model.station("nde").unwrap().rz);
    let n = model.dof_count();
    let mut force = vec![c64::new(0.0, 0.0); n];
    force[from] = c64::new(1.0, 0.0);
    let full = ReducedRotor::new(&model, Reduction::Full).unwrap();
    let worst_error = |modes: usize, omega: f64| {
        let reduced = ReducedRotor::new(&model, Reduction::Modes(modes)).unwrap();
        let mut worst: f64 = 0.0;
        for i in 1..=40 {
            let w = 2.0 * std::f64::consts::PI * 200.0 * i as f64 / 40.0;
            let exact = harmonic_response(&model, omega, w, &force)[to];
            let all = full.harmonic_response(omega, w, &force, to);
            assert!((all - exact).norm() < 1e-8 * exact.norm(), "full basis: {all:?} vs {exact:?}");
            worst = worst.max((reduced.harmonic_response(omega, w, &force, to) - exact).norm() / exact.norm());
        }
        worst
    };
    for omega in [0.0, 400.0] {
        let errors: Vec<f64> = [8, 12, 16, 20, 30].iter().map(|&m| worst_error(m, omega)).collect();
        assert!(errors.windows(2).all(|w| w[1] < w[0]), "Omega = {omega}: not converging {errors:?}");
        assert!(errors[3] < 5e-3, "Omega = {omega}: 20 modes, error {:e}", errors[3]);
    }
    // The cut-off form selects the same modes.
    let by_cutoff = ReducedRotor::new(&model, Reduction::CutoffHz(2200.0)).unwrap();
    assert_eq!(by_cutoff.modes, 20);
}

/// The angular-acceleration term of the unbalance force. The stepper holds Omega over a step and
/// uses the previous speed change over its length as Omega'; with a linear ramp that is the
/// exact Omega' after the first step. Reference: RK4 with 200 sub-steps per step of the Jeffcott
/// rotor m r'' + d r' + k r = m eps (Omega^2 - j Omega') e^{j phi}, with the same held speed
/// and phi = phi_k + Omega_k s within each step. Tolerance 1e-9 of the orbit; flipping the
/// term's sign moves the result by 5e-3 of the orbit (checked), leaving it out by about half that.
#[test]
fn run_up_unbalance_matches_an_independent_integration() {
    let model = load("disk.toml");
    let mut stepper = RotorStepper::new(ReducedRotor::new(&model, Reduction::Full).unwrap());
    let (m, k, d, eps) = (50.0, 1e6, 1400.0, 1e-4);
    let (h, alpha) = (1e-3, 400.0); // Omega' = 400 rad/s^2, to 400 rad/s in 1 s
    let station = model.station("disk").unwrap();
    let zero = vec![0.0; stepper.rotor.modes];
    // Reference state: complex r = z + j y and its rate.
    let (mut r, mut v) = (c64::new(0.0, 0.0), c64::new(0.0, 0.0));
    let mut phi = 0.0;
    let mut previous: Option<f64> = None;
    for step in 0..1000 {
        let omega = alpha * step as f64 * h;
        let omega_dot = previous.map_or(0.0, |p| (omega - p) / h);
        stepper.step(omega, omega_dot, h, &zero, &[(m * eps, 0.0)]);
        let force = |s: f64| c64::new(omega * omega, -omega_dot) * c64::new((phi + omega * s).cos(), (phi + omega * s).sin()) * (eps);
        let accel = |r: c64, v: c64, s: f64| force(s) - v * (d / m) - r * (k / m);
        let sub = h / 200.0;
        for i in 0..200 {
            let s = i as f64 * sub;
            let (k1r, k1v) = (v, accel(r, v, s));
            let (k2r, k2v) = (v + k1v * (sub / 2.0), accel(r + k1r * (sub / 2.0), v + k1v * (sub / 2.0), s + sub / 2.0));
            let (k3r, k3v) = (v + k2v * (sub / 2.0), accel(r + k2r * (sub / 2.0), v + k2v * (sub / 2.0), s + sub / 2.0));
            let (k4r, k4v) = (v + k3v * sub, accel(r + k3r * sub, v + k3v * sub, s + sub));
            r += (k1r + k2r * 2.0 + k3r * 2.0 + k4r) * (sub / 6.0);
            v += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (sub / 6.0);
        }
        phi += omega * h;
        previous = Some(omega);
    }
    let (z, _) = stepper.dof_motion(station.rz);
    let (y, _) = stepper.dof_motion(station.ry);
    let scale = r.norm();
    assert!(scale > 1e-6, "the rotor responds");
    assert!((z - r.re).abs() < 1e-9 * scale && (y - r.im).abs() < 1e-9 * scale, "stepper ({z}, {y}) vs RK4 {r:?}");
}

/// A run-up of the thesis rig (20 modes, 0 -> 600 rad/s in 0.5 s at 8192 Hz, unbalance on the
/// non-driven-end disk) stepped with the speed table against the exact step matrices computed
/// afresh at every step's speed: the table's interpolation error (<= 1e-9 per step by
/// construction) stays small over the whole ramp, and the exact run really recomputes.
#[test]
fn run_up_with_the_speed_table_follows_the_exact_run_up() {
    let model = load("rig.toml");
    let rotor = ReducedRotor::new(&model, Reduction::Modes(20)).unwrap();
    let h = 1.0 / 8192.0;
    let steps = 4096;
    let mut unbalance = vec![(0.0, 0.0); model.unbalances.len()];
    let disk4 = model.unbalances.iter().position(|u| u.name.as_deref() == Some("disk4")).unwrap();
    unbalance[disk4] = (12.95 * 1e-4, 0.3);
    let zero = vec![0.0; rotor.modes];
    let run = |table: f64| {
        let mut stepper = RotorStepper::new(rotor.clone());
        stepper.set_speed_table(table);
        let mut states = Vec::new();
        let rate = 600.0 / (steps as f64 * h);
        for k in 0..steps {
            stepper.step(rate * k as f64 * h, rate, h, &zero, &unbalance);
            states.push(stepper.state().to_vec());
        }
        (states, stepper.exact_computations)
    };
    let (exact, exact_count) = run(0.0);
    let (tabled, table_count) = run(700.0);
    assert_eq!(exact_count, steps, "without the table every step computes its own matrices");
    assert!(table_count < 200, "{table_count} exact computations with the table");
    let scale = exact.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let error = exact.iter().flatten().zip(tabled.iter().flatten()).fold(0.0f64, |m, (a, b)| m.max((a - b).abs())) / scale;
    println!("speed table: {table_count} exact computations, largest state difference {error:e} of the largest state");
    assert!(scale > 1e-6, "the rotor moved");
    assert!(error < 1e-8, "relative state difference {error:e}");
}
