//! Contact integrated inside the rotor (`rotorsim::rotor::contact_stepper`, issue 4 part 3),
//! against independent references: the exact restitution of the hysteretic law, momentum and
//! energy balances, the closed-form onset of SPEC section 9, and convergence under refinement.

use rotorsim::contact::hysteretic_damping_for_restitution;
use rotorsim::rotor::contact_stepper::{contacts_of, ContactRotorStepper, StepInputs};
use rotorsim::rotor::reduced::{ReducedRotor, Reduction, RotorStepper};
use rotorsim::rotor::model::{DOFS_PER_NODE, RZ};
use rotorsim::rotor::{RotorConfig, RotorModel};

const M: f64 = 50.0;
const K: f64 = 1e6;
const D: f64 = 1400.0;
const CLEARANCE: f64 = 0.8e-3;

fn root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The stepper of a description, with its `[[model.contacts]]`, and the `(rz, ry)` DOFs of the
/// first contact's station.
fn stepper(text: &str) -> (ContactRotorStepper, usize, usize) {
    let config = RotorConfig::from_toml(text).unwrap();
    let model = RotorModel::assemble(&config).unwrap();
    let linear = RotorStepper::new(ReducedRotor::new(&model, Reduction::from_config(&config)).unwrap());
    let contacts = contacts_of(&config, &model).unwrap();
    let (rz, ry) = (contacts[0].1, contacts[0].2);
    (ContactRotorStepper::new(linear, contacts), rz, ry)
}

fn disk_contact() -> String {
    std::fs::read_to_string(root().join("configs/disk-contact.toml")).unwrap()
}

/// A free 50 kg disk (no suspension, no damping) in the disk system's auxiliary bearing.
fn free_disk(mu: f64) -> String {
    format!(
        "fmu = \"rotor\"\n[model]\n[[model.disks]]\nname = \"disk\"\nnode = 1\nmass = {M}\nId = 0.0\nIp = 0.0\n\
         [[model.stations]]\nname = \"aux\"\nnode = 1\nrole = \"aux\"\n\
         [[model.contacts]]\nstation = \"aux\"\nclearance = {CLEARANCE}\nmu = {mu}\n"
    )
}

/// Sets the modal velocity so that the station moves with `v` (mass-normalised modes:
/// `eta' = Phi^T M v`, a point mass).
fn set_velocity(s: &mut ContactRotorStepper, rz: usize, ry: usize, v: [f64; 2]) {
    let n = s.linear.rotor.modes;
    let mut rates = vec![0.0; n];
    s.linear.add_force(rz, M * v[0], &mut rates);
    s.linear.add_force(ry, M * v[1], &mut rates);
    let mut state = vec![0.0; 2 * n];
    state[n..].copy_from_slice(&rates);
    s.linear.set_state(&state);
}

fn kinetic_energy(s: &ContactRotorStepper) -> f64 {
    let n = s.linear.rotor.modes;
    0.5 * s.linear.state()[n..].iter().map(|x| x * x).sum::<f64>()
}

