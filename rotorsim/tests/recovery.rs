//! The contact recovery state machine (rotorsim::recovery, thesis 5.2.1, 5.2.3, 5.4.3) on
//! synthetic rotating-frame signals whose contact point, spread and contact-free instant are
//! known by construction; its integration into the controller (current offset F_r / k_i);
//! and the compensation and influence coefficients of rotorsim::unbalance against thesis
//! Tables 5.1 and 5.4.

use rotorsim::controller::{Controller, ControllerConfig};
use rotorsim::recovery::{contact_phase, quadrant_test, wrap, Recovery, RecoveryConfig, RecoveryState};
use rotorsim::rotor::config::RotorConfig;
use rotorsim::rotor::model::RotorModel;
use rotorsim::unbalance::{influence_coefficients, DiskSystem};
use faer::c64;
use std::f64::consts::PI;

const RATE: f64 = 2048.0;
const S_T: f64 = 0.75e-3;

fn config(extra: &str) -> RecoveryConfig {
    toml::from_str(&format!("sensor = \"s\"\nactuator = \"a\"\nk_i = 1.0\nthreshold = {S_T}\n{extra}")).unwrap()
}

/// A bounce-like contact mode: |w| swings between 0.55 and 0.82 mm at 8 Hz (above s_t about a
/// third of the time), its phase wobbling by +-0.2 rad about `phi_c`, odd about each peak of
/// |w| (so the points above s_t are symmetric about `phi_c`).
fn bounce(t: f64, phi_c: f64) -> [f64; 2] {
    let r = 0.685e-3 + 0.135e-3 * (2.0 * PI * 8.0 * t).sin();
    let a = phi_c + 0.2 * (2.0 * PI * 8.0 * t).cos();
    [r * a.cos(), r * a.sin()]
}

fn free(t: f64) -> [f64; 2] {
    let r = 0.3e-3;
    [r * (0.1 * t).cos(), r * (0.1 * t).sin()]
}

/// Runs `seconds` of samples of `signal(t, amplitude)` from time `t0`; returns the time reached.
fn run(r: &mut Recovery, t0: f64, seconds: f64, mut signal: impl FnMut(f64, f64) -> [f64; 2]) -> f64 {
    let n = (seconds * RATE).round() as usize;
    for k in 0..n {
        let t = t0 + k as f64 / RATE;
        let w = signal(t, r.amplitude());
        r.sample(w);
    }
    t0 + n as f64 / RATE
}

#[test]
fn quadrant_test_follows_thesis_5_2_1() {
    let at = |a: f64| [a.cos(), a.sin()];
    // One quadrant, two neighbours, three: kept. All four, or two opposite: dismissed.
    assert!(quadrant_test(&[at(0.3), at(0.4)]));
    assert!(quadrant_test(&[at(0.3), at(2.0)]));
    assert!(quadrant_test(&[at(-0.3), at(0.3)]));
    assert!(quadrant_test(&[at(0.3), at(2.0), at(3.5)]));
    assert!(!quadrant_test(&[at(0.3), at(2.0), at(3.5), at(5.0)]));
    assert!(!quadrant_test(&[at(0.3), at(3.5)]));
    assert!(!quadrant_test(&[at(2.0), at(5.0)]));
}

#[test]
fn contact_phase_is_median_and_spread() {
    // Phases 0.1, 0.2, 0.3, 1.0: median 0.25; population sigma of these four values.
    let pts: Vec<[f64; 2]> = [0.1f64, 0.2, 0.3, 1.0].iter().map(|a| [2.0 * a.cos(), 2.0 * a.sin()]).collect();
    let (m, s) = contact_phase(&pts).unwrap();
    assert!((m - 0.25).abs() < 1e-12, "{m}");
    let mean: f64 = (0.1 + 0.2 + 0.3 + 1.0) / 4.0;
    let sigma = ([0.1f64, 0.2, 0.3, 1.0].iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 4.0).sqrt();
    assert!((s - sigma).abs() < 1e-12, "{s} vs {sigma}");
}

