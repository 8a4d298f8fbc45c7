//! Controller order reduction by balanced truncation and zero-order-hold discretisation
//! (SPEC.md section 7: the thesis reduced 32-40 controller states to 24-28).

use super::care::solve_lyapunov;
use super::dense::*;
use super::statespace::StateSpace;
use crate::linalg::expm;
use faer::{Mat, Side};

/// A balanced truncation and the Hankel singular values of the full system (descending).
#[derive(Clone, Debug)]
pub struct BalancedReduction {
    pub reduced: StateSpace,
    pub hankel_singular_values: Vec<f64>,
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
/// `T_l = S1^-1/2 U1' Lo'`. The Hankel singular values are `S`. Continuous, stable systems only.
pub fn balanced_truncation(sys: &StateSpace, order: usize) -> Result<BalancedReduction, String> {
    if sys.sample_time.is_some() {
        return Err("balanced truncation: discretise after reducing (continuous systems only)".into());
    }
    let n = sys.order();
    if order > n {
        return Err(format!("balanced truncation: order {order} exceeds the system order {n}"));
    }
    if !sys.is_stable()? {
        return Err("balanced truncation: the system is not stable".into());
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
    Ok(BalancedReduction { reduced, hankel_singular_values: hsv, error_bound })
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
