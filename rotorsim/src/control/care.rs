//! The continuous algebraic Riccati equation `A'X + XA - XGX + Q = 0` (G, Q symmetric, G
//! possibly indefinite as in H-infinity synthesis) and the Lyapunov equation `A'X + XA + W = 0`.
//!
//! Method: the stabilising solution spans the stable invariant subspace `[I; X]` of the
//! Hamiltonian `H = [A, -G; -Q, -A']`. That subspace is found with the matrix sign function
//! (Newton iteration with determinant scaling, Roberts 1971 / Byers 1987), then the solution is
//! refined by Newton's method on the Riccati residual (Kleinman 1968, in correction form), which
//! converges quadratically from the sign-function estimate and brings the residual to rounding
//! level even when the sign function lost digits. Lyapunov equations in the refinement use the
//! same sign iteration.

use super::dense::*;
use faer::linalg::solvers::DenseSolveCore;
use faer::{Mat, Side};

/// The stabilising solution of a CARE with its accuracy.
#[derive(Clone, Debug)]
pub struct CareSolution {
    pub x: Mat<f64>,
    /// `||A'X + XA - XGX + Q||_F / (2 ||A'X||_F + ||XGX||_F + ||Q||_F)`: the residual relative to
    /// the size of the terms that cancel in it.
    pub relative_residual: f64,
    /// Newton correction steps taken after the sign-function estimate.
    pub refinement_steps: usize,
}

/// The quadratic term `G = B R^-1 B'` kept in factored form: `X G X` is formed as
/// `(XB) R^-1 (XB)'`, which does not lose the digits that `X (B R^-1 B') X` loses when `XB` is
/// much smaller than `|X| |B|` (cheap control: the residual floor drops from ~1e-6 to rounding).
#[derive(Clone, Debug)]
pub struct Quadratic {
    pub b: Mat<f64>,
    /// `R^-1`, symmetric, possibly indefinite (H-infinity).
    pub r_inv: Mat<f64>,
}

impl Quadratic {
    /// `G = I G I'` for a quadratic term given as a full symmetric matrix.
    pub fn full(g: &Mat<f64>) -> Self {
        Quadratic { b: eye(g.nrows()), r_inv: sym(g) }
    }
    fn g(&self) -> Mat<f64> {
        sym(&(&self.b * &self.r_inv * &t(&self.b)))
    }
    /// `G X = B (R^-1 (B'X))`
    fn g_times(&self, x: &Mat<f64>) -> Mat<f64> {
        &self.b * &(&self.r_inv * &(&t(&self.b) * x))
    }
    /// `X G X = (XB) R^-1 (XB)'`
    fn xgx(&self, x: &Mat<f64>) -> Mat<f64> {
        let xb = x * &self.b;
        sym(&(&xb * &self.r_inv * &t(&xb)))
    }
}

/// Residual `A'X + XA - XGX + Q` and the relative residual defined on [`CareSolution`].
pub fn care_residual(a: &Mat<f64>, g: &Quadratic, q: &Mat<f64>, x: &Mat<f64>) -> (Mat<f64>, f64) {
    let atx = &t(a) * x;
    let xgx = g.xgx(x);
    let res = &atx + &t(&atx) - &xgx + q;
    let denom = 2.0 * fro(&atx) + fro(&xgx) + fro(q);
    let rel = if denom > 0.0 { fro(&res) / denom } else { 0.0 };
    (sym(&res), rel)
}

/// Matrix sign function by the scaled Newton iteration `Z <- (Z/c + c Z^-1)/2`,
/// `c = |det Z|^(1/n)`. Fails when `Z` becomes singular or the iteration does not settle, which
/// is what eigenvalues on (or numerically at) the imaginary axis do.
pub(crate) fn matrix_sign(m: &Mat<f64>, what: &str) -> Result<Mat<f64>, String> {
    let n = m.nrows();
    let mut z = m.clone();
    let mut scaling = true;
    let mut previous_change = f64::INFINITY;
    for _ in 0..100 {
        let lu = z.partial_piv_lu();
        let u = lu.U();
        let log_det: f64 = (0..n).map(|i| u[(i, i)].abs().ln()).sum();
        if !log_det.is_finite() {
            return Err(format!("{what}: singular sign iterate (an eigenvalue on the imaginary axis, e.g. at zero)"));
        }
        let z_inv = lu.inverse();
        let c = if scaling { (log_det / n as f64).exp() } else { 1.0 };
        let next = Mat::<f64>::from_fn(n, n, |r, k| 0.5 * (z[(r, k)] / c + c * z_inv[(r, k)]));
        if !next.norm_max().is_finite() {
            return Err(format!("{what}: sign iteration overflowed (eigenvalue on the imaginary axis)"));
        }
        let change = (&next - &z).norm_l1_induced() / next.norm_l1_induced();
        z = next;
        if change < 1e-2 {
            scaling = false; // near convergence scaling would slow the quadratic phase
        }
        // Converged, or stalled at the rounding floor in the quadratic phase (Newton refinement of
        // X recovers the digits).
        if change < 1e-10 || (change < 1e-6 && change >= previous_change) {
            return Ok(z);
        }
        previous_change = change;
    }
    Err(format!("{what}: sign iteration did not converge in 100 steps (eigenvalues on or near the imaginary axis)"))
}

