//! Common quadratic Lyapunov functions of a polytope of closed loops `x' = A(l) x`,
//! `A(l) = sum_i l_i A_i`: `P = P' > 0` with `A_i'P + P A_i + 2 alpha P < 0` at every vertex
//! proves `|x(t)| <= sqrt(cond P) e^{-alpha t} |x(0)|` for every variation of `l(t)` in the
//! simplex, however fast (thesis 3.49; Apkarian, Gahinet and Becker 1995, the quadratic
//! stability of the polytope). Frozen stability of every `A(l)` is necessary, not sufficient.
//!
//! # How it is solved
//! The rig's closed loops span time constants from the rigid-body modes to the weight poles, and
//! Clarabel failed on LMIs posed in their state coordinates (docs/CONTROL.md). So the SDP is posed
//! in the coordinates where a candidate `P0 = L L'` (by default the Lyapunov solution of the centre
//! loop, `A_c'P0 + P0 A_c = -I`) is the identity, `A~_i = L'A_i L^-T`, with the time scaled by
//! `w = max |A~_i|`: `A^_i = A~_i / w` has norm 1. There, with `s = alpha / w`,
//!
//! ```text
//! maximise t   subject to   -((A^_i + s I)'Q + Q (A^_i + s I)) - t I >= 0  (every vertex),
//!                           I <= Q <= kappa I,
//! ```
//!
//! and `t > 0` means a common `P = L Q L'` for the decay rate `alpha`. Every answer is then
//! checked without the solver, in the original coordinates ([`lyapunov_check`]): `P` factored
//! afresh, the largest eigenvalue of `A_i'P + P A_i + 2 alpha P` in the coordinates where `P = I`
//! negative beyond its rounding bound.
//!
//! # A certificate of nonexistence
//! A common `P` for `A_1` also serves `A_1^-1` (`A^-T (A'P + PA) A^-1 = P A^-1 + A^-T P`), so
//! every `A_0 + g A_1^-1`, `g > 0`, must be stable; `det(A_0 + g A_1^-1) = det(A_0 A_1 + g I) /
//! det(A_1)` vanishes when `-g` is an eigenvalue of `A_0 A_1`, and the path from `g = 0` (stable
//! `A_0`) then crosses an eigenvalue through 0: a real negative eigenvalue of `A_0 A_1` means no
//! common quadratic Lyapunov function exists (Shorten and Narendra's necessary condition).
//! [`negative_real_product_eigenvalues`] lists them.

use crate::sdp::{Sdp, SdpSolution, SparseSymmetric};
use faer::Mat;
use rotorsim::control::dense::*;
use rotorsim::control::solve_lyapunov;

#[derive(Clone, Copy, Debug)]
pub struct CommonLyapunovOptions {
    /// `Q <= kappa I` in the SDP coordinates: bounds the condition of `Q` (and the SDP).
    pub kappa: f64,
    /// Bisection steps on the decay rate after the first feasible solve (0: stability only).
    pub decay_steps: usize,
    pub verbose: bool,
}

impl Default for CommonLyapunovOptions {
    fn default() -> Self {
        CommonLyapunovOptions { kappa: 1e4, decay_steps: 6, verbose: false }
    }
}

/// The largest eigenvalue of `A'P + PA + 2 alpha P` in the coordinates where `P = I`
/// (`P = M M'`, `A~ = M'A M^-T`: the matrix `A~ + A~' + 2 alpha I`, a congruence of the
/// original, so the sign is the same, and its eigenvalues are decay rates [1/s]).
#[derive(Clone, Copy, Debug)]
pub struct LyapunovCheck {
    pub largest: f64,
    /// `n eps 2 |A~| cond(M)`, the rounding of forming `A~` (as `hinf_lpv::bounded_real_check`).
    pub rounding: f64,
}

impl LyapunovCheck {
    pub fn certified(&self) -> bool {
        self.largest < -self.rounding
    }
}

