//! Auxiliary bearing contact (rotorsim::contact, thesis 2.2.4) against independent references:
//! a bisection of the explicit form of (2.17), the onset behaviour, the friction direction
//! from the slip kinematics, and coefficients of restitution measured by integrating impacts.

use rotorsim::contact::{
    hysteretic_damping_for_restitution, linear_dashpot_restitution, viscous_damping_for_restitution, Contact, ContactParameters,
    KeoghCole, RadialLaw, STEEL_E, STEEL_NU,
};
use std::f64::consts::PI;

const L_AJ: f64 = 0.02;

/// (2.17) in its explicit direction, written from the raw parameters (not the library's
/// constants): penetration at radial force `f`.
fn penetration_2_17(f: f64, s_c: f64) -> f64 {
    let nu2 = 1.0 - STEEL_NU * STEEL_NU;
    2.0 * f * nu2 / (PI * STEEL_E * L_AJ) * ((2.0 * PI * STEEL_E * s_c * L_AJ / (f * nu2)).ln() - 1.0)
}

/// Reference solution of (2.17): bisection on `ln F` over the monotone branch `(0, A/e^2]`
/// until the interval stops shrinking (every f64 in between tried), so its error is the
/// rounding of `penetration_2_17` mapped through the conditioning of the problem.
fn reference_force(u: f64, s_c: f64) -> f64 {
    let nu2 = 1.0 - STEEL_NU * STEEL_NU;
    let peak = 2.0 * PI * STEEL_E * s_c * L_AJ / nu2 * (-2.0f64).exp();
    let (mut lo, mut hi) = (f64::MIN_POSITIVE.ln(), peak.ln());
    loop {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            return mid.exp();
        }
        if penetration_2_17(mid.exp(), s_c) < u {
            lo = mid;
        } else {
            hi = mid;
        }
    }
}

fn keogh_cole(clearance: f64) -> KeoghCole {
    KeoghCole::new(STEEL_E, STEEL_NU, L_AJ, clearance)
}

/// Newton solution over the whole valid range, penetrations from 1e-15 m to 0.9999 of the
/// limit 4 s_c/e^2 (~0.45 mm), against the bisection. Both solve the same equation to rounding;
/// the relative condition number of F(u) is kappa = (u/F) dF/du = (L-1)/(L-2) with L = ln(A/F)
/// (1.03 at small loads, ~1e2 at 0.9999 of the limit), and each evaluates (2.17) to a few ulps,
/// so the bound is 64 eps kappa: 1.4e-14 kappa.
#[test]
fn keogh_cole_newton_matches_a_bisection_reference_over_the_whole_range() {
    for s_c in [0.8e-3, 0.825e-3] {
        let law = keogh_cole(s_c);
        let limit = law.penetration_limit();
        assert!((limit / s_c - 4.0 * (-2.0f64).exp()).abs() < 1e-15);
        let mut worst = 0.0f64;
        let mut penetrations: Vec<f64> = (0..=150).map(|k| 1e-15 * (limit * 0.9999 / 1e-15).powf(k as f64 / 150.0)).collect();
        penetrations.extend((1..100).map(|k| limit * (0.99 + 1e-4 * k as f64)));
        for u in penetrations {
            let f = law.force(u);
            let reference = reference_force(u, s_c);
            let l = (law.force_scale / reference).ln();
            let kappa = (l - 1.0) / (l - 2.0);
            let error = (f - reference).abs() / reference;
            assert!(error <= 64.0 * f64::EPSILON * kappa, "u = {u:e}: F = {f:e}, reference {reference:e}, rel. error {error:e}, kappa {kappa}");
            // Backward error: the solution reproduces the penetration.
            let residual = (penetration_2_17(f, s_c) - u).abs() / u;
            assert!(residual <= 64.0 * f64::EPSILON, "u = {u:e}: residual {residual:e}");
            worst = worst.max(error / kappa);
        }
        println!("s_c = {s_c}: worst |F - F_ref| / (F_ref kappa) = {worst:e}");
    }
}

