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
//! Two solvers ([`CqlfSolver`]): Clarabel's PSD cone, and for large orders a log-barrier
//! method written for these Lyapunov LMIs ([`max_common_decay_barrier`]): at order 84 (the rig)
//! Clarabel's KKT system holds four dense 3570-by-3570 blocks (3.5 GB) and had not finished its
//! first factorisation after 6 minutes, while a barrier Newton step costs about a second.
//!
//! # A certificate of nonexistence
//! A common `P` for `A_1` also serves `A_1^-1` (`A^-T (A'P + PA) A^-1 = P A^-1 + A^-T P`), so
//! every `A_0 + g A_1^-1`, `g > 0`, must be stable; `det(A_0 + g A_1^-1) = det(A_0 A_1 + g I) /
//! det(A_1)` vanishes when `-g` is an eigenvalue of `A_0 A_1`, and the path from `g = 0` (stable
//! `A_0`) then crosses an eigenvalue through 0: a real negative eigenvalue of `A_0 A_1` means no
//! common quadratic Lyapunov function exists (Shorten and Narendra's necessary condition).
//! [`negative_real_product_eigenvalues`] lists them.

use crate::sdp::{Sdp, SdpSolution, SparseSymmetric};
use faer::linalg::solvers::DenseSolveCore;
use faer::Mat;
use rotorsim::control::dense::*;
use rotorsim::control::solve_lyapunov;

/// Which solver poses the SDP.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CqlfSolver {
    /// Clarabel's PSD cone (`sdp.rs`), with the bounds `I <= Q <= kappa I`.
    Clarabel,
    /// [`max_common_decay_barrier`], with `trace Q = 1`; stops once `t` exceeds `stop_at`.
    Barrier { stop_at: f64 },
}

#[derive(Clone, Copy, Debug)]
pub struct CommonLyapunovOptions {
    pub solver: CqlfSolver,
    /// `Q <= kappa I` in the SDP coordinates: bounds the condition of `Q` (and the SDP).
    pub kappa: f64,
    /// Bisection steps on the decay rate after the first feasible solve (0: stability only).
    pub decay_steps: usize,
    pub verbose: bool,
}