/// The exact restitution of `F_el (1 + alpha u')` at impact speed `v0`: the root `beta` of
/// `ln((1 + a)/(1 - beta a)) = (1 + beta) a`, `a = alpha v0` (docs/CONTACT.md), by bisection,
/// written here independently of the library's inverse.
fn hysteretic_restitution(alpha: f64, v0: f64) -> f64 {
    let a = alpha * v0;
    let excess = |beta: f64| (a.ln_1p() - (-beta * a).ln_1p()) - (1.0 + beta) * a;
    let (mut lo, mut hi) = (1e-9, 1.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        // Bracketing bisection: keep the half on which `excess` changes sign.
        if excess(mid) * excess(lo) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// A radial impact of the free disk at `v0`, no spin: returns (rebound speed ratio, kinetic
/// energy change, recorded contact work, impulse z, sub-steps).
fn impact(v0: f64, h: f64, phase: f64) -> (f64, f64, f64, f64, usize) {
    let (mut s, rz, ry) = stepper(&free_disk(0.15));
    s.phase_per_sub_step = phase;
    set_velocity(&mut s, rz, ry, [v0, 0.0]);
    let e0 = kinetic_energy(&s);
    let force = vec![0.0; s.linear.rotor.modes];
    let inputs = StepInputs { omega: 0.0, omega_dot: 0.0, modal_force: &force, unbalance: &[], housing: [0.0; 4] };
    // Flight 0.8 mm at v0, contact ~0.3 ms, rebound: stop well after it, before the far side.
    let t_end = 1.5 * CLEARANCE / v0;
    let steps = (t_end / h).round() as usize;
    let mut sub_steps = 0;
    for _ in 0..steps {
        s.step(h, inputs).unwrap();
        sub_steps += s.stats.sub_steps;
    }
    let v1 = s.linear.dof_motion(rz).1;
    (-v1 / v0, kinetic_energy(&s) - e0, s.contact_work, s.impulse[0][0], sub_steps)
}

#[test]
fn a_radial_impact_rebounds_with_the_restitution_of_the_contact_law() {
    let alpha = hysteretic_damping_for_restitution(0.98, 0.1);
    for v0 in [0.1, 0.2, 0.05] {
        let expected = hysteretic_restitution(alpha, v0);
        for phase in [0.1, 0.05, 0.025] {
            let (e, de, work, impulse, sub_steps) = impact(v0, 1e-3, phase);
            println!("v0 = {v0}: phase {phase}: restitution {e:.7} (law {expected:.7}, error {:.2e}), dE = {de:.4e} J, W = {work:.4e} J, impulse {impulse:.5} N s, {sub_steps} sub-steps", e - expected);
            // Energy bookkeeping: the kinetic energy changes by exactly the recorded work
            // (rounding of ~1e3 sub-steps).
            assert!((de - work).abs() <= 1e-9 * work.abs(), "{de} {work}");
            // Impulse balance of a free mass: int F dt = m (v1 - v0) = -m v0 (1 + e).
            assert!((impulse + M * v0 * (1.0 + e)).abs() <= 1e-9 * M * v0, "{impulse}");
            // Reproduce the law's restitution to 1e-3 of its loss 1 - e at the default phase 0.1
            // (measured <= 5.3e-6, 2.7e-4 of the loss), 1e-4 at 0.05 and finer (measured <=
            // 5.4e-7, 1.4e-5 of the loss). Before onset and release were root-located: 1.5e-5 at 0.05.
            let bound = if phase <= 0.05 { 1e-4 } else { 1e-3 };
            assert!((e - expected).abs() < bound * (1.0 - expected), "{e} vs {expected}");
        }
    }
}

/// The disk system at `omega` with the eccentricity following `eps(t)` over `duration`, step `h`:
/// per step (time, eps, in contact at any kick of the step, orbit radius at the end).
fn eccentricity_run(omega: f64, h: f64, duration: f64, eps: impl Fn(f64) -> f64) -> Vec<(f64, f64, bool, f64)> {
    let (mut s, rz, ry) = stepper(&disk_contact());
    let force = vec![0.0; s.linear.rotor.modes];
    let steps = (duration / h).round() as usize;
    let mut out = Vec::with_capacity(steps);
    for k in 0..steps {
        let t = k as f64 * h;
        let e = eps(t);
        let unbalance = [(M * e, 0.0)];
        s.step(h, StepInputs { omega, omega_dot: 0.0, modal_force: &force, unbalance: &unbalance, housing: [0.0; 4] }).unwrap();
        let r = s.linear.dof_motion(rz).0.hypot(s.linear.dof_motion(ry).0);
        out.push((t + h, e, s.stats.contact_kicks > 0, r));
    }
    out
}

/// SPEC section 9: the contact-free orbit of the disk system reaches the clearance at
/// `m eps Omega^2 = s_c |K - Omega^2 M + j Omega D|`.
fn onset_eccentricity(omega: f64) -> f64 {
    CLEARANCE * (K - omega * omega * M).hypot(omega * D) / (M * omega * omega)
}

#[test]
fn first_contact_in_a_slow_eccentricity_ramp_is_at_the_closed_form_and_contact_persists_below_it() {
    let omega = 180.0;
    let eps_c = onset_eccentricity(omega);
    let (mut errors, mut lowest_contact) = (Vec::new(), Vec::new());
    for ramp in [8.0, 32.0] {
        let rate = 0.4e-3 / ramp;
        let run = eccentricity_run(omega, 1e-3, 2.0 * ramp, |t| if t < ramp { rate * t } else { (0.4e-3 - rate * (t - ramp)).max(0.0) });
        let first = run.iter().find(|p| p.2).unwrap();
        let last = run.iter().rev().find(|p| p.2).unwrap();
        errors.push((first.1 / eps_c - 1.0, rate * 1e-3 / eps_c));
        lowest_contact.push(last.1);
        println!("ramp {ramp} s: eps_c = {:.4} mm, first contact at eps = {:.4} mm (error {:.3e} relative), last contact at eps = {:.4} mm (t = {:.2} s)", eps_c * 1e3, first.1 * 1e3, first.1 / eps_c - 1.0, last.1 * 1e3, last.0);
    }
    // The onset lags the quasi-static orbit by the transient's delay, proportional to the ramp
    // rate (measured: 1.22e-3 at 8 s, 3.1e-4 at 32 s). Extrapolated to a zero rate, what remains
    // is the detection resolution, one step of eccentricity (rate h / eps_c: 1.5e-4, 3.8e-5),
    // which bounds the extrapolation by 4/3 * 3.8e-5 + 1/3 * 1.5e-4 = 1e-4.
    let (slow, fast) = (errors[1], errors[0]);
    let extrapolated = (4.0 * slow.0 - fast.0) / 3.0;
    println!("onset error extrapolated to a zero ramp rate: {extrapolated:.2e}");
    assert!(slow.0 > 0.0 && fast.0 > 2.0 * slow.0, "the error must fall with the ramp rate: {errors:?}");
    assert!(extrapolated.abs() < 4.0 / 3.0 * slow.1 + fast.1 / 3.0, "{extrapolated} {errors:?}");
    // Thesis 4.4: contact, once established, persists below the contact-free onset.
    assert!(lowest_contact.iter().all(|&e| e < 0.9 * eps_c), "{lowest_contact:?} vs {eps_c}");
}

/// Station displacement of the disk system at the multiples of `every`, stepping with `h`.
fn sampled_orbit(text: &str, omega: f64, eps: f64, h: f64, every: f64, samples: usize, phase: f64) -> (Vec<[f64; 2]>, f64) {
    let (mut s, rz, ry) = stepper(text);
    s.phase_per_sub_step = phase;
    let force = vec![0.0; s.linear.rotor.modes];
    let unbalance = [(M * eps, 0.0)];
    let per = (every / h).round() as usize;
    let mut out = Vec::new();
    let mut sub = 0usize;
    for _ in 0..samples {
        for _ in 0..per {
            s.step(h, StepInputs { omega, omega_dot: 0.0, modal_force: &force, unbalance: &unbalance, housing: [0.0; 4] }).unwrap();
            sub += s.stats.sub_steps;
        }
        out.push([s.linear.dof_motion(rz).0, s.linear.dof_motion(ry).0]);
    }
    (out, sub as f64 / (samples * per) as f64)
}

/// Over 0.3 s of bouncing and rubbing at 180 rad/s, eps = 0.4 mm (past the onset of 0.33 mm),
/// sampled every 10 ms: communication steps 1e-4 ... 1e-2 s against 1e-5 s. The sub-steps differ
/// between them (`h / 2^k` within a factor 2 of the target), so the differences are the splitting
/// error; halving the sub-step phase must shrink them about fourfold (second order).
#[test]
fn the_trajectory_does_not_depend_on_the_communication_step() {
    let text = disk_contact();
    let mut worst_by_phase = Vec::new();
    for phase in [0.05, 0.025, 0.0125] {
        let (reference, _) = sampled_orbit(&text, 180.0, 0.4e-3, 1e-5, 1e-2, 30, phase);
        let mut worst_here = 0.0f64;
        for h in [1e-4, 1e-3, 1e-2] {
            let (orbit, sub) = sampled_orbit(&text, 180.0, 0.4e-3, h, 1e-2, 30, phase);
            let worst = orbit.iter().zip(&reference).map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1])).fold(0.0, f64::max);
            println!("phase {phase}: h = {h:e}: largest difference to h = 1e-5 over 0.3 s: {worst:.3e} m ({:.2e} of s_c); {sub:.1} sub-steps per step", worst / CLEARANCE);
            worst_here = worst_here.max(worst);
        }
        worst_by_phase.push(worst_here);
    }
    println!("refinement ratio over two halvings {:.2}", worst_by_phase[0] / worst_by_phase[2]);
    // Default phase: within 1e-3 of the clearance (measured 1.9e-4, 2.8e-3 before onset and
    // release were located by root finding); second order: over two halvings of the sub-step
    // at least 9 (16 for an exact second-order error, 4 for first order; blurred by the
    // factor-2 spread of the ladder; measured 20).
    assert!(worst_by_phase[0] < 1e-3 * CLEARANCE, "{worst_by_phase:?}");
    assert!(worst_by_phase[0] / worst_by_phase[2] > 9.0, "{worst_by_phase:?}");
}

