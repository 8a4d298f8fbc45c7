//! The continuous algebraic Riccati solver: accuracy on random and ill-conditioned problems, and
//! errors (never a wrong X) where no stabilising solution exists.
//!
//! Reference: the residual itself, `A'X + XA - XGX + Q`, relative to the size of its terms
//! (`CareSolution::relative_residual`), recomputed here from the returned X; plus the defining
//! properties of the stabilising solution (symmetric, `A - GX` stable, PSD for LQR data). The
//! 1e-10 bound is the issue's; rounding alone gives about n * eps * cond.

use faer::Mat;
use rotorsim::control::care::min_symmetric_eigenvalue;
use rotorsim::control::random::{random_lqr_problem, Lcg};
use rotorsim::control::{care_residual, solve_care, solve_lqr_care, Quadratic};

fn spectral_abscissa(m: &Mat<f64>) -> f64 {
    m.eigenvalues().unwrap().iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max)
}

fn check_lqr(a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>, label: &str) -> f64 {
    let sol = solve_lqr_care(a, b, q, r).unwrap_or_else(|e| panic!("{label}: {e}"));
    use faer::linalg::solvers::DenseSolveCore;
    let r_inv = r.partial_piv_lu().inverse();
    let quad = Quadratic { b: b.clone(), r_inv: Mat::<f64>::from_fn(r.nrows(), r.ncols(), |i, j| 0.5 * (r_inv[(i, j)] + r_inv[(j, i)])) };
    let g = b * &quad.r_inv * b.transpose();
    let (_, rel) = care_residual(a, &quad, q, &sol.x);
    assert!(rel < 1e-10, "{label}: relative residual {rel:.2e}");
    assert!((rel - sol.relative_residual).abs() <= 1e-3 * rel.max(1e-300) || rel < 1e-15, "{label}: reported residual {:.2e} vs {rel:.2e}", sol.relative_residual);
    let asym = (&sol.x - sol.x.transpose()).norm_l2() / sol.x.norm_l2().max(1e-300);
    assert!(asym < 1e-12, "{label}: X asymmetric {asym:.2e}");
    assert!(spectral_abscissa(&(a - &g * &sol.x)) < 0.0, "{label}: A - GX not stable");
    let min_eig = min_symmetric_eigenvalue(&sol.x).unwrap();
    assert!(min_eig > -1e-10 * sol.x.norm_l2(), "{label}: X not PSD ({min_eig:.2e})");
    rel
}

#[test]
fn random_stabilisable_problems_up_to_order_60() {
    let mut worst = 0.0f64;
    for &n in &[1, 2, 3, 5, 8, 13, 20, 30, 45, 60] {
        for seed in 0..4u64 {
            let (a, b, q, r) = random_lqr_problem(n, 1000 * n as u64 + seed);
            assert!(spectral_abscissa(&a) > 0.0 || n < 8, "n = {n}: the random A should have unstable modes");
            worst = worst.max(check_lqr(&a, &b, &q, &r, &format!("random n = {n}, seed {seed}")));
        }
    }
    eprintln!("worst relative residual over 40 random problems: {worst:.2e}");
}

/// Cheap control: R = 1e-8 (closed-loop poles spread over decades, X small and G huge).
#[test]
fn cheap_control() {
    let (a, b, q, r) = random_lqr_problem(30, 7);
    let r = Mat::<f64>::from_fn(r.nrows(), r.ncols(), |i, j| 1e-8 * r[(i, j)]);
    let rel = check_lqr(&a, &b, &q, &r, "cheap control");
    eprintln!("cheap control R = 1e-8 I, n = 30: relative residual {rel:.2e}");
}

/// States scaled over 8 decades by a diagonal similarity (as physical units do: m, m/s, A).
#[test]
fn badly_scaled_states() {
    let n = 24;
    let (a, b, q, r) = random_lqr_problem(n, 11);
    let s: Vec<f64> = (0..n).map(|i| 10f64.powf(-4.0 + 8.0 * i as f64 / (n - 1) as f64)).collect();
    // x~ = S x:  A~ = S A S^-1, B~ = S B, Q~ = S^-1 Q S^-1
    let a_s = Mat::<f64>::from_fn(n, n, |i, j| s[i] * a[(i, j)] / s[j]);
    let b_s = Mat::<f64>::from_fn(n, b.ncols(), |i, j| s[i] * b[(i, j)]);
    let q_s = Mat::<f64>::from_fn(n, n, |i, j| q[(i, j)] / (s[i] * s[j]));
    let rel = check_lqr(&a_s, &b_s, &q_s, &r, "badly scaled");
    eprintln!("states scaled over 1e-4..1e4, n = 24: relative residual {rel:.2e}");
}