impl Default for CommonLyapunovOptions {
    fn default() -> Self {
        CommonLyapunovOptions { solver: CqlfSolver::Clarabel, kappa: 1e4, decay_steps: 6, verbose: false }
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
    if let CqlfSolver::Barrier { stop_at } = options.solver {
        let shifted: Vec<Mat<f64>> = a_hat.iter().map(|a| &a.clone() + &scale(&eye(n), shift)).collect();
        let b = max_common_decay_barrier(&shifted, stop_at, options.verbose)?;
        let solution = SdpSolution { x: Vec::new(), status: format!("barrier: {}", b.status), iterations: b.newton_steps as u32, seconds: b.seconds, solved: true };
        return Ok((b.t, b.q, solution));
    }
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
        return Err(format!("no common Lyapunov matrix at decay rate 0: SDP {} after {} iterations, {:.1} s, t = {t_opt:.3e} (> 0 needed; time scale {w:.3e} rad/s, cond L {candidate_condition:.3e}), and the check in the original coordinates fails", s.status, s.iterations, s.seconds));
    };
    // t I <= -(A^'Q + QA^) and Q <= lambda_max I give the decay rate t w / (2 lambda_max(Q)).
    let lambda_max = q.self_adjoint_eigenvalues(faer::Side::Lower).map_err(|e| format!("{e:?}"))?.last().copied().unwrap_or(1.0);
    let mut low = 0.0;
    let guaranteed = t_opt * w / (2.0 * lambda_max);
    // The check itself gives a rate: `A~ + A~' <= largest I` in P's coordinates is
    // `A'P + PA <= largest P`, decay `-largest / 2` (usually far above `guaranteed`, which
    // only uses the SDP's `t` and the spread of `Q`). Both re-checked at 99 %.
    let from_check = checks.iter().map(|c| -(c.largest + c.rounding) / 2.0).fold(f64::INFINITY, f64::min);
    let mut best = Some((p, 0.0, checks));
    for rate in [guaranteed, from_check] {
        if rate > 0.0 && 0.99 * rate > low {
            let p_best = &best.as_ref().unwrap().0;
            let at_rate = closed_loops.iter().map(|a| lyapunov_check(a, p_best, 0.99 * rate)).collect::<Result<Vec<_>, _>>()?;
            if at_rate.iter().all(LyapunovCheck::certified) {
                low = 0.99 * rate;
                best = Some((p_best.clone(), low, at_rate));
            }
        }
    }
    if options.decay_steps > 0 && guaranteed > 0.0 {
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
    #[cfg(feature = "sdp")] // Clarabel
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

    /// The barrier solver on the same pair: with `trace Q = 1` the optimum is `Q = I / 2`,
    /// `t = 2 / (2 w)`... in the prepared coordinates; checked through the decay rate it
    /// certifies in the original ones, as above.
    #[test]
    fn the_barrier_solver_finds_the_same_common_function() {
        let a0 = m2([[-1.0, 3.0], [-3.0, -1.0]]);
        let a1 = m2([[-1.0, -10.0], [10.0, -1.0]]);
        let options = CommonLyapunovOptions { solver: CqlfSolver::Barrier { stop_at: f64::INFINITY }, decay_steps: 8, ..Default::default() };
        let found = common_lyapunov_stability(&[a0.clone(), a1.clone()], Some(&eye(2)), &options).unwrap();
        for a in [&a0, &a1] {
            assert!(lyapunov_check(a, &found.p, found.decay_rate).unwrap().certified());
        }
        // The barrier method stops within mu * degree of the optimum t = 2 / (2 w) (relative
        // 1e-10), so the first solve alone certifies 0.99 (the 1 % the code keeps); the
        // bisection can only add.
        assert!(found.decay_rate > 0.98 && found.decay_rate < 1.0, "decay {}", found.decay_rate);
    }

    /// `A0 = [-1 a; 0 -1]`, `A1 = A0'` with `a = 10`: both stable, but
    /// `A0 + A1 = [-2 10; 10 -2]` has eigenvalue 8, so the midpoint is unstable and no common
    /// `P` can exist (it would make every convex combination stable). The product
    /// `A0 A1 = [1 + a^2, -a; -a, 1]` has positive eigenvalues here (det 1, trace 102), so the
    /// nonexistence test is the SDP's failure, checked independently.
    #[test]
    #[cfg(feature = "sdp")] // Clarabel
    fn a_pair_with_an_unstable_midpoint_has_none() {
        let a0 = m2([[-1.0, 10.0], [0.0, -1.0]]);
        let a1 = t(&a0);
        let midpoint = scale(&(&a0 + &a1), 0.5);
        assert!(spectral_abscissa(&midpoint).unwrap() > 0.0);
        let result = common_lyapunov_stability(&[a0.clone(), a1.clone()], Some(&eye(2)), &CommonLyapunovOptions::default());
        assert!(result.is_err(), "{result:?}");
        let barrier = CommonLyapunovOptions { solver: CqlfSolver::Barrier { stop_at: f64::INFINITY }, ..Default::default() };
        let result = common_lyapunov_stability(&[a0, a1], Some(&eye(2)), &barrier);
        assert!(result.is_err(), "{result:?}");
    }

    /// Shorten and Narendra's test: `A0 = [0 1; -1 -e]` (a damped oscillator) and
    /// `A1 = [0 1; -k -e]` with very different stiffness: for small damping the product has a
    /// negative real eigenvalue, so no common function, although the convex combinations
    /// (stiffness between 1 and k, damping e) are all stable.
    #[test]
    #[cfg(feature = "sdp")] // Clarabel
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

/// Result of [`max_common_decay_barrier`] in the prepared coordinates.
#[derive(Clone, Debug)]
pub struct BarrierSolution {
    /// `Q` (trace 1) and the best `t` with `-(A_i'Q + Q A_i) - t I > 0` at every vertex.
    pub q: Mat<f64>,
    pub t: f64,
    pub newton_steps: usize,
    pub seconds: f64,
    /// Why it stopped.
    pub status: String,
}

/// `maximise t  s.t.  F_i = -(A_i'Q + Q A_i) - t I > 0 (every i),  trace Q = 1` by a primal
/// log-barrier path-following method (Boyd and Vandenberghe, Convex Optimization, 11.3), for
/// Lyapunov LMIs too large for Clarabel's dense PSD-cone KKT blocks (order 84: 3570 variables,
/// four 3570-by-3570 dense blocks; Clarabel had not finished its first factorisation after
/// 6 minutes). `t > 0` means a common Lyapunov matrix (`Q > 0` follows: the `A_i` are stable).
///
/// Variables are the coordinates of `Q` in the orthonormal basis `E_jj`, `(e_i e_j' + e_j e_i') /
/// sqrt 2` of the symmetric matrices, and `t`. For `f = -t - mu sum_i log det F_i` the gradient
/// is `-e_t + mu sum_i (L_i*(F_i^-1), tr F_i^-1)` and the Hessian `mu sum_i` of
/// `<L_i*(F_i^-1 (L_i(dQ) + dt I) F_i^-1), B>`, with `L_i(Q) = A_i'Q + Q A_i` and its adjoint
/// `L_i*(W) = A_i W + W A_i'`. A basis element makes `L_i(B)` of rank 4, so each Hessian column
/// costs `O(n^2)`: the Hessian is formed in `O(n^4)` and factored in `O(n^6 / 24)`.
/// `stop_at`: stop once `t` exceeds it (a certificate is all that is wanted).
pub fn max_common_decay_barrier(a_hat: &[Mat<f64>], stop_at: f64, verbose: bool) -> Result<BarrierSolution, String> {
    let started = std::time::Instant::now();
    let n = a_hat[0].nrows();
    let pairs: Vec<(usize, usize)> = (0..n).flat_map(|j| (0..=j).map(move |i| (i, j))).collect();
    let m = pairs.len();
    let r2 = std::f64::consts::FRAC_1_SQRT_2;
    let to_matrix = |y: &[f64]| {
        let mut q = zeros(n, n);
        for (k, &(i, j)) in pairs.iter().enumerate() {
            if i == j {
                q[(i, i)] = y[k];
            } else {
                q[(i, j)] = y[k] * r2;
                q[(j, i)] = y[k] * r2;
            }
        }
        q
    };
    let coordinates = |s: &Mat<f64>, out: &mut [f64]| {
        for (k, &(i, j)) in pairs.iter().enumerate() {
            out[k] = if i == j { s[(i, i)] } else { (s[(i, j)] + s[(j, i)]) * r2 };
        }
    };
    let lyap = |a: &Mat<f64>, q: &Mat<f64>| {
        let x = &t(a) * q;
        &x + &t(&x)
    };
    // F_i at (Q, t); None when one is not positive definite.
    let constraint = |y: &[f64], tt: f64| -> Vec<Mat<f64>> {
        let q = to_matrix(y);
        a_hat
            .iter()
            .map(|a| {
                let mut f = scale(&lyap(a, &q), -1.0);
                for k in 0..n {
                    f[(k, k)] -= tt;
                }
                f
            })
            .collect()
    };
    let log_det = |f: &Mat<f64>| -> Option<(f64, Mat<f64>)> {
        let llt = sym(f).llt(faer::Side::Lower).ok()?;
        let l = llt.L();
        let ld: f64 = (0..n).map(|k| 2.0 * l[(k, k)].ln()).sum();
        ld.is_finite().then(|| (ld, llt.inverse()))
    };
    // Start: Q = I / n, t below the smallest eigenvalue of every -L_i(Q).
    let mut y = vec![0.0; m];
    for (k, &(i, j)) in pairs.iter().enumerate() {
        if i == j {
            y[k] = 1.0 / n as f64;
        }
    }
    let q0 = to_matrix(&y);
    let mut lowest = f64::INFINITY;
    for a in a_hat {
        let ev = scale(&lyap(a, &q0), -1.0).self_adjoint_eigenvalues(faer::Side::Lower).map_err(|e| format!("{e:?}"))?;
        lowest = lowest.min(ev[0]);
    }
    let mut tt = lowest - 1.0 / n as f64;
    let mut mu = 1.0 / n as f64;
    let degree = (n * a_hat.len()) as f64;
    let mut steps = 0;
    let objective = |y: &[f64], tt: f64, mu: f64| -> Option<f64> {
        let mut total = -tt;
        for f in constraint(y, tt) {
            total -= mu * log_det(&f)?.0;
        }
        Some(total)
    };
    let mut status = String::from("iteration limit");
    'outer: for _ in 0..30 {
        for _newton in 0..50 {
            steps += 1;
            let fs = constraint(&y, tt);
            let mut grad = vec![0.0; m + 1];
            let mut hess = zeros(m + 1, m + 1);
            grad[m] = -1.0;
            let mut column = vec![0.0; m];
            for (a, f) in a_hat.iter().zip(&fs) {
                let (_, fi) = log_det(f).ok_or("lost feasibility")?;
                // Gradient: L*(F^-1) and tr F^-1.
                let g_q = &(a * &fi) + &(&fi * &t(a));
                coordinates(&g_q, &mut column);
                for k in 0..m {
                    grad[k] += mu * column[k];
                }
                grad[m] += mu * (0..n).map(|k| fi[(k, k)]).sum::<f64>();
                // Hessian columns. With X = A'B for B of pair (p, q): L(B) = X + X',
                // F^-1 L(B) F^-1 = Z + Z', Z = F^-1 X F^-1; A Z for the adjoint.
                let g = &fi * &t(a); // F^-1 A': column p is F^-1 (row p of A)
                let kmat = a * &g; // A F^-1 A'
                let j = a * &fi; // A F^-1
                let fi2 = &fi * &fi;
                let lf2 = &(a * &fi2) + &(&fi2 * &t(a));
                coordinates(&lf2, &mut column);
                for k in 0..m {
                    hess[(k, m)] += mu * column[k];
                    hess[(m, k)] += mu * column[k];
                }
                hess[(m, m)] += mu * (0..n).map(|k| fi2[(k, k)]).sum::<f64>();
                let mut s = zeros(n, n);
                for (k, &(p, q)) in pairs.iter().enumerate() {
                    // B = E_pp, or (e_p e_q' + e_q e_p') / sqrt 2. X = A'B = (r_p e_q' + r_q e_p') c.
                    // Z = F^-1 X F^-1 = c (g_p f_q' + g_q f_p'), f = columns of F^-1, g of F^-1 A'.
                    // A Z = c (K_p f_q' + K_q f_p'), and Z' terms: A Z' = c (J_q g_p' + J_p g_q').
                    // L*(Z + Z') = A Z + Z A' + A Z' + Z' A' = S + S', S = A Z + A Z'.
                    let c = if p == q { 1.0 } else { r2 };
                    for col in 0..n {
                        for row in 0..n {
                            let mut v = kmat[(row, p)] * fi[(col, q)] + j[(row, q)] * g[(col, p)];
                            if p != q {
                                v += kmat[(row, q)] * fi[(col, p)] + j[(row, p)] * g[(col, q)];
                            }
                            s[(row, col)] = c * v;
                        }
                    }
                    let s2 = &s + &t(&s);
                    // For p == q the formula above counts X = A'E_pp once: right.
                    coordinates(&s2, &mut column);
                    for l in 0..m {
                        hess[(l, k)] += mu * column[l];
                    }
                }
            }
            // Newton step with trace Q fixed: dy = -H^-1 (g + nu a), a'dy = 0. H is singular
            // along (dQ, dt) = (P, c) when L_i(P) = -c I at every vertex (the test's pair), a
            // direction the trace constraint excludes; H + rho a a' equals H on a'dy = 0 and is
            // definite.
            let a_vec = Mat::<f64>::from_fn(m + 1, 1, |k, _| if k < m && pairs[k].0 == pairs[k].1 { 1.0 } else { 0.0 });
            let rho = (0..=m).map(|k| hess[(k, k)]).fold(0.0, f64::max);
            let mut hess = sym(&hess);
            for k in 0..=m {
                for l in 0..=m {
                    hess[(k, l)] += rho * a_vec[(k, 0)] * a_vec[(l, 0)];
                }
            }
            let Ok(llt) = hess.llt(faer::Side::Lower) else {
                status = format!("barrier Hessian not positive definite at mu {mu:.2e} (rounding), best t {tt:.3e}");
                break 'outer;
            };
            let g_vec = Mat::<f64>::from_fn(m + 1, 1, |k, _| grad[k]);
            use faer::linalg::solvers::Solve;
            let h_g = llt.solve(&g_vec);
            let h_a = llt.solve(&a_vec);
            let ag: f64 = (0..=m).map(|k| a_vec[(k, 0)] * h_g[(k, 0)]).sum();
            let aa: f64 = (0..=m).map(|k| a_vec[(k, 0)] * h_a[(k, 0)]).sum();
            let nu = -ag / aa;
            let dy: Vec<f64> = (0..=m).map(|k| -(h_g[(k, 0)] + nu * h_a[(k, 0)])).collect();
            let decrement: f64 = -(0..=m).map(|k| grad[k] * dy[k]).sum::<f64>();
            let f0 = objective(&y, tt, mu).ok_or("lost feasibility")?;
            let mut step = 1.0;
            loop {
                let y1: Vec<f64> = (0..m).map(|k| y[k] + step * dy[k]).collect();
                let t1 = tt + step * dy[m];
                if let Some(f1) = objective(&y1, t1, mu) {
                    if f1 <= f0 - 0.25 * step * decrement {
                        y = y1;
                        tt = t1;
                        break;
                    }
                }
                step *= 0.5;
                if step < 1e-12 {
                    status = format!("line search failed at mu {mu:.2e}");
                    break 'outer;
                }
            }
            if verbose {
                eprintln!("  mu {mu:.2e} newton {steps}: t {tt:.6e}, decrement {decrement:.2e}, step {step:.3}, {:.1} s", started.elapsed().as_secs_f64());
            }
            if tt > stop_at {
                status = format!("t above {stop_at:.2e}");
                break 'outer;
            }
            if decrement < 1e-9 * mu.max(1e-300) || decrement.abs() < 1e-14 {
                break;
            }
        }
        // Suboptimality of the centre: at most mu times the barrier degree.
        if mu * degree < 1e-10 * tt.abs().max(1e-12) {
            status = "converged".into();
            break;
        }
        mu *= 0.2;
    }
    Ok(BarrierSolution { q: to_matrix(&y), t: tt, newton_steps: steps, seconds: started.elapsed().as_secs_f64(), status })
}