/// The disk system without damping (`D = 0`) and without unbalance: the linear flow conserves
/// `E = |eta'|^2 / 2 + eta^T K~ eta / 2` exactly, so over any run `E(t) - E(0)` must equal the
/// work the contact forces did, which the stepper records kick by kick.
fn undamped_disk(mu: f64) -> String {
    disk_contact().replace("d = 1400.0", "d = 0.0").replace("mu = 0.15 ", &format!("mu = {mu} "))
}

fn modal_energy(s: &ContactRotorStepper) -> f64 {
    let n = s.linear.rotor.modes;
    let (eta, rate) = s.linear.state().split_at(n);
    let k = &s.linear.rotor.stiffness;
    let potential: f64 = (0..n).map(|i| (0..n).map(|j| eta[i] * k[(i, j)] * eta[j]).sum::<f64>()).sum();
    0.5 * rate.iter().map(|x| x * x).sum::<f64>() + 0.5 * potential
}

/// Long runs in rubbing and bouncing contact, forward and backward: no failed step, nothing
/// non-finite, energy bookkeeping closed; reports the whirl sense reached.
#[test]
fn long_contact_runs_stay_finite_and_keep_the_energy_books() {
    // Measured with 5000 steps (slow: the rolling whirl presses with ~1 MN): all four of
    // (mu, Omega) = (0.15, 180), (0.3, 300), (0.5, 180) and both push directions ended in full
    // backward whirl, rolling (|v| = R_s Omega), energy books closed to 5e-9 relative.
    for (mu, omega, v0) in [(0.15, 180.0, [0.3, 0.0]), (0.3, 300.0, [0.2, 0.2])] {
        let (mut s, rz, ry) = stepper(&undamped_disk(mu));
        set_velocity(&mut s, rz, ry, v0);
        let e0 = modal_energy(&s);
        let force = vec![0.0; s.linear.rotor.modes];
        let inputs = StepInputs { omega, omega_dot: 0.0, modal_force: &force, unbalance: &[], housing: [0.0; 4] };
        let h = 1e-3;
        const STEPS: usize = 2000;
        let (mut momentum, mut in_contact, mut steps, mut sub) = (0.0, 0usize, 0usize, 0usize);
        let mut failure = None;
        for k in 0..STEPS {
            if let Err(e) = s.step(h, inputs) {
                failure = Some(format!("step {k}: {e}"));
                break;
            }
            steps += 1;
            sub += s.stats.sub_steps;
            let (z, vz) = s.linear.dof_motion(rz);
            let (y, vy) = s.linear.dof_motion(ry);
            assert!([z, vz, y, vy].iter().all(|x| x.is_finite()));
            if k >= STEPS - 500 {
                momentum += z * vy - y * vz;
                in_contact += s.forces[0].in_contact as usize;
            }
        }
        let balance = modal_energy(&s) - e0 - s.contact_work;
        println!(
            "mu {mu}, Omega {omega}, v0 {v0:?}: {steps} steps, {:.0} sub-steps/step, E0 {e0:.4e} J, E {:.4e} J, W {:.4e} J, imbalance {balance:.2e} J; last 1 s: in contact {in_contact}/500, mean angular momentum {:.3e} ({}); {failure:?}",
            sub as f64 / steps as f64,
            modal_energy(&s),
            s.contact_work,
            momentum / 500.0,
            if momentum > 0.0 { "forward" } else { "backward" }
        );
        assert!(failure.is_none(), "{failure:?}");
        // The kicks change the energy by exactly the recorded work; what remains is rounding
        // over ~1e6 sub-steps.
        assert!(balance.abs() < 1e-8 * modal_energy(&s).max(e0), "{balance}");
        // Undamped, the friction drives the orbit into backward whirl, rolling on the ring:
        // whirl speed |v| -> R_s Omega (slip v_rel -> 0).
        let (_, vz) = s.linear.dof_motion(rz);
        let (_, vy) = s.linear.dof_motion(ry);
        let rolling = 0.025 * omega;
        println!("  final speed {:.4} m/s, R_s Omega = {rolling} m/s", vz.hypot(vy));
        assert!(momentum < 0.0 && in_contact == 500, "full backward whirl expected");
        assert!((vz.hypot(vy) / rolling - 1.0).abs() < 0.05, "{} vs {rolling}", vz.hypot(vy));
    }
}