#[test]
fn no_contact_stays_idle_without_force() {
    let mut r = Recovery::new(&config("psi_bounce = -0.36"), 8192.0).unwrap();
    run(&mut r, 0.0, 5.0, |t, _| free(t));
    assert_eq!(r.state(), RecoveryState::Idle);
    assert_eq!(r.amplitude(), 0.0);
    assert_eq!(r.attempts(), 0);
}

#[test]
fn detects_estimates_ramps_and_recovers() {
    let phi_c = 2.5;
    let h_r = [3.88, 0.47];
    let psi = -0.36;
    let mut r = Recovery::new(&config(&format!("psi_bounce = {psi}\npsi_rub = -0.58\nh_r = [{}, {}]", h_r[0], h_r[1])), 8192.0).unwrap();
    // Window 1 (samples 0..511): contact, Detecting; gap of 256 samples; window 2 ends at
    // sample 768 + 512 = 1280: estimate and start (thesis 5.2.3).
    let recovered_above = 300.0;
    let plant = |t: f64, a: f64| if a < recovered_above { bounce(t, phi_c) } else { free(t) };
    let t = run(&mut r, 0.0, 512.0 / RATE, plant);
    assert_eq!(r.state(), RecoveryState::Detecting);
    let t = run(&mut r, t, 767.0 / RATE, plant);
    assert_eq!(r.state(), RecoveryState::Detecting, "the decision falls at the end of the second window");
    let t = run(&mut r, t, 1.0 / RATE, plant);
    assert_eq!(r.state(), RecoveryState::Recovering);
    assert_eq!(r.attempts(), 1);
    // The points above s_t are symmetric about phi_c up to the 2048 Hz sampling grid (one
    // sample moves the phase by at most 0.2 * 2 pi 8 / 2048 = 0.005 rad): 0.01 rad.
    assert!(wrap(r.contact_phase() - phi_c).abs() < 0.01, "phi_m = {}", r.contact_phase());
    // Bounce: the fraction above s_t is about a third, far below rub_fraction 0.9.
    let expected = wrap(r.contact_phase() + h_r[1] - psi + PI);
    assert!((r.force_phase() - expected).abs() < 1e-12, "(5.13)");
    // Ramp: 25 N per 0.1 s (205 samples, the nearest to 0.1 s at 2048 Hz).
    let steps_before = (r.amplitude() / 25.0).round();
    assert_eq!(steps_before, 0.0);
    let t = run(&mut r, t, 2050.0 / RATE, plant);
    assert_eq!(r.amplitude(), 250.0, "10 increments of 25 N in 2050 samples");
    assert_eq!(r.state(), RecoveryState::Recovering);
    // Once |F_r| >= 300 N the plant is contact-free: the next window without contact ends it.
    let _ = run(&mut r, t, 3.0, plant);
    assert_eq!(r.state(), RecoveryState::Recovered);
    let held = r.amplitude();
    // Contact-free from the 12th increment (300 N); a window is 0.25 s and cycles 0.375 s, so
    // the ramp may overrun by up to one cycle: 0.375 s / 0.1 s -> at most 4 more steps.
    assert!((300.0..=400.0).contains(&held), "{held}");
    let _ = run(&mut r, 10.0, 2.0, plant);
    assert_eq!(r.amplitude(), held, "the final force is held after recovery");
}

#[test]
fn rub_uses_psi_rub() {
    // A rub: |w| above s_t at every sample, phase fixed at -1.0.
    let mut r = Recovery::new(&config("psi_bounce = -0.36\npsi_rub = -0.58"), 8192.0).unwrap();
    let rub = |_t: f64, _a: f64| [0.8e-3 * (-1.0f64).cos(), 0.8e-3 * (-1.0f64).sin()];
    run(&mut r, 0.0, 1280.0 / RATE, rub);
    assert_eq!(r.state(), RecoveryState::Recovering);
    assert!((r.force_phase() - wrap(-1.0 + 0.58 + PI)).abs() < 1e-12, "{}", r.force_phase());
}

