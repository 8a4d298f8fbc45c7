//! State-space systems `x' = A x + B u, y = C x + D u` (or `x[k+1] = ...` when sampled), their
//! frequency response, interconnections and the H-infinity norm.

use super::dense::*;
use faer::linalg::solvers::Solve;
use faer::{c64, Mat};

/// A linear time-invariant system. `sample_time` is `None` for continuous time, `Some(T)` for a
/// discrete system with sample period `T` seconds.
#[derive(Clone, Debug)]
pub struct StateSpace {
    pub a: Mat<f64>,
    pub b: Mat<f64>,
    pub c: Mat<f64>,
    pub d: Mat<f64>,
    pub sample_time: Option<f64>,
}

impl StateSpace {
    /// A continuous-time system; the shapes of the four matrices must agree.
    pub fn new(a: Mat<f64>, b: Mat<f64>, c: Mat<f64>, d: Mat<f64>) -> Result<Self, String> {
        let n = a.nrows();
        if a.ncols() != n {
            return Err(format!("A must be square, is {}x{}", a.nrows(), a.ncols()));
        }
        if b.nrows() != n {
            return Err(format!("B has {} rows, A has order {n}", b.nrows()));
        }
        if c.ncols() != n {
            return Err(format!("C has {} columns, A has order {n}", c.ncols()));
        }
        if d.nrows() != c.nrows() || d.ncols() != b.ncols() {
            return Err(format!("D is {}x{}, expected {}x{} (outputs x inputs)", d.nrows(), d.ncols(), c.nrows(), b.ncols()));
        }
        for (name, m) in [("A", &a), ("B", &b), ("C", &c), ("D", &d)] {
            if (0..m.nrows()).any(|r| (0..m.ncols()).any(|k| !m[(r, k)].is_finite())) {
                return Err(format!("{name} has a non-finite entry"));
            }
        }
        Ok(StateSpace { a, b, c, d, sample_time: None })
    }

    /// A static gain `y = D u`.
    pub fn gain(d: Mat<f64>) -> Self {
        let (p, m) = (d.nrows(), d.ncols());
        StateSpace { a: zeros(0, 0), b: zeros(0, m), c: zeros(p, 0), d, sample_time: None }
    }

    pub fn order(&self) -> usize {
        self.a.nrows()
    }
    pub fn inputs(&self) -> usize {
        self.b.ncols()
    }
    pub fn outputs(&self) -> usize {
        self.c.nrows()
    }

    pub fn poles(&self) -> Result<Vec<c64>, String> {
        if self.order() == 0 {
            return Ok(Vec::new());
        }
        self.a.eigenvalues().map_err(|e| format!("eigenvalues of A failed: {e:?}"))
    }

    /// Asymptotic stability: all poles in the open left half plane (continuous) or inside the
    /// unit circle (discrete).
    pub fn is_stable(&self) -> Result<bool, String> {
        let poles = self.poles()?;
        Ok(match self.sample_time {
            None => poles.iter().all(|p| p.re < 0.0),
            Some(_) => poles.iter().all(|p| p.norm() < 1.0),
        })
    }

    /// `G(j w)` for continuous systems, `G(e^{j w T})` for discrete ones; `w` in rad/s.
    pub fn frequency_response(&self, w: f64) -> Result<Mat<c64>, String> {
        let s = match self.sample_time {
            None => c64::new(0.0, w),
            Some(t) => c64::new((w * t).cos(), (w * t).sin()),
        };
        let n = self.order();
        let (p, m) = (self.outputs(), self.inputs());
        let mut g = Mat::<c64>::from_fn(p, m, |r, k| c64::new(self.d[(r, k)], 0.0));
        if n == 0 {
            return Ok(g);
        }
        let si_a = Mat::<c64>::from_fn(n, n, |r, k| if r == k { s - self.a[(r, k)] } else { c64::new(-self.a[(r, k)], 0.0) });
        let b = Mat::<c64>::from_fn(n, m, |r, k| c64::new(self.b[(r, k)], 0.0));
        let x = si_a.partial_piv_lu().solve(&b);
        if (0..n).any(|r| (0..m).any(|k| !x[(r, k)].re.is_finite() || !x[(r, k)].im.is_finite())) {
            return Err(format!("frequency {w} rad/s is a pole of the system"));
        }
        let c = Mat::<c64>::from_fn(p, n, |r, k| c64::new(self.c[(r, k)], 0.0));
        g += &c * &x;
        Ok(g)
    }

    /// Largest singular value of the frequency response at `w` rad/s.
    pub fn sigma_max_at(&self, w: f64) -> Result<f64, String> {
        let g = self.frequency_response(w)?;
        if g.nrows() == 0 || g.ncols() == 0 {
            return Ok(0.0);
        }
        g.singular_values().map(|s| s[0]).map_err(|e| format!("SVD of G(jw) failed: {e:?}"))
    }