/// `[[model.contacts]]` is checked: the station must exist and have role aux, one contact per
/// station, and the law's parameters are validated with the field named.
#[test]
fn contact_tables_are_validated() {
    let base = free_disk(0.15);
    assert!(RotorConfig::from_toml(&base).is_ok());
    let cases = [
        (base.replace("station = \"aux\"", "station = \"nowhere\""), "no such station"),
        (base.replace("role = \"aux\"", "role = \"sensor\""), "role"),
        (format!("{base}[[model.contacts]]\nstation = \"aux\"\nclearance = 1e-3\n"), "two contacts"),
        (base.replace(&format!("clearance = {CLEARANCE}"), "clearance = -1e-3"), "clearance"),
        (format!("{base}law = 4\n"), "law = 4"),
        (format!("{base}beta = 1.5\n"), "beta = 1.5"),
        (format!("{base}stiffness = 1.0\n"), "unknown field"),
    ];
    for (text, expected) in cases {
        let err = RotorConfig::from_toml(&text).unwrap_err();
        assert!(err.contains(expected), "{expected}: {err}");
    }
}

/// The free rig (20 flexible modes, no bearings) thrown against its NDE auxiliary bearing: the
/// multi-mode kick keeps the energy books (E - E0 = contact work; the free rotor's linear flow
/// conserves E), the momentum balance holds for the whole rotor (total impulse = total mass
/// times the change of the centre-of-mass velocity), and the rebound dissipates.
#[test]
fn the_flexible_rig_keeps_energy_and_momentum_books_through_impacts() {
    // Without the rig's internal damping, so that the linear flow conserves energy exactly.
    let text = std::fs::read_to_string(root().join("configs/rig-contact.toml")).unwrap();
    assert!(text.contains("\neta_v = 4.0e-06 "));
    let text = text.replace("\neta_v = 4.0e-06 ", "\neta_v = 0.0 ");
    let (mut s, rz, _) = stepper(&text);
    let config = RotorConfig::from_toml(&text).unwrap();
    let model = RotorModel::assemble(&config).unwrap();
    // A rigid translation at 0.2 m/s along z: eta' = Phi^T M v 1_z.
    let n = s.linear.rotor.modes;
    let ones: Vec<f64> = (0..model.dof_count()).map(|i| if model.active[i] % DOFS_PER_NODE == RZ { 0.2 } else { 0.0 }).collect();
    let momentum_z = |s: &ContactRotorStepper| {
        // p = 1_z^T M q' = 1_z^T M Phi eta'.
        let rate = &s.linear.state()[n..];
        (0..model.dof_count())
            .filter(|&i| model.active[i] % DOFS_PER_NODE == RZ)
            .map(|i| (0..model.dof_count()).map(|j| model.mass[(i, j)] * (0..n).map(|k| s.linear.rotor.basis[(j, k)] * rate[k]).sum::<f64>()).sum::<f64>())
            .sum::<f64>()
    };
    let mut state = vec![0.0; 2 * n];
    for k in 0..n {
        state[n + k] = (0..model.dof_count()).map(|i| s.linear.rotor.basis[(i, k)] * (0..model.dof_count()).map(|j| model.mass[(i, j)] * ones[j]).sum::<f64>()).sum();
    }
    s.linear.set_state(&state);
    let (e0, p0) = (modal_energy(&s), momentum_z(&s));
    let force = vec![0.0; n];
    let inputs = StepInputs { omega: 0.0, omega_dot: 0.0, modal_force: &force, unbalance: &[], housing: [0.0; 4] };
    for _ in 0..80 {
        s.step(1.0 / 8192.0, inputs).unwrap();
    }
    let (e1, p1) = (modal_energy(&s), momentum_z(&s));
    println!(
        "rig: E0 {e0:.5} J, E {e1:.5} J, W {:.5} J, imbalance {:.2e}; p0 {p0:.5}, p {p1:.5}, impulse {:.5} N s; nde velocity {:.4} m/s",
        s.contact_work,
        e1 - e0 - s.contact_work,
        s.impulse[0][0],
        s.linear.dof_motion(rz).1
    );
    assert!(s.impulse[0][0] < -1.0, "the NDE must have hit the ring");
    assert!((e1 - e0 - s.contact_work).abs() < 1e-9 * e0, "energy books");
    assert!((p1 - p0 - s.impulse[0][0]).abs() < 1e-9 * p0.abs(), "momentum books");
    assert!(s.contact_work < 0.0 && e1 < e0, "an impact dissipates");
}