/// Orders of magnitude of the rig's bearing under (2.17), for docs/CONTACT.md: force and
/// stiffness at 1, 10, 50 um.
#[test]
fn keogh_cole_forces_are_physically_plausible() {
    let law = keogh_cole(0.825e-3);
    for (u, f_min, f_max) in [(1e-6, 5e2, 5e3), (10e-6, 5e3, 5e4), (50e-6, 3e4, 3e5)] {
        let f = law.force(u);
        println!("u = {u:e} m: F = {f:.1} N, dF/du = {:e} N/m", law.stiffness(u));
        assert!(f > f_min && f < f_max, "u = {u}: F = {f}");
    }
    // Stiffness is the derivative of the force (central difference, relative step 1e-6).
    for u in [1e-7, 1e-6, 1e-5, 1e-4] {
        let numeric = (law.force(u * (1.0 + 1e-6)) - law.force(u * (1.0 - 1e-6))) / (2e-6 * u);
        assert!((law.stiffness(u) / numeric - 1.0).abs() < 1e-6, "u = {u}");
    }
}

#[test]
fn radial_force_is_continuous_at_onset_and_at_the_law_limit() {
    for params in [ContactParameters::rig_nde(), ContactParameters::disk()] {
        let s_c = params.clearance;
        let contact = Contact::new(params).unwrap();
        let at = |delta: f64| contact.force([delta, 0.0], [0.0, 0.0], 0.0).unwrap();
        let touching = at(s_c);
        assert!(!touching.in_contact && touching.radial == 0.0 && touching.on_rotor == [0.0, 0.0]);
        // Just above onset: force -> 0 faster than linearly (zero stiffness at onset).
        let tiny = at(s_c + 1e-13);
        assert!(tiny.in_contact && tiny.radial > 0.0 && tiny.radial < 1e-2, "{tiny:?}");
        let small = at(s_c + 1e-9);
        assert!(tiny.radial / 1e-13 < small.radial / 1e-9, "secant stiffness grows from zero");
        // Monotone over the sweep.
        let mut last = 0.0;
        for k in 1..=1000 {
            let f = at(s_c + 1e-7 * k as f64).radial;
            assert!(f > last, "monotone at step {k}");
            last = f;
        }
    }
    let law = keogh_cole(0.825e-3);
    let limit = law.penetration_limit();
    let (below, above) = (law.force(limit * (1.0 - 1e-12)), law.force(limit * (1.0 + 1e-12)));
    assert!((above - below).abs() < 1e-5 * below, "jump at the law limit: {below} -> {above}");
}

/// The rotor is pushed back along the normal, friction opposes the slip of the journal surface
/// over the ring, and the conversion from (2.21) (force on the bearing) is a single minus sign.
#[test]
fn friction_opposes_slip_in_forward_and_backward_whirl() {
    let params = ContactParameters::disk();
    let (s_c, r_s, mu) = (params.clearance, params.journal_radius, params.mu);
    let contact = Contact::new(params).unwrap();
    let theta: f64 = 0.7;
    let n = [theta.cos(), theta.sin()];
    let t = [-theta.sin(), theta.cos()];
    let r = [(s_c + 20e-6) * n[0], (s_c + 20e-6) * n[1]];
    let dot = |a: [f64; 2], b: [f64; 2]| a[0] * b[0] + a[1] * b[1];
    // (Omega, tangential orbit speed): forward whirl with spin, backward whirl overcoming the
    // spin, and backward spin.
    for (omega, whirl, slip_sign) in [(180.0, 0.1, 1.0), (180.0, -5.0, -1.0), (-180.0, 0.0, -1.0), (0.0, 0.2, 1.0)] {
        let v = [whirl * t[0], whirl * t[1]];
        let f = contact.force(r, v, omega).unwrap();
        let slip = r_s * omega + whirl;
        assert!((f.slip_velocity - slip).abs() < 1e-12, "(2.19): {} vs {slip}", f.slip_velocity);
        assert_eq!(f.slip_velocity.signum(), slip_sign);
        assert!((f.angle - theta).abs() < 1e-12);
        let normal = dot(f.on_rotor, n);
        let tangential = dot(f.on_rotor, t);
        assert!((normal + f.radial).abs() < 1e-9 * f.radial, "normal part pushes the rotor back to the centre");
        assert_eq!(tangential.signum(), -slip_sign, "friction on the rotor opposes the slip (Omega {omega}, whirl {whirl})");
        let coulomb = mu * f.radial * (slip / 0.01).tanh();
        assert!((tangential + coulomb).abs() < 1e-9 * f.radial, "magnitude mu F_cr tanh(v_rel/v_eps)");
    }
    // Regularisation: no slip, no friction.
    let f = contact.force(r, [0.0, 0.0], 0.0).unwrap();
    assert_eq!(f.friction, 0.0);
}

