//! The structured singular value for one complex scalar per channel (`control::mu`) against
//! closed forms and a brute-force search: diagonal `M` (`mu = max |m_ii|`), rank one `a b^T`
//! (`mu = sum |a_i b_i|`), and 2x2 matrices (`mu = max_theta rho(M diag(1, e^{j theta}))`, where
//! the D-scaled upper bound is exact).

use faer::Mat;
use rotorsim::control::mu::{mu_diagonal, MuBounds};
use rotorsim::control::random::Lcg;
use rotorsim::rotor::c64;

fn random_complex(rng: &mut Lcg, r: usize, c: usize) -> Mat<c64> {
    Mat::<c64>::from_fn(r, c, |_, _| c64::new(rng.uniform(), rng.uniform()))
}

/// `I - M Delta` must be singular for the returned perturbation, and `|delta_k| = 1/lower`.
fn assert_perturbation_is_critical(m: &Mat<c64>, b: &MuBounds) {
    let n = m.nrows();
    let delta = &b.perturbation;
    assert_eq!(delta.len(), n);
    for d in delta {
        // Unit phases divided by an eigenvalue: exact to rounding.
        assert!((d.norm() * b.lower - 1.0).abs() < 1e-12, "|delta| {} against 1/lower {}", d.norm(), 1.0 / b.lower);
    }
    let i_m_delta = Mat::<c64>::from_fn(n, n, |r, c| if r == c { c64::new(1.0, 0.0) } else { c64::new(0.0, 0.0) } - m[(r, c)] * delta[c]);
    let s = i_m_delta.singular_values().unwrap();
    let size = 1.0 + m.singular_values().unwrap()[0] / b.lower;
    // The smallest singular value relative to the size of I and M Delta: 1e-10 allows the
    // eigenvector's rounding on matrices of norm ~1-100.
    assert!(s[n - 1] / size < 1e-10, "I - M Delta not singular: sigma_min {:.2e} against {size:.2e}", s[n - 1]);
}

#[test]
fn diagonal_matrix_mu_is_the_largest_entry() {
    let mut rng = Lcg::new(7);
    for n in 1..=5 {
        let m = Mat::<c64>::from_fn(n, n, |r, c| if r == c { c64::new(3.0 * rng.uniform(), 3.0 * rng.uniform()) } else { c64::new(0.0, 0.0) });
        let exact = (0..n).map(|k| m[(k, k)].norm()).fold(0.0, f64::max);
        let b = mu_diagonal(&m).unwrap();
        println!("n {n}: exact {exact:.12}, bounds [{:.12}, {:.12}]", b.lower, b.upper);
        // Both bounds are evaluated at a matrix whose answer needs no optimisation (D = I and
        // the phase of the largest entry): rounding only.
        assert!((b.upper / exact - 1.0).abs() < 1e-12);
        assert!((b.lower / exact - 1.0).abs() < 1e-12);
        assert_perturbation_is_critical(&m, &b);
    }
}

#[test]
fn rank_one_matrix_mu_is_the_sum_of_products() {
    let mut rng = Lcg::new(11);
    for n in 2..=6 {
        for _ in 0..5 {
            let a = random_complex(&mut rng, n, 1);
            let bv = random_complex(&mut rng, n, 1);
            let m = &a * bv.transpose();
            // rho(Q a b^T) = |sum q_i a_i b_i| <= sum |a_i b_i|, with equality for aligned
            // phases; D = diag(sqrt(|b_i| / |a_i|)) attains it from above.
            let exact: f64 = (0..n).map(|i| (a[(i, 0)] * bv[(i, 0)]).norm()).sum();
            let b = mu_diagonal(&m).unwrap();
            println!("n {n}: exact {exact:.10}, bounds [{:.10}, {:.10}], gap {:.1e}", b.lower, b.upper, b.relative_gap());
            // Lower bound: the alignment step is exact for rank one (one step); upper: the
            // quasi-Newton minimum of a smooth-at-optimum convex function, 1e-7 relative.
            assert!((b.lower / exact - 1.0).abs() < 1e-10, "lower {} exact {exact}", b.lower);
            assert!(b.upper >= exact * (1.0 - 1e-12) && b.upper / exact - 1.0 < 1e-7, "upper {} exact {exact}", b.upper);
            assert_perturbation_is_critical(&m, &b);
        }
    }
}