/// [`LyapunovCheck`] of `a` with `p` at decay rate `alpha`; `largest = +inf` when `p` is not
/// positive definite (Cholesky fails).
pub fn lyapunov_check(a: &Mat<f64>, p: &Mat<f64>, alpha: f64) -> Result<LyapunovCheck, String> {
    let n = a.nrows();
    let Ok(llt) = sym(p).llt(faer::Side::Lower) else {
        return Ok(LyapunovCheck { largest: f64::INFINITY, rounding: 0.0 });
    };
    let m = llt.L().to_owned();
    let m_inv = inv(&m, "the Cholesky factor of P")?;
    let at = &(&t(&m) * a) * &t(&m_inv);
    let mut s = &at + &t(&at);
    for i in 0..n {
        s[(i, i)] += 2.0 * alpha;
    }
    let ev = sym(&s).self_adjoint_eigenvalues(faer::Side::Lower).map_err(|e| format!("eigenvalues of the Lyapunov inequality failed: {e:?}"))?;
    let largest = *ev.last().unwrap_or(&f64::NEG_INFINITY);
    let rounding = n as f64 * f64::EPSILON * 2.0 * sigma_max(&at) * sigma_max(&m) * sigma_max(&m_inv);
    Ok(LyapunovCheck { largest, rounding })
}

/// A certified common Lyapunov matrix.
#[derive(Clone, Debug)]
pub struct CommonLyapunov {
    /// In the closed loops' own state coordinates.
    pub p: Mat<f64>,
    /// The decay rate `alpha` [1/s] the checks certify.
    pub decay_rate: f64,
    /// One check per vertex at `decay_rate`.
    pub checks: Vec<LyapunovCheck>,
    /// The time scale `w` [rad/s] of the SDP coordinates and the condition of `L` there.
    pub time_scale: f64,
    pub candidate_condition: f64,
    /// Every SDP solved: `(alpha tried, t, solution)`.
    pub solves: Vec<(f64, f64, SdpSolution)>,
}

/// The real negative eigenvalues of `A_0 A_1` (relative imaginary part below `1e-9`): each one
/// excludes a common quadratic Lyapunov function (module documentation).
pub fn negative_real_product_eigenvalues(a0: &Mat<f64>, a1: &Mat<f64>) -> Result<Vec<f64>, String> {
    let ev = (a0 * a1).eigenvalues().map_err(|e| format!("eigenvalues of A0 A1 failed: {e:?}"))?;
    Ok(ev.iter().filter(|z| z.re < 0.0 && z.im.abs() <= 1e-9 * z.norm()).map(|z| z.re).collect())
}

/// The coefficient of `Q_ij` in `-(A'Q + QA)`, as upper-triangle entries: `-(A'E + EA)` with
/// `E = e_i e_j' + e_j e_i'` (`e_i e_i'` on the diagonal). `X = A'E` has column `j` equal to
/// row `i` of `A` (and column `i` equal to row `j`); `X + X'` adds `X_rc` to the pair `{r, c}`
/// once, twice on the diagonal.
fn lyapunov_term(a: &Mat<f64>, i: usize, j: usize) -> SparseSymmetric {
    let n = a.nrows();
    let mut out = Vec::with_capacity(4 * n);
    let mut column = |col: usize, row_of_a: usize| {
        for r in 0..n {
            let x = a[(row_of_a, r)];
            if x != 0.0 {
                let (lo, hi) = if r <= col { (r, col) } else { (col, r) };
                out.push((lo, hi, if r == col { -2.0 * x } else { -x }));
            }
        }
    };
    column(j, i);
    if i != j {
        column(i, j);
    }
    out
}

/// One SDP (module documentation) in the prepared coordinates: `(t, Q, solution)`.
fn solve_shifted(a_hat: &[Mat<f64>], shift: f64, options: &CommonLyapunovOptions) -> Result<(f64, Mat<f64>, SdpSolution), String> {
    let n = a_hat[0].nrows();
    let mut sdp = Sdp::default();
    let q = sdp.add_symmetric(n);
    let t_var = sdp.add_variables(1);
    sdp.set_cost(t_var, -1.0);
    for a in a_hat {
        let mut shifted = a.clone();
        for k in 0..n {
            shifted[(k, k)] += shift;
        }
        let mut terms: Vec<(usize, SparseSymmetric)> = q.entries().map(|(i, j)| (q.index(i, j), lyapunov_term(&shifted, i, j))).collect();
        terms.push((t_var, (0..n).map(|k| (k, k, -1.0)).collect()));
        sdp.add_lmi_sparse(zeros(n, n), terms);
    }
    // Q - I >= 0 and kappa I - Q >= 0.
    let unit = |i: usize, j: usize, v: f64| -> SparseSymmetric { vec![(i, j, v)] };
    sdp.add_lmi_sparse(scale(&eye(n), -1.0), q.entries().map(|(i, j)| (q.index(i, j), unit(i, j, 1.0))).collect());
    sdp.add_lmi_sparse(scale(&eye(n), options.kappa), q.entries().map(|(i, j)| (q.index(i, j), unit(i, j, -1.0))).collect());
    let solution = sdp.solve(options.verbose)?;
    let value = q.value(&solution.x);
    Ok((solution.x[t_var], value, solution))
}

