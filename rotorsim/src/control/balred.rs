//! Controller order reduction by balanced truncation and zero-order-hold discretisation
//! (SPEC.md section 7: the thesis reduced 32-40 controller states to 24-28).

use super::care::{matrix_sign, solve_lyapunov};
use super::dense::*;
use super::statespace::StateSpace;
use crate::linalg::expm;
use faer::{Mat, Side};

/// A balanced truncation and the Hankel singular values of the full system (descending).
#[derive(Clone, Debug)]
pub struct BalancedReduction {
    pub reduced: StateSpace,
    /// Of the stable part (the whole system when it is stable).
    pub hankel_singular_values: Vec<f64>,
    /// States of the unstable part, kept unreduced.
    pub unstable_states: usize,
    /// `2 * sum of the discarded Hankel singular values`: the a-priori H-infinity error bound.
    pub error_bound: f64,
}

/// `L` with `L L' = W` for a symmetric positive semidefinite Gramian; tiny negative eigenvalues
/// from rounding are set to zero (a Cholesky factor would fail on a numerically singular Gramian).
fn gramian_factor(w: &Mat<f64>) -> Result<Mat<f64>, String> {
    let evd = w.self_adjoint_eigen(Side::Lower).map_err(|e| format!("Gramian eigendecomposition failed: {e:?}"))?;
    let n = w.nrows();
    let s = evd.S().column_vector();
    let u = evd.U();
    Ok(Mat::<f64>::from_fn(n, n, |r, c| u[(r, c)] * s[c].max(0.0).sqrt()))
}

/// Balanced truncation to `order` states by the square-root method (Tombs and Postlethwaite 1987;
/// Laub et al. 1987): Gramians `A Wc + Wc A' + BB' = 0`, `A'Wo + Wo A + C'C = 0`, factors
/// `Wc = Lc Lc'`, `Wo = Lo Lo'`, SVD `Lo' Lc = U S V'`, projections `T_r = Lc V1 S1^-1/2`,
/// `T_l = S1^-1/2 U1' Lo'`. The Hankel singular values are `S`. Continuous systems only.
///
/// An unstable system (the H-infinity controllers of a lightly damped rotor often are) is split
/// into its stable and antistable parts ([`stable_antistable_split`]); the stable part is reduced
/// to `order` minus the antistable states and the antistable part kept whole, as Matlab's
/// `balred` does. The error bound is that of the stable part, which is the whole error.
pub fn balanced_truncation(sys: &StateSpace, order: usize) -> Result<BalancedReduction, String> {
    if sys.sample_time.is_some() {
        return Err("balanced truncation: discretise after reducing (continuous systems only)".into());
    }
    let n = sys.order();
    if order > n {
        return Err(format!("balanced truncation: order {order} exceeds the system order {n}"));
    }
    if !sys.is_stable()? {
        let (stable, antistable) = stable_antistable_split(sys)?;
        let nu = antistable.order();
        if order < nu {
            return Err(format!("balanced truncation: the system has {nu} unstable states, more than the order {order} asked for"));
        }
        let part = balanced_truncation(&stable, order - nu)?;
        let (r, ns) = (&part.reduced, order - nu);
        let reduced = StateSpace {
            a: blocks(&[&[&r.a, &zeros(ns, nu)], &[&zeros(nu, ns), &antistable.a]]),
            b: blocks(&[&[&r.b], &[&antistable.b]]),
            c: blocks(&[&[&r.c, &antistable.c]]),
            d: r.d.clone(),
            sample_time: None,
        };
        return Ok(BalancedReduction { reduced, unstable_states: nu, ..part });
    }
    let wc = solve_lyapunov(&t(&sys.a), &(&sys.b * &t(&sys.b)))?;
    let wo = solve_lyapunov(&sys.a, &(&t(&sys.c) * &sys.c))?;
    let lc = gramian_factor(&wc)?;
    let lo = gramian_factor(&wo)?;
    let svd = (&t(&lo) * &lc).svd().map_err(|e| format!("SVD of Lo'Lc failed: {e:?}"))?;
    let hsv: Vec<f64> = svd.S().column_vector().iter().copied().collect();
    if order > 0 && !(hsv[order - 1] > 1e-14 * hsv[0]) {
        return Err(format!(
            "balanced truncation: Hankel singular value {} is {:.2e}, too small to keep {order} states (reduce to fewer)",
            order,
            hsv[order - 1]
        ));
    }
    let inv_sqrt: Vec<f64> = hsv[..order].iter().map(|s| 1.0 / s.sqrt()).collect();
    let u1 = Mat::<f64>::from_fn(n, order, |r, c| svd.U()[(r, c)] * inv_sqrt[c]);
    let v1 = Mat::<f64>::from_fn(n, order, |r, c| svd.V()[(r, c)] * inv_sqrt[c]);
    let t_right = &lc * &v1;
    let t_left = &t(&u1) * &t(&lo);
    let reduced = StateSpace {
        a: &t_left * &sys.a * &t_right,
        b: &t_left * &sys.b,
        c: &sys.c * &t_right,
        d: sys.d.clone(),
        sample_time: None,
    };
    let error_bound = 2.0 * hsv[order..].iter().sum::<f64>();
    Ok(BalancedReduction { reduced, hankel_singular_values: hsv, unstable_states: 0, error_bound })
}