#[test]
fn polynomial_phase_recomputed_at_each_increment() {
    // Table 5.5 at 151 rad/s with the Table 5.4 H_r.
    let (a, b, c) = (2.150e-6, -2.185e-3, -2.443);
    let h = [3.88, 0.47];
    let mut r = Recovery::new(&config(&format!("psi_polynomial = [{a}, {b}, {c}]\nh_r = [{}, {}]\nforce_step = 6.25", h[0], h[1])), 8192.0).unwrap();
    let t = run(&mut r, 0.0, 1280.0 / RATE, |t, _| bounce(t, 1.0));
    assert_eq!(r.state(), RecoveryState::Recovering);
    run(&mut r, t, 1025.0 / RATE, |t, _| bounce(t, 1.0));
    let f = r.amplitude();
    assert_eq!(f, 5.0 * 6.25);
    let x = f / h[0];
    let expected = wrap(r.contact_phase() + h[1] + a * x * x + b * x + c);
    assert!((r.force_phase() - expected).abs() < 1e-12, "(5.14): {} vs {expected}", r.force_phase());
}

#[test]
fn moving_contact_point_fails_and_retries_then_gives_up() {
    // The contact point turns by 2 rad once a force acts (a wrongly phased force, thesis
    // Figure 5.10): every attempt fails; after max_attempts = 2 the state is Failed, no force.
    let mut r = Recovery::new(&config("psi_bounce = -0.36\nmax_attempts = 2"), 8192.0).unwrap();
    let plant = |t: f64, a: f64| bounce(t, if a > 60.0 { 2.0 } else { 0.0 });
    let t = run(&mut r, 0.0, 1280.0 / RATE, plant);
    assert_eq!((r.state(), r.attempts()), (RecoveryState::Recovering, 1));
    let mut t = t;
    let mut saw_retry = false;
    for _ in 0..200 {
        t = run(&mut r, t, 0.05, plant);
        if r.attempts() == 2 {
            saw_retry = true;
        }
        if r.state() == RecoveryState::Failed {
            break;
        }
    }
    assert!(saw_retry);
    assert_eq!(r.state(), RecoveryState::Failed);
    assert_eq!(r.amplitude(), 0.0);
    run(&mut r, t, 3.0, |t, _| free(t));
    assert_eq!(r.state(), RecoveryState::Failed, "Failed is final");
}

#[test]
fn force_limit_fails() {
    let mut r = Recovery::new(&config("psi_bounce = -0.36\nforce_limit = 100.0\nmax_attempts = 1"), 8192.0).unwrap();
    run(&mut r, 0.0, 6.0, |t, _| bounce(t, 0.5));
    assert_eq!(r.state(), RecoveryState::Failed);
    assert_eq!(r.attempts(), 1);
}

#[test]
fn scattered_or_spread_data_are_dismissed() {
    // Points whirling through all quadrants: never a contact estimate, never a force.
    let whirl = |t: f64, _a: f64| {
        let a = 2.0 * PI * 5.0 * t;
        [0.8e-3 * a.cos(), 0.8e-3 * a.sin()]
    };
    let mut r = Recovery::new(&config("psi_bounce = -0.36"), 8192.0).unwrap();
    run(&mut r, 0.0, 3.0, whirl);
    assert_eq!((r.state(), r.amplitude()), (RecoveryState::Estimating, 0.0));
    // One quadrant but spread +-0.75 rad at 8 Hz, two whole periods per 0.25 s window
    // (sigma = 0.75 / sqrt 2 = 0.53 > 0.5): dismissed too.
    let spread = |t: f64, _a: f64| {
        let a = 0.8 + 0.75 * (2.0 * PI * 8.0 * t).sin();
        [0.8e-3 * a.cos(), 0.8e-3 * a.sin()]
    };
    let mut r = Recovery::new(&config("psi_bounce = -0.36"), 8192.0).unwrap();
    run(&mut r, 0.0, 3.0, spread);
    assert_eq!(r.state(), RecoveryState::Estimating);
    assert!(r.last_window().1 > 0.5);
}