#[test]
fn eccentric_bearing_centre_shifts_the_contact() {
    let mut params = ContactParameters::rig_nde();
    params.centre = [-0.3e-3, 0.2e-3];
    let contact = Contact::new(params.clone()).unwrap();
    let centred = Contact::new(ContactParameters::rig_nde()).unwrap();
    // Journal at the housing datum: 0.36 mm from the ring centre, free.
    assert!(!contact.force([0.0, 0.0], [0.0, 0.0], 0.0).unwrap().in_contact);
    // The same relative position gives the same force.
    let d = [0.6e-3, 0.6e-3];
    let a = contact.force([d[0] + params.centre[0], d[1] + params.centre[1]], [0.01, -0.02], 100.0).unwrap();
    let b = centred.force(d, [0.01, -0.02], 100.0).unwrap();
    assert!(a.in_contact);
    for k in 0..2 {
        assert!((a.on_rotor[k] - b.on_rotor[k]).abs() <= 1e-9 * b.radial);
    }
}

/// Restitution measured by integrating a radial impact of a single-DOF mass with RK4, step
/// 1/200000 of the contact time, started at onset with speed v0 and stopped when the contact
/// force vanishes. Returns the rebound speed / v0.
fn measured_restitution(contact: &Contact, mass: f64, v0: f64, contact_time: f64) -> f64 {
    let s_c = contact.parameters().clearance;
    let h = contact_time / 200_000.0;
    let accel = |u: f64, du: f64| contact.force([s_c + u, 0.0], [du, 0.0], 0.0).unwrap().on_rotor[0] / mass;
    let (mut u, mut du) = (0.0, v0);
    let mut touched = false;
    for _ in 0..2_000_000 {
        let (k1u, k1v) = (du, accel(u, du));
        let (k2u, k2v) = (du + 0.5 * h * k1v, accel(u + 0.5 * h * k1u, du + 0.5 * h * k1v));
        let (k3u, k3v) = (du + 0.5 * h * k2v, accel(u + 0.5 * h * k2u, du + 0.5 * h * k2v));
        let (k4u, k4v) = (du + h * k3v, accel(u + h * k3u, du + h * k3v));
        u += h / 6.0 * (k1u + 2.0 * k2u + 2.0 * k3u + k4u);
        du += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        let force = contact.force([s_c + u, 0.0], [du, 0.0], 0.0).unwrap().radial;
        touched |= force > 0.0;
        if touched && du < 0.0 && force == 0.0 {
            return -du / v0;
        }
    }
    panic!("no rebound");
}