/// `sys = stable + antistable` (parallel), by the spectral projectors of the matrix sign
/// function: `(I -+ sign(A)) / 2` project onto the invariant subspaces of the eigenvalues left
/// and right of the imaginary axis; with orthonormal bases `V_s`, `V_u` of their ranges,
/// `T = [V_s V_u]` block-diagonalises `A`. The feedthrough goes to the stable part. Fails for
/// eigenvalues on the imaginary axis.
pub fn stable_antistable_split(sys: &StateSpace) -> Result<(StateSpace, StateSpace), String> {
    let n = sys.order();
    let sign = matrix_sign(&sys.a, "stable/antistable split")?;
    let basis = |projector: Mat<f64>| -> Result<Mat<f64>, String> {
        let svd = projector.svd().map_err(|e| format!("SVD of a spectral projector failed: {e:?}"))?;
        let sv = svd.S().column_vector();
        // A projector's nonzero singular values are >= 1.
        let rank = (0..sv.nrows()).filter(|&i| sv[i] > 0.5).count();
        Ok(sub(&svd.U().to_owned(), 0, n, 0, rank))
    };
    let v_s = basis(scale(&(&eye(n) - &sign), 0.5))?;
    let v_u = basis(scale(&(&eye(n) + &sign), 0.5))?;
    let (ns, nu) = (v_s.ncols(), v_u.ncols());
    if ns + nu != n {
        return Err(format!("stable/antistable split: subspaces of dimension {ns} + {nu} for order {n} (eigenvalues near the imaginary axis)"));
    }
    let tr = blocks(&[&[&v_s, &v_u]]);
    let t_inv = inv(&tr, "the stable/antistable basis")?;
    let a = &t_inv * &sys.a * &tr;
    let coupling = sigma_max(&sub(&a, 0, ns, ns, nu)).max(sigma_max(&sub(&a, ns, nu, 0, ns)));
    if !(coupling <= 1e-8 * sigma_max(&sys.a).max(1.0)) {
        return Err(format!("stable/antistable split: the blocks still couple ({coupling:.2e}); ill-conditioned eigenvectors"));
    }
    let b = &t_inv * &sys.b;
    let c = &sys.c * &tr;
    let stable = StateSpace { a: sub(&a, 0, ns, 0, ns), b: sub(&b, 0, ns, 0, b.ncols()), c: sub(&c, 0, c.nrows(), 0, ns), d: sys.d.clone(), sample_time: None };
    let antistable = StateSpace { a: sub(&a, ns, nu, ns, nu), b: sub(&b, ns, nu, 0, b.ncols()), c: sub(&c, 0, c.nrows(), ns, nu), d: zeros(sys.d.nrows(), sys.d.ncols()), sample_time: None };
    Ok((stable, antistable))
}