/// A common quadratic Lyapunov function of the closed loops `closed_loops` (state matrices of
/// the polytope's vertices), with the largest decay rate found by bisection, or why none was
/// found. `candidate`: the `P0` whose coordinates the SDP is posed in (default: the Lyapunov
/// solution of the vertices' mean, `A_c'P0 + P0 A_c = -I`). Every result is checked by
/// [`lyapunov_check`]; the SDP's own status is reported, never trusted.
pub fn common_lyapunov_stability(closed_loops: &[Mat<f64>], candidate: Option<&Mat<f64>>, options: &CommonLyapunovOptions) -> Result<CommonLyapunov, String> {
    let first = closed_loops.first().ok_or("no closed loop")?;
    let n = first.nrows();
    if closed_loops.iter().any(|a| a.nrows() != n || a.ncols() != n) {
        return Err(format!("closed loops must all be square of order {n}"));
    }
    let p0 = match candidate {
        Some(p) => sym(p),
        None => {
            let mut centre = zeros(n, n);
            for a in closed_loops {
                centre = &centre + &scale(a, 1.0 / closed_loops.len() as f64);
            }
            sym(&solve_lyapunov(&centre, &eye(n)).map_err(|e| format!("the centre loop's Lyapunov equation: {e}"))?)
        }
    };
    let l = p0.llt(faer::Side::Lower).map_err(|_| "the candidate P0 is not positive definite".to_string())?.L().to_owned();
    let l_inv = inv(&l, "the Cholesky factor of the candidate")?;
    let candidate_condition = sigma_max(&l) * sigma_max(&l_inv);
    let tilde: Vec<Mat<f64>> = closed_loops.iter().map(|a| &(&t(&l) * a) * &t(&l_inv)).collect();
    let w = tilde.iter().map(sigma_max).fold(0.0, f64::max);
    if !(w > 0.0 && w.is_finite()) {
        return Err(format!("closed loops have norm {w} in the candidate's coordinates"));
    }
    let a_hat: Vec<Mat<f64>> = tilde.iter().map(|a| scale(a, 1.0 / w)).collect();
    let mut solves = Vec::new();
    let try_rate = |alpha: f64, solves: &mut Vec<(f64, f64, SdpSolution)>| -> Result<Option<(Mat<f64>, Vec<LyapunovCheck>, f64, Mat<f64>)>, String> {
        let (t_opt, q, solution) = solve_shifted(&a_hat, alpha / w, options)?;
        solves.push((alpha, t_opt, solution));
        let p = sym(&(&(&l * &q) * &t(&l)));
        let checks = closed_loops.iter().map(|a| lyapunov_check(a, &p, alpha)).collect::<Result<Vec<_>, _>>()?;
        Ok(if checks.iter().all(LyapunovCheck::certified) { Some((p, checks, t_opt, q)) } else { None })
    };
    let Some((p, checks, t_opt, q)) = try_rate(0.0, &mut solves)? else {
        let (_, t_opt, s) = solves.last().expect("one solve");
        return Err(format!("no common Lyapunov matrix at decay rate 0: SDP {} after {} iterations, {:.1} s, t = {t_opt:.3e} (> 0 needed), and the check in the original coordinates fails", s.status, s.iterations, s.seconds));
    };
    // t I <= -(A^'Q + QA^) and Q <= lambda_max I give the decay rate t w / (2 lambda_max(Q)).
    let lambda_max = q.self_adjoint_eigenvalues(faer::Side::Lower).map_err(|e| format!("{e:?}"))?.last().copied().unwrap_or(1.0);
    let mut low = 0.0;
    let guaranteed = t_opt * w / (2.0 * lambda_max);
    let mut best = Some((p, 0.0, checks));
    if options.decay_steps > 0 && guaranteed > 0.0 {
        let p_best = &best.as_ref().unwrap().0;
        let at_guaranteed = closed_loops.iter().map(|a| lyapunov_check(a, p_best, 0.99 * guaranteed)).collect::<Result<Vec<_>, _>>()?;
        if at_guaranteed.iter().all(LyapunovCheck::certified) {
            low = 0.99 * guaranteed;
            best = Some((p_best.clone(), low, at_guaranteed));
        }
        // Bracket: double until a rate fails, then bisect.
        let mut high = f64::NAN;
        let mut rate = (2.0 * low).max(guaranteed.max(1e-3 * w));
        for _ in 0..options.decay_steps {
            match try_rate(rate, &mut solves)? {
                Some((p, checks, _, _)) => {
                    low = rate;
                    best = Some((p, rate, checks));
                }
                None => high = rate,
            }
            rate = if high.is_nan() { 2.0 * rate } else { 0.5 * (low + high) };
        }
    }
    let (p, decay_rate, checks) = best.expect("set above");
    Ok(CommonLyapunov { p, decay_rate, checks, time_scale: w, candidate_condition, solves })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn m2(r: [[f64; 2]; 2]) -> Mat<f64> {
        Mat::<f64>::from_fn(2, 2, |i, j| r[i][j])
    }

    /// Two stable matrices `A = -I + S` with skew `S`: `P = I` serves both with decay rate
    /// exactly 1 (`A'+A = -2I`), and no `P` gives more (the trace of `A` is -2, the decay rate
    /// of any quadratic function is at most the largest real part, -1). So the bisection must
    /// end within its resolution below 1.
    #[test]
    fn a_pair_with_a_known_common_function_and_decay_rate() {
        let a0 = m2([[-1.0, 3.0], [-3.0, -1.0]]);
        let a1 = m2([[-1.0, -10.0], [10.0, -1.0]]);
        let options = CommonLyapunovOptions { decay_steps: 8, ..Default::default() };
        let found = common_lyapunov_stability(&[a0.clone(), a1.clone()], None, &options).unwrap();
        assert!(found.checks.iter().all(LyapunovCheck::certified));
        // Independent: the eigenvalues of A_i'P + P A_i + 2 alpha P in P's Cholesky coordinates.
        for a in [&a0, &a1] {
            assert!(lyapunov_check(a, &found.p, found.decay_rate).unwrap().certified());
        }
        // 8 bisection steps from the bracket resolve the rate to within 1 % of the bracket (10);
        // 0.8 leaves room for the strict margin the SDP keeps.
        assert!(found.decay_rate > 0.8 && found.decay_rate < 1.0, "decay {}", found.decay_rate);
        assert!(negative_real_product_eigenvalues(&a0, &a1).unwrap().is_empty());
    }

    /// `A0 = [-1 a; 0 -1]`, `A1 = A0'` with `a = 10`: both stable, but
    /// `A0 + A1 = [-2 10; 10 -2]` has eigenvalue 8, so the midpoint is unstable and no common
    /// `P` can exist (it would make every convex combination stable). The product
    /// `A0 A1 = [1 + a^2, -a; -a, 1]` has positive eigenvalues here (det 1, trace 102), so the
    /// nonexistence test is the SDP's failure, checked independently.
    #[test]
    fn a_pair_with_an_unstable_midpoint_has_none() {
        let a0 = m2([[-1.0, 10.0], [0.0, -1.0]]);
        let a1 = t(&a0);
        let midpoint = scale(&(&a0 + &a1), 0.5);
        assert!(spectral_abscissa(&midpoint).unwrap() > 0.0);
        let result = common_lyapunov_stability(&[a0, a1], Some(&eye(2)), &CommonLyapunovOptions::default());
        assert!(result.is_err(), "{result:?}");
    }

    /// Shorten and Narendra's test: `A0 = [0 1; -1 -e]` (a damped oscillator) and
    /// `A1 = [0 1; -k -e]` with very different stiffness: for small damping the product has a
    /// negative real eigenvalue, so no common function, although the convex combinations
    /// (stiffness between 1 and k, damping e) are all stable.
    #[test]
    fn a_negative_real_eigenvalue_of_the_product_excludes_a_common_function() {
        let e = 0.1;
        let a0 = m2([[0.0, 1.0], [-1.0, -e]]);
        let a1 = m2([[0.0, 1.0], [-100.0, -e]]);
        // A0 A1 = [-100, -e; 100 e, -1 + e^2]: trace -101 + e^2, det 100 - ... both eigenvalues
        // real negative (discriminant (99)^2 > 0 dominates).
        let negative = negative_real_product_eigenvalues(&a0, &a1).unwrap();
        assert!(!negative.is_empty());
        for k in 0..=10 {
            let l = k as f64 / 10.0;
            let a = &scale(&a0, 1.0 - l) + &scale(&a1, l);
            assert!(spectral_abscissa(&a).unwrap() < 0.0);
        }
        assert!(common_lyapunov_stability(&[a0, a1], None, &CommonLyapunovOptions::default()).is_err());
    }
}