/// Linear penalty with the viscous damping designed for beta: the exact (clamped
/// spring-dashpot) restitution is speed independent. Tolerance 1e-6: RK4 at 2e5 steps per
/// contact is accurate to ~1e-12, the kink of the clamp within the last step adds
/// O((omega h)^2) ~ 1e-9.
#[test]
fn viscous_linear_penalty_rebounds_with_the_designed_restitution() {
    let (mass, stiffness) = (50.0, 1e8);
    for beta in [0.98, 0.8, 0.5] {
        let mut params = ContactParameters::disk();
        params.law = RadialLaw::Linear { stiffness };
        params.alpha_c = 0.0;
        params.d_c = viscous_damping_for_restitution(beta, stiffness, mass);
        let zeta = params.d_c / (2.0 * (stiffness * mass).sqrt());
        assert!((linear_dashpot_restitution(zeta) - beta).abs() < 1e-12);
        let contact = Contact::new(params).unwrap();
        let contact_time = PI * (mass / stiffness).sqrt();
        for v0 in [0.01, 0.3] {
            let e = measured_restitution(&contact, mass, v0, contact_time);
            assert!((e - beta).abs() < 1e-6, "beta {beta}, v0 {v0}: measured {e}");
        }
        // The clamp matters: the textbook exp(-zeta pi / sqrt(1 - zeta^2)) is off by more than
        // a thousand times the tolerance, so the measurement tells the two formulas apart.
        let textbook = (-zeta * PI / (1.0 - zeta * zeta).sqrt()).exp();
        println!("beta {beta}: zeta {zeta:.6}, textbook formula would give {textbook:.6}");
        if beta < 0.9 {
            assert!((textbook - beta).abs() > 1e-3);
        }
    }
}

/// Hysteretic damping designed for beta by the exact separated energy relation: the measured
/// restitution equals beta for the Hunt-Crossley law (n = 3/2, 1) and the Keogh-Cole law, at
/// the design speed and (the relation depends on alpha v0 only) at other masses. Tolerance 1e-6
/// as for the viscous case (RK4 at 2e5 steps per contact). The first-order Hunt-Crossley value
/// 3 (1 - beta) / (2 v0) misses beta by ~(1 - beta)^2, which the test resolves.
#[test]
fn hysteretic_damping_rebounds_with_the_designed_restitution() {
    let v0 = 0.1;
    let laws = [
        ("Hunt-Crossley n = 1.5", RadialLaw::HuntCrossley { stiffness: 1e10, exponent: 1.5 }),
        ("Hunt-Crossley n = 1", RadialLaw::HuntCrossley { stiffness: 1e8, exponent: 1.0 }),
        ("Keogh-Cole", RadialLaw::KeoghCole { e_modulus: STEEL_E, poisson: STEEL_NU, length: L_AJ }),
    ];
    for (name, law) in laws {
        for (beta, mass) in [(0.98, 50.0), (0.98, 5.0), (0.9, 50.0), (0.6, 50.0)] {
            let mut params = ContactParameters::disk();
            params.law = law;
            params.alpha_c = hysteretic_damping_for_restitution(beta, v0);
            let contact = Contact::new(params).unwrap();
            // Contact time from the undamped impact's peak penetration and secant stiffness.
            let contact_time = {
                let mut u_max = 1e-9;
                while 0.5 * mass * v0 * v0 > energy(&contact, u_max) {
                    u_max *= 1.01;
                }
                PI * (mass * u_max / contact.elastic_force(u_max)).sqrt()
            };
            let e = measured_restitution(&contact, mass, v0, contact_time);
            println!("{name}: beta {beta}, m {mass} kg, alpha_c v0 = {:.6}, measured {e:.9}", contact.parameters().alpha_c * v0);
            assert!((e - beta).abs() < 1e-6, "{name}, beta {beta}, m {mass}: measured {e}");
            if beta == 0.98 {
                let first_order = 1.0 - 2.0 / 3.0 * 1.5 * (1.0 - beta);
                assert!((first_order - beta).abs() < 1e-12 && (contact.parameters().alpha_c * v0 - 0.03).abs() > 1e-4);
            }
        }
    }
}

/// Elastic energy stored at penetration u (trapezoidal rule, 2000 panels).
fn energy(contact: &Contact, u: f64) -> f64 {
    let n = 2000;
    (0..n).map(|k| 0.5 * (contact.elastic_force(u * k as f64 / n as f64) + contact.elastic_force(u * (k + 1) as f64 / n as f64)) * u / n as f64).sum()
}