/// Solve `A'X + XA + W = 0` for stable `A` (all eigenvalues in the open left half plane).
/// Sign iteration on `[[A, 0], [W, -A']]` written for the blocks: `E <- (E/c + c E^-1)/2`,
/// `W <- (W/c + c E^-T W E^-1)/2`, and `X = W_inf / 2`.
pub fn solve_lyapunov(a: &Mat<f64>, w: &Mat<f64>) -> Result<Mat<f64>, String> {
    // Iterative refinement on the residual: the sign iteration loses digits on strongly
    // non-normal A (e.g. a closed loop with high-gain feedback), and each correction recovers them.
    let mut x = lyapunov_by_sign(a, w)?;
    let lyap_residual = |x: &Mat<f64>| {
        let atx = &t(a) * x;
        sym(&(&atx + &t(&atx) + w))
    };
    let mut res = lyap_residual(&x);
    for _ in 0..4 {
        let before = fro(&res);
        if before <= 1e-15 * (2.0 * fro(&(&t(a) * &x)) + fro(w)) {
            break;
        }
        let candidate = &x + &lyapunov_by_sign(a, &res)?;
        let res_c = lyap_residual(&candidate);
        if !(fro(&res_c) < before) {
            break;
        }
        x = candidate;
        res = res_c;
    }
    Ok(x)
}

fn lyapunov_by_sign(a: &Mat<f64>, w: &Mat<f64>) -> Result<Mat<f64>, String> {
    let n = a.nrows();
    if a.ncols() != n || w.nrows() != n || w.ncols() != n {
        return Err(format!("Lyapunov: A is {}x{}, W is {}x{}", a.nrows(), a.ncols(), w.nrows(), w.ncols()));
    }
    if n == 0 {
        return Ok(zeros(0, 0));
    }
    let mut e = a.clone();
    let mut ww = w.clone();
    let mut scaling = true;
    for _ in 0..100 {
        let lu = e.partial_piv_lu();
        let u = lu.U();
        let log_det: f64 = (0..n).map(|i| u[(i, i)].abs().ln()).sum();
        if !log_det.is_finite() {
            return Err("Lyapunov: A is singular (eigenvalue at zero, not stable)".into());
        }
        let e_inv = lu.inverse();
        let c = if scaling { (log_det / n as f64).exp() } else { 1.0 };
        let e_next = Mat::<f64>::from_fn(n, n, |r, k| 0.5 * (e[(r, k)] / c + c * e_inv[(r, k)]));
        let tw = &t(&e_inv) * &ww * &e_inv;
        ww = Mat::<f64>::from_fn(n, n, |r, k| 0.5 * (ww[(r, k)] / c + c * tw[(r, k)]));
        let change = (&e_next - &e).norm_l1_induced() / e_next.norm_l1_induced();
        e = e_next;
        if change < 1e-2 {
            scaling = false;
        }
        if change < 1e-13 * (n as f64).sqrt() || (&e + &eye(n)).norm_l1_induced() < 1e-13 * (n as f64) {
            break;
        }
    }
    if (&e + &eye(n)).norm_l1_induced() > 1e-6 {
        return Err("Lyapunov: A is not stable (sign(A) != -I)".into());
    }
    Ok(sym(&scale(&ww, 0.5)))
}

/// The stabilising solution of `A'X + XA - XGX + Q = 0`, i.e. the one with `A - GX` stable.
/// `G` and `Q` must be symmetric; neither needs to be definite. Errors (never a wrong X) when the
/// Hamiltonian has eigenvalues on the imaginary axis, when its stable subspace is not the graph of
/// a matrix (`X` would be infinite), when `X` comes out unsymmetric, when `A - GX` is not stable,
/// or when the refined relative residual stays above 1e-9.
pub fn solve_care(a: &Mat<f64>, g: &Mat<f64>, q: &Mat<f64>) -> Result<CareSolution, String> {
    if fro(&(g - &t(g))) > 1e-12 * fro(g).max(f64::MIN_POSITIVE) {
        return Err("CARE: G is not symmetric".into());
    }
    solve_care_factored(a, &Quadratic::full(g), q)
}