    /// `other * self`: the output of `self` drives `other`.
    pub fn then(&self, other: &StateSpace) -> Result<StateSpace, String> {
        if other.inputs() != self.outputs() {
            return Err(format!("series: {} outputs feed {} inputs", self.outputs(), other.inputs()));
        }
        if self.sample_time != other.sample_time {
            return Err("series: systems have different sample times".into());
        }
        let (n1, n2) = (self.order(), other.order());
        let a = blocks(&[&[&self.a, &zeros(n1, n2)], &[&(&other.b * &self.c), &other.a]]);
        let b = blocks(&[&[&self.b], &[&(&other.b * &self.d)]]);
        let c = blocks(&[&[&(&other.d * &self.c), &other.c]]);
        let d = &other.d * &self.d;
        Ok(StateSpace { a, b, c, d, sample_time: self.sample_time })
    }

    /// `self - other` (same inputs and outputs), e.g. the error system of a model reduction.
    pub fn minus(&self, other: &StateSpace) -> Result<StateSpace, String> {
        if self.inputs() != other.inputs() || self.outputs() != other.outputs() {
            return Err("difference: systems have different numbers of inputs or outputs".into());
        }
        let (n1, n2) = (self.order(), other.order());
        let a = blocks(&[&[&self.a, &zeros(n1, n2)], &[&zeros(n2, n1), &other.a]]);
        let b = blocks(&[&[&self.b], &[&other.b]]);
        let c = blocks(&[&[&self.c, &scale(&other.c, -1.0)]]);
        let d = &self.d - &other.d;
        Ok(StateSpace { a, b, c, d, sample_time: self.sample_time })
    }
}

/// Lower linear fractional transformation `F_l(P, K)`: `P` maps `[w; u]` to `[z; y]` with `nu`
/// control inputs (last inputs) and `ny` measurements (last outputs); `u = K y`. A direct
/// feedthrough loop `D22 D_K` is solved algebraically (`I - D22 D_K` must be invertible).
pub fn lft_lower(p: &StateSpace, nu: usize, ny: usize, k: &StateSpace) -> Result<StateSpace, String> {
    if k.inputs() != ny || k.outputs() != nu {
        return Err(format!("controller is {}x{} (outputs x inputs), plant needs {nu}x{ny}", k.outputs(), k.inputs()));
    }
    if nu > p.inputs() || ny > p.outputs() {
        return Err("lft: more control channels than plant inputs or outputs".into());
    }
    let n = p.order();
    let (nw, nz) = (p.inputs() - nu, p.outputs() - ny);
    let b1 = sub(&p.b, 0, n, 0, nw);
    let b2 = sub(&p.b, 0, n, nw, nu);
    let c1 = sub(&p.c, 0, nz, 0, n);
    let c2 = sub(&p.c, nz, ny, 0, n);
    let d11 = sub(&p.d, 0, nz, 0, nw);
    let d12 = sub(&p.d, 0, nz, nw, nu);
    let d21 = sub(&p.d, nz, ny, 0, nw);
    let d22 = sub(&p.d, nz, ny, nw, nu);
    // y = C2 x + D21 w + D22 u, u = Ck xk + Dk y  =>  y = M (C2 x + D21 w + D22 Ck xk), M = (I - D22 Dk)^-1
    let m = inv(&(&eye(ny) - &d22 * &k.d), "I - D22 Dk (algebraic loop of plant and controller)")?;
    // y in terms of [x; xk; w]
    let y_x = &m * &c2;
    let y_xk = &m * &(&d22 * &k.c);
    let y_w = &m * &d21;
    // u = Ck xk + Dk y
    let u_x = &k.d * &y_x;
    let u_xk = &k.c + &k.d * &y_xk;
    let u_w = &k.d * &y_w;
    let a = blocks(&[
        &[&(&p.a + &b2 * &u_x), &(&b2 * &u_xk)],
        &[&(&k.b * &y_x), &(&k.a + &k.b * &y_xk)],
    ]);
    let b = blocks(&[&[&(&b1 + &b2 * &u_w)], &[&(&k.b * &y_w)]]);
    let c = blocks(&[&[&(&c1 + &d12 * &u_x), &(&d12 * &u_xk)]]);
    let d = &d11 + &d12 * &u_w;
    Ok(StateSpace { a, b, c, d, sample_time: p.sample_time })
}

/// The H-infinity norm of a stable continuous system and the frequency where it is attained.
#[derive(Clone, Copy, Debug)]
pub struct HinfNorm {
    /// A lower bound attained at `peak_frequency`: `sigma_max(G(j peak_frequency))`.
    pub value: f64,
    /// An upper bound: `value * (1 + 2 tol)` certified by a Hamiltonian with no imaginary eigenvalue.
    pub upper_bound: f64,
    /// rad/s; `f64::INFINITY` when the norm is `sigma_max(D)`, attained at infinite frequency
    /// (for a discrete system: `pi / T`, the Nyquist frequency).
    pub peak_frequency: f64,
}