#[test]
fn invalid_parameters_are_rejected_naming_the_field_and_value() {
    let base = ContactParameters::rig_nde();
    let cases: Vec<(ContactParameters, &str, &str)> = vec![
        (ContactParameters { clearance: -1e-3, ..base.clone() }, "clearance", "-0.001"),
        (ContactParameters { clearance: f64::NAN, ..base.clone() }, "clearance", "NaN"),
        (ContactParameters { journal_radius: 0.0, ..base.clone() }, "R_s", "= 0"),
        (ContactParameters { mu: -0.1, ..base.clone() }, "mu", "-0.1"),
        (ContactParameters { v_eps: 0.0, ..base.clone() }, "v_eps", "= 0"),
        (ContactParameters { alpha_c: -1.0, ..base.clone() }, "alpha_c", "-1"),
        (ContactParameters { d_c: f64::INFINITY, ..base.clone() }, "d_c", "inf"),
        (ContactParameters { centre: [f64::NAN, 0.0], ..base.clone() }, "rz_AJ", "NaN"),
        (ContactParameters { law: RadialLaw::KeoghCole { e_modulus: -2e11, poisson: 0.3, length: 0.02 }, ..base.clone() }, "E", "-200000000000"),
        (ContactParameters { law: RadialLaw::KeoghCole { e_modulus: 2e11, poisson: 0.5, length: 0.02 }, ..base.clone() }, "nu", "0.5"),
        (ContactParameters { law: RadialLaw::KeoghCole { e_modulus: 2e11, poisson: 0.3, length: 0.0 }, ..base.clone() }, "l_AJ", "= 0"),
        (ContactParameters { law: RadialLaw::Linear { stiffness: -5.0 }, ..base.clone() }, "k_c", "-5"),
        (ContactParameters { law: RadialLaw::HuntCrossley { stiffness: 1e9, exponent: 0.5 }, ..base.clone() }, "n_c", "0.5"),
    ];
    for (params, field, value) in cases {
        let err = Contact::new(params).unwrap_err().to_string();
        assert!(err.contains(field) && err.contains(value), "expected '{field}' and '{value}' in: {err}");
    }
    let contact = Contact::new(base).unwrap();
    let err = contact.force([f64::NAN, 0.0], [0.0, 0.0], 0.0).unwrap_err().to_string();
    assert!(err.contains("NaN"), "{err}");
    assert!(contact.force([0.0, 0.0], [0.0, 0.0], f64::INFINITY).is_err());
}

/// Figures for the communication-step requirement of docs/CONTACT.md. Explicit coupling of a
/// contact stiffness k_c to a rotor is stable only for h < 2 / omega_c, omega_c = sqrt(k_c /
/// m_eff), with m_eff the apparent mass at the contact DOF: 1 / sum_i phi_i^2 over the
/// mass-normalised modes the rotor model keeps (the rig FMU keeps 20), never less than the
/// full model's 1 / (M^-1)_jj (truncation removes positive terms) and, for this flexible end,
/// far below the 100 kg rotor. The disk system is a point mass, m = 50 kg.
#[test]
fn communication_step_figures() {
    use rotorsim::rotor::modal::ModalSolver;
    use rotorsim::rotor::{RotorConfig, RotorModel};
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/rig.toml");
    let model = RotorModel::assemble(&RotorConfig::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap()).unwrap();
    let dof = model.station("nde").unwrap().rz;
    let solver = ModalSolver::new(&model).unwrap();
    let phi = solver.basis();
    let apparent_mass = |modes: usize| 1.0 / (0..modes).map(|i| phi[(dof, i)] * phi[(dof, i)]).sum::<f64>();
    let (m_reduced, m_full) = (apparent_mass(20), apparent_mass(phi.ncols()));
    println!("rig node 15: apparent mass {m_reduced:.2} kg with 20 modes, {m_full:.2} kg with all {} DOF", phi.ncols());
    assert!(m_full > 0.0 && m_full <= m_reduced && m_reduced < model.total_mass);

    for (name, params, mass) in [("rig NDE", ContactParameters::rig_nde(), m_reduced), ("disk", ContactParameters::disk(), 50.0)] {
        let contact = Contact::new(params).unwrap();
        for u in [1e-6, 10e-6, 50e-6] {
            let k = contact.stiffness(u);
            let h_limit = 2.0 / (k / mass).sqrt();
            println!("{name}: u = {u:e} m, F = {:.0} N, k_c = {k:.3e} N/m, 2/sqrt(k_c/m) = {h_limit:.3e} s", contact.elastic_force(u));
            assert!(h_limit > 1e-5 && h_limit < 1e-3);
        }
    }
}