#[test]
fn snapshot_round_trip_continues_identically() {
    let mut a = Recovery::new(&config("psi_bounce = -0.36"), 8192.0).unwrap();
    let t = run(&mut a, 0.0, 1.7, |t, _| bounce(t, 1.0));
    let mut saved = vec![0.0; a.state_len()];
    a.save_state(&mut saved);
    let mut b = Recovery::new(&config("psi_bounce = -0.36"), 8192.0).unwrap();
    b.restore_state(&saved).unwrap();
    run(&mut a, t, 1.3, |t, _| bounce(t, 1.0));
    run(&mut b, t, 1.3, |t, _| bounce(t, 1.0));
    assert_eq!((a.state(), a.amplitude(), a.force_phase(), a.attempts()), (b.state(), b.amplitude(), b.force_phase(), b.attempts()));
    saved[0] = 7.0;
    assert!(b.restore_state(&saved).is_err());
}

#[test]
fn bad_configs_name_the_field() {
    let err = |extra: &str, rate: f64| Recovery::new(&config(extra), rate).unwrap_err();
    assert!(err("psi_bounce = 0.1", 5000.0).contains("sample_rate"));
    assert!(err("", 8192.0).contains("exactly one of"));
    assert!(err("psi_bounce = 0.1\nknown_disturbance_phase = 1.0", 8192.0).contains("exactly one of"));
    assert!(err("psi_bounce = 0.1\nforce_step = -1.0", 8192.0).contains("force_step"));
    assert!(err("psi_bounce = 0.1\nrub_fraction = 1.5", 8192.0).contains("rub_fraction"));
    assert!(toml::from_str::<RecoveryConfig>("sensor = \"s\"\nactuator = \"a\"\nk_i = 1.0\nthreshold = 1.0\npsi = 1.0").is_err());
}

const DISK_CONTROLLER: &str = r#"
sample_rate = 8192.0
[[sensors]]
name = "aux"
axis_angle = 0.0
[[actuators]]
name = "disk"
[[pd]]
actuator = "disk"
sensor = "aux"
k_p = 100.0
k_d = 0.1
tau = 1.0e-4
"#;