/// H-infinity norm by the two-step Hamiltonian algorithm of Bruinsma and Steinbuch (Systems &
/// Control Letters 14, 1990), refining Boyd-Balakrishnan: for `gamma > sigma_max(D)`, `gamma` is a
/// singular value of `G(j w)` exactly when `j w` is an eigenvalue of
/// `H = [A + B R^-1 D'C, B R^-1 B'; -C'(I + D R^-1 D')C, -(A + B R^-1 D'C)']`, `R = gamma^2 I - D'D`.
/// Each step evaluates `sigma_max` at the midpoints of the imaginary eigenvalues, which raises the
/// lower bound; it stops when `(1 + 2 tol)` times the lower bound gives no imaginary eigenvalue.
/// Independent of the synthesis: it uses no Riccati equation.
///
/// Discrete systems are mapped by the bilinear transform `z = (1 + s)/(1 - s)`, which takes the
/// unit circle onto the imaginary axis and keeps the norm: `A_c = (A - I)(A + I)^-1`,
/// `B_c = sqrt(2) (A + I)^-1 B`, `C_c = sqrt(2) C (A + I)^-1`, `D_c = D - C (A + I)^-1 B`; the
/// peak `w_c` maps back to `2 atan(w_c) / T` rad/s.
pub fn hinf_norm(sys: &StateSpace, tol: f64) -> Result<HinfNorm, String> {
    if let Some(ts) = sys.sample_time {
        if !sys.is_stable()? {
            return Err("hinf_norm: the system is not stable (infinite H-infinity norm)".into());
        }
        let n = sys.order();
        let a_plus_i_inv = inv(&(&sys.a + &eye(n)), "A + I (pole at z = -1)")?;
        let r2 = std::f64::consts::SQRT_2;
        let continuous = StateSpace {
            a: &(&sys.a - &eye(n)) * &a_plus_i_inv,
            b: scale(&(&a_plus_i_inv * &sys.b), r2),
            c: scale(&(&sys.c * &a_plus_i_inv), r2),
            d: &sys.d - &sys.c * &a_plus_i_inv * &sys.b,
            sample_time: None,
        };
        let norm = hinf_norm(&continuous, tol)?;
        return Ok(HinfNorm { peak_frequency: 2.0 * norm.peak_frequency.atan() / ts, ..norm });
    }
    if !sys.is_stable()? {
        return Err("hinf_norm: the system is not stable (infinite H-infinity norm)".into());
    }
    let n = sys.order();
    let (p, m) = (sys.outputs(), sys.inputs());
    let mut best = (sigma_max(&sys.d), f64::INFINITY);
    let consider = |w: f64, best: &mut (f64, f64)| -> Result<(), String> {
        let s = sys.sigma_max_at(w)?;
        if s > best.0 {
            *best = (s, w);
        }
        Ok(())
    };
    consider(0.0, &mut best)?;
    for pole in sys.poles()? {
        consider(pole.norm(), &mut best)?;
    }
    if n == 0 || p == 0 || m == 0 {
        return Ok(HinfNorm { value: best.0, upper_bound: best.0, peak_frequency: best.1 });
    }
    for _ in 0..100 {
        let gamma = (1.0 + 2.0 * tol) * best.0.max(f64::MIN_POSITIVE);
        let r = &scale(&eye(m), gamma * gamma) - &t(&sys.d) * &sys.d;
        let r_inv = inv(&r, "gamma^2 I - D'D")?;
        let a_h = &sys.a + &sys.b * &r_inv * &t(&sys.d) * &sys.c;
        let g_h = &sys.b * &r_inv * &t(&sys.b);
        let q_h = &t(&sys.c) * &(&eye(p) + &sys.d * &r_inv * &t(&sys.d)) * &sys.c;
        let h = blocks(&[&[&a_h, &g_h], &[&scale(&q_h, -1.0), &scale(&t(&a_h), -1.0)]]);
        let ev = h.eigenvalues().map_err(|e| format!("hinf_norm: eigenvalues of the Hamiltonian failed: {e:?}"))?;
        let h_norm = fro(&h);
        let mut omegas: Vec<f64> = ev
            .iter()
            // Generous on purpose: a spurious candidate only costs an evaluation, while every
            // true one raises the bound (sigma_max = gamma there). A tighter 1e-6 |lambda| +
            // 100 eps |H| missed a true one on a sampled AMB loop (norm 44.67 vs a sweep's 45.13).
            .filter(|l| l.im >= 0.0 && l.re.abs() <= 1e-6 * l.norm() + 1e-9 * h_norm)
            .map(|l| l.im)
            .collect();
        omegas.sort_by(|x, y| x.partial_cmp(y).unwrap());
        if omegas.is_empty() {
            return Ok(HinfNorm { value: best.0, upper_bound: gamma, peak_frequency: best.1 });
        }
        let before = best.0;
        if omegas.len() == 1 {
            consider(omegas[0], &mut best)?;
        }
        for pair in omegas.windows(2) {
            consider(0.5 * (pair[0] + pair[1]), &mut best)?;
        }
        for &w in &omegas {
            consider(w, &mut best)?;
        }
        if best.0 <= before {
            // Eigenvalues flagged imaginary by rounding only: the bound cannot rise further.
            return Ok(HinfNorm { value: best.0, upper_bound: gamma, peak_frequency: best.1 });
        }
    }
    Err("hinf_norm: no convergence in 100 Hamiltonian steps".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ss(a: &[&[f64]], b: &[&[f64]], c: &[&[f64]], d: &[&[f64]]) -> StateSpace {
        let m = |x: &[&[f64]], r: usize, k: usize| Mat::<f64>::from_fn(r, k, |i, j| x[i][j]);
        let n = a.len();
        let (nu, ny) = (b[0].len(), c.len());
        StateSpace::new(m(a, n, n), m(b, n, nu), m(c, ny, n), m(d, ny, nu)).unwrap()
    }

    /// Reference: the lightly damped oscillator w0^2/(s^2 + 2 zeta w0 s + w0^2) peaks at
    /// w0 sqrt(1 - 2 zeta^2) with height 1/(2 zeta sqrt(1 - zeta^2)) (closed form).
    #[test]
    fn norm_of_a_resonance_matches_the_closed_form() {
        for &(w0, zeta) in &[(1.0, 0.05), (300.0, 0.01), (2.0, 0.3)] {
            let g = ss(&[&[0.0, 1.0], &[-w0 * w0, -2.0 * zeta * w0]], &[&[0.0], &[w0 * w0]], &[&[1.0, 0.0]], &[&[0.0]]);
            let norm = hinf_norm(&g, 1e-10).unwrap();
            let exact = 1.0 / (2.0 * zeta * (1.0 - zeta * zeta).sqrt());
            assert!((norm.value - exact).abs() < 1e-8 * exact, "{w0} {zeta}: {} vs {exact}", norm.value);
            assert!((norm.peak_frequency - w0 * (1.0 - 2.0 * zeta * zeta).sqrt()).abs() < 1e-3 * w0);
        }
    }

    /// Discrete first-order lag g/(z - p): peak g/(1 - |p|) at z = 1 for p > 0 and at the Nyquist
    /// frequency (z = -1, w = pi/T) for p < 0.
    #[test]
    fn discrete_norm_matches_the_closed_form() {
        let ts = 1e-3;
        for &(p, peak_w) in &[(0.9, 0.0), (-0.9, std::f64::consts::PI / ts)] {
            let mut g = ss(&[&[p]], &[&[1.0]], &[&[0.5]], &[&[0.0]]);
            g.sample_time = Some(ts);
            let norm = hinf_norm(&g, 1e-10).unwrap();
            let exact = 0.5 / (1.0 - 0.9);
            assert!((norm.value - exact).abs() < 1e-9 * exact, "p = {p}: {} vs {exact}", norm.value);
            assert!((norm.peak_frequency - peak_w).abs() < 1e-3 / ts, "p = {p}: peak at {}", norm.peak_frequency);
        }
    }

    /// A first-order all-pass (s - 1)/(s + 1) plus feedthrough has norm 1 at every frequency.
    #[test]
    fn all_pass_has_unit_norm() {
        let g = ss(&[&[-1.0]], &[&[1.0]], &[&[-2.0]], &[&[1.0]]);
        let norm = hinf_norm(&g, 1e-10).unwrap();
        assert!((norm.value - 1.0).abs() < 1e-9, "{}", norm.value);
    }

    /// F_l of a plant and a static gain against the closed form of a scalar loop:
    /// x' = a x + u, y = x, u = -k y  =>  closed loop pole a - k.
    #[test]
    fn lower_lft_closes_the_loop() {
        let p = ss(&[&[2.0]], &[&[1.0, 1.0]], &[&[1.0], &[1.0]], &[&[0.0, 0.0], &[0.0, 0.0]]);
        let k = StateSpace::gain(Mat::<f64>::from_fn(1, 1, |_, _| -5.0));
        let cl = lft_lower(&p, 1, 1, &k).unwrap();
        assert!((cl.a[(0, 0)] - (2.0 - 5.0)).abs() < 1e-15);
        assert!(cl.is_stable().unwrap());
    }
}