/// A flexible-rotor-like plant: 20 lightly damped modes (zeta = 1e-4) from 10 to 1e4 rad/s, a
/// Hamiltonian with eigenvalues close to the imaginary axis; one force input, one sensor.
#[test]
fn lightly_damped_modes_over_three_decades() {
    let modes = 20;
    let n = 2 * modes;
    let mut rng = Lcg::new(3);
    let mut a = Mat::<f64>::zeros(n, n);
    let mut b = Mat::<f64>::zeros(n, 1);
    let mut c = Mat::<f64>::zeros(1, n);
    for k in 0..modes {
        let w = 10.0 * 1000f64.powf(k as f64 / (modes - 1) as f64);
        a[(2 * k, 2 * k + 1)] = 1.0;
        a[(2 * k + 1, 2 * k)] = -w * w;
        a[(2 * k + 1, 2 * k + 1)] = -2e-4 * w;
        b[(2 * k + 1, 0)] = 1.0 + 0.5 * rng.uniform();
        c[(0, 2 * k)] = w * (1.0 + 0.5 * rng.uniform());
    }
    let q = c.transpose() * &c;
    let rel = check_lqr(&a, &b, &q, &Mat::<f64>::identity(1, 1), "lightly damped");
    eprintln!("20 modes zeta = 1e-4, 10..1e4 rad/s: relative residual {rel:.2e}");
}

/// An indefinite G = B2 B2' - B1 B1'/gamma^2 as in the H-infinity X Riccati
/// `A'X + XA + X (B1 B1'/gamma^2 - B2 B2') X + C1'C1 = 0`.
#[test]
fn indefinite_quadratic_term() {
    let n = 20;
    let mut rng = Lcg::new(99);
    let a = rng.matrix(n, n);
    let b1 = rng.matrix(n, 3);
    let b2 = rng.matrix(n, 4);
    let c1 = rng.matrix(4, n);
    let gamma = 10.0;
    let g = &b2 * b2.transpose() - &(&b1 * b1.transpose()) * (1.0 / (gamma * gamma));
    let g = Mat::<f64>::from_fn(n, n, |i, j| 0.5 * (g[(i, j)] + g[(j, i)]));
    let q = c1.transpose() * &c1;
    let sol = solve_care(&a, &g, &q).unwrap();
    let (_, rel) = care_residual(&a, &Quadratic::full(&g), &q, &sol.x);
    assert!(rel < 1e-10, "relative residual {rel:.2e}");
    assert!(spectral_abscissa(&(&a - &g * &sol.x)) < 0.0);
}

/// An unstable mode the input cannot reach: no stabilising solution.
#[test]
fn unstabilisable_pair_is_an_error() {
    let a = Mat::<f64>::from_fn(2, 2, |i, j| if i == j { [1.0, -1.0][i] } else { 0.0 });
    let b = Mat::<f64>::from_fn(2, 1, |i, _| [0.0, 1.0][i]);
    let q = Mat::<f64>::identity(2, 2);
    let err = solve_lqr_care(&a, &b, &q, &Mat::<f64>::identity(1, 1)).unwrap_err();
    assert!(err.contains("stable subspace") || err.contains("stabilising"), "{err}");
}

/// An undamped oscillator invisible in Q: the Hamiltonian has eigenvalues +-j on the axis.
#[test]
fn imaginary_axis_eigenvalue_is_an_error() {
    let a = Mat::<f64>::from_fn(2, 2, |i, j| [[0.0, 1.0], [-1.0, 0.0]][i][j]);
    let b = Mat::<f64>::from_fn(2, 1, |i, _| [0.0, 1.0][i]);
    let q = Mat::<f64>::zeros(2, 2);
    let err = solve_lqr_care(&a, &b, &q, &Mat::<f64>::identity(1, 1)).unwrap_err();
    assert!(err.contains("imaginary axis"), "{err}");
}

#[test]
fn unsymmetric_data_is_an_error() {
    let a = Mat::<f64>::identity(2, 2);
    let g = Mat::<f64>::from_fn(2, 2, |i, j| if i == 0 && j == 1 { 1.0 } else { 0.0 });
    let err = solve_care(&a, &g, &Mat::<f64>::identity(2, 2)).unwrap_err();
    assert!(err.contains("G is not symmetric"), "{err}");
}