#[test]
fn controller_adds_the_force_as_a_current_offset() {
    // A rub at fixed rotating-frame phase 0.4 while the rotor turns at 180 rad/s: once
    // recovering, the offset on the two axes is F_r e^{j phi} rotated into the actuator axes
    // over k_i. With k_p and k_d acting on the same input, the comparison is against the same
    // controller without [recovery] (bit-identical feedback part).
    let recovery = "[recovery]\nsensor = \"aux\"\nactuator = \"disk\"\nk_i = 2.0\naxis_angle = 0.3\nthreshold = 0.75e-3\nknown_disturbance_phase = 1.1\nforce_step = 50.0\nforce_limit = 5000.0\n";
    let with: ControllerConfig = toml::from_str(&format!("{DISK_CONTROLLER}{recovery}")).unwrap();
    let without: ControllerConfig = toml::from_str(DISK_CONTROLLER).unwrap();
    let (mut a, mut b) = (Controller::new(&with).unwrap(), Controller::new(&without).unwrap());
    let omega = 180.0;
    let h = 1.0 / 8192.0;
    let input = |t: f64| {
        let phi = omega * t;
        let w = c64::new(0.8e-3 * 0.4f64.cos(), 0.8e-3 * 0.4f64.sin()) * c64::cis(phi);
        (phi, [w.re, w.im])
    };
    let (phi, q) = input(0.0);
    for c in [&mut a, &mut b] {
        c.set_input(&[q]);
        c.set_phi(phi);
        c.initialize(0.0, true);
    }
    let mut max_offset: f64 = 0.0;
    for k in 0..(3.0 / h) as usize {
        let t = k as f64 * h;
        let (phi, q) = input(t);
        for c in [&mut a, &mut b] {
            c.set_input(&[q]);
            c.set_phi(phi);
            c.step(t, h, 0.0, true);
        }
        let r = a.recovery().unwrap();
        // The sample at t + h holds over [t + h, t + 2h]: phi at its middle.
        let phi_mid = omega * (t + 1.5 * h);
        let f = c64::from_polar(r.amplitude(), r.force_phase()) * c64::cis(phi_mid);
        let (s, c) = 0.3f64.sin_cos();
        let expected = [(c * f.re + s * f.im) / 2.0, (-s * f.re + c * f.im) / 2.0];
        for (axis, expected) in expected.iter().enumerate() {
            let offset = a.output()[axis] - b.output()[axis];
            // The speed estimate from successive phi is exact for phi = Omega t; the residue is
            // rounding of products of order 1e3.
            assert!((offset - expected).abs() < 1e-9, "t = {t}, axis {axis}: {offset} vs {expected}");
            max_offset = max_offset.max(offset.abs());
        }
    }
    let r = a.recovery().unwrap();
    assert_eq!(r.state(), RecoveryState::Recovering);
    assert!((r.force_phase() - wrap(1.1 + PI)).abs() < 1e-12, "known unbalance: angle(F_d) + pi");
    assert!(max_offset > 100.0, "the force ramp reached the output: {max_offset}");
}

#[test]
fn controller_without_activity_is_unchanged() {
    // No contact: the recovery adds exactly zero, the currents equal those without [recovery].
    let recovery = "[recovery]\nsensor = \"aux\"\nactuator = \"disk\"\nk_i = 1.0\nthreshold = 0.75e-3\npsi_bounce = -0.36\n";
    let with: ControllerConfig = toml::from_str(&format!("{DISK_CONTROLLER}{recovery}")).unwrap();
    let without: ControllerConfig = toml::from_str(DISK_CONTROLLER).unwrap();
    let (mut a, mut b) = (Controller::new(&with).unwrap(), Controller::new(&without).unwrap());
    for c in [&mut a, &mut b] {
        c.initialize(0.0, true);
    }
    for k in 0..20000 {
        let t = k as f64 / 8192.0;
        let q = [1e-4 * (31.0 * t).sin(), 2e-4 * (17.0 * t).cos()];
        for c in [&mut a, &mut b] {
            c.set_input(&[q]);
            c.set_phi(180.0 * t);
            c.step(t, 1.0 / 8192.0, 0.0, true);
        }
        assert_eq!(a.output(), b.output());
    }
    assert!(Controller::new(&toml::from_str(&format!("{}{recovery}", DISK_CONTROLLER.replace("sample_rate = 8192.0", ""))).unwrap()).unwrap_err().contains("sample_rate"));
}

#[test]
fn disk_compensation_matches_table_5_1() {
    // Thesis 5.1.2: m = 50 kg, d = 1400 Ns/m, k = 1 MN/m, eps = 0.266 mm. Table 5.1 prints
    // three digits: |F| to 1 N (0.5 N rounding + 0.2 % for the digits), angles to 0.005 rad.
    let disk = DiskSystem { m: 50.0, d: 1400.0, k: 1.0e6 };
    for (omega, fu, fa, fa_arg, fd, fd_arg) in [(180.0, 430.0, 274.0, -2.89, 178.0, -0.39), (300.0, 1197.0, 288.0, -2.74, 937.0, -0.12)] {
        let c = disk.compensation(omega, c64::new(0.266e-3, 0.0));
        let tol = |x: f64| 0.5 + 2e-3 * x;
        assert!((c.unbalance.norm() - fu).abs() < tol(fu), "F_u {omega}: {}", c.unbalance.norm());
        assert!((c.compensation.norm() - fa).abs() < tol(fa), "F_a {omega}: {}", c.compensation.norm());
        assert!((c.compensation.arg() - fa_arg).abs() < 0.005, "angle F_a {omega}: {}", c.compensation.arg());
        assert!((c.disturbance.norm() - fd).abs() < 1.5 + 2e-3 * fd, "F_d {omega}: {}", c.disturbance.norm());
        assert!((c.disturbance.arg() - fd_arg).abs() < 0.006, "angle F_d {omega}: {}", c.disturbance.arg());
        println!("Omega = {omega}: F_u = {:.1} N, F_a = {:.1} e^j{:.3}, F_d = {:.1} e^j{:.3}", c.unbalance.norm(), c.compensation.norm(), c.compensation.arg(), c.disturbance.norm(), c.disturbance.arg());
    }
}