/// `rho(M diag(1, e^{j theta}))` maximised by a grid of 20000 phases, then a golden-section
/// polish (a common phase of `Q` does not change the spectral radius, so one phase suffices).
fn brute_force_2x2(m: &Mat<c64>) -> f64 {
    let rho = |theta: f64| -> f64 {
        let q = Mat::<c64>::from_fn(2, 2, |r, c| m[(r, c)] * if c == 1 { c64::new(theta.cos(), theta.sin()) } else { c64::new(1.0, 0.0) });
        q.eigenvalues().unwrap().iter().map(|l| l.norm()).fold(0.0, f64::max)
    };
    let n = 20000;
    let step = 2.0 * std::f64::consts::PI / n as f64;
    let (mut best, mut at) = (0.0, 0.0);
    for k in 0..n {
        let v = rho(k as f64 * step);
        if v > best {
            best = v;
            at = k as f64 * step;
        }
    }
    let (mut a, mut b) = (at - step, at + step);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..80 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if rho(c) > rho(d) {
            b = d;
        } else {
            a = c;
        }
        best = best.max(rho(c)).max(rho(d));
    }
    best
}

#[test]
fn two_by_two_upper_bound_equals_the_brute_force_mu() {
    let mut rng = Lcg::new(23);
    let mut worst_gap = 0.0f64;
    for case in 0..40 {
        let mut m = random_complex(&mut rng, 2, 2);
        // Every few cases badly scaled off-diagonals, where D matters most.
        if case % 4 == 0 {
            m[(0, 1)] *= 100.0;
            m[(1, 0)] *= 0.01;
        }
        let exact = brute_force_2x2(&m);
        let b = mu_diagonal(&m).unwrap();
        let sigma = m.singular_values().unwrap()[0];
        worst_gap = worst_gap.max(b.relative_gap());
        println!("case {case}: brute force {exact:.10}, bounds [{:.10}, {:.10}], sigma_max {sigma:.4}", b.lower, b.upper);
        // For <= 3 blocks the D-scaled bound is mu (Doyle 1982). The brute force is exact to
        // its golden-section polish (1e-12); the quasi-Newton minimum of the (possibly
        // nonsmooth at the optimum) upper bound is held to 1e-6 relative.
        assert!((b.upper / exact - 1.0).abs() < 1e-6, "upper {} brute force {exact}", b.upper);
        assert!(b.lower <= exact * (1.0 + 1e-12) && (b.lower / exact - 1.0).abs() < 1e-6, "lower {} brute force {exact}", b.lower);
        assert!(b.upper <= sigma * (1.0 + 1e-12));
        assert_perturbation_is_critical(&m, &b);
    }
    println!("worst relative gap {worst_gap:.2e}");
}

/// The bounds bracket mu on random 4x4 matrices (the size of the rig's loops): every lower
/// bound is certified by its singular `I - M Delta`, and no random unitary-phase spectral
/// radius exceeds the upper bound.
#[test]
fn four_by_four_bounds_bracket_random_phase_samples() {
    let mut rng = Lcg::new(31);
    for case in 0..10 {
        let m = random_complex(&mut rng, 4, 4);
        let b = mu_diagonal(&m).unwrap();
        assert_perturbation_is_critical(&m, &b);
        let mut sampled = 0.0f64;
        for _ in 0..2000 {
            let q: Vec<c64> = (0..4).map(|_| {
                let a = std::f64::consts::PI * rng.uniform();
                c64::new(a.cos(), a.sin())
            }).collect();
            let mq = Mat::<c64>::from_fn(4, 4, |r, c| m[(r, c)] * q[c]);
            sampled = sampled.max(mq.eigenvalues().unwrap().iter().map(|l| l.norm()).fold(0.0, f64::max));
        }
        println!("case {case}: bounds [{:.8}, {:.8}] gap {:.1e}; best of 2000 random phases {sampled:.8}", b.lower, b.upper, b.relative_gap());
        assert!(sampled <= b.upper * (1.0 + 1e-12));
        // The local search must at least match random sampling.
        assert!(b.lower >= sampled * (1.0 - 1e-9));
        // D M D^-1 with the reported D has the reported norm.
        let d = &b.scaling;
        let scaled = Mat::<c64>::from_fn(4, 4, |r, c| m[(r, c)] * (d[r] / d[c]));
        assert!((scaled.singular_values().unwrap()[0] / b.upper - 1.0).abs() < 1e-12 || b.lower > scaled.singular_values().unwrap()[0]);
    }
}