/// [`solve_care`] with `G = B R^-1 B'` in factored form (the form of the LQR and H-infinity
/// Riccati equations; more accurate, see [`Quadratic`]).
pub fn solve_care_factored(a: &Mat<f64>, quad: &Quadratic, q: &Mat<f64>) -> Result<CareSolution, String> {
    let n = a.nrows();
    let m = quad.b.ncols();
    if quad.b.nrows() != n || quad.r_inv.nrows() != m || quad.r_inv.ncols() != m {
        return Err(format!("CARE: B is {}x{}, R^-1 is {}x{}, A has order {n}", quad.b.nrows(), m, quad.r_inv.nrows(), quad.r_inv.ncols()));
    }
    if fro(&(&quad.r_inv - &t(&quad.r_inv))) > 1e-12 * fro(&quad.r_inv).max(f64::MIN_POSITIVE) {
        return Err("CARE: R^-1 is not symmetric".into());
    }
    let g = &quad.g();
    for (name, m) in [("A", a), ("G", g), ("Q", q)] {
        if m.nrows() != n || m.ncols() != n {
            return Err(format!("CARE: {name} is {}x{}, expected {n}x{n}", m.nrows(), m.ncols()));
        }
        if !m.norm_max().is_finite() {
            return Err(format!("CARE: {name} has a non-finite entry"));
        }
    }
    for (name, m) in [("G", g), ("Q", q)] {
        if fro(&(m - &t(m))) > 1e-12 * fro(m).max(f64::MIN_POSITIVE) {
            return Err(format!("CARE: {name} is not symmetric"));
        }
    }
    if n == 0 {
        return Ok(CareSolution { x: zeros(0, 0), relative_residual: 0.0, refinement_steps: 0 });
    }
    let (g, q) = (sym(g), sym(q));
    if q.norm_max() == 0.0 && spectral_abscissa(a)? < 0.0 {
        // X = 0 is then the stabilising solution, exactly; the subspace route would return
        // rounding noise whose relative residual is meaningless.
        return Ok(CareSolution { x: zeros(n, n), relative_residual: 0.0, refinement_steps: 0 });
    }
    // Balance the Hamiltonian: X = s Y turns the equation into one with s G and Q / s, equal in
    // norm at s = sqrt(|Q| / |G|); the relative residual is the same for both.
    let s_bal = if fro(&g) > 0.0 && fro(&q) > 0.0 { (fro(&q) / fro(&g)).sqrt() } else { 1.0 };
    let (g_s, q_s) = (scale(&g, s_bal), scale(&q, 1.0 / s_bal));
    let h = blocks(&[&[a, &scale(&g_s, -1.0)], &[&scale(&q_s, -1.0), &scale(&t(a), -1.0)]]);
    let z = matrix_sign(&h, "CARE Hamiltonian")?;
    // Projector onto the stable subspace, (I - sign(H))/2: rank n exactly when no eigenvalue is on
    // the imaginary axis. Its leading left singular vectors are an orthonormal basis [U1; U2].
    let projector = scale(&(&eye(2 * n) - &z), 0.5);
    let svd = projector.svd().map_err(|e| format!("CARE: SVD of the stable projector failed: {e:?}"))?;
    let s = svd.S().column_vector();
    if s[n - 1] < 0.5 || s[n] > 1e-6 * s[0] {
        return Err(format!(
            "CARE: the Hamiltonian has no n-dimensional stable subspace (singular values {:.3e}, {:.3e} around n): \
             eigenvalues on or near the imaginary axis, no stabilising solution",
            s[n - 1], s[n]
        ));
    }
    let basis = svd.U().submatrix(0, 0, 2 * n, n).to_owned();
    let u1 = sub(&basis, 0, n, 0, n);
    let u2 = sub(&basis, n, n, 0, n);
    let u1_min = sigma_min(&u1);
    if !(u1_min > 1e-12) {
        return Err(format!(
            "CARE: the stable subspace is not the graph of a matrix (sigma_min(U1) = {u1_min:.2e}): no finite stabilising solution"
        ));
    }
    // X = U2 U1^-1  <=>  U1' X' = U2'
    let x_t = solve(&t(&u1), &t(&u2));
    let x = t(&x_t);
    let asym = fro(&(&x - &t(&x))) / fro(&x).max(f64::MIN_POSITIVE);
    if asym > 1e-3 {
        return Err(format!("CARE: the solution from the stable subspace is not symmetric (relative asymmetry {asym:.2e})"));
    }
    let mut x = scale(&sym(&x), s_bal);
    let (mut res, mut rel) = care_residual(a, quad, &q, &x);
    let mut steps = 0;
    while rel > 1e-15 && steps < 12 {
        let closed = a - &quad.g_times(&x);
        let delta = match solve_lyapunov(&closed, &res) {
            Ok(d) => d,
            Err(_) => break, // A - GX not stable: caught by the check below
        };
        let candidate = &x + &delta;
        let (res_c, rel_c) = care_residual(a, quad, &q, &candidate);
        if !(rel_c < rel) {
            break;
        }
        steps += 1;
        x = candidate;
        res = res_c;
        rel = rel_c;
    }
    let abscissa = spectral_abscissa(&(a - &quad.g_times(&x)))?;
    if !(abscissa < 0.0) {
        return Err(format!("CARE: A - GX is not stable (spectral abscissa {abscissa:.3e}): X is not the stabilising solution"));
    }
    if !(rel < 1e-9) {
        return Err(format!("CARE: relative residual {rel:.2e} after refinement exceeds 1e-9"));
    }
    Ok(CareSolution { x, relative_residual: rel, refinement_steps: steps })
}