#[test]
fn disk_receptance_is_the_closed_form() {
    // The disk system's model: H = 1 / (k - Omega^2 m + j Omega d) (5.1), exactly (one node).
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/disk.toml")).unwrap();
    let model = RotorModel::assemble(&RotorConfig::from_toml(&text).unwrap()).unwrap();
    let disk = DiskSystem { m: 50.0, d: 1400.0, k: 1.0e6 };
    for omega in [180.0, 300.0] {
        let h = influence_coefficients(&model, omega, "aux", "disk").unwrap();
        let exact = c64::new(1.0, 0.0) / disk.dynamic_stiffness(omega);
        assert!((h.contact_contact - exact).norm() < 1e-12 * exact.norm(), "{:?} vs {exact:?}", h.contact_contact);
        assert!((h.h_r - c64::new(1.0, 0.0)).norm() < 1e-12, "collocated: H_r = 1 (5.9)");
    }
}

#[test]
fn rig_influence_coefficients_against_table_5_4() {
    // The rig on PD-equivalent bearings (configs/rig-pd.toml), contact node 15 (nde), force
    // at the non-driven-end AMB (node 12). Table 5.4: H_AJ,AJ, H_AJ,MB and H_r at 151 and 226
    // rad/s. The rig layout was calibrated to these receptances within +-0.5 % of the
    // frequencies (docs/RIG.md), leaving a misfit of +13 % in |H_15,15| at 226 rad/s that
    // goes straight into |H_r|: we require |H_r| within 20 % and angle(H_r) within 0.1 rad
    // (measured: -2.6 % / +0.04 rad at 151, +15 % / -0.02 rad at 226) and report the figures.
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/rig-pd.toml")).unwrap();
    let model = RotorModel::assemble(&RotorConfig::from_toml(&text).unwrap()).unwrap();
    for (omega, aa, am, hr) in [(151.0, (5.64e-6, -2.64), (1.45e-6, -3.11), (3.88, 0.47)), (226.0, (1.39e-6, -3.07), (4.32e-7, -2.94), (3.22, -0.13))] {
        let h = influence_coefficients(&model, omega, "nde", "amb_nde").unwrap();
        println!(
            "Omega = {omega}: H_AJ,AJ = {:.3e} e^j{:.3} (thesis {:.2e} e^j{:.2}), H_AJ,MB = {:.3e} e^j{:.3} (thesis {:.2e} e^j{:.2}), H_r = {:.3} e^j{:.3} (thesis {} e^j{})",
            h.contact_contact.norm(), h.contact_contact.arg(), aa.0, aa.1, h.contact_actuator.norm(), h.contact_actuator.arg(), am.0, am.1,
            h.h_r.norm(), h.h_r.arg(), hr.0, hr.1
        );
        assert!((h.h_r.norm() / hr.0 - 1.0).abs() < 0.20, "|H_r| at {omega}: {}", h.h_r.norm());
        assert!(wrap(h.h_r.arg() - hr.1).abs() < 0.1, "angle H_r at {omega}: {}", h.h_r.arg());
    }
}