/// An orbit that crosses the clearance and comes back within one communication step: the
/// undamped disk oscillating along z with amplitude 0.81 mm (peak at T/4 = 11.1 ms, 10 um
/// beyond the ring), stepped with h = 20 ms, whose end points (0 and 20 ms, 0.25 mm) are far
/// inside the clearance. The contact must be found inside the step and give the trajectory of a
/// fine-step run (1e-5 s) at the communication points.
#[test]
fn a_contact_between_two_communication_points_is_found() {
    let omega_n = (K / M).sqrt();
    let run = |h: f64, phase: f64| {
        let (mut s, rz, ry) = stepper(&undamped_disk(0.15));
        s.phase_per_sub_step = phase;
        set_velocity(&mut s, rz, ry, [omega_n * 0.81e-3, 0.0]);
        let force = vec![0.0; s.linear.rotor.modes];
        let inputs = StepInputs { omega: 0.0, omega_dot: 0.0, modal_force: &force, unbalance: &[], housing: [0.0; 4] };
        let per = (0.02 / h).round() as usize;
        let mut samples = Vec::new();
        for _ in 0..2 {
            for _ in 0..per {
                s.step(h, inputs).unwrap();
            }
            samples.push(s.linear.dof_motion(rz));
        }
        (samples, s.impulse[0][0])
    };
    // Onset and release are located by root finding and the force integrated by its power law
    // there, so the impulse of this grazing contact (10 um deep) converges at second order in
    // the sub-step: measured 1.4e-4, 4.3e-5, 5.1e-6 relative (3.6e-3, 1.2e-3, 4.6e-4 at first
    // order when they were located to one sub-step only). Bound: 1e-3 at the default, and over
    // two halvings more than the factor 9 no first-order method reaches (4 expected there).
    let mut differences = Vec::new();
    for phase in [0.05, 0.025, 0.0125] {
        let (_, c) = run(0.02, phase);
        let (_, f) = run(1e-5, phase);
        println!("phase {phase}: impulse h = 20 ms {c:.7} N s vs h = 1e-5 s {f:.7} N s: {:.2e}", c / f - 1.0);
        differences.push((c / f - 1.0).abs());
    }
    assert!(differences[0] < 1e-3 && differences[2] < differences[0] / 9.0, "{differences:?}");
    let (coarse, coarse_impulse) = run(0.02, 0.05);
    let (fine, fine_impulse) = run(1e-5, 0.05);
    println!("z, vz at 20, 40 ms: {coarse:?} vs {fine:?}");
    assert!(coarse_impulse < -1e-3 && fine_impulse < -1e-3, "both runs touch the ring");
    for (c, f) in coarse.iter().zip(&fine) {
        assert!((c.0 - f.0).abs() < 1e-3 * CLEARANCE && (c.1 - f.1).abs() < 1e-3 * omega_n * CLEARANCE, "{c:?} vs {f:?}");
    }
}
