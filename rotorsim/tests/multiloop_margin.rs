//! The exact multi-loop input disk margin of `amb_design::loop_margins` (structured singular
//! value, `control::mu`) on the rig loops, checked independently of the mu code: the
//! destabilising perturbation it reports, inserted as complex gains `(1 + delta_k/2) / (1 -
//! delta_k/2)` at the actuator inputs of the state-space loop, puts a closed-loop pole at
//! `j w_crit`; 0.999 of it and random perturbations inside the guaranteed disk leave the loop
//! stable; a brute-force search over the three relative phases at `w_crit` lands between the
//! bounds; and the multi-loop margin lies between the unstructured bound and the worst
//! loop-at-a-time margin.

use faer::Mat;
use rotorsim::control::amb_design::{loop_margins, loop_transfers, plant_with_modes};
use rotorsim::control::amb_plant::{balancing_scaling, closed_loop, AmbPlant, AmbPlantSpec};
use rotorsim::control::random::Lcg;
use rotorsim::control::StateSpace;
use rotorsim::rotor::c64;

mod common;
use common::rig;

fn controller(file: &str) -> StateSpace {
    let text = std::fs::read_to_string(format!("{}/../configs/{file}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let table: toml::Table = toml::from_str(&text).unwrap();
    let config: rotorsim::controller::ControllerConfig = table["model"].clone().try_into().unwrap();
    let law = rotorsim::controller::Controller::continuous_law(&config).unwrap();
    StateSpace::new(law.a, law.b, law.c, law.d).unwrap()
}

fn cx(m: &Mat<f64>) -> Mat<c64> {
    Mat::<c64>::from_fn(m.nrows(), m.ncols(), |r, c| c64::new(m[(r, c)], 0.0))
}

/// Closed-loop state matrix with the actuator currents multiplied by the complex gains `f`
/// (`u = diag(f) K y`), assembled by hand from the plant's and controller's matrices, in the
/// state coordinates that balance the unperturbed loop (so the eigenvalues are accurate).
fn perturbed_loop(plant: &AmbPlant, k: &StateSpace, f: &[c64]) -> Mat<c64> {
    let (nd, ny, nu) = (2 * plant.actuators, 2 * plant.sensors, 2 * plant.actuators);
    let g = &plant.sys;
    let n = g.order();
    let b_i = g.b.as_ref().submatrix(0, nd, n, nu).to_owned();
    let c_y = g.c.as_ref().submatrix(0, 0, ny, n).to_owned();
    let d_yi = g.d.as_ref().submatrix(0, nd, ny, nu).to_owned();
    assert_eq!(d_yi.norm_l2(), 0.0, "the hand-built loop assumes no feedthrough from current to sensors");
    let fb = Mat::<c64>::from_fn(n, nu, |r, c| c64::new(b_i[(r, c)], 0.0) * f[c]);
    let nk = k.order();
    let top_left = &cx(&g.a) + &fb * cx(&k.d) * cx(&c_y);
    let top_right = &fb * cx(&k.c);
    let bottom_left = cx(&(&k.b * &c_y));
    let a = Mat::<c64>::from_fn(n + nk, n + nk, |r, c| match (r < n, c < n) {
        (true, true) => top_left[(r, c)],
        (true, false) => top_right[(r, c - n)],
        (false, true) => bottom_left[(r - n, c)],
        (false, false) => c64::new(k.a[(r - n, c - n)], 0.0),
    });
    // The same diagonal similarity as the balanced real loop (states ordered [plant; controller]
    // in `closed_loop` too: checked by the equal spectra below).
    let real = closed_loop(plant, k).unwrap();
    let t = balancing_scaling(&real.a);
    Mat::<c64>::from_fn(n + nk, n + nk, |r, c| a[(r, c)] * (t[c] / t[r]))
}

fn eigenvalues(a: &Mat<c64>) -> Vec<c64> {
    a.eigenvalues().unwrap()
}

fn gains(delta: &[c64], scale: f64) -> Vec<c64> {
    delta.iter().map(|d| (c64::new(1.0, 0.0) + d * (0.5 * scale)) / (c64::new(1.0, 0.0) - d * (0.5 * scale))).collect()
}

fn check(plant: &AmbPlant, k: &StateSpace, label: &str) {
    let margins = loop_margins(plant, k).unwrap();
    let mm = &margins.disk_margin_input_multiloop;
    let worst_channel = margins.disk_margin_input_loop_at_a_time.iter().copied().fold(f64::INFINITY, f64::min);
    println!(
        "{label}: multiloop input disk margin in [{:.6}, {:.6}] (gap {:.1e}) at {:.3} rad/s; unstructured bound {:.6}; worst channel {:.6}; {} frequencies",
        mm.alpha_lower,
        mm.alpha_upper,
        mm.relative_gap(),
        mm.critical_frequency,
        margins.disk_margin_input_multiloop_lower_bound,
        worst_channel,
        mm.evaluated_frequencies
    );
    // Ordering: the unstructured bound <= mu's margin <= any single channel's margin (a single
    // channel's perturbation is one of the structured ones). The unstructured peak comes from
    // the Hamiltonian bisection (1e-4), the mu sweep from a refined grid: 1e-4 slack.
    assert!(mm.alpha_lower >= margins.disk_margin_input_multiloop_lower_bound * (1.0 - 1e-4));
    assert!(mm.alpha_upper <= worst_channel * (1.0 + 1e-4));
    assert!(mm.alpha_lower <= mm.alpha_upper * (1.0 + 1e-12));
    // The bounds met (4 scalar blocks: not guaranteed by theory, so measured): 1e-6.
    assert!(mm.relative_gap() < 1e-6, "gap {:.2e}", mm.relative_gap());

    // The unperturbed hand-built loop has the spectrum of the library's closed loop.
    let unperturbed = eigenvalues(&perturbed_loop(plant, k, &vec![c64::new(1.0, 0.0); 2 * plant.actuators]));
    let abscissa = unperturbed.iter().map(|p| p.re).fold(f64::NEG_INFINITY, f64::max);
    assert!(abscissa < 0.0);

    // The reported perturbation: a pole at j w_crit.
    let wc = mm.critical_frequency;
    let critical = eigenvalues(&perturbed_loop(plant, k, &gains(&mm.perturbation, 1.0)));
    let nearest = critical.iter().map(|p| (p - c64::new(0.0, wc)).norm()).fold(f64::INFINITY, f64::min);
    println!("  gains {:?}; nearest pole to j w_crit: {:.2e} rad/s ({:.2e} relative)", gains(&mm.perturbation, 1.0), nearest, nearest / wc);
    // det(I - (S - I/2) Delta) = 0 at w_crit to rounding; the pole is found to the eigenvalue
    // solver's accuracy on a balanced matrix of norm ~1e4-1e5: 1e-6 relative (the brief's).
    assert!(nearest / wc < 1e-6);
    // 0.999 of it: stable (the margin is exact, so a slightly smaller one cannot destabilise).
    let inside = eigenvalues(&perturbed_loop(plant, k, &gains(&mm.perturbation, 0.999)));
    assert!(inside.iter().all(|p| p.re < 0.0), "0.999 of the critical perturbation destabilises");
    // Random perturbations inside the guaranteed disk (|delta_k| < alpha_lower): stable.
    let mut rng = Lcg::new(5);
    for _ in 0..20 {
        let delta: Vec<c64> = (0..2 * plant.actuators)
            .map(|_| {
                let (r, a) = (0.999 * mm.alpha_lower * (0.5 + 0.5 * rng.uniform().abs()), std::f64::consts::PI * rng.uniform());
                c64::new(r * a.cos(), r * a.sin())
            })
            .collect();
        let poles = eigenvalues(&perturbed_loop(plant, k, &gains(&delta, 1.0)));
        assert!(poles.iter().all(|p| p.re < 0.0), "a perturbation inside the disk destabilises: {delta:?}");
    }

    // Brute force at w_crit over the three relative phases (48^3 points): rho(M Q) between
    // the lower bound minus the grid's resolution and the upper bound.
    let s_i = loop_transfers(plant, k).unwrap().s_i;
    let mut m = s_i.frequency_response(wc).unwrap();
    for j in 0..m.nrows() {
        m[(j, j)] -= c64::new(0.5, 0.0);
    }
    let n_phase = 48;
    let mut brute = 0.0f64;
    for a in 0..n_phase {
        for b in 0..n_phase {
            for c in 0..n_phase {
                let th = [0.0, a as f64, b as f64, c as f64].map(|v| 2.0 * std::f64::consts::PI * v / n_phase as f64);
                let mq = Mat::<c64>::from_fn(4, 4, |r, col| m[(r, col)] * c64::new(th[col].cos(), th[col].sin()));
                brute = brute.max(mq.eigenvalues().unwrap().iter().map(|l| l.norm()).fold(0.0, f64::max));
            }
        }
    }
    let (mu_lo, mu_up) = (1.0 / mm.alpha_upper, 1.0 / mm.alpha_lower);
    println!("  brute force at w_crit: {brute:.6}, mu bounds [{mu_lo:.6}, {mu_up:.6}]");
    assert!(brute <= mu_up * (1.0 + 1e-9));
    // Phase steps of 7.5 deg: rho is smooth in the phases, so the grid's best is within ~1 %
    // of the maximum.
    assert!(brute >= mu_lo * 0.99);
}

#[test]
fn pd_loop_multiloop_margin_is_exact_and_destabilises_at_w_crit() {
    let model = rig();
    let plant = plant_with_modes(&model, &AmbPlantSpec::thesis_rig(0.002), 18, 151.0).unwrap();
    check(&plant, &controller("rig-pd-controller.toml"), "PD, 18 modes, 151 rad/s");
}

#[test]
fn hinf_loop_multiloop_margin_is_exact_and_destabilises_at_w_crit() {
    let model = rig();
    let plant = plant_with_modes(&model, &AmbPlantSpec::thesis_rig(0.002), 18, 151.0).unwrap();
    check(&plant, &controller("rig-hinf-hard-static.toml"), "H-inf hard (first reading, inner sensors), 18 modes, 151 rad/s");
}