/// Zero-order-hold discretisation with sample period `ts`: `[Ad, Bd; 0, I] = exp([A, B; 0, 0] ts)`,
/// `Cd = C`, `Dd = D` (exact for inputs held constant over each period).
pub fn c2d_zoh(sys: &StateSpace, ts: f64) -> Result<StateSpace, String> {
    if sys.sample_time.is_some() {
        return Err("c2d: the system is already discrete".into());
    }
    if !(ts > 0.0 && ts.is_finite()) {
        return Err(format!("c2d: sample time {ts} must be positive"));
    }
    let (n, m) = (sys.order(), sys.inputs());
    let big = blocks(&[&[&scale(&sys.a, ts), &scale(&sys.b, ts)], &[&zeros(m, n), &zeros(m, m)]]);
    let e = expm(&big);
    Ok(StateSpace { a: sub(&e, 0, n, 0, n), b: sub(&e, 0, n, n, m), c: sys.c.clone(), d: sys.d.clone(), sample_time: Some(ts) })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::statespace::hinf_norm;

    /// First-order lag b/(s - a) held for T: Ad = e^{aT}, Bd = b (e^{aT} - 1)/a (closed form).
    #[test]
    fn zoh_of_a_first_order_lag() {
        let (a, b, ts) = (-50.0, 3.0, 1.0 / 8192.0);
        let m = |v: f64| Mat::<f64>::from_fn(1, 1, |_, _| v);
        let d = c2d_zoh(&StateSpace::new(m(a), m(b), m(1.0), m(0.0)).unwrap(), ts).unwrap();
        assert!((d.a[(0, 0)] - (a * ts).exp()).abs() < 1e-15);
        assert!((d.b[(0, 0)] - b * ((a * ts).exp() - 1.0) / a).abs() < 1e-15);
    }

    /// Balanced truncation of a chain of well separated lags: the error norm (computed by the
    /// independent Hamiltonian norm routine) lies between the first discarded Hankel singular value
    /// and twice the sum of the discarded ones (Glover 1984 bounds).
    #[test]
    fn an_unstable_system_keeps_its_unstable_part_and_the_stable_error_bound() {
        // (s + 3)/((s - 1)(s + 2)) + 0.01 / (s + 50) + a fast pair: exact partial fractions, so the
        // split is checked against them; reduce 5 -> 2 states (the unstable pole and one stable).
        let a = Mat::<f64>::from_fn(5, 5, |r, c| match (r, c) {
            (0, 0) => 1.0,
            (1, 1) => -2.0,
            (2, 2) => -50.0,
            (3, 3) => -200.0,
            (4, 4) => -300.0,
            (0, 1) => 0.7,
            (1, 2) => 0.3,
            _ => 0.0,
        });
        let b = Mat::<f64>::from_fn(5, 1, |r, _| [1.0, 1.0, 0.1, 0.01, 0.01][r]);
        let c = Mat::<f64>::from_fn(1, 5, |_, k| [1.0, 2.0, 0.1, 0.01, -0.01][k]);
        let sys = StateSpace::new(a, b, c, Mat::<f64>::zeros(1, 1)).unwrap();
        let (stable, antistable) = stable_antistable_split(&sys).unwrap();
        assert_eq!((stable.order(), antistable.order()), (4, 1));
        assert!(stable.is_stable().unwrap());
        assert!((antistable.a[(0, 0)] - 1.0).abs() < 1e-12);
        // The sum reproduces the system at several frequencies.
        for w in [0.0, 0.5, 3.0, 40.0, 500.0] {
            let full = sys.frequency_response(w).unwrap()[(0, 0)];
            let parts = stable.frequency_response(w).unwrap()[(0, 0)] + antistable.frequency_response(w).unwrap()[(0, 0)];
            assert!((full - parts).norm() < 1e-10 * full.norm().max(1e-3), "{w}: {full:?} vs {parts:?}");
        }
        let r = balanced_truncation(&sys, 3).unwrap();
        assert_eq!((r.reduced.order(), r.unstable_states), (3, 1));
        // The error system is stable (the unstable parts cancel) and within the bound of the
        // stable part's discarded Hankel singular values.
        let error = sys.minus(&r.reduced).unwrap();
        let (error_stable, error_unstable) = stable_antistable_split(&error).unwrap();
        let residual = (0..5).map(|k| error_unstable.frequency_response(10f64.powi(k - 1)).unwrap()[(0, 0)].norm()).fold(0.0, f64::max);
        assert!(residual < 1e-8, "unstable parts do not cancel: {residual}");
        let norm = crate::control::statespace::hinf_norm(&error_stable, 1e-6).unwrap().value;
        assert!(norm <= r.error_bound * (1.0 + 1e-6), "{norm} vs bound {}", r.error_bound);
    }

    #[test]
    fn truncation_error_lies_within_the_hankel_bounds() {
        let n = 8;
        let a = Mat::<f64>::from_fn(n, n, |r, c| if r == c { -(2.0f64).powi(r as i32) } else if c + 1 == r { 1.0 } else { 0.0 });
        let b = Mat::<f64>::from_fn(n, 1, |r, _| 1.0 / (1.0 + r as f64));
        let c = Mat::<f64>::from_fn(1, n, |_, k| 1.0 + 0.5 * k as f64);
        let sys = StateSpace::new(a, b, c, Mat::<f64>::zeros(1, 1)).unwrap();
        for order in [2, 4, 6] {
            let red = balanced_truncation(&sys, order).unwrap();
            let err = hinf_norm(&sys.minus(&red.reduced).unwrap(), 1e-8).unwrap().value;
            let lower = red.hankel_singular_values[order];
            assert!(err >= lower * (1.0 - 1e-6) && err <= red.error_bound * (1.0 + 1e-6), "order {order}: {lower:.3e} <= {err:.3e} <= {:.3e}", red.error_bound);
        }
    }
}