/// What an FMI master does with this algebraic contact FMU: a zero-order-hold (Jacobi)
/// coupling, the force computed from the position at t_k and held over [t_k, t_k + h] while the
/// rotor (here a rigid mass, integrated exactly under the constant force) advances. For a linear
/// contact of frequency omega = sqrt(k/m) the step map has determinant 1 + (h omega)^2 / 2, so
/// amplitudes grow by ~(1 + s^2/4) per step, s = h omega, over the ~pi/s steps of one contact:
/// the rebound speed comes out multiplied by exp(pi s / 4) (energy injected). Checked for an
/// undamped linear penalty: ln(e) / (pi s / 4) -> 1, the deviation O(s) (entry and exit fall
/// between communication points), bounded by s. Then the consequence for docs/CONTACT.md: with
/// beta = 0.98 designed into the law, the co-simulated restitution at h = 1e-5 s exceeds 1.
#[test]
fn zero_order_hold_coupling_multiplies_the_rebound_speed_by_exp_pi_h_omega_over_4() {
    let (mass, stiffness, v0): (f64, f64, f64) = (50.0, 1.25e9, 0.1);
    let omega = (stiffness / mass).sqrt();
    let co_simulated_restitution = |contact: &Contact, h: f64, entry_phase: f64| {
        let s_c = contact.parameters().clearance;
        let (mut u, mut du) = (-entry_phase * h * v0, v0);
        let mut touched = false;
        for _ in 0..10_000_000 {
            let force = contact.force([s_c + u, 0.0], [du, 0.0], 0.0).unwrap().on_rotor[0];
            u += h * du + 0.5 * h * h * force / mass;
            du += h * force / mass;
            touched |= u > 0.0;
            if touched && u <= 0.0 && du < 0.0 {
                return -du / v0;
            }
        }
        panic!("no rebound");
    };
    let mut undamped = ContactParameters::disk();
    undamped.law = RadialLaw::Linear { stiffness };
    undamped.alpha_c = 0.0;
    let undamped = Contact::new(undamped).unwrap();
    for s in [0.003, 0.01, 0.03, 0.1] {
        for phase in [0.0, 0.25, 0.5, 0.75] {
            let e = co_simulated_restitution(&undamped, s / omega, phase);
            let ratio = e.ln() / (PI * s / 4.0);
            assert!((ratio - 1.0).abs() <= s, "s = {s}, entry phase {phase}: e = {e}, ln(e) / (pi s/4) = {ratio}");
        }
    }
    let mut damped = ContactParameters::disk();
    damped.law = RadialLaw::Linear { stiffness };
    let damped = Contact::new(damped).unwrap();
    let exact = measured_restitution(&damped, mass, v0, PI / omega);
    let at_default_step = co_simulated_restitution(&damped, 1e-5, 0.0);
    println!("disk, k = {stiffness:e} N/m, omega = {omega:.0} rad/s: restitution {exact:.6} exact, {at_default_step:.6} co-simulated at h = 1e-5 s");
    assert!((exact - 0.98).abs() < 1e-6);
    assert!(at_default_step > 1.0, "energy injected by the coupling outweighs the 2 % loss");
    // h = 4 (1 - beta) / (pi omega) / 100: the injected factor is 1 + (1 - beta)/100.
    let fine = co_simulated_restitution(&damped, 4.0 * 0.02 / (PI * omega) / 100.0, 0.0);
    assert!((fine / exact - (1.0 + 0.02 / 100.0)).abs() < 1e-4, "{fine}");
}