/// The LQR Riccati equation `A'X + XA - X B R^-1 B' X + Q = 0` with `R > 0`, `Q >= 0`; the
/// solution must be positive semidefinite (checked).
pub fn solve_lqr_care(a: &Mat<f64>, b: &Mat<f64>, q: &Mat<f64>, r: &Mat<f64>) -> Result<CareSolution, String> {
    if b.nrows() != a.nrows() || r.nrows() != b.ncols() || r.ncols() != b.ncols() {
        return Err(format!("LQR CARE: B is {}x{}, R is {}x{}", b.nrows(), b.ncols(), r.nrows(), r.ncols()));
    }
    if r.nrows() > 0 {
        r.llt(Side::Lower).map_err(|_| "LQR CARE: R is not positive definite".to_string())?;
    }
    let r_inv = sym(&inv(r, "R")?);
    let sol = solve_care_factored(a, &Quadratic { b: b.clone(), r_inv }, q)?;
    let min_eig = min_symmetric_eigenvalue(&sol.x)?;
    if min_eig < -1e-10 * sigma_max(&sol.x).max(f64::MIN_POSITIVE) {
        return Err(format!("LQR CARE: X is not positive semidefinite (smallest eigenvalue {min_eig:.3e})"));
    }
    Ok(sol)
}

/// Smallest eigenvalue of a symmetric matrix (+inf for an empty one).
pub fn min_symmetric_eigenvalue(x: &Mat<f64>) -> Result<f64, String> {
    if x.nrows() == 0 {
        return Ok(f64::INFINITY);
    }
    let ev = x.self_adjoint_eigenvalues(Side::Lower).map_err(|e| format!("symmetric eigenvalues failed: {e:?}"))?;
    Ok(ev[0])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Scalar CARE 2 a x - g x^2 + q = 0: stabilising root x = (a + sqrt(a^2 + g q)) / g.
    #[test]
    fn scalar_care_matches_the_closed_form() {
        for &(a, g, q) in &[(1.0, 1.0, 1.0), (-3.0, 2.0, 0.5), (1e3, 1e-3, 1e2)] {
            let m = |v: f64| Mat::<f64>::from_fn(1, 1, |_, _| v);
            let sol = solve_care(&m(a), &m(g), &m(q)).unwrap();
            let exact = (a + (a * a + g * q).sqrt()) / g;
            assert!((sol.x[(0, 0)] - exact).abs() < 1e-12 * exact.abs(), "{} vs {exact}", sol.x[(0, 0)]);
        }
    }

    /// Lyapunov of a diagonal A: X_ij = -W_ij / (a_i + a_j).
    #[test]
    fn lyapunov_of_a_diagonal_matrix() {
        let d = [-1.0, -10.0, -0.01];
        let a = Mat::<f64>::from_fn(3, 3, |r, c| if r == c { d[r] } else { 0.0 });
        let w = Mat::<f64>::from_fn(3, 3, |r, c| 1.0 + (r + c) as f64);
        let x = solve_lyapunov(&a, &w).unwrap();
        for r in 0..3 {
            for c in 0..3 {
                let exact = -w[(r, c)] / (d[r] + d[c]);
                assert!((x[(r, c)] - exact).abs() < 1e-11 * exact.abs(), "{r},{c}: {} vs {exact}", x[(r, c)]);
            }
        }
    }
}
